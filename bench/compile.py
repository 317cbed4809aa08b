"""The first run's compile: the quick-start script with an empty numba cache, timed.

    python bench/compile.py [--json] [--top N] [--warm] [--script scripts/quickstart.py]

Runs the script in a child process with ``NUMBA_CACHE_DIR`` set to a fresh folder (a fresh
install's state: froth's kernels not compiled yet), and reports the time to its first line of
output (the quick-start's first result: the relaxed foam), the whole run's wall and CPU time,
numba's compile time (the ``numba:compile`` events of the top-level compiles) and, per
compiled function, its own compile time (its callees' compiles, which run inside its type
inference, taken out), the time with its callees and its specialisations (a second one
compiles the function again). ``--warm`` runs the script once more on the same cache (the
compiled kernels loaded from disk). The machine's load average is printed beside the
figures: the compile is single-threaded, so CPU time is the figure to compare on a shared
machine (docs/performance.md, "First run's compile").
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# the child: numba's compile events recorded around the script, the table written at exit
CHILD = r"""
import atexit, collections, json, runpy, sys, time
from numba.core import event
from numba.core.registry import CPUDispatcher
out, script = sys.argv[1], sys.argv[2]
sys.argv = [script] + sys.argv[3:]
rec_cm = event.install_recorder("numba:compile")
rec = rec_cm.__enter__()
# time.time() of the script's first output (numba's events are on that clock), and the CPU
# time this process had taken by then
first = []


class Stamped:
    def __init__(self, stream):
        self.stream = stream

    def write(self, text):
        if not first and text.strip():
            first.extend((time.time(), time.process_time()))
        return self.stream.write(text)

    def __getattr__(self, name):
        return getattr(self.stream, name)


sys.stdout = Stamped(sys.stdout)

def dump():
    rec_cm.__exit__(None, None, None)
    stack, top, before, early = [], 0.0, 0.0, []
    own, total, count = collections.Counter(), collections.Counter(), collections.Counter()
    for ts, ev in rec.buffer:
        f = ev.data["dispatcher"].py_func
        name = f.__module__ + "." + f.__qualname__
        if ev.is_start:
            stack.append([name, ts, 0.0])
            continue
        name, t0, inner = stack.pop()
        dt = ts - t0
        own[name] += dt - inner
        total[name] += dt
        count[name] += 1
        if stack:
            stack[-1][2] += dt
        else:
            top += dt
            if first and ts <= first[0]:
                before += dt
                early.append([name, dt])
    import gc
    sigs = {}
    for o in gc.get_objects():
        if isinstance(o, CPUDispatcher) and o.py_func.__module__.startswith("froth"):
            if len(o.signatures) > 1:
                sigs[o.py_func.__module__ + "." + o.py_func.__qualname__] = len(o.signatures)
    rows = [
        {"function": n, "own_s": own[n], "with_callees_s": total[n], "compiles": count[n]}
        for n in own
    ]
    rows.sort(key=lambda r: -r["own_s"])
    with open(out, "w") as fh:
        json.dump(
            {"compile_s": top, "compile_before_first_s": before, "before_first": early,
             "first_result_cpu_s": first[1] if first else None,
             "functions": rows, "specialisations": sigs},
            fh,
        )

atexit.register(dump)
runpy.run_path(script, run_name="__main__")
"""


def run_once(script: Path, cache: str, out_dir: str) -> dict:
    """One child run of ``script``: its timings and numba's compile table."""
    table = Path(out_dir) / "compile_table.json"
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONUNBUFFERED="1")
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(table), str(script), out_dir],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
    )
    first = None
    lines = []
    for line in proc.stdout:
        if first is None:
            first = time.perf_counter() - t0
        lines.append(line.rstrip("\n"))
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    if status != 0:
        raise SystemExit(f"{script} failed (status {status})")
    result = json.loads(table.read_text())
    result.update(
        first_result_s=first,
        wall_s=wall,
        cpu_s=usage.ru_utime + usage.ru_stime,
        load_before=load,
        load_after=os.getloadavg()[0],
        first_line=lines[0] if lines else "",
    )
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--script", default=str(ROOT / "scripts" / "quickstart.py"))
    ap.add_argument("--top", type=int, default=25, help="functions listed (by own time)")
    ap.add_argument("--warm", action="store_true", help="then once more on the warm cache")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        cold = run_once(Path(args.script), cache, out)
        warm = run_once(Path(args.script), cache, out) if args.warm else None
    cold["functions"] = cold["functions"][: args.top]
    report = {"cold": cold}
    if warm is not None:
        warm.pop("functions")
        report["warm"] = warm
    if args.json:
        print(json.dumps(report))
        return 0
    for name, r in report.items():
        print(
            f"{name}: first result at {r['first_result_s']:.1f} s ({r['first_result_cpu_s']:.1f} s "
            f"CPU) after {r['compile_before_first_s']:.1f} s of compiling; whole run {r['wall_s']:.1f} s "
            f"wall / {r['cpu_s']:.1f} s CPU, numba compiling {r['compile_s']:.1f} s in all "
            f"(load {r['load_before']:.1f} -> {r['load_after']:.1f})"
        )
    print(f"{'own s':>7} {'with callees s':>14} {'compiles':>8}  function")
    for row in cold["functions"]:
        print(
            f"{row['own_s']:7.2f} {row['with_callees_s']:14.2f} {row['compiles']:8d}  "
            f"{row['function']}"
        )
    print("functions with more than one specialisation:", cold["specialisations"] or "none")
    print("compiled before the first result (top-level compiles, s):")
    for name, dt in cold["before_first"]:
        print(f"{dt:7.2f}  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
