"""Figs. 4-5 of Zaccagnino & Cox (2020): stress-strain at rate 1 with the actual tensions
(solid) and with uniform tension gamma_av (dashed), varying E_hat (Fig. 4a-c, mu_hat = 1) and
mu_hat (Fig. 5d-f, E_hat = 1).

    python scripts/paper/fig4_5.py                # full size: n = 320, strain 5, 1 seed
    python scripts/paper/fig4_5.py --seeds 3      # averaged over seeds
    python scripts/paper/fig4_5.py --quick        # n = 60, strain 2

Writes OUT/summary_fig4_5.csv and the figure (docs/img/fig4_5.png, or OUT/ with --quick), and
prints a JSON summary: per variant gamma_av, the actual-minus-uniform stress gap before the
overshoot and on the plateau, G, sigma_M, sigma_Y.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np
from matplotlib.figure import Figure

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import common  # noqa: E402
import recipes  # noqa: E402
import variants as V  # noqa: E402


def gaps(series: dict, strain_M: float, after: float) -> dict:
    """The actual-minus-uniform stress gap before sigma_M and on the plateau, with the uniform
    tension read two ways (docs/paper.md): gamma_av (froth's sxy_uniform) and gamma_eq = 1
    (sxy_uniform / gamma_av, the film geometry alone)."""
    eps = series["strain"]
    gap = series["sxy"] - series["sxy_uniform"]
    gap1 = series["sxy"] - series["sxy_uniform"] / series["gamma_av"]
    pre = eps <= strain_M
    post = eps > after

    def mean(x, where):
        return float(np.mean(x[where])) if where.any() else float("nan")

    return {
        "gap_pre_M": mean(gap, pre),
        "gap_plateau": mean(gap, post),
        "gap1_pre_M": mean(gap1, pre),
        "gap1_plateau": mean(gap1, post),
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("out", nargs="?", default="out/fig4_5")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--seeds", type=int, default=1)
    recipes.add_arguments(p, "s3")
    common.add_jobs_argument(p)
    a = p.parse_args(argv)
    V.RECIPE, V.RELAX = a.recipe, a.relax
    n, strain = (60, 2.0) if a.quick else (common.PAPER_N, 5.0)
    seeds = list(range(1, a.seeds + 1))
    cases = [(E, 1.0) for E in V.E_VALUES] + [(1.0, mu) for mu in V.MU_VALUES if mu != 1.0]
    rows, curves = [], {}
    V.prefetch([(E, mu, 1.0, k) for E, mu in cases for k in seeds], strain, n, a.out, a.jobs)
    for E, mu in cases:
        res = V.averaged(E, mu, 1.0, strain, n, seeds, a.out, tag="fig4_5")
        m = res["mean"]
        first = res["runs"][0]
        per_seed = [
            gaps(r["series"], r["metrics"]["strain_M"], r["metrics"]["yield_after"])
            for r in res["runs"]
        ]
        g = {k: float(np.mean([x[k] for x in per_seed])) for k in per_seed[0]}
        g.update({k + "_sd": common.mean_std(x[k] for x in per_seed)[1] for k in per_seed[0]})
        row = {
            "E_hat": E,
            "mu_hat": mu,
            "gamma_av": m["gamma_av"],
            "gamma_av_plateau": m["gamma_av_plateau"],
            "G": m["G"],
            "G_uniform": m["G_uniform"],
            "sigma_M": m["sigma_M"],
            "sigma_M_uniform": m["sigma_M_uniform"],
            "sigma_Y": m["sigma_Y"],
            "sigma_Y_uniform": m["sigma_Y_uniform"],
            "t1_total": m["t1_total"],
            **g,
        }
        rows.append(row)
        curves[(E, mu)] = first["series"]
    common.write_csv(
        os.path.join(a.out, "summary_fig4_5.csv"), {k: [r[k] for r in rows] for k in rows[0]}
    )

    fig = Figure(figsize=(12, 6.5))
    for i, (E, mu) in enumerate([(E, 1.0) for E in V.E_VALUES] + [(1.0, mu) for mu in V.MU_VALUES]):
        ax = fig.add_subplot(2, 3, i + 1)
        s = curves[(E, mu)]
        ax.plot(s["strain"], s["sxy"], color="tab:blue", lw=1, label="actual tensions")
        ax.plot(s["strain"], s["sxy_uniform"], "--", color="tab:red", lw=1, label="uniform γ_av")
        one = s["sxy_uniform"] / s["gamma_av"]
        ax.plot(s["strain"], one, ":", color="tab:green", lw=1, label="uniform γ_eq = 1")
        ax.set_title(f"{'abcdef'[i]})  Ê = {E:g}, μ̂ = {mu:g}", fontsize=9)
        ax.set_xlabel("strain ε")
        ax.set_ylabel("σ_xy / (γ_eq/√A_av)")
        if i == 0:
            ax.legend(fontsize=8)
    fig.suptitle(f"Figs. 4-5: shear rate 1, n = {n}" + (" (quick)" if a.quick else ""))
    fig.tight_layout()
    path = V.figure_path("fig4_5.png", a.quick, a.out)
    V.save(fig, path)
    print(
        json.dumps(
            common.jsonable(
                {"figure": path, "n": n, "strain": strain, "seeds": seeds, "rows": rows}
            )
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
