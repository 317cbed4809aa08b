"""The interactive prompt: `froth` with no arguments.

prompt_toolkit on a terminal: history in ~/.froth_history (or $FROTH_HISTORY), tab
completion from the grammar (what may follow the cursor, with the session's names and file
paths), `...> ` continuation while a `{` block is open. An error prints and returns to the prompt with the foam intact; Ctrl-C while a command
runs stops it at the next safe point (the foam as the last finished step left it); Ctrl-C at
the prompt clears the line; Ctrl-D (or `quit`) leaves. Piped input is read line by line
without prompts. Messages number the lines of the whole session's input, typed or piped
(`<stdin>:6:7` for line 6), not of each input alone.
"""

from __future__ import annotations

import glob
import os
import re
import select
import sys
import traceback
from functools import cache

from lark.exceptions import UnexpectedInput

import froth
from froth.errors import FrothError, FrothInterrupted
from froth.interp.commands import command_names
from froth.interp.interpreter import is_incomplete, parser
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


# ------------------------------------------------------------------ completion
# What may follow the cursor comes from the grammar (grammar/commands.lark): lark's
# interactive parser is fed the text before the word being typed and says which terminals it
# accepts there. Keyword terminals are words (their patterns: `shear\b`,
# `(film|bubble|...)\b`); where it accepts a NAME or a STRING the candidates are the names
# the session knows at that position (settings after `set`, commands after `help`, variables,
# procedures) or file paths.
_IDENT = re.compile(r"[A-Za-z_][A-Za-z_0-9]*$")
_KEYWORD = re.compile(r"\(?((?:[A-Za-z_][A-Za-z_0-9]*\|)*[A-Za-z_][A-Za-z_0-9]*)\)?\\b")


@cache
def _keyword_words() -> dict[str, tuple[str, ...]]:
    """Terminal name -> the words it matches, for the grammar's keyword terminals."""
    out: dict[str, tuple[str, ...]] = {}
    for term in parser().terminals:
        m = _KEYWORD.fullmatch(term.pattern.value)
        if m:
            out[term.name] = tuple(m.group(1).split("|"))
    return out


def _accepted(prefix: str) -> tuple[set[str], list] | None:
    """(terminals the grammar accepts after ``prefix``, the tokens of ``prefix``), or None
    when ``prefix`` does not parse. A line that fails is retried from its last statement."""
    tries = [prefix]
    cut = max(prefix.rfind(c) for c in ";{}")
    if cut >= 0:
        tries.append(prefix[cut + 1 :])
    for text in tries:
        try:
            ip = parser().parse_interactive(text)
            tokens = ip.exhaust_lexer()
            return set(ip.accepts()), tokens
        except UnexpectedInput:
            continue
    return None


def _open_string(text: str) -> int | None:
    """Where an unclosed string starts in ``text`` (the index of its quote), or None."""
    quote, start = None, None
    for i, ch in enumerate(text):
        if ch == "\n":
            quote = start = None
        elif quote is None and ch in "\"'":
            quote, start = ch, i
        elif ch == quote:
            quote = start = None
    return start


def current_word(text_before: str) -> str:
    """The word being completed: an open string with its quote, or the name at the cursor."""
    start = _open_string(text_before)
    if start is not None:
        return text_before[start:]
    m = _IDENT.search(text_before)
    return m.group(0) if m else ""


def _paths(partial: str) -> list[str]:
    """Files and folders starting with ``partial`` (a string's text so far)."""
    found = []
    for p in sorted(glob.glob(os.path.expanduser(partial) + "*"))[:200]:
        shown = partial + p[len(os.path.expanduser(partial)) :]
        found.append(shown + "/" if os.path.isdir(p) else shown)
    return found


def _setting_words(name: str) -> list[str] | None:
    """The words a setting takes as a value (``set pressure gas``), or None for a number."""
    s = REGISTRY.get(name.lower())
    if s is None:
        return []
    if s.kind == "choice":
        return list(s.choices)
    if s.kind == "bool":
        return ["on", "off"]
    if s.kind == "float_or_auto":
        return ["auto"]
    return None


def _words_for(text_before: str, session) -> list[str]:
    """Completion candidates for the word being typed (``current_word``), given the text
    before the cursor: what the grammar accepts there, with the session's names."""
    word = current_word(text_before)
    prefix = text_before[: len(text_before) - len(word)]
    found = _accepted(prefix)
    if found is None:
        return []
    accepts, tokens = found
    if word[:1] in ("'", '"'):  # inside a string: file names, where a STRING may stand
        if "STRING" not in accepts:
            return []
        q = word[0]
        return [q + p + ("" if p.endswith("/") else q) for p in _paths(word[1:])]
    keywords = _keyword_words()
    # keywords first, element kinds (which start an expression: film[3].length) last
    words = [
        w for t in sorted(accepts, key=lambda t: (t == "ELEMENT", t)) for w in keywords.get(t, ())
    ]
    last = [t.type for t in tokens[-2:]]
    variables = sorted(session.interpreter.globals)
    if last[-1:] == ["_SET"]:  # a setting (or an element: set bubble[i].target_area)
        return [s.name for s in REGISTRY.values()] + words
    if last == ["_SET", "NAME"]:  # its value
        choices = _setting_words(str(tokens[-1]))
        return choices if choices is not None else variables + words
    if "NAME" not in accepts:
        return words
    if last[-1:] == ["_HELP"]:
        return command_names()
    if last[-1:] in (["_FOR"], ["_PROCEDURE"]) or last == ["_FOREACH", "ELEMENT"]:
        return words  # a new name
    if "_SHEAR" in accepts:  # a statement starts here: a command, a procedure, `x = ...`
        return sorted(set(words)) + sorted(session.interpreter.procedures) + variables
    return words + variables


def completions(text_before: str, session) -> list[str]:
    """The candidates for the word at the cursor that extend it (case-insensitive)."""
    word = current_word(text_before)
    low = word.lower()
    seen: dict[str, None] = {}
    for cand in _words_for(text_before, session):
        if cand.lower().startswith(low) and cand != word:
            seen.setdefault(cand)
    return list(seen)


def make_completer(session):
    from prompt_toolkit.completion import Completer, Completion  # only a terminal needs it

    class FrothCompleter(Completer):
        def get_completions(self, document, complete_event):
            before = document.text_before_cursor
            word = current_word(before)
            for cand in completions(before, session):
                yield Completion(cand, start_position=-len(word))

    return FrothCompleter()


def run_one(session, text: str, first_line: int = 1) -> None:
    """Run one complete input (starting on line ``first_line`` of the session's input);
    errors are printed (the session carries on)."""
    try:
        with session.interruptible():
            session.run(text, filename="<stdin>", first_line=first_line)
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
    number = 1  # the line of the session the next input starts on (for messages)
    while not session.quit_requested:
        lines: list[str] = []
        try:
            while True:
                hook = _view_inputhook(session) if session.view is not None else None
                line = prompt.prompt(CONTINUE if lines else PROMPT, inputhook=hook)
                lines.append(line)
                if not _incomplete("\n".join(lines)):
                    break
        except KeyboardInterrupt:
            continue  # Ctrl-C at the prompt: drop the line (and any open block)
        except EOFError:
            break
        text = "\n".join(lines)
        first, number = number, number + len(lines)
        if text.strip():
            _guarded(run_one, session, text, first, debug=debug)
    session.close()
    return 0


def _view_inputhook(session):
    """While the prompt waits: let the live view's window handle its events (``show``)."""

    def hook(context) -> None:
        while not context.input_is_ready():
            view = session.view
            if view is None or view.closed:
                select.select([context.fileno()], [], [])  # nothing to pump: wait for a key
                return
            view.pump(force=True)
            select.select([context.fileno()], [], [], 0.05)

    return hook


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
    number = 1  # the line of stdin the input in ``buf`` starts on (messages say it)
    for line in sys.stdin:
        buf.append(line.rstrip("\n"))
        text = "\n".join(buf)
        if _incomplete(text):
            continue
        first, number, buf = number, number + len(buf), []
        if not text.strip():
            continue
        ok = _run_piped(session, text, debug, first)
        failed = failed or not ok
        if session.quit_requested:
            break
    if buf and "\n".join(buf).strip():
        failed = not _run_piped(session, "\n".join(buf), debug, number) or failed
    session.close()
    return 1 if failed else 0


def _run_piped(session, text: str, debug: bool, first_line: int = 1) -> bool:
    try:
        session.run(text, filename="<stdin>", first_line=first_line)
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
