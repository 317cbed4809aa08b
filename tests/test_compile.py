"""The first run's compile (docs/performance.md, "First run's compile"): a plain periodic scene
compiles each kernel once (one specialisation: no literal constants passed between kernels) and
none of the code of the features it does not use (walls, pressure exact, gas diffusion, the
cyclic exchange: pruned from ``rkc.run_rkc`` by its ``extras`` argument), and the scenes that
do use them still compile and run them."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys

import pytest

from froth.interp.session import Session
from froth.kernel import modes, protocols
from froth.kernel.run_rkc import extras_of
from froth.settings import Settings

# in a fresh numba cache (every kernel compiled in this process, none loaded from disk, which
# would leave the callees' dispatchers without signatures), run a script through the froth
# command's entry point and report every froth dispatcher's specialisations
CHILD = r"""
import gc, json, sys
from numba.core.registry import CPUDispatcher
from froth.cli_main import main
rc = main(["run", sys.argv[1], "--json"])
sigs = {}
for o in gc.get_objects():
    if isinstance(o, CPUDispatcher) and o.py_func.__module__.startswith("froth"):
        sigs[o.py_func.__module__ + "." + o.py_func.__qualname__] = len(o.signatures)
print("SIGNATURES " + json.dumps({"rc": rc, "sigs": sigs}))
"""

PLAIN = """voronoi 16 seed 1 area 0.09
set progress off
relax until 1e-2
shear 0.05 rate 1
stress
"""


def _specialisations(tmp_path, script: str) -> dict:
    path = tmp_path / "scene.froth"
    path.write_text(script)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(path)],
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=900,
    )
    line = [s for s in out.stdout.splitlines() if s.startswith("SIGNATURES ")]
    assert line, out.stderr[-2000:]
    got = json.loads(line[0][len("SIGNATURES ") :])
    assert got["rc"] == 0, out.stderr[-2000:]
    return got["sigs"]


@pytest.mark.slow
@pytest.mark.integration
def test_a_plain_scene_compiles_each_kernel_once_and_no_unused_feature(tmp_path):
    # a full compile of the RKC kernel in a subprocess: a minute or two
    sigs = _specialisations(tmp_path, PLAIN)
    assert sigs["froth.kernel.rkc.run_rkc"] == 1
    # exactly one specialisation of everything compiled: a second one compiles a function
    # again (a literal 0, False or -1 passed between kernels did, 12 of them before)
    assert {name: n for name, n in sigs.items() if n > 1} == {}
    # the features the scene has not: their kernels never compiled (0 signatures: pruned)
    for unused in (
        "froth.kernel.pressures.exact_pressures",  # pressure exact
        "froth.kernel.pressures.project",
        "froth.kernel.walls.hold_velocities",  # walls
        "froth.kernel.walls.add_arc_areas",
        "froth.kernel.walls.snap",
        "froth.kernel.walls.turn",
        "froth.kernel.gas_flow.add_laplacian",  # gas diffusion
        "froth.kernel.gas_flow.t2_watch",
        "froth.kernel.step.diffuse",
    ):
        assert sigs.get(unused, 0) == 0, unused


def _extras(command: str, **settings):
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.settings.progress = False
    s.run(command)
    run = protocols.Run(s.foam, Settings(**settings), None, None, "test")
    return extras_of(run._mesh(), run._params(modes.SHEAR_NONE, 0.0, 0.0, 0.0, 0.0, 0.0))


def test_extras_is_none_only_for_a_scene_without_the_features_pruned_from_the_kernel():
    periodic = "voronoi 16 seed 1 area 0.09"
    assert _extras(periodic) is None  # gas pressure, pairwise exchange, no walls
    assert _extras(periodic, pressure="exact") is True
    assert _extras(periodic, diffusion=0.05) is True
    assert _extras(periodic, exchange="cyclic") is True
    assert _extras("voronoi 100 seed 1 lloyd 2 annulus 1 2") is True  # walls
