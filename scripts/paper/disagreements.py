"""The disagreement table of docs/paper.md: each statement of the paper where froth disagreed,
measured under each starting-foam recipe (recipes.py) and each reading of the model that
docs/physics.md calls ambiguous, over several seeds.

    python scripts/paper/disagreements.py OUT [--part s3|s4|s4w|all] [--seeds 3] [--jobs 2]

Runs are cached in OUT (one JSON per run, keyed by its parameters), so a rerun only computes
what is missing and then prints the tables (markdown) to stdout and writes OUT/table.json.

Section 3 (part s3: n = 320, A_av = 0.09, E_hat = 1, rate 1 to strain 5, as Fig. 4):
gamma_av at rest and over the run, T1s in the G window 0.05-0.35 and short films at rest, the
actual-minus-uniform stress gap before sigma_M and on the plateau (uniform read as gamma_av,
froth's convention, and as gamma_eq = 1), its mu_hat dependence (mu_hat 0.5, 1.5), G, sigma_M,
sigma_Y.

Section 4 (n = 100, A_av = 0.03, E_hat = mu_hat = 1): part s4 sweeps eps0 at omega = 1 for the
yield amplitude (first eps0 with more than YIELD_T1 T1s per cycle, and where G' has fallen to
half its small-amplitude value) and the G'/G'' crossover; part s4w sweeps omega at eps0 = 0.1
for mu_hat 0.5, 1, 1.5 to find the G'' peak. Both at the paper's segment bounds (l_min 0.021,
l_max 0.12) and at the bounds scaled by sqrt(0.03/0.09) (the same bounds per sqrt(A_av) as
section 3's foam: docs/paper_disagreements.md).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import hashlib
import json
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import common  # noqa: E402
import oscillation as osc  # noqa: E402
import recipes  # noqa: E402

from froth.mesh.geometry import film_lengths  # noqa: E402
from froth.settings import Settings  # noqa: E402

# the readings of docs/physics.md, as settings on top of the defaults ("D_m" given as the
# reference length L of D_m = Gamma_eq / (mu L); auto is L = sqrt(A_av))
READINGS = {
    "default": {},
    "cyclic": {"exchange": "cyclic"},
    "vp_off": {"vertex_pressure": False},
    "straight": {"curved_films": False},
    "Dm_L1": {"D_m_L": 1.0},
    "Dm_lmin": {"D_m_L": 0.021},
    "Dm_0": {"D_m": 0.0},
}
S3 = {"n": 320, "area": 0.09, "mu2": 0.22, "rate": 1.0, "strain": 5.0}
S4 = {"n": 100, "area": 0.03, "mu2": 0.11}
L_SCALE = math.sqrt(0.03 / 0.09)  # item 4: the section-3 bounds scaled to A_av = 0.03
AMPS = (0.1, 0.3, 0.5, 0.7, 1.0, 1.4, 2.0, 3.0)
OMEGAS = (0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0)
YIELD_T1 = 1.0  # T1s per cycle above which an amplitude counts as yielded


def settings_for(task: dict) -> Settings:
    """The figure scripts' settings (oscillation.settings_for: E_hat, mu_hat, the segment-bound
    scale) with the task's reading of the model on top."""
    s = osc.settings_for(task["E_hat"], task["mu_hat"], task.get("l_scale", 1.0))
    for k, v in READINGS[task["reading"]].items():
        if k == "D_m_L":
            s.D_m = 1.0 / (task["mu_hat"] * v)
        else:
            setattr(s, k, v)
    return s


def key(task: dict) -> str:
    return hashlib.sha1(json.dumps(task, sort_keys=True).encode()).hexdigest()[:16]


_FOAMS: dict[str, tuple] = {}


def relaxed(task: dict, area: float, n: int, mu2: float):
    """The relaxed starting foam of a task (memoised per process on everything it depends on)."""
    fk = {k: task[k] for k in ("recipe", "relax", "reading", "seed", "E_hat", "mu_hat")}
    fk.update(l_scale=task.get("l_scale", 1.0), n=n, area=area, mu2=mu2)
    k = json.dumps(fk, sort_keys=True)
    if k not in _FOAMS:
        foam, report = recipes.make_foam(task["recipe"], task["seed"], n, area, mu2)
        s = settings_for(task)
        info = recipes.relax(foam, s, task["relax"])
        lengths = film_lengths(foam)
        info.update(
            mu2_before=float(report["mu2"]),
            voronoi_seed=int(report["seed"]),
            short_films=int(np.sum(lengths < 2 * s.l_min)),
            shortest_film=float(lengths.min()),
        )
        _FOAMS[k] = (foam, common.jsonable(info))
    foam, info = _FOAMS[k]
    return foam.copy(), dict(info)


def run_s3(task: dict) -> dict:
    foam, info = relaxed(task, S3["area"], S3["n"], S3["mu2"])
    run = common.sheared_run(foam, settings_for(task), S3["strain"], S3["rate"])
    m = common.shear_metrics(run)
    s = run["series"]
    eps, gap = s["strain"], s["sxy"] - s["sxy_uniform"]
    gap_unit = s["sxy"] - s["sxy_uniform"] / s["gamma_av"]  # dashed line read with gamma = 1
    pre, post = eps <= m["strain_M"], eps > m["yield_after"]
    m.update(
        gap_pre_M=float(np.mean(gap[pre])),
        gap_plateau=float(np.mean(gap[post])),
        gap1_pre_M=float(np.mean(gap_unit[pre])),
        gap1_plateau=float(np.mean(gap_unit[post])),
        gamma_av_rest=info["gamma_av"],
        mu2_before=info["mu2_before"],
        mu2_after=info["mu2_after"],
        short_films=info["short_films"],
        relax_t1=info["relax_t1"],
        relax_wall=info["wall"],
        voronoi_seed=info["voronoi_seed"],
    )
    return m


DROP = 1e-3  # a stress drop this large (about 1% of the stress at strain 0.1) is visible


def window_drops(eps, sxy, window=common.G_WINDOW) -> tuple[int, float]:
    """Plastic events seen in the stress inside the G window: the number of falls of sxy by
    more than DROP below its running maximum (counted once each, the maximum then reset), and
    the largest fall below the running maximum."""
    inside = (eps >= window[0]) & (eps <= window[1])
    y = np.asarray(sxy)[inside]
    count, top, largest = 0, -math.inf, 0.0
    for v in y:
        top = max(top, v)
        largest = max(largest, top - v)
        if top - v > DROP:
            count += 1
            top = v
    return count, float(largest)


def run_s3w(task: dict) -> dict:
    """The G window only (shear to 0.4): T1s and stress drops inside 0.05-0.35."""
    foam, info = relaxed(task, S3["area"], S3["n"], S3["mu2"])
    run = common.sheared_run(foam, settings_for(task), 0.4, S3["rate"])
    s = run["series"]
    G, G_err = common.analysis.modulus(s["strain"], s["sxy"], window=common.G_WINDOW)
    t1 = run["t1_strains"]
    drops, largest = window_drops(s["strain"], s["sxy"])
    return {
        "G": G,
        "G_err": G_err,
        "t1_window": int(np.sum((t1 >= 0.05) & (t1 <= 0.35))),
        "first_t1_strain": float(t1.min()) if len(t1) else math.nan,
        "drops_window": drops,
        "largest_drop_window": largest,
        "short_films": info["short_films"],
        "gamma_av_rest": info["gamma_av"],
        "mu2_before": info["mu2_before"],
        "voronoi_seed": info["voronoi_seed"],
    }


def run_s4(task: dict) -> dict:
    foam, info = relaxed(task, S4["area"], S4["n"], S4["mu2"])
    run = osc.oscillation_run(foam, settings_for(task), task["amp"], task["omega"], task["cycles"])
    run["spec"] = {
        "seed": task["seed"],
        "n": S4["n"],
        "E_hat": task["E_hat"],
        "mu_hat": task["mu_hat"],
        "amp": task["amp"],
        "omega": task["omega"],
        "cycles": task["cycles"],
    }
    run["foam"] = {"relax_time": info.get("time", math.nan)}
    m = osc.run_metrics(run)
    m.update(
        gamma_av_rest=info["gamma_av"],
        mu2_before=info["mu2_before"],
        short_films=info["short_films"],
        voronoi_seed=info["voronoi_seed"],
    )
    return m


def execute(task: dict, out: str) -> dict:
    path = os.path.join(out, key(task) + ".json")
    if os.path.exists(path):
        with open(path) as fh:
            return json.load(fh)
    t0 = time.perf_counter()
    runner = {"s3": run_s3, "s3w": run_s3w, "s4": run_s4}[task["part"]]
    metrics = runner(task)
    rec = {"task": task, "metrics": common.jsonable(metrics), "wall": time.perf_counter() - t0}
    with open(path + ".tmp", "w") as fh:
        json.dump(rec, fh)
    os.replace(path + ".tmp", path)
    return rec


def tasks_s3(seeds: int) -> list[dict]:
    base = {"part": "s3", "E_hat": 1.0, "mu_hat": 1.0, "reading": "default"}
    out = []
    foams = [("poisson", "time:5"), ("poisson", "rest:1e-6"), ("lloyd", "time:5")]
    foams += [("lloyd", "speed:1e-3"), ("select", "time:5")]
    for recipe, relax in foams:
        for mu in (1.0, 0.5, 1.5):
            for k in range(1, seeds + 1):
                out.append({**base, "recipe": recipe, "relax": relax, "mu_hat": mu, "seed": k})
    for reading in READINGS:
        if reading == "default":
            continue
        for recipe in ("poisson", "lloyd"):
            for mu in (1.0, 0.5, 1.5) if reading.startswith("Dm") else (1.0,):
                for k in range(1, seeds + 1):
                    out.append(
                        {**base, "recipe": recipe, "relax": "time:5", "reading": reading}
                        | {"mu_hat": mu, "seed": k}
                    )
    return out


def tasks_s3e(seeds: int) -> list[dict]:
    """E_hat 0.5 and 2 (Fig. 4 a, c) for the gap's E_hat dependence, per recipe."""
    base = {"part": "s3", "mu_hat": 1.0, "reading": "default", "relax": "time:5"}
    return [
        {**base, "recipe": recipe, "E_hat": E, "seed": k}
        for recipe in ("poisson", "lloyd", "select")
        for E in (0.5, 2.0)
        for k in range(1, seeds + 1)
    ]


def tasks_s3w(seeds: int) -> list[dict]:
    """The G window of every recipe (mu_hat = 1) and every reading (poisson and lloyd)."""
    out = []
    for t in tasks_s3(seeds):
        if t["mu_hat"] == 1.0:
            out.append({**t, "part": "s3w"})
    return out


def tasks_s4(seeds: int, part: str) -> list[dict]:
    base = {"part": "s4", "E_hat": 1.0, "mu_hat": 1.0, "reading": "default", "cycles": 2}
    out = []
    for scale in (1.0, L_SCALE):
        for recipe in ("lloyd", "poisson") if part == "s4" else ("lloyd",):
            for k in range(1, seeds + 1):
                common_ = {**base, "recipe": recipe, "relax": "time:5", "seed": k}
                common_["l_scale"] = scale
                if part == "s4":
                    for amp in AMPS:
                        out.append({**common_, "amp": amp, "omega": 1.0})
                else:
                    for mu in (0.5, 1.0, 1.5):
                        for om in OMEGAS:
                            out.append({**common_, "mu_hat": mu, "amp": 0.1, "omega": om})
    return out


def run_all(tasks: list[dict], out: str, jobs: int) -> list[dict]:
    """Run the tasks, foams of one seed in one worker (so relaxations are shared)."""
    os.makedirs(out, exist_ok=True)
    todo = [t for t in tasks if not os.path.exists(os.path.join(out, key(t) + ".json"))]
    groups: dict[str, list[dict]] = {}
    for t in todo:
        g = json.dumps({k: t[k] for k in ("recipe", "relax", "reading", "seed", "mu_hat")})
        groups.setdefault(g + str(t.get("l_scale", 1.0)), []).append(t)
    sys.stderr.write(f"{len(todo)} of {len(tasks)} runs to do in {len(groups)} groups\n")
    if groups:
        with cf.ProcessPoolExecutor(max_workers=jobs) as pool:
            futs = [pool.submit(_group, g, out) for g in groups.values()]
            for i, f in enumerate(cf.as_completed(futs)):
                done = f.result()
                sys.stderr.write(
                    f"[{time.strftime('%H:%M:%S')}] group {i + 1}/{len(futs)}: {done}\n"
                )
    return [execute(t, out) for t in tasks]


def _group(tasks: list[dict], out: str) -> str:
    for t in tasks:
        rec = execute(t, out)
    t = tasks[0]
    return f"{t['part']} {t['recipe']} {t['relax']} {t['reading']} seed {t['seed']} ({rec['wall']:.0f} s last)"


# ------------------------------------------------------------------ tables


def ms(values) -> str:
    v = np.array([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if len(v) == 0:
        return "–"
    if len(v) == 1:
        return f"{v[0]:.4g}"
    return f"{v.mean():.4g} ± {v.std(ddof=1):.2g}"


def table_s3(recs: list[dict]) -> str:
    rows = {}
    for r in recs:
        t = r["task"]
        key = (t["recipe"], t["relax"], t["reading"], t["E_hat"], t["mu_hat"])
        rows.setdefault(key, []).append(r["metrics"])
    cols = [
        ("μ2 before", "mu2_before"),
        ("γ_av at rest", "gamma_av_rest"),
        ("γ_av run", "gamma_av"),
        ("films < 2 l_min", "short_films"),
        ("T1s 0.05–0.35", "t1_window"),
        ("first T1 ε", "first_t1_strain"),
        ("G", "G"),
        ("σ_M", "sigma_M"),
        ("σ_Y", "sigma_Y"),
        ("gap < ε_M", "gap_pre_M"),
        ("gap plateau", "gap_plateau"),
        ("gap(γ=1) < ε_M", "gap1_pre_M"),
        ("gap(γ=1) plateau", "gap1_plateau"),
    ]
    head = "| recipe | relax | reading | Ê | μ̂ | seeds | " + " | ".join(c for c, _ in cols) + " |"
    lines = [head, "|" + " --- |" * (6 + len(cols))]
    for (recipe, relax, reading, E, mu), ms_ in sorted(rows.items()):
        vals = [ms(m[k] for m in ms_) for _, k in cols]
        lines.append(
            f"| {recipe} | {relax} | {reading} | {E:g} | {mu:g} | {len(ms_)} | "
            + " | ".join(vals)
            + " |"
        )
    return "\n".join(lines)


def table_s3w(recs: list[dict]) -> str:
    rows = {}
    for r in recs:
        t = r["task"]
        rows.setdefault((t["recipe"], t["relax"], t["reading"]), []).append(r["metrics"])
    cols = [
        ("films < 2 l_min at rest", "short_films"),
        ("T1s 0.05–0.35", "t1_window"),
        ("first T1 ε", "first_t1_strain"),
        (f"stress drops > {DROP:g}", "drops_window"),
        ("largest drop", "largest_drop_window"),
        ("G", "G"),
    ]
    head = "| recipe | relax | reading | seeds | " + " | ".join(c for c, _ in cols) + " |"
    lines = [head, "|" + " --- |" * (4 + len(cols))]
    for (recipe, relax, reading), ms_ in sorted(rows.items()):
        vals = [ms(m[k] for m in ms_) for _, k in cols]
        lines.append(f"| {recipe} | {relax} | {reading} | {len(ms_)} | " + " | ".join(vals) + " |")
    return "\n".join(lines)


def table_s4(recs: list[dict]) -> str:
    """Per (recipe, bounds, seed): yield amplitude and crossover; then mean ± sd over seeds."""
    amp_runs: dict = {}
    om_runs: dict = {}
    for r in recs:
        t, m = r["task"], r["metrics"]
        g = (t["recipe"], round(t.get("l_scale", 1.0), 4))
        if t["omega"] == 1.0 and t["mu_hat"] == 1.0 and t["amp"] in AMPS and "G1" in m:
            amp_runs.setdefault(g, {}).setdefault(t["seed"], []).append(m)
        if t["amp"] == 0.1:
            om_runs.setdefault(g + (t["mu_hat"],), {}).setdefault(t["seed"], []).append(m)
    lines = []
    amp_runs = {g: v for g, v in amp_runs.items() if min(len(x) for x in v.values()) >= 3}
    if amp_runs:
        lines += [
            "| recipe | bounds × | seeds | G′(ε0 0.1) | first ε0 with T1s/cycle > 1 | ε0 where G′ halves | "
            "G′/G″ crossover ε0 | the same, sinusoid fit (Eqs. 8–9) | G′, G″ at ε0 = 1 |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for g, by_seed in sorted(amp_runs.items()):
            g01, yt1, half, cross, cross_fit, at1 = [], [], [], [], [], []
            for _seed, ms_ in by_seed.items():
                ms_ = sorted(ms_, key=lambda m: m["amp"])
                a = np.array([m["amp"] for m in ms_])
                G1 = np.array([m["G1"] for m in ms_])
                G2 = np.array([m["G2"] for m in ms_])
                t1 = np.array([m["t1_per_cycle"] for m in ms_])
                g01.append(G1[0])
                y = a[t1 > YIELD_T1]
                yt1.append(float(y[0]) if len(y) else math.nan)
                half.append(_first_below(a, G1, 0.5 * G1[0]))
                cross.append(osc.crossover(a, G1, G2))
                fit1 = np.array([m["G1_fit"] for m in ms_])
                fit2 = np.array([m["G2_fit"] for m in ms_])
                cross_fit.append(osc.crossover(a, fit1, fit2))
                i1 = np.flatnonzero(a == 1.0)
                if len(i1):
                    at1.append((G1[i1[0]], G2[i1[0]]))
            at1s = (
                f"{np.mean([x[0] for x in at1]):.3f}, {np.mean([x[1] for x in at1]):.3f}"
                if at1
                else "–"
            )
            lines.append(
                f"| {g[0]} | {g[1]:.3g} | {len(by_seed)} | {ms(g01)} | {ms(yt1)} | {ms(half)} | "
                f"{ms(cross)} | {ms(cross_fit)} | {at1s} |"
            )
    if om_runs:
        lines += [
            "",
            "| recipe | bounds × | μ̂ | seeds | ω of the G″ peak | G″ peak | G″ at ω = 0.1, 1, 10, 100 |",
            "| --- | --- | --- | --- | --- | --- | --- |",
        ]
        for g, by_seed in sorted(om_runs.items()):
            peak_w, peak_g, curves = [], [], []
            for _seed, ms_ in by_seed.items():
                ms_ = sorted(ms_, key=lambda m: m["omega"])
                w = np.array([m["omega"] for m in ms_])
                G2 = np.array([m["G2"] for m in ms_])
                i = int(np.argmax(G2))
                interior = 0 < i < len(w) - 1
                peak_w.append(float(w[i]) if interior else math.nan)
                peak_g.append(float(G2[i]) if interior else math.nan)
                curves.append({float(x): float(y) for x, y in zip(w, G2, strict=True)})
            at = []
            for om in (0.1, 1.0, 10.0, 100.0):
                at.append(ms(c.get(om, math.nan) for c in curves))
            lines.append(
                f"| {g[0]} | {g[1]:.3g} | {g[2]:g} | {len(by_seed)} | {ms(peak_w)} "
                f"(peak inside the range in {sum(np.isfinite(peak_w))} seeds) | {ms(peak_g)} | "
                + "; ".join(at)
                + " |"
            )
    return "\n".join(lines)


def _first_below(x, y, level) -> float:
    """First x where y falls below level, interpolated linearly in log x; nan if never."""
    for i in range(1, len(x)):
        if y[i - 1] >= level > y[i]:
            f = (y[i - 1] - level) / (y[i - 1] - y[i])
            return float(math.exp(math.log(x[i - 1]) + f * (math.log(x[i]) - math.log(x[i - 1]))))
    return math.nan


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", nargs="?", default="out/disagreements")
    p.add_argument("--part", choices=("s3", "s3e", "s3w", "s4", "s4w", "all"), default="all")
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--table-only", action="store_true", help="print the tables of cached runs")
    p.add_argument("--markdown", help="also write the tables to this markdown file")
    a = p.parse_args(argv)
    text = [MARKDOWN_HEAD] if a.markdown else []
    parts = ("s3", "s3e", "s3w", "s4", "s4w") if a.part == "all" else (a.part,)
    for part in parts:
        if part == "s3":
            tasks = tasks_s3(a.seeds)
        elif part == "s3e":
            tasks = tasks_s3e(a.seeds)
        elif part == "s3w":
            tasks = tasks_s3w(a.seeds)
        else:
            tasks = tasks_s4(a.seeds, part)
        if a.table_only:
            recs = [execute_cached(t, a.out) for t in tasks]
            recs = [r for r in recs if r]
        else:
            recs = run_all(tasks, a.out, a.jobs)
        if part in ("s3", "s3e"):
            table = table_s3(recs)
        elif part == "s3w":
            table = table_s3w(recs)
        else:
            table = table_s4(recs)
        section = f"\n## {PART_TITLES[part]}\n\n{table}\n"
        print(section)
        text.append(section)
    if a.markdown:
        with open(a.markdown + ".tmp", "w") as fh:
            fh.write("".join(text))
        os.replace(a.markdown + ".tmp", a.markdown)
    return 0


MARKDOWN_HEAD = """# The disagreement table, in full

Written by `python scripts/paper/disagreements.py out/disagreements --seeds 3 --markdown
docs/paper_disagreements.md` (runs cached in OUT; `--table-only` redraws from the cache).
docs/paper.md reads these tables. Values are mean ± sample standard deviation over the seeds
(foams 1, 2, 3 of each recipe). Stresses in gamma_eq/sqrt(A_av); "gap" is the actual stress
minus the stress at uniform tension, read as gamma_av (froth's `sxy_uniform`) or gamma_eq = 1;
"< ε_M" is its mean up to the overshoot, "plateau" its mean for strain > 3.
"""
PART_TITLES = {
    "s3": "Section 3: n = 320, rate 1 to strain 5, Ê = 1 (recipes, readings, μ̂)",
    "s3e": "Section 3: Ê = 0.5 and 2 (μ̂ = 1), per recipe",
    "s3w": "Section 3: the G window 0.05 ≤ ε ≤ 0.35 (T1s and visible stress drops)",
    "s4": "Section 4: n = 100, ω = 1, Ê = μ̂ = 1, ε0 sweep (2 cycles, the second analysed)",
    "s4w": "Section 4: ε0 = 0.1, ω sweep, μ̂ = 0.5, 1, 1.5 (the G″ peak)",
}


def execute_cached(task: dict, out: str):
    path = os.path.join(out, key(task) + ".json")
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        return json.load(fh)


if __name__ == "__main__":
    sys.exit(main())
