"""numba's on-disk cache, keyed by the kernels' sources.

numba decides whether a cached function is stale from its own source file only, but a kernel
inlines the numba functions it calls from other files: edit ``froth/kernel/topology.py`` alone
and ``rkc.run_rkc`` would go on running the old remesh from its cache (seen while developing:
82 us a remesh against 33 us for the code on disk). So the cache lives in a folder named by a
hash of every file with numba functions (and of `kernel/modes.py`, whose flags and codes they
compile in): a change to any of them starts a fresh cache, and
going back finds the old one. The folder is ``froth/__pycache__/numba-KEY``, or
``$NUMBA_CACHE_DIR/froth-KEY`` when that is set. (Where it cannot be written, numba falls back
to its own unkeyed places.) Only froth's kernels: ``froth/__init__.py`` imports them first,
inside ``keyed()``, and numba fixes a function's cache folder when it is decorated, so the
numba functions of a user's own code keep numba's usual places."""

from __future__ import annotations

import hashlib
import os
from contextlib import contextmanager
from pathlib import Path

import numba

ROOT = Path(__file__).resolve().parent
# every file of froth with numba functions (tests/test_architecture.py checks the list)
KERNEL_SOURCES = (
    "kernel/areas.py",
    "kernel/chebyshev.py",
    "kernel/control.py",
    "kernel/events.py",
    "kernel/gas_flow.py",
    "kernel/mobility.py",
    "kernel/newton_coo.py",
    "kernel/ode.py",
    "kernel/parallel.py",
    "kernel/pressures.py",
    "kernel/rkc.py",
    "kernel/step.py",
    "kernel/stiffness.py",
    "kernel/t1_batch.py",
    "kernel/topology.py",
    "kernel/wall_areas.py",
    "kernel/wall_k.py",
    "kernel/walls.py",
    "laws.py",
    "kernel/work.py",
    "mesh/constraints.py",
    "mesh/primitives.py",
)
# files with no numba function whose constants the kernels compile in (fastmath flags, codes):
# a change to them must start a fresh cache as well
KERNEL_CONSTANTS = ("kernel/modes.py",)


def source_key(root: Path = ROOT) -> str:
    """A hash of the kernel sources under ``root`` (16 hex digits)."""
    h = hashlib.sha256()
    for rel in KERNEL_SOURCES + KERNEL_CONSTANTS:
        h.update(rel.encode())
        h.update((root / rel).read_bytes())
    return h.hexdigest()[:16]


def cache_dir(root: Path = ROOT) -> Path:
    """The folder numba caches froth's kernels in."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        return Path(user) / f"froth-{source_key(root)}"
    return root / "__pycache__" / f"numba-{source_key(root)}"


@contextmanager
def keyed():
    """numba's cache folder set to ``cache_dir()`` for the functions decorated inside, and
    put back after."""
    previous = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = str(cache_dir())
    try:
        yield
    finally:
        numba.config.CACHE_DIR = previous
