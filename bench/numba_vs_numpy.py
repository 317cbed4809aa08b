"""Why numba: the same forward-Euler step (gas, surfactant, exchange, shear) by the numba
kernel and by the plain-numpy reference (froth/kernel/reference.py), on the section-3.1 foam.

    python bench/numba_vs_numpy.py [--json]

Both are timed in the same run over the same steps, without topology changes; medians of
several repeats are quoted, and the ratio is what matters on a noisy machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from froth.kernel import protocols, reference
from froth.mesh.generate import voronoi
from froth.settings import Settings


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)
    foam, _ = voronoi(320, seed=1, area=0.09, mu2=0.22)
    s = Settings(progress=False)
    protocols.relax(foam, s, time=0.3)
    frozen = s.copy()
    frozen.l_min, frozen.l_max = 0.005, 10.0  # no remeshing during the timing
    frozen.curved_films = False
    dt, n = 5e-5, args.steps
    gas_c = protocols.gas_constants(foam, s)
    dm = protocols.d_m(foam, s)

    def numba_run():
        f = foam.copy()
        run = protocols.Run(f, frozen, None, None, "bench")
        t = time.perf_counter()
        run.run(n * dt, dt, shear_mode=1, rate=1.0)
        return (time.perf_counter() - t) / n

    def numpy_run():
        f = foam.copy()
        t = time.perf_counter()
        for _ in range(n):
            reference.step(f, gas_c, dt, 1.0, 1.0, 1.0, dm, True, dt)
        return (time.perf_counter() - t) / n

    numba_run()  # compile
    t_numba = statistics.median(numba_run() for _ in range(args.repeats))
    t_numpy = statistics.median(numpy_run() for _ in range(max(3, args.repeats // 2)))
    out = {
        "points": foam.n_points,
        "segments": foam.n_segments,
        "us_per_step_numba": 1e6 * t_numba,
        "us_per_step_numpy": 1e6 * t_numpy,
        "speedup": t_numpy / t_numba,
    }
    print(json.dumps(out) if args.json else "\n".join(f"{k:>18}: {v}" for k, v in out.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
