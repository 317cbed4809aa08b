"""Foam generators: periodic Voronoi foams (with Lloyd smoothing to a target mu2) and honeycombs.

Both return ``(foam, report)``: a checked :class:`froth.mesh.foam.Foam` on a rectangular torus whose
films are single straight segments (surfactant mass = length, Gamma = 1), and a dict of what
was generated. See ``docs/generators.md``.

The Voronoi topology is built combinatorially from the periodic Delaunay triangulation: a
Voronoi vertex is a Delaunay triangle of generators and a film is a Delaunay edge, both
identified modulo lattice translations by integer labels (generator index, image offset), never
by comparing float coordinates. Integer labels are packed into int64 "member codes"
``g * K**2 + (ox + H) * K + (oy + H)`` whose numeric order is the lexicographic order of
``(g, ox, oy)``.
"""

from __future__ import annotations

import math

import numpy as np

from froth.errors import FrothError, FrothInterrupted
from froth.mesh import geometry, order
from froth.mesh.build import EdgeSpec, FaceSpec, VertexSpec, build_foam
from froth.mesh.foam import Foam
from froth.mesh.geometry import bubble_areas


# scipy.spatial where it is first used (0.2–0.3 s to import: a run that generates no foam
# does not wait for it)
def Delaunay(*args, **kwargs):
    from scipy.spatial import Delaunay as made

    return made(*args, **kwargs)


def cKDTree(*args, **kwargs):
    from scipy.spatial import cKDTree as made

    return made(*args, **kwargs)


MU2_TOL = 5e-4  # the mu2 target is met to this absolute tolerance
MAX_LLOYD = 1000  # full Lloyd steps allowed while chasing a mu2 target
AREA_RTOL = 1e-9  # generated bubble areas must tile the box to this relative precision
HONEYCOMB_ANGLES = "0, 30, 60, 90, ... (multiples of 30 degrees)"

_K = 1024  # member-code radix for image offsets
_H = _K // 2  # offsets are stored shifted by _H, so |offset| < _H


# --------------------------------------------------------------------- member codes
def _code(g, ox, oy):
    return (np.asarray(g, dtype=np.int64) * _K + (np.asarray(ox) + _H)) * _K + (np.asarray(oy) + _H)


def _decode(code):
    code = np.asarray(code, dtype=np.int64)
    return code // (_K * _K), (code // _K) % _K - _H, code % _K - _H


def _lexless(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(M,) row-wise a < b in lexicographic order, for (M, k) int arrays."""
    less = np.zeros(len(a), dtype=bool)
    equal = np.ones(len(a), dtype=bool)
    for j in range(a.shape[1]):
        less |= equal & (a[:, j] < b[:, j])
        equal &= a[:, j] == b[:, j]
    return less


def _unique_rows(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """np.unique(a, axis=0, return_inverse=True, return_counts=True) for an (M, k) int array:
    the distinct rows in lexicographic order, each row's index among them, and their counts
    (by one lexsort: numpy's row-wise unique sorts a structured view, 6x slower at 10^5 rows)."""
    o = np.lexsort(a.T[::-1])
    s = a[o]
    new = np.ones(len(a), dtype=bool)
    new[1:] = np.any(s[1:] != s[:-1], axis=1)
    inverse = np.empty(len(a), dtype=np.int64)
    inverse[o] = np.cumsum(new) - 1
    counts = np.diff(np.append(np.flatnonzero(new), len(a)))
    return s[new], inverse, counts


def _unit(xy: np.ndarray) -> np.ndarray:
    """(M, 2) points scaled into [0, 1)^2 by their bounding box (for hilbert_keys)."""
    lo = xy.min(axis=0)
    span = np.maximum(xy.max(axis=0) - lo, 1e-300) * (1.0 + 1e-9)
    return (xy - lo) / span


# --------------------------------------------------------------------- tessellation
class _Tessellation:
    """The periodic Voronoi diagram of generators ``points`` (n, 2) in the box [0, Lx) x [0, Ly).

    vertex_key (V, 3) member codes of each Voronoi vertex's Delaunay triangle (canonical: one
    member has offset (0, 0)); vertex_pos (V, 2) circumcentres, wrapped into the box.
    film_v (E, 2) start and end vertex; film_wrap (E, 2) lattice periods crossed;
    film_left / film_right (E,) the generator on each side; film_member (E, 2) codes of the
    Delaunay edge (right generator first) in the film's own frame; film_u (E, 2, 2) the
    lattice offset of each end vertex's frame relative to the film's frame.
    """

    def __init__(self, points: np.ndarray, box: tuple[float, float]):
        self.points = points
        self.box = np.array(box, dtype=float)
        self.n = len(points)
        self._triangulate()
        self._films()

    # Delaunay of the generators plus every image inside a margin around the box, enlarging
    # the margin until every triangle touching the primary box provably belongs to the
    # periodic triangulation: its circumdisc lies inside the region where all images are
    # present, so it is empty of generators in the infinite periodic plane.
    def _triangulate(self):
        n, L = self.n, self.box
        margin = 4.0 * math.sqrt(L[0] * L[1] / n)
        while True:
            k = np.ceil(margin / L).astype(int)
            ix, iy = np.meshgrid(
                np.arange(-k[0], k[0] + 1), np.arange(-k[1], k[1] + 1), indexing="ij"
            )
            offsets = np.stack([ix.ravel(), iy.ravel()], axis=1)  # (I, 2)
            if np.abs(offsets).max() * 4 + 2 >= _H:
                raise FrothError("voronoi: could not triangulate the periodic generators")
            xy = self.points[None, :, :] + (offsets * L)[:, None, :]  # (I, n, 2)
            g = np.broadcast_to(np.arange(n), (len(offsets), n))
            off = np.broadcast_to(offsets[:, None, :], (len(offsets), n, 2))
            keep = np.all((xy >= -margin) & (xy <= L + margin), axis=2)
            xy, g, off = xy[keep], g[keep], off[keep]
            # (in Hilbert order: qhull is faster on points that come in space order; the
            # triangulation of points in general position is the same whatever the order)
            along = np.argsort(order.hilbert_keys(_unit(xy)), kind="stable")
            tri = along[Delaunay(xy[along]).simplices]
            central = np.any(np.all(off[tri] == 0, axis=2), axis=1)
            tri = tri[central]
            cc, radius = _circumcircles(xy[tri])
            lo, hi = cc - radius[:, None], cc + radius[:, None]
            if np.all(lo >= -margin) and np.all(hi <= L + margin):
                break
            margin *= 2.0
        gt, ox, oy = g[tri], off[tri][..., 0], off[tri][..., 1]
        # canonical form: translate each member in turn to offset (0, 0), keep the smallest
        best = None
        for a in range(3):
            cand = np.sort(_code(gt, ox - ox[:, a : a + 1], oy - oy[:, a : a + 1]), axis=1)
            best = cand if best is None else np.where(_lexless(cand, best)[:, None], cand, best)
        keys = _unique_rows(best)[0]
        # orient every triangle counter-clockwise, from the coordinates of its canonical image
        kg, kx, ky = _decode(keys)
        corners = self.points[kg] + np.stack([kx * L[0], ky * L[1]], axis=-1)
        d1, d2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
        cw = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] < 0
        keys[cw] = keys[cw][:, [0, 2, 1]]
        corners[cw] = corners[cw][:, [0, 2, 1]]
        cc, _ = _circumcircles(corners)
        shift = np.floor(cc / L).astype(np.int64)  # wrap each vertex into the box
        self.vertex_key = keys
        self.vertex_shift = shift
        self.vertex_pos = cc - shift * L

    def _films(self):
        keys, shift = self.vertex_key, self.vertex_shift
        V = len(keys)
        g, ox, oy = _decode(keys)
        ox, oy = ox - shift[:, :1], oy - shift[:, 1:]  # members in each vertex's own frame
        rows = []
        for i in range(3):
            j = (i + 1) % 3
            # directed Delaunay edge a -> b of the counter-clockwise triangle
            ga, gb = g[:, i], g[:, j]
            oa = np.stack([ox[:, i], oy[:, i]], axis=1)
            ob = np.stack([ox[:, j], oy[:, j]], axis=1)
            rows.append((ga, gb, oa, ob))
        ga = np.concatenate([r[0] for r in rows])
        gb = np.concatenate([r[1] for r in rows])
        oa = np.concatenate([r[2] for r in rows])
        ob = np.concatenate([r[3] for r in rows])
        vert = np.tile(np.arange(V), 3)
        # canonical undirected edge: anchor either end at offset (0, 0), keep the smaller pair
        a0, b_rel = _code(ga, 0, 0), _code(gb, *(ob - oa).T)
        b0, a_rel = _code(gb, 0, 0), _code(ga, *(oa - ob).T)
        cand_a = np.stack([np.minimum(a0, b_rel), np.maximum(a0, b_rel)], axis=1)
        cand_b = np.stack([np.minimum(b0, a_rel), np.maximum(b0, a_rel)], axis=1)
        use_b = _lexless(cand_b, cand_a)
        pair = np.where(use_b[:, None], cand_b, cand_a)
        u = np.where(use_b[:, None], ob, oa)  # the anchor's offset in the vertex frame
        start = np.where(use_b, a_rel, a0)  # code of a in the edge frame
        forward = start == pair[:, 0]  # the triangle runs the edge from pair[0] to pair[1]
        films, inverse, counts = _unique_rows(pair)
        E = len(films)
        n_fwd = np.bincount(inverse[forward], minlength=E)
        if np.any(counts != 2) or np.any(n_fwd != 1):
            raise FrothError(
                "the Voronoi generators are degenerate (four or more on a circle), so the "
                "tessellation has a vertex with more than three films",
                hint="use another seed, or perturb the points",
            )
        left = np.empty(E, dtype=np.int64)
        right = np.empty(E, dtype=np.int64)
        left[inverse[forward]] = vert[forward]
        right[inverse[~forward]] = vert[~forward]
        u_left = np.empty((E, 2), dtype=np.int64)
        u_right = np.empty((E, 2), dtype=np.int64)
        u_left[inverse[forward]] = u[forward]
        u_right[inverse[~forward]] = u[~forward]
        # the triangle left of the directed Delaunay edge P -> Q holds the film's start; the
        # film runs along P -> Q turned clockwise, so Q's bubble is on its left
        self.film_v = np.stack([left, right], axis=1)
        self.film_wrap = u_left - u_right
        self.film_member = films
        self.film_u = np.stack([u_left, u_right], axis=1)
        self.film_left = _decode(films[:, 1])[0]
        self.film_right = _decode(films[:, 0])[0]

    # half-films: every film once for the bubble on its left (+1) and once on its right (-1),
    # with both ends as (vertex, lattice shift) in the bubble's own frame
    def half_films(self):
        E = len(self.film_v)
        rows = []
        for side, sign, (s, e) in ((1, +1, (0, 1)), (0, -1, (1, 0))):
            gm, mx, my = _decode(self.film_member[:, side])
            o = np.stack([mx, my], axis=1)
            rows.append(
                (
                    np.arange(E),
                    np.full(E, sign),
                    gm,
                    self.film_v[:, s],
                    -self.film_u[:, s] - o,
                    self.film_v[:, e],
                    -self.film_u[:, e] - o,
                )
            )
        return [np.concatenate(col) for col in zip(*rows, strict=True)]

    def areas_centroids(self) -> tuple[np.ndarray, np.ndarray]:
        """(n,) cell areas and (n, 2) centroids relative to their generators (Green's theorem)."""
        _, _, bub, v0, s0, v1, s1 = self.half_films()
        L = self.box
        p = self.vertex_pos[v0] + s0 * L - self.points[bub]
        q = self.vertex_pos[v1] + s1 * L - self.points[bub]
        cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
        area = 0.5 * np.bincount(bub, cross, minlength=self.n)
        cx = np.bincount(bub, (p[:, 0] + q[:, 0]) * cross, minlength=self.n)
        cy = np.bincount(bub, (p[:, 1] + q[:, 1]) * cross, minlength=self.n)
        return area, np.stack([cx, cy], axis=1) / (6.0 * area[:, None])

    def loops(self) -> list[list[int]]:
        """Each generator's counter-clockwise loop of signed 1-based film ids."""
        film, sign, bub, v0, s0, v1, s1 = self.half_films()
        order = np.lexsort((film, bub))
        starts = np.column_stack([v0, s0])[order].tolist()
        ends = np.column_stack([v1, s1])[order].tolist()
        signed = ((film + 1) * sign)[order].tolist()
        by_bubble: list[dict] = [{} for _ in range(self.n)]
        for b, start, end, edge in zip(bub[order].tolist(), starts, ends, signed, strict=True):
            by_bubble[b][tuple(start)] = edge, tuple(end)
        loops = []
        for b, steps in enumerate(by_bubble):
            if not steps:
                raise FrothError(f"Voronoi cell {b} has no films")
            first = next(iter(steps))
            loop, at = [], first
            while True:
                edge, at = steps[at]
                loop.append(edge)
                if at == first or len(loop) > len(steps):
                    break
            if at != first or len(loop) != len(steps):
                raise FrothError(f"Voronoi cell {b} is not one closed loop of films")
            loops.append(loop)
        return loops


def _circumcircles(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, 2) centres and (T,) radii of the circles through (T, 3, 2) triangle corners."""
    a = tri[:, 0]
    b = tri[:, 1] - a
    c = tri[:, 2] - a
    d = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    b2 = (b**2).sum(axis=1)
    c2 = (c**2).sum(axis=1)
    ux = (c[:, 1] * b2 - b[:, 1] * c2) / d
    uy = (b[:, 0] * c2 - c[:, 0] * b2) / d
    return a + np.stack([ux, uy], axis=1), np.hypot(ux, uy)


def _foam_from_tessellation(tess: _Tessellation) -> Foam:
    """The foam of a tessellation: bubble b the cell of generator b, film f Delaunay edge f,
    the points (Voronoi vertices) in the order of the films' ends (froth.mesh.order). Built
    with whole-array operations (near-linear in n); the foam is the one build_foam makes of
    the same vertices, edges and faces (tests/test_locality.py), which is what a
    tessellation the arrays cannot close goes through, for build_foam's message."""
    film_v = order.number_by_films(tess.film_v, len(tess.vertex_pos))
    vertex_pos = np.empty_like(tess.vertex_pos)
    vertex_pos[film_v.ravel()] = tess.vertex_pos[tess.film_v.ravel()]
    foam = _torus_arrays(tess, vertex_pos, film_v)
    if foam is not None:
        return foam
    vertices = [VertexSpec(i + 1, float(x), float(y)) for i, (x, y) in enumerate(vertex_pos)]
    edges = [
        EdgeSpec(f + 1, int(a) + 1, int(b) + 1, (int(w[0]), int(w[1])))
        for f, ((a, b), w) in enumerate(zip(film_v, tess.film_wrap, strict=True))
    ]
    faces = [FaceSpec(b + 1, loop) for b, loop in enumerate(tess.loops())]
    return _on_torus(vertices, edges, faces, tess.box)


def _torus_arrays(tess: _Tessellation, vertex_pos: np.ndarray, film_v: np.ndarray):
    """The Foam build_foam makes of the tessellation's specs (every vertex a Plateau vertex,
    every film one segment, each bubble's loop from its lowest film on, masses the lengths,
    target areas the areas), from arrays; None where the specs would not close (build_foam
    then says why)."""
    film, sign, bub, v0, s0, v1, s1 = tess.half_films()
    n, E, V = tess.n, len(film_v), len(vertex_pos)
    H = len(film)
    lo_s = min(int(s0.min()), int(s1.min())) if H else 0
    span = max(int(s0.max()), int(s1.max())) - lo_s + 1 if H else 1
    if H == 0 or (n * V + V) * span * span >= 2**62:
        return None

    def key(v, s):  # (bubble, vertex, shift) as one int64
        return ((bub * V + v) * span + (s[:, 0] - lo_s)) * span + (s[:, 1] - lo_s)

    starts, ends = key(v0, s0), key(v1, s1)
    by_start = np.argsort(starts, kind="stable")
    if np.any(starts[by_start][1:] == starts[by_start][:-1]):
        return None  # two half-films of a bubble start at one corner
    at = np.searchsorted(starts[by_start], ends)
    if np.any(at >= H) or np.any(starts[by_start][np.minimum(at, H - 1)] != ends):
        return None  # a loop does not close
    succ = by_start[at]
    sides = np.bincount(bub, minlength=n)
    if np.any(sides == 0):
        return None
    # each bubble's loop starts at its half-film of the lowest film (tess.loops's order)
    first_of = np.lexsort((np.arange(H), film, bub))
    bubble_start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(sides, out=bubble_start[1:])
    cur = first_of[bubble_start[:-1]]
    slot = np.full(H, -1, dtype=np.int64)
    for k in range(int(sides.max())):
        live = np.flatnonzero(sides > k)
        h = cur[live]
        if np.any(slot[h] >= 0):
            return None  # a loop closes before it has used all its films
        slot[h] = bubble_start[live] + k
        cur[live] = succ[h]
    if np.any(slot < 0) or np.any(cur != first_of[bubble_start[:-1]]):
        return None  # a bubble's films are not one closed loop
    order_h = np.empty(H, dtype=np.int64)
    order_h[slot] = np.arange(H)
    bubble_film = film[order_h].astype(np.int64)
    bubble_sign = sign[order_h].astype(np.int64)
    film_left = np.full(E, -1, dtype=np.int64)
    film_right = np.full(E, -1, dtype=np.int64)
    film_left[film[sign > 0]] = bub[sign > 0]
    film_right[film[sign < 0]] = bub[sign < 0]
    if np.count_nonzero(sign > 0) != E or np.any(film_left < 0) or np.any(film_right < 0):
        return None
    periods = np.diag(np.asarray(tess.box, dtype=float))
    seg_a = np.ascontiguousarray(film_v[:, 0], dtype=np.int64)
    seg_b = np.ascontiguousarray(film_v[:, 1], dtype=np.int64)
    seg_wrap = np.ascontiguousarray(tess.film_wrap, dtype=np.int64).reshape(E, 2)
    d = vertex_pos[seg_b] - vertex_pos[seg_a] + seg_wrap @ periods
    length = np.hypot(d[:, 0], d[:, 1])
    degree = np.bincount(np.concatenate([seg_a, seg_b]), minlength=V)
    if np.any(length == 0.0) or np.any(degree != 3) or np.any((seg_a == seg_b) & ~seg_wrap.any(1)):
        return None
    foam = Foam(
        pos=np.ascontiguousarray(vertex_pos, dtype=float),
        fixed=np.zeros(V, dtype=bool),
        is_vertex=np.ones(V, dtype=bool),
        seg_a=seg_a,
        seg_b=seg_b,
        seg_wrap=seg_wrap,
        seg_mass=length,
        film_start=np.arange(E + 1, dtype=np.int64),
        film_tension=np.ones(E),
        film_left=film_left,
        film_right=film_right,
        bubble_start=bubble_start,
        bubble_film=bubble_film,
        bubble_sign=bubble_sign,
        target_area=np.zeros(n),
        periods=periods,
    )
    area = bubble_areas(foam)
    box = foam.box_area
    if not np.all(area > 0) or foam.euler != 0 or not abs(area.sum() - box) <= 1e-8 * box:
        return None  # (build_foam's checks: AREA_SUM_RTOL)
    foam.target_area = area
    _check_dry_torus(foam)
    return foam


def _on_torus(vertices, edges, faces, box) -> Foam:
    """The foam of these specs on the rectangular torus of sides ``box``, checked against
    the generator contract (_check_dry_torus)."""
    foam = build_foam(vertices, edges, faces, np.diag(box))
    _check_dry_torus(foam)
    return foam


def _report(foam: Foam, **fields) -> dict:
    """A generator's report: the foam's mu2, then the generator's own ``fields``, then the
    box sides."""
    box = (float(foam.periods[0, 0]), float(foam.periods[1, 1]))
    return {"mu2": float(geometry.mu2(bubble_areas(foam))), **fields, "box": box}


def _check_dry_torus(foam: Foam) -> None:
    """The generator contract: 3-valent, two-sided films, Euler 0, areas tile the box."""
    a, b = foam.film_vertices()
    degree = np.bincount(np.concatenate([a, b]), minlength=foam.n_points)
    if foam.n_points != foam.n_vertices or np.any(degree != 3):
        raise FrothError("internal error: a generated vertex does not have three films")
    if np.any(foam.film_left < 0) or np.any(foam.film_right < 0):
        raise FrothError("internal error: a generated film does not border two bubbles")
    if foam.euler != 0:
        raise FrothError(f"internal error: generated foam has V - E + F = {foam.euler}")
    total = float(bubble_areas(foam).sum())
    if abs(total - foam.box_area) > AREA_RTOL * foam.box_area:
        raise FrothError(
            f"internal error: bubble areas add up to {total!r}, box area {foam.box_area!r}"
        )


# --------------------------------------------------------------------- Voronoi
def box_sides(n: int, area: float | None, box) -> tuple[float, float]:
    if box is None:
        a = 1.0 / n if area is None else float(area)
        if not a > 0 or not math.isfinite(a):
            raise FrothError(f"voronoi: the mean bubble area must be positive, not {area}")
        side = math.sqrt(n * a)
        return side, side
    sides = np.asarray(box, dtype=float).ravel()
    if sides.shape == (1,):
        sides = np.repeat(sides, 2)
    if sides.shape != (2,) or not np.all(sides > 0) or not np.all(np.isfinite(sides)):
        raise FrothError(f"voronoi: box must be a positive side or (Lx, Ly), not {box}")
    if area is not None and abs(float(area) * n - sides[0] * sides[1]) > 1e-12 * sides.prod():
        raise FrothError(
            f"voronoi: area {area} x {n} bubbles does not match the box {tuple(sides)}",
            hint="give either `area` or `box`",
        )
    return float(sides[0]), float(sides[1])


def voronoi_from_points(points, box) -> Foam:
    """The periodic Voronoi foam of generators ``points`` (n, 2) in a torus of side(s) ``box``.

    Bubble b is the cell of generator b; points are taken modulo the box. ``box`` is a side
    length or (Lx, Ly).
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
        raise FrothError("voronoi needs at least two generator points, as an (n, 2) array")
    if not np.all(np.isfinite(pts)):
        raise FrothError("voronoi: the generator points must be finite numbers")
    Lx, Ly = box_sides(len(pts), None, box)
    L = np.array([Lx, Ly])
    pts = np.mod(pts, L) % L
    dist, near = cKDTree(pts, boxsize=L).query(pts, k=2)
    close = dist[:, 1] <= 1e-12 * math.sqrt(Lx * Ly)
    if np.any(close):
        i = int(np.flatnonzero(close)[0])
        j = int(near[i, 1] if near[i, 1] != i else near[i, 0])  # ties come in either order
        raise FrothError(
            f"voronoi: generator points {min(i, j)} and {max(i, j)} coincide (modulo the box)"
        )
    return _foam_from_tessellation(_Tessellation(pts, (Lx, Ly)))


def _lloyd_move(tess: _Tessellation, alpha: float) -> np.ndarray:
    """Generators moved the fraction ``alpha`` of the way to their cell centroids."""
    _, centroid = tess.areas_centroids()
    L = tess.box
    return np.mod(tess.points + alpha * centroid, L) % L


def _mu2_of(tess: _Tessellation) -> float:
    return geometry.mu2(tess.areas_centroids()[0])


def voronoi(
    n: int,
    seed: int = 0,
    area: float | None = None,
    lloyd: int = 0,
    mu2: float | None = None,
    box=None,
) -> tuple[Foam, dict]:
    """A periodic Voronoi foam of ``n`` bubbles from uniformly random generators.

    The torus is square with side sqrt(n * area) (``area`` = mean bubble area, default 1/n so
    the box is the unit square), or ``box`` = side or (Lx, Ly). ``lloyd=K`` applies K Lloyd
    steps (each generator to its cell's centroid); ``mu2=M`` instead smooths until the area
    polydispersity mu2 is M within MU2_TOL (full steps, then a bisected partial step).
    Returns (foam, report) with report keys mu2, mu2_unsmoothed, lloyd_steps, alpha, seed, n,
    area, box.
    """
    target = mu2
    if isinstance(n, bool) or int(n) != n:
        raise FrothError(f"voronoi: the number of bubbles must be an integer, not {n}")
    n = int(n)
    if n < 2:
        raise FrothError(
            f"voronoi: needs at least 2 bubbles, not {n}",
            hint="one generator on a rectangular torus gives a rectangular lattice, whose Voronoi "
            "vertices have four films, not three",
        )
    if isinstance(lloyd, bool) or int(lloyd) != lloyd or lloyd < 0:
        raise FrothError(f"voronoi: lloyd must be a whole number of steps, not {lloyd}")
    lloyd = int(lloyd)
    if target is not None and lloyd:
        raise FrothError("voronoi: give either `lloyd K` or `mu2 M`, not both")
    if target is not None and not (0 < target < math.inf):
        raise FrothError(f"voronoi: the mu2 target must be positive, not {target}")
    Lx, Ly = box_sides(n, area, box)
    L = np.array([Lx, Ly])
    rng = np.random.default_rng(seed)
    points = rng.random((n, 2)) * L
    tess = _Tessellation(points, (Lx, Ly))
    mu2_unsmoothed = _mu2_of(tess)
    steps, alpha = 0, 0.0
    if target is None:
        for _ in range(lloyd):
            try:
                tess = _Tessellation(_lloyd_move(tess, 1.0), (Lx, Ly))
            except FrothInterrupted:
                raise  # Ctrl-C (froth.interp.signals), not a degenerate step
            except FrothError as err:
                raise FrothError(
                    f"voronoi: Lloyd step {steps + 1} of {lloyd} made the tessellation "
                    f"degenerate: {err.message}",
                    hint="with few bubbles Lloyd smoothing converges to a lattice whose "
                    "vertices can have four films; use fewer steps or more bubbles",
                ) from err
            steps += 1
    else:
        tess, steps, alpha = _smooth_to(tess, float(target), seed)
    foam = _foam_from_tessellation(tess)
    report = _report(
        foam,
        mu2_unsmoothed=mu2_unsmoothed,
        lloyd_steps=steps,
        alpha=alpha,
        seed=seed,
        n=n,
        area=Lx * Ly / n,
    )
    return foam, report


def _seed_hint(n: int, box: tuple[float, float], target: float, seed) -> str:
    """Suggest the next seed whose unsmoothed foam has mu2 above target (a few tries)."""
    general = "unsmoothed Poisson-Voronoi foams average mu2 = 0.28"
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        for other in range(int(seed) + 1, int(seed) + 11):
            points = np.random.default_rng(other).random((n, 2)) * np.array(box)
            if _mu2_of(_Tessellation(points, box)) > target + MU2_TOL:
                return f"seed {other} reaches it; {general}"
    return f"use another seed or a lower mu2; {general}"


def _smooth_to(tess: _Tessellation, target: float, seed) -> tuple[_Tessellation, int, float]:
    """Lloyd-smooth until mu2 is within MU2_TOL of target: (tessellation, full steps, alpha)."""
    box = tuple(tess.box)
    now = _mu2_of(tess)
    if abs(now - target) <= MU2_TOL:
        return tess, 0, 0.0
    if now < target:
        raise FrothError(
            f"voronoi: mu2 {target} is above this foam's unsmoothed mu2 {now:.4f} (seed "
            f"{seed}); Lloyd smoothing can only lower mu2",
            hint=_seed_hint(len(tess.points), box, target, seed),
        )
    for steps in range(MAX_LLOYD):
        nxt = _Tessellation(_lloyd_move(tess, 1.0), box)
        m_next = _mu2_of(nxt)
        if m_next > target + MU2_TOL:
            tess, now = nxt, m_next
            continue
        if m_next >= target - MU2_TOL:
            return nxt, steps + 1, 0.0
        # mu2 is continuous in alpha, above target at 0 and below at 1: bisect
        lo, hi = 0.0, 1.0
        for _ in range(60):
            alpha = 0.5 * (lo + hi)
            trial = _Tessellation(_lloyd_move(tess, alpha), box)
            m = _mu2_of(trial)
            if abs(m - target) <= MU2_TOL:
                return trial, steps, alpha
            lo, hi = (alpha, hi) if m > target else (lo, alpha)
        raise FrothError(f"voronoi: could not bisect the Lloyd step to mu2 {target}")
    raise FrothError(
        f"voronoi: mu2 is still {now:.4f} after {MAX_LLOYD} Lloyd steps; {target} is out of reach",
        hint="Lloyd smoothing converges to a centroidal tessellation with small but nonzero mu2",
    )


# --------------------------------------------------------------------- honeycomb
# Hexagon corners in integer lattice units, counter-clockwise. "flat": one film family along
# x (units s/2 in x, sqrt(3) s/2 in y); "pointy": one family along y (units sqrt(3) s/2, s/2).
_FLAT_CORNERS = [(2, 0), (1, 1), (-1, 1), (-2, 0), (-1, -1), (1, -1)]
_POINTY_CORNERS = [(1, 1), (0, 2), (-1, 1), (-1, -1), (0, -2), (1, -1)]


def honeycomb(nx: int, ny: int, area: float | None = None, angle: float = 0.0) -> tuple[Foam, dict]:
    """A perfect hexagonal foam of nx * ny bubbles on a rectangular torus.

    ``area`` is each hexagon's area (default 1 / (nx * ny), so the box area is 1); the side is
    s = sqrt(2 area / (3 sqrt 3)). ``angle`` (degrees, a multiple of 30) rotates the hexagons:
    0 (mod 60) has one film family parallel to x ("flat-topped", nx columns of ny hexagons,
    nx even); 30 (mod 60), e.g. 90, has one family parallel to y ("pointy-topped", ny rows of
    nx hexagons, ny even). Returns (foam, report) with mu2, side, nx, ny, area, angle, box.
    """
    for name, v in (("nx", nx), ("ny", ny)):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise FrothError(f"honeycomb: {name} must be a positive whole number, not {v}")
    nx, ny = int(nx), int(ny)
    a = 1.0 / (nx * ny) if area is None else float(area)
    if not a > 0 or not math.isfinite(a):
        raise FrothError(f"honeycomb: the bubble area must be positive, not {area}")
    turns = float(angle) / 30.0
    if not math.isfinite(turns) or abs(turns - round(turns)) > 1e-9:
        raise FrothError(
            f"honeycomb: angle {angle} does not fit a hexagonal lattice in a rectangular box; "
            f"allowed angles are {HONEYCOMB_ANGLES}"
        )
    pointy = round(turns) % 2 == 1
    s = math.sqrt(2.0 * a / (3.0 * math.sqrt(3.0)))
    h = math.sqrt(3.0) * s / 2.0
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    i, j = i.ravel(), j.ravel()
    if pointy:
        if ny % 2:
            raise FrothError(
                f"honeycomb: pointy-topped hexagons (angle {angle}) stack in offset rows, so ny "
                f"must be even, not {ny}"
            )
        centres = np.stack([2 * i + j % 2, 3 * j], axis=1)
        corners, unit, per = _POINTY_CORNERS, (h, s / 2.0), (2 * nx, 3 * ny)
    else:
        if nx % 2:
            raise FrothError(
                f"honeycomb: flat-topped hexagons (angle {angle}) stack in offset columns, so nx "
                f"must be even, not {nx}",
                hint="or use angle 90 for pointy-topped hexagons, which need ny even",
            )
        centres = np.stack([3 * i, 2 * j + i % 2], axis=1)
        corners, unit, per = _FLAT_CORNERS, (s / 2.0, h), (3 * nx, 2 * ny)
    # Exact integer identification of corners and films modulo the box (no float hashing).
    per = np.array(per, dtype=np.int64)
    vertex_id: dict[tuple[int, int], int] = {}
    film_id: dict[tuple[int, int], tuple[int, int]] = {}  # doubled midpoint -> (id, start corner)
    vertices, edges, faces = [], [], []

    def vertex(c):
        red = tuple(int(x) for x in np.mod(c, per))
        if red not in vertex_id:
            vertex_id[red] = len(vertex_id) + 1
            vertices.append(VertexSpec(vertex_id[red], red[0] * unit[0], red[1] * unit[1]))
        return vertex_id[red], np.floor_divide(c, per)

    for b, c in enumerate(centres):
        loop = []
        pts = [c + np.array(d) for d in corners]
        for k in range(6):
            p, q = pts[k], pts[(k + 1) % 6]
            mid = tuple(int(x) for x in np.mod(p + q, 2 * per))
            if mid in film_id:
                loop.append(-film_id[mid])
                continue
            (va, wa), (vb, wb) = vertex(p), vertex(q)
            film_id[mid] = len(edges) + 1
            edges.append(EdgeSpec(len(edges) + 1, va, vb, tuple(int(x) for x in wb - wa)))
            loop.append(len(edges))
        faces.append(FaceSpec(b + 1, loop))
    foam = _on_torus(vertices, edges, faces, per * np.array(unit))
    report = _report(
        foam,
        side=s,
        nx=nx,
        ny=ny,
        area=a,
        angle=float(angle),
        orientation="pointy" if pointy else "flat",
    )
    return foam, report


# --------------------------------------------------------------------- resolution
HEX = 3.0 * math.sqrt(3.0) / 2.0  # a regular hexagon of side s has area HEX s^2


def hexagon_side(area):
    """The side sqrt(2 A / (3 sqrt 3)) of the regular hexagon of area A: the length of a
    bubble's films in a relaxed foam of bubbles of that size (docs/generators.md)."""
    return np.sqrt(np.abs(area) / HEX)


def unresolved(foam: Foam, l_min: float) -> dict | None:
    """The bubbles of ``foam`` whose hexagon side is below ``l_min`` (their films would start
    at or below the T1 length), or None when there are none: a dict with ``count``, ``n``,
    ``smallest`` (area), ``side_min``, ``side_mean`` (of the mean area) and ``area_needed``
    (the mean area at which the smallest bubble's side reaches l_min)."""
    if foam.n_bubbles == 0:
        return None
    areas = np.abs(bubble_areas(foam))
    sides = hexagon_side(areas)
    below = sides < l_min
    if not np.any(below):
        return None
    a_min = float(np.min(areas))
    a_av = float(np.mean(areas))
    return {
        "count": int(np.sum(below)),
        "n": int(foam.n_bubbles),
        "smallest": a_min,
        "side_min": float(np.min(sides)),
        "side_mean": float(hexagon_side(a_av)),
        "area_needed": a_av * HEX * l_min**2 / a_min,
    }


def resolution_note(what: str, foam: Foam, l_min: float, l_max: float) -> str | None:
    """The note a generator's command gives when bubbles are smaller than l_min resolves
    (``unresolved``): the sizes and the two fixes. None when every bubble is resolved."""
    u = unresolved(foam, l_min)
    if u is None:
        return None
    some = "all" if u["count"] == u["n"] else f"{u['count']} of"
    digits = 1 - math.floor(math.log10(u["side_min"]))  # two significant digits, rounded down
    s_fix = math.floor(u["side_min"] * 10**digits) / 10**digits
    return (
        f"note: {what}: {some} {u['n']} bubbles are smaller than l_min = {l_min:g} resolves: "
        f"a regular hexagon of their area has sides below l_min (the smallest bubble, area "
        f"{u['smallest']:.3g}: side {u['side_min']:.3g}; a bubble of the mean area: side "
        f"{u['side_mean']:.3g}), so their films start at or below the T1 length and the "
        "kernel swaps them until they are resolved or cannot swap (a run then stops); "
        f"fix: a mean area of at least {u['area_needed']:.3g} (`area`), or `set l_min "
        f"{s_fix:.2g}` with l_max at least {2 * s_fix:.2g} (now {l_max:g})"
    )
