"""Exact areas with walls (``pressure exact``): the area system of ``froth.kernel.areas`` with
the walls' arcs and the motion a wall allows, for both integrators.

A bubble's area counts each curved wall chord's arc (``walls.add_arc_areas``), and a point on
a wall moves along it only (``walls.hold_velocities``). So the area gradient J that the
pressures push with and the area rates read is the arc-inclusive one: a curved wall chord
contributes nothing at its ends, which slide along the curve (where its push has no part
along t: ``walls.drop_arc_push``) or are held (mobility zero); a straight wall's chord pushes
along its normal, which the projected mobility removes. K = J^T M J with M the projected
mobilities (the tensor m_t t t^T at a point sliding on a wall, 0 at a held one).

- ``k_solve``: K p = r by conjugate gradients (``areas.cg_held``, the one loop, with the
  walls' product ``wall_k.k_times``; bubbles with no target held at 0; a foam the walls close
  on every side, a box or a channel, has K's uniform null space, projected out as on a
  torus). ``pressures.exact_pressures`` solves the step's multipliers with it.
- ``project_walls``: the projection of a state back onto its target areas, the points on
  walls moved along their curves and put back on them (Newton on the areas, to 1e-13
  relative), as ``areas.project_areas`` does without walls.
"""

from __future__ import annotations

from numba import njit

from froth.kernel.areas import areas_from_d, cg_held, segments
from froth.kernel.mobility import mobility, times_mobility
from froth.kernel.modes import FAST
from froth.kernel.wall_k import _gradient, closed
from froth.kernel.walls import (
    _tangent,
    add_arc_areas,
    drop_wall_lengths,
    snap,
)

PROJECT_ITERATIONS = 20  # Newton on the areas (the curves' snap makes it not quite linear)


@njit(cache=True, fastmath=FAST)
def k_solve(cons, rhs, x, kf, target_area, tol, maxit):
    """Solve K x = rhs (``wall_k.k_times``) by ``areas.cg_held``'s conjugate gradients, x the
    warm start, updated in place: the bubbles with no target (target_area <= 0) are no
    constraint, their entries held at 0; with every bubble held in a foam the walls close
    (``wall_k.closed``), rhs's mean is projected out (K's null space, as on a torus). Stops
    when the RMS residual is below tol x the mean |rhs|; returns the iterations."""
    return cg_held(rhs, x, kf, target_area, tol, maxit, cons, closed(cons, kf[2], kf[3]))


@njit(cache=True)
def projected_mobility(cons, pos, is_vertex, mob, mobt):
    """The scalar mobilities ``mob`` made the walls' tensors, in place: (mob, mobt) =
    (m_xx; m_xy, m_yy) at every vertex, m t t^T at a point sliding on a wall (t its curve's
    tangent), 0 at a point held on a wall (a corner, a wall piece's interior point, a wall
    without slip)."""
    m = cons.motion
    point, code, val, par = cons.point, cons.code, cons.val, cons.par
    for p in range(len(mob)):
        if point[p, 0] < 0:
            if is_vertex[p]:
                mobt[p, 0] = 0.0
                mobt[p, 1] = mob[p]
            continue
        kind, tx, ty = _tangent(point, m, code, val, par, p, pos, is_vertex)
        if kind == 1 and m[point[p, 0], 2] == 0.0:
            k = mob[p]
            mob[p] = k * tx * tx
            mobt[p, 0] = k * tx * ty
            mobt[p, 1] = k * ty * ty
        else:
            mob[p] = 0.0
            mobt[p, 0] = 0.0
            mobt[p, 1] = 0.0


@njit(cache=True, fastmath=FAST)
def project_walls(cons, pos, periods, mesh, lam, vertex_pressure, work, pres, pressure_scale):
    """``froth.kernel.areas.project_areas`` with walls: the positions projected onto the area
    constraints, dx_p = M_p sum_b c_b grad_p A_b with K c = A0 - A (``k_solve``), the areas
    the arc-inclusive ones, M the walls' projected mobilities (``projected_mobility``; a wall
    piece carries no drag, so its lengths are not in a point's), and the points on walls put
    back on their curves after each update (``walls.snap``); Newton until every area is
    within 1e-13 relative. Adds pressure_scale * c to ``pres``. mesh and work as
    project_areas's; work adds (mobt,) the vertices' tensors' other entries."""
    (
        seg_a, seg_b, seg_wrap, film_start, bubble_start, bubble_film, bubble_sign,
        seg_left, seg_right, is_vertex, fixed, target_area,
    ) = mesh  # fmt: skip
    dx, dy, ln, areas, err, mult, hsum, mob, g, mobt = work
    P = len(pos)
    S = len(seg_a)
    nb = len(target_area)
    kf = (seg_a, seg_b, seg_left, seg_right, is_vertex, dx, dy, mob, mobt, g)
    for _it in range(PROJECT_ITERATIONS):
        segments(pos, seg_a, seg_b, seg_wrap, periods, dx, dy, ln)
        areas_from_d(
            dx, dy, pos, seg_a, seg_b, film_start, bubble_start, bubble_film, bubble_sign, areas
        )
        add_arc_areas(cons, pos, seg_a, seg_b, dx, dy, seg_left, seg_right, areas)
        emax = 0.0
        for b in range(nb):
            if target_area[b] <= 0.0:
                err[b] = 0.0
                continue
            err[b] = target_area[b] - areas[b]
            if abs(err[b]) > emax * target_area[b]:
                emax = abs(err[b]) / target_area[b]
        if emax < 1e-13:
            return
        for p in range(P):
            hsum[p] = 0.0
        for s in range(S):
            hsum[seg_a[s]] += ln[s]
            hsum[seg_b[s]] += ln[s]
        drop_wall_lengths(cons, seg_a, seg_b, ln, hsum)
        mobility(is_vertex, fixed, hsum, lam, vertex_pressure, mob)
        projected_mobility(cons, pos, is_vertex, mob, mobt)
        for b in range(nb):
            mult[b] = 0.0
        k_solve(cons, err, mult, kf, target_area, 1e-14, 500)
        _gradient(cons, mult, seg_a, seg_b, seg_left, seg_right, dx, dy, g)
        times_mobility(is_vertex, mob, mobt, 1.0, g)
        for p in range(P):
            pos[p, 0] += g[p, 0]
            pos[p, 1] += g[p, 1]
        snap(cons, pos)
        for b in range(nb):
            pres[b] += pressure_scale * mult[b]
