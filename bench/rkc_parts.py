"""Benchmark: what each function of the RKC step loop costs, one call at a time, mid-run.

    python bench/rkc_parts.py --start FOAM                 # shear 5 rate 1, probe at step 50
    python bench/rkc_parts.py --start FOAM --probe 100 --reps 500 --json

``bench/rkc_breakdown.py`` times the parts of the loop over a whole run; this times the
functions inside them on one real state: a copy of ``froth/kernel/rkc.py`` (built as
``rkc_breakdown.timed_module`` builds its own) that, at the accepted attempt of step
``--probe`` of the first kernel call that gets there, calls each function ``--reps`` times on
the state it has in hand (positions, masses, F, the stages' end, the work arrays) and sums the
CPU clock over them; the call then ends as a blow-up (the probes overwrite work arrays a step
reads) and the script reports microseconds a call. The functions are timed in an order in
which each repeated call sees the same inputs (each writes only what a later probe does not
read, or writes the same values again), so a probe times the function as the step runs it.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rkc_breakdown import _CLOCK, edited, import_copy  # noqa: E402
from tradeoff import _session, relaxed  # noqa: E402

from froth.kernel import rkc  # noqa: E402

# (name, the call as run_rkc's loop makes it at the point of the probe, whether it returns a
# number: summed into a sink that is stored, so that the compiler cannot drop the call)
PROBES = [
    (
        "step_error (the error estimate)",
        "step_error(mesh, prm, box, time, (pos, mass), (yjx, yjm), (f0x, f0m), (fjx, fjm), hh, "
        "err_scale, len_scale, w)",
    ),
    (
        "gas_error (the gas-law error)",
        "gas_error(mesh, hh, yjx, w, mobility_kind(mesh, prm), kd_implicit, p_ref, extras)",
    ),
    ("mesh_areas", "mesh_areas(mesh, w, yjx, w.bub.a_end, extras)"),
    ("spectral_radius (the bound)", "spectral_radius(mesh, prm, w.seg.ln, w.seg.gam, mass, 0.0)"),
    (
        "shrink_limit",
        "shrink_limit(mesh, prm, time, pos, f0x, w.seg.dx, w.seg.dy, w.seg.ln, slack, "
        "shrink_floor)",
    ),
    ("speed", "speed(mesh, f0x, pos, prm, time)"),
    ("cyclic_limit", "cyclic_limit(mesh, prm, mass)"),
    ("rhs (one evaluation)", "rhs(mesh, prm, time + hh, yjx, yjm, box, w, fjx, fjm, extras)"),
    # (two parts of it, on the same state: Eq. 6 with the tension vectors, the pressure jumps;
    # each writes the values the evaluation above left; its point loops are the rest, less
    # ``segments`` below)
    (
        "rhs: tensions (Eq. 6)",
        "tensions(yjm, w.seg.ln, mesh.seg_gamma0, prm.E_hat, prm.E_hat > 0.0, w.seg.dx, "
        "w.seg.dy, w.seg.gam, w.seg.tx, w.seg.ty, w.seg.cs)",
    ),
    (
        "rhs: jumps (the pressure jumps)",
        "jumps(w.bub.pres, mesh.seg_left, mesh.seg_right, prm.p_out, "
        "prm.pressure_mode != PRESSURE_NONE and nb > 0, w.seg.cs)",
    ),
    (
        "gas_pressures (the solve)",
        "gas_pressures(mesh, hh, w, f0x, torus, hh / h_prev if h_prev > 0.0 else 0.0, gas_tol, "
        "cg_pos_tol, mobility_kind(mesh, prm), kd_implicit, extras)",
    ),
    ("gas_start without K", "gas_start(mesh, prm, time, pos, w, f0x, False, extras)"),
    (
        "k_assemble (K)",
        "k_assemble(mesh, w.seg.dx0, w.seg.dy0, w.pt.mob0, w.pt.mobt0, mobility_kind(mesh, prm), "
        "w)",
    ),
    (
        "record_row",
        "record_row(_row, w.seg.dx, w.seg.dy, w.seg.ln, w.seg.gam, time, strain, t1_count, "
        "worst_now, prm.a_av, prm.box_area)",
    ),
    (
        "segments",
        "segments(pos, mesh.seg_a, mesh.seg_b, mesh.seg_wrap, box, w.seg.dx, w.seg.dy, w.seg.ln)",
    ),
    ("needs_topology", "needs_topology(mesh, prm, w.seg.ln)"),
    # (last: it overwrites F at the step's end, which the probes above read; its stages are the
    # step's own, reported beside it)
    (
        "rkc_step (the step's stages)",
        "rkc_step(mesh, prm, pos, mass, (box_ref, strain_ref), time, hh, s, w, stage, box, extras)",
    ),
]
_VALUED = {
    "step_error",
    "spectral_radius",
    "shrink_limit",
    "speed",
    "cyclic_limit",
    "rhs",
    "needs_topology",
}
_MARK = "                ok = np.isfinite(err)\n"


def probed_module(probe: int, reps: int):
    """The copy of froth.kernel.rkc with the probes, imported from a temporary folder."""
    src = Path(rkc.__file__).read_text()
    first = rkc.N_STATS
    lines = [f"                if steps == {probe} and ok:\n", "                    _row = np.empty(ROW_WIDTH)\n"]  # fmt: skip
    lines.append("                    _sink = 0.0\n")
    for i, (_, call) in enumerate(PROBES):
        sink = call.split("(")[0] in _VALUED
        lines += [
            "                    _t = _clock()\n",
            f"                    for _r in range({reps}):\n",
            f"                        _sink += 1.0 * ({call})\n"
            if sink
            else f"                        {call}\n",
            f"                    stats[{first + i}] += _clock() - _t\n",
        ]
    lines += [
        f"                    stats[{first + len(PROBES)}] = 1 if _sink == 0.123456789 else 2\n",
        f"                    stats[{first + len(PROBES) + 1}] = s\n",
        "                    status = BLOWUP\n",
        "                    break\n",
    ]
    edits = [
        ("from numba import njit\n", _CLOCK),
        ("    gas_start,\n", "    gas_start,\n    k_assemble,\n"),
        (
            "from froth.kernel.ode import box_at,",
            "from froth.kernel.ode import jumps, tensions, box_at,",
        ),
        (_MARK, _MARK + "".join(lines)),
    ]
    return import_copy(edited(src, edits, "rkc_parts"), "rkc_parts")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--command", default="shear 5 rate 1")
    ap.add_argument("--section", default="s31", choices=["s31", "s4"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--start", default=None, help="a datafile to start from instead")
    ap.add_argument("--probe", type=int, default=50, help="the step of a kernel call probed")
    ap.add_argument("--reps", type=int, default=300)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    mod = probed_module(args.probe, args.reps)
    first = rkc.N_STATS
    ticks = np.zeros(len(PROBES), np.int64)
    done = [False, 0]

    def run_rkc(mesh, prm, pos, mass, periods, pressure_out, span, rules, logs, extras, par=None):
        stats = logs.stats
        big = np.zeros(first + len(PROBES) + 2, np.int64)
        big[:first] = stats
        out = mod.run_rkc(
            mesh, prm, pos, mass, periods, pressure_out, span, rules, logs._replace(stats=big),
            extras, par,
        )  # fmt: skip
        stats[:] = big[:first]
        if big[first + len(PROBES)] > 0 and not done[0]:
            ticks[:] = big[first : first + len(PROBES)]
            done[0] = True
            done[1] = len(pos)
            done.append(int(big[first + len(PROBES) + 1]))
        return out

    rkc.run_rkc = run_rkc  # (froth.kernel.run_rkc calls it through the module)
    s = _session()
    s.load(args.start or relaxed(args.section, args.seed))
    s.settings.integrator = "rkc"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            s.run(args.command)
        except Exception as e:  # noqa: BLE001 (the probed call ends as a blow-up on purpose)
            if not done[0]:
                raise SystemExit(f"rkc_parts: the run failed before the probe: {e}") from e
    if not done[0]:
        raise SystemExit(f"rkc_parts: no kernel call reached step {args.probe}")
    row = {
        "command": args.command,
        "probe_step": args.probe,
        "reps": args.reps,
        "points": done[1],
        "us_per_call": {name: ticks[i] / args.reps for i, (name, _) in enumerate(PROBES)},
        "stages": done[2],
    }
    # what a stage costs besides its evaluation (the vector updates and the checks)
    per = row["us_per_call"]
    row["us_per_stage_beyond_rhs"] = (
        per["rkc_step (the step's stages)"] / done[2] - per["rhs (one evaluation)"]
    )
    if args.json:
        print(json.dumps(row))
    else:
        print(f"{args.command}: step {args.probe} of a kernel call, {done[1]} points, "
              f"{args.reps} calls each (CPU clock)")  # fmt: skip
        for name, us in row["us_per_call"].items():
            print(f"  {name:36s} {us:8.2f} us")
        print(f"  (rkc_step took {done[2]} stages: {row['us_per_stage_beyond_rhs']:.2f} us a "
              "stage beyond its evaluation)")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
