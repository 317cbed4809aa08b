"""Local events inside the RKC kernel: whether a step left a segment outside [l_min, l_max] or a
film ready for a T1 (``needs_topology``, ``needs_t1``), the remesh done there
(``remesh_mesh``: splits and merges, the walls' arrays carried), and the T1 pass
(``t1_pass``: the T1s the kernel can do alone, the rest handed to Python), and the T2s brought
forward (``t2_early``: bubbles the step would otherwise wait for, docs/physics.md, "Local
events at step ends"). ``mesh_areas`` is the bubbles' areas of a mesh, walls' arcs included.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from froth.kernel.areas import areas_from_d
from froth.kernel.gas_flow import DRAIN_FRACTION
from froth.kernel.modes import FAST_RKC, SINGLE_BLOCKED, SINGLE_T1
from froth.kernel.step import Mesh, segment_due
from froth.kernel.t1_batch import (
    SLACK,
    packed_loops,
    padded_loops,
    t1_reason_local,
    t1_swap_local,
    vertex_ends,
)
from froth.kernel.topology import _films_from_lengths, _remesh_films
from froth.kernel.walls import Cons, add_arc_areas, has_walls, snap
from froth.mesh.foam import Films
from froth.mesh.primitives import seg_vector


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def mesh_areas(mesh, w, pos, out, extras=True):
    """The bubbles' areas into ``out``, from the segment vectors in w.seg.dx, w.seg.dy (of ``pos``).
    extras: None leaves the walls' arcs out of the compile (``froth.kernel.ode.rhs``)."""
    areas_from_d(
        w.seg.dx,
        w.seg.dy,
        pos,
        mesh.seg_a,
        mesh.seg_b,
        mesh.film_start,
        mesh.bubble_start,
        mesh.bubble_film,
        mesh.bubble_sign,
        out,
    )
    if extras is not None and has_walls(mesh.cons):  # curved walls: their arcs' areas
        add_arc_areas(mesh.cons, pos, mesh.seg_a, mesh.seg_b, w.seg.dx, w.seg.dy, mesh.seg_left,
                      mesh.seg_right, out)  # fmt: skip


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def needs_topology(mesh, prm, ln):
    """Whether any segment needs the mesh changed (``step.segment_due``)."""
    for s in range(len(ln)):
        if segment_due(ln[s], mesh.seg_single[s], prm.l_min, prm.l_max, prm.l_curve):
            return True
    return False


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def needs_t1(mesh, prm, ln):
    """A one-segment film between free vertices shorter than l_min (a T1: ``t1_pass``)."""
    for s in range(len(ln)):
        if mesh.seg_single[s] == SINGLE_T1 and ln[s] < prm.l_min:
            return True
    return False


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def t2_early(bubble_start, areas, area_min, rate, h_want, reach, blocked, drain, pick):
    """The T2s brought forward: marks in ``pick`` (one flag a bubble) each three-sided bubble
    not ``blocked`` (gas_flow.t2_watch's flags), from the T2 threshold ``area_min`` up to
    ``reach`` x it, that would cut the step ``h_want``: half-way below the threshold within
    it at the watch's ``rate``, or losing more than DRAIN_FRACTION of its gas within it
    (gas_flow.drain_limit's rule; ``drain``: each bubble's gas lost per unit time, the target
    areas, and whether the run has that flux, drain_limit's scratch). The call then hands
    back and Python removes them now (``Outcome.t2_pick``; ``Run._vanish`` in
    froth.kernel.run), up to that step early, as a bubble that crossed the threshold is
    removed up to a step late. Returns how many."""
    flux, target, drains = drain
    n = 0
    for b in range(len(bubble_start) - 1):
        pick[b] = False
        if bubble_start[b + 1] - bubble_start[b] != 3 or blocked[b]:
            continue
        a = areas[b]
        if not (area_min <= a < reach * area_min):
            continue
        due = (a - 0.5 * area_min) / rate < h_want
        if drains and flux[b] > 0.0 and DRAIN_FRACTION * target[b] < flux[b] * h_want:
            due = True
        if due:
            pick[b] = True
            n += 1
    return n


@njit(cache=True)
def remesh_mesh(mesh, prm, pos, mass, box, ln, extras=True):
    """Split and merge (froth.kernel.topology._remesh) and rebuild the per-segment arrays of
    the mesh for the new segments; films and bubbles keep their indices. Returns (pos, mass,
    mesh, splits, merges): the arrays given when there is nothing to split or merge (only a
    T1 is due)."""
    # the films to remesh from the step loop's lengths of the same state (w.seg.ln), not again
    # (a segment no split can make, of a foam that has blown up, is left whole: the kernel's
    # blow-up check or Python's remesh, which refuses it by name, stops the run)
    needs, extra, longest, _ = _films_from_lengths(
        mesh.film_start, ln, prm.l_min, prm.l_max, prm.l_curve, np.bool_(True)
    )
    if not needs.any():
        return pos, mass, mesh, 0, 0
    new_pos, newidx, a, b, wr, m, start, n_split, n_merge = _remesh_films(
        pos,
        mesh.seg_a,
        mesh.seg_b,
        mesh.seg_wrap,
        mass,
        mesh.film_start,
        box,
        (prm.l_min, prm.l_max, prm.l_curve),
        (needs, extra, longest),
    )
    P_new = len(new_pos)
    is_vertex, fixed = _point_flags(mesh.is_vertex, mesh.fixed, newidx, P_new)
    g0, left, right, single = _segment_arrays(mesh, start, a, b, fixed)
    # (extras None: no walls, whose code stays out of the compile; froth.kernel.ode.rhs)
    cons = (
        _remeshed_cons(mesh.cons, newidx, P_new, a, b, start) if extras is not None else mesh.cons
    )
    walls = has_walls(cons)
    if extras is not None and walls:
        snap(cons, new_pos)  # a split's new point is the chord's midpoint: onto the curve
    new_mesh = Mesh(
        a,
        b,
        wr,
        g0,
        left,
        right,
        single,
        is_vertex,
        fixed,
        start,
        mesh.bubble_start,
        mesh.bubble_film,
        mesh.bubble_sign,
        mesh.gas_c,
        mesh.target_area,
        mesh.ring,
        cons,
    )
    return new_pos, m, new_mesh, n_split, n_merge


@njit(cache=True)
def _point_flags(is_vertex_old, fixed_old, newidx, P_new):
    """The remeshed points' is_vertex and fixed flags (a point keeps its own; new ones are
    neither)."""
    is_vertex = np.zeros(P_new, np.bool_)
    fixed = np.zeros(P_new, np.bool_)
    for p in range(len(is_vertex_old)):  # (the old points: newidx goes on for new ones)
        q = newidx[p]
        if q >= 0:
            is_vertex[q] = is_vertex_old[p]
            fixed[q] = fixed_old[p]
    return is_vertex, fixed


@njit(cache=True)
def _segment_arrays(mesh, start, a, b, fixed):
    """The remeshed segments' tension, sides and T1 codes, each film's from its first segment
    before (films keep their indices)."""
    S_new = len(a)
    g0 = np.empty(S_new)
    left = np.empty(S_new, np.int64)
    right = np.empty(S_new, np.int64)
    single = np.empty(S_new, np.int8)
    for f in range(len(start) - 1):
        s0 = mesh.film_start[f]
        film_g0 = mesh.seg_gamma0[s0]
        film_l = mesh.seg_left[s0]
        film_r = mesh.seg_right[s0]
        film_blocked = mesh.seg_single[s0] == SINGLE_BLOCKED
        lo = start[f]
        hi = start[f + 1]
        code = 0
        if hi - lo == 1:
            # a blocked film stays blocked; a film ending at a fixed vertex never T1s (nor,
            # as yet, one ending on a wall: docs/scenes.md)
            code = 2 if film_blocked or fixed[a[lo]] or fixed[b[lo]] else 1
            # (next to a wall: 1, and the T1 pass hands it to Python, which swaps or blocks it)
        for s in range(lo, hi):
            g0[s] = film_g0
            left[s] = film_l
            right[s] = film_r
            single[s] = code
    return g0, left, right, single


@njit(cache=True)
def _remeshed_cons(cons, newidx, P_new, a, b, start):
    """The walls' arrays for a remeshed mesh: a vertex keeps its curves, a wall piece's points
    (old and new) are on its curve, a segment is a wall piece's if its film is."""
    if not has_walls(cons):
        return cons
    point = np.full((P_new, 2), -1, np.int64)
    for p in range(cons.point.shape[0]):  # (the old points; newidx goes on for new ones)
        q = newidx[p]
        if q >= 0:
            point[q, 0] = cons.point[p, 0]
            point[q, 1] = cons.point[p, 1]
    seg_wall = np.zeros(len(a), np.bool_)
    for f in range(len(start) - 1):
        c = cons.film[f]
        if c < 0:
            continue
        for s in range(start[f], start[f + 1]):
            seg_wall[s] = True
            if s > start[f]:  # an interior point of the piece
                point[a[s], 0] = c
                point[a[s], 1] = -1
    seg_con = np.full(len(a), -1, np.int64)
    for f in range(len(start) - 1):
        for s in range(start[f], start[f + 1]):
            seg_con[s] = cons.film[f]
    return Cons(point, cons.code, cons.val, cons.par, seg_wall, cons.film, seg_con, cons.motion,
                cons.ecode, cons.evals)  # fmt: skip


@njit(cache=True)
def _next_short(fs, single, seg_a, seg_b, seg_wrap, pos, box, l_min, f):
    """The first film from f on that ``t1_pass`` swaps: one segment between free vertices
    (SINGLE_T1) not at least l_min long at ``pos`` now (a NaN length too, as before); F if
    none."""
    F = len(fs) - 1
    while f < F:
        s = fs[f]
        if fs[f + 1] - s == 1 and single[s] == SINGLE_T1:
            x, y = seg_vector(pos, seg_a[s], seg_b[s], seg_wrap[s, 0], seg_wrap[s, 1], box)
            if not np.sqrt(x * x + y * y) >= l_min:
                return f
        f += 1
    return F


@njit(cache=True)
def t1_pass(mesh, prm, pos, mass, box, torus, l_new, events, n_events, time, strain):
    """The T1s the mesh asks for, as ``protocols.swap_short_films`` does them outside an
    equilibrium: each one-segment film between free vertices shorter than l_min, in film
    order (its length taken after the swaps before it), swapped by ``t1_batch.t1_swap_local`` (pos
    and mass in place), logged in ``events``. Hands the rest to Python (returns handed) at a
    film a T1 cannot swap (Python blocks it), when ``events`` is full, or when a blocked film
    has grown back past l_min (Python unblocks it), before any swap. Returns (mesh,
    n_events, handed)."""
    fs = mesh.film_start
    F = len(fs) - 1
    for f in range(F):
        s = fs[f]
        if fs[f + 1] - s == 1 and mesh.seg_single[s] == SINGLE_BLOCKED:
            if mesh.fixed[mesh.seg_a[s]] or mesh.fixed[mesh.seg_b[s]]:
                continue  # pinned, not blocked: never swapped
            x, y = seg_vector(pos, mesh.seg_a[s], mesh.seg_b[s], mesh.seg_wrap[s, 0],
                              mesh.seg_wrap[s, 1], box)  # fmt: skip
            if np.sqrt(x * x + y * y) >= prm.l_min:
                return mesh, n_events, True
    film_left = np.empty(F, np.int64)
    film_right = np.empty(F, np.int64)
    for f in range(F):
        film_left[f] = mesh.seg_left[fs[f]]
        film_right[f] = mesh.seg_right[fs[f]]
    # the swaps edit the mesh's segment arrays in place (as they do pos and mass): the mesh
    # handed in is the kernel's own or the run's, which takes the new one (Run._adopt); a
    # copy of each was O(S) a pass, and a pass comes at most steps of a large foam
    seg_a, seg_b, seg_wrap = mesh.seg_a, mesh.seg_b, mesh.seg_wrap
    seg_left, seg_right = mesh.seg_left, mesh.seg_right
    b_start, b_film, b_sign = mesh.bubble_start, mesh.bubble_film, mesh.bubble_sign
    # the film ends at each point and the loops with room, once a pass (t1_batch: each T1
    # then costs the films it touches), made at the first short film
    ends_start, ends = np.empty(0, np.int64), np.empty(0, np.int64)
    lp_start, lp_n = np.empty(0, np.int64), np.empty(0, np.int64)
    lp_film, lp_sign = np.empty(0, np.int64), np.empty(0, np.int64)
    built = False
    swapped = False
    handed = False
    # (the candidates found by a loop of their own: as this loop's own steps, with every array
    # of the pass live in its body, the scan took 1.1 ms a pass of no swap over 30,000 films,
    # against 52 us so; measured, the cause not pinned down)
    f = _next_short(fs, mesh.seg_single, seg_a, seg_b, seg_wrap, pos, box, prm.l_min, np.int64(0))
    while f < F:
        s = fs[f]
        x, y = seg_vector(pos, seg_a[s], seg_b[s], seg_wrap[s, 0], seg_wrap[s, 1], box)
        if not built:
            ends_start, ends = vertex_ends(seg_a, seg_b, fs, len(pos))
            lp_start, lp_n, lp_film, lp_sign = padded_loops(
                b_start, b_film, b_sign, np.int64(SLACK)
            )
            built = True
        code, _ = t1_reason_local(
            seg_a, seg_b, fs, film_left, film_right, mesh.fixed, lp_n, ends_start, ends, f
        )
        if has_walls(mesh.cons) and (
            mesh.cons.point[seg_a[s], 0] >= 0 or mesh.cons.point[seg_b[s], 0] >= 0
        ):
            code = 8  # a T1 next to a wall: Python's (froth.kernel.wall_t1)
        if code != 0 or n_events == events.shape[0]:
            handed = True
            break
        mid_x = pos[seg_a[s], 0] + 0.5 * x  # the T1's place: the swap turns s about it
        mid_y = pos[seg_a[s], 1] + 0.5 * y
        films = Films(pos, seg_a, seg_b, seg_wrap, mass, fs, film_left, film_right)
        L, R, T, Bo = t1_swap_local(
            films, (lp_start, lp_n, lp_film, lp_sign), ends_start, ends, box, torus, f, l_new
        )
        if L < 0:  # a loop without room: packed and laid out again
            b_start, b_film, b_sign = packed_loops(lp_start, lp_n, lp_film, lp_sign)
            lp_start, lp_n, lp_film, lp_sign = padded_loops(
                b_start, b_film, b_sign, np.int64(SLACK)
            )
            L, R, T, Bo = t1_swap_local(
                films, (lp_start, lp_n, lp_film, lp_sign), ends_start, ends, box, torus, f, l_new
            )
        swapped = True
        seg_left[s] = film_left[f]  # (a T1 changes the sides of its own film only)
        seg_right[s] = film_right[f]
        row = events[n_events]
        row[0] = time
        row[1] = strain
        row[2] = f
        row[3] = L
        row[4] = R
        row[5] = T
        row[6] = Bo
        row[7] = mid_x
        row[8] = mid_y
        n_events += 1
        # the next one, its length taken after the swaps before it
        f = _next_short(fs, mesh.seg_single, seg_a, seg_b, seg_wrap, pos, box, prm.l_min, f + 1)
    if swapped:
        b_start, b_film, b_sign = packed_loops(lp_start, lp_n, lp_film, lp_sign)
    new_mesh = Mesh(
        seg_a,
        seg_b,
        seg_wrap,
        mesh.seg_gamma0,
        seg_left,
        seg_right,
        mesh.seg_single,
        mesh.is_vertex,
        mesh.fixed,
        fs,
        b_start,
        b_film,
        b_sign,
        mesh.gas_c,
        mesh.target_area,
        mesh.ring,
        mesh.cons,
    )
    return new_mesh, n_events, handed
