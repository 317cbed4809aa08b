"""The towed obstacle's drag against a tight reference: what an accuracy setting (or a kernel
change, run from its own tree) costs and gives in bench/obstacle.py's scene.

The scene is bench/obstacle.py's (1,000 bubbles in a channel of width 2 past a circle of
radius 0.15, E_hat 0, l_min 0.01, l_max 0.04), settled by `relax 0.2` once and dumped; then
each run loads the dump, tows the obstacle at 0.1 with its film ends sliding on it
(`constraint[3].vx = 0.1`, `constraint[3].slip = 1`) for ``--samples`` × `relax --dt`, and
reads `constraint[3].fx` and `.fy` after each. Every run starts from the same dump, so the
drags differ only by the integration. Printed: the steps, evaluations and CPU time of each
run, and the RMS and largest difference of its drags from the reference run's
(docs/performance-history.md, "The obstacle benchmark's whole run").

    python bench/obstacle_accuracy.py                          # the default against 1e-6
    python bench/obstacle_accuracy.py --accuracy 1e-3,1e-4 --json
    python bench/obstacle_accuracy.py --reference ref.json     # a saved reference run
    python bench/obstacle_accuracy.py --save ref.json --accuracy 1e-6
    python bench/obstacle_accuracy.py --seed 2 --json            # another settled foam
"""

from __future__ import annotations

import argparse
import io
import json
import os
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.dirname(__file__))

from obstacle import SCENE, SPEED  # noqa: E402  (the benchmark's scene, one home)

import froth  # noqa: E402

# the dump keeps the scene's settings (E_hat, l_min, l_max, progress): a load restores them
TOW = f"""load "{{dump}}"
constraint[3].vx = {SPEED}
constraint[3].slip = 1
"""


def settle(n: int, dump: str, seed: int = 1) -> None:
    scene = SCENE.format(n=n, seed=seed, width=2.0, radius=0.15)
    froth.Session(out=io.StringIO()).run(f'{scene}relax 0.2\ndump "{dump}"\n')


def tow(dump: str, accuracy: str, samples: int, dt: float) -> dict:
    """One run from the dump: its counts and the drag after each `relax dt`."""
    s = froth.Session(out=io.StringIO())  # (the summaries not printed)
    s.run(TOW.format(dump=dump))
    if accuracy != "default":
        s.run(f"set accuracy {accuracy}")
    rows, steps, evals = [], 0, 0
    c0 = time.process_time()
    for _ in range(samples):
        res = s.run(f"relax {dt}")
        r = next(r for r in res if r.get("command") == "relax")
        steps += r.get("steps", 0)
        evals += r.get("evaluations", 0)
        s.run("bench_fx := constraint[3].fx\nbench_fy := constraint[3].fy")
        rows.append([s.variables["bench_fx"], s.variables["bench_fy"]])
    return {
        "accuracy": accuracy,
        "steps": steps,
        "evaluations": evals,
        "cpu_s": round(time.process_time() - c0, 3),
        "t1": len(s.foam.t1_log),
        "drags": rows,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1, help="the foam's voronoi seed (1: the bench's)")
    ap.add_argument("--accuracy", default="default", help="comma-separated; 'default' for 1e-3")
    ap.add_argument("--reference", help="a reference run saved with --save (else one at 1e-6)")
    ap.add_argument("--save", help="save the first run here (a reference for later trees)")
    ap.add_argument("--samples", type=int, default=40)
    ap.add_argument("--dt", type=float, default=0.01)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        dump = os.path.join(tmp, "settled.froth")
        settle(a.n, dump, a.seed)
        runs = [tow(dump, acc.strip(), a.samples, a.dt) for acc in a.accuracy.split(",")]
        if a.save:
            with open(a.save, "w") as f:
                json.dump(runs[0], f)
        if a.reference:
            with open(a.reference) as f:
                ref = json.load(f)
        else:
            ref = tow(dump, "1e-6", a.samples, a.dt)
    b = np.asarray(ref["drags"], float)
    for r in runs:
        e = np.asarray(r["drags"], float) - b
        r["rms_error"] = float(np.sqrt(np.mean(e**2)))
        r["max_error"] = float(np.abs(e).max())
        r["fx_errors"] = e[:, 0].tolist()  # (to pool over seeds: --seed)
    if a.json:
        reference = {k: ref[k] for k in ref if k != "drags"}
        print(json.dumps({"seed": a.seed, "reference": reference, "runs": runs}))
        return
    print(f"reference: accuracy {ref['accuracy']}, {ref['steps']} steps")
    print("accuracy   steps  evaluations  cpu_s  rms_error  max_error")
    for r in runs:
        print(
            f"{r['accuracy']:>8} {r['steps']:>7} {r['evaluations']:>12} {r['cpu_s']:>6.2f}"
            f" {r['rms_error']:>10.4f} {r['max_error']:>10.4f}"
        )


if __name__ == "__main__":
    main()
