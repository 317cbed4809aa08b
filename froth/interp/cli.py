"""The `froth` command: run scripts and datafiles, check them, read help, or open the REPL.

    froth                      the REPL (also `froth repl`)
    froth run FILE [--json]    run a script, or load a datafile and run its commands
    froth run FILE --quiet     the same without the progress bar (as `set progress off`)
    froth run FILE --resume C  go on from the checkpoint C of a killed run of FILE
    froth check FILE           load/parse FILE and report, without running dynamics
    froth help [CMD]           the command list or one command's page
    froth sweep TEMPLATE ...   a parameter sweep (froth.sweep, docs/sweep.md)
    froth golden record|check S.froth   golden outputs of a scenario (froth.golden, docs/golden.md)

Exit status: 0 success; 1 a user error (message `file:line:col: ...` with a caret on
stderr; also a bad command line, and an output that cannot be written: a full disk, a closed
pipe such as `froth run s.froth | head -1`); 2 an internal error (a bug in froth); 130
stopped by SIGINT (Ctrl-C); 143 stopped by SIGTERM. SIGINT and SIGTERM stop a run at its
next safe point (the foam is whole, the CSV ends in a whole row); a second one stops at once.
No Python traceback or warning reaches the user unless --debug is given.
"""

from __future__ import annotations

import argparse
import errno
import os
import signal
import sys
import traceback
import warnings
from collections.abc import Callable

import froth
from froth import fileio
from froth.errors import FrothError, FrothInterrupted
from froth.fileio import write_error
from froth.interp.commands import canonical, help_text, overview
from froth.interp.interpreter import command_names, suggest, variable_value
from froth.interp.repl import main as repl_main
from froth.interp.se import se_answer
from froth.interp.session import Session, format_result, to_json

EXIT_OK, EXIT_USER, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 130
EXIT_TERMINATED = 143  # 128 + SIGTERM

EXIT_CODES = (
    "exit status: 0 ok; 1 a user error (a bad script, datafile, option or value, or an "
    "output that cannot be written: full disk, no folder, no permission, closed pipe); "
    "2 an internal error (a bug in froth); 130 stopped by SIGINT (Ctrl-C); 143 stopped by "
    "SIGTERM."
)


def _parser(subcommands: dict[str, str] | None = None) -> argparse.ArgumentParser:
    """``subcommands``: {name: its help line} of the layers above (froth.cli_main), listed
    among the choices (`froth --help`, a mistyped subcommand); each parses its own options."""
    p = argparse.ArgumentParser(
        prog="froth",
        description="froth: a scripted geometry kernel for 2D dry foams.",
        epilog="`froth help` lists the commands of the language; "
        "`froth sweep TEMPLATE --grid NAME=v1,v2 --seeds 1-3 --out r.csv` runs a parameter "
        "sweep (docs/sweep.md); `froth golden record S.froth` writes S.golden.json (the script's "
        "results with tolerances) and `froth golden check S.froth` reports what moved "
        "(docs/golden.md). " + EXIT_CODES,
    )
    p.add_argument("--debug", action="store_true", help="show Python tracebacks of internal errors")
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="action")

    run = sub.add_parser("run", help="run a script or datafile")
    run.add_argument("file")
    run.add_argument(
        "--json", action="store_true", help="one JSON object per result on stdout, nothing else"
    )
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a setting before the script runs (repeatable)",
    )
    run.add_argument(
        "--var",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a script variable before the script runs (repeatable)",
    )
    run.add_argument(
        "--resume",
        metavar="CHECKPOINT",
        help="go on from a checkpoint that a run of this same script wrote "
        '(`checkpoint "CHECKPOINT" every T`), after it was killed: what was done is skipped, '
        "the command that was running is finished with the same steps, and the outputs "
        "come out as an uninterrupted run's, bit for bit",
    )
    run.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bar on the terminal (as `set progress off`)",
    )
    run.add_argument("--debug", action="store_true", help=argparse.SUPPRESS)

    check = sub.add_parser("check", help="load a datafile or parse a script and report")
    check.add_argument("file")
    check.add_argument("--json", action="store_true", help="the report as JSON on stdout")
    check.add_argument("--debug", action="store_true", help=argparse.SUPPRESS)

    hl = sub.add_parser("help", help="the list of commands, or one command's help page")
    hl.add_argument("command", nargs="?")

    repl = sub.add_parser("repl", help="the interactive prompt (the default)")
    repl.add_argument("--debug", action="store_true", help=argparse.SUPPRESS)
    for name, line in (subcommands or {}).items():
        sub.add_parser(name, help=line, add_help=False)  # dispatched before parsing: _main
    return p


def _pairs(items: list[str], what: str) -> list[tuple[str, str]]:
    out = []
    for item in items:
        name, eq, value = item.partition("=")
        if not eq or not name.strip():
            raise FrothError(f"--{what} takes NAME=VALUE, not '{item}'")
        out.append((name.strip(), value.strip()))
    return out


def _variable(name: str, text: str) -> float:
    """The value of ``--var NAME=VALUE``: NAME an identifier, VALUE a finite number."""
    return variable_value(name, text)


_SIGNALLED: list[int] = []  # the signal that stopped the run (for the exit status)


def _run(args) -> int:
    session = Session(json=args.json)
    if args.quiet:
        session.settings.set("progress", "off")
    for name, value in _pairs(args.set, "set"):
        try:
            session.settings.set(name, value)
        except FrothError as err:  # which option: a command line may hold several
            err.message = f"--set {name}={value}: {err.message}"
            raise
    for name, value in _pairs(args.var, "var"):
        session.variables[name] = _variable(name, value)
    for folder in {os.getcwd(), os.path.dirname(os.path.abspath(args.file))}:
        fileio.clean_stale(folder)  # temporaries a killed run left behind
    if args.resume is not None:
        state = session.resume(args.resume, args.file)
        session.notice(
            f"resuming {args.file} from {args.resume} (t = {state['time']:.6g}); output "
            "printed before the checkpoint is not printed again"
        )
    guard = None
    try:
        with session.interruptible(sigterm=True) as guard:
            session.run_file(args.file)  # Session.open(args.file, commands="run")
    finally:
        if guard is not None and guard.signum is not None:
            _SIGNALLED.append(guard.signum)
    return EXIT_OK


def _check(args) -> int:
    session = Session(json=args.json)
    opened = session.open(args.file, commands="check")
    for note in opened.notes:
        print(note, file=sys.stderr, flush=True)
    if opened.kind == "datafile":
        report = session.info()
        if opened.commands.strip():
            report["commands_lines"] = len(opened.commands.strip().splitlines())
        report["ignored"] = list(opened.ignored)
    else:
        report = {"command": "check", "file": args.file, "ok": True}
    print(to_json(report) if args.json else format_result(report), flush=True)
    if not args.json:
        print(f"{args.file}: ok", file=sys.stderr)
    return EXIT_OK


def _help(args) -> int:
    if args.command is None:
        print(overview())
        return EXIT_OK
    name = canonical(args.command)
    if name is None:
        answer = se_answer(args.command)
        if answer is not None:
            raise FrothError(f"no help for '{args.command}': {answer[0]}", hint=answer[1])
        hint = suggest(args.command, command_names())
        raise FrothError(f"no help for '{args.command}': not a command", hint=hint)
    print(help_text(name).rstrip())
    return EXIT_OK


def main(
    argv: list[str] | None = None,
    subcommands: dict[str, Callable[[list[str]], int]] | None = None,
    helps: dict[str, str] | None = None,
) -> int:
    """``subcommands``: {name: main(argv)} of the layers above this one (``froth sweep``;
    froth.cli_main, the console command, passes them), each parsing its own options;
    ``helps``: {name: the line `froth --help` shows for it}."""
    argv = sys.argv[1:] if argv is None else argv
    debug = "--debug" in argv
    try:
        with warnings.catch_warnings():
            if not debug:  # the backstop: no Python warning (with its source path) reaches the user
                warnings.simplefilter("ignore")
            return _main(argv, debug, subcommands or {}, helps or {})
    finally:
        _quiet_stdout()


def _quiet_stdout() -> None:
    """Flush stdout now; if it cannot be written (a closed pipe, a full disk), point it at
    /dev/null so that Python's own flush at exit prints nothing."""
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        except (OSError, ValueError):
            pass


def parse_command_line(parser: argparse.ArgumentParser, argv: list[str]):
    """(args, None), or (None, the exit code) where argparse would exit: 0 after --help, and
    froth's EXIT_USER for a bad command line (argparse's 2 is froth's internal error). The
    `froth` command and its subcommands (froth sweep, froth golden) all read them so."""
    try:
        return parser.parse_args(argv), None
    except SystemExit as exit_:
        code = int(exit_.code or 0) if isinstance(exit_.code, int | None) else EXIT_USER
        return None, EXIT_USER if code == 2 else code


def _main(argv: list[str], debug: bool, subcommands: dict, helps: dict) -> int:
    lead = 0  # `froth --debug sweep ...` as `froth sweep ...` (its own --debug after it)
    while lead < len(argv) and argv[lead] == "--debug":
        lead += 1
    if lead < len(argv) and argv[lead] in subcommands:  # e.g. froth sweep (froth.sweep.cli)
        name, rest = argv[lead], argv[lead + 1 :]
        return _guard(lambda: int(subcommands[name](rest) or 0), debug)
    shown = {name: helps.get(name, f"`froth {name} --help`") for name in subcommands}
    args, code = parse_command_line(_parser(shown), argv)
    if args is None:
        return code
    if args.version:
        print(f"froth {froth.__version__}")
        return EXIT_OK

    def action() -> int:
        if args.action == "run":
            return _run(args)
        if args.action == "check":
            return _check(args)
        if args.action == "help":
            return _help(args)
        return repl_main(debug=debug)

    return _guard(action, debug)


def _interrupted_status() -> int:
    return EXIT_TERMINATED if _SIGNALLED and _SIGNALLED[-1] == signal.SIGTERM else EXIT_INTERRUPTED


def _say(text: str) -> None:
    try:
        print(text, file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


def _guard(action, debug: bool) -> int:
    """Run ``action``; turn every failure into a message and an exit status."""
    _SIGNALLED.clear()
    try:
        return action()
    except SystemExit as exit_:
        return exit_.code if isinstance(exit_.code, int) else (0 if exit_.code is None else 1)
    except FrothInterrupted as err:
        status = _interrupted_status()
        if status == EXIT_TERMINATED:
            err.message = f"terminated (SIGTERM): {err.message}"
        _say(f"froth: {err}")
        return status
    except FrothError as err:
        _say(str(err))
        return EXIT_USER
    except KeyboardInterrupt:
        status = _interrupted_status()
        _say("froth: terminated" if status == EXIT_TERMINATED else "froth: interrupted")
        return status
    except OSError as err:  # stdout gone (a closed pipe, a full disk); others are bugs
        if err.errno not in (errno.EPIPE, errno.ENOSPC, errno.EDQUOT):
            return _internal(err, debug)
        name = getattr(sys.stdout, "name", "<stdout>")
        _say(str(write_error(name if isinstance(name, str) else "<stdout>", err)))
        return EXIT_USER
    except Exception as err:  # noqa: BLE001 - the last line of defence against tracebacks
        return _internal(err, debug)


def _internal(err: BaseException, debug: bool) -> int:
    if debug:
        traceback.print_exception(err)
    _say(
        f"froth: internal error: {type(err).__name__}: {err}\n"
        "This is a bug in froth; please report it with the script that caused it "
        "(rerun with --debug for the traceback)."
    )
    return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
