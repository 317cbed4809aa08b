"""Fig. 9 of Zaccagnino & Cox (Soft Matter 2020): G', G'' against the angular frequency omega.

Section 4.1: the section-4 foam (n = 100, A_av = 0.03, mu2 = 0.11), relaxed, then
`oscillate 1 OMEGA cycles N` (eps0 = 1) for omega log-spaced from 0.1 to 10; G', G'' by the
sinusoid fit of Eqs. 8-9 (froth.analysis.moduli_fit) and by the first harmonic
(froth.analysis.moduli) over the cycles after the first. Panel (a) varies E_hat at
mu_hat = 1, (b) mu_hat at E_hat = 1.

Cost: a period is 2 pi / omega time units at dt ~ 3.5e-5 (the gas-stiffness limit of this
foam binds), so omega = 0.1 costs ~1.8 M steps per cycle (~1.5 min at n = 100 on one free
core) and dominates; cases run cheapest first, and --budget stops starting new ones.

Outputs in OUT (default out/fig9/): moduli.csv (per condition: means and standard errors over
seeds), runs.csv (per seed), summary.json; the figure fig9.png in docs/img (OUT with --quick).
Runs are cached in --cache and shared with fig8.py and fig11.py.

    python scripts/paper/fig9.py --quick            # n = 36, omega 0.3 1 3, 2 cycles
    python scripts/paper/fig9.py --seeds 1          # full size
"""

from __future__ import annotations

import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import oscillation as osc  # noqa: E402

TAG = "fig9"
FULL_OMEGAS = tuple(float(w) for w in np.logspace(-1, 1, 5))  # 0.1, 0.316, 1, 3.16, 10
QUICK_OMEGAS = (0.3, 1.0, 3.0)


def parse(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    osc.add_common_args(p, TAG)
    p.add_argument("--omegas", type=float, nargs="+", default=None, help="angular frequencies")
    p.add_argument("--amp", type=float, default=1.0, help="strain amplitude eps0 (1)")
    osc.add_surfactant_args(p)
    a = p.parse_args(argv)
    osc.sweep_values(a, "omegas", QUICK_OMEGAS, FULL_OMEGAS)
    osc.finish_surfactant_args(a)
    return osc.finish_args(a, p)


def log_slope(x, y) -> float:
    """Least-squares slope of ln y against ln x (nan with fewer than 2 positive points)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = (x > 0) & (y > 0)
    if ok.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0])


def main(argv=None) -> int:
    args = parse(argv)
    cs = osc.combos(args)
    specs = osc.spec_grid(args, [(E, mu, args.amp, w) for (E, mu) in cs for w in args.omegas])
    # for a budget: the base seed first, cheap (high omega) runs first within it
    specs.sort(key=lambda s: (s.seed != args.seed0, (s.E_hat, s.mu_hat) != (1.0, 1.0), s.cost()))
    runs, missing, cols = osc.drive(specs, args, TAG, "moduli.csv")
    fig_path = None
    if runs:
        # Fig. 9 is the sinusoid fit (section 4.1); the table carries both
        fig_path = osc.draw_moduli(
            cols,
            cs,
            "omega",
            "angular frequency ω",
            f"Fig. 9: moduli vs frequency, ε0 = {args.amp:g} (G′ filled, G″ open)",
            os.path.join(args.figures, "fig9.png"),
        )
    keys = ("G1_fit", "G2_fit", "G1", "G2", "G1_sem", "G2_sem", "I3_I1", "t1_per_cycle")
    per_combo = osc.by_combo(cols, cs, "omega", keys + ("n_seeds",))
    for row in per_combo.values():
        x, g1, g2 = row["omegas"], row["G1_fit"], row["G2_fit"]
        row["G1_above_G2_everywhere"] = bool(np.all(g1 > g2))
        row["G2_peak_omega"] = float(x[int(np.argmax(g2))])
        row["log_slope_G1"] = log_slope(x, g1)
        row["log_slope_G2"] = log_slope(x, g2)
    extra = {"amp": args.amp, "omegas": args.omegas, "figure_png": fig_path}
    extra["by_combo"] = per_combo
    return osc.finish(TAG, args, runs, missing, extra)


if __name__ == "__main__":
    sys.exit(main())
