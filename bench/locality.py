"""Benchmark: the cost of one evaluation per point as the foam grows (docs/performance-history.md,
"Locality and 100,000 bubbles").

For each size N: `voronoi N seed 1 area 0.09` and `relax WARM` (0.01: the Voronoi transient,
the first splits and T1s), then `relax T` of copies of that foam, as a user runs it (a Session,
default settings), REPS times; the figure is the relax's wall time / (evaluations x points),
in microseconds, median of the repeats (with the range), and the same of the kernel alone
(``rkc.run_rkc``'s own wall time: its evaluations and the remeshes and T1s it makes, not the
Python upkeep between its calls, whose T1s cost O(N) each: docs/performance.md).

    python bench/locality.py                       # N = 320, 3,200, 32,000
    python bench/locality.py --big                 # and 100,000 (minutes: the transient)
    python bench/locality.py --sizes 320,3200 --json
    python bench/locality.py --compare             # the point orders against each other
    python bench/locality.py --t1 --sizes 10000,100000   # ms per T1 in Python (O(N) each)
    python bench/locality.py --big --set l_min=0.005 --warm 0.001 --T 0.0005
    python bench/locality.py --rhs --big --json    # one evaluation alone, by pass and numbering

``--compare`` times the same warm foam with its points numbered four ways and kept so
(froth.mesh.order.keep_order off): ``film`` (film order, vertices first: froth's default),
``interleaved`` (film order with each vertex where its first film reaches it), ``as-left``
(as the warm relax's remeshes left them), ``hilbert`` (a Hilbert curve over
the wrapped positions), ``random``, and ``spatial-ids``: films and bubbles renumbered along
a Hilbert curve, then points in film order (a measurement of what an id map would buy: froth
itself keeps film and bubble ids). Run with a froth before froth.mesh.order (main's
PYTHONPATH) it times the default only: the A/B of the whole change.

``--rhs`` times the evaluation alone, ``ode.rhs`` (RKC's right-hand side at the default
settings: the pressures held), on the foam after ``relax 0.0002`` (its first remesh: films of
several segments), with nothing else of a run around it: the minimum CPU time of a call over
five rounds of calls, per point, in the four numberings above that froth can hold or could
(film order, the default; spatial-ids; hilbert; random), and, for the default, by the rhs's
passes: the segment vectors (``areas.segments``, a gather of the points through
``seg_a``/``seg_b``), Eq. 6 and the tension vectors (``ode.tensions``: one pass in segment
order, nothing gathered), the pressure jumps (``ode.jumps``) and the rest (the call less
those: the points' loops, interior points in film order and vertices gathering their end
segments, with the call's own overhead).
"""

from __future__ import annotations

import argparse
import io
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.append(str(Path(__file__).resolve().parent.parent))  # (PYTHONPATH first: an A/B)

import froth  # noqa: E402

try:
    from froth.mesh import order  # noqa: E402
except ImportError:  # a froth before froth.mesh.order (the A/B against main): the default only
    order = None

SIZES = (320, 3200, 32000)
BIG = 100000


SETTINGS: list[str] = []  # `set NAME VALUE` lines for every session (--set)


def _session() -> froth.Session:
    s = froth.Session(json=True, out=io.StringIO(), err=io.StringIO())
    for line in SETTINGS:
        s.run(line)
    return s


def warm_foam(n: int, warm: float) -> tuple[froth.Foam, dict]:
    s = _session()
    t = time.perf_counter()
    s.run(f"voronoi {n} seed 1 area 0.09")
    t_gen = time.perf_counter() - t
    t = time.perf_counter()
    r = s.run(f"relax {warm}")[0]
    return s.foam.copy(), {"voronoi_s": t_gen, "warm_s": time.perf_counter() - t, "warm": r}


class _KernelClock:
    """Wall time and evaluations inside ``rkc.run_rkc`` (the numba kernel: its evaluations,
    and the remeshes and T1s it makes itself), without the Python around it."""

    def __init__(self):
        self.seconds = 0.0
        self.evals = 0

    def __enter__(self):
        from froth.kernel import rkc

        self.rkc, self.inner = rkc, rkc.run_rkc

        def timed(*args):
            t = time.perf_counter()
            out = self.inner(*args)
            self.seconds += time.perf_counter() - t
            self.evals += int(out[1])
            return out

        rkc.run_rkc = timed
        return self

    def __exit__(self, *exc):
        self.rkc.run_rkc = self.inner


def per_point(foam: froth.Foam, T: float) -> tuple[float, float, dict]:
    """µs per point per evaluation of `relax T` of a copy of ``foam``: of the command's wall
    time, and of the kernel's own."""
    s = _session()
    f = foam.copy()
    s.set_foam(f)
    P = f.n_points
    with _KernelClock() as k:
        r = s.run(f"relax {T}")[0]
    wall = 1e6 * r["wall_time"] / (r["evaluations"] * P)
    return wall, 1e6 * k.seconds / (max(k.evals, 1) * P), r


def spatial_ids(foam: froth.Foam) -> froth.Foam:
    """A copy of ``foam`` with its films and bubbles renumbered along a Hilbert curve (of
    each film's first point, each bubble's first film's), then its points in film order: what
    a map from user ids to internal order would buy. A measurement only (film[j] and bubble[i]
    change meaning): froth keeps film and bubble ids."""
    f = foam.copy()
    key = order.hilbert_keys(order.fractional(f))
    fs = f.film_start
    fperm = np.argsort(key[f.seg_a[fs[:-1]]], kind="stable")
    finv = np.argsort(fperm)
    counts = np.diff(fs)[fperm]
    start = np.zeros(len(fs), dtype=np.int64)
    np.cumsum(counts, out=start[1:])
    seg = np.repeat(fs[:-1][fperm] - start[:-1], counts) + np.arange(start[-1])
    f.seg_a, f.seg_b = f.seg_a[seg], f.seg_b[seg]
    f.seg_wrap, f.seg_mass = f.seg_wrap[seg], f.seg_mass[seg]
    f.film_start, f.film_tension = start, f.film_tension[fperm]
    bs = f.bubble_start
    first_film = f.bubble_film[bs[:-1]]
    bperm = np.argsort(key[foam.seg_a[fs[first_film]]], kind="stable")
    binv = np.argsort(bperm)
    left, right = f.film_left[fperm], f.film_right[fperm]
    f.film_left = np.where(left >= 0, binv[np.maximum(left, 0)], -1)
    f.film_right = np.where(right >= 0, binv[np.maximum(right, 0)], -1)
    sides = np.diff(bs)[bperm]
    bstart = np.zeros(len(bs), dtype=np.int64)
    np.cumsum(sides, out=bstart[1:])
    loop = np.repeat(bs[:-1][bperm] - bstart[:-1], sides) + np.arange(bstart[-1])
    f.bubble_film, f.bubble_sign = finv[f.bubble_film[loop]], f.bubble_sign[loop]
    f.bubble_start, f.target_area = bstart, f.target_area[bperm]
    order.reorder_points(f, order.film_order(f))
    return f


def _cpu_min(f, args, calls: int, rounds: int = 5) -> float:
    """The least CPU seconds of one call of f(*args), over ``rounds`` rounds of ``calls``."""
    f(*args)
    best = float("inf")
    for _ in range(rounds):
        c = time.process_time()
        for _ in range(calls):
            f(*args)
        best = min(best, (time.process_time() - c) / calls)
    return best


def rhs_cost(n: int) -> dict:
    """ns per point of one ``ode.rhs`` on `voronoi n seed 1 area 0.09` after `relax 0.0002`:
    in each numbering, and by pass in the default one."""
    from kernel_inputs import kernel_inputs

    from froth.kernel import ode

    s = _session()
    s.run(f"voronoi {n} seed 1 area 0.09")
    s.run("relax 0.0002")
    base = s.foam.copy()
    row = {"n": n, "points": base.n_points, "segments": base.n_segments}
    calls = max(3, int(6e6 / base.n_points))
    kept = ("film", "spatial-ids", "hilbert", "random")  # (--compare's, less two)
    numberings = {k: v for k, v in orders(base).items() if k in kept}
    keep = order.DISORDER
    order.DISORDER = float("inf")  # (the numbering given is kept)
    try:
        for name, fn in numberings.items():
            if fn == "spatial-ids":
                f = spatial_ids(base)
            else:
                f = base.copy()
                order.reorder_points(f, fn(f))
            mesh, prm, w, stage = kernel_inputs(f, s.settings)
            P = f.n_points
            row["points"], row["segments"] = P, f.n_segments  # (after _topology's remesh)
            pos, mass, per = f.pos, f.seg_mass, f.periods
            rhs = (mesh, prm, 0.0, pos, mass, per, w, stage[0], stage[1], None)
            row[name] = round(1e9 * _cpu_min(ode.rhs, rhs, calls) / P, 2)
            if name != "film":
                continue
            g = w.seg
            parts = {
                "segments": (ode.segments, (pos, mesh.seg_a, mesh.seg_b, mesh.seg_wrap, per,
                             g.dx, g.dy, g.ln)),
                "tensions": (ode.tensions, (mass, g.ln, mesh.seg_gamma0, prm.E_hat,
                             prm.E_hat > 0.0, g.dx, g.dy, g.gam, g.tx, g.ty, g.cs)),
                "jumps": (ode.jumps, (w.bub.pres, mesh.seg_left, mesh.seg_right, prm.p_out,
                          True, g.cs)),
            }  # fmt: skip
            cost = {k: 1e9 * _cpu_min(fn_, a, calls) / P for k, (fn_, a) in parts.items()}
            cost["the rest (points' loops)"] = row["film"] - sum(cost.values())
            row["film_parts"] = {k: round(v, 2) for k, v in cost.items()}
    finally:
        order.DISORDER = keep
    return row


def orders(foam: froth.Foam) -> dict:
    rng = np.random.default_rng(0)
    return {
        "film": order.film_order,
        "interleaved": lambda f: order.first_reached(np.stack([f.seg_a, f.seg_b], 1), f.n_points),
        "as-left": None,
        "hilbert": order.hilbert_order,
        "random": lambda f: rng.permutation(f.n_points),
        "spatial-ids": "spatial-ids",
    }


def measure(n: int, args) -> dict:
    foam, info = warm_foam(n, args.warm)
    row = {
        "n": n,
        "points": foam.n_points,
        "segments": foam.n_segments,
        "voronoi_s": round(info["voronoi_s"], 3),
        "warm_relax_s": round(info["warm_s"], 2),
    }
    variants = orders(foam) if args.compare and order else {"default": "default"}
    foams = {}
    for name, fn in variants.items():
        f = foam.copy()
        if fn == "spatial-ids":
            f = spatial_ids(foam)
        elif fn not in (None, "default"):
            order.reorder_points(f, fn(f))
        foams[name] = f
    times = {name: [] for name in variants}
    kernel = {name: [] for name in variants}
    evals = {}
    keep = order.DISORDER if order else None
    for _ in range(args.reps):  # rounds of every variant in turn: a loaded machine's drift
        for name, fn in variants.items():  # falls on all of them alike
            if fn != "default":
                order.DISORDER = float("inf")  # keep the order given
            try:
                us, us_kernel, r = per_point(foams[name], args.T)
            finally:
                if order:
                    order.DISORDER = keep
            times[name].append(us)
            kernel[name].append(us_kernel)
            evals[name] = r["evaluations"]
    for name in variants:
        t, k = times[name], kernel[name]
        row[name] = {
            "us_per_point_eval": round(statistics.median(t), 4),
            "range": [round(min(t), 4), round(max(t), 4)],
            "kernel_us_per_point_eval": round(statistics.median(k), 4),
            "kernel_range": [round(min(k), 4), round(max(k), 4)],
            "evaluations": evals[name],
        }
        if order:
            row[name]["disorder"] = round(order.disorder(foams[name]), 3)
    return row


def t1_cost(n: int) -> dict:
    """ms per ``topology.t1`` (the Python T1 of ``protocols.swap_short_films``) on the 30
    shortest films of a fresh `voronoi n` that can swap, and of the checks and copies in it."""
    from froth.kernel import topology
    from froth.mesh import generate

    foam, _ = generate.voronoi(n, seed=1, area=0.09)
    d = foam.seg_vectors()
    short = np.argsort(np.hypot(d[:, 0], d[:, 1]))[:400]
    films = [int(f) for f in short if topology.t1_blocked_reason(foam, int(f)) is None][:30]
    t = time.perf_counter()
    for f in films:
        topology.t1_blocked_reason(foam, f)
    check = (time.perf_counter() - t) / len(films)
    arrays = ("pos", "seg_a", "seg_b", "seg_wrap", "seg_mass", "film_left", "film_right")
    t = time.perf_counter()
    for _ in films:
        [getattr(foam, name).copy() for name in arrays]
    copies = (time.perf_counter() - t) / len(films)
    done, t = 0, time.perf_counter()
    for f in films:
        if topology.t1_blocked_reason(foam, f) is None:  # (an earlier swap may block it)
            topology.t1(foam, f, 1.1 * 0.021)
            done += 1
    swap = (time.perf_counter() - t) / max(done, 1)
    return {
        "n": n,
        "points": foam.n_points,
        "ms_per_t1": round(1e3 * swap, 3),
        "ms_per_check": round(1e3 * check, 3),
        "ms_copies": round(1e3 * copies, 3),
        "t1s": done,
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", default=",".join(str(n) for n in SIZES))
    p.add_argument("--big", action="store_true", help=f"also N = {BIG:,}")
    p.add_argument("--compare", action="store_true", help="the point orders side by side")
    p.add_argument("--warm", type=float, default=0.01, help="relax time before measuring")
    p.add_argument("--T", type=float, default=0.005, help="the measured relax time")
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--json", action="store_true")
    p.add_argument("--t1", action="store_true", help="the cost of one Python T1 instead")
    p.add_argument("--rhs", action="store_true", help="one evaluation alone (ns per point)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a setting for every run (e.g. l_min=0.005: fewer T1s, so the large foams' "
        "transient is not all Python T1s)",
    )
    args = p.parse_args(argv)
    SETTINGS[:] = [f"set {kv.replace('=', ' ', 1)}" for kv in args.set]
    sizes = [int(x) for x in args.sizes.split(",") if x]
    if args.big:
        sizes.append(BIG)
    if args.t1:
        for n in sizes:
            print(json.dumps(t1_cost(n)), flush=True)
        return 0
    if args.rhs:
        rows = []
        for n in sizes:
            rows.append(rhs_cost(n))
            print(json.dumps(rows[-1]) if args.json else rows[-1], flush=True)
        least = min(r["film"] for r in rows)
        ratios = {r["n"]: round(r["film"] / least, 3) for r in rows}
        print(json.dumps({"ratio_to_least": ratios}) if args.json else f"ratios: {ratios}")
        return 0
    rows = []
    for n in sizes:
        row = measure(n, args)
        rows.append(row)
        if args.json:
            print(json.dumps(row), flush=True)
        else:
            cells = "  ".join(
                f"{k} {v['us_per_point_eval']:.4f} µs ({v['range'][0]:.4f}-{v['range'][1]:.4f}),"
                f" kernel {v['kernel_us_per_point_eval']:.4f} µs"
                for k, v in row.items()
                if isinstance(v, dict)
            )
            print(
                f"N={n:>6}  points {row['points']:>7}  voronoi {row['voronoi_s']:.2f} s  "
                f"warm relax {row['warm_relax_s']:.1f} s  {cells}",
                flush=True,
            )
    first = rows[0]
    key = "film" if args.compare and order else "default"
    if len(rows) > 1:
        ratios = {
            col: {r["n"]: round(r[key][col] / first[key][col], 3) for r in rows}
            for col in ("us_per_point_eval", "kernel_us_per_point_eval")
        }
        text = json.dumps({"ratio_to_smallest": ratios}) if args.json else f"ratios: {ratios}"
        print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
