"""The area system's matrix with walls, K = J^T M J (``k_times``), and whether the walls
close the foam (``closed``): what ``froth.kernel.areas.cg_held`` solves with when a scene has
walls (``froth.kernel.wall_areas``), in a module of its own so that the one conjugate-gradient
loop, in ``froth.kernel.areas``, can call it without an import cycle.

J is the arc-inclusive area gradient (``walls.drop_arc_push``: a curved wall chord pushes
nothing at its ends) and M the projected mobilities (``wall_areas.projected_mobility``).
"""

from __future__ import annotations

from numba import njit

from froth.kernel.mobility import times_mobility
from froth.kernel.modes import FAST
from froth.kernel.walls import curved_chord


@njit(cache=True, fastmath=FAST)
def _gradient(cons, x, seg_a, seg_b, seg_left, seg_right, dx, dy, g):
    """g = J^T x per point (P, 2): the push of multipliers x (nothing outside), the curved wall
    chords' left out (``walls.drop_arc_push``)."""
    g[:, :] = 0.0
    for s in range(len(seg_a)):
        if curved_chord(cons, s):
            continue
        pl = x[seg_left[s]] if seg_left[s] >= 0 else 0.0
        pr = x[seg_right[s]] if seg_right[s] >= 0 else 0.0
        c = 0.5 * (pl - pr)
        g[seg_a[s], 0] += c * dy[s]
        g[seg_a[s], 1] -= c * dx[s]
        g[seg_b[s], 0] += c * dy[s]
        g[seg_b[s], 1] -= c * dx[s]


@njit(cache=True, fastmath=FAST)
def _rates(cons, v, seg_a, seg_b, seg_left, seg_right, dx, dy, out):
    """out = J v: the area rates of velocities v that move the points on walls along them (or
    not at all), the curved wall chords' left out (their arcs slide with their ends)."""
    out[:] = 0.0
    for s in range(len(seg_a)):
        if curved_chord(cons, s):
            continue
        a = seg_a[s]
        b = seg_b[s]
        val = 0.5 * (dy[s] * (v[a, 0] + v[b, 0]) - dx[s] * (v[a, 1] + v[b, 1]))
        if seg_left[s] >= 0:
            out[seg_left[s]] += val
        if seg_right[s] >= 0:
            out[seg_right[s]] -= val


@njit(cache=True, fastmath=FAST)
def k_times(cons, x, kf, out):
    """out = K x = J M J^T x, kf = (seg_a, seg_b, seg_left, seg_right, is_vertex, dx, dy, mob,
    mobt, g): M the points' mobilities, a vertex's the tensor (mob, mobt) (the walls'
    projection's), an interior point's the scalar mob."""
    seg_a, seg_b, seg_left, seg_right, is_vertex, dx, dy, mob, mobt, g = kf
    _gradient(cons, x, seg_a, seg_b, seg_left, seg_right, dx, dy, g)
    times_mobility(is_vertex, mob, mobt, 1.0, g)
    _rates(cons, g, seg_a, seg_b, seg_left, seg_right, dx, dy, out)


@njit(cache=True)
def closed(cons, seg_left, seg_right):
    """Whether the walls close the foam on every side (a box, a channel): every segment with
    the outside on one side is a wall chord, so a uniform pressure pushes only on walls, which
    take it, and K has the uniform null space."""
    for s in range(len(seg_left)):
        if (seg_left[s] < 0 or seg_right[s] < 0) and cons.seg_con[s] < 0:
            return False
    return True
