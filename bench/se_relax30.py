"""Benchmark: a 30-bubble foam brought to rest by froth's Newton and by Surface Evolver.

    python bench/se_relax30.py --json

The foam: ``voronoi 30 seed 1 area 0.03``, E_hat 0, pressure exact (fixed areas, as Surface
Evolver's fixed body volumes), relaxed by the dynamics for t = 0.05 and by ``relax until 1e-3``
(near rest, so that no T1 is needed on the way: Surface Evolver would not make one). From that
state, written once as a .froth and as a Surface Evolver .fe (froth's writer):

  froth  ``relax until 1e-10`` (Newton on the constrained energy), wall time, median of 5;
  SE     ``evolver -f``: ``unset body[30] target`` (on a torus one area is redundant), ``g 10``,
         ``hessian_seek`` x 3, timed by Evolver's own ``clock`` (start-up and file reading
         excluded), median of 5.

The two do not minimise quite the same discrete problem: froth's interior points move only
normally to their film (Eq. 1), Surface Evolver's slide freely, so its rest state is shorter
(reported: the two total lengths). Needs ``evolver`` (Debian package evolver-nox).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from froth.interp.session import Session
from froth.mesh import writers

SE_COMMANDS = """unset body[30] target
t0 := clock
g 10
hessian_seek
hessian_seek
hessian_seek
printf "SECONDS %.6f\\n", clock - t0
printf "ENERGY %.15f\\n", total_energy
q
q
"""


def length(foam) -> float:
    d = foam.seg_vectors()
    return float(np.sum(np.hypot(d[:, 0], d[:, 1])))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="froth_se_"))
    s = Session()
    s.voronoi(30, seed=1, area=0.03)
    s.run("set E_hat 0\nset pressure exact\nrelax 0.05\nrelax until 1e-3")
    near = work / "near.froth"
    s.dump(str(near))
    (work / "near.fe").write_text(writers.dumps_fe(s.foam, s.settings))
    walls, out, rest = [], None, None
    for _ in range(args.repeat):
        r = Session()
        r.load(str(near))
        t = time.perf_counter()
        out = r.run("relax until 1e-10")[-1]
        walls.append(time.perf_counter() - t)
        rest = r.foam
    row = {
        "froth_wall_s": statistics.median(walls),
        "froth_newton_iterations": out.get("newton_iterations"),
        "froth_residual": out.get("residual"),
        "froth_length": length(rest),
        "points": rest.n_points,
    }
    evolver = shutil.which("evolver")
    if evolver is None:
        row["se"] = "evolver is not installed (apt-get install evolver-nox)"
    else:
        (work / "run.cmd").write_text(SE_COMMANDS)
        secs, energy = [], None
        for _ in range(args.repeat):
            p = subprocess.run(
                [evolver, "-f", str(work / "run.cmd"), str(work / "near.fe")],
                capture_output=True, text=True, timeout=120,
            )  # fmt: skip
            # (Evolver echoes the command lines too: only a number counts)
            m = re.search(r"^SECONDS ([-+0-9.eE]+)$", p.stdout, re.M)
            e = re.search(r"^ENERGY ([-+0-9.eE]+)$", p.stdout, re.M)
            if m is None or e is None:
                row["se"] = "evolver did not finish: " + p.stdout[-400:]
                break
            secs.append(float(m.group(1)))
            energy = float(e.group(1))
        if secs:
            row["se_clock_s"] = statistics.median(secs)
            row["se_length"] = energy
    print(json.dumps(row) if args.json else row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
