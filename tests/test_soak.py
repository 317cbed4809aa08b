"""The soak ("nothing runaway"): a long run under shear, oscillation and T1s with
its memory sampled, which must not grow after a warm-up.

Slow (30 minutes by default): ``pytest -m slow tests/test_soak.py``. ``FROTH_SOAK_SECONDS``
sets the duration, e.g. ``FROTH_SOAK_SECONDS=60`` to check that it works.

What may grow, and why it stays small: the result dicts (a few hundred bytes a command),
the foam's T1 log (one entry a T1) and the CSV on disk (not in memory). The in-memory series
starts afresh with each kind of command (shear, oscillate, relax alternate here), and is
thinned past froth.record.MAX_MEMORY_ROWS in any case.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow

DURATION = float(os.environ.get("FROTH_SOAK_SECONDS", "1800"))
WARM_UP = 0.2  # the first fifth of the run (at least two cycles): caches, numba, allocator
BOUND_MB = 64.0  # the most the resident set may grow after the warm-up


def resident_mb() -> float:
    """The resident set size of this process now (VmRSS of /proc/self/status), in MB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS")  # pragma: no cover


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc")
def test_a_long_run_under_shear_oscillation_and_t1s_does_not_grow(quiet, tmp_path):
    q = quiet()
    q.run(f'voronoi 64 seed 3 area 0.09\nset progress off\nrecord "{tmp_path / "soak.csv"}"')
    cycle = "shear 1 rate 1\noscillate 0.3 2 cycles 1\nrelax 0.2\nshear -1 rate 1"
    started = time.monotonic()
    samples: list[tuple[float, float]] = []  # (seconds since the start, MB)
    cycles = 0
    while True:
        q.run(cycle)
        cycles += 1
        q.session.results.clear()  # what a caller keeping no results holds
        q.out.seek(0)
        q.out.truncate()  # the captured output (a terminal would not keep it)
        elapsed = time.monotonic() - started
        samples.append((elapsed, resident_mb()))
        if elapsed >= DURATION and cycles >= 4:
            break
    t1 = q.run("t1")[-1]["count"]
    assert t1 > 0, "the shears made T1s"
    times = np.array([s[0] for s in samples])
    mb = np.array([s[1] for s in samples])
    warm = max(2, int(np.searchsorted(times, WARM_UP * times[-1])))
    base = mb[warm - 1]
    growth = float(mb[warm:].max() - base) if len(mb) > warm else 0.0
    print(
        f"soak: {times[-1]:.0f} s, {cycles} cycles, {t1} T1s; resident {mb[0]:.0f} MB at the "
        f"first cycle, {base:.0f} MB after the warm-up, at most {mb.max():.0f} MB; growth "
        f"after the warm-up {growth:.1f} MB (bound {BOUND_MB:g})"
    )
    assert growth <= BOUND_MB, samples
    rows = (tmp_path / "soak.csv").read_text().count("\n")
    assert rows > cycles, "the CSV has every row"
