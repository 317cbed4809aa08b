"""bench/vertex_drag.py: the consistent vertex drag, an experiment on a patched copy of the
explicit kernel (docs/convergence.md, "On the foam, measured"). The fast test keeps the patch
applicable as the kernel changes; the slow one re-measures the orders the docs quote."""

from __future__ import annotations

import py_compile
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
import vertex_drag as vd  # noqa: E402  (bench/ is not a package)


def test_the_consistent_drag_patch_applies_to_the_kernel(tmp_path):
    # every fragment the patch replaces is in froth/kernel/step.py exactly once (else the bench
    # stops, saying so), and the patched kernel is valid Python
    copy = vd._patched_copy(tmp_path)
    step = copy / "froth" / "kernel" / "step.py"
    text = step.read_text()
    assert text.count("mu_t = mu if surf else 0.0") == 1
    assert text.count("vx[p] = (myy * bx - mxy * by) / det") == 1
    py_compile.compile(str(step), doraise=True)


@pytest.mark.slow
def test_the_consistent_drag_makes_the_dry_foam_second_order(tmp_path):
    # measured (docs/convergence.md): E_hat = 0, consistent drag p = 1.80 (max), 0.67% at
    # l_max 0.12; Eq. 4's drag p = 0.80, 4.77%. The band 1.5 < p < 2.5 is the second order
    # with the O(h) correction three levels leave (the Y's band in test_spatial_order is
    # 1.8-2.8 on a cleaner problem); the error at 0.12 must stay under 1% (measured 0.67%)
    copy = vd._patched_copy(tmp_path / "consistent")
    res = vd._run(copy, tmp_path / "cache", 0.0)
    assert all(not t for t in res["t1_during_run"])
    assert 1.5 < res["p_richardson_max"][0] < 2.5, res
    assert res["rel_error_vs_extrapolated_last"][0] < 0.01, res
