"""Benchmark: the 100,000-bubble script (docs/performance-history.md, "100,000 bubbles") and how its parts grow with N.

    python bench/big.py --json                        # N = 10,000, 30,000, 100,000
    python bench/big.py --sizes 10000,30000 --json    # the exponents from 10,000 to 30,000
    python bench/big.py --sizes 3200 --profile        # and cProfile's top functions
    python bench/big.py --t1 --sizes 2000,20000,100000 # one Python T1: topology.t1 vs T1Batch
    python bench/big.py --analysis --sizes 10000,100000 # the analysis commands on fresh foams

Each N runs in its own process (so its peak RSS is its own), through the Session that
``froth run --json`` uses, at the default settings:

    voronoi N seed 1 area 0.09
    relax 0.5
    shear 0.3 rate 1

then the analysis commands of ANALYSIS, each timed. It prints, per N, the wall time of every
command, the steps, evaluations and T1s of relax and shear, the whole script's time and the
process's peak RSS; and the growth exponent of each figure over the sizes (the slope of the
least-squares line through (log N, log value), ``bench.scaling.exponent``). The numba kernels
are compiled by a warm-up run first (not timed). ``--budget S`` stops a size's dynamics after
S seconds of a command (the script then reports how far the relax or shear got: its time).
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import resource
import subprocess
import sys
import time

SCRIPT = ("voronoi {n} seed 1 area 0.09", "relax 0.5", "shear 0.3 rate 1")
ANALYSIS = (
    "stress",
    "info",
    "areas",
    "histogram(edge, length)",
    "histogram(body, volume)",
    "print count(film where length < 0.05)",
    "print max(vertex where valence == 3, x)",
    "print sum(bubble where sides == 6, area)",
    "foreach bubble b where b.sides == 3 { total := total + b.perimeter }",
)
SIZES = (10_000, 30_000, 100_000)


def exponent(ns: list[int], values: list[float]) -> float:
    """The slope of the least-squares line through (log n, log value)."""
    xs = [math.log(n) for n in ns]
    ys = [math.log(max(v, 1e-9)) for v in values]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sxx


def run_size(n: int, profile: bool = False) -> dict:
    """The script at N bubbles in this process: per command its wall time and counts."""
    from froth.interp.session import Session

    s = Session(out=io.StringIO(), err=io.StringIO())
    s.settings.progress = False
    prof = None
    if profile:
        import cProfile

        prof = cProfile.Profile()
    rows = []
    start = time.perf_counter()
    s.run("total = 0")
    for cmd in (*SCRIPT, *ANALYSIS):
        text = cmd.replace("{n}", str(n))
        t = time.perf_counter()
        c = time.process_time()
        if prof is not None:
            prof.enable()
        out = s.run(text)
        if prof is not None:
            prof.disable()
        wall = time.perf_counter() - t
        cpu = time.process_time() - c
        last = out[-1] if out else {}
        row = {"command": text, "wall_s": round(wall, 3), "cpu_s": round(cpu, 3)}
        for key in ("steps", "evaluations", "t1", "splits", "merges"):
            if key in last:
                row[key] = last[key]
        rows.append(row)
        print(json.dumps({"n": n, **row}), file=sys.stderr, flush=True)
    whole = time.perf_counter() - start
    whole_cpu = sum(r["cpu_s"] for r in rows)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    result = {
        "n": n,
        "points": int(s.foam.n_points),
        "films": int(s.foam.n_films),
        "whole_s": round(whole, 2),
        "whole_cpu_s": round(whole_cpu, 2),
        "peak_rss_mb": round(peak_mb, 1),
        "commands": rows,
    }
    if prof is not None:
        import pstats

        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(30)
        result["profile"] = buf.getvalue()
    return result


def t1_cost(n: int, count: int = 30) -> dict:
    """ms per T1 on a fresh ``voronoi n seed 1 area 0.09``, the ``count`` shortest films that
    can swap: one ``topology.t1`` after another (what ``swap_short_films`` did) against one
    ``t1_batch.T1Batch`` pass (its map and loops built, and packed back, inside the clock); the
    two foams checked equal after."""
    import numpy as np

    from froth.kernel import t1_batch, topology
    from froth.mesh import generate

    foam, _ = generate.voronoi(n, seed=1, area=0.09)
    lengths = topology.segment_lengths(foam, foam.film_start[:-1])
    films = [int(f) for f in np.argsort(lengths, kind="stable")[: 10 * count]]
    a, b = foam.copy(), foam.copy()
    t = time.perf_counter()
    done = 0
    for f in films:
        if done < count and topology.t1_blocked_reason(a, f) is None:
            topology.t1(a, f, 0.03)
            done += 1
    old = (time.perf_counter() - t) / done
    batch = t1_batch.T1Batch(b)
    t = time.perf_counter()
    done = 0
    marginal = 0.0  # the swaps after the first (which builds the map and copies the arrays)
    for f in films:
        t0 = time.perf_counter()
        if done < count and batch.reason(f) is None:
            batch.swap(f, 0.03)
            done += 1
            if done > 1:
                marginal += time.perf_counter() - t0
    batch.close()
    new = (time.perf_counter() - t) / done
    assert a.same_as(b), "T1Batch and topology.t1 disagree"
    return {"n": n, "points": foam.n_points, "t1s": done, "topology_t1_ms": round(old * 1e3, 3),
            "t1_batch_ms": round(new * 1e3, 3),
            "t1_batch_each_us": round(marginal / (done - 1) * 1e6, 1)}  # fmt: skip


def analysis_cost(n: int, reps: int = 3) -> dict:
    """Each command of ANALYSIS on a fresh ``voronoi n seed 1 area 0.09`` (no dynamics: its
    cost is a function of the foam's size), the best of ``reps`` CPU times, in seconds."""
    from froth.interp.session import Session

    s = Session(out=io.StringIO(), err=io.StringIO())
    s.settings.progress = False
    s.run(f"voronoi {n} seed 1 area 0.09\ntotal = 0")
    out = {"n": n, "points": int(s.foam.n_points)}
    for cmd in ANALYSIS:
        best = float("inf")
        for _ in range(reps):
            c = time.process_time()
            s.run(cmd)
            best = min(best, time.process_time() - c)
        out[cmd] = round(best, 4)
    return out


def warm_up() -> None:
    """Compile the kernels (a small foam through the same commands)."""
    from froth.interp.session import Session

    s = Session(out=io.StringIO(), err=io.StringIO())
    s.settings.progress = False
    s.run("total = 0")
    for cmd in ("voronoi 60 seed 1 area 0.09", "relax 0.05", "shear 0.03 rate 1", *ANALYSIS):
        s.run(cmd)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", default=",".join(str(n) for n in SIZES))
    p.add_argument("--json", action="store_true")
    p.add_argument("--profile", action="store_true", help="cProfile each size (slower)")
    p.add_argument("--one", type=int, help=argparse.SUPPRESS)  # a child process: one size
    p.add_argument("--t1", action="store_true", help="the cost of one Python T1 instead")
    p.add_argument("--analysis", action="store_true", help="the analysis commands alone")
    args = p.parse_args(argv)
    if args.analysis:
        analysis_cost(200)
        rows = [analysis_cost(int(x)) for x in args.sizes.split(",")]
        for r in rows:
            print(json.dumps(r), flush=True)
        if len(rows) > 1:
            ns = [r["n"] for r in rows]
            exps = {cmd: round(exponent(ns, [r[cmd] for r in rows]), 3) for cmd in ANALYSIS}
            print(json.dumps({"exponents": exps, "sizes": ns}))
        return 0
    if args.t1:
        t1_cost(200)  # (compiled)
        for n in (int(x) for x in args.sizes.split(",")):
            print(json.dumps(t1_cost(n)), flush=True)
        return 0
    if args.one is not None:
        print(json.dumps(run_size(args.one, args.profile)))
        return 0
    sizes = [int(x) for x in args.sizes.split(",")]
    warm_up()
    results = []
    for n in sizes:
        cmd = [sys.executable, os.path.abspath(__file__), "--one", str(n)]
        if args.profile:
            cmd.append("--profile")
        done = subprocess.run(cmd, stdout=subprocess.PIPE, text=True, check=True)
        r = json.loads(done.stdout.strip().splitlines()[-1])
        results.append(r)
        if args.json:
            print(json.dumps({k: v for k, v in r.items() if k != "profile"}), flush=True)
        else:
            print(f"N = {n:,}: {r['points']:,} points, whole script {r['whole_s']} s "
                  f"({r['whole_cpu_s']} s CPU), peak RSS {r['peak_rss_mb']} MB")  # fmt: skip
            for row in r["commands"]:
                print(f"  {row['wall_s']:9.3f} s  {row['cpu_s']:9.3f} s CPU  {row['command']}")
        if "profile" in r:
            print(r["profile"])
    if len(results) > 1:
        ns = [r["n"] for r in results]
        exps = {
            "whole_s": exponent(ns, [r["whole_s"] for r in results]),
            "whole_cpu_s": exponent(ns, [r["whole_cpu_s"] for r in results]),
        }
        for i, row in enumerate(results[0]["commands"]):
            name = row["command"].replace(str(ns[0]), "N")
            exps[name] = exponent(ns, [r["commands"][i]["wall_s"] for r in results])
            exps[name + " (cpu)"] = exponent(ns, [r["commands"][i]["cpu_s"] for r in results])
        exps["peak_rss_mb"] = exponent(ns, [r["peak_rss_mb"] for r in results])
        out = {"exponents": {k: round(v, 3) for k, v in exps.items()}, "sizes": ns}
        print(
            json.dumps(out) if args.json else "\n".join(f"{v:6.2f}  {k}" for k, v in exps.items())
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
