"""Benchmark: what a parametric boundary costs against the same curve as a formula.

    python bench/boundary_cost.py [--runs 3] [--time 2]
    python bench/boundary_cost.py --micro      # a point's snap, value and arc area alone

`voronoi 100 seed 1 area 0.09 lloyd 5 walls obstacle 0.4` dumped to .fe (its obstacle
constraint 5, `(x - ox)^2 + (y - oy)^2 = radius^2`), and the same dump with the obstacle
rewritten as `boundary 5 parameters 1`, x1: ox + radius*cos(p1), x2: oy + radius*sin(p1) (its
points by their angle p1, its wall pieces `boundary 5`). Each is run `relax TIME` at the default
settings through `froth run`, alternating, RUNS times; printed: each run's wall time (the relax's
own, compilation excluded by a warm-up run), the medians' ratio, and both energies at the end.
With --micro: the circle of radius 0.4 about (1.5, 1) as a boundary and as the formula, 2,000
points 1e-3 off it snapped onto it (``snap_all``), 2,000 values and gradients on it
(``con_eval``) and 2,000 arc areas of its chords (``arc_area``), each the median of 7, in
microseconds a point.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def froth(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "froth", *args], cwd=cwd, capture_output=True,
                          text=True, check=True)  # fmt: skip


def as_boundary(text: str) -> str:
    """The dump with constraint 5 (the obstacle) written as a parametric boundary."""
    par = dict(re.findall(r"parameter (\w+) = (\S+)", text))
    ox, oy = float(par["ox"]), float(par["oy"])
    text = re.sub(
        r"constraint 5\nformula: [^\n]*\n",
        "boundary 5 parameters 1\nx1: ox + radius*cos(p1)\nx2: oy + radius*sin(p1)\n",
        text,
    )
    head, rest = text.split("\nVERTICES\n")
    verts, tail = rest.split("\nEDGES\n")
    out = []
    for line in verts.splitlines():
        m = re.match(r"(\d+) (\S+) (\S+)(.*) constraint 5(.*)$", line)
        if m:
            p = math.atan2(float(m.group(3)) - oy, float(m.group(2)) - ox)
            line = f"{m.group(1)} {p!r}{m.group(4)} boundary 5{m.group(5)}"
        out.append(line)
    tail = tail.replace(" constraint 5 ", " boundary 5 ")
    return head + "\nVERTICES\n" + "\n".join(out) + "\nEDGES\n" + tail


def micro() -> None:
    import numpy as np
    from numba import njit

    from froth.lang.expr import parse as parse_expr
    from froth.lang.formula import compile_curve, compile_formula
    from froth.mesh import constraints as C

    env = {"ox": 1.5, "oy": 1.0, "r": 0.4}

    def program(code, val, names):
        par = np.array([env[n] for n in names], float)
        cons = C.Constraints([C.Constraint(1, "", code, val)], names, par,
                             np.zeros((0, 2), np.int64), np.zeros(0, np.int64))  # fmt: skip
        return (*cons.program(), par)

    names_b: list[str] = []
    names_f: list[str] = []
    curves = {
        "boundary": program(*compile_curve(parse_expr("ox + r*cos(p1)"), parse_expr(
            "oy + r*sin(p1)"), names_b, env, (0.0, 2 * math.pi)), names_b),
        "formula": program(*compile_formula(parse_expr("(x - ox)^2 + (y - oy)^2"),
                                            parse_expr("r^2"), names_f, env), names_f),
    }  # fmt: skip

    @njit
    def values(code, val, par, pts):
        s = 0.0
        for i in range(pts.shape[0]):
            s += C.con_eval(code, val, par, 0, pts[i, 0], pts[i, 1])[0]
        return s

    @njit
    def arcs(code, val, par, pts):
        s = 0.0
        for i in range(pts.shape[0] - 1):
            d0, d1 = pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1]
            s += C.arc_area(code, val, par, pts[i, 0], pts[i, 1], d0, d1, 0)
        return s

    rng = np.random.default_rng(1)
    th = rng.uniform(0, 2 * np.pi, 2000)
    off = np.stack([1.5 + 0.4 * np.cos(th), 1 + 0.4 * np.sin(th)], 1)
    off += 1e-3 * rng.standard_normal((2000, 2))
    ring = np.linspace(0, 2 * np.pi, 2001)
    on = np.stack([1.5 + 0.4 * np.cos(ring), 1 + 0.4 * np.sin(ring)], 1)
    point = np.zeros((2000, 2), np.int64)
    point[:, 1] = -1
    import time

    def snap(code, val, par, pts):
        C.snap_all(point, code, val, par, pts.copy())

    for name, prog in curves.items():
        row = []
        for what, run, pts in (("snap", snap, off), ("value", values, on), ("arc", arcs, on)):
            run(*prog, pts)  # (compiles)
            ts = []
            for _ in range(7):
                t = time.perf_counter()
                run(*prog, pts)
                ts.append(time.perf_counter() - t)
            row.append(f"{what} {statistics.median(ts) / 2000 * 1e6:.2f} us")
        print(name, ", ".join(row))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--time", type=float, default=2.0)
    ap.add_argument("--micro", action="store_true")
    a = ap.parse_args()
    if a.micro:
        micro()
        return
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "make.froth").write_text(
            'voronoi 100 seed 1 area 0.09 lloyd 5 walls obstacle 0.4\ndump "formula.fe"\n'
        )
        froth("run", "make.froth", cwd=d)
        (d / "boundary.fe").write_text(as_boundary((d / "formula.fe").read_text()))
        times: dict[str, list[float]] = {"formula": [], "boundary": []}
        energy = {}
        for k in range(a.runs + 1):
            for name in times:
                (d / "r.froth").write_text(
                    f'load "{name}.fe"\nrelax {a.time}\nprintf "= %.15g\\n", total_energy\n'
                )
                r = froth("run", "r.froth", "--json", cwd=d)
                o = next(json.loads(ln) for ln in r.stdout.splitlines() if '"relax"' in ln)
                energy[name] = next(ln for ln in r.stderr.splitlines() if ln.startswith("="))
                if k:  # (the first round compiles)
                    times[name].append(o["wall_time"])
                    print(name, f"{o['wall_time']:.3f} s", o["steps"], "steps", flush=True)
        ratio = statistics.median(times["boundary"]) / statistics.median(times["formula"])
        print(f"median ratio boundary / formula: {ratio:.2f}")
        print("energies:", energy)


if __name__ == "__main__":
    main()
