"""The interactive prompt: `froth` with no arguments.

prompt_toolkit on a terminal: history in ~/.froth_history (or $FROTH_HISTORY), tab
completion of commands, procedures and settings, `...> ` continuation while a `{` block is
open. An error prints and returns to the prompt with the foam intact; Ctrl-C while a command
runs stops it at the next safe point (the foam as the last finished step left it); Ctrl-C at
the prompt clears the line; Ctrl-D (or `quit`) leaves. Piped input is read line by line
without prompts.
"""

from __future__ import annotations

import os
import sys
import traceback

import froth
from froth.errors import FrothError, FrothInterrupted
from froth.interp.commands import COMMANDS, all_aliases
from froth.interp.interpreter import is_incomplete
from froth.interp.session import Session
from froth.settings import REGISTRY

PROMPT = "froth> "
CONTINUE = "...> "

BANNER = (
    "froth {version}: 2D dry foams. `help` lists the commands, `help NAME` explains one; "
    "Ctrl-D leaves."
)


def history_path() -> str:
    return os.environ.get("FROTH_HISTORY") or os.path.expanduser("~/.froth_history")


def _words_for(text_before: str, session) -> list[str]:
    """Completion candidates for the word being typed, given the text before it."""
    line = text_before
    for sep in (";", "{", "}"):
        line = line.rsplit(sep, 1)[-1]
    words = line.split()
    typing_new = line.endswith((" ", "\t")) or not words
    prior = words if typing_new else words[:-1]
    commands = sorted(set(COMMANDS) | set(all_aliases()))
    if not prior:
        return commands + sorted(session.interpreter.procedures)
    first = prior[0].lower()
    if first == "set" and len(prior) == 1:
        return [s.name for s in REGISTRY.values()]
    if first == "set" and len(prior) == 2:
        s = REGISTRY.get(prior[1].lower())
        if s is not None:
            if s.kind == "choice":
                return list(s.choices)
            if s.kind == "bool":
                return ["on", "off"]
            if s.kind == "float_or_auto":
                return ["auto"]
        return []
    if first == "help" and len(prior) == 1:
        return commands
    if first == "plot" and len(prior) == 1:
        return ["foam", "stress", "lissajous"]
    if first == "record" and len(prior) == 1:
        return ["off", "append", "positions"]
    if first == "record" and len(prior) == 3 and prior[1].lower() == "positions":
        return ["every"]
    if first == "relax" and len(prior) == 1:
        return ["until"]
    options = {
        "voronoi": ["seed", "area", "lloyd", "mu2"],
        "honeycomb": ["area", "angle"],
        "shear": ["rate"],
        "oscillate": ["cycles"],
        "modulus": ["window"],
        "yield": ["after"],
        "movie": ["from", "fps"],
    }
    return options.get(first, []) + sorted(session.interpreter.globals)


def make_completer(session):
    from prompt_toolkit.completion import Completer, Completion  # only a terminal needs it

    class FrothCompleter(Completer):
        def get_completions(self, document, complete_event):
            before = document.text_before_cursor
            word = document.get_word_before_cursor(WORD=True)
            if word and not word[-1:].isalnum() and word[-1:] != "_":
                word = ""
            low = word.lower()
            for cand in _words_for(before, session):
                if cand.lower().startswith(low) and cand != word:
                    yield Completion(cand, start_position=-len(word))

    return FrothCompleter()


def run_one(session, text: str) -> None:
    """Run one complete input; errors are printed (the session carries on)."""
    try:
        with session.interruptible():
            session.run(text, filename="<stdin>")
    except FrothInterrupted:
        print("interrupted (the foam is as the last finished step left it)", file=session.err)
    except FrothError as err:
        print(str(err), file=session.err)
    except KeyboardInterrupt:
        print("interrupted", file=session.err)


def _incomplete(text: str) -> bool:
    return is_incomplete(text)


def _tty_loop(session, debug: bool) -> int:
    from prompt_toolkit import PromptSession  # heavy; only an interactive terminal needs it
    from prompt_toolkit.history import FileHistory

    try:
        history = FileHistory(history_path())
    except OSError:
        from prompt_toolkit.history import InMemoryHistory  # (as above)

        history = InMemoryHistory()
    prompt = PromptSession(
        history=history,
        completer=make_completer(session),
        complete_while_typing=False,
    )
    print(BANNER.format(version=froth.__version__), flush=True)
    while not session.quit_requested:
        lines: list[str] = []
        try:
            while True:
                line = prompt.prompt(CONTINUE if lines else PROMPT)
                lines.append(line)
                if not _incomplete("\n".join(lines)):
                    break
        except KeyboardInterrupt:
            continue  # Ctrl-C at the prompt: drop the line (and any open block)
        except EOFError:
            break
        text = "\n".join(lines)
        if text.strip():
            _guarded(run_one, session, text, debug=debug)
    session.close()
    return 0


def _guarded(fn, *args, debug: bool = False) -> None:
    """Run fn; an unexpected internal error prints a line, not a traceback, and the REPL
    carries on."""
    try:
        fn(*args)
    except Exception as err:  # noqa: BLE001 - the REPL must survive a bug in one command
        if debug:
            traceback.print_exc()
        print(
            f"froth: internal error: {type(err).__name__}: {err} (please report it; "
            "--debug shows the traceback)",
            file=sys.stderr,
        )


def _pipe_loop(session, debug: bool) -> int:
    """Piped stdin: no prompts; complete inputs run as they arrive. Exit 1 if any failed."""
    failed = False
    buf: list[str] = []
    for line in sys.stdin:
        buf.append(line.rstrip("\n"))
        text = "\n".join(buf)
        if _incomplete(text):
            continue
        buf = []
        if not text.strip():
            continue
        ok = _run_piped(session, text, debug)
        failed = failed or not ok
        if session.quit_requested:
            break
    if buf and "\n".join(buf).strip():
        failed = not _run_piped(session, "\n".join(buf), debug) or failed
    session.close()
    return 1 if failed else 0


def _run_piped(session, text: str, debug: bool) -> bool:
    try:
        session.run(text, filename="<stdin>")
        return True
    except FrothError as err:
        print(str(err), file=sys.stderr)
    except Exception as err:  # noqa: BLE001
        if debug:
            traceback.print_exc()
        print(f"froth: internal error: {type(err).__name__}: {err}", file=sys.stderr)
    return False


def main(debug: bool = False) -> int:
    session = Session()
    if sys.stdin.isatty() and sys.stdout.isatty():
        return _tty_loop(session, debug)
    return _pipe_loop(session, debug)
