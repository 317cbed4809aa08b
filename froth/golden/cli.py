"""``froth golden record|check SCRIPT...``: golden outputs of a user's scenarios (docs/golden.md).

Exit status: 0 recorded, or every value within its tolerance; 1 a user error (a bad script,
a golden file missing or malformed, one that exists without ``--force``) or a value that
moved (the per-key report on stderr); 2 an internal error; 130/143 stopped by a signal
(froth.interp.cli's guard turns the exceptions into these).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from froth import golden, jsonio
from froth.interp import cli

# the signal that stopped a run, for froth.interp.cli's exit status (130 SIGINT, 143 SIGTERM)
SIGNALLED = cli._SIGNALLED

EXIT_OK, EXIT_USER = 0, 1


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="froth golden",
        description="Record a script's results with their tolerances in SCRIPT.golden.json "
        "beside it, or run it again and report what moved (docs/golden.md).",
        epilog="exit status: 0 recorded / all values within tolerance; 1 a user error or a "
        "value that moved (a per-key report on stderr); 2 an internal error.",
    )
    sub = p.add_subparsers(dest="action", required=True)
    rec = sub.add_parser("record", help="run the script(s) and write SCRIPT.golden.json")
    rec.add_argument("scripts", nargs="+", metavar="SCRIPT")
    rec.add_argument(
        "--force",
        action="store_true",
        help="replace an existing golden file (its about, given and strict are kept)",
    )
    chk = sub.add_parser("check", help="run the script(s) again and compare")
    chk.add_argument("scripts", nargs="+", metavar="SCRIPT")
    chk.add_argument(
        "--json", action="store_true", help="one JSON report per script on stdout, nothing else"
    )
    for q in (rec, chk):
        q.add_argument("--debug", action="store_true", help=argparse.SUPPRESS)
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args, code = cli.parse_command_line(_parser(), argv)
    if args is None:
        return code
    if args.action == "record":
        for script in args.scripts:
            target, data = golden.record(script, force=args.force, signalled=SIGNALLED)
            n = sum(len(r["expected"]) - 1 for r in data["results"])
            print(
                f"{script}: wrote {target} ({len(data['results'])} results, {n} values)",
                file=sys.stderr,
                flush=True,
            )
        return EXIT_OK
    status = EXIT_OK
    for script in args.scripts:
        report = golden.check(script, signalled=SIGNALLED)
        if args.json:
            print(jsonio.dumps(report.as_dict()), flush=True)
        source = _source(script)
        for note in report.notes:
            print(f"note: {script}: {note}", file=sys.stderr, flush=True)
        print(report.text(source), file=sys.stderr, flush=True)
        if not report.ok:
            status = EXIT_USER
    return status


def _source(script: str) -> str | None:
    try:
        return Path(script).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):  # the run read it a moment ago; no caret then
        return None
