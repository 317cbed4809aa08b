"""Topology changes: remeshing (split/merge), T1 swaps, rewrapping into the box and the
Lees-Edwards reduction of a sheared torus. The only code that renumbers the mesh.

Every operation conserves surfactant mass: splits divide a segment's mass, merges add two,
and a T1 hands the old film's mass to the new one.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from froth.mesh.foam import Foam, T1Event
from froth.mesh.primitives import seg_vector as _vec


@njit(cache=True)
def _remesh(pos, seg_a, seg_b, seg_wrap, seg_mass, film_start, periods, l_min, l_max, l_curve):
    """The new mesh: each film that needs work has its short segments merged (``_merge_film``)
    and its long ones split (``_split_film``); the others are copied. Returns the points
    (compacted), the old -> new point index (-1: removed), the segment arrays, the film
    starts and the numbers of splits and merges."""
    P = len(pos)
    S = len(seg_a)
    F = len(film_start) - 1
    needs, extra, longest = _films_to_remesh(
        pos, seg_a, seg_b, seg_wrap, film_start, periods, l_min, l_max, l_curve
    )
    if not needs.any():  # nothing to do (the usual case after an RKC call): copies, no rebuild
        return (
            pos.copy(), np.arange(P), seg_a.copy(), seg_b.copy(), seg_wrap.copy(),
            seg_mass.copy(), film_start.copy(), 0, 0,
        )  # fmt: skip
    newpos = np.empty((P + extra, 2))
    newpos[:P] = pos
    alive = np.ones(P + extra, dtype=np.bool_)
    np_ = P
    out_a = np.empty(S + extra, dtype=np.int64)
    out_b = np.empty(S + extra, dtype=np.int64)
    out_w = np.empty((S + extra, 2), dtype=np.int64)
    out_m = np.empty(S + extra)
    out_start = np.empty(F + 1, dtype=np.int64)
    ns = 0
    n_split = 0
    n_merge = 0
    cap = longest + extra + 1
    pts = np.empty(cap + 1, dtype=np.int64)
    wx = np.empty(cap, dtype=np.int64)
    wy = np.empty(cap, dtype=np.int64)
    ms = np.empty(cap)
    for f in range(F):
        out_start[f] = ns
        lo = film_start[f]
        n = film_start[f + 1] - lo
        if not needs[f]:
            for j in range(lo, lo + n):
                out_a[ns] = seg_a[j]
                out_b[ns] = seg_b[j]
                out_w[ns, 0] = seg_wrap[j, 0]
                out_w[ns, 1] = seg_wrap[j, 1]
                out_m[ns] = seg_mass[j]
                ns += 1
            continue
        for j in range(n):
            pts[j] = seg_a[lo + j]
            wx[j] = seg_wrap[lo + j, 0]
            wy[j] = seg_wrap[lo + j, 1]
            ms[j] = seg_mass[lo + j]
        pts[n] = seg_b[lo + n - 1]
        n, merged = _merge_film(newpos, alive, pts, wx, wy, ms, n, periods, l_min, l_max, l_curve)
        n_merge += merged
        ns, np_, split = _split_film(
            newpos, pts, wx, wy, ms, n, periods, l_max, l_curve, out_a, out_b, out_w, out_m, ns, np_
        )
        n_split += split
    out_start[F] = ns
    final_pos, newidx = _compact(newpos, alive, np_, out_a, out_b, ns)
    return (
        final_pos,
        newidx,
        out_a[:ns].copy(),
        out_b[:ns].copy(),
        out_w[:ns].copy(),
        out_m[:ns].copy(),
        out_start,
        n_split,
        n_merge,
    )


@njit(cache=True)
def _films_to_remesh(pos, seg_a, seg_b, seg_wrap, film_start, periods, l_min, l_max, l_curve):
    """Which films need work, an upper bound on the points their splits add, and the
    longest film's segment count."""
    F = len(film_start) - 1
    extra = 0
    needs = np.zeros(F, dtype=np.bool_)
    longest = 1
    for f in range(F):
        lo = film_start[f]
        hi = film_start[f + 1]
        if hi - lo > longest:
            longest = hi - lo
        for s in range(lo, hi):
            x, y = _vec(pos, seg_a[s], seg_b[s], seg_wrap[s, 0], seg_wrap[s, 1], periods)
            l = np.sqrt(x * x + y * y)
            if l > l_max:
                extra += int(np.ceil(l / l_max)) - 1
                needs[f] = True
            elif l < l_min and hi - lo > 1:
                needs[f] = True
            elif hi - lo == 1 and l > l_curve:
                extra += 1
                needs[f] = True
    return needs, extra, longest


@njit(cache=True)
def _merge_film(newpos, alive, pts, wx, wy, ms, n, periods, l_min, l_max, l_curve):
    """Merge one film's segments (points ``pts[:n + 1]``, wraps ``wx``, ``wy``, masses
    ``ms``, in place): repeatedly the shortest below l_min with its shorter neighbour, or,
    where the merged segment would need a split, recentre the shared point. Returns the new
    segment count and the number of merges."""
    n_merge = 0
    while n > 1:
        best = -1
        bestl = l_min
        for j in range(n):
            a = pts[j]
            b = pts[j + 1]
            x, y = _vec(newpos, a, b, wx[j], wy[j], periods)
            l = np.sqrt(x * x + y * y)
            if l < bestl:
                bestl = l
                best = j
        if best < 0:
            break
        # merge segment i with i+1 (removing point pts[i+1])
        if best == 0:
            i = 0
        elif best == n - 1:
            i = n - 2
        else:
            # the shorter neighbour
            j0 = best - 1
            j1 = best + 1
            a = pts[j0]
            b = pts[j0 + 1]
            x0, y0 = _vec(newpos, a, b, wx[j0], wy[j0], periods)
            a = pts[j1]
            b = pts[j1 + 1]
            x1, y1 = _vec(newpos, a, b, wx[j1], wy[j1], periods)
            i = j0 if x0 * x0 + y0 * y0 < x1 * x1 + y1 * y1 else best
        a = pts[i]
        c = pts[i + 2]
        wxs = wx[i] + wx[i + 1]
        wys = wy[i] + wy[i + 1]
        x, y = _vec(newpos, a, c, wxs, wys, periods)
        l = np.sqrt(x * x + y * y)
        mtot = ms[i] + ms[i + 1]
        if l > l_max or (n == 2 and l > l_curve):
            # merging would need a split (or leave a curvable film straight): recentre the
            # shared point instead
            q = pts[i + 1]
            newpos[q, 0] = newpos[a, 0] + 0.5 * x
            newpos[q, 1] = newpos[a, 1] + 0.5 * y
            wx[i] = 0
            wy[i] = 0
            wx[i + 1] = wxs
            wy[i + 1] = wys
            ms[i] = 0.5 * mtot
            ms[i + 1] = mtot - ms[i]
            n_merge += 1
            # both halves are >= min(l_max, l_curve) / 2 > l_min, so this segment is fine
            continue
        alive[pts[i + 1]] = False
        wx[i] = wxs
        wy[i] = wys
        ms[i] = mtot
        for j in range(i + 1, n - 1):
            wx[j] = wx[j + 1]
            wy[j] = wy[j + 1]
            ms[j] = ms[j + 1]
        for j in range(i + 1, n):
            pts[j] = pts[j + 1]
        n -= 1
        n_merge += 1
    return n, n_merge


@njit(cache=True)
def _split_film(
    newpos, pts, wx, wy, ms, n, periods, l_max, l_curve, out_a, out_b, out_w, out_m, ns, np_
):
    """Split one film's segments longer than l_max (a one-segment film longer than l_curve
    in two), writing the segments to ``out_*`` from ``ns`` and new points to ``newpos`` from
    ``np_``. Returns the next ``ns`` and ``np_`` and the number of splits."""
    n_split = 0
    for j in range(n):
        a = pts[j]
        b = pts[j + 1]
        x, y = _vec(newpos, a, b, wx[j], wy[j], periods)
        l = np.sqrt(x * x + y * y)
        k = 1
        if l > l_max:
            k = int(np.ceil(l / l_max))
        if n == 1 and l > l_curve and k < 2:
            k = 2  # a film long enough to curve gets an interior point
        n_split += k - 1
        prev = a
        mpart = ms[j] / k
        mleft = ms[j]
        for piece in range(k - 1):
            q = np_
            np_ += 1
            newpos[q, 0] = newpos[a, 0] + x * (piece + 1) / k
            newpos[q, 1] = newpos[a, 1] + y * (piece + 1) / k
            out_a[ns] = prev
            out_b[ns] = q
            out_w[ns, 0] = 0
            out_w[ns, 1] = 0
            out_m[ns] = mpart
            mleft -= mpart
            ns += 1
            prev = q
        out_a[ns] = prev
        out_b[ns] = b
        out_w[ns, 0] = wx[j]
        out_w[ns, 1] = wy[j]
        out_m[ns] = mleft
        ns += 1
    return ns, np_, n_split


@njit(cache=True)
def _compact(newpos, alive, np_, out_a, out_b, ns):
    """Drop the points merges removed: the compacted positions and old -> new index (-1:
    removed); the segments' ends ``out_a[:ns]``, ``out_b[:ns]`` renumbered in place."""
    newidx = np.full(np_, -1, dtype=np.int64)
    k = 0
    for p in range(np_):
        if alive[p]:
            newidx[p] = k
            k += 1
    final_pos = np.empty((k, 2))
    for p in range(np_):
        if alive[p]:
            final_pos[newidx[p]] = newpos[p]
    for s in range(ns):
        out_a[s] = newidx[out_a[s]]
        out_b[s] = newidx[out_b[s]]
    return final_pos, newidx


def remesh(foam: Foam, l_min: float, l_max: float, l_curve: float = np.inf) -> tuple[int, int]:
    """Split segments longer than l_max and merge those shorter than l_min (inside films of
    several segments), in place; a one-segment film longer than l_curve is split in two so it
    can curve. Returns (splits, merges)."""
    periods = foam.periods if foam.periods is not None else np.zeros((2, 2))
    pos, newidx, a, b, w, m, start, n_split, n_merge = _remesh(
        foam.pos,
        foam.seg_a,
        foam.seg_b,
        foam.seg_wrap,
        foam.seg_mass,
        foam.film_start,
        periods,
        l_min,
        l_max,
        l_curve,
    )
    if n_split == 0 and n_merge == 0:
        return 0, 0
    P = foam.n_points
    keep = newidx >= 0
    new_n = len(pos)
    is_vertex = np.zeros(new_n, dtype=bool)
    fixed = np.zeros(new_n, dtype=bool)
    old = np.nonzero(keep[:P])[0]
    is_vertex[newidx[old]] = foam.is_vertex[old]
    fixed[newidx[old]] = foam.fixed[old]
    foam.pos, foam.is_vertex, foam.fixed = pos, is_vertex, fixed
    foam.seg_a, foam.seg_b, foam.seg_wrap, foam.seg_mass, foam.film_start = a, b, w, m, start
    return int(n_split), int(n_merge)


# ----------------------------------------------------------------------------- wraps
def _lattice_wrap(desired: np.ndarray, raw: np.ndarray, periods: np.ndarray) -> np.ndarray:
    """Integer wrap w with raw + w @ periods == desired (to rounding): the 2 x 2 system
    periods^T w = desired - raw by its inverse (np.linalg.solve costs ~20 us a call here)."""
    (a, b), (c, d) = periods  # periods^T = [[a, c], [b, d]]
    rx, ry = desired[0] - raw[0], desired[1] - raw[1]
    det = a * d - b * c
    return np.rint(np.array([(d * rx - c * ry) / det, (a * ry - b * rx) / det])).astype(np.int64)


def rewrap(foam: Foam) -> None:
    """Move every point into the primary cell (fractional coordinates in [0, 1)), adjusting
    the wraps of its segments so that no segment vector changes."""
    if foam.periods is None:
        return
    frac = np.linalg.solve(foam.periods.T, foam.pos.T).T
    shift = np.floor(frac).astype(np.int64)
    if not shift.any():
        return
    foam.pos = foam.pos - shift @ foam.periods
    # d = pos[b] + w P - pos[a]; pos[x] -> pos[x] - n_x P  =>  w -> w + n_b - n_a
    foam.seg_wrap = foam.seg_wrap + shift[foam.seg_b] - shift[foam.seg_a]


def reduce_box(foam: Foam) -> None:
    """Lees-Edwards reduction: keep the second period's tilt within half the first period, by
    P2 -> P2 - k P1, rewriting wraps so every segment vector is unchanged (w1 -> w1 + k w2)."""
    if foam.periods is None:
        return
    p1, p2 = foam.periods
    if abs(p1[1]) > 1e-15 * abs(p1[0]):
        return  # only the sheared-rectangle form (first period along x) is reduced
    k = int(np.round(p2[0] / p1[0]))
    if k == 0:
        return
    foam.periods = np.array([p1, p2 - k * p1])
    foam.seg_wrap = foam.seg_wrap.copy()
    foam.seg_wrap[:, 0] += k * foam.seg_wrap[:, 1]


# ----------------------------------------------------------------------------- T1
class T1Blocked(Exception):
    """A T1 that would leave the mesh invalid (a bubble with fewer than three sides, a
    bubble touching itself, or a film ending at a fixed vertex)."""


def _film_ends(foam: Foam) -> tuple[np.ndarray, np.ndarray]:
    return foam.film_vertices()


def t1_candidates(foam: Foam, l_min: float) -> np.ndarray:
    """Films made of one segment, between two free vertices, shorter than l_min."""
    nseg = np.diff(foam.film_start)
    single = np.nonzero(nseg == 1)[0]
    if len(single) == 0:
        return single
    s = foam.film_start[single]
    d = foam.pos[foam.seg_b[s]] - foam.pos[foam.seg_a[s]]
    if foam.periods is not None:
        d = d + foam.seg_wrap[s] @ foam.periods
    short = np.hypot(d[:, 0], d[:, 1]) < l_min
    return single[short]


def t1_blocked_reason(foam: Foam, f: int) -> str | None:
    """Why film f cannot be swapped, or None if it can."""
    v0, v1 = _film_ends(foam)
    A, B = int(v0[f]), int(v1[f])
    if foam.fixed[A] or foam.fixed[B]:
        return "the film ends at a fixed vertex"
    if A == B:
        return "the film is a loop"
    L, R = int(foam.film_left[f]), int(foam.film_right[f])
    if L < 0 or R < 0 or L == R:
        return "the film does not separate two different bubbles"
    for bub in (L, R):
        if foam.bubble_start[bub + 1] - foam.bubble_start[bub] <= 3:
            return f"bubble {bub} would be left with fewer than three sides"
    films_at = {A: _films_at(v0, v1, A, f), B: _films_at(v0, v1, B, f)}
    if len(films_at[A]) != 2 or len(films_at[B]) != 2:
        return "a vertex of the film does not have three films"
    others = films_at[A] + films_at[B]
    if len(set(others)) != 4:
        return "the neighbouring films are not distinct"
    sides = set()
    for g in others:
        sides.update((int(foam.film_left[g]), int(foam.film_right[g])))
    if len(sides) != 4:
        return "the four bubbles around the film are not distinct"
    return None


def _vectors(foam: Foam, segs: np.ndarray) -> dict[int, np.ndarray]:
    """Segment vectors of just these segments, by segment index (in the order given)."""
    d = foam.pos[foam.seg_b[segs]] - foam.pos[foam.seg_a[segs]]
    if foam.periods is not None:
        d = d + foam.seg_wrap[segs] @ foam.periods
    return {int(k): d[i] for i, k in enumerate(segs)}


def segment_lengths(foam: Foam, segs) -> np.ndarray:
    """Lengths of just the segments ``segs`` (an index array), without the whole mesh's."""
    segs = np.asarray(segs, dtype=np.int64)
    d = foam.pos[foam.seg_b[segs]] - foam.pos[foam.seg_a[segs]]
    if foam.periods is not None:
        d = d + foam.seg_wrap[segs] @ foam.periods
    return np.hypot(d[:, 0], d[:, 1])


def _films_at(v0: np.ndarray, v1: np.ndarray, v: int, skip: int) -> list[int]:
    """Films (other than ``skip``) with an end at vertex v; a film with both ends there once."""
    hits = np.nonzero((v0 == v) | (v1 == v))[0]
    return [int(g) for g in hits if g != skip]


def _bubble_loop(foam: Foam, b: int) -> tuple[list[int], list[int]]:
    lo, hi = foam.bubble_start[b], foam.bubble_start[b + 1]
    return list(foam.bubble_film[lo:hi]), list(foam.bubble_sign[lo:hi])


def _set_loops(foam: Foam, loops: dict[int, tuple[list[int], list[int]]]) -> None:
    """Replace the loops of the bubbles in ``loops``, keeping every other bubble's slice."""
    start = foam.bubble_start
    pieces_f, pieces_s, sizes = [], [], np.diff(start).copy()
    prev = 0
    for b in sorted(loops):
        pieces_f.append(foam.bubble_film[start[prev] : start[b]])
        pieces_s.append(foam.bubble_sign[start[prev] : start[b]])
        fl, sl = loops[b]
        pieces_f.append(np.asarray(fl, dtype=np.int64))
        pieces_s.append(np.asarray(sl, dtype=np.int64))
        sizes[b] = len(fl)
        prev = b + 1
    pieces_f.append(foam.bubble_film[start[prev] :])
    pieces_s.append(foam.bubble_sign[start[prev] :])
    foam.bubble_film = np.concatenate(pieces_f)
    foam.bubble_sign = np.concatenate(pieces_s)
    foam.bubble_start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)


def t1(foam: Foam, f: int, l_new: float) -> T1Event:
    """Swap the one-segment film f (A -> B, bubble L on its left, R on its right).

    The bubbles T (beyond A) and Bo (beyond B) come to share a new film of length l_new,
    perpendicular to the old one at its midpoint; L and R stop touching. Vertex A becomes the
    new vertex on L's side (joining the films of A and B that border L), vertex B the one on
    R's side. The new film reuses the old film's segment; the surfactant of the five segments
    involved (the old film and the four end segments at A and B) is conserved and shared among
    them at one concentration.
    """
    reason = t1_blocked_reason(foam, f)
    if reason is not None:
        raise T1Blocked(reason)
    s_f = int(foam.film_start[f])
    A, B = int(foam.seg_a[s_f]), int(foam.seg_b[s_f])
    L, R = int(foam.film_left[f]), int(foam.film_right[f])
    aL, aR, bL, bR = _corner_ends(foam, f, A, B, L, R)
    T = next(x for x in (int(foam.film_left[aL[0]]), int(foam.film_right[aL[0]])) if x != L)
    Bo = next(x for x in (int(foam.film_left[bL[0]]), int(foam.film_right[bL[0]])) if x != L)
    _swap_geometry(foam, s_f, A, B, (aL, aR, bL, bR), l_new)
    # surfactant: the five segments involved share their total mass at one concentration, so a
    # new film born longer than the old one does not start nearly bare (gamma >> 1)
    _share_mass(foam, np.array([s_f, aL[1], aR[1], bL[1], bR[1]]))
    foam.film_left = foam.film_left.copy()
    foam.film_right = foam.film_right.copy()
    foam.film_left[f], foam.film_right[f] = Bo, T
    _swap_loops(foam, f, L, R, (T, (aL[0], aR[0]), -1), (Bo, (bL[0], bR[0]), +1))
    return T1Event(time=foam.time, strain=foam.strain, film=f, lost=(L, R), gained=(T, Bo))


def _corner_ends(foam: Foam, f: int, A: int, B: int, L: int, R: int) -> tuple:
    """The end segment at A or B of each neighbouring film of f, as (film, segment,
    starts_at_vertex, vertex): the ones at A bordering L and R, then at B."""
    v0, v1 = foam.film_vertices()
    ends = []
    for g in sorted(set(_films_at(v0, v1, A, f)) | set(_films_at(v0, v1, B, f))):
        s0, s1 = int(foam.film_start[g]), int(foam.film_start[g + 1]) - 1
        for s, at_start in ((s0, True), (s1, False)):
            v = int(foam.seg_a[s]) if at_start else int(foam.seg_b[s])
            if v in (A, B):
                ends.append((g, s, at_start, v))

    def borders(g: int, bub: int) -> bool:
        return int(foam.film_left[g]) == bub or int(foam.film_right[g]) == bub

    aL = next(e for e in ends if e[3] == A and borders(e[0], L))
    aR = next(e for e in ends if e[3] == A and borders(e[0], R))
    bL = next(e for e in ends if e[3] == B and borders(e[0], L))
    bR = next(e for e in ends if e[3] == B and borders(e[0], R))
    return aL, aR, bL, bR


def _swap_geometry(foam: Foam, s_f: int, A: int, B: int, corners: tuple, l_new: float) -> None:
    """Move A and B onto the new film (length l_new, perpendicular to the old one at its
    midpoint, A on L's side) and rewire the end segments: aL stays on A, bL moves to A, aR
    moves to B, bR stays on B (each keeping its far end, its wrap recomputed)."""
    aL, aR, bL, bR = corners
    periods = foam.periods if foam.periods is not None else np.zeros((2, 2))
    seg_d = _vectors(foam, np.array([s_f, aL[1], aR[1], bL[1], bR[1]]))
    d_f = seg_d[s_f]
    # far end of each end segment, unwrapped in A's frame
    pA = foam.pos[A].copy()
    pB_u = pA + d_f

    def far(e) -> np.ndarray:
        g, s, at_start, v = e
        base = pA if v == A else pB_u
        return base + (seg_d[s] if at_start else -seg_d[s])

    far_pts = {e[1]: far(e) for e in (aL, aR, bL, bR)}
    centre = pA + 0.5 * d_f
    n_left = np.array([-d_f[1], d_f[0]]) / np.hypot(d_f[0], d_f[1])
    newA = centre + 0.5 * l_new * n_left  # on L's side
    newB = centre - 0.5 * l_new * n_left  # on R's side
    foam.pos[A] = newA
    foam.pos[B] = newB
    target = {aL[1]: (A, aL[2]), bL[1]: (A, bL[2]), aR[1]: (B, aR[2]), bR[1]: (B, bR[2])}
    seg_a, seg_b, seg_wrap = foam.seg_a.copy(), foam.seg_b.copy(), foam.seg_wrap.copy()
    for s, (v, at_start) in target.items():
        q = far_pts[s]
        vpos = newA if v == A else newB
        if at_start:
            seg_a[s] = v
            desired = q - vpos
            raw = foam.pos[seg_b[s]] - foam.pos[v]
        else:
            seg_b[s] = v
            desired = vpos - q
            raw = foam.pos[v] - foam.pos[seg_a[s]]
        if foam.periods is not None:
            seg_wrap[s] = _lattice_wrap(desired, raw, periods)
    # the new film A -> B (A on L's side): its left is Bo, its right is T
    seg_a[s_f], seg_b[s_f] = A, B
    seg_wrap[s_f] = 0
    foam.seg_a, foam.seg_b, foam.seg_wrap = seg_a, seg_b, seg_wrap


def _share_mass(foam: Foam, involved: np.ndarray) -> None:
    """The segments ``involved`` share their total surfactant mass in proportion to their
    lengths (one concentration); the last takes the rounding, so the total is exact."""
    d_new = np.array([v for v in _vectors(foam, involved).values()])
    l_inv = np.hypot(d_new[:, 0], d_new[:, 1])
    m_total = float(foam.seg_mass[involved].sum())
    share = m_total * l_inv / l_inv.sum()
    share[-1] = m_total - share[:-1].sum()
    foam.seg_mass = foam.seg_mass.copy()
    foam.seg_mass[involved] = share


def _swap_loops(foam: Foam, f: int, L: int, R: int, *gainers) -> None:
    """Film f leaves the loops of L and R and joins those of each ``(bubble, (g1, g2),
    sign)`` in ``gainers``, between its films g1 and g2."""
    loops = {}
    for bub in (L, R):
        fl, sl = _bubble_loop(foam, bub)
        k = fl.index(f)
        del fl[k]
        del sl[k]
        loops[bub] = (fl, sl)
    for bub, pair, sign in gainers:
        fl, sl = _bubble_loop(foam, bub)
        n = len(fl)
        for k in range(n):
            if {fl[k], fl[(k + 1) % n]} == set(pair):
                fl.insert(k + 1, f)
                sl.insert(k + 1, sign)
                break
        else:  # pragma: no cover - guarded by t1_blocked_reason
            raise T1Blocked("the bubble beyond the film does not have a corner there")
        loops[bub] = (fl, sl)
    _set_loops(foam, loops)
