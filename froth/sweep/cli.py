"""``froth sweep TEMPLATE --grid NAME=v1,v2 --seeds 1-3 --out r.csv``: its options and exit status."""

from __future__ import annotations

import argparse
import os
import signal
import sys
import traceback
from pathlib import Path

from froth.errors import FrothError
from froth.interp import cli
from froth.sweep.plan import parse_grid, parse_seeds
from froth.sweep.runner import run_sweep

EXIT_OK, EXIT_USER, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 130, 143


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="froth sweep",
        description="Run a .froth template over a grid of settings x seeds; one CSV row per run.",
        epilog="A grid NAME that is a setting is set before the script runs (as froth run "
        "--set); any other NAME, and seed, is a script variable (as --var). See docs/sweep.md.",
    )
    p.add_argument("template", help="the .froth template")
    p.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="NAME=v1,v2,...",
        help="values of the setting or variable NAME (repeatable; the grid is their product)",
    )
    p.add_argument(
        "--seeds",
        default="0",
        metavar="S1,S2,...",
        help="values of the variable seed: a comma list, ranges A-B allowed (default 0)",
    )
    p.add_argument("--out", required=True, metavar="FILE.csv", help="the results CSV")
    p.add_argument(
        "--workers", type=int, default=None, metavar="N", help="local processes (default: all)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on a dask.distributed cluster at this scheduler address",
    )
    p.add_argument(
        "--timeout", type=float, default=None, metavar="S", help="seconds per run at most"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar or notes")
    p.add_argument("--debug", action="store_true", help="show Python tracebacks")
    return p


def main(argv: list[str] | None = None) -> int:
    """``froth sweep ...``: 0 when every run is ok, 1 for a user error (a bad command line
    too) or failed runs, 2 for an internal error, 130 when interrupted (SIGINT), 143 when
    terminated (SIGTERM; the workers are ended either way)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args, code = cli.parse_command_line(_parser(), argv)
    if args is None:
        return code
    if not args.debug:  # the workers and multiprocessing's helpers too: no Python warnings
        os.environ["PYTHONWARNINGS"] = "ignore"
    caught: list[int] = []

    def on_term(signum, frame):  # SIGTERM stops the sweep as Ctrl-C does: workers ended
        caught.append(signum)
        raise KeyboardInterrupt

    try:
        old_term = signal.signal(signal.SIGTERM, on_term)
    except ValueError:  # not the main thread
        old_term = None
    try:
        return _main(args, caught)
    finally:
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)


def _main(args, caught: list[int]) -> int:
    try:
        rows = run_sweep(
            Path(args.template),
            parse_grid(args.grid),
            parse_seeds(args.seeds),
            args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            timeout=args.timeout,
            progress=not args.no_progress,
        )
    except FrothError as err:
        print(str(err), file=sys.stderr)
        return EXIT_USER
    except KeyboardInterrupt:
        how = "terminated (SIGTERM)" if caught else "interrupted"
        print(f"froth sweep: {how}; finished runs are in {args.out}", file=sys.stderr)
        return EXIT_TERMINATED if caught else EXIT_INTERRUPTED
    except Exception as err:  # noqa: BLE001 - no traceback reaches the user without --debug
        if args.debug:
            traceback.print_exc()
        print(f"froth sweep: internal error: {type(err).__name__}: {err}", file=sys.stderr)
        return EXIT_INTERNAL
    failed = sum(1 for r in rows if r.get("status") != "ok")
    return EXIT_USER if failed else EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
