"""T1s next to walls: a bubble that leaves a wall, and one that reaches it (docs/scenes.md).

Both are the T1 of ``topology._t1_swap`` with the outside beyond the wall standing for the
fourth bubble:

- **leave**: a wall piece between two film ends u, v on the same wall (each end a vertex of
  one film and two wall pieces) shorter than l_min. The bubble above it loses the wall: the two
  films that ended at u and v now meet at a vertex off the wall, and a new film from there to
  the wall separates the bubbles on either side, which now share it.
- **reach**: a film between a film end on a wall and a free vertex shorter than l_min. The
  bubble beyond the free vertex reaches the wall: a new wall piece under it, between two new
  film ends.

After the swap the new edge is made what it is (a film of the tension of the films beside it,
or a wall piece of no tension on the wall), the vertices on the outside's side are put on the
wall (and on its curve), and the films' surfactant among the films of the swap is shared at one
concentration (a wall piece carries none that counts: its mass is its length, Gamma = 1).
"""

from __future__ import annotations

import numpy as np

from froth.mesh.constraints import point_con, snap_all
from froth.mesh.foam import Films, Foam

LEAVE, REACH = "leave", "reach"


def _ends(foam: Foam, p: int) -> list[tuple[int, int]]:
    """(film, segment) of every film end at point p."""
    out = []
    fs = foam.film_start
    for f in range(foam.n_films):
        lo, hi = fs[f], fs[f + 1] - 1
        if foam.seg_a[lo] == p:
            out.append((f, lo))
        if foam.seg_b[hi] == p:
            out.append((f, hi))
    return out


def wall_t1_kind(foam: Foam, f: int) -> tuple[str | None, str | None]:
    """(kind, why not): LEAVE or REACH if film f is a wall T1 froth can make, (None, reason)
    if it touches a wall but cannot be swapped, (None, None) if it does not touch a wall."""
    c = foam.constraints
    if c is None:
        return None, None
    lo, hi = foam.film_start[f], foam.film_start[f + 1]
    a, b = int(foam.seg_a[lo]), int(foam.seg_b[hi - 1])
    on_a, on_b = c.vertex_con[a, 0] >= 0, c.vertex_con[b, 0] >= 0
    if not (on_a or on_b):
        return None, None
    if hi - lo != 1:
        return None, "the film has several segments"
    if foam.fixed[a] or foam.fixed[b]:
        return None, "the film ends at a fixed vertex"
    if c.vertex_con[a, 1] >= 0 or c.vertex_con[b, 1] >= 0:
        return None, "the film ends at a corner"
    wall = c.film_con

    def wall_end(p: int, cons: int) -> bool:
        ends = _ends(foam, p)
        walls = [g for g, _ in ends if wall[g] == cons]
        films = [g for g, _ in ends if wall[g] < 0]
        return len(ends) == 3 and len(walls) == 2 and len(films) == 1

    if wall[f] >= 0:  # a wall piece: the bubble above it may leave the wall
        cw = int(wall[f])
        if not (wall_end(a, cw) and wall_end(b, cw)):
            return None, "a film end of the wall piece is not one film and two wall pieces"
        if (
            min(foam.film_left[f], foam.film_right[f]) >= 0
            or max(foam.film_left[f], foam.film_right[f]) < 0
        ):
            return None, "the wall piece does not separate a bubble from the outside"
        inside = int(max(foam.film_left[f], foam.film_right[f]))
        if foam.bubble_start[inside + 1] - foam.bubble_start[inside] <= 3:
            return None, f"bubble {inside + 1} would be left with fewer than three sides"
        return LEAVE, None
    if on_a and on_b:
        return None, "the film joins two walls"
    w, q = (a, b) if on_a else (b, a)
    cw = int(c.vertex_con[w, 0])
    if not wall_end(w, cw):
        return None, "the film's end on the wall is not one film and two wall pieces"
    if len(_ends(foam, q)) != 3:
        return None, "a vertex of the film does not have three films"
    for bub in (foam.film_left[f], foam.film_right[f]):
        if bub < 0:
            return None, "the film does not separate two bubbles"
        if foam.bubble_start[bub + 1] - foam.bubble_start[bub] <= 3:
            return None, f"bubble {bub + 1} would be left with fewer than three sides"
    return REACH, None


def wall_t1(foam: Foam, f: int, l_new: float, swap) -> tuple:
    """Make the wall T1 of film f (``wall_t1_kind`` must have said LEAVE or REACH) with the
    plain T1 ``swap`` (``topology._t1_swap``), then make the new edge and its ends what they
    are next to the wall. Returns swap's (L, R, T, Bo) and the new bubble arrays."""
    c = foam.constraints
    kind, _ = wall_t1_kind(foam, f)
    s_f = int(foam.film_start[f])
    a0, b0 = int(foam.seg_a[s_f]), int(foam.seg_b[s_f])
    cw = int(c.film_con[f]) if kind == LEAVE else int(max(c.vertex_con[a0, 0], c.vertex_con[b0, 0]))
    # the films of the swap (the four end segments and f): their surfactant, before
    near = [g for g, _ in _ends(foam, a0) + _ends(foam, b0) if g != f]
    tension_film = float(max(foam.film_tension[g] for g in near if c.film_con[g] < 0))
    periods = foam.periods if foam.periods is not None else np.zeros((2, 2))
    pos, seg_a, seg_b = foam.pos.copy(), foam.seg_a.copy(), foam.seg_b.copy()
    seg_wrap, seg_mass = foam.seg_wrap.copy(), foam.seg_mass.copy()
    left, right = foam.film_left.copy(), foam.film_right.copy()
    segs = [s_f] + [s for g, s in _ends(foam, a0) + _ends(foam, b0) if g != f]
    film_mass = sum(seg_mass[s] for s in segs if c.film_con[_film_of(foam, s)] < 0)
    out = swap(
        Films(pos, seg_a, seg_b, seg_wrap, seg_mass, foam.film_start, left, right),
        foam.bubble_start, foam.bubble_film, foam.bubble_sign, periods, foam.periods is not None,
        int(f), float(l_new),
    )  # fmt: skip
    L, R, T, Bo = out[:4]
    vcon = c.vertex_con
    if kind == LEAVE:
        # f is now a film between the bubbles beside the old wall piece; its end on the
        # outside's side (the vertex of the side the outside is on) goes on the wall
        c.film_con[f] = -1
        foam.film_tension[f] = tension_film
        outside_end = a0 if L < 0 else b0  # (A on L's side, B on R's)
        inner_end = b0 if outside_end == a0 else a0
        vcon[outside_end] = [cw, -1]
        vcon[inner_end] = [-1, -1]
    else:
        # f is now a wall piece under the bubble that reached the wall; both ends on the wall
        c.film_con[f] = cw
        foam.film_tension[f] = 0.0
        vcon[a0] = [cw, -1]
        vcon[b0] = [cw, -1]
    foam.pos, foam.seg_a, foam.seg_b, foam.seg_wrap = pos, seg_a, seg_b, seg_wrap
    foam.film_left, foam.film_right = left, right
    point = point_con(vcon, c.film_con, foam.is_vertex, seg_a, seg_b, foam.film_start)
    code, val = c.program()
    snap_all(point, code, val, c.par, foam.pos)
    if kind == LEAVE:  # the new film l_new long from the wall (at l_new / 2 it would T1 back)
        d = foam.pos[inner_end] - foam.pos[outside_end]
        foam.pos[inner_end] = foam.pos[outside_end] + l_new * d / np.hypot(*d)
    # surfactant: the films' among the films of the swap at one concentration; a wall piece's
    # mass is its length
    d = foam.seg_vectors()
    ln = np.hypot(d[:, 0], d[:, 1])
    film_segs = [s for s in segs if c.film_con[_film_of(foam, s)] < 0]
    l_films = sum(ln[s] for s in film_segs)
    for s in segs:
        seg_mass[s] = ln[s] if c.film_con[_film_of(foam, s)] >= 0 else film_mass * ln[s] / l_films
    foam.seg_mass = seg_mass
    return out


def _film_of(foam: Foam, s: int) -> int:
    return int(np.searchsorted(foam.film_start, s, side="right") - 1)
