"""Figs. 6 and 7 of Zaccagnino & Cox (2020): the shear modulus G (slope over 0.05-0.35) and
the yield stress sigma_Y (mean for strain > 3) against shear rate, (a) varying E_hat at
mu_hat = 1 and (b) varying mu_hat at E_hat = 1, with a Herschel-Bulkley fit of each flow curve.

    python scripts/paper/fig6_7.py                    # full size: n = 320, rates 0.1 0.3 1, strain 5
    python scripts/paper/fig6_7.py --only 6           # Fig. 6 only: strain 0.5 is enough for G
    python scripts/paper/fig6_7.py --quick            # n = 60, rates 0.3 1 3, strain 3.5
    python scripts/paper/fig6_7.py --rates 0.1,0.3,1,3 # a fourth rate for the Herschel-Bulkley fit

Runs are cached in OUT (see variants.py), so Fig. 4-5's rate-1 runs are reused when OUT is
shared. Writes OUT/summary_fig6_7.csv, docs/img/fig6.png and fig7.png (OUT/ with --quick) and
prints a JSON summary.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np
from matplotlib.figure import Figure

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import common  # noqa: E402
import recipes  # noqa: E402
import variants as V  # noqa: E402

from froth import analysis  # noqa: E402
from froth.errors import FrothError  # noqa: E402


def panel(fig, pos, rows, key, err_key, vary, ylabel, title, hb=False):
    ax = fig.add_subplot(1, 2, pos)
    values = sorted({r[vary] for r in rows})
    fits = {}
    for v in values:
        sel = sorted((r for r in rows if r[vary] == v), key=lambda r: r["rate"])
        x = np.array([r["rate"] for r in sel])
        y = np.array([r[key] for r in sel])
        e = np.array([r[err_key] for r in sel], dtype=float)
        e = np.where(np.isfinite(e), e, 0.0)
        ax.errorbar(
            x, y, yerr=e, marker="o", capsize=3, label=f"{'Ê' if vary == 'E_hat' else 'μ̂'} = {v:g}"
        )
        if hb and len(x) >= 4:
            try:
                fit = analysis.herschel_bulkley(
                    x, y, np.where(e > 0, e, None) if (e > 0).all() else None
                )
                xs = np.linspace(x.min(), x.max(), 50)
                ax.plot(xs, fit["sigma0"] + fit["K"] * xs ** fit["n"], ":", color="gray")
                fits[v] = {k: fit[k] for k in ("sigma0", "K", "n", "sigma0_err", "K_err", "n_err")}
            except FrothError as exc:
                fits[v] = {"error": str(exc)}
    ax.set_xlabel("shear rate ε̇")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    return fits


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("out", nargs="?", default="out/fig4_5")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--seeds", type=int, default=1)
    recipes.add_arguments(p, "s3")
    p.add_argument("--only", choices=("6", "7"), help="only one figure (6 needs strain 0.5 only)")
    p.add_argument(
        "--rates",
        help="comma-separated shear rates instead of the paper's (a Herschel-Bulkley fit needs 4+)",
    )
    common.add_jobs_argument(p)
    a = p.parse_args(argv)
    V.RECIPE, V.RELAX = a.recipe, a.relax
    if a.quick:
        n, rates, strain = 60, (0.3, 1.0, 3.0), 3.5
    else:
        n, rates, strain = common.PAPER_N, (0.1, 0.3, 1.0), 5.0
    if a.rates:
        rates = tuple(float(r) for r in a.rates.split(","))
    if a.only == "6":
        strain = 0.5
    seeds = list(range(1, a.seeds + 1))
    cases = [(E, 1.0) for E in V.E_VALUES] + [(1.0, mu) for mu in V.MU_VALUES if mu != 1.0]
    V.prefetch(
        [(E, mu, rate, k) for rate in rates for E, mu in cases for k in seeds],
        strain, n, a.out, a.jobs,
    )  # fmt: skip
    rows = []
    for rate in sorted(rates, reverse=True):  # the fast rates first: the figure fills early
        for E, mu in cases:
            m = V.averaged(E, mu, rate, strain, n, seeds, a.out, tag="fig6_7")["mean"]
            rows.append(
                {
                    "E_hat": E,
                    "mu_hat": mu,
                    "rate": rate,
                    "G": m["G"],
                    "G_err": m["G_err"] if len(seeds) == 1 else m["G_sd"],
                    "sigma_Y": m["sigma_Y"],
                    "sigma_Y_err": m["sigma_Y_std"] if len(seeds) == 1 else m["sigma_Y_sd"],
                    "sigma_M": m["sigma_M"],
                    "t1_window": m["t1_window"],
                    "max_strain": m["max_strain"],
                }
            )
    common.write_csv(
        os.path.join(a.out, "summary_fig6_7.csv"), {k: [r[k] for r in rows] for k in rows[0]}
    )
    summary = {
        "n": n,
        "rates": rates,
        "strain": strain,
        "seeds": seeds,
        "rows": rows,
        "figures": [],
    }
    by_E = [r for r in rows if r["mu_hat"] == 1.0]
    by_mu = [r for r in rows if r["E_hat"] == 1.0]
    if a.only in (None, "6"):
        fig = Figure(figsize=(11, 4.2))
        panel(fig, 1, by_E, "G", "G_err", "E_hat", "G / (γ_eq/√A_av)", "Fig. 6a: μ̂ = 1")
        panel(fig, 2, by_mu, "G", "G_err", "mu_hat", "G / (γ_eq/√A_av)", "Fig. 6b: Ê = 1")
        fig.tight_layout()
        path = V.figure_path("fig6.png", a.quick, a.out)
        V.save(fig, path)
        summary["figures"].append(path)
    if a.only in (None, "7") and strain > 3.0:
        fig = Figure(figsize=(11, 4.2))
        fa = panel(
            fig,
            1,
            by_E,
            "sigma_Y",
            "sigma_Y_err",
            "E_hat",
            "σ_Y / (γ_eq/√A_av)",
            "Fig. 7a: μ̂ = 1",
            hb=True,
        )
        fb = panel(
            fig,
            2,
            by_mu,
            "sigma_Y",
            "sigma_Y_err",
            "mu_hat",
            "σ_Y / (γ_eq/√A_av)",
            "Fig. 7b: Ê = 1",
            hb=True,
        )
        fig.tight_layout()
        path = V.figure_path("fig7.png", a.quick, a.out)
        V.save(fig, path)
        summary["figures"].append(path)
        summary["herschel_bulkley"] = {"E_hat": fa, "mu_hat": fb}
    # trends the paper reports, as numbers: does G (sigma_Y) rise with rate for each case?
    trend = {}
    for E, mu in cases:
        sel = sorted(
            (r for r in rows if r["E_hat"] == E and r["mu_hat"] == mu), key=lambda r: r["rate"]
        )
        g = [r["G"] for r in sel]
        y = [r["sigma_Y"] for r in sel]
        trend[f"E{E:g}_mu{mu:g}"] = {
            "G_rises_with_rate": bool(all(b > a_ for a_, b in zip(g, g[1:], strict=False))),
            "sigma_Y_rises_with_rate": bool(all(b > a_ for a_, b in zip(y, y[1:], strict=False)))
            if strain > 3
            else None,
            "G_slope_per_decade": float(np.polyfit(np.log10([r["rate"] for r in sel]), g, 1)[0])
            if len(sel) > 1
            else math.nan,
        }
    summary["trends"] = trend
    print(json.dumps(common.jsonable(summary)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
