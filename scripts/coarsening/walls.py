"""Coarsening with walls (docs/coarsening.md, "T2s at walls and at fixed points"): 200 bubbles
in a closed box and in a channel (periodic in x, walls at y = 0 and y = 1), `set diffusion
0.1`, ten `relax 0.2`, default settings otherwise, through `froth run` as a user runs it; every state dumped and
validated (froth.mesh.validate); prints a row per relax and the T2s at the walls (those with
the outside, 0, among their neighbours).

    python scripts/coarsening/walls.py            # the box and the channel
    python scripts/coarsening/walls.py walls      # the box only (or: channel, channel2, torus)
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

SCENES = {
    "walls": "voronoi 200 seed 1 area 0.01 walls",
    "channel": "voronoi 200 seed 1 area 0.01 channel 1",
    # (docs/coarsening.md, "A triangle whose film shrinks away": these two stopped on one)
    "channel2": "voronoi 200 seed 2 area 0.01 channel 1",
    "torus": "voronoi 200 seed 1 area 0.01",
}
ROW = 'printf "= %g %d %d %.17g %.17g\\n", time, count(body, id), t2.count, '
ROW += "sum(bubble, target_area), sum(bubble, area)"


def run(name: str, relaxes: int = 10, dt: float = 0.2) -> None:
    repo = Path(__file__).resolve().parents[2]
    sys.path.insert(0, str(repo))  # (this checkout's froth, as the run's)
    from froth.lang.datafile import load
    from froth.mesh.validate import validate

    lines = [SCENES[name], "set diffusion 0.1", ROW, 'dump "s0.froth"']
    for k in range(1, relaxes + 1):
        lines += [f"relax {dt}", ROW, f'dump "s{k}.froth"']
    lines.append("t2")
    env = dict(os.environ, PYTHONPATH=str(repo) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "c.froth").write_text("\n".join(lines) + "\n")
        t0 = time.process_time()
        before = os.times()
        r = subprocess.run([sys.executable, "-m", "froth", "run", "c.froth", "--json"],
                           cwd=tmp, env=env, capture_output=True, text=True)  # fmt: skip
        after = os.times()
        if r.returncode != 0:
            sys.exit(r.stderr)
        mass = []  # the films' surfactant (a wall piece's mass is its length: not counted)
        for k in range(relaxes + 1):
            foam = load(Path(tmp) / f"s{k}.froth").foam
            validate(foam)
            films = (
                slice(None)
                if foam.constraints is None
                else foam.constraints.film_con[foam.seg_film()] < 0
            )
            mass.append(float(foam.seg_mass[films].sum()))
    rows = [ln.split()[1:] for ln in r.stderr.splitlines() if ln.startswith("=")]
    log = next(json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith('{"command": "t2"'))
    gas0, area0 = float(rows[0][3]), float(rows[0][4])
    print(f"{SCENES[name]}, set diffusion 0.1, {relaxes} x relax {dt}: every state valid")
    print("   t  bubbles  T2s  gas drift  area drift  surfactant drift")
    for (t, n, c, gas, area), m in zip(rows, mass, strict=True):
        print(f"{float(t):4.1f}  {int(n):7d}  {int(c):3d}  {abs(float(gas) - gas0) / gas0:9.1e}"
              f"  {abs(float(area) - area0) / area0:10.1e}  {abs(m - mass[0]) / mass[0]:16.1e}")  # fmt: skip
    kinds = Counter(
        ("wall lens" if len(e["neighbours"]) == 2 else "wall triangle")
        if e["neighbours"].count(0) == 1
        else ("corner" if e["neighbours"].count(0) == 2 else "free")
        for e in log["events"]
    )
    cpu = (after.children_user + after.children_system) - (
        before.children_user + before.children_system
    )
    print(f"T2s: {dict(kinds)}; {cpu:.1f} s of CPU ({time.process_time() - t0:.1f} s here)")


if __name__ == "__main__":
    for name in sys.argv[1:] or ["walls", "channel"]:
        run(name)
