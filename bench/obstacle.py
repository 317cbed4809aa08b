"""The obstacle benchmark of the scenes issue: a channel of 1,000 bubbles past a circular
obstacle, driven until the foam has moved 5 obstacle diameters past it (docs/scenes.md,
docs/performance-history.md "Obstacles (24 Dec 2026)").

The scene is scripts/scenes/obstacle_drag.froth's at 1,000 bubbles: bubbles of area 0.01
(d = 0.1), a channel of width 2 (length 5.07), walls that hold their film ends, an obstacle
of radius 0.15 (2R/d = 3) moved in steps of d/20 with `relax 0.05` after each (speed 0.1),
l_min 0.01, l_max 0.04, E_hat 0. The figure is the wall time per unit of the obstacle's
travel (wall and CPU time: the machine is shared), measured over ``--travel`` (default 0.1, 20 steps, after the foam's first
`relax 0.2`), and the run the issue names (5 diameters, 1.5) extrapolated from it.

``--mode towed`` (the default) tows the obstacle at the same mean speed instead,
`constraint[3].vx = 0.1` with its film ends sliding on it (`constraint[3].slip = 1`, as the
steps' obstacle lets them), and one `relax` for the whole travel; ``--mode steps`` is the
quasi-static steps above.

    python bench/obstacle.py                  # the table
    python bench/obstacle.py --json           # one JSON object
    python bench/obstacle.py --travel 1.5     # the whole run the issue names
    python bench/obstacle.py --mode steps     # the quasi-static steps
"""

from __future__ import annotations

import argparse
import io
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import froth  # noqa: E402

SCENE = """set E_hat 0
set l_min 0.01
set l_max 0.04
set progress off
voronoi {n} seed {seed} area 0.01 lloyd 5 channel {width} obstacle {radius}
constraint[1].slip = 0
constraint[2].slip = 0
"""
STEP = 0.005  # the obstacle's step: d / 20
RELAX = 0.05  # the relaxation after each step


SPEED = 0.1  # the steps' mean speed (STEP / RELAX), the towed obstacle's speed


def run(
    n: int,
    width: float,
    radius: float,
    travel: float,
    mode: str = "towed",
    speed: float = SPEED,
    accuracy: float | None = None,
) -> dict:
    s = froth.Session(out=io.StringIO())  # (the summaries not printed: --json is one line)
    t0 = time.perf_counter()
    s.run(SCENE.format(n=n, seed=1, width=width, radius=radius))
    if accuracy is not None:
        s.run(f"set accuracy {accuracy}")
    t_gen = time.perf_counter() - t0
    t0 = time.perf_counter()
    s.run("relax 0.2")
    t_settle = time.perf_counter() - t0
    steps = max(1, round(travel / STEP))
    t1_before = len(s.foam.t1_log)
    t0, c0 = time.perf_counter(), time.process_time()
    if mode == "towed":
        duration = steps * STEP / speed
        res = s.run(f"constraint[3].vx = {speed}\nconstraint[3].slip = 1\nrelax {duration}")
        summary = next((r for r in res if r.get("command") == "relax"), {})
    else:
        for _ in range(steps):
            s.run(f"ox := ox + {STEP}\nrelax {RELAX}")
        summary = {}
    t_run = time.perf_counter() - t0
    c_run = time.process_time() - c0  # (the machine is shared: CPU time is the fair figure)
    per_unit = t_run / (steps * STEP)
    cpu_unit = c_run / (steps * STEP)
    return {
        "mode": mode,
        "speed": speed if mode == "towed" else SPEED,
        "accuracy": accuracy,
        "n": n,
        "width": width,
        "radius": radius,
        "points": int(s.foam.n_points),
        "generate_s": round(t_gen, 3),
        "settle_s": round(t_settle, 3),
        "travel": steps * STEP,
        "run_s": round(t_run, 3),
        "s_per_unit_travel": round(per_unit, 3),
        "five_diameters_s": round(per_unit * 10 * radius, 1),
        "run_cpu_s": round(c_run, 3),
        "cpu_s_per_unit_travel": round(cpu_unit, 3),
        "five_diameters_cpu_s": round(cpu_unit * 10 * radius, 1),
        "t1": len(s.foam.t1_log) - t1_before,
        "steps": summary.get("steps"),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--width", type=float, default=2.0)
    ap.add_argument("--radius", type=float, default=0.15)
    ap.add_argument("--travel", type=float, default=0.1)
    ap.add_argument("--mode", choices=("towed", "steps"), default="towed")
    ap.add_argument("--speed", type=float, default=SPEED, help="the towed obstacle's speed")
    ap.add_argument("--accuracy", type=float, default=None, help="set accuracy (default: 1e-3)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    out = run(a.n, a.width, a.radius, a.travel, a.mode, a.speed, a.accuracy)
    if a.json:
        print(json.dumps(out))
        return
    for k, v in out.items():
        print(f"{k:20s} {v}")


if __name__ == "__main__":
    main()
