"""Slow rates meet the quasi-static limit: G at shear rates 0.01, 0.03, 0.1 against
the quasi-static G on the same foam.

    python bench/quasistatic_limit.py [--json] [--strain 0.4] [--rates 0.01 0.03 0.1]
                                      [--E-hat 0 1] [--seeds 1]

The foam: voronoi 30 seed S (default 1) area 0.09, relaxed by the dynamics for t = 1 (E_hat 0) and then
brought to rest (Newton, force residual 1e-10) with each case's E_hat. From that state:

  * quasi-static: `shear 0.004` steps (the affine strain, then the equilibrium by Newton to
    relax_tol) up to the strain, sigma_xy recorded after each;
  * at a rate: `shear STRAIN rate R` with the default integrator (rkc, accuracy 1e-3), the
    recorded series.

G is the least-squares slope of sigma_xy (normalised, Eq. 7 with the actual tensions) in the
paper's window 0.05 <= strain <= 0.35 (froth.analysis.modulus) for every protocol. Times are
wall seconds on a shared machine and exclude numba compilation (the cache is warm after a first
run). Not a test: the figures are in docs/archive/performance-log.md ("Slow rates meet the
quasi-static limit").
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from froth.analysis import modulus
from froth.kernel import protocols
from froth.mesh import geometry
from froth.mesh.generate import voronoi
from froth.settings import Settings

STEP = 0.004  # quasi-static strain step
WINDOW = (0.05, 0.35)


class Rows:
    def __init__(self):
        self.rows: list[dict] = []

    def row(self, r: dict) -> None:
        self.rows.append(r)


def start(E_hat: float, seed: int = 1):
    foam, _ = voronoi(30, seed=seed, area=0.09)
    protocols.relax(foam, Settings(E_hat=0.0, progress=False), time=1.0)
    s = Settings(E_hat=E_hat, progress=False)
    protocols.relax(foam, s, until=1e-10)
    foam.time, foam.strain = 0.0, 0.0
    foam.t1_log = []
    return foam, s


def quasi_static(foam, s, strain: float) -> dict:
    foam = foam.copy()
    t = time.perf_counter()
    x = [0.0]
    y = [geometry.stress(foam, s.E_hat)["sxy"]]
    for _ in range(int(round(strain / STEP))):
        protocols.shear(foam, s, STEP)
        x.append(foam.strain)
        y.append(geometry.stress(foam, s.E_hat)["sxy"])
    G, err = modulus(np.array(x), np.array(y), WINDOW)
    return {"G": G, "stderr": err, "t1": len(foam.t1_log), "wall_s": time.perf_counter() - t}


def at_rate(foam, s, strain: float, rate: float) -> dict:
    foam = foam.copy()
    rows = Rows()
    t = time.perf_counter()
    out = protocols.shear(foam, s, strain, rate=rate, recorder=rows)
    x = np.array([r["strain"] for r in rows.rows])
    y = np.array([r["sxy"] for r in rows.rows])
    G, err = modulus(x, y, WINDOW)
    return {
        "G": G,
        "stderr": err,
        "t1": len(foam.t1_log),
        "steps": out["steps"],
        "evaluations": out.get("evaluations", 0),
        "wall_s": time.perf_counter() - t,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON document")
    ap.add_argument("--strain", type=float, default=0.4)
    ap.add_argument("--rates", type=float, nargs="+", default=[0.01, 0.03, 0.1])
    ap.add_argument("--E-hat", type=float, nargs="+", default=[0.0, 1.0], dest="E_hats")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    args = ap.parse_args()
    results = []
    for seed in args.seeds:
        for E in args.E_hats:
            foam, s = start(E, seed)
            qs = quasi_static(foam, s, args.strain)
            case = {"seed": seed, "E_hat": E}
            results.append({**case, "protocol": "quasi-static", **qs})
            print(f"# seed {seed} E_hat {E:g} quasi-static: G = {qs['G']:.4f}", flush=True)
            for r in args.rates:
                res = at_rate(foam, s, args.strain, r)
                res["G/G_qs - 1"] = res["G"] / qs["G"] - 1.0
                results.append({**case, "protocol": f"rate {r:g}", **res})
                print(f"# seed {seed} E_hat {E:g} rate {r:g}: G = {res['G']:.4f}", flush=True)
            # the two slowest rates' line, extrapolated to rate 0, against the quasi-static G
            slow = sorted(args.rates)[:2]
            if len(slow) == 2:
                g = [next(x["G"] for x in results[-len(args.rates):] if x["protocol"] == f"rate {r:g}")
                     for r in slow]  # fmt: skip
                g0 = g[0] - (g[1] - g[0]) / (slow[1] - slow[0]) * slow[0]
                results.append(
                    {**case, "protocol": "rate -> 0 (line through the two slowest)", "G": g0,
                     "stderr": float("nan"), "G/G_qs - 1": g0 / qs["G"] - 1.0, "t1": qs["t1"],
                     "wall_s": 0.0}
                )  # fmt: skip
    if args.json:
        print(json.dumps(results, indent=1))
        return
    print("| seed | E_hat | protocol | G | stderr | G / G_qs - 1 | T1s | wall s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in results:
        rel = r.get("G/G_qs - 1")
        err = "" if r["stderr"] != r["stderr"] else f"{r['stderr']:.4f}"
        print(
            f"| {r['seed']} | {r['E_hat']:g} | {r['protocol']} | {r['G']:.4f} | {err} | "
            f"{'' if rel is None else f'{rel:+.3f}'} | {r['t1']} | {r['wall_s']:.1f} |"
        )


if __name__ == "__main__":
    main()
