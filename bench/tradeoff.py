"""Benchmark: wall time against error, for the explicit (forward Euler) and the RKC integrator.

    python bench/tradeoff.py --json            # every configuration, one JSON object per line
    python bench/tradeoff.py --quick --json    # one seed, fewer configurations (~2 min)

Scenarios (the paper's): the section-3.1 foam (n = 320, A_av = 0.09, mu2 = 0.22,
E_hat = mu_hat = 1, gas, D_m auto) sheared at rate 1 to strain 5, and the section-4 foam
(n = 100, A_av = 0.03, mu2 = 0.11) oscillated at eps0 = 1, omega = 1 for two cycles. Every run
starts from the same relaxed foam of its seed (relaxed once, explicitly, for t = 0.5).

Errors reported per configuration:
  pre_yield   max |sxy - sxy_ref| over strains 0.02-0.35, relative to max |sxy_ref| there, with
              the reference an explicit run at dt = 2.5e-5 (converged in time: the time error
              of forward Euler at 1e-4 is 4e-6, docs/convergence.md) on the same foam and l_max;
  G, sigma_M, sigma_Y (section 3.1) and G1, G2 (section 4, first harmonic): relative
              difference from the explicit dt = 1e-4 run of the same seed. After yield the
              stress is chaotic, so these are read against ``spread``: the seed-to-seed
              standard deviation of the explicit runs, relative to their mean.
Wall times are medians of ``--repeat`` runs in one process (numba compilation excluded: a
warm-up run compiles first). Compare ratios within one run of this script.
"""

from __future__ import annotations

import argparse
import io
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from froth import analysis
from froth.interp.session import Session

CACHE = Path(__file__).resolve().parent / ".cache"


def _session(**settings) -> Session:
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.settings.progress = False
    for k, v in settings.items():
        s.settings.set(k, v)
    return s


def relaxed(section: str, seed: int, l_max: float = 0.12) -> str:
    """A datafile of the relaxed foam of a scenario (made once, cached beside this script)."""
    CACHE.mkdir(exist_ok=True)
    path = CACHE / f"{section}_s{seed}_l{l_max:g}.froth"
    if not path.exists():
        s = _session(integrator="explicit", l_max=l_max, l_min=l_max / (0.12 / 0.021))
        if section == "s31":
            s.voronoi(320, seed=seed, area=0.09, mu2=0.22)
        else:
            s.voronoi(100, seed=seed, area=0.03, mu2=0.11)
        s.relax(time=0.5)
        s.dump(str(path))
    return str(path)


def run(section: str, seed: int, integrator: str, l_max: float = 0.12, strain=5.0, **settings):
    """One run; returns (wall seconds, summary, series)."""
    s = _session()
    s.load(relaxed(section, seed, l_max))  # a datafile's settings apply on load: set ours after
    for k, v in dict(
        integrator=integrator, l_max=l_max, l_min=l_max / (0.12 / 0.021), **settings
    ).items():
        s.settings.set(k, v)
    t = time.perf_counter()
    if section == "s31":
        out = s.shear(strain, rate=1.0)
    else:
        out = s.oscillate(1.0, 1.0, 2)
    wall = time.perf_counter() - t
    return wall, out, s.series, s


def measures(section: str, series, session) -> dict:
    strain, sxy = series["strain"], series["sxy"]
    if section == "s31":
        G, _ = analysis.modulus(strain, sxy)
        out = {"G": G}
        if strain.max() > 3:
            out["sigma_M"] = analysis.max_stress(strain, sxy)[0]
            out["sigma_Y"] = analysis.yield_stress(strain, sxy)[0]
        return out
    t0 = session.oscillation["t0"]
    G1, G2 = analysis.moduli(series["t"] - t0, sxy, 1.0, 1.0)
    return {"G1": G1, "G2": G2}


def pre_yield_error(series, ref) -> float:
    m = (series["strain"] >= 0.02) & (series["strain"] <= 0.35)
    r = (ref["strain"] >= 0.02) & (ref["strain"] <= 0.35)
    want = np.interp(series["strain"][m], ref["strain"], ref["sxy"])
    return float(np.max(np.abs(series["sxy"][m] - want)) / np.max(np.abs(ref["sxy"][r])))


def timed(repeat: int, *args, **kw):
    walls, last = [], None
    for _ in range(repeat):
        wall, out, series, s = run(*args, **kw)
        walls.append(wall)
        last = (out, series, s)
    return statistics.median(walls), walls, last


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--quick", action="store_true", help="one seed, fewer configurations")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--section", choices=("s31", "s4", "both"), default="both")
    args = ap.parse_args(argv)
    seeds = [1] if args.quick else list(range(1, args.seeds + 1))
    accuracies = [1e-2, 1e-3] if args.quick else [3e-2, 1e-2, 3e-3, 1e-3, 1e-4]
    sections = ["s31", "s4"] if args.section == "both" else [args.section]

    def emit(row: dict) -> None:
        if args.json:
            print(json.dumps(row), flush=True)
        else:
            print(
                "  ".join(
                    f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()
                ),
                flush=True,
            )

    # warm-up: compile both kernels
    s = _session()
    s.voronoi(16, seed=1, area=0.09)
    for integ in ("explicit", "rkc"):
        s.settings.integrator = integ
        s.shear(0.01, rate=1.0)
        s.oscillate(0.01, 1.0, 0.1)

    for section in sections:
        # the references: explicit dt 1e-4 per seed (the statistics) and their spread
        refs = {}
        for seed in seeds:
            wall, walls, (out, series, sess) = timed(args.repeat, section, seed, "explicit")
            refs[seed] = measures(section, series, sess)
            emit(
                {
                    "section": section,
                    "seed": seed,
                    "integrator": "explicit",
                    "dt": 1e-4,
                    "wall_s": wall,
                    "steps": out["steps"],
                    **refs[seed],
                }
            )
        keys = list(next(iter(refs.values())))
        spread = {}
        for k in keys:
            vals = [refs[s][k] for s in seeds]
            mean = statistics.fmean(vals)
            spread[k] = statistics.pstdev(vals) / abs(mean) if len(vals) > 1 else float("nan")
        emit({"section": section, "spread_between_seeds": spread})
        # the pre-yield reference: explicit at dt 2.5e-5 to strain 0.35 (section 3.1 only)
        pre_ref = {}
        if section == "s31":
            for l_max in (0.12, 0.06):
                _, _, series, _ = run(section, 1, "explicit", l_max=l_max, strain=0.35, dt=2.5e-5)
                pre_ref[l_max] = series
        configs = [("explicit", {"dt": 1e-4}, 0.12)]
        configs += [("rkc", {"accuracy": a}, 0.12) for a in accuracies]
        if not args.quick and section == "s31":
            configs += [("rkc", {"accuracy": 1e-3}, 0.06), ("explicit", {"dt": 2.5e-5}, 0.06)]
        for integ, settings, l_max in configs:
            for seed in seeds:
                if integ == "explicit" and settings.get("dt") == 1e-4 and l_max == 0.12:
                    continue  # that is the reference itself
                wall, walls, (out, series, sess) = timed(
                    args.repeat, section, seed, integ, l_max=l_max, **settings
                )
                row = {
                    "section": section,
                    "seed": seed,
                    "integrator": integ,
                    "l_max": l_max,
                    **settings,
                    "wall_s": wall,
                    "steps": out["steps"],
                    "evaluations": out.get("evaluations", out["steps"]),
                }
                got = measures(section, series, sess)
                if l_max == 0.12:
                    row.update(
                        {f"err_{k}": abs(got[k] - refs[seed][k]) / abs(refs[seed][k]) for k in got}
                    )
                row.update(got)
                if section == "s31" and seed == 1 and l_max in pre_ref:
                    row["err_pre_yield"] = pre_yield_error(series, pre_ref[l_max])
                emit(row)
                if args.quick and integ == "explicit":
                    break
        # the pre-yield error of the explicit dt = 1e-4 reference run itself
        if section == "s31":
            _, _, series, _ = run(section, 1, "explicit", strain=0.35, dt=1e-4)
            emit(
                {
                    "section": section,
                    "seed": 1,
                    "integrator": "explicit",
                    "dt": 1e-4,
                    "err_pre_yield": pre_yield_error(series, pre_ref[0.12]),
                }
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
