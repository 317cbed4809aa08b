"""Foam generators with walls: a Voronoi foam in a closed box of walls (``voronoi N ...
walls``), and in a channel periodic along x between two walls, around a circular obstacle
(``voronoi N ... channel W [obstacle R]``); docs/scenes.md, docs/generators.md.

Both are built from the generators and their mirror images in the walls (and in the circle),
whose bisectors with them are the walls, so the walls are Voronoi edges; the wall pieces are
films of tension 0 on their constraints. The torus generators are in ``froth.mesh.generate``.
"""

from __future__ import annotations

import math

import numpy as np

from froth.errors import FrothError
from froth.mesh import constraints as C
from froth.mesh import geometry
from froth.mesh.build import EdgeSpec, FaceSpec, VertexSpec, build_foam
from froth.mesh.constraints import Constraint
from froth.mesh.foam import Foam
from froth.mesh.generate import box_sides, cKDTree
from froth.mesh.geometry import bubble_areas


# scipy.spatial where it is first used (0.2–0.3 s to import: a run that generates no foam
# does not wait for it)
def Voronoi(*args, **kwargs):
    from scipy.spatial import Voronoi as made

    return made(*args, **kwargs)


# ------------------------------------------------------------------ a Voronoi foam in a box
def _wall_constraints(Lx: float, Ly: float) -> tuple[list[Constraint], list[str], np.ndarray]:
    """The four walls of the box [0, Lx] x [0, Ly] as constraints 1..4 (y = 0, x = width,
    y = height, x = 0) reading the parameters width and height."""

    def line(cid, coord, par):
        op = C.OP_X if coord == "x" else C.OP_Y
        if par is None:
            code, val, text = [op, C.OP_CONST, C.OP_SUB], [0.0, 0.0, 0.0], f"{coord} = 0"
        else:
            code, val, text = [op, C.OP_PAR, C.OP_SUB], [0.0, float(par), 0.0], None
        name = ("width", "height")[par] if par is not None else None
        return Constraint(cid, text or f"{coord} = {name}", np.array(code, np.int64),
                          np.array(val))  # fmt: skip

    items = [line(1, "y", None), line(2, "x", 0), line(3, "y", 1), line(4, "x", None)]
    return items, ["width", "height"], np.array([Lx, Ly], float)


def walled_voronoi_from_points(points, Lx: float, Ly: float) -> Foam:
    """The Voronoi foam of generators ``points`` (n, 2) inside the closed box [0, Lx] x
    [0, Ly]: each bubble the part of its generator's cell in the box, the box's sides wall
    pieces on four constraints (docs/scenes.md). Built from the generators and their mirror
    images in the four walls, whose bisectors with them are the walls, so the walls are
    Voronoi edges exactly and a film meets a wall at a Voronoi vertex."""
    pts = np.asarray(points, dtype=float)
    n = len(pts)
    mirrors = [
        pts * [1, -1],  # across y = 0: wall 0 (constraint 1)
        np.column_stack([2 * Lx - pts[:, 0], pts[:, 1]]),  # x = Lx (2)
        np.column_stack([pts[:, 0], 2 * Ly - pts[:, 1]]),  # y = Ly (3)
        pts * [-1, 1],  # x = 0 (4)
    ]
    vor = Voronoi(np.vstack([pts, *mirrors]))
    size = math.hypot(Lx, Ly)
    tol = 1e-9 * size
    walls_at = (
        lambda v: abs(v[1]) <= tol,
        lambda v: abs(v[0] - Lx) <= tol,
        lambda v: abs(v[1] - Ly) <= tol,
        lambda v: abs(v[0]) <= tol,
    )
    vids: dict[int, int] = {}
    vertices: list[VertexSpec] = []

    def vertex(k: int) -> int:
        if k not in vids:
            v = vor.vertices[k].copy()
            on = tuple(w + 1 for w in range(4) if walls_at[w](v))
            if any(w in (1, 3) for w in on):
                v[1] = 0.0 if 1 in on else Ly
            if any(w in (2, 4) for w in on):
                v[0] = Lx if 2 in on else 0.0
            vids[k] = len(vertices) + 1
            vertices.append(VertexSpec(vids[k], float(v[0]), float(v[1]), constraints=on))
        return vids[k]

    edges: list[EdgeSpec] = []
    by_pair: dict[tuple[int, int], int] = {}
    for (p, q), ridge in zip(vor.ridge_points, vor.ridge_vertices, strict=True):
        if p >= n and q >= n:
            continue
        if -1 in ridge:
            raise FrothError("voronoi walls: an unbounded cell (the generators are degenerate)")
        a, b = vertex(ridge[0]), vertex(ridge[1])
        eid = len(edges) + 1
        if p < n and q < n:
            edges.append(EdgeSpec(eid, a, b))
        else:
            wall = (max(p, q) // n) - 1  # which mirror: which wall
            edges.append(EdgeSpec(eid, a, b, tension=0.0, constraints=(wall + 1,)))
        by_pair[(a, b)] = eid
        by_pair[(b, a)] = -eid
    faces: list[FaceSpec] = []
    for i in range(n):
        region = vor.regions[vor.point_region[i]]
        loop = [vertex(k) for k in region]
        xy = np.array([[vertices[v - 1].x, vertices[v - 1].y] for v in loop])
        signed = 0.5 * np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])
        if signed < 0:
            loop = loop[::-1]
        faces.append(
            FaceSpec(
                i + 1, [by_pair[(loop[j], loop[(j + 1) % len(loop)])] for j in range(len(loop))]
            )
        )
    items, names, par = _wall_constraints(Lx, Ly)
    return build_foam(vertices, edges, faces, None, constraints=items, par_names=names, par=par)


def _cell_centroids(vor, index) -> np.ndarray:
    """(len(index), 2) the centroids of the Voronoi cells of the points ``index`` of ``vor``
    (bounded cells: Green's theorem over each polygon); a Lloyd step moves each generator to
    its cell's."""
    out = np.empty((len(index), 2))
    for k, i in enumerate(index):
        poly = vor.vertices[vor.regions[vor.point_region[i]]]
        x, y = poly[:, 0], poly[:, 1]
        cr = x * np.roll(y, -1) - np.roll(x, -1) * y
        A2 = cr.sum()
        out[k] = [((x + np.roll(x, -1)) * cr).sum() / (3 * A2),
                  ((y + np.roll(y, -1)) * cr).sum() / (3 * A2)]  # fmt: skip
    return out


def _cell_areas(vor, index) -> np.ndarray:
    """(len(index),) the areas of the Voronoi cells of the points ``index`` of ``vor``."""
    out = np.empty(len(index))
    for k, i in enumerate(index):
        poly = vor.vertices[vor.regions[vor.point_region[i]]]
        x, y = poly[:, 0], poly[:, 1]
        out[k] = 0.5 * abs(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return out


def _keep_off(points, ox: float, oy: float, r_min: float, Lx: float = 0.0) -> None:
    """Move the generators nearer (ox, oy) than r_min out to r_min along their radius, in
    place (x - ox modulo Lx in a channel, Lx > 0)."""
    rel = points - [ox, oy]
    if Lx > 0:
        rel[:, 0] = np.mod(rel[:, 0] + 0.5 * Lx, Lx) - 0.5 * Lx
    r = np.hypot(rel[:, 0], rel[:, 1])
    near = r < r_min
    points[near] = [ox, oy] + rel[near] * (r_min / r[near])[:, None]


def _box_mirrors(points, Lx: float, Ly: float) -> list[tuple[np.ndarray, int]]:
    """Each generator's images in the box's four walls, with their constraints (1 to 4:
    y = 0, x = Lx, y = Ly, x = 0), as ``mirrored_voronoi`` takes them."""
    return [
        (points * [1, -1], 1),
        (np.column_stack([2 * Lx - points[:, 0], points[:, 1]]), 2),
        (np.column_stack([points[:, 0], 2 * Ly - points[:, 1]]), 3),
        (points * [-1, 1], 4),
    ]


def walled_voronoi(
    n: int, seed: int = 0, area: float | None = None, lloyd: int = 0, obstacle: float | None = None
) -> tuple[Foam, dict]:
    """``voronoi`` in a closed square box of walls instead of a torus: the same generators,
    the same box side sqrt(n area). ``lloyd`` K moves each generator to its cell's centroid
    K times, the cells clipped by the box (the Voronoi cells of the generators and their
    images in the walls). ``obstacle`` R puts a circle of radius R at the box's centre
    (constraint 5, (x - ox)^2 + (y - oy)^2 = radius^2, reading ox, oy and radius), built as
    the channel's is (``channel_voronoi``), the box's side then sqrt(n area + pi R^2)."""
    n = int(n)
    if obstacle is not None:
        return _box_obstacle(n, seed, area, lloyd, obstacle)
    Lx, Ly = box_sides(n, area, None)
    rng = np.random.default_rng(seed)
    points = rng.random((n, 2)) * np.array([Lx, Ly])
    mu2_0 = None
    for _ in range(int(lloyd)):
        vor = Voronoi(np.vstack([points] + [m for m, _ in _box_mirrors(points, Lx, Ly)]))
        if mu2_0 is None:  # (the cells' areas before the first step)
            mu2_0 = float(geometry.mu2(_cell_areas(vor, range(n))))
        points = _cell_centroids(vor, range(n))
    foam = walled_voronoi_from_points(points, Lx, Ly)
    mu2 = float(geometry.mu2(bubble_areas(foam)))
    mu2_0 = mu2 if mu2_0 is None else mu2_0
    report = {"mu2": mu2, "mu2_unsmoothed": mu2_0, "lloyd_steps": int(lloyd), "alpha": 0.0,
              "seed": seed, "n": n, "area": Lx * Ly / n, "box": (Lx, Ly),
              "walls": "box"}  # fmt: skip
    return foam, report


def box_check(n: int, area=None, obstacle=None) -> tuple[float, float, float, float, int]:
    """Refuse an obstacle that does not fit in a box of n bubbles, before anything is
    generated: (area, d, R, side, ring) of ``walled_voronoi``'s arguments (docs/limits.md)."""
    n = int(n)
    a = 1.0 / n if area is None else float(area)
    if not a > 0 or not math.isfinite(a):
        raise FrothError(f"voronoi: the mean bubble area must be positive, not {area}")
    d = math.sqrt(a)
    R = float(obstacle)
    if not R > 0 or not math.isfinite(R):
        raise FrothError(f"voronoi: the obstacle's radius must be positive, not {obstacle}")
    side = math.sqrt(n * a + math.pi * R * R)
    gap = 0.5 * side - R
    if gap < OBSTACLE_GAP * d:
        raise FrothError(
            f"voronoi: an obstacle of radius {R:g} in a box of {n} bubbles of area {a:g} (side "
            f"{side:.4g}) leaves a gap of {gap:.4g} to each wall, less than one bubble "
            f"(sqrt(area) = {d:.4g})",
            hint="more bubbles, or a smaller obstacle",
        )
    ring = max(3, int(round(2 * math.pi * (R + 0.5 * d) / d)))
    if ring >= n:
        raise FrothError(
            f"voronoi: an obstacle of radius {R:g} needs {ring} bubbles around it, and there "
            f"are {n}",
            hint="more bubbles, or a smaller obstacle",
        )
    return a, d, R, side, ring


def _box_obstacle(n: int, seed: int, area, lloyd: int, obstacle: float) -> tuple[Foam, dict]:
    """``voronoi N ... walls obstacle R``: the box of ``walled_voronoi`` around a circular
    obstacle at its centre (walls 1 to 4 as the box's, the circle constraint 5)."""
    a, d, R, S, ring = box_check(n, area, obstacle)
    rng = np.random.default_rng(seed)
    o = 0.5 * S
    th = (np.arange(ring) + 0.25 * (rng.random(ring) - 0.5)) * 2 * math.pi / ring
    pts = [np.column_stack([o + (R + 0.5 * d) * np.cos(th), o + (R + 0.5 * d) * np.sin(th)])]
    need = n - ring
    while need > 0:
        cand = rng.random((2 * need + 8, 2)) * S
        take = cand[np.hypot(cand[:, 0] - o, cand[:, 1] - o) > R + d][:need]
        pts.append(take)
        need -= len(take)
    points = np.vstack(pts)

    def images(points):
        rel = points[:ring] - o
        inv = o + rel * (R * R / (rel**2).sum(axis=1))[:, None]
        return [*_box_mirrors(points, S, S), (inv, 5)]

    for _ in range(int(lloyd)):
        vor = Voronoi(np.vstack([points] + [m for m, _ in images(points)]))
        points = _cell_centroids(vor, range(n))
        _keep_off(points, o, o, R + d / 3)  # (none nearer the obstacle than d / 3)
    names = ["width", "height", "ox", "oy", "radius"]
    items = [_line(1, "y", None, None), _line(2, "x", 0, "width"), _line(3, "y", 1, "height"),
             _line(4, "x", None, None), _plain_circle(5, 2, 3, 4, names)]  # fmt: skip

    def on_circle(x, y):
        t = math.atan2(y - o, x - o)
        return o + R * math.cos(t), o + R * math.sin(t)

    snaps = {1: lambda x, y: (x, 0.0), 2: lambda x, y: (S, y), 3: lambda x, y: (x, S),
             4: lambda x, y: (0.0, y), 5: on_circle}  # fmt: skip
    foam = mirrored_voronoi(points, images(points), S, S, False, snaps, items, names,
                            [S, S, o, o, R])  # fmt: skip
    report = {"mu2": float(geometry.mu2(bubble_areas(foam))), "seed": seed, "n": n, "area": a,
              "lloyd_steps": int(lloyd), "box": (S, S), "walls": "box", "obstacle": R,
              "obstacle_over_bubble": 2 * R / d, "ring": ring}  # fmt: skip
    return foam, report


# ------------------------------------------------------- a channel, with an obstacle in it
OBSTACLE_GAP = 1.0  # the gap between an obstacle and a wall: at least this many bubble sizes


def _line(cid: int, coord: str, par: int | None, name: str | None) -> Constraint:
    """The wall ``coord = 0`` (par None) or ``coord = name`` (the parameter of index par)."""
    op = C.OP_X if coord == "x" else C.OP_Y
    if par is None:
        return Constraint(cid, f"{coord} = 0", np.array([op, C.OP_CONST, C.OP_SUB], np.int64),
                          np.zeros(3))  # fmt: skip
    return Constraint(cid, f"{coord} = {name}", np.array([op, C.OP_PAR, C.OP_SUB], np.int64),
                      np.array([0.0, float(par), 0.0]))  # fmt: skip


def _circle(cid: int, pox: int, poy: int, prad: int, names: list[str], Lx: float) -> Constraint:
    """The circle (x - ox)^2 + (y - oy)^2 = radius^2 reading parameters pox, poy, prad, in a
    channel of period Lx along x: x - ox is taken modulo Lx (nearest image, OP_PWRAP), so the
    obstacle stays one circle as it crosses the channel's periodic end."""
    P, K = C.OP_PAR, C.OP_CONST
    code = [C.OP_X, P, C.OP_SUB, C.OP_PWRAP, K, C.OP_POW, C.OP_Y, P, C.OP_SUB, K, C.OP_POW,
            C.OP_ADD, P, K, C.OP_POW, C.OP_SUB]  # fmt: skip
    val = [0, pox, 0, Lx, 2, 0, 0, poy, 0, 2, 0, 0, prad, 2, 0, 0]
    ox, oy, r = names[pox], names[poy], names[prad]
    text = f"(x - {ox})^2 + (y - {oy})^2 = {r}^2"
    return Constraint(cid, text, np.array(code, np.int64), np.array(val, float))


def _plain_circle(cid: int, pox: int, poy: int, prad: int, names: list[str]) -> Constraint:
    """The circle (x - ox)^2 + (y - oy)^2 = radius^2 reading parameters pox, poy, prad (in
    the plane: no period)."""
    P, K = C.OP_PAR, C.OP_CONST
    code = [C.OP_X, P, C.OP_SUB, K, C.OP_POW, C.OP_Y, P, C.OP_SUB, K, C.OP_POW, C.OP_ADD, P, K,
            C.OP_POW, C.OP_SUB]  # fmt: skip
    val = [0, pox, 0, 2, 0, 0, poy, 0, 2, 0, 0, prad, 2, 0, 0]
    text = f"(x - {names[pox]})^2 + (y - {names[poy]})^2 = {names[prad]}^2"
    return Constraint(cid, text, np.array(code, np.int64), np.array(val, float))


def mirrored_voronoi(
    points, mirrors, Lx: float, Ly: float, periodic: bool, snaps, constraints, names, par
) -> Foam:
    """The Voronoi foam of generators ``points`` (n, 2) bounded by walls made as Voronoi
    edges: ``mirrors`` is a list of (images (m, 2), constraint id), each generator's image in
    a wall, so that the bisector between a generator and its image is (near) the wall; a ridge
    between a generator and an image is a wall piece on that constraint, a ridge between two
    images is outside the foam. ``periodic``: the foam is periodic along x with period Lx
    (a channel; the torus' second period Ly only holds it). ``snaps`` maps a constraint id to
    a function putting a point (x, y) exactly on it. Vertices are identified modulo Lx by
    position (to 1e-9 of the foam's size), so points that Qhull splits at a degenerate vertex
    (four generators on a circle) come together again."""
    real = np.asarray(points, float)
    n = len(real)
    base = [real] + [np.asarray(m, float) for m, _ in mirrors]
    owner = np.concatenate([np.zeros(n, np.int64)] + [np.full(len(m), cid, np.int64)
                                                      for m, cid in mirrors])  # fmt: skip
    B = np.vstack(base)
    nb = len(B)
    offsets = (-1, 0, 1) if periodic else (0,)
    allp = np.vstack([B + [o * Lx, 0.0] for o in offsets])
    centre = offsets.index(0) * nb
    vor = Voronoi(allp)
    size = math.hypot(Lx, Ly)
    tol = 1e-9 * size
    ridge = {}
    for (p, q), rv in zip(vor.ridge_points, vor.ridge_vertices, strict=True):
        ridge[(min(rv), max(rv))] = (int(p), int(q))
    # the vertices of the real cells, identified modulo Lx by position
    used = sorted({k for i in range(n) for k in vor.regions[vor.point_region[centre + i]]})
    if -1 in used:
        raise FrothError("voronoi: an unbounded cell (the generators are degenerate)")
    xy = vor.vertices[used].copy()
    canon = xy.copy()
    if periodic:
        canon[:, 0] = np.mod(canon[:, 0], Lx)
    box = [Lx if periodic else 4 * size, 4 * size]
    shifted = canon + [0.0 if periodic else 2 * size, 2 * size]
    if periodic:
        shifted[:, 0] = np.mod(shifted[:, 0], Lx)
    tree = cKDTree(shifted, boxsize=box)
    parent = list(range(len(used)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in tree.query_pairs(tol):
        parent[find(i)] = find(j)
    vid_of, vertices, first = {}, [], {}
    for i, k in enumerate(used):
        r = find(i)
        if r not in first:
            first[r] = len(vertices) + 1
            vertices.append([float(canon[r, 0]), float(canon[r, 1])])
        vid_of[k] = first[r]
    edges: list[EdgeSpec] = []
    edge_of: dict = {}
    faces: list[FaceSpec] = []
    vcon: dict[int, set[int]] = {}
    for i in range(n):
        region = vor.regions[vor.point_region[centre + i]]
        pts = vor.vertices[region]
        signed = 0.5 * np.sum(
            pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1]
        )
        if signed < 0:
            region = region[::-1]
        loop = []
        for j in range(len(region)):
            k1, k2 = region[j], region[(j + 1) % len(region)]
            a, b = vid_of[k1], vid_of[k2]
            if a == b:  # (a zero-length ridge at a degenerate vertex)
                continue
            p, q = ridge[(min(k1, k2), max(k1, k2))]
            other = q if p == centre + i else p
            ob, oo = other % nb, other // nb - offsets.index(0)
            cid = int(owner[ob])
            if cid:
                key = ("wall", i, ob, oo)
            else:
                key = min((i, ob, oo), (ob, i, -oo))
            if key in edge_of:
                loop.append(-edge_of[key])
                continue
            wrap = 0
            if periodic:
                d = vor.vertices[k2] - vor.vertices[k1]
                d0 = np.array(vertices[b - 1]) - np.array(vertices[a - 1])
                wrap = int(round((d[0] - d0[0]) / Lx))
            eid = len(edges) + 1
            if cid:
                edges.append(EdgeSpec(eid, a, b, (wrap, 0), tension=0.0, constraints=(cid,)))
                vcon.setdefault(a, set()).add(cid)
                vcon.setdefault(b, set()).add(cid)
            else:
                edges.append(EdgeSpec(eid, a, b, (wrap, 0)))
            edge_of[key] = eid
            loop.append(eid)
        faces.append(FaceSpec(i + 1, loop))
    specs = []
    for v, (x, y) in enumerate(vertices, start=1):
        on = tuple(sorted(vcon.get(v, ())))
        if len(on) > 2:
            raise FrothError("voronoi: a generated vertex is on more than two walls")
        for cid in on:
            x, y = snaps[cid](x, y)
        specs.append(VertexSpec(v, x, y, constraints=on))
    periods = np.array([[Lx, 0.0], [0.0, Ly]]) if periodic else None
    return build_foam(specs, edges, faces, periods, constraints=constraints, par_names=names,
                      par=np.asarray(par, float))  # fmt: skip


def channel_voronoi(
    n: int,
    seed: int = 0,
    area: float | None = None,
    width: float | None = None,
    obstacle: float | None = None,
    lloyd: int = 0,
) -> tuple[Foam, dict]:
    """``voronoi`` in a channel: periodic along x, between walls at y = 0 and y = width
    (constraints 1 and 2, the second reading the parameter ``height``), with ``obstacle`` R a
    circle of radius R at the channel's centre (constraint 3, (x - ox)^2 + (y - oy)^2 =
    radius^2, reading ox, oy and radius), its boundary wall pieces; n bubbles of mean area
    ``area``, so the channel's length is (n area + pi R^2) / width (docs/scenes.md).

    The bubbles next to the obstacle are a ring of generators at R + d/2 (d = sqrt(area)),
    one per d of circumference, each with its image in the circle (inverted: R^2 / r), so the
    images' cells make the obstacle; the points on it are then put on the circle (along its
    radius) and each wall piece's area counts the circular segment beyond its chord."""
    n = int(n)
    a, d, R, W, Lx, ring = channel_check(n, area, width, obstacle)
    rng = np.random.default_rng(seed)
    ox, oy = 0.5 * Lx, 0.5 * W
    pts = []
    if ring:
        th = (np.arange(ring) + 0.25 * (rng.random(ring) - 0.5)) * 2 * math.pi / ring
        rr = R + 0.5 * d
        pts.append(np.column_stack([ox + rr * np.cos(th), oy + rr * np.sin(th)]))
    need = n - ring
    free = []
    while need > 0:
        cand = rng.random((2 * need + 8, 2)) * [Lx, W]
        dx = np.mod(cand[:, 0] - ox + 0.5 * Lx, Lx) - 0.5 * Lx
        ok = np.hypot(dx, cand[:, 1] - oy) > R + d if R > 0 else np.ones(len(cand), bool)
        take = cand[ok][:need]
        free.append(take)
        need -= len(take)
    pts.extend(free)
    points = np.vstack(pts)

    def images(points):
        out = [(points * [1, -1], 1), (np.column_stack([points[:, 0], 2 * W - points[:, 1]]), 2)]
        if R > 0:
            rel = points[:ring] - [ox, oy]
            r2 = (rel**2).sum(axis=1)
            out.append(([ox, oy] + rel * (R * R / r2)[:, None], 3))
        return out

    for _ in range(int(lloyd)):  # Lloyd steps: each generator to its cell's centroid
        allp = np.vstack([np.vstack([points] + [m for m, _ in images(points)]) + [o * Lx, 0.0]
                          for o in (-1, 0, 1)])  # fmt: skip
        vor = Voronoi(allp)
        centre = len(allp) // 3
        points = _cell_centroids(vor, range(centre, centre + n))
        points[:, 0] = np.mod(points[:, 0], Lx)
        if R > 0:  # no generator nearer the obstacle than a third of a bubble
            _keep_off(points, ox, oy, R + d / 3, Lx)
    mirrors = images(points)
    names = ["height"]
    par = [W]
    items = [_line(1, "y", None, None), _line(2, "y", 0, "height")]
    snaps = {1: lambda x, y: (x, 0.0), 2: lambda x, y: (x, W)}
    if R > 0:
        names += ["ox", "oy", "radius"]
        par += [ox, oy, R]
        items.append(_circle(3, 1, 2, 3, names, Lx))

        def on_circle(x, y):
            t = math.atan2(y - oy, x - ox)
            return ox + R * math.cos(t), oy + R * math.sin(t)

        snaps[3] = on_circle
    foam = mirrored_voronoi(points, mirrors, Lx, 2 * W, True, snaps, items, names, par)
    mu2 = float(geometry.mu2(bubble_areas(foam)))
    report = {"mu2": mu2, "seed": seed, "n": n, "area": a, "lloyd_steps": int(lloyd),
              "box": (Lx, W), "walls": "channel",
              "width": W, "length": Lx}  # fmt: skip
    if R > 0:
        report.update(obstacle=R, obstacle_over_bubble=2 * R / d, ring=ring)
    return foam, report


def channel_check(n: int, area=None, width=None, obstacle=None):
    """Refuse a channel (and obstacle) that cannot be built, before anything is generated:
    (area, d, R, W, Lx, ring) of ``channel_voronoi``'s arguments (docs/limits.md)."""
    n = int(n)
    a = 1.0 / n if area is None else float(area)
    if not a > 0 or not math.isfinite(a):
        raise FrothError(f"voronoi: the mean bubble area must be positive, not {area}")
    d = math.sqrt(a)
    R = 0.0 if obstacle is None else float(obstacle)
    if (obstacle is not None and not R > 0) or not math.isfinite(R):
        raise FrothError(f"voronoi: the obstacle's radius must be positive, not {obstacle}")
    W = math.sqrt(n * a + math.pi * R * R) if width is None else float(width)
    if not W > 0 or not math.isfinite(W):
        raise FrothError(f"voronoi: the channel's width must be positive, not {width}")
    gap = 0.5 * W - R
    if R > 0 and 2 * R >= W:
        raise FrothError(
            f"voronoi: an obstacle of radius {R:g} (diameter {2 * R:g}) does not fit in a "
            f"channel of width {W:g}",
            hint="a smaller obstacle or a wider channel (`channel W`)",
        )
    if R > 0 and gap < OBSTACLE_GAP * d:
        raise FrothError(
            f"voronoi: the obstacle of radius {R:g} leaves a gap of {gap:.4g} to each wall, "
            f"less than one bubble (sqrt(area) = {d:.4g}): bubbles cannot pass it",
            hint=f"a channel of width at least {2 * (R + OBSTACLE_GAP * d):.4g}, a smaller "
            "obstacle, or smaller bubbles",
        )
    Lx = (n * a + math.pi * R * R) / W
    ring = 0
    if R > 0:
        ring = max(3, int(round(2 * math.pi * (R + 0.5 * d) / d)))
        if Lx < 2 * (R + d):
            raise FrothError(
                f"voronoi: {n} bubbles of area {a:g} make a channel {Lx:.4g} long, too short "
                f"for an obstacle of diameter {2 * R:g} and a bubble either side of it",
                hint=f"more bubbles (at least {math.ceil((2 * (R + d) * W - math.pi * R * R) / a)}) "
                "or larger ones",
            )
        if ring >= n:
            raise FrothError(
                f"voronoi: an obstacle of radius {R:g} needs {ring} bubbles around it, and "
                f"there are {n}",
                hint="more bubbles, or a smaller obstacle",
            )
    return a, d, R, W, Lx, ring


# ------------------------------------------------------------------ a honeycomb in a channel
def honeycomb_channel(nx: int, ny: int, area: float | None = None) -> tuple[Foam, dict]:
    """``honeycomb NX NY [area A] channel``: ny rows of nx pointy-topped hexagons of area A
    (one film family parallel to y) in a channel periodic along x (length 2 h nx, h =
    sqrt(3) s / 2, s the hexagon's side) between walls at y = 0 and y = H = 1.5 s (ny + 1)
    (constraints 1 and 2, the second reading ``height``), the rows at heights 1.5 s, 3 s, ...

    The walls lie on the lattice's mirror lines through the rows beyond the first and the
    last, so each generator's image in a wall is a lattice point: the films of the rows
    against a wall run straight down to it at 90 degrees, and the foam is at rest as made
    (straight films, 120 degrees inside, equal pressures). The cells against a wall are the
    lattice's cells extended to it, of area 1.5 A (2 A with one row). (A closed box would put
    its side walls on mirror lines through generators, where this construction meets
    four-fold vertices: not built.)
    """
    for name, v in (("nx", nx), ("ny", ny)):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise FrothError(f"honeycomb: {name} must be a positive whole number, not {v}")
    nx, ny = int(nx), int(ny)
    if nx < 2:
        raise FrothError(
            f"honeycomb ... channel: NX must be at least 2 (hexagons along the channel), not {nx}"
        )
    a = 1.0 / (nx * ny) if area is None else float(area)
    if not a > 0 or not math.isfinite(a):
        raise FrothError(f"honeycomb: the bubble area must be positive, not {area}")
    s = math.sqrt(2.0 * a / (3.0 * math.sqrt(3.0)))
    h = math.sqrt(3.0) * s / 2.0
    Lx, H = 2.0 * h * nx, 1.5 * s * (ny + 1)
    # row j (1..ny) at height 1.5 s j, the odd rows half a cell (h) to the right
    points = np.array(
        [((2 * i + j % 2) * h, 1.5 * s * j) for j in range(1, ny + 1) for i in range(nx)]
    )
    mirrors = [(points * [1, -1], 1), (np.column_stack([points[:, 0], 2 * H - points[:, 1]]), 2)]
    items = [_line(1, "y", None, None), _line(2, "y", 0, "height")]
    snaps = {1: lambda x, y: (x, 0.0), 2: lambda x, y: (x, H)}
    foam = mirrored_voronoi(points, mirrors, Lx, 2 * H, True, snaps, items, ["height"], [H])
    report = {"mu2": float(geometry.mu2(bubble_areas(foam))), "side": s, "nx": nx, "ny": ny,
              "area": a, "n": int(foam.n_bubbles), "box": (Lx, H), "walls": "channel",
              "width": H, "length": Lx}  # fmt: skip
    return foam, report


def honeycomb_box(nx: int, ny: int, area: float | None = None) -> tuple[Foam, dict]:
    """``honeycomb NX NY [area A] walls``: ny rows of pointy-topped hexagons of area A in a
    closed box of walls, x in [0, 2 h nx] and y in [0, 1.5 s (ny + 1)] (constraints 1 to 4
    as ``voronoi ... walls`` has them: y = 0, x = width, y = height, x = 0).

    The bottom and top walls are the channel's (``honeycomb_channel``): on the lattice's
    mirror lines beyond the first and last rows, so the vertical films of the rows against
    them run straight to them at 90 degrees. The side walls are on the lattice's vertical
    mirror lines x = 0 and x = 2 h nx, which run along the vertical films of the odd rows
    (j = 1, 3, ...: nx whole hexagons, their outer films on the walls) and through the
    centres of the even rows' end cells (nx - 1 hexagons and a half-hexagon at each wall).
    The lattice meets no side wall at 90 degrees (no film of it is horizontal): where a
    half-hexagon's slanted film meets a side wall it does so at 60 degrees, four generators
    (a half-cell's, the hexagon's above it and their images) are on one circle there, and the
    foam is not at rest as made; `relax` brings the films there to the wall at 90 degrees.
    (The half-cells' generators are put 1e-10 s inside the walls, so that a generator is not
    its own image; the vertices this splits are one again at 1e-9 of the box.)"""
    for name, v in (("nx", nx), ("ny", ny)):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise FrothError(f"honeycomb: {name} must be a positive whole number, not {v}")
    nx, ny = int(nx), int(ny)
    if nx < 2:
        raise FrothError(f"honeycomb ... walls: NX must be at least 2, not {nx}")
    a = 1.0 / (nx * ny) if area is None else float(area)
    if not a > 0 or not math.isfinite(a):
        raise FrothError(f"honeycomb: the bubble area must be positive, not {area}")
    s = math.sqrt(2.0 * a / (3.0 * math.sqrt(3.0)))
    h = math.sqrt(3.0) * s / 2.0
    Lx, H = 2.0 * h * nx, 1.5 * s * (ny + 1)
    eps = 1e-10 * s
    pts = []
    for j in range(1, ny + 1):
        if j % 2:  # whole hexagons, their outer films on the side walls
            pts += [((2 * i + 1) * h, 1.5 * s * j) for i in range(nx)]
        else:  # a half-hexagon against each side wall
            pts += [(min(max(2 * i * h, eps), Lx - eps), 1.5 * s * j) for i in range(nx + 1)]
    points = np.array(pts)
    names = ["width", "height"]
    items = _wall_constraints(Lx, H)[0]
    snaps = {1: lambda x, y: (x, 0.0), 2: lambda x, y: (Lx, y), 3: lambda x, y: (x, H),
             4: lambda x, y: (0.0, y)}  # fmt: skip
    foam = mirrored_voronoi(points, _box_mirrors(points, Lx, H), Lx, H, False, snaps, items,
                            names, [Lx, H])  # fmt: skip
    report = {"mu2": float(geometry.mu2(bubble_areas(foam))), "side": s, "nx": nx, "ny": ny,
              "area": a, "n": int(foam.n_bubbles), "box": (Lx, H), "walls": "box"}  # fmt: skip
    return foam, report


# ----------------------------------------------------- an annulus: the circular Couette cell
ANNULUS_GAP = 3.0  # the gap R2 - R1: at least this many bubble sizes (no bubble on both walls)


def _centred_circle(cid: int, prad: int, name: str) -> Constraint:
    """The circle x^2 + y^2 = name^2 (the parameter of index prad), about the origin."""
    P, K = C.OP_PAR, C.OP_CONST
    code = [C.OP_X, K, C.OP_POW, C.OP_Y, K, C.OP_POW, C.OP_ADD, P, K, C.OP_POW, C.OP_SUB]
    val = [0, 2, 0, 0, 2, 0, 0, prad, 2, 0, 0]
    return Constraint(cid, f"x^2 + y^2 = {name}^2", np.array(code, np.int64),
                      np.array(val, float))  # fmt: skip


def annulus_check(n: int, inner, outer) -> tuple[float, float, float, float, int, int]:
    """Refuse an annulus that cannot be built, before anything is generated: (R1, R2, area,
    d, ring1, ring2) of ``annulus_voronoi``'s arguments (docs/limits.md)."""
    n = int(n)
    R1, R2 = float(inner), float(outer)
    if not (R1 > 0 and math.isfinite(R1)):
        raise FrothError(f"voronoi: the annulus' inner radius must be positive, not {inner}")
    if not (R2 > R1 and math.isfinite(R2)):
        raise FrothError(
            f"voronoi: the annulus' outer radius ({outer}) must be larger than its inner "
            f"radius ({inner})"
        )
    a = math.pi * (R2 * R2 - R1 * R1) / n
    d = math.sqrt(a)
    if R2 - R1 < ANNULUS_GAP * d:
        raise FrothError(
            f"voronoi: {n} bubbles in the annulus {R1:g} < r < {R2:g} are of size sqrt(area) "
            f"= {d:.4g}, and the gap {R2 - R1:.4g} holds fewer than {ANNULUS_GAP:g} of them",
            hint=f"more bubbles (at least "
            f"{math.ceil(math.pi * (R2 + R1) * ANNULUS_GAP**2 / (R2 - R1))}) or a wider gap",
        )
    ring1 = max(3, int(round(2 * math.pi * (R1 + 0.5 * d) / d)))
    ring2 = max(3, int(round(2 * math.pi * (R2 - 0.5 * d) / d)))
    return R1, R2, a, d, ring1, ring2


def annulus_voronoi(n: int, seed: int = 0, inner: float = 1.0, outer: float = 2.0,
                    lloyd: int = 0) -> tuple[Foam, dict]:  # fmt: skip
    """``voronoi`` in an annulus (the circular Couette cell), in the plane: n bubbles between
    the circles x^2 + y^2 = r_inner^2 (constraint 1) and x^2 + y^2 = r_outer^2 (constraint 2),
    their mean area pi (R2^2 - R1^2) / n (docs/scenes.md, "Circular Couette").

    Built as the channel's obstacle is: a ring of generators a half bubble from each circle,
    one per bubble size d of its circumference, the others uniform in area farther than d
    from both; `lloyd K` moves each to its cell's centroid K times (none nearer a wall than
    d / 3). Every generator has its image in each circle (inverted: R^2 / r), so the images'
    cells make the walls; the points on them are then put on the circles along the radius and
    each wall piece's area counts the circular segment beyond its chord."""
    n = int(n)
    R1, R2, a, d, ring1, ring2 = annulus_check(n, inner, outer)
    if ring1 + ring2 >= n:
        raise FrothError(
            f"voronoi: the annulus needs {ring1 + ring2} bubbles along its walls, and there "
            f"are {n}",
            hint="more bubbles, or a narrower annulus",
        )
    rng = np.random.default_rng(seed)

    def ring(k, r):
        th = (np.arange(k) + 0.25 * (rng.random(k) - 0.5)) * 2 * math.pi / k
        return np.column_stack([r * np.cos(th), r * np.sin(th)])

    need = n - ring1 - ring2
    lo, hi = R1 + d, R2 - d
    r = np.sqrt(lo * lo + rng.random(need) * (hi * hi - lo * lo))  # uniform in area
    th = rng.random(need) * 2 * math.pi
    points = np.vstack([ring(ring1, R1 + 0.5 * d), ring(ring2, R2 - 0.5 * d),
                        np.column_stack([r * np.cos(th), r * np.sin(th)])])  # fmt: skip

    def images(points):
        r2 = (points**2).sum(axis=1)[:, None]
        return [(points * (R1 * R1 / r2), 1), (points * (R2 * R2 / r2), 2)]

    for _ in range(int(lloyd)):  # Lloyd steps: each generator to its cell's centroid
        vor = Voronoi(np.vstack([points] + [m for m, _ in images(points)]))
        points = _cell_centroids(vor, range(n))
        rad = np.hypot(points[:, 0], points[:, 1])  # no generator nearer a wall than d / 3
        clamped = np.clip(rad, R1 + d / 3, R2 - d / 3)
        points *= (clamped / rad)[:, None]

    def on(R):
        def snap(x, y):
            t = math.atan2(y, x)
            return R * math.cos(t), R * math.sin(t)

        return snap

    names = ["r_inner", "r_outer"]
    items = [_centred_circle(1, 0, "r_inner"), _centred_circle(2, 1, "r_outer")]
    foam = mirrored_voronoi(points, images(points), 2 * R2, 2 * R2, False, {1: on(R1), 2: on(R2)},
                            items, names, [R1, R2])  # fmt: skip
    mu2 = float(geometry.mu2(bubble_areas(foam)))
    report = {"mu2": mu2, "seed": seed, "n": n, "area": a, "lloyd_steps": int(lloyd),
              "walls": "annulus", "inner": R1, "outer": R2,
              "rings": (ring1, ring2)}  # fmt: skip
    return foam, report
