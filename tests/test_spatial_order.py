"""The spatial order of the vertex law on the analytic-geometry "Y" (bench/spatial_order.py,
docs/convergence.md "Why first order"): three curved films from one free vertex to fixed
ends, fixed pressures, the vertex position at t = 0.01 at l = 0.12, 0.06, 0.03, 0.015.

Measured (Richardson p from successive differences): Eq. 4 as froth has it (drag lam sum l_i)
p = -0.29, 0.23 -- no convergence yet at these l, the vertex drag error is O(l) and its
transient dominates; the normal-only trapezoid drag lam sum (l_i/2) n_i n_i^T p = 2.40, 2.17.
Asserted with room for the pre-asymptotic spread: paper < 0.8 (not second order), normal in
(1.8, 2.8) on the finer pair (second order, not third). About 3 s.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "bench"))

import spatial_order  # noqa: E402


def test_vertex_drag_sets_the_spatial_order_of_the_y():
    res = spatial_order.dynamic_case(drags=("paper", "normal"))
    p_paper = res["paper"]["p_richardson"]
    p_normal = res["normal"]["p_richardson"]
    assert max(p_paper) < 0.8, p_paper
    assert 1.8 < p_normal[-1] < 2.8, p_normal
    assert p_normal[0] > 1.8, p_normal
    # and the normal drag's error is two orders smaller at l = 0.12 -> 0.06
    assert res["normal"]["diff"][0] < 0.05 * res["paper"]["diff"][0]
