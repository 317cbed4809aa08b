"""A pass of T1s at a cost of the films it touches, not of the foam.

``topology._t1_swap`` finds a film's neighbours by scanning every film (``_films_at``) and
rebuilds every bubble's loop after each swap: O(N) a T1, O(N^2) over the Voronoi transient
of a large foam (docs/performance-history.md, "100,000 bubbles"). Here a pass builds, once, a map
from each vertex to the film ends there (``vertex_ends``) and the bubbles' loops with room to
grow (``padded_loops``); each swap then edits both in place (``t1_swap_local``: the points,
segments, masses and sides by ``topology._t1_core``, the same arithmetic as ``_t1_swap``), and
the loops are packed back once at the end (``packed_loops``). The result is ``_t1_swap``'s, bit
for bit, swap after swap: the same neighbours in the same order, the same loops.

``T1Batch`` is the Python side (``protocols.swap_short_films``); ``events.t1_pass`` the kernel's.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from froth.kernel import topology
from froth.mesh.foam import Films, Foam, T1Event
from froth.mesh.geometry import t1_place

# room left in each bubble's loop for the films its T1s of one pass add (one each); a bubble
# that gains more in a pass has the loops laid out again (``t1_swap_local`` returns -1)
SLACK = 4


@njit(cache=True)
def vertex_ends(seg_a, seg_b, film_start, n_points):
    """(P+1,) offsets and (2F,) entries: the film ends at each point, each entry 2 g + k (film
    g, k 0 its start, 1 its end), in film order."""
    F = len(film_start) - 1
    start = np.zeros(n_points + 1, np.int64)
    for g in range(F):
        start[seg_a[film_start[g]] + 1] += 1
        start[seg_b[film_start[g + 1] - 1] + 1] += 1
    for p in range(n_points):
        start[p + 1] += start[p]
    fill = start[:-1].copy()
    ends = np.empty(2 * F, np.int64)
    for g in range(F):
        v = seg_a[film_start[g]]
        ends[fill[v]] = 2 * g
        fill[v] += 1
        v = seg_b[film_start[g + 1] - 1]
        ends[fill[v]] = 2 * g + 1
        fill[v] += 1
    return start, ends


@njit(cache=True)
def films_at(ends_start, ends, v, skip, out):
    """``topology._films_at`` from the map: the films (other than ``skip``) with an end at v,
    ascending, into out (a film with both ends there once); returns how many."""
    lo = ends_start[v]
    hi = ends_start[v + 1]
    found = np.empty(hi - lo, np.int64)
    n = 0
    for i in range(lo, hi):
        g = ends[i] >> 1
        if g == skip:
            continue
        new = True
        for j in range(n):
            if found[j] == g:
                new = False
        if new:
            # kept ascending by insertion (a handful of films; np.sort compiled for 1.2 s of
            # a first run's compile, before its first result)
            j = n
            while j > 0 and found[j - 1] > g:
                found[j] = found[j - 1]
                j -= 1
            found[j] = g
            n += 1
    for j in range(min(n, len(out))):
        out[j] = found[j]
    return n


@njit(cache=True)
def padded_loops(bubble_start, bubble_film, bubble_sign, slack):
    """The bubbles' loops with ``slack`` free places after each: (B+1,) offsets of the places,
    (B,) lengths, the films and signs."""
    nb = len(bubble_start) - 1
    start = np.empty(nb + 1, np.int64)
    n = np.empty(nb, np.int64)
    total = 0
    for b in range(nb):
        start[b] = total
        n[b] = bubble_start[b + 1] - bubble_start[b]
        total += n[b] + slack
    start[nb] = total
    films = np.full(total, -1, np.int64)
    signs = np.zeros(total, np.int64)
    for b in range(nb):
        lo = bubble_start[b]
        for k in range(n[b]):
            films[start[b] + k] = bubble_film[lo + k]
            signs[start[b] + k] = bubble_sign[lo + k]
    return start, n, films, signs


@njit(cache=True)
def packed_loops(lp_start, lp_n, lp_film, lp_sign):
    """``padded_loops`` back: (B+1,) offsets, the films and signs, int64."""
    nb = len(lp_n)
    start = np.empty(nb + 1, np.int64)
    total = 0
    for b in range(nb):
        start[b] = total
        total += lp_n[b]
    start[nb] = total
    films = np.empty(total, np.int64)
    signs = np.empty(total, np.int64)
    for b in range(nb):
        for k in range(lp_n[b]):
            films[start[b] + k] = lp_film[lp_start[b] + k]
            signs[start[b] + k] = lp_sign[lp_start[b] + k]
    return start, films, signs


@njit(cache=True)
def t1_reason_local(seg_a, seg_b, film_start, film_left, film_right, fixed, lp_n, ends_start,
                    ends, f):  # fmt: skip
    """``topology._t1_reason`` from the map and the padded loops' lengths (the same codes)."""
    A = seg_a[film_start[f]]
    B = seg_b[film_start[f + 1] - 1]
    L = film_left[f]
    R = film_right[f]
    code = topology._t1_ends_code(fixed, A, B, L, R)
    if code != 0:
        return code, -1
    for bub in (L, R):
        if lp_n[bub] <= 3:
            return 4, bub
    others = np.empty(4, np.int64)
    if (
        films_at(ends_start, ends, A, f, others[:2]) != 2
        or films_at(ends_start, ends, B, f, others[2:]) != 2
    ):
        return 5, -1
    return topology._t1_others_code(others, film_left, film_right), -1


@njit(cache=True)
def _insert_after(lp_start, lp_n, lp_film, lp_sign, b, g1, g2, f, sign):
    """Film f (sign) into bubble b's loop between its consecutive films g1 and g2 (after the
    first of the pair met, as ``_t1_swap`` does; not at all if they are not consecutive)."""
    lo = lp_start[b]
    m = lp_n[b]
    at = -1
    for k in range(m):
        x = lp_film[lo + k]
        y = lp_film[lo + (k + 1) % m]
        if (x == g1 and y == g2) or (x == g2 and y == g1):
            at = k
            break
    if at < 0:
        return
    for k in range(m - 1, at, -1):
        lp_film[lo + k + 1] = lp_film[lo + k]
        lp_sign[lo + k + 1] = lp_sign[lo + k]
    lp_film[lo + at + 1] = f
    lp_sign[lo + at + 1] = sign
    lp_n[b] = m + 1


@njit(cache=True)
def _remove(lp_start, lp_n, lp_film, lp_sign, b, f):
    """Every entry of film f out of bubble b's loop, the order of the rest kept."""
    lo = lp_start[b]
    j = 0
    for k in range(lp_n[b]):
        if lp_film[lo + k] != f:
            lp_film[lo + j] = lp_film[lo + k]
            lp_sign[lo + j] = lp_sign[lo + k]
            j += 1
    for k in range(j, lp_n[b]):
        lp_film[lo + k] = -1
    lp_n[b] = j


@njit(cache=True)
def _move_end(ends_start, ends, v, old, new):
    """At point v, the film end ``old`` (2 g + k) becomes ``new``."""
    for i in range(ends_start[v], ends_start[v + 1]):
        if ends[i] == old:
            ends[i] = new
            return


@njit(cache=True)
def t1_swap_local(films_in, loops, ends_start, ends, periods, torus, f, l_new):
    """``topology._t1_swap`` of film f on the map and the padded loops, all in place (the
    reason must be 0): ``films_in`` a ``topology.Films``, ``loops`` the padded loops
    (lp_start, lp_n, lp_film, lp_sign). Returns (L, R, T, Bo), or (-1, ...) with nothing
    changed when T's or Bo's loop has no room left (lay the loops out again and call again)."""
    seg_a, seg_b, film_start = films_in.seg_a, films_in.seg_b, films_in.film_start
    film_left, film_right = films_in.film_left, films_in.film_right
    lp_start, lp_n, lp_film, lp_sign = loops
    s_f = film_start[f]
    A = seg_a[s_f]
    B = seg_b[s_f]
    near = np.empty(4, np.int64)
    films_at(ends_start, ends, A, f, near[:2])
    films_at(ends_start, ends, B, f, near[2:])
    L = film_left[f]
    R = film_right[f]
    # T and Bo are the bubbles of the neighbours other than L and R: room checked before
    # anything moves
    for g in near:
        for bub in (film_left[g], film_right[g]):
            if bub != L and bub != R and lp_n[bub] >= lp_start[bub + 1] - lp_start[bub]:
                return -1, -1, -1, -1
    L, R, T, Bo, g_aL, g_aR, g_bL, g_bR, k_aR, k_bL = topology._t1_core(
        films_in, near, periods, torus, f, l_new
    )
    _move_end(ends_start, ends, A, 2 * g_aR + k_aR, 2 * g_bL + k_bL)
    _move_end(ends_start, ends, B, 2 * g_bL + k_bL, 2 * g_aR + k_aR)
    _remove(lp_start, lp_n, lp_film, lp_sign, L, f)
    _remove(lp_start, lp_n, lp_film, lp_sign, R, f)
    _insert_after(lp_start, lp_n, lp_film, lp_sign, T, g_aL, g_aR, f, np.int64(-1))
    _insert_after(lp_start, lp_n, lp_film, lp_sign, Bo, g_bL, g_bR, f, np.int64(1))
    return L, R, T, Bo


class T1Batch:
    """The T1s of one pass on a foam (``protocols.swap_short_films``): ``reason(f)`` and
    ``swap(f, l_new)`` as ``topology.t1_blocked_reason`` and ``topology.t1``, each at the cost
    of the films it touches; ``close()`` (always, also after an error) writes the bubbles'
    loops back. Until then the foam's loops are stale: nothing else may read them. The first
    swap gives the foam fresh copies of its point and segment arrays (as ``topology.t1``
    does each time), so arrays taken from the foam before the pass never change. A foam with
    walls goes through ``topology`` as before (its T1s next to walls: ``wall_t1``)."""

    def __init__(self, foam: Foam) -> None:
        self.foam = foam
        self.local = foam.constraints is None
        self.ready = False
        self.copied = False
        self.swapped = False

    def _setup(self) -> None:
        f = self.foam
        self.ends_start, self.ends = vertex_ends(f.seg_a, f.seg_b, f.film_start, f.n_points)
        self._lay_out()
        self.ready = True

    def _lay_out(self, slack: int | None = None) -> None:
        f = self.foam
        if self.ready:
            self.close()
        slack = SLACK if slack is None else slack
        self.lp = padded_loops(f.bubble_start, f.bubble_film, f.bubble_sign, slack)

    def reason(self, fi: int) -> str | None:
        """Why film fi cannot be swapped now, or None (``topology.t1_blocked_reason``)."""
        if not self.local:
            return topology.t1_blocked_reason(self.foam, fi)
        if not self.ready:
            self._setup()
        f = self.foam
        code, bub = t1_reason_local(
            f.seg_a, f.seg_b, f.film_start, f.film_left, f.film_right, f.fixed, self.lp[1],
            self.ends_start, self.ends, int(fi),
        )  # fmt: skip
        why = topology.T1_REASONS[code]
        return why.format(bub + 1) if why is not None else None

    def swap(self, fi: int, l_new: float) -> T1Event:
        """``topology.t1`` of film fi (raises topology.T1Blocked if it is impossible)."""
        foam = self.foam
        if not self.local:
            return topology.t1(foam, fi, l_new)
        why = self.reason(fi)
        if why is not None:
            raise topology.T1Blocked(why)
        if not self.copied:
            foam.pos, foam.seg_a, foam.seg_b = foam.pos.copy(), foam.seg_a.copy(), foam.seg_b.copy()
            foam.seg_wrap, foam.seg_mass = foam.seg_wrap.copy(), foam.seg_mass.copy()
            foam.film_left, foam.film_right = foam.film_left.copy(), foam.film_right.copy()
            self.copied = True
        torus = foam.periods is not None
        periods = foam.periods if torus else np.zeros((2, 2))
        x, y = t1_place(foam, int(fi))  # where it happens (the log's place), before the swap
        for attempt in range(2):
            films = Films(
                foam.pos, foam.seg_a, foam.seg_b, foam.seg_wrap, foam.seg_mass,
                foam.film_start, foam.film_left, foam.film_right,
            )  # fmt: skip
            L, R, T, Bo = t1_swap_local(
                films, self.lp, self.ends_start, self.ends, periods, torus, int(fi), float(l_new)
            )
            if L >= 0:
                break
            if attempt:  # pragma: no cover - a fresh layout has room for one more
                raise RuntimeError("internal: no room in a freshly laid-out loop")
            self._lay_out(max(SLACK, 1))  # a loop full: packed and laid out with fresh room
        self.swapped = True
        return T1Event(foam.time, foam.strain, int(fi), (int(L), int(R)), (int(T), int(Bo)), x, y)

    def close(self) -> None:
        """The loops back on the foam (if anything was swapped)."""
        if self.ready and self.swapped:
            f = self.foam
            f.bubble_start, f.bubble_film, f.bubble_sign = packed_loops(*self.lp)
            self.swapped = False
