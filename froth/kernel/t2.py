"""T2: a bubble of three sides (or a lens of two) that has shrunk away is removed.

The topology (Weaire & Hutzler, The Physics of Foams, 1999, ch. 2): a bubble of three sides
with vertices v0, v1, v2 (in its loop's order) and loop films f0 = v0->v1, f1 = v1->v2,
f2 = v2->v0; each vertex vk also ends one outer film gk. The T2 removes the bubble, f0, f1, f2
with their interior points and v1, v2, and moves v0 to the bubble's centroid c, where g0, g1
and g2 now meet. The neighbour across fk loses that side; the outer films keep their shapes
but for the one segment that ended at vk and now ends at c. V - E + F is unchanged (-2 + 3 - 1).

A neighbour of three sides is left with two: a lens, two films between the same two vertices
(Surface Evolver's foams have them too). A lens shrinks faster still (von Neumann: n - 6 = -4)
and goes by its own T2 (``_lens_t2``) below ``lens_threshold``: its two films, one of its two
vertices and the lens go, and its two outer films are joined into one film through the other
vertex, moved to the lens's middle (V - E + F: -2 + 3 - 1); each bubble across it loses two
sides. A lens whose films the remesh has left straight (a film of two segments is recentred
on its chord when one is shorter than l_min) has no area left and goes at once.

Conservation, to rounding: the surfactant of the removed films goes in equal parts to the
segments at the joint (thirds for a triangle, halves for a lens); the bubble's target area
(its gas, all but gone) in equal parts to its neighbours. Whatever remains of the bubble's area
(at the threshold, ``area_threshold``, a triangle of sides l_min) the neighbours take with the
joint's move; the next area projection (or the gas law) absorbs it.

Wraps: on a torus the loop is unwrapped from v0 (u0 = pos[v0], u(k+1) = uk + fk's vector), vk
lies at uk = pos[vk] + nk P with nk integer, and c is placed in v0's frame. A segment of gk that
started at vk now starts at c: its wrap w becomes w + nk; one that ended there, w - nk (the
vector from c is the old vector plus uk - c). The bubble must be small: a loop that wraps the
torus is refused.

A three-sided bubble below the lens threshold that a T1 has squeezed to less than SQUEEZED of
its target area goes too (``squeezed``), with diffusion, and so does one below the lens
threshold with a film shorter than l_min, whose T1 is refused (``collapsed``).

At walls (a wall piece is a side: docs/coarsening.md, "T2s at walls and at fixed points"),
each as Surface Evolver's ``delete`` collapses edges (a vertex on a constraint the edge is
not on kept):

- a wall triangle (two films from a free vertex to film ends on one wall, and the wall piece
  between them): the joint is v0, the wall piece's first end, moved to the middle of its
  two ends and put on the wall's curve; the film at the free vertex now ends there on the
  wall, between the wall pieces beyond the two ends (the box's area exact: the wall pieces
  still cover the wall), and takes all the films' surfactant;
- a corner bubble (one film from one wall to another, a wall piece on each to their corner):
  the corner stays, the wall pieces beyond the film's ends reach it, the neighbour fills it;
- a wall lens (one film and its wall piece): the lens's T2, the joint on the wall inside the
  joined wall piece (its interior point, on the curve through it).

Where no film is left at the joint (the corner, the wall lens) the film's surfactant goes in
halves to the neighbour's films next to its wall pieces (``_to_loop_films``); a wall piece's
mass is its length (Gamma = 1, not counted) and is set again where its ends moved; the gas
goes to the bubbles across the films. A triangle with one fixed vertex joins its films there
(the point does not move); a lens with a fixed vertex is refused.

Refused (``T2Blocked``): a bubble of more than three sides, two fixed vertices or a fixed
point inside a film, a fixed point of a wall bubble, a vertex on a wall of a bubble that has
no wall piece there, an outer film shared by two of its vertices (it would become a loop), a
neighbour that would be left with fewer than two sides (or, at a wall, with no film), a
bubble that wraps the torus; for a lens also the same bubble on both its sides and outer
films of different tensions or walls.
Ids: bubbles, films and points after removed ones move down (as every froth topology change
renumbers); body and facet attributes follow their bubble, vertex and edge attributes are
carried by ``froth.interp.user_data`` as after any remesh.
"""

from __future__ import annotations

import math

import numpy as np

from froth.kernel.gas_flow import LENS_RATIO
from froth.kernel.topology import held_points
from froth.mesh.constraints import snap_point
from froth.mesh.foam import Foam, T2Event
from froth.mesh.geometry import bubble_areas

SQRT3_4 = math.sqrt(3.0) / 4.0
# how a three-sided bubble goes (``_triangle_plan``)
FREE, FIXED, WALL, CORNER = "free", "fixed", "wall", "corner"


class T2Blocked(Exception):
    """A T2 that would leave the mesh invalid (the message says why)."""


def area_threshold(l_min: float) -> float:
    """The area below which a three-sided bubble is removed: the equilateral triangle of side
    l_min, (sqrt 3 / 4) l_min^2, the scale at which its films could no longer T1."""
    return SQRT3_4 * float(l_min) ** 2


def _film_vector(foam: Foam, f: int) -> np.ndarray:
    s0, s1 = int(foam.film_start[f]), int(foam.film_start[f + 1])
    d = foam.pos[foam.seg_b[s0:s1]] - foam.pos[foam.seg_a[s0:s1]]
    if foam.periods is not None:
        d = d + foam.seg_wrap[s0:s1] @ foam.periods
    return d.sum(axis=0)


def _loop(foam: Foam, b: int):
    """The bubble's films, signs and its vertices in loop order (vk starts fk)."""
    k0, k1 = int(foam.bubble_start[b]), int(foam.bubble_start[b + 1])
    films = [int(f) for f in foam.bubble_film[k0:k1]]
    signs = [int(s) for s in foam.bubble_sign[k0:k1]]
    first, last = foam.film_vertices()
    verts = [int(first[f]) if s > 0 else int(last[f]) for f, s in zip(films, signs, strict=True)]
    return films, signs, verts


def t2_reason(foam: Foam, b: int) -> str | None:
    """Why bubble ``b`` cannot T2, or None if it can."""
    sides = int(foam.bubble_start[b + 1] - foam.bubble_start[b])
    if sides == 2:
        return _lens_plan(foam, b)[0]
    if sides != 3:
        return f"it has {sides} sides, and a T2 removes a bubble of two or three sides"
    return _triangle_plan(foam, b)[0]


def _wall_of(foam: Foam, f: int) -> int:
    """The constraint wall piece f lies on, -1 for an ordinary film."""
    return -1 if foam.constraints is None else int(foam.constraints.film_con[f])


def _interior_fixed(foam: Foam, films: list[int]) -> bool:
    """Whether a point inside one of ``films`` (not an end) is fixed."""
    for f in films:
        s0, s1 = int(foam.film_start[f]), int(foam.film_start[f + 1])
        if foam.fixed[foam.seg_b[s0 : s1 - 1]].any():
            return True
    return False


def _triangle_plan(foam: Foam, b: int):
    """(reason, plan) for the T2 of the three-sided bubble ``b``: reason None if it can go,
    and then plan = (films, signs, verts, outer, kind) with the loop turned so that the point
    kept is verts[0]; kind FREE (the joint at the centroid), FIXED (verts[0] is fixed: the
    joint stays there), WALL (f0 is a wall piece: the joint at the middle of its ends, on
    its wall) or CORNER (f0 and f2 are wall pieces meeting at the corner verts[0], f1 a film
    from wall to wall: the corner is kept, the wall pieces beyond f1's ends reach it)."""
    films, signs, verts = _loop(foam, b)
    if len(set(films)) != 3 or len(set(verts)) != 3:
        return "it touches itself", None
    walls = [_wall_of(foam, f) for f in films]
    if sum(w >= 0 for w in walls) == 2:
        return _corner_plan(foam, b, films, signs, verts, walls)
    if sum(w >= 0 for w in walls) > 2:
        return "all its sides are wall pieces", None
    if _interior_fixed(foam, films):
        return "a point inside one of its films is fixed", None
    kind = FREE
    if foam.constraints is not None:
        vcon = foam.constraints.vertex_con
        if max(walls) >= 0:
            j = walls.index(max(walls))
            films, signs, verts = (
                films[j:] + films[:j],
                signs[j:] + signs[:j],
                verts[j:] + verts[:j],
            )
            c = walls[j]
            if any(int(vcon[v, 0]) != c or int(vcon[v, 1]) >= 0 for v in verts[:2]):
                return "its wall piece does not end at two film ends on its wall", None
            if int(vcon[verts[2], 0]) >= 0:
                return "its vertex off the wall is on a wall", None
            kind = WALL
        elif (vcon[verts, 0] >= 0).any():
            return "a vertex of its films is on a wall", None
    fixed = [k for k, v in enumerate(verts) if foam.fixed[v]]
    if kind == WALL and fixed:
        return "a vertex of its films is fixed and it lies on a wall", None
    if len(fixed) > 1:
        return "two of its vertices are fixed", None
    if fixed:
        j = fixed[0]
        films, signs, verts = films[j:] + films[:j], signs[j:] + signs[:j], verts[j:] + verts[:j]
        kind = FIXED
    outer = _outer_films(foam, films, verts)
    if outer is None or len(set(outer)) != 3:
        return "an outer film joins two of its vertices (it would become a loop)", None
    if kind == WALL and any(_wall_of(foam, g) != _wall_of(foam, films[0]) for g in outer[:2]):
        return "the wall pieces beyond its ends are not on its wall", None
    sides_all = np.diff(foam.bubble_start)
    for f in films:
        n = _across(foam, f, b)
        if n >= 0 and sides_all[n] - sum(1 for g in films if _across(foam, g, b) == n) < 2:
            return f"its neighbour bubble {n + 1} would be left with fewer than two sides", None
    reason = _wraps(foam, films, signs)
    if reason is not None:
        return reason, None
    return None, (films, signs, verts, outer, kind)


def _corner_plan(foam: Foam, b: int, films, signs, verts, walls):
    """``_triangle_plan`` for a bubble of two wall pieces and one film: in a corner (the wall
    pieces on two walls meeting at the corner, the film from one wall to the other)."""
    j = walls.index(-1)
    k = (j + 2) % 3  # the corner: the vertex that does not end the film
    films, signs, verts = films[k:] + films[:k], signs[k:] + signs[:k], verts[k:] + verts[:k]
    walls = walls[k:] + walls[:k]
    vcon = foam.constraints.vertex_con
    corner = verts[0]
    if walls[0] == walls[2] or set(int(c) for c in vcon[corner]) != {walls[0], walls[2]}:
        return "its two wall pieces do not meet at a corner", None
    if [int(c) for c in vcon[verts[1]]] != [walls[0], -1] or [int(c) for c in vcon[verts[2]]] != [
        walls[2],
        -1,
    ]:
        return "its film does not end on the two walls", None
    if foam.fixed[verts[1]] or foam.fixed[verts[2]] or _interior_fixed(foam, films):
        return "a point of its film is fixed", None
    first, last = foam.film_vertices()
    if int(np.sum(first == corner) + np.sum(last == corner)) != 2:
        return "a film ends at its corner", None
    rest = _outer_films(foam, films, verts[1:])
    if rest is None or rest[0] == rest[1]:
        return "the wall pieces beyond its film's ends are not one each", None
    if [_wall_of(foam, g) for g in rest] != [walls[0], walls[2]]:
        return "the wall pieces beyond its film's ends are not on their walls", None
    n = _across(foam, films[1], b)
    if n < 0:
        return "its film has no bubble beyond it", None
    if _films_of(foam, n) < 2:
        return f"its neighbour bubble {n + 1} would be left with no film", None
    reason = _wraps(foam, films, signs)
    if reason is not None:
        return reason, None
    return None, (films, signs, verts, [-1, *rest], CORNER)


def _films_of(foam: Foam, n: int) -> int:
    """How many of bubble n's loop are films (not wall pieces): a wall T2 that takes one of
    them must leave it at least one."""
    loop = foam.bubble_film[foam.bubble_start[n] : foam.bubble_start[n + 1]]
    return sum(1 for g in loop if _wall_of(foam, int(g)) < 0)


def _to_loop_films(foam: Foam, n: int, pieces: list[int], mass: float) -> None:
    """Give ``mass`` (the surfactant of a film that went where no film is left at the joint:
    a corner bubble's, a wall lens's) in halves to the films of bubble ``n``'s loop next to
    its wall pieces ``pieces`` (which are consecutive in it), each at its segment nearest
    them; the same film both ways takes both halves."""
    k0, k1 = int(foam.bubble_start[n]), int(foam.bubble_start[n + 1])
    loop = [int(f) for f in foam.bubble_film[k0:k1]]
    sign = [int(x) for x in foam.bubble_sign[k0:k1]]
    m = len(loop)
    at = [i for i in range(m) if loop[i] in pieces]
    # the block of pieces: its first entry is the one whose predecessor is not a piece
    start = next(i for i in at if loop[(i - 1) % m] not in pieces)
    end = next(i for i in at if loop[(i + 1) % m] not in pieces)
    for step, i, into in ((-1, start, True), (1, end, False)):
        while _wall_of(foam, loop[i]) >= 0:
            i = (i + step) % m
        f = loop[i]
        # the segment at the end nearer the pieces: entering them (into) is the end the
        # loop runs to, leaving them the end it runs from
        at_end = into == (sign[i] > 0)
        seg = int(foam.film_start[f + 1]) - 1 if at_end else int(foam.film_start[f])
        foam.seg_mass[seg] += 0.5 * mass


def _wraps(foam: Foam, films: list[int], signs: list[int]) -> str | None:
    """Why not: the bubble's loop does not close in the plane (it wraps the torus), or None."""
    if foam.periods is not None:
        u = np.zeros(2)
        scale = 0.0
        for f, s in zip(films, signs, strict=True):
            v = s * _film_vector(foam, f)
            u = u + v
            scale += float(np.hypot(*v))
        if float(np.hypot(*u)) > 1e-6 * max(scale, 1e-300):
            return "its loop wraps the torus"
    return None


def _across(foam: Foam, f: int, b: int) -> int:
    """The bubble on the other side of film f from b (-1: none)."""
    left, right = int(foam.film_left[f]), int(foam.film_right[f])
    return right if left == b else left


def _outer_films(foam: Foam, films: list[int], verts: list[int]) -> list[int] | None:
    """gk: the film that ends at vk and is not one of the bubble's."""
    first, last = foam.film_vertices()
    out = []
    own = set(films)
    for v in verts:
        at = [int(g) for g in np.flatnonzero((first == v) | (last == v)) if int(g) not in own]
        if len(at) != 1:
            return None
        out.append(at[0])
    return out


# a three-sided bubble up to this many times the T2 threshold is removed early, where the
# step the T2 watch or the gas drain limit would otherwise cut for it would take it half-way
# below the threshold or drain a fifth of its gas (froth.kernel.events.t2_early; Python
# removes the bubbles it picks, froth.kernel.run.Run._vanish)
T2_EARLY = 3.0


def t2_candidates(foam: Foam, area_max: float) -> list[int]:
    """Bubbles of three sides whose area is below ``area_max`` and lenses (two sides) below
    LENS_RATIO ``area_max``, smallest first."""
    if foam.n_bubbles == 0:
        return []
    sides = np.diff(foam.bubble_start)
    small = np.flatnonzero((sides == 3) | (sides == 2))
    if len(small) == 0:
        return []
    areas = bubble_areas(foam)
    limit = np.where(sides[small] == 2, LENS_RATIO * area_max, area_max)
    small = small[areas[small] < limit]
    return [int(b) for b in small[np.argsort(areas[small], kind="stable")]]


# a three-sided bubble below the lens threshold whose area is below this fraction of its
# target area (its gas's area at the reference pressure: under the gas law, a pressure above
# 1 / SQUEEZED times the reference) is removed too (``squeezed``)
SQUEEZED = 0.5


def squeezed(foam: Foam, l_min: float) -> list[int]:
    """Three-sided bubbles at or above the T2 threshold but below ``lens_threshold(l_min)``
    whose area is below SQUEEZED times their target area, smallest first: the T1 that made
    them three-sided took most of their area (a T1's new film, 1.2 l_min, is as long as such
    a bubble's films), leaving them at two to three times the reference pressure, and the
    films' response to that (and the T1s that follow at their vertices) could turn them
    inside out within a step (docs/coarsening.md, "Squeezed triangles"). Their gas is all
    but gone at their size (von Neumann: within about 2e-3 of time at the default l_min and
    K 0.1); the T2 conserves it as every T2 does."""
    if foam.n_bubbles == 0:
        return []
    sides = np.diff(foam.bubble_start)
    areas = bubble_areas(foam)
    pick = (
        (sides == 3)
        & (areas >= area_threshold(l_min))
        & (areas < lens_threshold(l_min))
        & (areas < SQUEEZED * foam.target_area)
    )
    small = np.flatnonzero(pick)
    return [int(b) for b in small[np.argsort(areas[small], kind="stable")]]


def collapsed(foam: Foam, l_min: float) -> list[int]:
    """Three-sided bubbles holding gas, below ``lens_threshold(l_min)``, with a film shorter
    than l_min, smallest first. That film's T1 is refused (it would leave the bubble a
    lens: two sides) and the film shrinks on to nothing while the bubble's area stays put,
    its other two films closing on each other (docs/coarsening.md, "A triangle whose film
    shrinks away": `voronoi 200 seed 2 area 0.01 channel 1`, `set diffusion 0.1`, stopped at
    t = 0.0786 on a film of 3.4e-11 and a bubble of 4.5e-5 at its target). The T1 would
    make it a lens below the lens threshold, which the lens's T2 removes at once, and a T1
    then that lens T2 leaves the same foam as the triangle's T2 (its three neighbours one
    side fewer each, meeting at one vertex): Surface Evolver's autopop does the same in two
    steps (it deletes the short edge, pops the vertex, and deletes the lens's edges as they
    shrink). So it goes now by the triangle's T2, which conserves gas, surfactant and box
    area as every T2 does."""
    if foam.n_bubbles == 0:
        return []
    sides = np.diff(foam.bubble_start)
    areas = bubble_areas(foam)
    pick = (sides == 3) & (foam.target_area > 0.0) & (areas < lens_threshold(l_min))
    small = np.flatnonzero(pick)
    if len(small) == 0:
        return []
    s0 = foam.film_start[:-1]
    d = foam.pos[foam.seg_b] - foam.pos[foam.seg_a]
    if foam.periods is not None:
        d = d + foam.seg_wrap @ foam.periods
    length = np.add.reduceat(np.hypot(d[:, 0], d[:, 1]), s0)
    out = []
    for b in small:
        films = foam.bubble_film[foam.bubble_start[b] : foam.bubble_start[b + 1]]
        if float(np.min(length[films])) < l_min:
            out.append(int(b))
    return sorted(out, key=lambda b: areas[b])


def t2(foam: Foam, b: int) -> T2Event:
    """Remove the bubble ``b`` of three sides, or the lens ``b`` of two, in place (the module
    docstring); raises T2Blocked if the T2 is impossible."""
    reason = t2_reason(foam, b)
    if reason is not None:
        raise T2Blocked(f"bubble {b + 1} cannot vanish: {reason}")
    if int(foam.bubble_start[b + 1] - foam.bubble_start[b]) == 2:
        return _lens_t2(foam, b)
    area = float(bubble_areas(foam)[b])
    films, signs, verts, outer, kind = _triangle_plan(foam, b)[1]
    neighbours = tuple(_across(foam, f, b) for f in films)

    # the loop unwrapped from v0, and c in v0's frame
    u = [foam.pos[verts[0]].copy()]
    for f, s in zip(films[:2], signs[:2], strict=True):
        u.append(u[-1] + s * _film_vector(foam, f))
    if kind == FREE:
        c = (u[0] + u[1] + u[2]) / 3.0
    elif kind in (FIXED, CORNER):
        c = u[0]
    else:  # WALL: the middle of its wall piece's ends, on the wall
        c = _on_wall(foam, _wall_of(foam, films[0]), 0.5 * (u[0] + u[1]))
    shifts = [np.zeros(2, dtype=np.int64)]
    if foam.periods is not None:
        for k in (1, 2):
            n = np.linalg.solve(foam.periods.T, u[k] - foam.pos[verts[k]])
            shifts.append(np.rint(n).astype(np.int64))
    else:
        shifts += [np.zeros(2, dtype=np.int64)] * 2

    seg_a, seg_b = foam.seg_a.copy(), foam.seg_b.copy()
    seg_wrap, seg_mass = foam.seg_wrap.copy(), foam.seg_mass.copy()
    # the surfactant of its films (a wall piece's mass is its length and does not count) in
    # equal parts to the films at the joint (a wall triangle: all to the one film)
    mass = sum(float(np.sum(seg_mass[foam.film_start[f] : foam.film_start[f + 1]]))
               for f in films if _wall_of(foam, f) < 0)  # fmt: skip
    takers = [k for k, g in enumerate(outer) if g >= 0 and _wall_of(foam, g) < 0]
    v0 = verts[0]
    joint = []
    for k, (g, v) in enumerate(zip(outer, verts, strict=True)):
        if g < 0:  # (a corner: no film beyond it)
            continue
        s0, s1 = int(foam.film_start[g]), int(foam.film_start[g + 1])
        if seg_a[s0] == v:
            s = s0
            seg_a[s] = v0
            seg_wrap[s] = seg_wrap[s] + shifts[k]
        else:
            s = s1 - 1
            seg_b[s] = v0
            seg_wrap[s] = seg_wrap[s] - shifts[k]
        if k in takers:
            seg_mass[s] += mass / float(len(takers))
        joint.append((k, s))
    pos = foam.pos.copy()
    pos[v0] = c

    # what goes: the loop films' segments, their points but v0, the bubble
    keep_seg, keep_pt, keep_film, keep_bub = _kept(foam, films, v0, b)
    new_pt = np.cumsum(keep_pt) - 1
    new_film = np.cumsum(keep_film) - 1
    new_bub = np.cumsum(keep_bub) - 1

    target = foam.target_area.copy()
    across = [n for n in neighbours if n >= 0]
    for n in across:
        target[n] += target[b] / float(len(across))

    # the bubbles' loops without the removed films (b's loop is all removed films), in their
    # order: arrays, not a loop over the bubbles (a T2 of 10,000 bubbles took 0.1 s so)
    owner = np.repeat(np.arange(foam.n_bubbles), np.diff(foam.bubble_start))
    kept = keep_film[foam.bubble_film] & (owner != b)
    loop_f = new_film[foam.bubble_film[kept]]
    loop_s = foam.bubble_sign[kept]
    counts = np.bincount(new_bub[owner[kept]], minlength=foam.n_bubbles - 1)
    starts = np.concatenate([[0], np.cumsum(counts)])

    lengths = np.diff(foam.film_start)[keep_film]
    remap = np.where(keep_bub, new_bub, -1)
    left, right = foam.film_left[keep_film], foam.film_right[keep_film]

    foam.pos = pos[keep_pt]
    foam.fixed = foam.fixed[keep_pt]
    foam.is_vertex = foam.is_vertex[keep_pt]
    foam.seg_a = new_pt[seg_a[keep_seg]].astype(foam.seg_a.dtype)
    foam.seg_b = new_pt[seg_b[keep_seg]].astype(foam.seg_b.dtype)
    foam.seg_wrap = seg_wrap[keep_seg]
    foam.seg_mass = seg_mass[keep_seg]
    foam.film_start = np.concatenate([[0], np.cumsum(lengths)]).astype(foam.film_start.dtype)
    foam.bubble_start = np.asarray(starts, dtype=foam.bubble_start.dtype)
    _keep_films_and_bubbles(foam, (keep_pt, keep_film, keep_bub), remap, (left, right),
                            (loop_f, loop_s), target)  # fmt: skip
    if kind in (WALL, CORNER):  # the wall pieces at the joint: their mass is their length
        new_seg = np.cumsum(keep_seg) - 1
        _wall_masses(foam, [int(new_seg[s]) for k, s in joint if k not in takers])
    if kind == CORNER:  # its film's surfactant to the films next to the corner's wall pieces
        pieces = [int(new_film[g]) for g in outer if g >= 0]
        _to_loop_films(foam, int(remap[across[0]]), pieces, mass)
    return T2Event(foam.time, foam.strain, int(b), area, neighbours)


def _on_wall(foam: Foam, c: int, x: np.ndarray) -> np.ndarray:
    """The point x put on the curve of constraint c (at the foam's time) by Newton's method."""
    cons = foam.constraints
    code, val = cons.program(foam.time)
    return np.array(snap_point(code, val, cons.par, int(c), -1, float(x[0]), float(x[1])))


def _wall_masses(foam: Foam, segs) -> None:
    """A wall piece's segments carry their length as mass (Gamma = 1: it does not count);
    set again for ``segs`` after their ends moved."""
    segs = np.asarray(segs, dtype=np.int64)
    if len(segs):
        foam.seg_mass[segs] = np.hypot(*foam.seg_vectors(segs).T)


def lens_threshold(l_min: float) -> float:
    """The area below which a two-sided bubble (a lens) is removed: LENS_RATIO times
    ``area_threshold`` (1.75 l_min^2, 7.7e-4 at the default 0.021)."""
    return LENS_RATIO * area_threshold(l_min)


def _lens_plan(foam: Foam, b: int):
    """(reason, plan) for the T2 of the lens ``b``: reason None if it can go, and then plan =
    (films, signs, verts, outer, flips, neighbours): its films e0, e1 and vertices p, q (e0
    leaves p in its loop), the outer films g_p, g_q, whether each must be reversed for the
    joined film to run g_p into p and on out of q along g_q, and the bubbles across e0, e1."""
    films, signs, verts = _loop(foam, b)
    if len(set(films)) != 2 or len(set(verts)) != 2:
        return "it touches itself", None
    walls = [_wall_of(foam, f) for f in films]
    wall = max(walls)
    if min(walls) >= 0:
        return "both its sides are wall pieces", None
    if wall >= 0:  # a wall lens: one film and the wall piece under it
        vcon = foam.constraints.vertex_con
        if any([int(c) for c in vcon[v]] != [wall, -1] for v in verts):
            return "its film does not end at two film ends on its wall", None
        if foam.fixed[verts].any() or _interior_fixed(foam, films):
            return "a point of its films is fixed", None
    else:
        held = held_points(foam)
        for f in films:
            s0, s1 = int(foam.film_start[f]), int(foam.film_start[f + 1])
            pts = np.concatenate([foam.seg_a[s0:s1], foam.seg_b[s1 - 1 : s1]])
            if held[pts].any():
                return "a point of its films is fixed or on a wall", None
    outer = _outer_films(foam, films, verts)
    first, last = foam.film_vertices()
    if outer is None or outer[0] == outer[1] or any(first[g] == last[g] for g in outer):
        return "its two outer films are one film (it would become a loop)", None
    gp, gq = outer
    p, q = verts
    flips = (bool(first[gp] == p), bool(last[gq] == q))  # g_p must end at p, g_q leave q
    neighbours = tuple(_across(foam, f, b) for f in films)
    if neighbours[0] == neighbours[1]:
        return f"bubble {neighbours[0] + 1} lies on both of its sides", None
    sides_all = np.diff(foam.bubble_start)
    for n in neighbours:
        if n >= 0 and sides_all[n] - 2 < 2:
            return f"its neighbour bubble {n + 1} would be left with fewer than two sides", None

    def sides_of(g, flip):
        lr = (int(foam.film_left[g]), int(foam.film_right[g]))
        return lr[::-1] if flip else lr

    if sides_of(gp, flips[0]) != sides_of(gq, flips[1]):
        return "its outer films do not continue one another", None
    if foam.film_tension[gp] != foam.film_tension[gq]:
        return "its two outer films have different tensions", None
    if _wall_of(foam, gp) != _wall_of(foam, gq) or (wall >= 0 and _wall_of(foam, gp) != wall):
        return "its two outer films lie on different walls", None
    if wall >= 0:
        n = max(neighbours)
        if _films_of(foam, n) < 2:
            return f"its neighbour bubble {n + 1} would be left with no film", None
    reason = _wraps(foam, films, signs)
    if reason is not None:
        return reason, None
    return None, (films, signs, verts, outer, flips, neighbours, wall)


def _lens_t2(foam: Foam, b: int) -> T2Event:
    """Remove the lens ``b`` (two films e0, e1 between its vertices p, q) in place: p moves
    to the midpoint of p and q and becomes an interior point of one film, g_p then g_q (the
    outer films at p and q, joined); q, e0, e1 and their points go. Each bubble across the
    lens loses two sides; V - E + F is unchanged (-2 + 3 - 1). The lens's surfactant goes in
    halves to the two segments at the joint, its target area in halves to its neighbours."""
    area = float(bubble_areas(foam)[b])
    _, (films, signs, verts, outer, flips, neighbours, wall) = _lens_plan(foam, b)
    p, q = verts
    gp, gq = outer
    u_p = foam.pos[p].copy()
    u_q = u_p + signs[0] * _film_vector(foam, films[0])
    mid = 0.5 * (u_p + u_q)
    if wall >= 0:  # a wall lens: the joint on the wall, inside the joined wall piece
        mid = _on_wall(foam, wall, mid)
    shift_q = np.zeros(2, dtype=np.int64)
    if foam.periods is not None:
        shift_q = np.rint(np.linalg.solve(foam.periods.T, u_q - foam.pos[q])).astype(np.int64)

    seg_a, seg_b = foam.seg_a.copy(), foam.seg_b.copy()
    seg_wrap, seg_mass = foam.seg_wrap.copy(), foam.seg_mass.copy()
    film_of = np.repeat(np.arange(foam.n_films), np.diff(foam.film_start))
    place = np.arange(foam.n_segments) - foam.film_start[film_of]  # a segment's place in its film
    for g, flip in zip(outer, flips, strict=True):  # reversed: its segments' order, ends, wraps
        s0, s1 = int(foam.film_start[g]), int(foam.film_start[g + 1])
        if flip:
            seg_a[s0:s1], seg_b[s0:s1] = foam.seg_b[s0:s1], foam.seg_a[s0:s1]
            seg_wrap[s0:s1] = -foam.seg_wrap[s0:s1]
            place[s0:s1] = (s1 - s0 - 1) - place[s0:s1]
    # g_q's segment leaving q now leaves the joint (p's index, at the midpoint in p's frame)
    s0q, s1q = int(foam.film_start[gq]), int(foam.film_start[gq + 1])
    sq = s1q - 1 if flips[1] else s0q
    seg_a[sq] = p
    seg_wrap[sq] = seg_wrap[sq] + shift_q
    s0p, s1p = int(foam.film_start[gp]), int(foam.film_start[gp + 1])
    sp = s0p if flips[0] else s1p - 1  # g_p's segment into p
    mass = sum(float(np.sum(seg_mass[foam.film_start[f] : foam.film_start[f + 1]]))
               for f in films if _wall_of(foam, f) < 0)  # fmt: skip
    if wall < 0:
        seg_mass[sp] += 0.5 * mass
        seg_mass[sq] += 0.5 * mass
    place[s0q:s1q] += s1p - s0p  # g_q's segments follow g_p's
    pos = foam.pos.copy()
    pos[p] = mid
    is_vertex = foam.is_vertex.copy()
    is_vertex[p] = False

    keep_seg, keep_pt, keep_film, keep_bub = _kept(foam, films, p, b)
    keep_film[gq] = False
    new_pt = np.cumsum(keep_pt) - 1
    new_film = np.cumsum(keep_film) - 1
    new_bub = np.cumsum(keep_bub) - 1

    # the segments in their films' order, the joined film in g_p's place
    slot = film_of.copy()
    slot[film_of == gq] = gp
    order = np.flatnonzero(keep_seg)
    order = order[np.lexsort((place[order], slot[order]))]
    counts = np.bincount(new_film[slot[order]], minlength=int(keep_film.sum()))

    target = foam.target_area.copy()
    across = [n for n in neighbours if n >= 0]
    for n in across:
        target[n] += target[b] / len(across)

    # the loops: e0, e1 and g_q leave them; g_p is the joined film (its sign flipped with it)
    owner = np.repeat(np.arange(foam.n_bubbles), np.diff(foam.bubble_start))
    kept = keep_film[foam.bubble_film] & (owner != b)
    sign = foam.bubble_sign.copy()
    if flips[0]:
        sign[foam.bubble_film == gp] *= -1
    loop_f = new_film[foam.bubble_film[kept]]
    loop_s = sign[kept]
    bcounts = np.bincount(new_bub[owner[kept]], minlength=foam.n_bubbles - 1)

    remap = np.where(keep_bub, new_bub, -1)
    left, right = foam.film_left.copy(), foam.film_right.copy()
    if flips[0]:
        left[gp], right[gp] = foam.film_right[gp], foam.film_left[gp]
    left, right = left[keep_film], right[keep_film]

    foam.pos = pos[keep_pt]
    foam.fixed = foam.fixed[keep_pt]
    foam.is_vertex = is_vertex[keep_pt]
    foam.seg_a = new_pt[seg_a[order]].astype(foam.seg_a.dtype)
    foam.seg_b = new_pt[seg_b[order]].astype(foam.seg_b.dtype)
    foam.seg_wrap = seg_wrap[order]
    foam.seg_mass = seg_mass[order]
    foam.film_start = np.concatenate([[0], np.cumsum(counts)]).astype(foam.film_start.dtype)
    foam.bubble_start = np.concatenate([[0], np.cumsum(bcounts)]).astype(foam.bubble_start.dtype)
    _keep_films_and_bubbles(foam, (keep_pt, keep_film, keep_bub), remap, (left, right),
                            (loop_f, loop_s), target)  # fmt: skip
    if wall >= 0:  # p is inside the joined wall piece now: on its curve through it
        foam.constraints.vertex_con[new_pt[p]] = -1
        new_seg = np.empty(len(seg_a), dtype=np.int64)
        new_seg[order] = np.arange(len(order))
        _wall_masses(foam, [int(new_seg[sp]), int(new_seg[sq])])
        n = max(neighbours)
        _to_loop_films(foam, int(remap[n]), [int(new_film[gp])], mass)
    return T2Event(foam.time, foam.strain, int(b), area, neighbours)


def _kept(foam: Foam, films, vertex: int, b: int):
    """What a T2 keeps of the foam (boolean masks of its segments, points, films and
    bubbles): everything but ``films``' segments and their points (``vertex`` kept: where the
    films join) and the bubble ``b``."""
    keep_seg = np.ones(foam.n_segments, dtype=bool)
    keep_pt = np.ones(foam.n_points, dtype=bool)
    for f in films:
        s0, s1 = int(foam.film_start[f]), int(foam.film_start[f + 1])
        keep_seg[s0:s1] = False
        keep_pt[foam.seg_a[s0:s1]] = False
        keep_pt[foam.seg_b[s0:s1]] = False
    keep_pt[vertex] = True
    keep_film = np.ones(foam.n_films, dtype=bool)
    keep_film[films] = False
    keep_bub = np.ones(foam.n_bubbles, dtype=bool)
    keep_bub[b] = False
    return keep_seg, keep_pt, keep_film, keep_bub


def _keep_films_and_bubbles(foam: Foam, keep, remap, sides, loops, target) -> None:
    """The films' and bubbles' arrays of the foam after a T2 (the triangle's or the lens's):
    ``keep`` the masks (points, films, bubbles) of ``_kept``, ``remap`` the old bubble index
    to the new one, ``sides`` the kept films' (left, right) bubbles before the remap, ``loops``
    the new loops' films and signs, ``target`` the target areas before the bubble went."""
    keep_pt, keep_film, keep_bub = keep
    left, right = sides
    foam.film_tension = foam.film_tension[keep_film]
    foam.film_left = np.where(left >= 0, remap[np.maximum(left, 0)], -1).astype(left.dtype)
    foam.film_right = np.where(right >= 0, remap[np.maximum(right, 0)], -1).astype(right.dtype)
    foam.bubble_film = np.asarray(loops[0], dtype=foam.bubble_film.dtype)
    foam.bubble_sign = np.asarray(loops[1], dtype=foam.bubble_sign.dtype)
    foam.target_area = target[keep_bub]
    if foam.constraints is not None:
        cons = foam.constraints.copy()
        cons.vertex_con = cons.vertex_con[keep_pt]
        cons.film_con = cons.film_con[keep_film]
        foam.constraints = cons
    for key, values in list(foam.attributes.items()):
        if key[0] in ("body", "facet"):
            foam.attributes[key] = values[keep_bub]
