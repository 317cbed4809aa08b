"""Fig. 10 of Zaccagnino & Cox (Soft Matter 2020): stress in time and the Lissajous loops of
the second cycle for several strain amplitudes at omega = 1.

Section 4.2: the section-4 foam (n = 100, A_av = 0.03, mu2 = 0.11), E_hat = mu_hat = 1,
relaxed, then `oscillate EPS0 1 cycles N`. Panel (a): sigma / eps0 against time in periods
(the paper's "time scaled so that the curves roughly coincide": with the stress divided by
eps0 the linear-regime curves coincide, so departures show the nonlinearity); panel (b): the
second cycle's loop, sigma against eps / eps0, each loop scaled by its own largest |sigma| so
that shapes compare (an ellipse below yield, a parallelogram above); panel (c) the same loops
unscaled. The table measures the shape by I3/I1 (0 for an ellipse; 1/3 for a square wave)
and the T1s per cycle (the plastic events behind the parallelogram).

Outputs in OUT (default out/fig10/): stress_eps0<A>_seed<S>.csv, shape.csv, runs.csv,
summary.json; the figure fig10.png in docs/img (OUT with --quick). Runs are cached in --cache
and shared with fig11.py (same amplitudes, omega = 1, E_hat = mu_hat = 1).

    python scripts/paper/fig10.py --quick       # n = 36, eps0 0.3 1 3, 2 cycles
    python scripts/paper/fig10.py --seeds 1     # full size
"""

from __future__ import annotations

import argparse
import math
import os
import sys

import numpy as np
from matplotlib.figure import Figure

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import oscillation as osc  # noqa: E402

from froth import analysis  # noqa: E402

TAG = "fig10"
FULL_AMPS = (0.1, 0.3, 1.0, 2.0, 3.0)
QUICK_AMPS = (0.3, 1.0, 3.0)


def parse(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    osc.add_common_args(p, TAG)
    p.add_argument("--amps", type=float, nargs="+", default=None, help="(0.1 0.3 1 2 3)")
    p.add_argument("--omega", type=float, default=1.0, help="angular frequency (1)")
    osc.add_condition_args(p)
    a = p.parse_args(argv)
    osc.sweep_values(a, "amps", QUICK_AMPS, FULL_AMPS)
    return osc.finish_args(a, p)


def draw(runs_by_amp: dict, omega: float, path: str) -> str:
    fig = Figure(figsize=(13.0, 4.2))
    ax_t, ax_l, ax_r = fig.subplots(1, 3)
    period = 2 * math.pi / omega
    for j, (amp, run) in enumerate(sorted(runs_by_amp.items())):
        s = run["series"]
        color = f"C{j}"
        ax_t.plot(s["t"] / period, s["sxy"] / amp, "-", color=color, lw=1.0, label=f"ε0 = {amp:g}")
        e, y = analysis.lissajous(s["t"], s["strain"], s["sxy"], omega, cycle=2, t0=0.0)
        top = np.max(np.abs(y - y.mean()))
        ax_l.plot(e / amp, (y - y.mean()) / top, "-", color=color, lw=1.2, label=f"ε0 = {amp:g}")
        ax_r.plot(e, y, "-", color=color, lw=1.2, label=f"ε0 = {amp:g}")
    ax_t.set_xlabel("time t ω / 2π (periods)")
    ax_t.set_ylabel("σ_xy / ε0")
    ax_t.set_title("(a) stress / amplitude against time", fontsize=10)
    ax_l.set_xlabel("ε / ε0")
    ax_l.set_ylabel("(σ − mean) / max |σ − mean|")
    ax_l.set_title("(b) second cycle, each loop scaled", fontsize=10)
    ax_r.set_xlabel("strain ε")
    ax_r.set_ylabel("σ_xy / (γ_eq / √A_av)")
    ax_r.set_title("(c) second cycle, unscaled", fontsize=10)
    for ax in (ax_t, ax_l, ax_r):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"Fig. 10: ω = {omega:g}, Ê = μ̂ = 1", fontsize=10)
    fig.tight_layout()
    return osc.save(fig, path)


def main(argv=None) -> int:
    args = parse(argv)
    specs = osc.spec_grid(args, [(args.E_hat, args.mu_hat, a, args.omega) for a in args.amps])
    specs.sort(key=lambda s: s.seed)
    runs, missing, cols = osc.drive(
        specs, args, TAG, "shape.csv", "stress_eps0{amp:g}_seed{seed}.csv"
    )
    first = osc.first_seed(runs, args, "amp")
    fig_path = draw(first, args.omega, os.path.join(args.figures, "fig10.png")) if runs else None
    keys = ("I3_I1", "I3_I1_sem", "G1", "G2")
    extra = {"omega": args.omega, "amps": args.amps, "figure_png": fig_path}
    extra["by_amp"] = osc.by_value(cols, "amp", keys)
    return osc.finish(TAG, args, runs, missing, extra)


if __name__ == "__main__":
    sys.exit(main())
