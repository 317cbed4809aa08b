"""Assemble a Foam from datafile elements (vertices, edges, faces) and check it on load."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from froth.errors import FrothError, SourceLoc
from froth.mesh.constraints import Constraint, Constraints
from froth.mesh.foam import Foam
from froth.mesh.geometry import bubble_areas

AREA_SUM_RTOL = 1e-8  # bubble areas must tile the torus to this relative precision


@dataclass
class EdgeSpec:
    """One datafile edge: a straight segment between two vertex ids."""

    id: int
    a: int  # vertex id
    b: int  # vertex id
    wrap: tuple[int, int] = (0, 0)
    tension: float = 1.0
    mass: float | None = None  # surfactant mass; None = Gamma_eq * length
    loc: SourceLoc | None = None
    constraints: tuple[int, ...] = ()  # constraint ids (1-based, as in the file)


@dataclass
class FaceSpec:
    """One datafile face: a signed loop of edge ids."""

    id: int
    edges: list[int]  # signed edge ids
    area: float | None = None  # target area; None = the area as given
    loc: SourceLoc | None = None
    free: bool = False  # no target area (target_area 0: a free bubble, SE's body without volume)


@dataclass
class VertexSpec:
    id: int
    x: float
    y: float
    fixed: bool = False
    loc: SourceLoc | None = None
    constraints: tuple[int, ...] = ()  # constraint ids (1-based, as in the file)


def build_foam(
    vertices: list[VertexSpec],
    edges: list[EdgeSpec],
    faces: list[FaceSpec],
    periods: np.ndarray | None = None,
    *,
    E_hat: float | None = None,
    constraints: list[Constraint] | None = None,
    par_names: list[str] | None = None,
    par: np.ndarray | None = None,
) -> Foam:
    """Assemble a Foam from datafile elements and check it (docs/datafile.md, "Checks on load").

    Point order is vertex order; films are discovered as chains of edges through vertices
    with exactly two edges, in the order of their first edge. Raises FrothError with the
    location of the offending element.

    With ``constraints`` (``froth.mesh.constraints``; their ids are the ones vertices and
    edges name): a film of zero tension is a wall piece on the constraint its edges (or all its
    points) are on, and so is a film of positive tension whose edges name a constraint (a
    wall piece with a wall energy, its tension times its chords' length); a film may end at
    a point on a constraint; where two edges of different tension meet, two films meet at a
    vertex.
    """
    vid, pos, fixed, periods = _index_vertices(vertices, periods)
    eid, ea, eb = _index_edges(edges, vid, periods)
    cons_ids = {c.id: i for i, c in enumerate(constraints or [])}
    vcon = _vertex_constraints(vertices, cons_ids)
    inc, is_vertex = _incidence(vertices, fixed, ea, eb, edges, vcon)
    films = _films(edges, ea, eb, inc, is_vertex)
    seg_wrap = films.seg_wrap
    length = _seg_lengths(pos, films.seg_a, films.seg_b, seg_wrap, periods)
    for s in range(len(length)):
        if length[s] == 0.0:
            e = edges[films.seg_edge[s]]
            raise FrothError(f"edge {e.id} has zero length", e.loc)
    mass = np.array(
        [length[s] if m is None else m for s, m in enumerate(films.seg_mass)], dtype=float
    )
    if E_hat is not None:
        _check_tensions(edges, films, length, mass, float(E_hat))
    sides = _bubbles(faces, vertices, edges, eid, films, is_vertex)
    foam = Foam(
        pos=pos,
        fixed=fixed,
        is_vertex=is_vertex,
        seg_a=films.seg_a,
        seg_b=films.seg_b,
        seg_wrap=seg_wrap,
        seg_mass=mass,
        film_start=films.film_start,
        film_tension=np.array(films.film_tension, dtype=float),
        film_left=sides.film_left,
        film_right=sides.film_right,
        bubble_start=np.array(sides.bubble_start, dtype=np.int64),
        bubble_film=np.array(sides.bubble_film, dtype=np.int64),
        bubble_sign=np.array(sides.bubble_sign, dtype=np.int64),
        target_area=np.zeros(len(faces)),
        periods=periods,
    )
    if constraints or any(t <= 0 for t in films.film_tension):
        foam.constraints = _walls(foam, edges, films, vcon, constraints or [], cons_ids)
        foam.constraints.par_names = list(par_names or [])
        foam.constraints.par = np.asarray(par if par is not None else [], float)
    area = bubble_areas(foam)
    _set_target_areas(foam, faces, area)
    if faces and periods is not None:
        _check_torus(foam, faces, edges, films)
    if periods is not None and foam.constraints is None:
        _check_tiling(foam, area)  # (with walls the bubbles fill the channel, not the box)
    return foam


def _index_vertices(vertices: list[VertexSpec], periods):
    """Vertex id -> point index, the (P, 2) positions, the fixed flags and the periods
    (checked: two independent vectors, or None)."""
    vid: dict[int, int] = {}
    for v in vertices:
        if v.id in vid:
            raise FrothError(f"duplicate vertex id {v.id}", v.loc)
        vid[v.id] = len(vid)
    P = len(vertices)
    pos = np.array([[v.x, v.y] for v in vertices], dtype=float).reshape(P, 2)
    fixed = np.array([v.fixed for v in vertices], dtype=bool)
    if periods is not None:
        periods = np.asarray(periods, dtype=float)
        if periods.shape != (2, 2) or abs(np.linalg.det(periods)) < 1e-300:
            raise FrothError("the torus periods must be two independent vectors")
    return vid, pos, fixed, periods


def _index_edges(edges: list[EdgeSpec], vid: dict[int, int], periods):
    """Edge id -> edge index, and each edge's two point indices; every edge checked."""
    eid: dict[int, int] = {}
    ea = np.empty(len(edges), dtype=np.int64)
    eb = np.empty(len(edges), dtype=np.int64)
    for k, e in enumerate(edges):
        if e.id in eid:
            raise FrothError(f"duplicate edge id {e.id}", e.loc)
        eid[e.id] = k
        for end in (e.a, e.b):
            if end not in vid:
                raise FrothError(f"edge {e.id} uses undefined vertex {end}", e.loc)
        ea[k], eb[k] = vid[e.a], vid[e.b]
        if ea[k] == eb[k] and tuple(e.wrap) == (0, 0):
            raise FrothError(f"edge {e.id} starts and ends at vertex {e.a}", e.loc)
        if periods is None and tuple(e.wrap) != (0, 0):
            raise FrothError(f"edge {e.id} has a wrap but there is no torus", e.loc)
        if e.tension == 0 and not e.constraints:
            raise FrothError(
                f"edge {e.id} has tension 0 but is on no constraint: an edge without tension "
                "is a piece of a wall, on the constraint it lies on",
                e.loc,
                hint="add `constraint N` to the edge (or give it a positive tension)",
            )
        if not e.tension >= 0:
            raise FrothError(f"edge {e.id} needs a positive tension, not {e.tension}", e.loc)
        if e.mass is not None and not e.mass > 0:
            raise FrothError(f"edge {e.id} needs a positive surfactant mass, not {e.mass}", e.loc)
    return eid, ea, eb


def _check_tensions(edges, films, length, mass, E_hat: float) -> None:
    """Refuse an edge whose tension at ``E_hat`` is not positive: gamma = gamma_eq (1 - E_hat
    ln Gamma), Gamma = mass / length (Eq. 6). A film with no positive tension has no
    equilibrium (SE's refine copies the extensive surfactant to both halves of an edge,
    doubling Gamma: at E_hat 1 a Gamma above e gives a negative tension)."""
    if E_hat == 0.0 or not len(length):
        return
    conc = mass / length
    with np.errstate(divide="ignore", invalid="ignore"):
        gamma = 1.0 - E_hat * np.log(conc)
    wall = np.array([_is_piece(edges[k]) for k in films.seg_edge], dtype=bool)
    bad = np.nonzero(~(gamma > 0) & ~wall)[0]  # (a wall piece has no surfactant: see _walls)
    if len(bad):
        s = int(bad[0])
        e = edges[films.seg_edge[s]]
        raise FrothError(
            f"edge {e.id} has tension {e.tension * gamma[s]:.4g} at E_hat {E_hat:g}: its "
            f"surfactant {mass[s]:.6g} on length {length[s]:.6g} is concentration "
            f"{conc[s]:.4g}, and a film's tension must be positive"
            + (f" (the first of {len(bad)} such edges)" if len(bad) > 1 else ""),
            e.loc,
            hint="Surface Evolver's refine copies an edge's surfactant to both halves "
            "(doubling its concentration), and its dump drops froth's `// froth: E_hat` "
            "line: `set E_hat` to the foam's value before `load`, or load froth's own dump",
        )


def _vertex_constraints(vertices: list[VertexSpec], cons_ids: dict[int, int]) -> np.ndarray:
    """(P, 2) the constraint indices each vertex names (-1: none); at most two (a corner)."""
    out = np.full((len(vertices), 2), -1, np.int64)
    for p, v in enumerate(vertices):
        ids = list(dict.fromkeys(v.constraints))
        if len(ids) > 2:
            raise FrothError(
                f"vertex {v.id} is on {len(ids)} constraints; a point can be on two at most "
                "(a corner)",
                v.loc,
            )
        for k, c in enumerate(ids):
            if c not in cons_ids:
                raise FrothError(f"vertex {v.id}: there is no constraint {c}", v.loc)
            out[p, k] = cons_ids[c]
    return out


def _is_piece(e: EdgeSpec) -> bool:
    """Whether edge e is (part of) a wall piece: of tension 0, or on a constraint it names
    (a wall piece of positive tension: a wall energy, docs/scenes.md)."""
    return e.tension == 0 or bool(e.constraints)


def _walls(foam: Foam, edges, films, vcon: np.ndarray, constraints, cons_ids) -> Constraints:
    """The constraints of a loaded foam: each zero-tension film, and each film whose edges
    name a constraint, a wall piece on the constraint its edges name (a zero-tension one: or
    all its points are on), its end vertices on it too."""
    F = foam.n_films
    film_con = np.full(F, -1, np.int64)
    vcon = vcon.copy()
    for f in range(F):
        lo, hi = foam.film_start[f], foam.film_start[f + 1]
        first = edges[films.seg_edge[lo]]
        named = [set(edges[films.seg_edge[s]].constraints) for s in range(lo, hi)]
        t = films.film_tension[f]
        if t < 0:
            raise FrothError(f"edge {first.id} has a negative tension {t:g}", first.loc)
        if t > 0 and not any(named):
            continue  # a film (a chain of edges names one set of constraints: _incidence)
        common = set.intersection(*named) if all(named) else set()
        if not common:  # no edge names it: the constraint all the film's points are on
            pts = [foam.seg_a[s] for s in range(lo, hi)] + [foam.seg_b[hi - 1]]
            sets = [set(int(c) for c in vcon[p] if c >= 0) for p in pts]
            inter = set.intersection(*sets)
            if not inter:
                raise FrothError(
                    f"edge {first.id} has tension 0 but is on no constraint: an edge without "
                    "tension is a piece of a wall, on the constraint it lies on",
                    first.loc,
                    hint="add `constraint N` to the edge (or `tension 1` if it is a film)",
                )
            c = min(inter)
        else:
            ids = sorted(common)
            missing = [i for i in ids if i not in cons_ids]
            if missing:
                raise FrothError(f"edge {first.id}: there is no constraint {missing[0]}", first.loc)
            c = cons_ids[ids[0]]
        film_con[f] = c
        for p in (foam.seg_a[lo], foam.seg_b[hi - 1]):  # its ends are on its constraint
            if c not in vcon[p]:
                free = np.flatnonzero(vcon[p] < 0)
                if not len(free):
                    raise FrothError(
                        f"edge {first.id}: its end is already on two other constraints",
                        first.loc,
                    )
                vcon[p, free[0]] = c
    vcon[~foam.is_vertex] = -1
    return Constraints(list(constraints), [], np.zeros(0), vcon, film_con)


def _incidence(
    vertices: list[VertexSpec],
    fixed: np.ndarray,
    ea: np.ndarray,
    eb: np.ndarray,
    edges: list[EdgeSpec] | None = None,
    vcon: np.ndarray | None = None,
):
    """point -> [(edge index, +1 if the edge starts there else -1)], and which points are
    film ends (fixed, not on exactly two edges, or where edges of different tensions meet);
    the degrees checked (a film may end at a fixed point or a point on a constraint)."""
    P = len(vertices)
    inc: list[list[tuple[int, int]]] = [[] for _ in range(P)]
    for k in range(len(ea)):
        inc[ea[k]].append((k, +1))
        inc[eb[k]].append((k, -1))
    is_vertex = np.zeros(P, dtype=bool)
    for p in range(P):
        deg = len(inc[p])
        v = vertices[p]
        if deg == 0:
            raise FrothError(f"vertex {v.id} is on no edge", v.loc)
        # a corner (a point on two curves) carries a wall piece on each and may end two films
        # there, as a Surface Evolver vertex on two constraints may: it is held (pinned) as
        # any corner is, so it needs no 120-degree balance (docs/scenes.md, "Two films at a
        # corner")
        corner = vcon is not None and vcon[p, 1] >= 0
        if deg > 3 and not (corner and deg == 4):
            raise FrothError(
                f"vertex {v.id} has {deg} edges; dry-foam vertices have three films"
                + (", and a corner two wall pieces and at most two films" if corner else ""),
                v.loc,
                hint="split the vertex: end each film beyond the first two at its own point on "
                "a wall (`constraint N`), joined to the corner by a wall piece"
                if corner
                else None,
            )
        if deg == 4 and edges is not None:
            pieces = sum(_is_piece(edges[k]) for k, _ in inc[p])
            if pieces != 2:
                raise FrothError(
                    f"vertex {v.id} is a corner with 4 edges, {pieces} of them wall pieces "
                    "(tension 0, or on a constraint): a corner with two films carries one wall "
                    "piece on each of "
                    "its two constraints",
                    v.loc,
                )
        held = fixed[p] or (vcon is not None and vcon[p, 0] >= 0)
        if deg == 1 and not held:
            raise FrothError(
                f"vertex {v.id} ends a film but is not fixed", v.loc, hint="add `fixed`"
            )
        is_vertex[p] = fixed[p] or deg != 2
        if deg == 2 and edges is not None:
            (k1, _), (k2, _) = inc[p]
            is_vertex[p] |= edges[k1].tension != edges[k2].tension
            # a film's point on a constraint is a vertex (two films meet there); inside a
            # wall piece it is an interior point (the piece is on the constraint)
            is_vertex[p] |= held and not fixed[p] and not _is_piece(edges[k1])
            is_vertex[p] |= _is_piece(edges[k1]) != _is_piece(edges[k2])
            # a corner (a point on two curves), or where wall pieces of two curves meet
            is_vertex[p] |= vcon is not None and vcon[p, 1] >= 0
            is_vertex[p] |= set(edges[k1].constraints) != set(edges[k2].constraints)
    return inc, is_vertex


@dataclass
class _Films:
    """The segments in film order (from ``_films``) and where each edge went."""

    seg_a: np.ndarray
    seg_b: np.ndarray
    seg_wrap: np.ndarray  # (S, 2)
    seg_mass: list  # float or None (Gamma_eq * length) per segment
    seg_edge: list[int]  # segment -> edge index
    film_start: np.ndarray
    film_tension: list[float]
    edge_seg: np.ndarray  # edge -> segment
    edge_dir: np.ndarray  # +1 edge along the film, -1 against

    @property
    def seg_film(self) -> np.ndarray:
        return np.repeat(np.arange(len(self.film_start) - 1), np.diff(self.film_start))


def _films(edges: list[EdgeSpec], ea, eb, inc, is_vertex: np.ndarray) -> _Films:
    """The films: chains of edges through two-edge points, in the order of their first
    edge. A closed film with no vertex gets its first point as its vertex (in
    ``is_vertex``)."""
    edge_seg = np.full(len(edges), -1, dtype=np.int64)
    edge_dir = np.zeros(len(edges), dtype=np.int64)
    seg_a, seg_b, seg_wrap, seg_mass, seg_edge = [], [], [], [], []
    film_start = [0]
    film_tension = []
    for k0 in range(len(edges)):
        if edge_seg[k0] >= 0:
            continue
        chain = _chain(k0, ea, eb, inc, is_vertex)
        tension = edges[chain[0][0]].tension
        for k, d in chain:
            e = edges[k]
            if e.tension != tension:
                raise FrothError(
                    f"edges {edges[chain[0][0]].id} and {e.id} are one film but have different "
                    "tensions",
                    e.loc,
                )
            edge_seg[k] = len(seg_a)
            edge_dir[k] = d
            a, b = (ea[k], eb[k]) if d > 0 else (eb[k], ea[k])
            w = np.asarray(e.wrap, dtype=np.int64) * d
            seg_a.append(a)
            seg_b.append(b)
            seg_wrap.append(w)
            seg_mass.append(e.mass)
            seg_edge.append(k)
        if not is_vertex[seg_a[film_start[-1]]]:
            # a closed film with no vertex: its first point becomes its vertex
            is_vertex[seg_a[film_start[-1]]] = True
        film_start.append(len(seg_a))
        film_tension.append(tension)
    S = len(seg_a)
    return _Films(
        seg_a=np.array(seg_a, dtype=np.int64),
        seg_b=np.array(seg_b, dtype=np.int64),
        seg_wrap=np.array(seg_wrap, dtype=np.int64).reshape(S, 2),
        seg_mass=seg_mass,
        seg_edge=seg_edge,
        film_start=np.array(film_start, dtype=np.int64),
        film_tension=film_tension,
        edge_seg=edge_seg,
        edge_dir=edge_dir,
    )


def _chain(k0: int, ea, eb, inc, is_vertex: np.ndarray) -> list[tuple[int, int]]:
    """The film through edge k0 as [(edge, +1 along it or -1 against)], from a vertex to a
    vertex (or once round a closed loop)."""

    def other_edge(p: int, k: int) -> tuple[int, int]:
        (k1, s1), (k2, s2) = inc[p]
        return (k2, s2) if k1 == k else (k1, s1)

    # walk backwards from the start of edge k0 to a vertex (or round a closed loop)
    k, d = k0, +1
    while True:
        p = ea[k] if d > 0 else eb[k]
        if is_vertex[p]:
            break
        k2, s2 = other_edge(p, k)
        # the previous edge must end at p when followed along the film
        k, d = k2, -s2
        if k == k0:
            break
    start_k, start_d = k, d
    chain = []
    k, d = start_k, start_d
    while True:
        chain.append((k, d))
        p = eb[k] if d > 0 else ea[k]
        if is_vertex[p]:
            break
        k2, s2 = other_edge(p, k)
        k, d = k2, s2
        if k == start_k:
            break
    return chain


def _seg_lengths(pos, seg_a, seg_b, seg_wrap, periods) -> np.ndarray:
    d = pos[seg_b] - pos[seg_a]
    if periods is not None:
        d = d + seg_wrap @ periods
    return np.hypot(d[:, 0], d[:, 1])


@dataclass
class _Sides:
    """Each film's bubble on its left and right, and each bubble's films (from ``_bubbles``)."""

    film_left: np.ndarray
    film_right: np.ndarray
    bubble_start: list[int]
    bubble_film: list[int]
    bubble_sign: list[int]


def _bubbles(faces, vertices, edges, eid, films: _Films, is_vertex) -> _Sides:
    """The bubbles: each face a closed loop of whole films, each film side used once."""
    F = len(films.film_start) - 1
    seg_film = films.seg_film
    sides = _Sides(np.full(F, -1, dtype=np.int64), np.full(F, -1, dtype=np.int64), [0], [], [])
    fid: dict[int, int] = {}
    for b, face in enumerate(faces):
        if face.id in fid:
            raise FrothError(f"duplicate face id {face.id}", face.loc)
        fid[face.id] = b
        if not face.edges:
            raise FrothError(f"face {face.id} has no edges", face.loc)
        steps = []  # (segment, direction along the film)
        for se in face.edges:
            if abs(se) not in eid or se == 0:
                raise FrothError(f"face {face.id} uses undefined edge {abs(se)}", face.loc)
            k = eid[abs(se)]
            steps.append((films.edge_seg[k], films.edge_dir[k] * (1 if se > 0 else -1), se))
        _check_closed(face, steps, vertices, films)
        for f, dirn in _face_films(face, steps, films, seg_film, is_vertex):
            side = sides.film_left if dirn > 0 else sides.film_right
            if side[f] >= 0:
                e = edges[films.seg_edge[films.film_start[f]]]
                raise FrothError(
                    f"face {face.id} uses the film of edge {e.id} in the same direction as face "
                    f"{faces[side[f]].id}",
                    face.loc,
                )
            side[f] = b
            sides.bubble_film.append(f)
            sides.bubble_sign.append(dirn)
        sides.bubble_start.append(len(sides.bubble_film))
    return sides


def _check_closed(face: FaceSpec, steps, vertices, films: _Films) -> None:
    """A face's loop closes through its points and through its wraps."""
    seg_a, seg_b = films.seg_a, films.seg_b
    wsum = np.zeros(2, dtype=np.int64)
    for i, (s, dirn, se) in enumerate(steps):
        s2, dir2, se2 = steps[(i + 1) % len(steps)]
        end = seg_b[s] if dirn > 0 else seg_a[s]
        start2 = seg_a[s2] if dir2 > 0 else seg_b[s2]
        if end != start2:
            raise FrothError(
                f"face {face.id} does not close: edge {se} ends at vertex "
                f"{vertices[end].id} but edge {se2} starts at vertex {vertices[start2].id}",
                face.loc,
            )
        wsum += films.seg_wrap[s] * dirn
    if wsum.any():
        raise FrothError(
            f"face {face.id} does not close through its wraps (they add up to "
            f"{tuple(int(x) for x in wsum)}, not (0, 0))",
            face.loc,
        )


def _face_films(face: FaceSpec, steps, films: _Films, seg_film, is_vertex) -> list:
    """A closed face's loop as [(film, +1 or -1)]: rotated to start at a film end, its
    segments grouped into whole films."""
    seg_a, seg_b, film_start = films.seg_a, films.seg_b, films.film_start
    n = len(steps)
    first = None
    for i, (s, dirn, _) in enumerate(steps):
        p = seg_a[s] if dirn > 0 else seg_b[s]
        if is_vertex[p]:
            first = i
            break
    if first is None:
        raise FrothError(f"face {face.id} touches no vertex", face.loc)
    steps = steps[first:] + steps[:first]
    i = 0
    loop = []
    while i < n:
        s, dirn, se = steps[i]
        f = int(seg_film[s])
        lo, hi = film_start[f], film_start[f + 1]
        want = list(range(lo, hi)) if dirn > 0 else list(range(hi - 1, lo - 1, -1))
        got = [st[0] for st in steps[i : i + len(want)]]
        dirs = [st[1] for st in steps[i : i + len(want)]]
        if got != want or any(x != dirn for x in dirs):
            raise FrothError(
                f"face {face.id} enters the film of edge {abs(se)} but does not follow it "
                "from one vertex to the other",
                face.loc,
            )
        loop.append((f, dirn))
        i += len(want)
    return loop


def _set_target_areas(foam: Foam, faces: list[FaceSpec], area: np.ndarray) -> None:
    """Every bubble's area positive; its target area the face's, or the area as given."""
    for b, face in enumerate(faces):
        if not area[b] > 0:
            raise FrothError(
                f"face {face.id} has area {area[b]:.6g}; a bubble's area must be positive",
                face.loc,
                hint="list its edges counter-clockwise (reverse the loop and every sign)",
            )
        if face.area is not None and not face.area > 0:
            raise FrothError(
                f"face {face.id} has target area {face.area}; it must be positive", face.loc
            )
        if face.free:
            foam.target_area[b] = 0.0
            continue
        foam.target_area[b] = area[b] if face.area is None else face.area


def _check_torus(foam: Foam, faces, edges, films: _Films) -> None:
    """On a torus every film borders two bubbles, and V - E + F = 0."""
    F = len(films.film_start) - 1
    wall = foam.constraints.film_con if foam.constraints is not None else np.full(F, -1)
    for f in range(F):
        if wall[f] >= 0:  # a wall piece: a bubble on one side, the outside on the other
            continue
        if foam.film_left[f] < 0 or foam.film_right[f] < 0:
            e = edges[films.seg_edge[films.film_start[f]]]
            n_faces = int(foam.film_left[f] >= 0) + int(foam.film_right[f] >= 0)
            raise FrothError(
                f"the film of edge {e.id} is on {n_faces} face(s); on a torus every film "
                "borders two bubbles, once in each direction",
                e.loc,
            )
    holes = _wall_holes(foam, wall)
    if foam.euler != -holes:
        must = "0" if not holes else f"-{holes} (one less for each of its {holes} obstacle(s))"
        raise FrothError(
            f"V - E + F = {foam.n_vertices} - {F} + {len(faces)} = {foam.euler}; on a torus "
            f"it must be {must}"
        )


def _wall_holes(foam: Foam, wall: np.ndarray) -> int:
    """How many closed loops of wall pieces do not wrap round the torus: the obstacles, each
    a hole in the foam (a channel's walls wrap along x and are no hole). Each loop's vertices
    are given lattice offsets along its films' wraps; a loop that comes back to its start at
    another offset wraps."""
    walls = np.flatnonzero(wall >= 0)
    if len(walls) == 0:
        return 0
    a, b = foam.film_vertices()
    wrap = np.zeros((foam.n_films, 2), np.int64)
    np.add.at(wrap, np.repeat(np.arange(foam.n_films), np.diff(foam.film_start)), foam.seg_wrap)
    adj: dict[int, list[tuple[int, np.ndarray]]] = {}
    for f in walls:
        adj.setdefault(int(a[f]), []).append((int(b[f]), wrap[f]))
        adj.setdefault(int(b[f]), []).append((int(a[f]), -wrap[f]))
    seen: dict[int, np.ndarray] = {}
    holes = 0
    for start in adj:
        if start in seen:
            continue
        seen[start] = np.zeros(2, np.int64)
        todo, closed = [start], True
        while todo:
            u = todo.pop()
            for v, w in adj[u]:
                if v not in seen:
                    seen[v] = seen[u] + w
                    todo.append(v)
                elif not np.array_equal(seen[v], seen[u] + w):
                    closed = False
        holes += int(closed)
    return holes


def _check_tiling(foam: Foam, area: np.ndarray) -> None:
    """On a torus the bubbles tile the box: their areas add up to the box area (to
    AREA_SUM_RTOL); a torus with no bubbles is no foam. (Target areas need not tile: a
    Surface Evolver body without a volume constraint, or a run in gas-pressure mode, leaves
    them apart from the box area.)"""
    box = foam.box_area
    if not (np.isfinite(box) and box > 0):
        raise FrothError(f"the torus box area is {box:.6g}; it must be a positive finite number")
    if foam.n_bubbles == 0:
        raise FrothError(
            "the torus has no bubbles (no faces); on a torus the bubbles must tile the box",
            hint="add the faces, or drop `torus` for a foam without periodic boundaries",
        )
    with np.errstate(all="ignore"):
        total = float(np.sum(area))
    if not (np.isfinite(total) and abs(total - box) <= AREA_SUM_RTOL * box):
        raise FrothError(
            f"the bubble areas add up to {total:.10g} but the box area is {box:.10g}",
            hint="a face is missing, repeated or overlaps another",
        )
