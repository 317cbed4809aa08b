"""Points ordered for locality: the foam's point arrays renumbered so that the kernels'
loops, which run over segments in film order, read and write the point arrays nearly in
sequence (docs/performance-history.md, "Locality and 100,000 bubbles").

The kernels loop over segments (``Foam.film_start``: the segments of a film are contiguous,
the films in id order) and gather and scatter through ``seg_a`` and ``seg_b`` into the point
arrays. Film and bubble ids are what scripts and dumps name (``film[j]``, ``bubble[i]``), so
their order is kept; what is free is the numbering of the points (vertex ids, which
remeshing already renumbers: ``froth.mesh.foam``, "Indices are not identities").
``film_order`` numbers the points in the order the segments first reach them, vertices
first: a film's interior points follow each other, the vertices form one block in the order
their first films reach them.
Measured against a Hilbert curve over the wrapped positions (``hilbert_order``, kept for the
benchmark): with the films in id order, which is not an order in space, the curve scatters
a film's points, and an evaluation costs 1.2-2.8x more (bench/locality.py --compare).

``reorder_points`` applies a permutation to every point-indexed array of the foam;
``keep_order`` re-sorts after a remesh when enough of the points are out of order.
Deterministic: an order is a function of the connectivity and the current numbering
only, and idempotent, so a resumed run reorders where the first run did.
"""

from __future__ import annotations

import numpy as np

from froth.mesh.foam import Foam

BITS = 16  # 2^16 cells a side: far finer than a segment in any foam froth can hold
# keep_order re-sorts when more than this fraction of the steps along films (from one interior
# point to the next) are not to the next index (a remesh's new points go to the end)
DISORDER = 0.25


def fractional(foam: Foam) -> np.ndarray:
    """(P, 2) the points in [0, 1)^2: fractional coordinates of the torus (wrapped), or the
    bounding box of an open foam."""
    pos = np.asarray(foam.pos, dtype=float)
    if len(pos) == 0:
        return np.zeros((0, 2))
    if foam.periods is not None:
        u = pos @ np.linalg.inv(foam.periods)
        return u - np.floor(u)
    lo = pos.min(axis=0)
    span = pos.max(axis=0) - lo
    span[span <= 0] = 1.0
    return np.clip((pos - lo) / span, 0.0, 1.0 - 1e-12)


def hilbert_keys(u: np.ndarray, bits: int = BITS) -> np.ndarray:
    """(P,) int64 distance along the Hilbert curve of order ``bits`` of points ``u`` in
    [0, 1)^2 (the classic xy-to-d walk, vectorised)."""
    n = 1 << bits
    x = np.minimum((u[:, 0] * n).astype(np.int64), n - 1)
    y = np.minimum((u[:, 1] * n).astype(np.int64), n - 1)
    d = np.zeros(len(u), dtype=np.int64)
    s = n >> 1
    while s > 0:
        rx = (x & s) > 0
        ry = (y & s) > 0
        d += s * s * ((3 * rx.astype(np.int64)) ^ ry.astype(np.int64))
        # rotate the quadrant so the sub-curve starts and ends where its parent's does
        turn = ~ry
        flip = turn & rx
        x = np.where(flip, n - 1 - x, x)
        y = np.where(flip, n - 1 - y, y)
        x, y = np.where(turn, y, x), np.where(turn, x, y)
        s >>= 1
    return d


def hilbert_order(foam: Foam) -> np.ndarray:
    """(P,) the permutation (new index -> old index) that puts the points in Hilbert order
    of their wrapped positions, ties in their present order."""
    return np.argsort(hilbert_keys(fractional(foam)), kind="stable")


def first_reached(ends: np.ndarray, n: int) -> np.ndarray:
    """(n,) the permutation (new -> old) numbering points 0..n-1 in the order they first
    occur in ``ends`` (any shape, read row by row); points that never occur go last, in
    their present order."""
    seq = np.asarray(ends, dtype=np.int64).ravel()
    first = np.full(n, len(seq), dtype=np.int64)
    seen, at = np.unique(seq, return_index=True)
    first[seen] = at
    return np.argsort(first, kind="stable")


def number_by_films(film_v: np.ndarray, n: int) -> np.ndarray:
    """(E, 2) the ends of one-segment films renumbered in film order (``first_reached``):
    the generators' vertices, before the foam is built."""
    perm = first_reached(film_v, n)
    inv = np.empty(n, dtype=np.int64)
    inv[perm] = np.arange(n, dtype=np.int64)
    return inv[np.asarray(film_v, dtype=np.int64)]


def film_order(foam: Foam) -> np.ndarray:
    """(P,) the permutation (new index -> old index) numbering the points in the order the
    segments, in film order, first reach them: the vertices first, then the interior
    points (each in that order): the order a remesh leaves, as it appends a film's new
    interior points together, so that a re-sort and a remesh agree. Against the vertices
    interleaved (each where its first film reaches it) the measurements disagree within the
    shared machine's noise (docs/performance-history.md, "The point order")."""
    perm = first_reached(np.stack([foam.seg_a, foam.seg_b], axis=1), foam.n_points)
    return perm[np.argsort(~foam.is_vertex[perm], kind="stable")]


def disorder(foam: Foam) -> float:
    """The fraction of steps along films, from an interior point to the next one, that do
    not go to the next index (0 in film order; each split or merge adds to it). O(S)."""
    a = foam.seg_a
    inner = np.ones(len(a), dtype=bool)  # segment s starts at an interior point
    inner[foam.film_start[:-1]] = False
    pair = inner[1:] & inner[:-1]  # s and s + 1 both start at interior points of one film
    total = int(np.count_nonzero(pair))
    if total == 0:
        return 0.0
    broken = np.count_nonzero(pair & (a[1:] != a[:-1] + 1))
    return float(broken) / total


def reorder_points(foam: Foam, perm: np.ndarray) -> None:
    """Renumber the points in place: new point k is old point ``perm[k]``. Every
    point-indexed array moves with them (positions, flags, the segments' ends, the walls'
    vertex constraints, vertex attributes); segments, films and bubbles keep their order."""
    perm = np.asarray(perm, dtype=np.int64)
    P = foam.n_points
    if perm.shape != (P,):
        raise ValueError(f"a permutation of {P} points, not of shape {perm.shape}")
    inv = np.empty(P, dtype=np.int64)
    inv[perm] = np.arange(P, dtype=np.int64)
    foam.pos = foam.pos[perm]
    foam.fixed = foam.fixed[perm]
    foam.is_vertex = foam.is_vertex[perm]
    foam.seg_a = inv[foam.seg_a]
    foam.seg_b = inv[foam.seg_b]
    if foam.constraints is not None and len(foam.constraints.vertex_con) == P:
        foam.constraints.vertex_con = foam.constraints.vertex_con[perm]
    for (kind, name), values in list(foam.attributes.items()):
        if kind == "vertex" and len(values) == P:
            foam.attributes[(kind, name)] = values[perm]


def order_points(foam: Foam) -> bool:
    """Number the points in film order; False if they already were (nothing changed)."""
    perm = film_order(foam)
    if np.array_equal(perm, np.arange(len(perm))):
        return False
    reorder_points(foam, perm)
    return True


def keep_order(foam: Foam) -> bool:
    """After a topology change: number the points in film order again if ``disorder`` is
    above DISORDER (a remesh appends its new points; a cheap test, a sort when it pays).
    True if the points were renumbered. Scenes with walls keep their numbering (not
    measured with walls, whose point arrays the kernel and wall_t1 also keep)."""
    if foam.constraints is not None or foam.n_points < 2 or disorder(foam) <= DISORDER:
        return False
    return order_points(foam)
