"""Sweep throughput: the same sweep of equal runs on 1 and on 2 local workers.

    /work/venv/bin/python bench/sweep_scaling.py [--runs 8] [--bubbles 64] [--relax 7]

Every run is the same script (a 64-bubble Voronoi foam, seed 1, relaxed for a fixed time;
a grid variable ``copy`` that the script reads and ignores makes the runs distinct, so none is
skipped), about
3-5 s each on an idle core. The whole ``run_sweep`` call is timed, pool start-up and the
CSV rewrites included. Prints one JSON object: runs, wall_1, wall_2, speedup (wall_1 /
wall_2), and for context the mean run time in the workers, the core count and the load
average before each sweep (other processes on the machine lower the speedup; say so when
quoting the figure). ``--repeat K`` alternates the two sweeps K times and keeps the fastest
of each.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from froth.sweep import local_workers, run_sweep

TEMPLATE = """\
// sweep_scaling: one equal run; the grid variable copy only makes each run its own
copy_number = copy
voronoi {bubbles} seed 1 area 0.09
relax {relax}
stress
"""


def sweep_wall(workers: int, runs: int, bubbles: int, relax: float, d: Path) -> dict:
    out = d / f"w{workers}.csv"
    template = TEMPLATE.replace("{bubbles}", str(bubbles)).replace("{relax}", repr(relax))
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    rows = run_sweep(
        template,
        {"copy": list(range(1, runs + 1))},
        [0],
        out,
        workers=workers,
        progress=False,
    )
    wall = time.perf_counter() - t0
    bad = [r["message"] for r in rows if r["status"] != "ok"]
    if bad:
        raise SystemExit(f"sweep_scaling: runs failed: {bad[0]}")
    return {
        "wall": wall,
        "run_time_mean": statistics.fmean(r["wall_time"] for r in rows),
        "loadavg": load,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=8)
    p.add_argument("--bubbles", type=int, default=64)
    p.add_argument("--relax", type=float, default=7.0)
    p.add_argument("--repeat", type=int, default=1, help="alternate 1 and 2 workers; keep the best")
    args = p.parse_args(argv)
    ones, twos = [], []
    for _ in range(max(1, args.repeat)):
        for workers, keep in ((1, ones), (2, twos)):
            with tempfile.TemporaryDirectory() as tmp:
                keep.append(sweep_wall(workers, args.runs, args.bubbles, args.relax, Path(tmp)))
    one = min(ones, key=lambda r: r["wall"])
    two = min(twos, key=lambda r: r["wall"])
    report = {
        "runs": args.runs,
        "wall_1": round(one["wall"], 3),
        "wall_2": round(two["wall"], 3),
        "speedup": round(one["wall"] / two["wall"], 3),
        # what the speedup would be had each of the 2 workers run as fast as the single one
        # (other processes on the machine slow the 2-worker runs): an estimate, not a timing
        "speedup_if_uncontended": round(
            one["wall"] / two["wall"] * two["run_time_mean"] / one["run_time_mean"], 3
        ),
        "run_time_mean_1": round(one["run_time_mean"], 3),
        "run_time_mean_2": round(two["run_time_mean"], 3),
        "cores": local_workers(),
        "loadavg_before_1": round(one["loadavg"], 2),
        "loadavg_before_2": round(two["loadavg"], 2),
    }
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
