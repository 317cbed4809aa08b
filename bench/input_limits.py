"""Time and peak memory of big inputs through `froth run` / `froth check` (docs/limits.md).

Each case is one `froth` subprocess; its CPU time (user + system) and peak resident memory
come from ``resource.getrusage(RUSAGE_CHILDREN)`` in a parent of its own (CPU, not wall time, because
the machine may be shared: wall time is printed too). The cases:

- ``million run``: 1,000,000 lines of ``x = 1`` (6 MB): refused before parsing (more than
  MAX_SCRIPT_TOKENS tokens); it took 108 s and 1.7 GB when it was parsed;
- ``at-limit run``: the largest accepted script of that kind, (MAX_SCRIPT_TOKENS - 3) / 4
  lines ``x = D`` and a print: read, parsed, checked and run;
- ``at-limit check``: the same through `froth check`;
- ``250k check``: 250,000 lines through `froth check` (refused, as the million);
- ``comment run``: one comment line of 150 MB (a MemoryError at 2.9 GB before): refused.

    python bench/input_limits.py            # a table
    python bench/input_limits.py --json     # one JSON object per case
    python bench/input_limits.py --quick    # without the 150 MB comment

docs/limits.md records the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from froth.interp.interpreter import MAX_SCRIPT_TOKENS


def froth_command() -> list[str]:
    exe = Path(sys.executable).parent / "froth"
    if exe.exists():
        return [str(exe)]
    found = shutil.which("froth")
    return [found] if found else [sys.executable, "-m", "froth"]


_WRAP = (
    "import json, resource, subprocess, sys, time\n"
    "t = time.monotonic()\n"
    "r = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
    "u = resource.getrusage(resource.RUSAGE_CHILDREN)\n"
    "print(json.dumps([r.returncode, u.ru_utime + u.ru_stime, time.monotonic() - t, "
    "u.ru_maxrss, r.stderr]))\n"
)


def measure(args: list[str], cwd: str) -> dict:
    """One froth subprocess, measured by a small parent of its own (so that each peak is
    that run's alone: RUSAGE_CHILDREN keeps the largest child a process ever waited for)."""
    out = subprocess.run(
        [sys.executable, "-c", _WRAP, *froth_command(), *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    code, cpu, wall, peak_kb, stderr = json.loads(out)
    return {
        "exit": code,
        "cpu_s": round(cpu, 2),
        "wall_s": round(wall, 2),
        "peak_mb": round(peak_kb / 1024, 1),
        "message": (stderr.strip().splitlines() or [""])[0][:100],
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--quick", action="store_true", help="skip the 150 MB comment line")
    args = p.parse_args()
    n_at = (MAX_SCRIPT_TOKENS - 3) // 4
    with tempfile.TemporaryDirectory() as d:
        files = {
            "startup.froth": "print 1\n",
            "at.froth": "".join(f"x = {i % 10}\n" for i in range(n_at)) + "print x\n",
            "250k.froth": "x = 1\n" * 250_000,
            "million.froth": "x = 1\n" * 1_000_000,
        }
        for name, text in files.items():
            Path(d, name).write_text(text)
        cases = [
            ("startup run", ["run", "startup.froth"]),
            (f"at-limit run ({n_at} lines)", ["run", "at.froth"]),
            (f"at-limit check ({n_at} lines)", ["check", "at.froth"]),
            ("250k check", ["check", "250k.froth"]),
            ("million run", ["run", "million.froth"]),
        ]
        if not args.quick:
            with open(os.path.join(d, "comment.froth"), "w") as f:
                f.write("// " + "c" * 150_000_000 + "\nx = 1\n")
            cases.append(("comment run (150 MB line)", ["run", "comment.froth"]))
        for label, argv in cases:
            row = {"case": label, **measure(argv, d)}
            if args.json:
                print(json.dumps(row), flush=True)
            else:
                print(
                    f"{label:32s} exit {row['exit']}  cpu {row['cpu_s']:6.2f} s  wall "
                    f"{row['wall_s']:6.2f} s  peak {row['peak_mb']:7.1f} MB  {row['message']}",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
