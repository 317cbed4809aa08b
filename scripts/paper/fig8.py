"""Fig. 8 of Zaccagnino & Cox (Soft Matter 2020): stress against strain loops at eps0 = 1.

Section 4.1: the section-4 foam (n = 100, A_av = 0.03, mu2 = 0.11), E_hat = mu_hat = 1,
relaxed, then `oscillate 1 OMEGA cycles N` for omega = 0.1, 1 and 10. The figure shows each
frequency's loops (the first cycle faint, the later ones solid); the table gives G', G'' (the
sinusoid fit and the first harmonic), I3/I1 (0 for an ellipse) and the T1s per cycle.

Outputs in OUT (default out/fig8/): loops_omega<W>_seed<S>.csv (the recorded series),
moduli.csv, runs.csv, summary.json; the figure fig8.png in docs/img (OUT with --quick).
Runs are cached in --cache and shared with fig9.py.

    python scripts/paper/fig8.py --quick        # n = 36, omega 0.3 1 10, 2 cycles
    python scripts/paper/fig8.py --seeds 1      # full size
"""

from __future__ import annotations

import argparse
import math
import os
import sys

from matplotlib.figure import Figure

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import oscillation as osc  # noqa: E402

TAG = "fig8"
FULL_OMEGAS = (0.1, 1.0, 10.0)
QUICK_OMEGAS = (0.3, 1.0, 10.0)


def parse(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    osc.add_common_args(p, TAG)
    p.add_argument("--omegas", type=float, nargs="+", default=None, help="(0.1 1 10)")
    p.add_argument("--amp", type=float, default=1.0, help="strain amplitude eps0 (1)")
    osc.add_condition_args(p)
    a = p.parse_args(argv)
    osc.sweep_values(a, "omegas", QUICK_OMEGAS, FULL_OMEGAS)
    return osc.finish_args(a, p)


def draw(runs_by_omega: dict, amp: float, path: str) -> str:
    fig = Figure(figsize=(6.2, 4.6))
    ax = fig.subplots()
    for j, (om, run) in enumerate(sorted(runs_by_omega.items())):
        s = run["series"]
        period = 2 * math.pi / om
        first = s["t"] <= period
        color = f"C{j}"
        ax.plot(s["strain"][first], s["sxy"][first], "-", color=color, lw=0.6, alpha=0.35)
        ax.plot(
            s["strain"][~first], s["sxy"][~first], "-", color=color, lw=1.3, label=f"ω = {om:g}"
        )
    ax.axhline(0, color="0.7", lw=0.6)
    ax.axvline(0, color="0.7", lw=0.6)
    ax.set_xlabel("strain ε")
    ax.set_ylabel("σ_xy / (γ_eq / √A_av)")
    ax.set_title(f"Fig. 8: ε0 = {amp:g}, Ê = μ̂ = 1 (first cycle faint)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return osc.save(fig, path)


def main(argv=None) -> int:
    args = parse(argv)
    specs = osc.spec_grid(args, [(args.E_hat, args.mu_hat, args.amp, w) for w in args.omegas])
    specs.sort(key=lambda s: (s.seed, s.cost()))
    runs, missing, cols = osc.drive(
        specs, args, TAG, "moduli.csv", "loops_omega{omega:g}_seed{seed}.csv"
    )
    first = osc.first_seed(runs, args, "omega")
    fig_path = draw(first, args.amp, os.path.join(args.figures, "fig8.png")) if runs else None
    keys = ("G1_fit", "G2_fit", "G1", "G2", "G1_sem", "G2_sem", "I3_I1")
    extra = {"amp": args.amp, "E_hat": args.E_hat, "mu_hat": args.mu_hat}
    extra |= {"figure_png": fig_path, "by_omega": osc.by_value(cols, "omega", keys)}
    return osc.finish(TAG, args, runs, missing, extra)


if __name__ == "__main__":
    sys.exit(main())
