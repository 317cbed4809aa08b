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

from froth.kernel import protocols, topology
from froth.mesh import geometry
from froth.mesh.generate import honeycomb, voronoi
from froth.settings import Settings


def settle(foam, s, tol=1e-10, counts=None):
    """froth.kernel.protocols.settle: equilibrate, fixing the mesh when it asks."""
    return protocols.settle(foam, s, tol, counts=counts)


def shear_affinely(foam, eps):
    F = np.array([[1.0, eps], [0.0, 1.0]])
    foam.pos = foam.pos @ F.T
    foam.periods = foam.periods @ F.T
    foam.strain += eps


def honeycomb_case(E, pressure, Dm=0.0, eps=0.004):
    s = Settings(E_hat=E, D_m=Dm, pressure=pressure)
    foam, _ = honeycomb(2, 2, area=0.09)
    topology.remesh(foam, s.l_min, s.l_max, protocols.CURVE_FACTOR * s.l_min)
    settle(foam, s)
    before = geometry.stress(foam, E)["sxy"]
    shear_affinely(foam, eps)
    t = time.process_time()
    r = settle(foam, s)
    t = time.process_time() - t
    G = (geometry.stress(foam, E)["sxy"] - before) / eps
    return {"G": G, "status": r["status"], "residual": r["residual"], "seconds": t}


def near_rest(n):
    """The dynamics (gas pressure: under exact pressure the explicit `relax until` never settles)
    to speed 1e-2: the topology a raw Voronoi foam coarsens to, near rest."""
    foam, _ = voronoi(n, seed=1, area=0.03)
    protocols.relax(foam, Settings(E_hat=0.0, pressure="gas"), until=1e-2, method="speed")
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
