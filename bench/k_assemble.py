"""Benchmark: what the gas pressures' matrix K costs to assemble, against one evaluation.

    python bench/k_assemble.py --start foam10000.froth          # CPU a call, and a point
    python bench/k_assemble.py --start foam1000.froth --reps 50 --json

On the foam of a datafile (as ``froth run`` loads it, default settings), in the kernel's own
work arrays: ``pressures.k_assemble`` (K from the segments and mobilities of the state),
``pressures.gas_start`` without K, and one ``ode.rhs``, each called ``--reps`` times after one
call to warm it, by the process CPU clock. Also how far apart in bubble index the left
bubbles of consecutive films are (the films follow space, ``froth.mesh.order``; K's rows are
written in film order): near nb / 3 for bubbles numbered in no order in space.
"""

from __future__ import annotations

import argparse
import io
import json
import sys
import time

import numpy as np
from kernel_inputs import kernel_inputs

from froth.interp.session import Session
from froth.kernel import ode, pressures, work


def _timed(fn, reps: int) -> float:
    """CPU seconds a call of ``fn`` (after one call to warm it)."""
    fn()
    c = time.process_time()
    for _ in range(reps):
        fn()
    return (time.process_time() - c) / reps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--start", required=True, help="a datafile (a relaxed foam)")
    ap.add_argument("--reps", type=int, default=30)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.settings.progress = False
    s.load(args.start)
    foam = s.foam
    mesh, prm, w, stage = kernel_inputs(foam, s.settings, np.zeros(foam.n_bubbles), False)
    drag = ode.mobility_kind(mesh, prm)
    pos, mass, box = foam.pos.copy(), foam.seg_mass.copy(), foam.periods.copy()
    P, S, nb = len(pos), len(mass), len(mesh.bubble_start) - 1
    degree, k_width = work.sizes(mesh, P, S, nb, np.empty(P, np.int64))
    f0x, f0m = stage[0], stage[1]
    ode.rhs(mesh, prm, 0.0, pos, mass, box, w, f0x, f0m)
    pressures.gas_start(mesh, prm, 0.0, pos, w, f0x, False)
    t_k = _timed(
        lambda: pressures.k_assemble(mesh, w.seg.dx0, w.seg.dy0, w.pt.mob0, w.pt.mobt0, drag, w),
        args.reps,
    )
    t_start = _timed(lambda: pressures.gas_start(mesh, prm, 0.0, pos, w, f0x, False), args.reps)
    t_rhs = _timed(lambda: ode.rhs(mesh, prm, 0.0, pos, mass, box, w, f0x, f0m), args.reps)
    left = mesh.seg_left[mesh.film_start[:-1]]
    row = {
        "bubbles": nb,
        "points": P,
        "k_width": k_width,
        "k_assemble_us": 1e6 * t_k,
        "gas_start_without_k_us": 1e6 * t_start,
        "rhs_us": 1e6 * t_rhs,
        "k_assemble_ns_per_point": 1e9 * t_k / P,
        "rhs_ns_per_point": 1e9 * t_rhs / P,
        "film_left_step": float(np.mean(np.abs(np.diff(left)))),
    }
    if args.json:
        print(json.dumps(row))
    else:
        for key, value in row.items():
            print(f"{key:26s} {value:.1f}" if isinstance(value, float) else f"{key:26s} {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
