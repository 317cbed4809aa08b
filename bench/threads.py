"""Benchmark: one large run on 1 and 2 threads (docs/performance.md, "Two cores").

    python bench/threads.py                      # foam10k.froth, shear 0.3 rate 1, 3 repeats
    python bench/threads.py --start foam10k.froth --command "shear 0.3 rate 1" --json

The foam (made once if ``--start`` does not exist: ``voronoi 10000 seed 1 area 0.09``,
``relax 0.5``, dumped there) is loaded fresh for each run, and the command run with
``set threads 1`` and ``set threads 2`` in turn (1, 2, 1, 2, ...: the machine's load drifts
over minutes, so the two counts share it), after one warm-up run of each that compiles the
kernels; the wall time of each run, the medians and their ratio are printed with the load
average before and after (the machine is shared: the ratio is only as good as the load
lets it be). Each run's dump is compared too: the bits must not depend on the threads.

``--evaluations N`` times the kernels alone on the loaded foam, N calls each: the serial
``ode.rhs`` and a 7-stage ``chebyshev.rkc_step`` (N / 7 calls) on 1 thread, and
``parallel.par_rhs`` and ``parallel.par_step`` on 1 and 2 threads (``--parts``: each of
par_rhs's parallel regions and a stage update too), with the minimum and median wall time
and the minimum CPU time of each, and two ratios: the parallel kernel on 1 thread over the
serial one (CPU minima: what a loaded machine inflates least) and the serial kernel's wall
over the parallel one's on 2 threads (minima: the nearest a loaded machine comes to a quiet
one's figure, and only that when another job leaves a core free).
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numba

from froth.interp.session import Session


def _session(threads: int) -> Session:
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.settings.progress = False
    s.settings.set("threads", threads)
    return s


def _foam(path: Path, bubbles: int) -> None:
    """The relaxed foam the runs start from, dumped to ``path``."""
    s = _session(0)
    s.run(f"voronoi {bubbles} seed 1 area 0.09")
    s.run("relax 0.5")
    s.run(f'dump "{path}"')


def _one(start: Path, command: str, threads: int, folder: Path) -> tuple[float, str]:
    """(wall seconds of ``command``, sha1 of the dump after it) at ``threads``."""
    s = _session(threads)
    s.run(f'load "{start}"')
    t = time.perf_counter()
    s.run(command)
    wall = time.perf_counter() - t
    out = folder / f"after_{threads}.froth"
    s.run(f'dump "{out}"')
    return wall, hashlib.sha1(out.read_bytes()).hexdigest()


def _timed(f, args, n: int) -> tuple[float, float, float]:
    """(minimum, median, minimum CPU) of n calls of f(*args), in seconds, after one that
    compiles (or loads) it. The CPU time (the process's, every thread's) is what a loaded
    machine leaves honest: a call put aside by the scheduler loses wall time, not CPU."""
    f(*args)
    times = []
    cpus = []
    for _ in range(n):
        c = time.process_time()
        t = time.perf_counter()
        f(*args)
        times.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
    return min(times), statistics.median(times), min(cpus)


def _evaluations(start: Path, n: int, parts: bool = False) -> dict:
    """On the foam of ``start``, n times at each thread count: {name: (min, median)} in
    seconds of the serial rhs and one 7-stage serial RKC step (at 1 thread), and of par_rhs
    and par_step at 1 and 2 threads; with ``parts``, par_rhs's parallel regions alone too."""
    import numpy as np
    from kernel_inputs import kernel_inputs

    from froth.kernel import chebyshev, ode, parallel

    s = _session(1)
    foam = s.load(str(start))
    mesh, prm, w, stage = kernel_inputs(foam, s.settings)
    P = foam.n_points
    pos, mass, periods = foam.pos, foam.seg_mass, foam.periods
    args = (mesh, prm, 0.0, pos, mass, periods, w, stage[0], stage[1])
    # a step of 7 stages and h = 1e-4 (its result is not used: only its cost)
    step = (mesh, prm, pos, mass, (periods.copy(), 0.0), 0.0, 1e-4, 7, w, stage, np.empty((2, 2)))
    top = np.zeros(2 * parallel.CHUNKS)
    pairwise = parallel._pairwise(mesh, prm)
    out = {}
    numba.set_num_threads(1)
    out["serial rhs"] = _timed(ode.rhs, args + (None,), n)
    out["serial rkc_step"] = _timed(chebyshev.rkc_step, step + (None,), max(1, n // 7))
    for threads in (1, 2):
        numba.set_num_threads(threads)
        out[f"par_rhs {threads}"] = _timed(parallel.par_rhs, args, n)
        out[f"par_step {threads}"] = _timed(parallel.par_step, step, max(1, n // 7))
        if parts:
            seg = (mesh, prm, pos, mass, periods, w, True)
            pts = (mesh, prm, pos, 1.0, w, stage[0], stage[1], top, pairwise)
            out[f"_segments {threads}"] = _timed(parallel._segments, seg, n)
            out[f"_points {threads}"] = _timed(parallel._points, pts, n)
            flat = tuple(a.reshape(-1) for a in stage)
            flags = np.empty(parallel.CHUNKS, np.bool_)
            comb = (pos.reshape(-1), mass, (0.5, 0.3, 1e-6, 0.1), flat, flags)
            out[f"_combine {threads}"] = _timed(parallel._combine, comb, n)
    out["step ok"] = bool(chebyshev.rkc_step(*step, None)) and bool(parallel.par_step(*step))
    out["points"] = P
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--start", default="foam10k.froth")
    ap.add_argument("--bubbles", type=int, default=10000, help="the foam made if --start is absent")
    ap.add_argument("--command", default="shear 0.3 rate 1")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--evaluations", type=int, default=0, help="time par_rhs alone N times")
    ap.add_argument("--parts", action="store_true", help="with --evaluations: each region too")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    start = Path(args.start).resolve()
    if not start.exists():
        _foam(start, args.bubbles)
    if args.evaluations:
        load_before = os.getloadavg()
        ev = _evaluations(start, args.evaluations, args.parts)
        ev["load_before"], ev["load_after"] = load_before, os.getloadavg()
        for k, serial in (("rhs", "serial rhs"), ("step", "serial rkc_step")):
            # the parallel kernel on 1 thread against the serial one, by CPU minima; on 2
            # threads, the serial kernel's wall over the parallel one's (minima)
            ev[f"par_{k} on 1 thread / serial, CPU"] = ev[f"par_{k} 1"][2] / ev[serial][2]
            ev[f"speed-up of par_{k} on 2 threads, wall"] = ev[serial][0] / ev[f"par_{k} 2"][0]
        if args.json:
            print(json.dumps(ev))
        else:
            for k, v in ev.items():
                if isinstance(v, tuple):
                    print(
                        f"  {k:22s} min {v[0] * 1e3:8.3f} ms, median {v[1] * 1e3:8.3f} ms, "
                        f"min CPU {v[2] * 1e3:8.3f} ms"
                    )
                else:
                    print(f"  {k}: {v}")
        return 0
    folder = Path(tempfile.mkdtemp(prefix="froth-threads-"))
    load_before = os.getloadavg()
    for threads in (1, 2):  # warm-up: compile (or load) the kernels
        _one(start, "shear 0.001 rate 1", threads, folder)
    walls: dict[int, list[float]] = {1: [], 2: []}
    digests: set[str] = set()
    for _ in range(args.repeats):
        for threads in (1, 2):
            wall, digest = _one(start, args.command, threads, folder)
            walls[threads].append(wall)
            digests.add(digest)
    load_after = os.getloadavg()
    med = {k: statistics.median(v) for k, v in walls.items()}
    row = {
        "start": str(start),
        "command": args.command,
        "walls_s": walls,
        "median_s": med,
        "ratio": med[1] / med[2],
        "same_bits": len(digests) == 1,
        "load_before": load_before,
        "load_after": load_after,
        "cores": os.cpu_count(),
        "threading_layer": numba.threading_layer(),
    }
    if args.json:
        print(json.dumps(row))
    else:
        print(f"{args.command} from {start.name}: 1 thread {med[1]:.2f} s, 2 threads "
              f"{med[2]:.2f} s (medians of {args.repeats}): {row['ratio']:.2f}x; "
              f"same bits: {row['same_bits']}")  # fmt: skip
        print(f"  runs: {walls}; load average {load_before} before, {load_after} after; "
              f"numba's threading layer {row['threading_layer']}")  # fmt: skip
    return 0 if row["same_bits"] else 1


if __name__ == "__main__":
    sys.exit(main())
