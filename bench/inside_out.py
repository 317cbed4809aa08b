"""Benchmark: what the inside-out check costs (froth.kernel.run.Run._check_inside_out): the
copy of the foam kept at each kernel call's start (``Run._keep_start``) and the areas checked
at each call's end, as fractions of the run's wall time in the same run (docs/coarsening.md).

    python bench/inside_out.py coarsening    # voronoi 10000 seed 1 area 0.09, E_hat 0,
                                             # diffusion 0.1, relax 0.2
    python bench/inside_out.py shear         # voronoi 1000 seed 1, shear 0.3 rate 1

Both through the Session a script runs in, default settings but those named; the numba
kernels compiled first by a warm-up (``voronoi 30``, a short relax with diffusion).
"""

from __future__ import annotations

import argparse
import io
import time

from froth.interp.session import Session
from froth.kernel.run import Run

SCENES = {
    "coarsening": (
        "voronoi 10000 seed 1 area 0.09\nset E_hat 0\nset diffusion 0.1\n",
        "relax 0.2\n",
    ),
    "shear": ("voronoi 1000 seed 1\n", "shear 0.3 rate 1\n"),
}

spent = {"keep": 0.0, "check": 0.0, "calls": 0}


def timed(name, fn):
    def wrapper(self, *a, **k):
        t0 = time.perf_counter()
        try:
            return fn(self, *a, **k)
        finally:
            spent[name] += time.perf_counter() - t0
            if name == "check":
                spent["calls"] += 1

    return wrapper


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scene", choices=sorted(SCENES))
    args = ap.parse_args()
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 30 seed 1\nset diffusion 0.1\nrelax 0.01\n")
    s.close()
    setup, run = SCENES[args.scene]
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\n" + setup)
    Run._keep_start = timed("keep", Run._keep_start)
    Run._check_inside_out = timed("check", Run._check_inside_out)
    t0 = time.perf_counter()
    s.run(run)
    wall = time.perf_counter() - t0
    # (the check's time includes the copies it keeps after a call: the check alone is the
    # difference, up to the one copy at the run's start)
    print(
        f"{args.scene}: {s.foam.n_bubbles} bubbles, {s.foam.n_points} points at the end; "
        f"wall {wall:.2f} s, {spent['calls']} kernel calls; copies {spent['keep']:.3f} s "
        f"({100 * spent['keep'] / wall:.2f}%), check with its copies {spent['check']:.3f} s "
        f"({100 * spent['check'] / wall:.2f}%)"
    )
    s.close()


if __name__ == "__main__":
    main()
