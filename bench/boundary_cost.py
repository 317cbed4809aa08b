"""Benchmark: what a parametric boundary costs against the same curve as a formula.

    python bench/boundary_cost.py [--runs 3] [--time 2]

`voronoi 100 seed 1 area 0.09 lloyd 5 walls obstacle 0.4` dumped to .fe (its obstacle
constraint 5, `(x - ox)^2 + (y - oy)^2 = radius^2`), and the same dump with the obstacle
rewritten as `boundary 5 parameters 1`, x1: ox + radius*cos(p1), x2: oy + radius*sin(p1) (its
points by their angle p1, its wall pieces `boundary 5`). Each is run `relax TIME` at the default
settings through `froth run`, alternating, RUNS times; printed: each run's wall time (the relax's
own, compilation excluded by a warm-up run), the medians' ratio, and both energies at the end.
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--time", type=float, default=2.0)
    a = ap.parse_args()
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
