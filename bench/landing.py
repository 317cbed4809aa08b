"""Benchmark: T1s landed on against T1s done at step ends, in the foams that land them (the
default integrator, dt auto: docs/physics.md, "Local events at step ends").

    python bench/landing.py --json                      # the speed foam, then the accuracy runs
    python bench/landing.py --only speed --json         # shear 5 rate 1, shear 1 rate 0.1
    python bench/landing.py --only accuracy --seeds 1,2,3 --json

Variants (every one the default settings; only how a T1 meets the step differs):
  landed        as froth runs a foam of fewer films than 1 / the local tolerance: the step that
                would carry a film past l_min is cut to land on it, and the step restarts from
                at most run_rkc.RKC_RESTART_STEP after the swap (the controller's memory reset)
  ends          step_choice.local_events made true in every foam: no landing; the T1 is done at
                the end of the step that took its film below l_min (segments may shrink to
                run_rkc.T1_SHRINK_FLOOR l_min in a step), the step and the controller's
                memory go on (h_restart inf), F0 evaluated afresh
  ends_restart  the same, but the step after a T1 restarts from at most --restart (default
                RKC_RESTART_STEP) and the controller's memory is reset, as after a landing

"speed": the speed target's foam (``bench/targets.py --only speed``: voronoi 320 seed 11
area 0.09 mu2 0.22, relax 0.5), each variant and forward Euler (``integrator explicit``, dt
auto) in one process: wall and CPU seconds, steps, evaluations, T1s, G (and sigma_M, sigma_Y
at rate 1). "accuracy": bench/tradeoff.py's foams (section 4 oscillate 1 1 cycles 2 and
section 3.1 shear 5 rate 1, each seed relaxed once), every variant against forward Euler dt
auto on the same foam: the relative errors of G', G'' and of G, sigma_M, sigma_Y.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import targets  # noqa: E402
import tradeoff  # noqa: E402

from froth.kernel import run_rkc  # noqa: E402

VARIANTS = ("landed", "ends", "ends_restart")
_LOCAL_EVENTS = run_rkc.local_events


def use(variant: str, restart: float) -> None:
    """Set froth.kernel.run_rkc up for one variant (its driver reads these at each call)."""
    if variant not in VARIANTS:
        raise SystemExit(f"landing: no variant {variant!r} (one of {', '.join(VARIANTS)})")
    if variant == "landed":
        run_rkc.local_events = _LOCAL_EVENTS
    else:
        run_rkc.local_events = lambda n_films, accuracy: math.isfinite(accuracy)
    run_rkc.RKC_LOCAL_RESTART = restart if variant == "ends_restart" else math.inf


def speed(variants, restart, emit) -> None:
    start = Path(targets.tradeoff_cache()) / "speed_s11.froth"
    if not start.exists():
        s = tradeoff._session()
        s.run("voronoi 320 seed 11 area 0.09 mu2 0.22\nrelax 0.5")
        s.dump(str(start))
    for command in ("shear 5 rate 1", "shear 1 rate 0.1"):
        fe = None
        for variant in ["explicit", *variants]:  # (forward Euler first: the ratios' base)
            s = tradeoff._session()
            s.load(str(start))
            use("landed" if variant == "explicit" else variant, restart)
            s.settings.integrator = "explicit" if variant == "explicit" else "rkc"
            t, c = time.perf_counter(), time.process_time()
            out = s.run(command)[-1]
            row = {
                "run": "speed",
                "command": command,
                "variant": variant,
                "wall_s": time.perf_counter() - t,
                "cpu_s": time.process_time() - c,
                "steps": out["steps"],
                "evaluations": out.get("evaluations"),
                "t1": len(s.foam.t1_log),
                **targets.shear_stats(s),
            }
            if fe is None:
                fe = row
            else:  # (forward Euler's time over this variant's; G against forward Euler's)
                row["ratio_wall"] = fe["wall_s"] / row["wall_s"]
                row["ratio_cpu"] = fe["cpu_s"] / row["cpu_s"]
                row["G_rel_diff"] = abs(row["G"] - fe["G"]) / abs(fe["G"])
            emit(row)
        use("landed", restart)


def accuracy(variants, restart, sections, seeds, emit) -> None:
    for section in sections:
        for seed in seeds:
            use("landed", restart)
            _, out, series, sess = tradeoff.run(section, seed, "explicit")
            ref = tradeoff.measures(section, series, sess)
            emit(
                {
                    "run": "accuracy", "section": section, "seed": seed, "variant": "explicit",
                    "steps": out["steps"], "t1": len(sess.foam.t1_log), **ref,
                }
            )  # fmt: skip
            for variant in variants:
                use(variant, restart)
                _, out, series, sess = tradeoff.run(section, seed, "rkc")
                got = tradeoff.measures(section, series, sess)
                row = {
                    "run": "accuracy",
                    "section": section,
                    "seed": seed,
                    "variant": variant,
                    "steps": out["steps"],
                    "evaluations": out.get("evaluations"),
                    "t1": len(sess.foam.t1_log),
                }
                row.update({f"err_{k}": abs(got[k] - ref[k]) / abs(ref[k]) for k in got})
                emit(row)
    use("landed", restart)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--only", choices=("speed", "accuracy"), default=None)
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--restart", type=float, default=run_rkc.RKC_RESTART_STEP)
    ap.add_argument("--sections", default="s4,s31")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument(
        "--set", action="append", default=[], metavar="NAME=VALUE",
        help="a constant of froth.kernel.run_rkc for every variant (T1_SLACK=5000)",
    )  # fmt: skip
    args = ap.parse_args(argv)
    for item in args.set:
        name, value = item.split("=")
        if not hasattr(run_rkc, name):
            raise SystemExit(f"landing: froth.kernel.run_rkc has no {name}")
        setattr(run_rkc, name, float(value))
    variants = args.variants.split(",")
    for v in variants:
        use(v, args.restart)
    use("landed", args.restart)

    def emit(row: dict) -> None:
        print(json.dumps(row) if args.json else row, flush=True)

    s = tradeoff._session()  # warm-up: compile both integrators' kernels
    s.voronoi(16, seed=1, area=0.09)
    s.run("shear 0.01 rate 1\nset integrator explicit\nshear 0.01 rate 1")
    if args.only in (None, "speed"):
        speed(variants, args.restart, emit)
    if args.only in (None, "accuracy"):
        seeds = [int(x) for x in args.seeds.split(",")]
        accuracy(variants, args.restart, args.sections.split(","), seeds, emit)
    return 0


if __name__ == "__main__":
    sys.exit(main())
