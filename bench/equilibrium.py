"""Benchmark of froth.kernel.minimize.equilibrate: speed and accuracy of equilibrium by Newton.

    python bench/equilibrium.py [--json] [--quick]

Cases (docs/equilibrium.md has the table):
  honeycomb  honeycomb(2, 2, area 0.09), quasi-static shear 0.004: G (derived 0.465302) and
             G/G0 with E_hat 0.5, 1 and D_m 0 (derived 5/3, 2); gas and exact pressure.
  relax30    voronoi 30 seed 1 area 0.03, relaxed by the dynamics (gas) to speed 1e-2, then Newton to
             a force residual 1e-10 (with the remeshing and T1s that asks for).
  shear100   voronoi 100 seed 1 area 0.03, relaxed the same way, then 100 quasi-static steps of
             strain 0.01, each converged to 1e-10: total time, Newton iterations, T1s.
Times are process CPU seconds (this machine is shared) and exclude numba compilation.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from froth.kernel import minimize, topology
from froth.kernel import protocols as dynamics
from froth.mesh import geometry
from froth.mesh.generate import honeycomb, voronoi
from froth.settings import Settings


def settle(foam, s, tol=1e-10, counts=None):
    """equilibrate until converged, remeshing and swapping between calls as the kernel's
    TOPOLOGY loop does; within one call a T1 that would undo one made earlier is blocked."""
    blocked: set[int] = set()
    gained: set[frozenset] = set()
    undo: set[int] = set()
    l_curve = dynamics.CURVE_FACTOR * s.l_min if s.curved_films else math.inf
    counts = counts if counts is not None else {}
    for key in ("iterations", "rounds", "t1"):
        counts.setdefault(key, 0)
    for _ in range(1000):
        r = minimize.equilibrate(foam, s, tol, blocked=blocked)
        counts["iterations"] += r["iterations"]
        counts["rounds"] += 1
        if r["status"] != "topology":
            return r
        topology.remesh(foam, s.l_min, s.l_max, l_curve)
        for f in topology.t1_candidates(foam, s.l_min):
            f = int(f)
            collapsed = (
                f in undo
                and topology.segment_lengths(foam, [foam.film_start[f]])[0]
                < minimize.COLLAPSE * s.l_min
            )
            if f in blocked and not collapsed:
                continue
            pair = frozenset((int(foam.film_left[f]), int(foam.film_right[f])))
            if topology.t1_blocked_reason(foam, f) is not None:
                blocked.add(f)
                continue
            if pair in gained and not collapsed:
                blocked.add(f)  # would undo a T1 of this call: keep the film (short)
                undo.add(f)
                continue
            blocked.discard(f)
            undo.discard(f)
            ev = topology.t1(foam, f, dynamics.T1_LENGTH_FACTOR * s.l_min)
            foam.t1_log.append(ev)
            gained.add(frozenset(ev.gained))
            counts["t1"] += 1
        topology.reduce_box(foam)
        topology.rewrap(foam)
    raise RuntimeError("the mesh kept changing")


def shear_affinely(foam, eps):
    F = np.array([[1.0, eps], [0.0, 1.0]])
    foam.pos = foam.pos @ F.T
    foam.periods = foam.periods @ F.T
    foam.strain += eps


def honeycomb_case(E, pressure, Dm=0.0, eps=0.004):
    s = Settings(E_hat=E, D_m=Dm, pressure=pressure)
    foam, _ = honeycomb(2, 2, area=0.09)
    topology.remesh(foam, s.l_min, s.l_max, dynamics.CURVE_FACTOR * s.l_min)
    settle(foam, s)
    before = geometry.stress(foam, E)["sxy"]
    shear_affinely(foam, eps)
    t = time.process_time()
    r = settle(foam, s)
    t = time.process_time() - t
    G = (geometry.stress(foam, E)["sxy"] - before) / eps
    return {"G": G, "status": r["status"], "residual": r["residual"], "seconds": t}


def near_rest(n):
    """The dynamics (gas pressure: under exact pressure `relax until` never settles, issue 7)
    to speed 1e-2: the topology a raw Voronoi foam coarsens to, near rest."""
    foam, _ = voronoi(n, seed=1, area=0.03)
    dynamics.relax(foam, Settings(E_hat=0.0, pressure="gas"), until=1e-2, method="speed")
    return foam


def relax_case(n, pressure):
    foam = near_rest(n)
    s = Settings(E_hat=0.0, pressure=pressure)
    counts: dict = {}
    t = time.process_time()
    r = settle(foam, s, counts=counts)
    t = time.process_time() - t
    return {"seconds": t, "status": r["status"], "residual": r["residual"], **counts}


def shear_case(n, pressure, steps, de=0.01):
    foam = near_rest(n)
    s = Settings(E_hat=0.0, pressure=pressure)
    settle(foam, s)
    counts: dict = {}
    worst = 0.0
    t = time.process_time()
    for _ in range(steps):
        shear_affinely(foam, de)
        r = settle(foam, s, counts=counts)
        if r["status"] != "converged":
            raise RuntimeError(f"step did not converge: {r}")
        worst = max(worst, r["residual"])
    t = time.process_time() - t
    out = {"seconds": t, "steps": steps, "worst_residual": worst, **counts}
    out["per_equilibrium"] = t / steps
    out["sxy_end"] = geometry.stress(foam, 0.0)["sxy"]
    if pressure == "exact":
        err = np.abs(geometry.bubble_areas(foam) - foam.target_area) / foam.target_area
        out["area_error"] = float(err.max())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON document")
    ap.add_argument("--quick", action="store_true", help="10 shear steps instead of 100")
    args = ap.parse_args()
    honeycomb_case(0.0, "gas")  # numba compilation (cached on disk after the first run)
    out: dict = {"honeycomb": {}, "relax30": {}, "shear100": {}}
    for pressure in ("gas", "exact"):
        g0 = honeycomb_case(0.0, pressure)
        row = {"G": g0["G"], "G_rel_error": g0["G"] / (0.5 * math.sqrt(math.sqrt(3) / 2)) - 1}
        for E in (0.5, 1.0):
            g = honeycomb_case(E, pressure)
            row[f"G/G0 E_hat={E}"] = g["G"] / g0["G"]
        row["seconds"] = g0["seconds"]
        out["honeycomb"][pressure] = row
        out["relax30"][pressure] = relax_case(30, pressure)
        out["shear100"][pressure] = shear_case(100, pressure, 10 if args.quick else 100)
    if args.json:
        print(json.dumps(out, indent=2))
        return
    for case, rows in out.items():
        for pressure, row in rows.items():
            items = ", ".join(
                f"{k} {v:.6g}" if isinstance(v, float) else f"{k} {v}" for k, v in row.items()
            )
            print(f"{case:10s} {pressure:6s} {items}")


if __name__ == "__main__":
    main()
