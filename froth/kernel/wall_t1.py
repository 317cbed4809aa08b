"""T1s next to walls: a bubble that leaves a wall, one that reaches it, and a film end that
passes a corner (docs/scenes.md).

The first two are the T1 of ``topology._t1_swap`` with the outside beyond the wall standing for the
fourth bubble:

- **leave**: a wall piece between two film ends u, v on the same wall (each end a vertex of
  one film and two wall pieces) shorter than l_min. The bubble above it loses the wall: the two
  films that ended at u and v now meet at a vertex off the wall, and a new film from there to
  the wall separates the bubbles on either side, which now share it.
- **reach**: a film between a film end on a wall and a free vertex shorter than l_min. The
  bubble beyond the free vertex reaches the wall: a new wall piece under it, between two new
  film ends.
- **corner**: a wall piece from a corner to a film end shorter than l_min. The film end
  passes the corner onto its other wall, and the bubble beyond the end fills the corner
  (``corner_t1``: no plain swap, the films keep their identities).
- **from corner**: a film that ends at a corner itself (the corner carries a wall piece on
  each wall and films) shorter than l_min. Its end leaves the corner onto the wall it leans
  towards, and the bubble on its other side fills the corner (``from_corner_t1``: a new
  film end and a new wall piece, the films keep their identities).
- **corner leave**: a wall piece from a corner that also carries a film, to a film end on
  the same wall, shorter than l_min: the leave above, with the corner as the new film's end
  on the outside's side; that end then leaves the corner at once (``from_corner_t1``). At a
  corner with two films the two steps are one (``two_film_leave_t1``).

A film from a corner to a point on a wall or to another corner has none (``_to_wall_reason``);
``kept_short`` names the films a run keeps shorter than l_min next to walls, for relax's note.

After the swap the new edge is made what it is (a film of the tension of the films beside it,
or a wall piece on the wall with the tension of the pieces beside it, 0 on a wall of
tension-0 pieces), the vertices on the outside's side are put on the
wall (and on its curve), and the films' surfactant among the films of the swap is shared at one
concentration (a wall piece carries none that counts: its mass is its length, Gamma = 1).
"""

from __future__ import annotations

import numpy as np

from froth.mesh.constraints import point_con, snap_all
from froth.mesh.foam import Films, Foam

LEAVE, REACH, CORNER, FROM_CORNER = "leave", "reach", "corner", "from corner"
CORNER_LEAVE = "corner leave"


def _ends(foam: Foam, p: int) -> list[tuple[int, int]]:
    """(film, segment) of every film end at point p."""
    first, last = foam.film_vertices()
    fs = foam.film_start
    out = []
    for f in np.flatnonzero((first == p) | (last == p)):  # (in film order, start before end)
        if first[f] == p:
            out.append((int(f), int(fs[f])))
        if last[f] == p:
            out.append((int(f), int(fs[f + 1] - 1)))
    return out


def wall_t1_kind(foam: Foam, f: int) -> tuple[str | None, str | None]:
    """(kind, why not): LEAVE, REACH, CORNER, FROM_CORNER or CORNER_LEAVE if film f is a wall
    T1 froth can make (``wall_t1``), (None, reason) if it touches a wall but cannot be swapped, (None,
    None) if it does not touch a wall. A film that ends at a fixed vertex (a user pinned it,
    a corner too) never T1s."""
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
    if c.film_con[f] >= 0 and (c.vertex_con[a, 1] >= 0) != (c.vertex_con[b, 1] >= 0):
        return _corner_kind(foam, f)
    if foam.fixed[a] or foam.fixed[b]:
        return None, "the film ends at a fixed vertex"  # (a user pinned it: never a T1)
    if c.vertex_con[a, 1] >= 0 or c.vertex_con[b, 1] >= 0:
        return _from_corner_kind(foam, f)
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


def _corner(foam: Foam, f: int):
    """The parts of a corner T1 of wall piece f (one segment from a corner to a film end):
    (corner, end, the corner's other wall piece Q, the end's other wall piece P2, the film F
    at the end, the bubble b1 in the corner, the bubble b2 beyond the end), or a reason."""
    c = foam.constraints
    s_f = int(foam.film_start[f])
    a, b = int(foam.seg_a[s_f]), int(foam.seg_b[s_f])
    corner, end = (a, b) if c.vertex_con[a, 1] >= 0 else (b, a)
    cw = int(c.film_con[f])
    at_corner = [g for g, _ in _ends(foam, corner) if g != f]
    at_end = [g for g, _ in _ends(foam, end) if g != f]
    if len(at_corner) != 1 or c.film_con[at_corner[0]] < 0 or c.film_con[at_corner[0]] == cw:
        return "the corner is not two wall pieces, one on each wall"
    pieces = [g for g in at_end if c.film_con[g] == cw]
    films = [g for g in at_end if c.film_con[g] < 0]
    if len(at_end) != 2 or len(pieces) != 1 or len(films) != 1:
        return "the wall piece's other end is not one film and two wall pieces"
    if foam.fixed[end]:
        return "the film ends at a fixed vertex"
    if foam.periods is not None:
        return "a corner on a torus (a channel has none)"
    Q, P2, F = at_corner[0], pieces[0], films[0]
    b1 = int(max(foam.film_left[f], foam.film_right[f]))
    b2 = int(max(foam.film_left[P2], foam.film_right[P2]))
    if min(foam.film_left[f], foam.film_right[f]) >= 0 or b1 < 0:
        return "the wall piece does not separate a bubble from the outside"
    if int(max(foam.film_left[Q], foam.film_right[Q])) != b1 or b2 < 0 or b2 == b1:
        return "the corner's wall pieces do not bound one bubble"
    sides = foam.bubble_start[b1 + 1] - foam.bubble_start[b1]
    if sides <= 2:
        return f"bubble {b1 + 1} would be left with fewer than two sides"
    if sides == 3 and foam.film_start[F + 1] - foam.film_start[F] == 1:
        # b1 is Q, f and F, a triangle in the corner: F's end would go onto Q's wall beside
        # Q, and b1 be left a lens between the one straight segment F and that wall, its
        # area the wall's beyond a chord (0 on a line), which no pressure can change
        # (corner_triangle.froth: under `pressure exact` its target then blew the foam up)
        return f"bubble {b1 + 1} would be left a lens of one straight film on a wall"
    return corner, end, Q, P2, F, b1, b2


def _corner_kind(foam: Foam, f: int) -> tuple[str | None, str | None]:
    parts = _corner(foam, f)
    if isinstance(parts, str):
        why = _corner_leave(foam, f)
        return (CORNER_LEAVE, None) if why is None else (None, parts if why == "" else why)
    return CORNER, None


def _corner_leave(foam: Foam, f: int) -> str | None:
    """Why wall piece f (one segment from a corner that also carries a film to a film end on
    the same wall) cannot be swapped as a bubble leaving the wall beside the corner, None if
    it can, "" if the corner does not carry one film and a piece on each wall."""
    c = foam.constraints
    s_f = int(foam.film_start[f])
    a, b = int(foam.seg_a[s_f]), int(foam.seg_b[s_f])
    corner, end = (a, b) if c.vertex_con[a, 1] >= 0 else (b, a)
    cw = int(c.film_con[f])
    at_corner = [g for g, _ in _ends(foam, corner) if g != f]
    pieces = [g for g in at_corner if c.film_con[g] >= 0 and c.film_con[g] != cw]
    films = [g for g in at_corner if c.film_con[g] < 0]
    if len(pieces) != 1 or len(films) not in (1, 2) or len(at_corner) != 1 + len(films):
        return ""
    if len(films) == 2:  # the film next to f around the corner: the one on f's bubble
        films = [g for g in films if _inside(foam, f) in (foam.film_left[g], foam.film_right[g])]
        if len(films) != 1:
            return "the wall piece's bubble does not border one film at the corner"
    at_end = [g for g, _ in _ends(foam, end) if g != f]
    if len(at_end) != 2 or sorted(int(c.film_con[g]) < 0 for g in at_end) != [False, True]:
        return "the wall piece's other end is not one film and two wall pieces"
    (p2,) = [g for g in at_end if c.film_con[g] >= 0]
    if c.film_con[p2] != cw:
        return "the wall piece's other end is not one film and two wall pieces"
    if foam.fixed[corner] or foam.fixed[end]:
        return "the film ends at a fixed vertex"
    if foam.periods is not None:
        return "a corner on a torus (a channel has none)"
    if min(foam.film_left[f], foam.film_right[f]) >= 0 or _inside(foam, f) < 0:
        return "the wall piece does not separate a bubble from the outside"
    inside, film = _inside(foam, f), films[0]
    beside = (
        int(foam.film_left[film] if foam.film_right[film] == inside else foam.film_right[film]),
        _inside(foam, p2),
    )
    if inside not in (foam.film_left[film], foam.film_right[film]) or min(beside) < 0:
        return "the wall piece does not separate a bubble from the outside"
    if beside[0] == beside[1] or inside in beside:
        return "the four bubbles around the film are not distinct"
    if foam.bubble_start[inside + 1] - foam.bubble_start[inside] <= 3:
        return f"bubble {inside + 1} would be left with fewer than three sides"
    return None


def corner_t1(foam: Foam, f: int, l_new: float, collapse) -> tuple:
    """The T1 at a corner: wall piece f, from a corner C to a film end u on wall A, has become
    shorter than l_min, so the bubble b1 in the corner is losing wall A. The film end passes
    the corner: u goes onto the corner's other wall B, l_new from C along it (where C's other
    wall piece Q runs), and b2, the bubble beyond u on A, now fills the corner. The films
    keep their identities: f becomes the piece C-u on B under b2, u's other piece on A (P2)
    now starts at C, and Q (on B, under b1) now starts at u; b1's loop loses f and b2's gains
    it, between P2 and the film F at u. The T1 of ``wall_t1`` with the outside, on both walls,
    standing for the fourth bubble: b1 loses its contact with the outside along A, b2 gains
    it along B. Returns (b1, -1, b2, -1) and the new bubble arrays."""
    c = foam.constraints
    Q = _corner(foam, f)[2]
    if foam.film_start[Q + 1] - foam.film_start[Q] > 1:
        # Q one chord from the corner (exact for a line and a circle, whose arcs' areas are;
        # the remesh splits it again), so that u has the room of l_new on it
        lo, hi = int(foam.film_start[Q]), int(foam.film_start[Q + 1])
        interior = foam.seg_b[lo : hi - 1].copy()
        collapse(foam, Q)
        c.vertex_con = np.delete(c.vertex_con, interior, axis=0)
    corner, end, Q, P2, F, b1, b2 = _corner(foam, f)
    fs = foam.film_start
    cb = int(c.film_con[Q])
    # u onto B, l_new from the corner along Q's first segment (at most half of it)
    sq = int(fs[Q]) if foam.seg_a[fs[Q]] == corner else int(fs[Q + 1] - 1)
    far = int(foam.seg_b[sq]) if foam.seg_a[sq] == corner else int(foam.seg_a[sq])
    d = foam.pos[far] - foam.pos[corner]
    ln = float(np.hypot(*d))
    pos = foam.pos.copy()
    pos[end] = foam.pos[corner] + min(l_new, 0.5 * ln) * d / ln
    seg_a, seg_b = foam.seg_a.copy(), foam.seg_b.copy()

    def re_end(g: int, old: int, new: int) -> None:
        lo, hi = int(fs[g]), int(fs[g + 1] - 1)
        if seg_a[lo] == old:
            seg_a[lo] = new
        elif seg_b[hi] == old:
            seg_b[hi] = new

    re_end(P2, end, corner)
    re_end(Q, corner, end)
    c.vertex_con[end] = [cb, -1]
    c.film_con[f] = cb
    # the bubbles' loops: b1 without f, b2 with f between P2 and F
    start, films, signs = foam.bubble_start, foam.bubble_film, foam.bubble_sign
    loops = [
        (list(films[start[b] : start[b + 1]]), list(signs[start[b] : start[b + 1]]))
        for b in range(foam.n_bubbles)
    ]
    k = loops[b1][0].index(f)
    del loops[b1][0][k], loops[b1][1][k]
    lf, ls = loops[b2]
    k2 = lf.index(P2)
    lo2, hi2 = int(fs[P2]), int(fs[P2 + 1] - 1)
    # where b2's loop walks P2 to (the arrays before the swap): u, then F leaves it; or from u
    p2_to = foam.seg_b[hi2] if ls[k2] > 0 else foam.seg_a[lo2]
    f_from_corner = foam.seg_a[fs[f]] == corner
    if p2_to == end:  # P2 (now ending at C), then f from C to u, then F
        lf.insert(k2 + 1, f)
        ls.insert(k2 + 1, 1 if f_from_corner else -1)
        sign = ls[k2 + 1]
    else:  # F to u, then f from u to C, then P2 (now from C)
        lf.insert(k2, f)
        ls.insert(k2, -1 if f_from_corner else 1)
        sign = ls[k2]
    # (a loop walks a film with its bubble on its left when its sign is +1)
    foam.film_left[f], foam.film_right[f] = (b2, -1) if sign > 0 else (-1, b2)
    new_start = np.zeros(foam.n_bubbles + 1, dtype=start.dtype)
    new_start[1:] = np.cumsum([len(lf_) for lf_, _ in loops])
    new_films = np.array([g for lf_, _ in loops for g in lf_], dtype=films.dtype)
    new_signs = np.array([sg for _, ls_ in loops for sg in ls_], dtype=signs.dtype)
    foam.pos, foam.seg_a, foam.seg_b = pos, seg_a, seg_b
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, seg_a, seg_b, fs)
    code, val = c.program(foam.time)
    snap_all(point, code, val, c.par, foam.pos)
    # a wall piece's mass is its length (it carries no surfactant that counts)
    dv = foam.seg_vectors()
    lengths = np.hypot(dv[:, 0], dv[:, 1])
    for g in (f, P2, Q):
        for s in range(int(fs[g]), int(fs[g + 1])):
            foam.seg_mass[s] = lengths[s]
    return b1, -1, b2, -1, new_start, new_films, new_signs


def _inside(foam: Foam, g: int) -> int:
    """The bubble on a wall piece's inner side (-1 on its other)."""
    return int(max(foam.film_left[g], foam.film_right[g]))


def _from_corner(foam: Foam, f: int):
    """The parts of the T1 of a film f (one segment) that ends at a corner: (corner C, its
    other end v, and per wall W whose piece at C is next to f around C (the piece's bubble
    is one of f's): (W's piece P_W at C, its bubble b_W, f's bubble on its other side b_O)),
    or a reason it cannot be made. v must be a free vertex: a film from a corner to a point
    on a wall or to another corner has no T1 (``wall_t1_kind``; docs/scenes.md, "A film from
    a corner to a wall")."""
    c = foam.constraints
    s_f = int(foam.film_start[f])
    a, b = int(foam.seg_a[s_f]), int(foam.seg_b[s_f])
    if c.vertex_con[a, 1] >= 0 and c.vertex_con[b, 1] >= 0:
        return _to_wall_reason(foam, a, b)
    corner, v = (a, b) if c.vertex_con[a, 1] >= 0 else (b, a)
    if c.vertex_con[v, 0] >= 0:
        return _to_wall_reason(foam, corner, v)
    if foam.periods is not None:
        return "a corner on a torus (a channel has none)"
    if np.array_equal(foam.pos[v], foam.pos[corner]):
        return "the film has no length"
    sides = (int(foam.film_left[f]), int(foam.film_right[f]))
    if min(sides) < 0 or sides[0] == sides[1]:
        return "the film does not separate two bubbles"
    pieces = [g for g, _ in _ends(foam, corner) if c.film_con[g] >= 0]
    walls = sorted(int(c.film_con[g]) for g in pieces)
    if walls != sorted(int(w) for w in c.vertex_con[corner]):
        return "the corner is not one wall piece on each of its walls and films"
    options = []
    for g in pieces:
        if min(foam.film_left[g], foam.film_right[g]) >= 0 or _inside(foam, g) < 0:
            return "a wall piece at the corner does not separate a bubble from the outside"
        b_w = _inside(foam, g)
        if b_w in sides:  # f is next to g around the corner: its end may go onto g's wall
            options.append((g, b_w, sides[1] if sides[0] == b_w else sides[0]))
    if not options:
        return "the film is not next to a wall piece at the corner"
    return corner, v, options


def _to_wall_reason(foam: Foam, corner: int, v: int) -> str:
    """Why a film from a corner to a point v on a wall (or to another corner) has no T1. If v
    is on a wall through the corner, the bubble between the film and that wall is a lens
    whose area is the arc's segment beyond a chord shorter than l_min (O(l_min^3 / R)): the
    end leaving the corner onto its other wall would give it the corner, a triangle it cannot
    fill, and it swaps back (measured in corner_lens.froth: three T1s, then a crash of the
    remesh under exact pressure). Across a gap to a wall not through the corner the film is
    as short as the gap, and moving its end along a wall only lengthens it."""
    c = foam.constraints
    shared = set(int(w) for w in c.vertex_con[corner] if w >= 0) & set(
        int(w) for w in c.vertex_con[v] if w >= 0
    )
    what = "another corner" if c.vertex_con[v, 1] >= 0 else "a point"
    if shared:
        return (
            f"the film joins a corner to {what} on one of its walls (the bubble between is a lens)"
        )
    return f"the film spans the gap from a corner to {what} on a wall not through it"


def _from_corner_kind(foam: Foam, f: int) -> tuple[str | None, str | None]:
    parts = _from_corner(foam, f)
    return (None, parts) if isinstance(parts, str) else (FROM_CORNER, None)


def _near_end(foam: Foam, g: int, p: int) -> tuple[int, int]:
    """(the segment of film g at its end p, the point next to p along it)."""
    lo, hi = int(foam.film_start[g]), int(foam.film_start[g + 1])
    if foam.seg_a[lo] == p:
        return lo, int(foam.seg_b[lo])
    return hi - 1, int(foam.seg_a[hi - 1])


def from_corner_t1(foam: Foam, f: int, l_new: float) -> tuple:
    """The T1 of a film f that ends at a corner C and has become shorter than l_min: its end
    leaves the corner onto one of the corner's walls W (docs/scenes.md, "T1s next to walls").
    Of the walls whose piece at C is next to f around C, W is the one f leans towards (the
    least angle between them: sliding the end along it lowers the energy fastest). The end
    goes to a new film end u on W, l_new from C (at most half of W's piece P_W's first
    segment), where P_W (under the bubble b_W between it and f) now starts; f's other end v
    goes l_new from u across W, so that f meets W at 90 degrees as at rest (as the new film
    of a bubble leaving a wall: neither new edge is due a T1 back at once). A new wall piece
    C-u on W goes under f's bubble on its other side, b_O, which now fills the corner: it
    gains a side, b_W keeps its own (shortened), no bubble loses one. The T1 of ``wall_t1``
    with the outside standing for the fourth bubble, as ``corner_t1``'s: b_W loses the
    corner, b_O gains it. f keeps its surfactant (its mass is unchanged); a wall piece's mass
    is its length. The new point and film go at the ends of their arrays (no index changes).
    Returns (b_W, -1, b_O, -1) and the new bubble arrays."""
    c = foam.constraints
    corner, v, options = _from_corner(foam, f)
    s_f = int(foam.film_start[f])
    best = None
    e = foam.pos[v] - foam.pos[corner]
    ell = float(np.hypot(*e))
    for g, b_w, b_o in options:
        sg, nxt = _near_end(foam, g, corner)
        d = foam.pos[nxt] - foam.pos[corner]
        ln = float(np.hypot(*d))
        cos = float(e @ d) / (ell * ln)  # f's lean towards W: moving its end s along W
        # shortens it by s cos to first order
        if best is None or cos > best[0]:
            best = (cos, g, b_w, b_o, sg, d / ln, min(l_new, 0.5 * ln))
    _, g, b_w, b_o, sg, t, s = best
    u_pos = foam.pos[corner] + s * t
    normal = e - (e @ t) * t  # (across W, on v's side)
    if np.hypot(*normal) <= 1e-9 * ell:  # f along W: across it on the corner's other wall's side
        other = [h for h, _ in _ends(foam, corner) if h not in (f, g)]
        normal = np.array([-t[1], t[0]])
        if (
            other
            and normal @ (foam.pos[_near_end(foam, other[0], corner)[1]] - foam.pos[corner]) < 0
        ):
            normal = -normal
    w = int(c.film_con[g])
    fs = foam.film_start
    n_p, n_s, n_f = foam.n_points, foam.n_segments, foam.n_films
    # the new point u (a film end on W), the new wall piece n = C -> u at the arrays' ends
    foam.pos = np.vstack([foam.pos, u_pos[None, :]])
    foam.pos[v] = u_pos + l_new * normal / np.hypot(*normal)
    foam.fixed = np.append(foam.fixed, False)
    foam.is_vertex = np.append(foam.is_vertex, True)
    c.vertex_con = np.vstack([c.vertex_con, np.array([[w, -1]], c.vertex_con.dtype)])
    seg_a = np.append(foam.seg_a, corner).astype(foam.seg_a.dtype)
    seg_b = np.append(foam.seg_b, n_p).astype(foam.seg_b.dtype)
    f_from_corner = seg_a[s_f] == corner
    # f's end and P_W's end at C now at u
    if f_from_corner:
        seg_a[s_f] = n_p
    else:
        seg_b[s_f] = n_p
    if seg_a[sg] == corner:
        seg_a[sg] = n_p
    else:
        seg_b[sg] = n_p
    foam.seg_a, foam.seg_b = seg_a, seg_b
    foam.seg_wrap = np.vstack([foam.seg_wrap, np.zeros((1, 2), foam.seg_wrap.dtype)])
    foam.seg_mass = np.append(foam.seg_mass, 0.0)
    foam.film_start = np.append(fs, n_s + 1).astype(fs.dtype)
    # (the new piece continues P_W along W: its wall energy per length is P_W's)
    foam.film_tension = np.append(foam.film_tension, foam.film_tension[g])
    c.film_con = np.append(c.film_con, w).astype(c.film_con.dtype)
    # b_O's loop: n beside f, on C's side (walked C -> u if the loop walked f from C)
    start, films, signs = foam.bubble_start, foam.bubble_film, foam.bubble_sign
    loops = [
        (list(films[start[b] : start[b + 1]]), list(signs[start[b] : start[b + 1]]))
        for b in range(foam.n_bubbles)
    ]
    lf, ls = loops[b_o]
    k = lf.index(f)
    walks_from_corner = (ls[k] > 0) == bool(f_from_corner)
    if walks_from_corner:  # ... P_O, n (C -> u), f (u -> v) ...
        lf.insert(k, n_f)
        ls.insert(k, 1)
    else:  # ... f (v -> u), n (u -> C), P_O ...
        lf.insert(k + 1, n_f)
        ls.insert(k + 1, -1)
    sign = 1 if walks_from_corner else -1
    left, right = (b_o, -1) if sign > 0 else (-1, b_o)
    foam.film_left = np.append(foam.film_left, left).astype(foam.film_left.dtype)
    foam.film_right = np.append(foam.film_right, right).astype(foam.film_right.dtype)
    new_start = np.zeros(foam.n_bubbles + 1, dtype=start.dtype)
    new_start[1:] = np.cumsum([len(lf_) for lf_, _ in loops])
    new_films = np.array([h for lf_, _ in loops for h in lf_], dtype=films.dtype)
    new_signs = np.array([sg_ for _, ls_ in loops for sg_ in ls_], dtype=signs.dtype)
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, seg_a, seg_b, foam.film_start)
    code, val = c.program(foam.time)
    snap_all(point, code, val, c.par, foam.pos)
    dv = foam.seg_vectors()
    lengths = np.hypot(dv[:, 0], dv[:, 1])
    for h in (g, n_f):  # a wall piece's mass is its length
        for s in range(int(foam.film_start[h]), int(foam.film_start[h + 1])):
            foam.seg_mass[s] = lengths[s]
    return b_w, -1, b_o, -1, new_start, new_films, new_signs


def wall_t1(foam: Foam, f: int, l_new: float, swap, collapse=None) -> tuple:
    """Make the wall T1 of film f (``wall_t1_kind`` must not have said None)
    with the plain T1 ``swap`` (``topology._t1_swap``), then make the new edge and its ends
    what they are next to the wall (a corner's: ``corner_t1``, which makes a film one chord
    with ``collapse``, ``topology.collapse_film``). Returns swap's (L, R, T, Bo) and the new
    bubble arrays."""
    c = foam.constraints
    kind, _ = wall_t1_kind(foam, f)
    if kind == CORNER:
        return corner_t1(foam, f, l_new, collapse)
    if kind == FROM_CORNER:
        return from_corner_t1(foam, f, l_new)
    s_f = int(foam.film_start[f])
    a0, b0 = int(foam.seg_a[s_f]), int(foam.seg_b[s_f])
    corner_cons = None
    if kind == CORNER_LEAVE and _films_at_corner(foam, f) == 2:
        return two_film_leave_t1(foam, f, l_new)
    if kind == CORNER_LEAVE:  # a leave whose end on the outside's side is the corner
        corner_cons = c.vertex_con[a0 if c.vertex_con[a0, 1] >= 0 else b0].copy()
        kind = LEAVE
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
    # the plain swap takes f out of two loops and puts it in two, in arrays of the loops'
    # length; here one of the four is the outside: a leave puts f in one loop more than it
    # takes it from, a reach in one less, so the loops get a place of room and are cut to
    # their new length after
    out = swap(
        Films(pos, seg_a, seg_b, seg_wrap, seg_mass, foam.film_start, left, right),
        foam.bubble_start, np.append(foam.bubble_film, -1), np.append(foam.bubble_sign, 0),
        periods, foam.periods is not None, int(f), float(l_new),
    )  # fmt: skip
    L, R, T, Bo, start = out[:5]
    out = (L, R, T, Bo, start, out[5][: start[-1]], out[6][: start[-1]])
    vcon = c.vertex_con
    if kind == LEAVE:
        # f is now a film between the bubbles beside the old wall piece; its end on the
        # outside's side (the vertex of the side the outside is on) goes on the wall
        c.film_con[f] = -1
        foam.film_tension[f] = tension_film
        outside_end = a0 if L < 0 else b0  # (A on L's side, B on R's)
        inner_end = b0 if outside_end == a0 else a0
        vcon[outside_end] = [cw, -1] if corner_cons is None else corner_cons
        vcon[inner_end] = [-1, -1]
    else:
        # f is now a wall piece under the bubble that reached the wall; both ends on the wall
        c.film_con[f] = cw
        foam.film_tension[f] = _piece_tension(foam, near, cw)
        vcon[a0] = [cw, -1]
        vcon[b0] = [cw, -1]
    foam.pos, foam.seg_a, foam.seg_b, foam.seg_wrap = pos, seg_a, seg_b, seg_wrap
    foam.film_left, foam.film_right = left, right
    point = point_con(vcon, c.film_con, foam.is_vertex, seg_a, seg_b, foam.film_start)
    code, val = c.program(foam.time)
    snap_all(point, code, val, c.par, foam.pos)
    if kind == LEAVE:  # the new film l_new long from the wall (at l_new / 2 it would T1 back)
        d = foam.pos[inner_end] - foam.pos[outside_end]
        foam.pos[inner_end] = foam.pos[outside_end] + l_new * d / np.hypot(*d)
    else:
        _wall_order(foam, f, a0, b0)
    # surfactant: the films' among the films of the swap at one concentration; a wall piece's
    # mass is its length
    d = foam.seg_vectors()
    ln = np.hypot(d[:, 0], d[:, 1])
    film_segs = [s for s in segs if c.film_con[_film_of(foam, s)] < 0]
    l_films = sum(ln[s] for s in film_segs)
    for s in segs:
        seg_mass[s] = ln[s] if c.film_con[_film_of(foam, s)] >= 0 else film_mass * ln[s] / l_films
    foam.seg_mass = seg_mass
    if corner_cons is not None:
        # the new film ends at the corner: its end leaves it at once onto the wall it leans
        # towards (``from_corner_t1``), as a new film's end lands on the wall in a leave
        # (if it cannot, it stays there, pinned, a valid foam)
        foam.bubble_start, foam.bubble_film, foam.bubble_sign = out[4:]
        if not isinstance(_from_corner(foam, f), str):
            out = out[:4] + from_corner_t1(foam, f, l_new)[4:]
    return out


def _piece_tension(foam: Foam, near, w: int) -> float:
    """The tension (wall energy per length, docs/scenes.md "Wall energy") of a new wall piece
    on wall w made from the swap of a film whose neighbours are ``near``: that of the pieces
    of w beside it (0 on a wall of tension-0 pieces, as before), their mean where they
    differ: froth keeps a tension per piece, not per bubble and wall, so a bubble that
    reaches a wall between pieces of different tensions has no tension of its own there."""
    c = foam.constraints
    sigma = [float(foam.film_tension[g]) for g in near if c.film_con[g] == w]
    return float(np.mean(sigma)) if sigma else 0.0


def _films_at_corner(foam: Foam, f: int) -> int:
    """How many films (not wall pieces) end at the corner end of wall piece f."""
    c = foam.constraints
    s_f = int(foam.film_start[f])
    a, b = int(foam.seg_a[s_f]), int(foam.seg_b[s_f])
    corner = a if c.vertex_con[a, 1] >= 0 else b
    return sum(1 for g, _ in _ends(foam, corner) if c.film_con[g] < 0)


def _loop_insert(loop: tuple[list, list], g1: int, g2: int, new: list[tuple[int, int]]) -> None:
    """Put the films ``new`` ((film, sign) in the order the loop walks them from g1 towards
    g2) between the neighbours g1 and g2 of a bubble's loop (g1, g2 in either order there)."""
    lf, ls = loop
    m = len(lf)
    for k in range(m):
        if lf[k] == g1 and lf[(k + 1) % m] == g2:
            lf[k + 1 : k + 1] = [h for h, _ in new]
            ls[k + 1 : k + 1] = [sg for _, sg in new]
            return
        if lf[k] == g2 and lf[(k + 1) % m] == g1:
            back = [(h, -sg) for h, sg in reversed(new)]
            lf[k + 1 : k + 1] = [h for h, _ in back]
            ls[k + 1 : k + 1] = [sg for _, sg in back]
            return
    raise AssertionError(f"films {g1} and {g2} are not neighbours in the loop")


def _walks_to(foam: Foam, g: int, sign: int, p: int) -> bool:
    """Whether a loop walking film g with ``sign`` arrives at point p (its last point)."""
    lo, hi = int(foam.film_start[g]), int(foam.film_start[g + 1])
    return int(foam.seg_b[hi - 1] if sign > 0 else foam.seg_a[lo]) == p


def two_film_leave_t1(foam: Foam, f: int, l_new: float) -> tuple:
    """The leave beside a corner C that carries two films (docs/scenes.md, "Two films at a
    corner"): wall piece f, from C to a film end u on wall A, shorter than l_min, under the
    bubble b1 between f and the film f1 at C next to it. As beside a one-film corner, b1
    leaves the wall: f1 and the film F at u now meet at a new vertex q off the wall, and a new
    film g from q to the wall separates b2 (beyond F, on A's next piece P2) from b3 (across
    f1; the wedge between C's two films). Beside a one-film corner g first ends at C and its
    end then leaves the corner onto the wall it leans towards (``wall_t1``); here only A can
    take it, since C's other film lies on g's other side towards B, so the two steps are made
    as one: g runs from q to u, which goes l_new from C along A (at most half of P2's first
    segment), q l_new from u across A (g meets A at 90 degrees, as a leave's new film), and f
    stays the piece C-u, now under b3, which fills the corner: b1 loses f, b2 gains g, b3
    gains g and f. C keeps its other film and its piece on B: a corner with one film. The
    films' surfactant among f1's and F's end segments and g is shared at one concentration
    (f1's and F's masses are kept in sum exactly); a wall piece's mass is its length. The
    new point and film go at the ends of their arrays. Returns (b1, -1, b2, b3) and the new
    bubble arrays."""
    c = foam.constraints
    fs = foam.film_start
    s_f = int(fs[f])
    a, b = int(foam.seg_a[s_f]), int(foam.seg_b[s_f])
    corner, u = (a, b) if c.vertex_con[a, 1] >= 0 else (b, a)
    b1 = _inside(foam, f)
    at_c = [h for h, _ in _ends(foam, corner) if h != f]
    (f1,) = [h for h in at_c if c.film_con[h] < 0 and b1 in (foam.film_left[h], foam.film_right[h])]
    at_u = [h for h, _ in _ends(foam, u) if h != f]
    (F,) = [h for h in at_u if c.film_con[h] < 0]
    (P2,) = [h for h in at_u if c.film_con[h] >= 0]
    b2 = _inside(foam, P2)
    b3 = int(foam.film_left[f1] if foam.film_right[f1] == b1 else foam.film_right[f1])
    # the bubbles' loops before the change (the films' ends are read from the old arrays)
    start, films, signs = foam.bubble_start, foam.bubble_film, foam.bubble_sign
    loops = [
        (list(films[start[k] : start[k + 1]]), list(signs[start[k] : start[k + 1]]))
        for k in range(foam.n_bubbles)
    ]
    n_p, n_s, n_f = foam.n_points, foam.n_segments, foam.n_films
    q = n_p
    # b3's loop at C: f1 and the film h before or after it there; f and g go between them
    lf3, ls3 = loops[b3]
    k1 = lf3.index(f1)
    from_c = not _walks_to(foam, f1, ls3[k1], corner)  # b3 walks f1 away from C
    h = lf3[k1 - 1] if from_c else lf3[(k1 + 1) % len(lf3)]
    kF = loops[b2][0].index(F)
    g_sign = 1 if _walks_to(foam, F, loops[b2][1][kF], u) else -1  # (b2 walks F, then g q -> u)
    # new points: u l_new from C along A, q l_new from u across A (on the foam's side)
    _, nxt = _near_end(foam, P2, u)
    t = foam.pos[nxt] - foam.pos[corner]
    ln = float(np.hypot(*t))
    t = t / ln
    u_pos = foam.pos[corner] + min(l_new, 0.5 * ln) * t
    normal = np.array([-t[1], t[0]])
    s1, nxt1 = _near_end(foam, f1, corner)
    if normal @ (foam.pos[nxt1] - foam.pos[corner]) < 0:
        normal = -normal
    seg_a, seg_b = foam.seg_a.copy(), foam.seg_b.copy()
    sF, _ = _near_end(foam, F, u)
    m_films = float(foam.seg_mass[s1] + foam.seg_mass[sF])
    for seg, old in ((s1, corner), (sF, u)):  # f1's end at C and F's at u now at q
        if seg_a[seg] == old:
            seg_a[seg] = q
        else:
            seg_b[seg] = q
    foam.pos = np.vstack([foam.pos, (u_pos + l_new * normal)[None, :]])
    foam.pos[u] = u_pos
    foam.fixed = np.append(foam.fixed, False)
    foam.is_vertex = np.append(foam.is_vertex, True)
    c.vertex_con = np.vstack([c.vertex_con, np.array([[-1, -1]], c.vertex_con.dtype)])
    foam.seg_a = np.append(seg_a, q).astype(seg_a.dtype)  # g: q -> u
    foam.seg_b = np.append(seg_b, u).astype(seg_b.dtype)
    foam.seg_wrap = np.vstack([foam.seg_wrap, np.zeros((1, 2), foam.seg_wrap.dtype)])
    foam.seg_mass = np.append(foam.seg_mass, 0.0)
    foam.film_start = np.append(fs, n_s + 1).astype(fs.dtype)
    tension = float(max(foam.film_tension[f1], foam.film_tension[F]))
    foam.film_tension = np.append(foam.film_tension, tension)
    c.film_con = np.append(c.film_con, -1).astype(c.film_con.dtype)
    # the loops: b1 loses f (F and f1 now meet at q); b2 walks F, g, P2 (or back); b3 walks
    # h, f, g, f1 from C (or back)
    k = loops[b1][0].index(f)
    del loops[b1][0][k], loops[b1][1][k]
    _loop_insert(loops[b2], F, P2, [(n_f, g_sign)])
    f_sign = 1 if foam.seg_a[s_f] == corner else -1  # f walked C -> u
    if from_c:  # ... h (to C), f (C -> u), g (u -> q), f1 (from q) ...
        _loop_insert(loops[b3], h, f1, [(f, f_sign), (n_f, -1)])
    else:  # ... f1 (to q), g (q -> u), f (u -> C), h ...
        _loop_insert(loops[b3], f1, h, [(n_f, 1), (f, -f_sign)])
    left_g, right_g = (b2, b3) if g_sign > 0 else (b3, b2)
    foam.film_left = np.append(foam.film_left, left_g).astype(foam.film_left.dtype)
    foam.film_right = np.append(foam.film_right, right_g).astype(foam.film_right.dtype)
    b3_f = f_sign if from_c else -f_sign
    foam.film_left[f], foam.film_right[f] = (b3, -1) if b3_f > 0 else (-1, b3)
    new_start = np.zeros(foam.n_bubbles + 1, dtype=start.dtype)
    new_start[1:] = np.cumsum([len(lf_) for lf_, _ in loops])
    new_films = np.array([x for lf_, _ in loops for x in lf_], dtype=films.dtype)
    new_signs = np.array([x for _, ls_ in loops for x in ls_], dtype=signs.dtype)
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    code, val = c.program(foam.time)
    snap_all(point, code, val, c.par, foam.pos)
    dv = foam.seg_vectors()
    lengths = np.hypot(dv[:, 0], dv[:, 1])
    share = [s1, sF, n_s]  # the films' end segments and g at one concentration
    l_sum = float(sum(lengths[x] for x in share))
    for x in share[:2]:
        foam.seg_mass[x] = m_films * lengths[x] / l_sum
    foam.seg_mass[n_s] = m_films - foam.seg_mass[s1] - foam.seg_mass[sF]
    for pc in (f, P2):  # a wall piece's mass is its length
        for x in range(int(foam.film_start[pc]), int(foam.film_start[pc + 1])):
            foam.seg_mass[x] = lengths[x]
    return b1, -1, b2, b3, new_start, new_films, new_signs


def _far(foam: Foam, p: int, films) -> np.ndarray:
    """The vectors from point p to the next point along each film in ``films`` that ends
    at p (wraps included)."""
    out = []
    for g in films:
        s, _ = _near_end(foam, g, p)
        d = foam.seg_vectors([s])[0]
        out.append(d if foam.seg_a[s] == p else -d)
    return np.array(out)


def _wall_order(foam: Foam, f: int, a: int, b: int) -> None:
    """A reach's new wall piece f (a -> b) between the wall pieces at a and at b: a and b in
    that order along the wall. The swap placed them by the side labels of the old film, a
    film from its end on the wall to a free vertex; where a wall moved at once past that
    vertex (a quasi-static step: ``height := ...``), the film runs from the wall out to it,
    turned inside out, and the labels put a and b the wrong way round, the new piece with its
    bubble on the outside's side. Its leave would then put the new vertex beyond the wall,
    to be pulled back through it and swapped back, forever (docs/scenes.md, "A box sheared
    in quasi-static steps"). There a and b are exchanged along their chord (both stay on the
    curve: each goes to the other's place)."""
    c = foam.constraints
    pa = [g for g, _ in _ends(foam, a) if g != f and c.film_con[g] >= 0]
    pb = [g for g, _ in _ends(foam, b) if g != f and c.film_con[g] >= 0]
    if len(pa) != 1 or len(pb) != 1:
        return
    d = foam.seg_vectors([int(foam.film_start[f])])[0]
    # (the wall pieces' far points, from a: theirs at b lies d + _far(b) from a)
    if d @ (d + _far(foam, b, pb)[0] - _far(foam, a, pa)[0]) < 0:
        foam.pos[a] = foam.pos[a] + d
        foam.pos[b] = foam.pos[b] - d


def kept_short(foam: Foam, l_min: float) -> list[tuple[int, str]]:
    """(film, why) for every one-segment film that touches a wall, is shorter than l_min and
    has no wall T1 (``wall_t1_kind``'s reason), but for those at a fixed vertex (a user's
    pin): a film from a corner to a wall, across a gap between walls, .... A run keeps them
    (the upkeep blocks them) and `relax` names them in a note."""
    c = foam.constraints
    if c is None:
        return []
    held = c.vertex_con[:, 0] >= 0
    a, b = foam.film_vertices()
    one = np.diff(foam.film_start) == 1
    dv = foam.seg_vectors(foam.film_start[:-1])
    short = np.hypot(dv[:, 0], dv[:, 1]) < l_min
    out = []
    for f in np.flatnonzero(one & short & (held[a] | held[b])):
        kind, why = wall_t1_kind(foam, int(f))
        if kind is None and why is not None and why != "the film ends at a fixed vertex":
            out.append((int(f), why))
    return out


def _film_of(foam: Foam, s: int) -> int:
    return int(np.searchsorted(foam.film_start, s, side="right") - 1)
