"""Benchmark: what sets each RKC step and what each step costs, attempt by attempt, in one run
as the user runs it (the section-3.1 foam of ``bench/targets.py --only speed``).

    python bench/rkc_steps.py                          # shear 5 rate 1 and shear 1 rate 0.1
    python bench/rkc_steps.py --command "shear 5 rate 1" --json

Like ``bench/rkc_breakdown.py`` this builds a copy of ``froth/kernel/rkc.py`` in a temporary
folder, with a log of every attempted step written into the counters' array (given as floats):
the step tried and what bounded it (the controller's proposal, the shrink limit and the T1
landing, h_max, the end of the call), its stages, its error estimate and whether it was kept,
the spectral radius the stages were counted for, the bound, and the evaluations the F0 after
a remesh or a T1 and the stiffness measurements took. Each marker must occur exactly once in
the source, or the script stops saying which. The copy cannot be cached; it compiles at every
start (~1 min). What it prints: steps by what set them, the stages a step took, the
evaluations by purpose, the rejected attempts, and the steps the controller took to grow back
after a step a limit cut short (the T1 landing's cost); under the gas law, the medians of the
held pressures' parts at the accepted steps' ends (``gas_end_median``: p* − p1,
``gas_change_median``: p1 − p0, ``gas_d_median``: gas_error's p* − (p0 + p1)/2, RMS over the
bubbles, and ``gas_z_median``: how fast the area modes are for the step, K_bb / E_b).
"""

from __future__ import annotations

import argparse
import inspect
import json
import re
import sys
import time
import warnings
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rkc_breakdown import edited, import_copy  # noqa: E402
from targets import shear_stats, tradeoff_cache  # noqa: E402
from tradeoff import _session, measures  # noqa: E402

from froth.kernel import rkc, stiffness  # noqa: E402

EPS_DAMP = [None]  # (--eps: chebyshev.EPS_DAMP for the run)
FIRST = rkc.N_STATS
# log layout: [FIRST] attempts logged, [FIRST + 1] F0 evaluations, then WIDTH floats an attempt
WIDTH = 23
T, HH, H, HGEO, HMAX, S, ERR, RHO, BOUND, OK, WHICH, HALF, SEG, GAP, RATE, FRESH, SWAP = range(17)
# (--true-rho: the spectral radius by a long power iteration at the step's start, and the
# stages the attempt would take were the stage count's radius RHO_SAFETY x that; 0 without)
TRUE, S_TRUE = 17, 18
# the held gas pressures at an attempt's end (pressure gas; 0 otherwise), RMS over the bubbles:
# p* - p1, p1 - p0 and p* - (p0 + p1) / 2 (gas_error's d; p0, p1 the gas law's at the step's
# two ends), and the geometric mean of z = K_bb / E_b (how fast the area modes are for the step)
GAS_END, GAS_CHANGE, GAS_D, GAS_Z = 19, 20, 21, 22
TRUE_RHO = [False]
ROOM = 20000

_LOG = (
    f"                n0 = int(stats[{FIRST}])\n"
    f"                if n0 < {ROOM}:\n"
    f"                    o = {FIRST} + 2 + {WIDTH} * n0\n"
    "                    stats[o] = time\n"
    "                    stats[o + 1] = hh\n"
    "                    stats[o + 2] = h\n"
    "                    stats[o + 3] = h_geo\n"
    "                    stats[o + 4] = min(h_max, t_end - time)\n"
    "                    stats[o + 5] = s\n"
    "                    stats[o + 6] = err\n"
    "                    stats[o + 7] = rho\n"
    "                    stats[o + 8] = bound if measured else rho\n"
    "                    stats[o + 9] = 1.0 if (ok and (err <= 1.0 or not measured)) else 0.0\n"
    "                    stats[o + 10] = w.pt.which[0]\n"
    "                    stats[o + 11] = h_half\n"
    "                    stats[o + 12] = b_seg\n"
    "                    stats[o + 13] = b_gap\n"
    "                    stats[o + 14] = b_rate\n"
    "                    stats[o + 15] = fresh_now\n"
    "                    stats[o + 16] = swap_now\n"
    "                    stats[o + 17] = rho_true_now\n"
    "                    stats[o + 18] = stages_for(hh, RHO_SAFETY * rho_true_now) if rho_true_now > 0.0 else 0.0\n"
    "                    if implicit_gas and ok:\n"
    "                        _g = _gas_parts(mesh, w)\n"
    "                        for _k in range(4):\n"
    "                            stats[o + 19 + _k] = _g[_k]\n"
    f"                    stats[{FIRST}] = n0 + 1\n"
)

_EDITS = [
    (
        "        if h_t2 < h_geo:  # (the T2 watch",
        "        b_seg, b_gap, b_rate = _binding(mesh, prm, time, pos, f0x, w.seg.dx, w.seg.dy, w.seg.ln, slack, shrink_floor)\n"
        "        h_half = shrink_limit(mesh, prm, time, pos, f0x, w.seg.dx, w.seg.dy, w.seg.ln, -1.0, shrink_floor)\n"
        "        if h_t2 < h_geo:  # (the T2 watch",
    ),
    (
        "                ok = np.isfinite(err)\n            else:\n                err = np.inf\n",
        "                ok = np.isfinite(err)\n            else:\n                err = np.inf\n"
        "            if True:\n" + _LOG,
    ),
    (
        "                vmax = par_rhs(mesh, prm, time, pos, mass, box, w, f0x, f0m)\n"
        "            evals += 1\n            have_f0 = True\n",
        "                vmax = par_rhs(mesh, prm, time, pos, mass, box, w, f0x, f0m)\n"
        "            evals += 1\n            have_f0 = True\n"
        f"            stats[{FIRST + 1}] += 1\n"
        "            fresh_now = 1.0\n",
    ),
    # (whether this step's F0 was evaluated afresh, after a remesh or a T1, and whether a T1
    # came before it: the log's FRESH and SWAP)
    (
        "    status = DONE\n    while steps < max_steps:\n",
        "    status = DONE\n    fresh_now = 0.0\n    swap_now = 0.0\n    rho_true_now = 0.0\n"
        "    while steps < max_steps:\n",
    ),
    (
        "                    swapped = n_events > n_before\n",
        "                    swapped = n_events > n_before\n"
        "                    if swapped:\n                        swap_now = 1.0\n",
    ),
    (
        "        steps += 1\n",
        "        steps += 1\n        fresh_now = 0.0\n        swap_now = 0.0\n",
    ),
]


# variants of the driver tried against it (--variant NAME, in the same traced copy: the rest
# of the kernel stays cached): (old, new, occurrences) source edits of rkc.py
VARIANTS: dict[str, list[tuple[str, str, int]]] = {
    # rkc.f's step control: its predictive factor alone, not the smaller of it and the
    # elementary 0.8 / err^(1/3)
    "rkcf_control": [
        (
            "                fac2 = 0.8 / err ** (1.0 / 3.0)\n"
            "                if fac2 < fac:\n                    fac = fac2\n",
            "",
            1,
        )
    ],
    # the stiffness's safety factor (stiffness.RHO_SAFETY, rkc.f's 1.2): 1.0, 1.1 (1.2: as is)
    "rho_safety_1.0": [("RHO_SAFETY * rho_state", "1.0 * rho_state", 2)],
    # a diagnostic, not a scheme: the stress reading without the held gas pressures' error
    # (control.step_error's w.pt.eg zeroed after gas_error), to see how much of the error and
    # of the rejections after a fresh F0 that term makes
    "no_gas_error": [
        (
            "                        mesh, hh, yjx, w, mobility_kind(mesh, prm), kd_implicit, p_ref, extras\n"
            "                    )\n",
            "                        mesh, hh, yjx, w, mobility_kind(mesh, prm), kd_implicit, p_ref, extras\n"
            "                    )\n"
            "                    w.pt.eg[:] = 0.0\n",
            1,
        )
    ],
    # the T1 landing under error control aimed OVERSHOOT_LMIN x l_min past l_min instead of
    # control.T1_OVERSHOOT (1e-4): --overshoot, a copy of control.shrink_limit with it
    "overshoot": [
        (
            "            h_geo = shrink_limit(\n"
            "                mesh, prm, time, pos, f0x, w.seg.dx, w.seg.dy, w.seg.ln, slack, shrink_floor\n"
            "            )\n",
            "            h_geo = _shrink_over(\n"
            "                mesh, prm, time, pos, f0x, w.seg.dx, w.seg.dy, w.seg.ln, slack, shrink_floor\n"
            "            )\n",
            1,
        )
    ],
    # no growth into a step whose F0 was evaluated afresh (after a remesh or a T1): its first
    # attempt at most the last accepted step (the rejections follow the fresh F0s)
    "no_growth_fresh": [
        (
            "            rho = max(RHO_SAFETY * rho_state[RHO_RATIO] * bound, rho_gas)\n"
            "        while True:\n",
            "            rho = max(RHO_SAFETY * rho_state[RHO_RATIO] * bound, rho_gas)\n"
            "        if fresh_now > 0.5 and h_prev > 0.0 and h > h_prev:\n"
            "            h = h_prev\n"
            "        while True:\n",
            1,
        )
    ],
    "rho_safety_1.1": [("RHO_SAFETY * rho_state", "1.1 * rho_state", 2)],
    "rho_safety_1.2": [("RHO_SAFETY * rho_state", "1.2 * rho_state", 2)],
    # the driver as it was before the step after a cut-short one kept the proposal before the
    # cut: the kernel of cd4b661, bit for bit
    "no_keep_proposal": [
        (
            "        if hh < h_asked and rejected == 0 and h < h_asked:\n",
            "        if False:\n",
            1,
        )
    ],
    # the stage count kept from falling while the step shrinks by less than 30%: one stage
    # fewer put the next error 1.8x above h^3's prediction on the rate-0.1 run (one more: 0.5x)
    "stage_hold": [
        (
            "            s = stages_for(hh, rho)\n",
            "            s = stages_for(hh, rho)\n"
            "            if measured and s < last_s and hh > 0.7 * h_prev and rejected == 0:\n"
            "                s = np.int64(last_s)\n",
            1,
        )
    ],
    # growth off a small error as err^(-1/2) (the local error of a stiff transient's decay
    # grows more slowly than h^3), the shrink on rejection as before
    "grow_half": [
        (
            "        if rejected > 0 and fac > 1.0:\n",
            "        if measured and 0.0 < err < 0.2 and rejected == 0:\n"
            "            fac = max(fac, min(10.0, 0.8 / np.sqrt(err)))\n"
            "        if rejected > 0 and fac > 1.0:\n",
            1,
        )
    ],
    # a PI controller (Gustafsson; Hairer & Wanner's 0.7 / k and 0.4 / k, k = 3) in place of
    # the predictive one: fac = 0.8 err^(-0.7/3) err_prev^(0.4/3)
    "pi_control": [
        (
            "                fac = (hh / h_prev) * (err_prev / err) ** (1.0 / 3.0) * 0.8 / err ** (1.0 / 3.0)\n"
            "                fac2 = 0.8 / err ** (1.0 / 3.0)\n"
            "                if fac2 < fac:\n                    fac = fac2\n",
            "                fac = 0.8 * err ** (-0.7 / 3.0) * err_prev ** (0.4 / 3.0)\n",
            1,
        )
    ],
}

_OVER = """

@njit(cache=False)
def _shrink_over(mesh, prm, t, pos, vel, dx, dy, ln, slack, floor=0.0):
    erate = strain_rate_at(prm, t)
    h = 1e300
    fl = floor * prm.l_min if floor > 0.0 else 1e300
    for s in range(len(ln)):
        a = mesh.seg_a[s]
        b = mesh.seg_b[s]
        rvx = (vel[b, 0] - erate * pos[b, 1]) - (vel[a, 0] - erate * pos[a, 1])
        rvy = vel[b, 1] - vel[a, 1]
        rate = (dx[s] * (rvx + erate * dy[s]) + dy[s] * rvy) / ln[s]
        lim = -max(SHRINK_SHARE * ln[s], ln[s] - fl) / rate
        if not rate < 0.0:
            lim = 1e300
        if slack >= 0.0 and mesh.seg_single[s] == 1 and ln[s] > prm.l_min and rate < 0.0:
            gap = ln[s] - prm.l_min
            reach = (gap * (1.0 + slack) + OVERSHOOT_LMIN * prm.l_min) / (-rate)
            if reach < lim:
                lim = reach
        if lim < h:
            h = lim
    return h
"""
OVERSHOOT = [1e-4]  # (the overshoot variant's share of l_min; --overshoot)


# the segment that binds the shrink limit, its distance to l_min and its rate (a copy of
# control.shrink_limit's loop, for the log)
_BINDING = """
from froth.kernel.control import SHRINK_SHARE, T1_OVERSHOOT


@njit(cache=False)
def _gas_parts(mesh, w):
    # the log's GAS_END, GAS_CHANGE, GAS_D, GAS_Z (after gas_error: w.bub.a_end is the end's)
    out = np.zeros(4)
    n = 0
    for b in range(len(mesh.bubble_start) - 1):
        if mesh.gas_c[b] <= 0.0:
            continue
        p0 = mesh.gas_c[b] / w.bub.areas[b]
        p1 = mesh.gas_c[b] / w.bub.a_end[b]
        out[0] += (w.bub.pres[b] - p1) ** 2
        out[1] += (p1 - p0) ** 2
        out[2] += (w.bub.pres[b] - 0.5 * (p0 + p1)) ** 2
        out[3] += np.log(w.gas.kdiag[b] / w.bub.shift[b])
        n += 1
    if n > 0:
        for k in range(3):
            out[k] = np.sqrt(out[k] / n)
        out[3] = np.exp(out[3] / n)
    return out

@njit(cache=False)
def _binding(mesh, prm, t, pos, vel, dx, dy, ln, slack, floor):
    erate = strain_rate_at(prm, t)
    h = 1e300
    best = -1
    gap_b = 0.0
    rate_b = 0.0
    fl = floor * prm.l_min if floor > 0.0 else 1e300
    for s in range(len(ln)):
        a = mesh.seg_a[s]
        b = mesh.seg_b[s]
        rvx = (vel[b, 0] - erate * pos[b, 1]) - (vel[a, 0] - erate * pos[a, 1])
        rvy = vel[b, 1] - vel[a, 1]
        rate = (dx[s] * (rvx + erate * dy[s]) + dy[s] * rvy) / ln[s]
        lim = -max(SHRINK_SHARE * ln[s], ln[s] - fl) / rate
        if not rate < 0.0:
            lim = 1e300
        if slack >= 0.0 and mesh.seg_single[s] == 1 and ln[s] > prm.l_min and rate < 0.0:
            gap = ln[s] - prm.l_min
            reach = (gap * (1.0 + slack) + T1_OVERSHOOT * prm.l_min) / (-rate)
            if reach < lim:
                lim = reach
        if lim < h:
            h = lim
            best = s
            gap_b = ln[s] - prm.l_min
            rate_b = rate
    return best, gap_b, rate_b
"""


def traced_module(variants=()):
    """The traced copy of froth.kernel.rkc, imported from a temporary folder."""
    src = Path(rkc.__file__).read_text()
    edits = [(old, new, 1) for old, new in _EDITS]
    for name in variants:
        edits += VARIANTS[name]
    src = edited(src, edits, "rkc_steps")
    src = src.replace(
        "from froth.kernel.ode import", "from froth.kernel.ode import strain_rate_at,", 1
    )
    src += _BINDING + _OVER.replace("OVERSHOOT_LMIN", repr(float(OVERSHOOT[0])))
    if TRUE_RHO[0]:
        # a long power iteration (power_rho's own loop, 300 iterations to a change of 1e-5) at
        # each step's start, where the stiffness is measured (the same scratch, F0 and held
        # pressures), logged beside the radius the stages were counted for
        from froth.kernel import stiffness

        marker = (
            "            rho = max(RHO_SAFETY * rho_state[RHO_RATIO] * bound, rho_gas)\n"
            "        while True:\n"
        )
        call = (
            "            rho = max(RHO_SAFETY * rho_state[RHO_RATIO] * bound, rho_gas)\n"
            "            rho_true_now, _n = _true_rho(mesh, prm, time, pos, mass, box, w, f0x, f0m, "
            "stage[4:10], len_scale, extras)\n"
            "        while True:\n"
        )
        src = edited(src, [(marker, call)], "rkc_steps")
        body = inspect.getsource(stiffness.power_rho.py_func)
        body = body.replace("def power_rho(", "def _true_rho(").replace(
            "range(RHO_ITERS)", "range(300)"
        )
        body = body.replace("RHO_TOL * sigma", "1e-5 * sigma")
        body = re.sub(r"@njit\([^)]*\)", "@njit(cache=False)", body, count=1)
        src += "\nfrom froth.kernel.stiffness import RHO_EPS, RHO_SEED, _weighted_norm\n\n" + body
    if EPS_DAMP[0] is not None:
        # the method's damping (chebyshev.EPS_DAMP) changed: chebyshev's functions in the copy
        from froth.kernel import chebyshev

        line = "from froth.kernel.chebyshev import MAX_STAGES, rkc_step, stability_length, stages_for\n"
        if src.count(line) != 1:
            raise SystemExit("rkc_steps: chebyshev's import not found in rkc.py")
        src = src.replace(line, "")
        cheb = Path(chebyshev.__file__).read_text()
        cheb = cheb[cheb.index("\nEPS_DAMP = ") + 1 :]
        cheb = "EPS_DAMP = " + repr(EPS_DAMP[0]) + cheb[cheb.index("\n") :]
        src += "\n" + cheb
    return import_copy(src, "rkc_steps_copy")


def summarise(log: np.ndarray, f0_evals: int, rho_evals: float, out: dict) -> dict:
    """The figures of one run from its attempt log."""
    ok = log[:, OK] > 0.5
    acc = log[ok]
    eps = 1e-12
    # what bounded each accepted step (the smallest of the controller's proposal, the shrink
    # limit with the landing, h_max with the call's end)
    by = Counter()
    for r in acc:
        if r[HH] >= r[H] * (1 - eps):
            by["error"] += 1
        elif r[HH] >= r[HGEO] * (1 - eps) and r[HGEO] <= r[HMAX]:
            by["half-length" if r[HALF] <= r[HGEO] * (1 + eps) else "T1 landing"] += 1
        elif r[HH] >= r[HMAX] * (1 - eps):
            by["h_max or end"] += 1
        else:
            by["stage cap"] += 1
    # after a step a limit cut short (shrink or landing), the steps until one the controller
    # set again reached the size proposed before the cut
    stages = Counter(int(s) for s in acc[:, S])
    rejected = log[~ok]
    extra = {}
    gas = {}
    if (acc[:, GAS_Z] > 0.0).any():  # (pressure gas: the held pressures, accepted steps)
        g = acc[acc[:, GAS_Z] > 0.0]
        gas = {
            f"gas_{name}_median": float(np.median(g[:, col]))
            for name, col in (("end", GAS_END), ("change", GAS_CHANGE), ("d", GAS_D), ("z", GAS_Z))
        }
    has = log[:, TRUE] > 0.0
    if has.any():  # (--true-rho)
        q = log[has, RHO] / log[has, TRUE]
        extra = {
            # the radius the stages were counted for over the long power iteration's
            "rho_over_true": [float(x) for x in np.quantile(q, (0.05, 0.25, 0.5, 0.75, 0.95))],
            "rho_over_true_mean": float(q.mean()),
            "true_over_bound_range": [
                float((log[has, TRUE] / log[has, BOUND]).min()),
                float((log[has, TRUE] / log[has, BOUND]).max()),
            ],
            # the stages of every attempt, and what RHO_SAFETY x the long iteration's radius
            # would have taken for the same steps
            "stages_used": int(log[has, S].sum()),
            "stages_at_safety_x_true": int(log[has, S_TRUE].sum()),
            "attempts_below_safety_x_true": int((q < stiffness.RHO_SAFETY).sum()),
            "attempts_below_true": int((q < 1.0).sum()),
        }
    return {
        "steps": int(ok.sum()),
        "attempts": len(log),
        "evaluations": out.get("evaluations"),
        "stage_evaluations": int(log[:, S].sum()),
        "stage_evaluations_rejected": int(rejected[:, S].sum()),
        "fsal_evaluations": int(np.isfinite(log[:, ERR]).sum()),
        "f0_evaluations": f0_evals,
        "stiffness_evaluations": int(rho_evals),
        "mean_stages": float(acc[:, S].mean()),
        "stages": dict(sorted(stages.items())),
        "set_by": dict(by),
        "set_by_stress": int((acc[:, WHICH] > 0.5).sum()),
        "rejected": len(rejected),
        "rejected_nonfinite": int((~np.isfinite(rejected[:, ERR])).sum()),
        # (of the rejected attempts: those whose F0 was evaluated afresh, after a remesh or a
        # T1, and those right after a T1; and the same shares of all attempts)
        "rejected_after_fresh_f0": int((rejected[:, FRESH] > 0.5).sum()),
        "rejected_after_t1": int((rejected[:, SWAP] > 0.5).sum()),
        "attempts_after_fresh_f0": int((log[:, FRESH] > 0.5).sum()),
        "attempts_after_t1": int((log[:, SWAP] > 0.5).sum()),
        "rejected_err_median": float(np.median(rejected[np.isfinite(rejected[:, ERR]), ERR]))
        if len(rejected)
        else None,
        "h_median": float(np.median(acc[:, HH])),
        "h_error_median": float(np.median(acc[acc[:, HH] >= acc[:, H] * (1 - eps), HH])),
        "err_median": float(np.median(acc[:, ERR])),
        "rho_over_bound_median": float(np.median(acc[:, RHO] / acc[:, BOUND])),
        "t1": out.get("t1"),
        **gas,
        **extra,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--command", action="append", default=None)
    ap.add_argument(
        "--start", default=None, help="a datafile to start from (default: the speed foam)"
    )
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--variant", action="append", default=[], choices=sorted(VARIANTS))
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a constant of froth.kernel.run_rkc for the run (T1_SLACK=500)",
    )
    ap.add_argument(
        "--setting", action="append", default=[], metavar="NAME=VALUE",
        help="a session setting after the load (l_max=0.12)",
    )  # fmt: skip
    ap.add_argument(
        "--true-rho", action="store_true",
        help="log a long power iteration's spectral radius at every step (slow)",
    )  # fmt: skip
    ap.add_argument(
        "--overshoot",
        type=float,
        default=OVERSHOOT[0],
        help="the overshoot variant's share of l_min",
    )
    ap.add_argument("--eps", type=float, default=None, help="chebyshev.EPS_DAMP for the run")
    ap.add_argument("--dump", default=None, help="save the attempt log (.npy) of the last command")
    ap.add_argument(
        "--local", action="store_true",
        help="T1s at step ends in every foam (step_choice.local_events true under error control)",
    )  # fmt: skip
    args = ap.parse_args(argv)
    commands = args.command or ["shear 5 rate 1", "shear 1 rate 0.1"]
    start = args.start or str(Path(tradeoff_cache()) / "speed_s11.froth")
    if not Path(start).exists():
        s = _session()
        s.run("voronoi 320 seed 11 area 0.09 mu2 0.22\nrelax 0.5")
        s.dump(start)

    from froth.kernel import run_rkc as driver

    for item in args.set:
        name, value = item.split("=")
        if not hasattr(driver, name):
            raise SystemExit(f"rkc_steps: froth.kernel.run_rkc has no {name}")
        setattr(driver, name, float(value))
    if args.local:
        driver.local_events = lambda n_films, accuracy: bool(np.isfinite(accuracy))
    EPS_DAMP[0] = args.eps
    TRUE_RHO[0] = args.true_rho
    OVERSHOOT[0] = args.overshoot
    traced = traced_module(args.variant)
    logs: list[np.ndarray] = []
    f0 = [0]
    rho = [0.0]

    def run_rkc(mesh, prm, pos, mass, periods, pressure_out, span, rules, logs_, extras, par=None):
        stats = logs_.stats
        big = np.zeros(FIRST + 2 + WIDTH * ROOM)
        big[:FIRST] = stats
        e0 = logs_.rho_state[2]
        out = traced.run_rkc(
            mesh, prm, pos, mass, periods, pressure_out, span, rules, logs_._replace(stats=big),
            extras, par,
        )  # fmt: skip
        stats[:] = big[:FIRST].astype(np.int64)
        n = int(big[FIRST])
        logs.append(big[FIRST + 2 : FIRST + 2 + WIDTH * n].reshape(n, WIDTH).copy())
        f0[0] += int(big[FIRST + 1])
        rho[0] += logs_.rho_state[2] - e0
        return out

    rkc.run_rkc = run_rkc
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = _session()  # warm-up: compile the traced copy
        s.voronoi(16, seed=1, area=0.09)
        s.run("shear 0.01 rate 1")
    for command in commands:
        logs.clear()
        f0[0] = 0
        rho[0] = 0.0
        s = _session()
        s.load(start)
        s.settings.integrator = "rkc"  # (a datafile's settings apply on load)
        for item in args.setting:
            name, value = item.split("=")
            s.settings.set(name, float(value))
        t = time.perf_counter()
        out = s.run(command)[-1]
        wall = time.perf_counter() - t
        log = np.concatenate(logs) if logs else np.zeros((0, WIDTH))
        row = {"command": command, "variant": args.variant + args.set, "wall_s": wall}
        if command.startswith("oscillate"):  # (the section-4 run: G', G'' at omega 1)
            row.update(measures("s4", s.series, s))
        elif np.max(s.series["strain"]) > 0.0:  # (a run without a strain has no G to fit)
            row.update(shear_stats(s))
        row.update(summarise(log, f0[0], rho[0], out))
        if args.dump:
            np.save(args.dump, log)
        print(json.dumps(row) if args.json else row, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
