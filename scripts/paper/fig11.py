"""Fig. 11 of Zaccagnino & Cox (Soft Matter 2020): G', G'' against the strain amplitude eps0.

Section 4.2: the section-4 foam (n = 100, A_av = 0.03, mu2 = 0.11), relaxed, then
`oscillate EPS0 1 cycles N` (omega = 1) for eps0 from 0.01 to 3; G', G'' from the first
Fourier harmonic over the cycles after the first (froth.analysis.moduli), the sinusoid fit
alongside, I3/I1 for the nonlinearity. Panel (a) varies E_hat at mu_hat = 1, (b) mu_hat at
E_hat = 1. The G'/G'' crossover strain is interpolated in log eps0.

Outputs in OUT (default out/fig11/): moduli.csv (per condition: means and standard errors
over seeds), runs.csv (per seed), summary.json; the figure fig11.png in docs/img (OUT with
--quick). Runs are cached in --cache and shared with fig10.py.

    python scripts/paper/fig11.py --quick                  # n = 36, 4 amplitudes, 2 cycles
    python scripts/paper/fig11.py --seeds 2                # full size
    python scripts/paper/fig11.py --sets base --seeds 1    # E_hat = mu_hat = 1 only
"""

from __future__ import annotations

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import oscillation as osc  # noqa: E402

TAG = "fig11"
FULL_AMPS = (0.01, 0.03, 0.1, 0.3, 1.0, 2.0, 3.0)
QUICK_AMPS = (0.03, 0.3, 1.0, 3.0)


def parse(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    osc.add_common_args(p, TAG)
    p.add_argument("--amps", type=float, nargs="+", default=None, help="eps0 values")
    p.add_argument("--omega", type=float, default=1.0, help="angular frequency (1)")
    osc.add_surfactant_args(p)
    a = p.parse_args(argv)
    osc.sweep_values(a, "amps", QUICK_AMPS, FULL_AMPS)
    osc.finish_surfactant_args(a)
    return osc.finish_args(a, p)


# for a budget: the amplitudes that say most first (the crossover region, then the ends)
AMP_PRIORITY = (1.0, 0.1, 3.0, 0.3, 2.0, 0.03, 0.01)


def ordered_specs(args, combos_, amps, omega) -> list[osc.CaseSpec]:
    """Order for a budget: the base (E_hat = mu_hat = 1) seeds first, then the other
    conditions seed by seed, interleaved by amplitude (AMP_PRIORITY) so that a partial run
    still covers every condition at the informative amplitudes."""
    specs = osc.spec_grid(args, [(E, mu, a, omega) for (E, mu) in combos_ for a in amps])

    def rank(a: float) -> int:
        return AMP_PRIORITY.index(a) if a in AMP_PRIORITY else len(AMP_PRIORITY)

    def key(s):
        base = (s.E_hat, s.mu_hat) == (1.0, 1.0)
        return (not base, s.seed, 0 if base else rank(s.amp), s.amp)

    return sorted(specs, key=key)


def main(argv=None) -> int:
    args = parse(argv)
    cs = osc.combos(args)
    specs = ordered_specs(args, cs, args.amps, args.omega)
    runs, missing, cols = osc.drive(specs, args, TAG, "moduli.csv")
    fig_path = (
        osc.draw_moduli(
            cols,
            cs,
            "amp",
            "strain amplitude ε0",
            f"Fig. 11: moduli vs strain amplitude, ω = {args.omega:g} (G′ filled, G″ open)",
            os.path.join(args.figures, "fig11.png"),
        )
        if runs
        else None
    )
    keys = ("G1", "G2", "G1_sem", "G2_sem", "G1_fit", "I3_I1", "t1_per_cycle", "n_seeds")
    per_combo = osc.by_combo(cols, cs, "amp", keys)
    for row in per_combo.values():
        x, g1, g2 = row["amps"], row["G1"], row["G2"]
        small = x <= 0.1 + 1e-12
        row["crossover_strain"] = osc.crossover(x, g1, g2)
        # flatness below eps0 = 0.1: largest / smallest G' (and G'') there
        for name, g in (("G1", g1), ("G2", g2)):
            spread = float(g[small].max() / g[small].min()) if small.sum() > 1 else math.nan
            row[f"{name}_spread_below_0.1"] = spread
    extra = {"omega": args.omega, "amps": args.amps, "figure_png": fig_path}
    extra["by_combo"] = per_combo
    return osc.finish(TAG, args, runs, missing, extra)


if __name__ == "__main__":
    sys.exit(main())
