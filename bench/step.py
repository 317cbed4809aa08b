"""Benchmark: the section-3.1 foam (n = 320, A_av = 0.09, mu2 = 0.22, E_hat = mu_hat = 1) under
shear at rate 1 with all physics on (T1 checks, remeshing, gas pressure, surfactant).

    python bench/step.py --json            # one JSON object: scenario, points, steps, us_per_step, peak_rss_mb
    python bench/step.py --full --json     # also the whole rate-1 run to strain 5 at dt = 1e-4

Timing excludes numba compilation (a warm-up run compiles first) and the initial relaxation.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time

import froth
from froth.kernel import protocols
from froth.mesh.generate import voronoi
from froth.settings import Settings


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def section31_foam(seed: int = 1):
    foam, report = voronoi(320, seed=seed, area=0.09, mu2=0.22)
    return foam, report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--steps", type=int, default=4000, help="steps to time (at least 2000)")
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--full", action="store_true", help="also time the whole run to strain 5")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    steps = max(args.steps, 2000)

    settings = Settings(dt=args.dt, progress=False)
    foam, report = section31_foam(args.seed)
    # warm-up: compile every kernel and settle the Voronoi transient
    protocols.relax(foam, Settings(progress=False), time=0.5)
    protocols.shear(foam, settings, 0.01, rate=1.0)

    t = time.perf_counter()
    out = protocols.shear(foam, settings, steps * args.dt, rate=1.0)
    wall = time.perf_counter() - t
    result = {
        "scenario": "section 3.1: n=320, A_av=0.09, mu2=0.22, E_hat=mu_hat=1, shear rate 1, gas, "
        f"dt={args.dt:g}",
        "points": int(foam.n_points),
        "segments": int(foam.n_segments),
        "steps": int(out["steps"]),
        "us_per_step": 1e6 * wall / out["steps"],
        "steps_per_second": out["steps"] / wall,
        "t1": int(out["t1"]),
        "splits": int(out["splits"]),
        "merges": int(out["merges"]),
        "mu2": report["mu2"],
        "froth": froth.__version__,
    }
    if args.full:
        foam, _ = section31_foam(args.seed)
        protocols.relax(foam, Settings(progress=False), time=0.5)
        t = time.perf_counter()
        full = protocols.shear(foam, settings, 5.0, rate=1.0)
        result["full_run_wall_s"] = time.perf_counter() - t
        result["full_run_steps"] = int(full["steps"])
        result["full_run_t1"] = int(full["t1"])
    result["peak_rss_mb"] = peak_rss_mb()
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:>18}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
