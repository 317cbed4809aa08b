"""Topology changes: remeshing (split/merge), T1 swaps, rewrapping into the box and the
Lees-Edwards reduction of a sheared torus. The only code that renumbers the mesh.

Every operation conserves surfactant mass: splits divide a segment's mass, merges add two,
and a T1 hands the old film's mass to the new one.

The remesh kernels take numba's numpy error model (a float division is not checked for zero,
so their loops vectorise; their results are unchanged). The T1 kernels keep the default: under
the numpy model LLVM fuses their multiply-adds otherwise, which moved a swapped vertex by
4e-16, and they are kept bit for bit the numpy T1 they replaced (the explicit scheme's T1s
with them).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from froth.errors import StabilityError
from froth.kernel.modes import SINGLE_BLOCKED, SINGLE_T1
from froth.kernel.wall_t1 import wall_t1, wall_t1_kind
from froth.mesh.constraints import point_con, snap_all
from froth.mesh.foam import Films, Foam, T1Event
from froth.mesh.geometry import t1_place
from froth.mesh.primitives import seg_vector as _vec

# a segment longer than this many l_max (or of no finite length) is no film's: the foam has
# blown up. The remesh leaves it whole (its piece count would not fit an integer: 1e45 pieces
# once summed to a negative count that sized the new arrays, a numpy error), and
# ``remesh`` refuses it by name (``_films_from_lengths``)
MAX_PIECES = 1 << 20


@njit(cache=True, error_model="numpy")
def _remesh(pos, seg_a, seg_b, seg_wrap, seg_mass, film_start, periods, l_min, l_max, l_curve):
    """The new mesh: each film that needs work has its short segments merged (``_merge_film``)
    and its long ones split (``_split_film``); the others are copied. Returns the points
    (compacted), the old -> new point index (-1: removed), the segment arrays, the film
    starts, the numbers of splits and merges, and the first film with a segment no split can
    make (-1: none; ``MAX_PIECES``)."""
    needs, extra, longest, bad = _films_to_remesh(
        pos, seg_a, seg_b, seg_wrap, film_start, periods, l_min, l_max, l_curve
    )
    out = _remesh_films(
        pos, seg_a, seg_b, seg_wrap, seg_mass, film_start, periods, (l_min, l_max, l_curve),
        (needs, extra, longest),
    )  # fmt: skip
    return out + (bad,)


@njit(cache=True, error_model="numpy")
def _remesh_films(pos, seg_a, seg_b, seg_wrap, seg_mass, film_start, periods, lengths, plan):
    """``_remesh`` of the films ``_films_to_remesh`` found (``plan``: needs, extra, longest),
    at ``lengths`` (l_min, l_max, l_curve)."""
    l_min, l_max, l_curve = lengths
    needs, extra, longest = plan
    P = len(pos)
    S = len(seg_a)
    F = len(film_start) - 1
    if not needs.any():  # nothing to do (the usual case after an RKC call): copies, no rebuild
        return (
            pos.copy(), np.arange(P), seg_a.copy(), seg_b.copy(), seg_wrap.copy(),
            seg_mass.copy(), film_start.copy(), 0, 0,
        )  # fmt: skip
    # (copies element by element here and below: a slice assignment compiles numba's shape
    # check and its message, 3.4-4.7 s of a first run's compile, bench/compile.py)
    newpos = np.empty((P + extra, 2))
    for p in range(P):
        newpos[p, 0] = pos[p, 0]
        newpos[p, 1] = pos[p, 1]
    alive = np.ones(P + extra, dtype=np.bool_)
    np_ = P
    out_a = np.empty(S + extra, dtype=np.int64)
    out_b = np.empty(S + extra, dtype=np.int64)
    out_w = np.empty((S + extra, 2), dtype=np.int64)
    out_m = np.empty(S + extra)
    out_start = np.empty(F + 1, dtype=np.int64)
    ns = np.int64(0)
    n_split = 0
    n_merge = 0
    removed = 0
    cap = longest + extra + 1
    pts = np.empty(cap + 1, dtype=np.int64)
    wx = np.empty(cap, dtype=np.int64)
    wy = np.empty(cap, dtype=np.int64)
    ms = np.empty(cap)
    f = 0
    while f < F:
        if not needs[f]:
            # a run of films that need nothing: copied as one block
            g = f
            while g < F and not needs[g]:
                out_start[g] = ns + film_start[g] - film_start[f]
                g += 1
            for s in range(film_start[f], film_start[g]):
                out_a[ns] = seg_a[s]
                out_b[ns] = seg_b[s]
                out_w[ns, 0] = seg_wrap[s, 0]
                out_w[ns, 1] = seg_wrap[s, 1]
                out_m[ns] = seg_mass[s]
                ns += 1
            f = g
            continue
        out_start[f] = ns
        lo = film_start[f]
        n = film_start[f + 1] - lo
        for j in range(n):
            pts[j] = seg_a[lo + j]
            wx[j] = seg_wrap[lo + j, 0]
            wy[j] = seg_wrap[lo + j, 1]
            ms[j] = seg_mass[lo + j]
        pts[n] = seg_b[lo + n - 1]
        n0 = n
        n, merged = _merge_film(newpos, alive, pts, wx, wy, ms, n, periods, l_min, l_max, l_curve)
        n_merge += merged
        removed += n0 - n
        ns, np_, split = _split_film(
            newpos, pts, wx, wy, ms, n, periods, l_max, l_curve, (out_a, out_b, out_w, out_m),
            ns, np_,
        )  # fmt: skip
        n_split += split
        f += 1
    out_start[F] = ns
    if removed == 0:  # splits only: the new points follow the old ones, none renumbered
        final_pos, newidx = newpos[:np_], np.arange(np_)
    else:
        final_pos, newidx = _compact(newpos, alive, np_, out_a, out_b, ns)
    return (
        final_pos,
        newidx,
        out_a[:ns],
        out_b[:ns],
        out_w[:ns],
        out_m[:ns],
        out_start,
        n_split,
        n_merge,
    )


@njit(cache=True, error_model="numpy")
def _films_to_remesh(pos, seg_a, seg_b, seg_wrap, film_start, periods, l_min, l_max, l_curve):
    """Which films need work, an upper bound on the points their splits add, the longest
    film's segment count, and the first film with a segment no split can make (-1: none)."""
    ln = np.empty(len(seg_a))
    for s in range(len(seg_a)):
        x, y = _vec(pos, seg_a[s], seg_b[s], seg_wrap[s, 0], seg_wrap[s, 1], periods)
        ln[s] = np.sqrt(x * x + y * y)
    return _films_from_lengths(film_start, ln, l_min, l_max, l_curve, np.bool_(False))


@njit(cache=True, error_model="numpy")
def _films_from_lengths(film_start, ln, l_min, l_max, l_curve, margin):
    """``_films_to_remesh`` from the segment lengths ``ln``: a film needs work if a segment
    is longer than l_max (split), shorter than l_min in a film of several (merged), or it is
    one segment longer than l_curve (split in two). margin: the bound on the new points
    counts one more for every segment of a film that needs work (for lengths computed
    elsewhere, which may differ from ``_split_film``'s in the last bit: the bound sizes the
    new arrays). A segment of no finite length, or longer than MAX_PIECES l_max, is left
    whole (as ``_split_film`` leaves it) and its film is returned as ``bad`` (the first such,
    -1 if none), so that the bound stays a count."""
    F = len(film_start) - 1
    extra = 0
    needs = np.zeros(F, dtype=np.bool_)
    longest = 1
    bad = -1
    for f in range(F):
        lo = film_start[f]
        hi = film_start[f + 1]
        if hi - lo > longest:
            longest = hi - lo
        for s in range(lo, hi):
            l = ln[s]
            if not l <= l_max * MAX_PIECES:  # (NaN too)
                if bad < 0:
                    bad = f
            elif l > l_max:
                extra += int(np.ceil(l / l_max)) - 1
                needs[f] = True
            elif l < l_min and hi - lo > 1:
                needs[f] = True
            elif hi - lo == 1 and l > l_curve:
                extra += 1
                needs[f] = True
        if margin and needs[f]:
            extra += hi - lo
    return needs, extra, longest, bad


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def _split_film(newpos, pts, wx, wy, ms, n, periods, l_max, l_curve, out, ns, np_):
    """Split one film's segments longer than l_max (a one-segment film longer than l_curve
    in two), writing the segments to ``out`` (their ends, wraps and masses) from ``ns`` and
    new points to ``newpos`` from ``np_``. Returns the next ``ns`` and ``np_`` and the number
    of splits."""
    out_a, out_b, out_w, out_m = out
    n_split = 0
    for j in range(n):
        a = pts[j]
        b = pts[j + 1]
        x, y = _vec(newpos, a, b, wx[j], wy[j], periods)
        l = np.sqrt(x * x + y * y)
        k = 1
        if l_max < l <= l_max * MAX_PIECES:  # (a longer one, or NaN, is left whole)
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


@njit(cache=True, error_model="numpy")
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
            q = newidx[p]  # (element by element: a row view a point cost ~10x the copy)
            final_pos[q, 0] = newpos[p, 0]
            final_pos[q, 1] = newpos[p, 1]
    for s in range(ns):
        out_a[s] = newidx[out_a[s]]
        out_b[s] = newidx[out_b[s]]
    return final_pos, newidx


def remesh(foam: Foam, l_min: float, l_max: float, l_curve: float = np.inf) -> tuple[int, int]:
    """Split segments longer than l_max and merge those shorter than l_min (inside films of
    several segments), in place; a one-segment film longer than l_curve is split in two so it
    can curve. Returns (splits, merges)."""
    periods = foam.periods if foam.periods is not None else np.zeros((2, 2))
    pos, newidx, a, b, w, m, start, n_split, n_merge, bad = _remesh(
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
    if bad >= 0:  # (the foam is left as it was)
        raise _blown_up(foam, int(bad), l_max)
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
    if foam.constraints is not None:  # a vertex keeps its curves; new points onto theirs
        c = foam.constraints
        vcon = np.full((new_n, 2), -1, np.int64)
        vcon[newidx[old]] = c.vertex_con[old]
        c.vertex_con = vcon
        point = point_con(vcon, c.film_con, is_vertex, a, b, start)
        code, val = c.program(foam.time)
        snap_all(point, code, val, c.par, foam.pos)
    return int(n_split), int(n_merge)


def _blown_up(foam: Foam, f: int, l_max: float) -> StabilityError:
    """The remesh's refusal of film f, whose longest segment (of no finite length, or more
    than MAX_PIECES l_max) no split can make: the points have run away."""
    lo, hi = int(foam.film_start[f]), int(foam.film_start[f + 1])
    longest = float(np.max(segment_lengths(foam, np.arange(lo, hi))))
    reach = float(np.max(np.abs(foam.pos))) if foam.n_points else 0.0
    return StabilityError(
        f"the remesh cannot split film {f + 1}: a segment of it is {longest:.3g} long "
        f"(l_max = {l_max:g}), more than {MAX_PIECES} segments' worth; the foam has blown up "
        f"(its points reach {reach:.3g} from the origin)",
        hint="a smaller `set accuracy` or dt, or a bubble whose target area its films cannot "
        "enclose (a lens on a wall: docs/scenes.md); the last good state is dumped",
    )


def held_points(foam: Foam) -> np.ndarray:
    """(P,) the points a plain T1 may not move: fixed ones, and those on a wall (a film that
    ends on a wall has its own T1s: ``froth.kernel.wall_t1``)."""
    if foam.constraints is None:
        return foam.fixed
    return foam.fixed | (foam.constraints.vertex_con[:, 0] >= 0)


def wall_t1_codes(foam: Foam, single: np.ndarray) -> np.ndarray:
    """``single`` (per film: SINGLE_T1 a one-segment film that may T1) with the films next to
    walls that cannot (``wall_t1_kind``) set to SINGLE_BLOCKED."""
    out = single.copy()
    if foam.constraints is None:
        return out
    held = foam.constraints.vertex_con[:, 0] >= 0
    a, b = foam.film_vertices()
    for f in np.flatnonzero((single == SINGLE_T1) & (held[a] | held[b])):
        if wall_t1_kind(foam, int(f))[0] is None:
            out[f] = SINGLE_BLOCKED
    return out


def collapse_film(foam: Foam, f: int) -> int:
    """Make film ``f`` one straight segment between its two end vertices, in place: its
    interior points are removed, the new segment's wrap is the sum of the old ones' (the
    same ends, the same crossing of the box) and its surfactant mass their sum, exactly
    (the masses are added, no length enters). Other films, bubbles and the film's own id are
    untouched; points after the removed ones move down. Returns how many segments went."""
    s0, s1 = int(foam.film_start[f]), int(foam.film_start[f + 1])
    n = s1 - s0
    if n <= 1:
        return 0
    interior = foam.seg_b[s0 : s1 - 1].copy()  # the points between the film's segments
    mass = float(np.sum(foam.seg_mass[s0:s1]))
    wrap = foam.seg_wrap[s0:s1].sum(axis=0)
    a, b = int(foam.seg_a[s0]), int(foam.seg_b[s1 - 1])
    keep_seg = np.ones(foam.n_segments, dtype=bool)
    keep_seg[s0 + 1 : s1] = False
    seg_a, seg_b = foam.seg_a.copy(), foam.seg_b.copy()
    seg_wrap, seg_mass = foam.seg_wrap.copy(), foam.seg_mass.copy()
    seg_b[s0], seg_wrap[s0], seg_mass[s0] = b, wrap, mass
    seg_a[s0] = a
    keep_pt = np.ones(foam.n_points, dtype=bool)
    keep_pt[interior] = False
    newidx = np.cumsum(keep_pt) - 1
    foam.pos = foam.pos[keep_pt]
    foam.fixed = foam.fixed[keep_pt]
    foam.is_vertex = foam.is_vertex[keep_pt]
    foam.seg_a = newidx[seg_a[keep_seg]].astype(foam.seg_a.dtype)
    foam.seg_b = newidx[seg_b[keep_seg]].astype(foam.seg_b.dtype)
    foam.seg_wrap = seg_wrap[keep_seg]
    foam.seg_mass = seg_mass[keep_seg]
    start = foam.film_start.copy()
    start[f + 1 :] -= n - 1
    foam.film_start = start
    return n - 1


# ----------------------------------------------------------------------------- wraps
def rewrap(foam: Foam) -> None:
    """Move every point into the primary cell (fractional coordinates in [0, 1)), adjusting
    the wraps of its segments so that no segment vector changes."""
    if foam.periods is None:
        return
    frac = np.linalg.solve(foam.periods.T, foam.pos.T).T
    shift = np.floor(frac).astype(np.int64)
    if foam.constraints is not None:
        shift[:, 1] = 0  # a channel: periodic along x only (its walls lie inside the box)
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


# why a T1 is impossible: _t1_reason's codes (0: possible) and what t1_blocked_reason says
T1_REASONS = (
    None,
    "the film ends at a fixed vertex",
    "the film is a loop",
    "the film does not separate two different bubbles",
    "bubble {} would be left with fewer than three sides",
    "a vertex of the film does not have three films",
    "the neighbouring films are not distinct",
    "the four bubbles around the film are not distinct",
)


@njit(cache=True)
def _films_at(seg_a, seg_b, film_start, v, skip, out):
    """Films (other than ``skip``) with an end at vertex v, ascending, into out (a film with
    both ends there once); returns how many (those beyond len(out) counted, not stored)."""
    n = 0
    for g in range(len(film_start) - 1):
        if g != skip and (seg_a[film_start[g]] == v or seg_b[film_start[g + 1] - 1] == v):
            if n < len(out):
                out[n] = g
            n += 1
    return n


@njit(cache=True)
def _t1_reason(seg_a, seg_b, film_start, film_left, film_right, fixed, bubble_start, f):
    """(code, bubble): why film f cannot be swapped (T1_REASONS; 0: it can), the bubble the
    reason names (-1: none)."""
    A = seg_a[film_start[f]]
    B = seg_b[film_start[f + 1] - 1]
    L = film_left[f]
    R = film_right[f]
    code = _t1_ends_code(fixed, A, B, L, R)
    if code != 0:
        return code, -1
    for bub in (L, R):
        if bubble_start[bub + 1] - bubble_start[bub] <= 3:
            return 4, bub
    others = np.empty(4, np.int64)
    if (
        _films_at(seg_a, seg_b, film_start, A, f, others[:2]) != 2
        or _films_at(seg_a, seg_b, film_start, B, f, others[2:]) != 2
    ):
        return 5, -1
    return _t1_others_code(others, film_left, film_right), -1


@njit(cache=True)
def _t1_ends_code(fixed, A, B, L, R):
    """Codes 1-3 of T1_REASONS from the film's end vertices A, B and its bubbles L, R (0: none
    applies): ``_t1_reason``'s and ``t1_batch.t1_reason_local``'s first checks."""
    if fixed[A] or fixed[B]:
        return 1
    if A == B:
        return 2
    if L < 0 or R < 0 or L == R:
        return 3
    return 0


@njit(cache=True)
def _t1_others_code(others, film_left, film_right):
    """Codes 6-7 of T1_REASONS from the four other films at the film's two ends (0: none
    applies): they must be four films, and their sides four distinct bubbles."""
    for i in range(4):
        for j in range(i):
            if others[i] == others[j]:
                return 6
    sides = np.empty(8, np.int64)
    for i in range(4):
        sides[2 * i] = film_left[others[i]]
        sides[2 * i + 1] = film_right[others[i]]
    distinct = 0
    for i in range(8):
        new = True
        for j in range(i):
            if sides[j] == sides[i]:
                new = False
        if new:
            distinct += 1
    if distinct != 4:
        return 7
    return 0


def t1_blocked_reason(foam: Foam, f: int) -> str | None:
    """Why film f cannot be swapped, or None if it can (next to a wall: ``wall_t1``)."""
    if foam.constraints is not None:
        kind, why = wall_t1_kind(foam, int(f))
        if kind is not None or why is not None:
            return why
    code, bub = _t1_reason(
        foam.seg_a, foam.seg_b, foam.film_start, foam.film_left, foam.film_right,
        held_points(foam), foam.bubble_start, int(f),
    )  # fmt: skip
    reason = T1_REASONS[code]
    return reason.format(bub + 1) if reason is not None else None  # 1-based, as bubble[i]


def segment_lengths(foam: Foam, segs) -> np.ndarray:
    """Lengths of just the segments ``segs`` (an index array), without the whole mesh's."""
    segs = np.asarray(segs, dtype=np.int64)
    d = foam.pos[foam.seg_b[segs]] - foam.pos[foam.seg_a[segs]]
    if foam.periods is not None:
        d = d + foam.seg_wrap[segs] @ foam.periods
    return np.hypot(d[:, 0], d[:, 1])


@njit(cache=True)
def _vector(pos, seg_a, seg_b, seg_wrap, periods, s):
    """Segment s's vector, (pos[b] - pos[a]) + wrap @ periods: associated as the numpy T1
    computed it (primitives.seg_vector adds the wraps' terms one by one), so the swap is that
    T1's bit for bit."""
    a = seg_a[s]
    b = seg_b[s]
    w0 = seg_wrap[s, 0]
    w1 = seg_wrap[s, 1]
    return (
        (pos[b, 0] - pos[a, 0]) + (w0 * periods[0, 0] + w1 * periods[1, 0]),
        (pos[b, 1] - pos[a, 1]) + (w0 * periods[0, 1] + w1 * periods[1, 1]),
    )


@njit(cache=True)
def _lattice_wrap(dx, dy, rx, ry, periods):
    """Integer wrap w with raw + w @ periods == desired (to rounding), (dx, dy) the desired
    vector, (rx, ry) the raw one: the 2 x 2 system periods^T w = desired - raw by its inverse."""
    a, b = periods[0, 0], periods[0, 1]
    c, d = periods[1, 0], periods[1, 1]
    ex = dx - rx
    ey = dy - ry
    det = a * d - b * c
    return np.rint((d * ex - c * ey) / det), np.rint((a * ey - b * ex) / det)


@njit(cache=True)
def _t1_swap(films_in, bubble_start, bubble_film, bubble_sign, periods, torus, f, l_new):
    """Swap the one-segment film f (A -> B, bubble L on its left, R on its right), in place
    on the point, segment and film arrays ``films_in`` (a ``Films``; t1_blocked_reason must
    have found it possible).

    The bubbles T (beyond A) and Bo (beyond B) come to share a new film of length l_new,
    perpendicular to the old one at its midpoint; L and R stop touching. Vertex A becomes the
    new vertex on L's side (joining the films of A and B that border L), vertex B the one on
    R's side: of the end segments at A and B, the one at A bordering L stays on A, the one at
    B bordering L moves to A, the one at A bordering R moves to B, the one at B bordering R
    stays on B, each keeping its far end, its wrap recomputed. The new film reuses the old
    film's segment; the surfactant of the five segments involved (the old film and the four
    end segments) is shared among them at one concentration, in proportion to their new
    lengths (the last takes the rounding), so a new film born longer than the old one does
    not start nearly bare (gamma >> 1). Film f leaves the loops of L and R and joins T's
    (between the films at A, sign -1) and Bo's (between those at B, +1). Returns (L, R, T,
    Bo) and the new bubble arrays (bubble_start, bubble_film, bubble_sign)."""
    seg_a, seg_b, film_start = films_in.seg_a, films_in.seg_b, films_in.film_start
    s_f = film_start[f]
    near = np.empty(4, np.int64)
    _films_at(seg_a, seg_b, film_start, seg_a[s_f], f, near[:2])
    _films_at(seg_a, seg_b, film_start, seg_b[s_f], f, near[2:])
    L, R, T, Bo, g_aL, g_aR, g_bL, g_bR, _, _ = _t1_core(films_in, near, periods, torus, f, l_new)
    # the loops: f leaves L's and R's, joins T's between aL's and aR's films (sign -1) and
    # Bo's between bL's and bR's (+1)
    nb = len(bubble_start) - 1
    start = np.empty(nb + 1, np.int64)
    films = np.empty(len(bubble_film), np.int64)
    signs = np.empty(len(bubble_sign), np.int64)
    j = 0
    for b in range(nb):
        start[b] = j
        lo = bubble_start[b]
        hi = bubble_start[b + 1]
        if b == T or b == Bo:
            g1 = g_aL if b == T else g_bL
            g2 = g_aR if b == T else g_bR
            sign = -1 if b == T else 1
            m = hi - lo
            at = -1
            for k in range(m):
                x = bubble_film[lo + k]
                y = bubble_film[lo + (k + 1) % m]
                if (x == g1 and y == g2) or (x == g2 and y == g1):
                    at = k
                    break
            for k in range(m):
                films[j] = bubble_film[lo + k]
                signs[j] = bubble_sign[lo + k]
                j += 1
                if k == at:
                    films[j] = f
                    signs[j] = sign
                    j += 1
        else:
            for k in range(lo, hi):
                if (b == L or b == R) and bubble_film[k] == f:
                    continue
                films[j] = bubble_film[k]
                signs[j] = bubble_sign[k]
                j += 1
    start[nb] = j
    return L, R, T, Bo, start, films, signs


@njit(cache=True)
def _t1_core(films_in, near, periods, torus, f, l_new):
    """``_t1_swap`` but for the bubbles' loops: the points, segments, masses and the film's
    sides swapped in place, ``near`` the four neighbouring films (those at A, then those at B,
    as ``_films_at`` gives them; sorted here). Returns (L, R, T, Bo, the films of the corners
    aL, aR, bL, bR, and which end of its film (0: the start, 1: the end) the segment of aR
    and of bL moved: aR's from A to B, bL's from B to A)."""
    pos, seg_a, seg_b, seg_wrap, seg_mass, film_start, film_left, film_right = films_in
    s_f = film_start[f]
    A = seg_a[s_f]
    B = seg_b[s_f]
    L = film_left[f]
    R = film_right[f]
    # the end segments at A and B of the four neighbouring films, in film order: (film,
    # segment, starts at the vertex, vertex)
    for i in range(1, len(near)):  # (insertion: four films; ndarray.sort compiled numba's
        g = near[i]  # quicksort, 0.9 s of a first run's compile before its first result)
        j = i
        while j > 0 and near[j - 1] > g:
            near[j] = near[j - 1]
            j -= 1
        near[j] = g
    e_g = np.empty(8, np.int64)
    e_s = np.empty(8, np.int64)
    e_start = np.empty(8, np.bool_)
    e_v = np.empty(8, np.int64)
    n = 0
    for g in near:
        s0 = film_start[g]
        s1 = film_start[g + 1] - 1
        for k in range(2):
            s = s0 if k == 0 else s1
            v = seg_a[s] if k == 0 else seg_b[s]
            if v == A or v == B:
                e_g[n] = g
                e_s[n] = s
                e_start[n] = k == 0
                e_v[n] = v
                n += 1
    corner = np.full(4, -1, np.int64)  # aL, aR, bL, bR: indices into the ends
    for i in range(n):
        g = e_g[i]
        for k in range(4):
            v = A if k < 2 else B
            bub = L if k % 2 == 0 else R
            if corner[k] < 0 and e_v[i] == v and (film_left[g] == bub or film_right[g] == bub):
                corner[k] = i
    aL, aR, bL, bR = corner[0], corner[1], corner[2], corner[3]
    T = film_left[e_g[aL]] if film_left[e_g[aL]] != L else film_right[e_g[aL]]
    Bo = film_left[e_g[bL]] if film_left[e_g[bL]] != L else film_right[e_g[bL]]
    # geometry: the far end of each end segment, unwrapped in A's frame
    dfx, dfy = _vector(pos, seg_a, seg_b, seg_wrap, periods, s_f)
    pax = pos[A, 0]
    pay = pos[A, 1]
    far = np.empty((4, 2))
    for k in range(4):
        i = corner[k]
        ex, ey = _vector(pos, seg_a, seg_b, seg_wrap, periods, e_s[i])
        bx = pax if e_v[i] == A else pax + dfx
        by = pay if e_v[i] == A else pay + dfy
        far[k, 0] = bx + (ex if e_start[i] else -ex)
        far[k, 1] = by + (ey if e_start[i] else -ey)
    cx = pax + 0.5 * dfx
    cy = pay + 0.5 * dfy
    norm = np.hypot(dfx, dfy)
    nx = -dfy / norm
    ny = dfx / norm
    half = 0.5 * l_new
    pos[A, 0] = cx + half * nx  # on L's side
    pos[A, 1] = cy + half * ny
    pos[B, 0] = cx - half * nx  # on R's side
    pos[B, 1] = cy - half * ny
    for k in (0, 2, 1, 3):  # aL and bL to A, aR and bR to B
        i = corner[k]
        s = e_s[i]
        v = A if k % 2 == 0 else B
        if e_start[i]:
            seg_a[s] = v
            dx = far[k, 0] - pos[v, 0]
            dy = far[k, 1] - pos[v, 1]
            rx = pos[seg_b[s], 0] - pos[v, 0]
            ry = pos[seg_b[s], 1] - pos[v, 1]
        else:
            seg_b[s] = v
            dx = pos[v, 0] - far[k, 0]
            dy = pos[v, 1] - far[k, 1]
            rx = pos[v, 0] - pos[seg_a[s], 0]
            ry = pos[v, 1] - pos[seg_a[s], 1]
        if torus:
            w0, w1 = _lattice_wrap(dx, dy, rx, ry, periods)
            seg_wrap[s, 0] = int(w0)
            seg_wrap[s, 1] = int(w1)
    seg_a[s_f] = A
    seg_b[s_f] = B
    seg_wrap[s_f, 0] = 0
    seg_wrap[s_f, 1] = 0
    # surfactant: one concentration over the five segments
    inv = np.empty(5, np.int64)
    inv[0] = s_f
    for k in range(4):
        inv[k + 1] = e_s[corner[k]]
    lens = np.empty(5)
    m_total = 0.0
    l_total = 0.0
    for k in range(5):
        ex, ey = _vector(pos, seg_a, seg_b, seg_wrap, periods, inv[k])
        lens[k] = np.hypot(ex, ey)
        m_total += seg_mass[inv[k]]
        l_total += lens[k]
    rest = 0.0
    for k in range(4):
        share = m_total * lens[k] / l_total
        seg_mass[inv[k]] = share
        rest += share
    seg_mass[inv[4]] = m_total - rest
    film_left[f] = Bo
    film_right[f] = T
    k_aR = 0 if e_start[aR] else 1
    k_bL = 0 if e_start[bL] else 1
    return L, R, T, Bo, e_g[aL], e_g[aR], e_g[bL], e_g[bR], k_aR, k_bL


def t1(foam: Foam, f: int, l_new: float) -> T1Event:
    """Swap the one-segment film f (``_t1_swap``), new arrays on the foam; raises T1Blocked
    if the T1 is impossible."""
    reason = t1_blocked_reason(foam, f)
    if reason is not None:
        raise T1Blocked(reason)
    x, y = t1_place(foam, int(f))  # where it happens (the log's place), before the swap
    if foam.constraints is not None and wall_t1_kind(foam, int(f))[0] is not None:
        L, R, T, Bo, start, films, signs = wall_t1(
            foam, int(f), float(l_new), _t1_swap, collapse_film
        )
        foam.bubble_start, foam.bubble_film, foam.bubble_sign = start, films, signs
        return T1Event(foam.time, foam.strain, int(f), (int(L), int(R)), (int(T), int(Bo)), x, y)
    torus = foam.periods is not None
    periods = foam.periods if torus else np.zeros((2, 2))
    pos, seg_a, seg_b = foam.pos.copy(), foam.seg_a.copy(), foam.seg_b.copy()
    seg_wrap, seg_mass = foam.seg_wrap.copy(), foam.seg_mass.copy()
    left, right = foam.film_left.copy(), foam.film_right.copy()
    L, R, T, Bo, start, films, signs = _t1_swap(
        Films(pos, seg_a, seg_b, seg_wrap, seg_mass, foam.film_start, left, right),
        foam.bubble_start, foam.bubble_film, foam.bubble_sign, periods, torus, int(f),
        float(l_new),
    )  # fmt: skip
    foam.pos, foam.seg_a, foam.seg_b, foam.seg_wrap, foam.seg_mass = (
        pos,
        seg_a,
        seg_b,
        seg_wrap,
        seg_mass,
    )
    foam.film_left, foam.film_right = left, right
    foam.bubble_start, foam.bubble_film, foam.bubble_sign = start, films, signs
    return T1Event(
        time=foam.time,
        strain=foam.strain,
        film=int(f),
        lost=(int(L), int(R)),
        gained=(int(T), int(Bo)),
        x=x,
        y=y,
    )
