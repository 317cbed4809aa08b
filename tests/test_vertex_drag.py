"""`set vertex_drag consistent`: a vertex moved by its half-segments' drag instead of Eq. 4's
(docs/convergence.md, section 1b; docs/physics.md, Eq. 4). The kernels against the numpy
reference to 1e-12 are in tests/test_kernel_reference.py; here, as a user runs it: a script
through `froth run`, the refusal where it is not built, and (slow) the order it buys."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from conftest import froth_run

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
import vertex_drag as bench  # noqa: E402  (bench/ is not a package)

SCRIPT = """voronoi 30 seed 2 area 0.09
set E_hat 0
set integrator {integrator}
set vertex_drag {drag}
relax 0.05
shear 0.2 rate 1
stress
"""


def _stress(tmp_path: Path, integrator: str, drag: str) -> dict:
    path = tmp_path / f"{integrator}-{drag}.froth"
    path.write_text(SCRIPT.format(integrator=integrator, drag=drag))
    r = froth_run("run", str(path), "--json")
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_a_script_with_the_consistent_drag_runs_under_both_integrators(tmp_path):
    # rkc (the default accuracy, 1e-3) and forward Euler (dt auto) under the consistent drag
    # agree on sigma_xy to the accuracy asked, on the stress scale (the trace: what `accuracy`
    # is defined on). Measured: 0.0340527 and 0.0340890, 2e-5 of the trace (1e-3 of sigma_xy:
    # forward Euler at dt 7.7e-5 and 4e-5 lands one event apart from rkc, at 2e-5 within 1e-4
    # of it). The paper's drag gives 0.03811 here, 12% more: the setting reaches the kernels.
    rkc = _stress(tmp_path, "rkc", "consistent")
    explicit = _stress(tmp_path, "explicit", "consistent")
    paper = _stress(tmp_path, "rkc", "paper")
    trace = explicit["sxx"] + explicit["syy"]
    assert abs(rkc["sxy"] - explicit["sxy"]) / trace < 1e-3
    assert abs(paper["sxy"] / rkc["sxy"] - 1) > 0.05


def test_the_consistent_drag_under_exact_pressure_is_refused_where_it_is_asked(tmp_path):
    path = tmp_path / "s.froth"
    path.write_text(
        "voronoi 10 seed 2 area 0.09\nset pressure exact\nset vertex_drag consistent\nrelax 0.01\n"
    )
    r = froth_run("run", str(path))
    assert r.returncode != 0
    assert "Traceback" not in r.stderr
    assert "s.froth:4:1: vertex_drag consistent is built for the gas pressures" in r.stderr
    assert "hint: set pressure gas, or set vertex_drag paper" in r.stderr


@pytest.mark.slow
def test_the_consistent_drag_makes_the_dry_foam_second_order():
    # bench/vertex_drag.py's l_max study at E_hat = 0 (docs/convergence.md): measured p = 1.79
    # (max over strains) and 0.67% at l_max 0.12 with the consistent drag; Eq. 4's p = 0.80 and
    # 4.77%. The band 1.5 < p < 2.5 is the second order with the O(h) correction three levels
    # leave (the Y's band in test_spatial_order is 1.8-2.8 on a cleaner problem); the error
    # at 0.12 must stay under 1%
    res = bench._run("consistent", 0.0)
    assert all(not t for t in res["t1_during_run"])
    assert 1.5 < res["p_richardson_max"][0] < 2.5, res
    assert res["rel_error_vs_extrapolated_last"][0] < 0.01, res
    paper = bench._run("paper", 0.0)
    assert paper["p_richardson_max"][0] < 1.2, paper
