"""The `froth` command: run scripts and datafiles, check them, read help, or open the REPL.

    froth                      the REPL (also `froth repl`)
    froth run FILE [--json]    run a script, or load a datafile and run its commands
    froth check FILE           load/parse FILE and report, without running dynamics
    froth help [CMD]           the command list or one command's page
    froth sweep TEMPLATE ...   a parameter sweep (froth.sweep, docs/sweep.md)

Exit status: 0 success, 1 a user error (message `file:line:col: ...` with a caret on
stderr), 2 an internal error, 130 interrupted. No Python traceback reaches the user unless
--debug is given.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys

from froth.errors import FrothError, FrothInterrupted

EXIT_OK, EXIT_USER, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 130


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="froth",
        description="froth: a scripted geometry kernel for 2D dry foams.",
        epilog="`froth help` lists the commands of the language; "
        "`froth sweep TEMPLATE --grid NAME=v1,v2 --seeds 1-3 --out r.csv` runs a parameter "
        "sweep (docs/sweep.md).",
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
    run.add_argument("--debug", action="store_true", help=argparse.SUPPRESS)

    check = sub.add_parser("check", help="load a datafile or parse a script and report")
    check.add_argument("file")
    check.add_argument("--json", action="store_true", help="the report as JSON on stdout")
    check.add_argument("--debug", action="store_true", help=argparse.SUPPRESS)

    hl = sub.add_parser("help", help="the list of commands, or one command's help page")
    hl.add_argument("command", nargs="?")

    repl = sub.add_parser("repl", help="the interactive prompt (the default)")
    repl.add_argument("--debug", action="store_true", help=argparse.SUPPRESS)
    return p


def _pairs(items: list[str], what: str) -> list[tuple[str, str]]:
    out = []
    for item in items:
        name, eq, value = item.partition("=")
        if not eq or not name.strip():
            raise FrothError(f"--{what} takes NAME=VALUE, not '{item}'")
        out.append((name.strip(), value.strip()))
    return out


class SigintToEvent:
    """While active, the first Ctrl-C sets ``event`` (the kernel stops at a safe point);
    a second one raises KeyboardInterrupt."""

    def __init__(self, event) -> None:
        self.event = event
        self.old = None

    def __enter__(self):
        def handler(signum, frame):
            if self.event.is_set():
                raise KeyboardInterrupt
            self.event.set()

        try:
            self.old = signal.signal(signal.SIGINT, handler)
        except ValueError:  # not the main thread
            self.old = None
        return self

    def __exit__(self, *exc) -> None:
        if self.old is not None:
            signal.signal(signal.SIGINT, self.old)


def _run(args) -> int:
    from froth.interp.session import Session

    session = Session(json=args.json)
    for name, value in _pairs(args.set, "set"):
        session.settings.set(name, value)
    if args.var:
        from froth.lang.expr import evaluate_text

        for name, value in _pairs(args.var, "var"):
            session.interpreter.globals[name] = evaluate_text(value, {}, f"--var {name}")
    with SigintToEvent(session.interrupt):
        session.run_file(args.file)
    return EXIT_OK


def _check(args) -> int:
    from froth.interp.interpreter import read_text
    from froth.interp.session import Session, format_result, to_json
    from froth.lang import datafile

    session = Session(json=args.json)
    text = read_text(args.file)
    if args.file.lower().endswith(".fe") or datafile.is_datafile(text):
        result = session._load_datafile(args.file)
        report = session.info()
        if (result.commands or "").strip():
            if result.format == "froth":
                session.check(
                    "\n" * (max(result.commands_line, 1) - 1) + result.commands, args.file
                )
            report["commands_lines"] = len(result.commands.strip().splitlines())
        report["ignored"] = list(result.ignored)
    else:
        session.check(text, args.file)
        report = {"command": "check", "file": args.file, "ok": True}
    print(to_json(report) if args.json else format_result(report), flush=True)
    if not args.json:
        print(f"{args.file}: ok", file=sys.stderr)
    return EXIT_OK


def _help(args) -> int:
    from froth.interp.commands import canonical, help_text, overview
    from froth.interp.interpreter import command_names, suggest

    if args.command is None:
        print(overview())
        return EXIT_OK
    name = canonical(args.command)
    if name is None:
        hint = suggest(args.command, command_names())
        raise FrothError(f"no help for '{args.command}': not a command", hint=hint)
    print(help_text(name).rstrip())
    return EXIT_OK


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    debug = "--debug" in argv
    if argv and argv[0] == "sweep":  # froth.sweep parses its own options
        return _guard(lambda: _sweep(argv[1:]), debug)
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exit_:
        return int(exit_.code or 0)
    if args.version:
        from froth import __version__

        print(f"froth {__version__}")
        return EXIT_OK

    def action() -> int:
        if args.action == "run":
            return _run(args)
        if args.action == "check":
            return _check(args)
        if args.action == "help":
            return _help(args)
        from froth.interp.repl import main as repl_main

        return repl_main(debug=debug)

    return _guard(action, debug)


def _sweep(argv: list[str]) -> int:
    from froth import sweep

    return int(sweep.main(argv) or 0)


def _guard(action, debug: bool) -> int:
    """Run ``action``; turn every failure into a message and an exit status."""
    try:
        return action()
    except SystemExit as exit_:
        return exit_.code if isinstance(exit_.code, int) else (0 if exit_.code is None else 1)
    except FrothInterrupted as err:
        print(f"froth: {err}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except FrothError as err:
        print(str(err), file=sys.stderr)
        return EXIT_USER
    except KeyboardInterrupt:
        print("froth: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # stdout closed early (e.g. piped into head): not an error worth a message
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115
        except OSError:
            pass
        return EXIT_OK
    except Exception as err:  # noqa: BLE001 - the last line of defence against tracebacks
        if debug:
            import traceback

            traceback.print_exc()
        print(
            f"froth: internal error: {type(err).__name__}: {err}\n"
            "This is a bug in froth; please report it with the script that caused it "
            "(rerun with --debug for the traceback).",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
