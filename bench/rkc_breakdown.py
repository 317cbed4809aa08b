"""Benchmark: where the RKC kernel's time goes, part by part, in one run as the user runs it.

    python bench/rkc_breakdown.py                       # section-3.1 foam, shear 5 rate 1
    python bench/rkc_breakdown.py --command "shear 5 rate 0.1" --json

numba has no profiler, so this builds a timed copy of ``froth/kernel/rkc.py`` in a temporary
folder: the same source with CPU-clock reads (libc ``clock()``, called from nopython code
through ctypes) around each part of ``run_rkc``'s step loop, summed into spare counters. The
copy replaces ``run_rkc`` for the run; the rest of froth is untouched. Each marker the copy
needs must occur exactly once in the source, or the script stops saying which: a change to the
loop shows up here instead of as wrong figures. The clock reads cost ~1 us each (a dozen a
step), included in the parts; the remesh, the T1 pass and the work arrays rebuilt after them
are parts of their own, "the rest of the kernel" is its time in no part; Python's share is
the run's wall time minus the kernel's.
The copy cannot be cached (ctypes pointers), so it compiles at every start (~1 min).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import re
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from tradeoff import _session, relaxed  # noqa: E402

from froth.kernel import rkc  # noqa: E402

# (part, marker in run_rkc, where the clock read goes): each part runs from the previous
# read to this one
PARTS = [
    "segments and the topology check",
    "fresh F0 (after a remesh or a kernel call's start)",
    "areas and the record row",
    "spectral radius, shrink and cyclic limits",
    "gas pressures: start and K",
    "stiffness measurement (power iteration, every 100 steps)",
    "gas pressures: the solve",
    "RKC stages",
    "FSAL evaluation",
    "gas-law error",
    "error estimate",
    "accept",
    "remesh (splits and merges, and the mesh rebuilt)",
    "T1 pass (the swaps in the kernel)",
    "work arrays after a remesh or a T1",
    "the call's start (work arrays sized and set)",
]
FIRST = rkc.N_STATS  # the first spare counter (run_rkc's own are 0 .. N_STATS - 1)

_EDITS = [
    (
        "        if not seg_known:  # (the same function of the same positions and box",
        "        _c0 = _clock()\n"
        "        if not seg_known:  # (the same function of the same positions and box",
    ),
    (
        "        if not have_f0:\n",
        "        stats[7] += _clock() - _c0\n        _c0 = _clock()\n        if not have_f0:\n",
    ),
    (
        "        # area error and the record row (state at the start of the step)\n",
        "        stats[8] += _clock() - _c0\n        _c0 = _clock()\n",
    ),
    (
        "        if measured:\n            bound = spectral_radius(",
        "        stats[9] += _clock() - _c0\n        _c0 = _clock()\n"
        "        if measured:\n            bound = spectral_radius(",
    ),
    (
        "        if implicit_gas:  # F0 at the pressures held so far, from which each attempt",
        "        stats[10] += _clock() - _c0\n        _c0 = _clock()\n"
        "        if implicit_gas:  # F0 at the pressures held so far, from which each attempt",
    ),
    (
        "        if measured:\n            # (here: what follows",
        "        stats[11] += _clock() - _c0\n        _c0 = _clock()\n"
        "        if measured:\n            # (here: what follows",
    ),
    (
        "        while True:\n            hh = min(h, h_max, h_geo, t_end - time)\n",
        "        stats[12] += _clock() - _c0\n"
        "        while True:\n            hh = min(h, h_max, h_geo, t_end - time)\n",
    ),
    (
        "            if implicit_gas:\n                gas_pressures(",
        "            _c0 = _clock()\n            if implicit_gas:\n                gas_pressures(",
    ),
    (
        "            ok = rkc_step(\n",
        "            stats[13] += _clock() - _c0\n            _c0 = _clock()\n"
        "            ok = rkc_step(\n",
    ),
    (
        "            evals += s\n",
        "            evals += s\n            stats[14] += _clock() - _c0\n            _c0 = _clock()\n",
    ),
    (
        "                if implicit_gas:\n                    gas_error(\n",
        "                stats[15] += _clock() - _c0\n                _c0 = _clock()\n"
        "                if implicit_gas:\n                    gas_error(\n",
    ),
    (
        "                err = step_error(\n",
        "                stats[16] += _clock() - _c0\n                _c0 = _clock()\n"
        "                err = step_error(\n",
    ),
    (
        "                ok = np.isfinite(err)\n",
        "                ok = np.isfinite(err)\n                stats[17] += _clock() - _c0\n",
    ),
    (
        "        # accept; fixed points move only with the affine shear",
        "        _c0 = _clock()\n        # accept; fixed points move only with the affine shear",
    ),
    (
        "        steps += 1\n",
        "        steps += 1\n        stats[18] += _clock() - _c0\n",
    ),
    (
        "                pos, mass, mesh, ns, nm = remesh_mesh(mesh, prm, pos, mass, box, w.seg.ln, extras)\n",
        "                _c1 = _clock()\n"
        "                pos, mass, mesh, ns, nm = remesh_mesh(mesh, prm, pos, mass, box, w.seg.ln, extras)\n"
        "                stats[19] += _clock() - _c1\n",
    ),
    (
        "                    n_before = n_events\n",
        "                    n_before = n_events\n                    _c1 = _clock()\n",
    ),
    (
        "                    swapped = n_events > n_before\n",
        "                    swapped = n_events > n_before\n"
        "                    stats[20] += _clock() - _c1\n",
    ),
    (
        "                keep = implicit_gas and not swapped\n",
        "                _c1 = _clock()\n                keep = implicit_gas and not swapped\n",
    ),
    (
        "                f0x, f0m, fjx, fjm, y1x, y1m, y2x, y2m, yjx, yjm = stage\n"
        "                if swapped:\n",
        "                f0x, f0m, fjx, fjm, y1x, y1m, y2x, y2m, yjx, yjm = stage\n"
        "                stats[21] += _clock() - _c1\n"
        "                if swapped:\n",
    ),
]
_EDITS += [
    (
        "    S = len(mass)\n    nb = len(mesh.bubble_start) - 1\n",
        "    _cs = _clock()\n    S = len(mass)\n    nb = len(mesh.bubble_start) - 1\n",
    ),
    (
        "    status = DONE\n    while steps < max_steps:\n",
        "    stats[22] += _clock() - _cs\n    status = DONE\n    while steps < max_steps:\n",
    ),
]
_CLOCK = (
    "from numba import njit\nimport ctypes\n\n_clock = ctypes.CDLL(None).clock\n"
    "_clock.restype = ctypes.c_long\n_clock.argtypes = ()\n"
)


def edited(src: str, edits, who: str) -> str:
    """``src`` with each edit (old, new) or (old, new, count) made, each ``old`` found exactly
    ``count`` times (1 if not given): the benches' copies of froth.kernel.rkc (rkc_breakdown,
    rkc_parts, rkc_remesh, rkc_steps) fail loudly when rkc.py has moved under a marker."""
    for old, new, *count in edits:
        want = count[0] if count else 1
        n = src.count(old)
        if n != want:
            raise SystemExit(f"{who}: marker found {n} times in rkc.py:\n{old}")
        src = src.replace(old, new)
    return src


def import_copy(src: str, name: str):
    """Import ``src``, an edited copy of froth.kernel.rkc, as module ``name`` from a temporary
    folder."""
    path = Path(tempfile.mkdtemp(prefix=f"froth-{name}-")) / f"{name}.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "cannot cache": ctypes pointers
        spec.loader.exec_module(mod)
    return mod


def timed_module():
    """The timed copy of froth.kernel.rkc, imported from a temporary folder."""
    # (the edits name the parts' counters from 7; they go after run_rkc's own N_STATS)
    edits = [
        (old, re.sub(r"stats\[(\d+)\]", lambda m: f"stats[{int(m[1]) - 7 + FIRST}]", new))
        for old, new in [("from numba import njit\n", _CLOCK), *_EDITS]
    ]
    return import_copy(edited(Path(rkc.__file__).read_text(), edits, "rkc_breakdown"), "rkc_timed")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--command", default="shear 5 rate 1")
    ap.add_argument("--section", default="s31", choices=["s31", "s4"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--accuracy", type=float, default=None)
    ap.add_argument("--start", default=None, help="a datafile to start from instead")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    timed = timed_module()
    clocks = np.zeros(len(PARTS), np.int64)
    kernel = [0.0, 0]

    def run_rkc(mesh, prm, pos, mass, periods, pressure_out, span, rules, logs, extras, par=None):
        stats = logs.stats
        big = np.zeros(FIRST + len(PARTS), np.int64)
        big[:FIRST] = stats
        t = time.process_time()
        out = timed.run_rkc(
            mesh, prm, pos, mass, periods, pressure_out, span, rules, logs._replace(stats=big),
            extras, par,
        )  # fmt: skip
        kernel[0] += time.process_time() - t
        kernel[1] += 1
        stats[:] = big[:FIRST]
        clocks[:] += big[FIRST:]
        return out

    rkc.run_rkc = run_rkc  # (froth.kernel.run_rkc calls it through the module)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = _session()  # warm-up: compile the timed copy
        s.voronoi(16, seed=1, area=0.09)
        s.run("shear 0.01 rate 1")
    clocks[:] = 0
    kernel[:] = [0.0, 0]
    s = _session()
    s.load(args.start or relaxed(args.section, args.seed))
    s.settings.integrator = "rkc"
    if args.accuracy is not None:
        s.settings.accuracy = args.accuracy
    t, c = time.perf_counter(), time.process_time()
    out = s.run(args.command)[-1]
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    parts = {name: clocks[i] / 1e6 for i, name in enumerate(PARTS)}
    parts["the rest of the kernel"] = kernel[0] - sum(parts.values())
    parts["Python (T1s, upkeep, the record)"] = cpu - kernel[0]
    row = {
        "command": args.command,
        "section": args.section,
        "wall_s": wall,
        "cpu_s": cpu,
        "kernel_calls": kernel[1],
        "steps": out.get("steps"),
        "evaluations": out.get("evaluations"),
        "t1": out.get("t1"),
        "points": s.foam.n_points,
        "parts_s": parts,
    }
    if args.json:
        print(json.dumps(row))
    else:
        print(f"{args.command} ({args.section}): {wall:.2f} s, {row['steps']} steps, "
              f"{row['evaluations']} evaluations, {row['t1']} T1s, {kernel[1]} kernel calls")  # fmt: skip
        for name, sec in parts.items():
            print(f"  {name:48s} {sec:6.3f} s  {100 * sec / wall:5.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
