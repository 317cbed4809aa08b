"""T2s (froth.kernel.t2): a three-sided bubble removed, its films joined at one vertex.

The invariants a T2 must keep are exact statements (docs/coarsening.md): V - E + F unchanged
(-2 vertices, -3 films, -1 bubble), the total surfactant and the total target area (the gas)
conserved to rounding, every neighbour one side fewer, the foam valid (froth.mesh.validate);
and a T2 that would leave an invalid foam is refused with the reason."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import froth_run

import froth
from froth.interp.checkpoint import decode_foam, encode_foam
from froth.interp.session import Session
from froth.kernel.t2 import (
    T2Blocked,
    area_threshold,
    lens_threshold,
    t2,
    t2_candidates,
    t2_reason,
)
from froth.mesh.geometry import bubble_areas
from froth.mesh.validate import validate


@pytest.fixture(scope="module")
def relaxed():
    # a Voronoi foam with one three-sided bubble (bubble 14) after a short relax
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 60 seed 3 area 0.09\nrelax 0.1\n")
    foam = s.foam.copy()
    s.close()
    return foam


def test_a_t2_keeps_the_euler_characteristic_the_gas_and_the_surfactant(relaxed):
    foam = relaxed.copy()
    sides = np.diff(foam.bubble_start)
    assert list(np.flatnonzero(sides == 3)) == [13]  # the foam's one three-sided bubble
    b = 13
    across = {int(foam.film_left[f]) if foam.film_right[f] == b else int(foam.film_right[f])
              for f in foam.bubble_film[foam.bubble_start[b] : foam.bubble_start[b + 1]]}  # fmt: skip
    before = (foam.n_vertices, foam.n_films, foam.n_bubbles, foam.euler)
    mass, gas = foam.seg_mass.sum(), foam.target_area.sum()
    area = bubble_areas(foam)[b]
    ev = t2(foam, b)
    validate(foam)  # every invariant of the mesh (loops closed, areas summing to the box)
    assert (foam.n_vertices, foam.n_films, foam.n_bubbles) == (
        before[0] - 2,
        before[1] - 3,
        before[2] - 1,
    )
    assert foam.euler == before[3] == 0  # a torus
    # rounding only: sums of a few hundred terms, moved in thirds
    assert abs(foam.seg_mass.sum() - mass) <= 1e-14 * mass
    assert abs(foam.target_area.sum() - gas) <= 1e-14 * gas
    assert ev.bubble == b and ev.area == pytest.approx(area, rel=1e-15)
    assert set(ev.neighbours) == across
    # each neighbour lost the side it shared (indices after b move down by one)
    new_sides = np.diff(foam.bubble_start)
    for n in across:
        assert new_sides[n - (n > b)] == sides[n] - 1


def test_the_areas_sum_to_the_box_after_a_t2_to_rounding(relaxed):
    # the vanished bubble's area (0.0399 here: a large one, to test the geometry) goes to its
    # neighbours with the vertex's move; the box is tiled exactly as before
    foam = relaxed.copy()
    t2(foam, 13)
    assert bubble_areas(foam).sum() == pytest.approx(foam.box_area, rel=1e-14)


def test_t2s_that_would_leave_an_invalid_foam_are_refused_with_the_reason(relaxed):
    foam = relaxed.copy()
    sides = np.diff(foam.bubble_start)
    four = int(np.flatnonzero(sides == 4)[0])
    assert (
        t2_reason(foam, four) == "it has 4 sides, and a T2 removes a bubble of two or three sides"
    )
    with pytest.raises(T2Blocked, match=rf"bubble {four + 1} cannot vanish: it has 4 sides"):
        t2(foam, four)
    # fixed points on its films: two of its vertices, or a point inside a film (one fixed
    # vertex is kept: tests/test_t2_walls.py)
    fixed = relaxed.copy()
    films = fixed.bubble_film[fixed.bubble_start[13] : fixed.bubble_start[14]]
    fixed.fixed[fixed.seg_a[fixed.film_start[films[:2]]]] = True
    assert t2_reason(fixed, 13) == "two of its vertices are fixed"
    inside = relaxed.copy()
    f = max(films, key=lambda f: inside.film_start[f + 1] - inside.film_start[f])
    assert inside.film_start[f + 1] - inside.film_start[f] >= 2  # (it has an interior point)
    inside.fixed[inside.seg_b[inside.film_start[f]]] = True
    assert t2_reason(inside, 13) == "a point inside one of its films is fixed"


def test_only_three_sided_bubbles_below_the_threshold_are_candidates(relaxed):
    # the threshold is the equilateral triangle of side l_min: (sqrt 3 / 4) 0.021^2
    assert area_threshold(0.021) == pytest.approx(np.sqrt(3) / 4 * 0.021**2, rel=1e-15)
    area = bubble_areas(relaxed)[13]
    assert t2_candidates(relaxed, area * 1.0001) == [13]
    assert t2_candidates(relaxed, area * 0.9999) == []


def test_the_t2_log_survives_a_checkpoint(relaxed):
    foam = relaxed.copy()
    ev = t2(foam, 13)
    foam.t2_log.append(ev)
    back = decode_foam(json.loads(json.dumps(encode_foam(foam))))
    assert back.t2_log == [ev]
    assert back.same_as(foam)


@pytest.mark.integration
def test_a_coarsening_run_reports_its_t2s_through_froth_run(tmp_path):
    # as a user runs it: the relax's result, `info`, the `t2` command, `t2.count` and the
    # record's `t2` column count the T2s (13 measured, the run of tests/test_diffusion.py),
    # and the foam left is whole (V - E + F = 0 on the torus)
    (tmp_path / "c.froth").write_text(
        "set progress off\nvoronoi 30 seed 2 area 0.09\nset diffusion 0.05\n"
        'record "c.csv"\nrelax 3\nrecord off\ninfo\nt2\nn := t2.count\nprint n\n'
    )
    r = froth_run("run", "c.froth", "--json", cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    out = [json.loads(line) for line in r.stdout.splitlines()]
    relax = next(o for o in out if o["command"] == "relax")
    info = next(o for o in out if o["command"] == "info")
    assert relax["t2"] == relax["t2_total"] == info["t2"] == 30 - info["bubbles"] == 13
    # the gas flow is implicit in rkc's gas pressures (froth.kernel.gas_flow): 2,107 steps
    # measured, none set by the diffusion cap; 6,536 before, most of them at the cap of the
    # held areas' response (C_w / A_av) / A. 3,000 leaves room for unrelated step changes
    # and fails if the held-areas cap comes back.
    assert relax["steps"] < 3000, relax["steps"]
    assert relax["step_set_by"]["dt_max"] < 0.1 * relax["steps"], relax["step_set_by"]
    assert info["euler"] == 0
    log = next(o for o in out if o["command"] == "t2")
    assert log["count"] == 13 and len(log["events"]) == 13
    times = [e["time"] for e in log["events"]]
    assert times == sorted(times) and 0.0 < times[0] and times[-1] <= 3.0
    # each went below the lens threshold and not below half the T2 threshold (the T2 watch,
    # froth.kernel.run.Run._t2_due, meets a bubble there): squeezed by a T1 to below half its
    # target (t2.squeezed), or with a film shorter than l_min whose T1 is refused
    # (t2.collapsed), which takes the other 9 as their film reaches l_min, before they reach
    # the T2 threshold: all 13 measured at 1.12 - 2.85 times it (before t2.collapsed those 9
    # went below it, at 0.97 - 1.0 times it)
    limit = area_threshold(0.021)
    assert all(0.5 * limit <= e["area"] < lens_threshold(0.021) for e in log["events"])
    assert all(e["area"] >= limit for e in log["events"])
    assert all(len(e["neighbours"]) == 3 and min(e["neighbours"]) >= 1 for e in log["events"])
    assert "13" in r.stderr.split()  # (`print` writes to stderr under --json)
    rows = (tmp_path / "c.csv").read_text().splitlines()
    assert rows[0].split(",")[-1] == "t2"
    column = [float(row.split(",")[-1]) for row in rows[1:]]
    # a count: starts at 0, never falls, ends at the log's 13 (exact: integers as floats)
    assert column[0] == 0.0 and column[-1] == 13.0
    assert all(b >= a for a, b in zip(column, column[1:], strict=False))


@pytest.mark.integration
def test_t2_takes_no_argument_and_names_its_keys(tmp_path):
    # bad input through `froth run`: file:line:col, the line and a caret, exit 1, no traceback
    for text, where, message in (
        ("honeycomb 2 2\nt2 film[1]\n", "c.froth:2:4:", "unexpected 'film' in `t2`"),
        ("honeycomb 2 2\nprint t2.foo\n", "c.froth:2:10:", "t2 has no 'foo'"),
    ):
        (tmp_path / "c.froth").write_text(text)
        r = froth_run("run", "c.froth", cwd=tmp_path, timeout=120)
        assert r.returncode == 1, r.stderr
        assert where in r.stderr and message in r.stderr and "^" in r.stderr, r.stderr
        assert "Traceback" not in r.stderr


LOZENGE = Path(__file__).parent / "data" / "lozenge.froth"


def _film_ends_per_vertex(foam):
    first, last = foam.film_vertices()
    return np.bincount(np.concatenate([first, last]), minlength=foam.n_points)[foam.is_vertex]


def test_a_t2_beside_a_three_sided_bubble_leaves_a_lens_and_the_lens_goes_by_its_own_t2():
    # tests/data/lozenge.froth: four hexagons and two three-sided bubbles (5, 6) sharing a
    # film (scripts/coarsening/lozenge.py); bubble 5's T2 leaves bubble 6 two sides, a lens
    foam = froth.load(LOZENGE)
    # (hexagons 2 and 4 have the film the lozenge sits on in three pieces, and its sides)
    assert list(np.diff(foam.bubble_start)) == [6, 9, 6, 9, 3, 3]
    mass, gas = foam.seg_mass.sum(), foam.target_area.sum()
    before = (foam.n_vertices, foam.n_films, foam.n_bubbles)
    ev = t2(foam, 4)
    assert (foam.n_vertices, foam.n_films, foam.n_bubbles) == (
        before[0] - 2,
        before[1] - 3,
        before[2] - 1,
    )
    assert list(np.diff(foam.bubble_start)) == [6, 8, 6, 8, 2]  # 2, 4 lost a side; the lens
    assert set(ev.neighbours) == {1, 3, 5}  # (0-based before the T2: hexagons 2, 4, bubble 6)
    assert list(_film_ends_per_vertex(foam)) == [3] * foam.n_vertices
    # the lens: both films one straight segment here (bubble 6's unrefined sides), so no
    # area (validate would refuse it) and below the lens threshold: it goes at once
    assert abs(bubble_areas(foam)[4]) < 1e-15  # (rounding of sums of 0.5-sized terms)
    assert t2_candidates(foam, area_threshold(0.021)) == [4]
    assert t2_reason(foam, 4) is None
    lens = t2(foam, 4)
    validate(foam)
    assert (foam.n_vertices, foam.n_films, foam.n_bubbles, foam.euler) == (
        before[0] - 4,
        before[1] - 6,
        before[2] - 2,
        0,
    )
    assert len(lens.neighbours) == 2 and set(lens.neighbours) == {1, 3}
    # back to the honeycomb's topology: each hexagon six sides, every vertex three films
    assert list(np.diff(foam.bubble_start)) == [6, 6, 6, 6]
    assert list(_film_ends_per_vertex(foam)) == [3] * foam.n_vertices
    # rounding only: sums of a few dozen terms moved in thirds and halves
    assert abs(foam.seg_mass.sum() - mass) <= 1e-14 * mass
    assert abs(foam.target_area.sum() - gas) <= 1e-14 * gas
    assert bubble_areas(foam).sum() == pytest.approx(foam.box_area, rel=1e-14)


@pytest.mark.integration
def test_the_lozenge_coarsens_through_froth_run_its_lens_living_until_its_own_t2(tmp_path):
    # as a user runs it, default settings but the diffusion: bubble 5 goes by a T2 of three
    # neighbours, bubble 6 then lives as a lens (two neighbours) and goes by its T2; the foam
    # left is the four hexagons, valid, with the gas, the area and the surfactant conserved
    (tmp_path / "c.froth").write_text(
        f'load "{LOZENGE}"\ninfo\nset diffusion 0.01\nrelax 0.1\ninfo\nt2\ndump "end.froth"\n'
    )
    r = froth_run("run", "c.froth", "--json", cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    out = [json.loads(line) for line in r.stdout.splitlines()]
    start, end = [o for o in out if o["command"] == "info"]
    events = next(o for o in out if o["command"] == "t2")["events"]
    assert [len(e["neighbours"]) for e in events] == [3, 2]
    # measured 0.0118 and 0.0384: the lens lived 0.027 of time (von Neumann's lens rate,
    # 4 pi K / 3, takes 0.026 to lose its 1.1e-3)
    assert events[1]["time"] - events[0]["time"] > 0.01
    assert end["bubbles"] == 4 and end["euler"] == 0 and end["t2"] == 2
    assert end["total_area"] == pytest.approx(end["box_area"], rel=1e-13)  # (rounding)
    # surfactant: exact moves, summed over 30 segments (rounding)
    assert end["surfactant_mass"] == pytest.approx(start["surfactant_mass"], rel=1e-13)
    left = froth.load(tmp_path / "end.froth")  # (the loader checks every vertex has 3 films)
    assert list(np.diff(left.bubble_start)) == [6, 6, 6, 6]
    assert left.target_area.sum() == pytest.approx(start["box_area"], rel=1e-13)


def _plant_lozenge(text: str) -> tuple[str, int]:
    """The datafile ``text`` (a froth dump of a foam of one edge a film) with its first
    unwrapped film 0.17 - 0.20 long between two bubbles of five sides or more replaced by
    scripts/coarsening/lozenge.py's lozenge; returns the new text and that edge's id."""
    head, rest = text.split("\nvertices\n", 1)
    vtext, rest = rest.split("\nedges\n", 1)
    etext, rest = rest.split("\nfaces\n", 1)
    ftext, tail = rest.split("\nread", 1)
    verts = {int(l.split()[0]): l for l in vtext.strip().splitlines()}
    pos = {k: tuple(map(float, l.split()[1:3])) for k, l in verts.items()}
    edges = {int(l.split()[0]): l for l in etext.strip().splitlines()}
    faces = [l.split() for l in ftext.strip().splitlines()]
    loops = [[int(x) for x in f[1 : f.index("area")]] for f in faces]
    sides = {}
    for loop in loops:
        for e in loop:
            sides.setdefault(abs(e), []).append(len(loop))
    for k, l in edges.items():
        w = l.split()
        if w[3] != "mass":
            continue  # (a wrap)
        u, v = int(w[1]), int(w[2])
        L = math.dist(pos[u], pos[v])
        if 0.17 < L < 0.20 and min(sides[k]) >= 5:
            break
    a, b = pos[u], pos[v]
    t = ((b[0] - a[0]) / L, (b[1] - a[1]) / L)
    n = (-t[1], t[0])
    h = 0.022

    def at(s: float, o: float) -> tuple[float, float]:
        return a[0] + s * L * t[0] + o * n[0], a[1] + s * L * t[1] + o * n[1]

    p = [at(0.4, h), at(0.3, 0.0), at(0.4, -h), at(0.8, 0.0)]
    nv = max(verts) + 1
    i1, i2, i3, i4 = nv, nv + 1, nv + 2, nv + 3
    for i, q in zip((i1, i2, i3, i4), p, strict=True):
        verts[i] = f"{i} {q[0]!r} {q[1]!r}"
    ne = max(edges) + 1
    new = [(u, i2), (i2, i1), (i1, i4), (i2, i3), (i3, i4), (i1, i3), (i4, v)]
    nid = {e: ne + j for j, e in enumerate(new)}
    del edges[k]
    for (x, y), j in nid.items():
        edges[j] = f"{j} {x} {y}"
    out = []
    for f, loop in zip(faces, loops, strict=True):
        if k in loop or -k in loop:
            new_loop = []
            for e in loop:
                if abs(e) != k:
                    new_loop.append(e)
                    continue
                side = [(i2, i1), (i1, i4)] if e > 0 else [(i2, i3), (i3, i4)]
                path = [nid[(u, i2)], *(nid[s] for s in side), nid[(i4, v)]]
                new_loop += path if e > 0 else [-x for x in reversed(path)]
            out.append(" ".join([f[0], *map(str, new_loop)]))  # (target: its area as loaded)
        else:
            out.append(" ".join(f))
    nf = len(faces) + 1
    out.append(f"{nf} {nid[(i2, i3)]} {-nid[(i1, i3)]} {-nid[(i2, i1)]}")
    out.append(f"{nf + 1} {nid[(i1, i3)]} {nid[(i3, i4)]} {-nid[(i1, i4)]}")
    text = (
        head
        + "\nvertices\n"
        + "\n".join(verts.values())
        + "\n\nedges\n"
        + "\n".join(edges[j] for j in sorted(edges))
        + "\n\nfaces\n"
        + "\n".join(out)
        + "\n\nread"
        + tail
    )
    return text, k


@pytest.mark.slow
@pytest.mark.integration
def test_voronoi_5000_coarsens_past_the_t2_beside_a_three_sided_bubble(tmp_path):
    # The run that stopped at t = 0.0696 (bubble 4379's neighbour 3290 had three sides) before
    # T2s could leave lenses went on after, with one lens by t = 0.12. The kernel's changes
    # since have moved its trajectory so that no triangle is beside another when it goes:
    # measured on f80c42a, its 58 T2s to t = 0.1 all of triangles with three neighbours, and
    # the same without t2.collapsed (81 to t = 0.12) and without t2.squeezed too (83), so
    # neither rule is why; nor do 34 other runs (1,000 bubbles seeds 1 - 8 to t = 0.5 or 2,
    # 2,000 seeds 1 - 12 to 0.2, 5,000 seeds 2 - 15 to 0.1: 5,898 T2s, none of a lens) leave
    # one: a triangle's neighbours are large (Aboav-Weaire)
    # and triangles are under 1% of the bubbles. So the lens is planted: the same foam with
    # scripts/coarsening/lozenge.py's lozenge (two triangles sharing a film, 4.1e-4 and
    # 1.6e-3 of area at a film 0.186 long there, here the foam's first unwrapped film 0.17 -
    # 0.20 long between bubbles of five sides or more), coarsened as before. Measured: the
    # smaller triangle (bubble 5001) goes first, at t = 0.00105 (area 1.7e-4, below the T2
    # threshold 1.9e-4), beside the other (5002), which is left a lens and goes by its own
    # T2 at t = 0.00304 (area 6.1e-4, below the lens threshold 7.7e-4, its two neighbours
    # the first one's other two); 60 T2s to t = 0.1, 7 s here
    (tmp_path / "v.froth").write_text(
        'set progress off\nvoronoi 5000 seed 1 area 0.09\ndump "v5000.froth"\n'
    )
    r = froth_run("run", "v.froth", cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    text, _ = _plant_lozenge((tmp_path / "v5000.froth").read_text())
    (tmp_path / "planted.froth").write_text(text)
    (tmp_path / "c.froth").write_text(
        'set progress off\nload "planted.froth"\ninfo\nset E_hat 0\n'
        "set diffusion 0.1\nrelax 0.1\ninfo\nt2\n"
    )
    r = froth_run("run", "c.froth", "--json", cwd=tmp_path, timeout=3600)
    assert r.returncode == 0, r.stderr
    out = [json.loads(line) for line in r.stdout.splitlines()]
    start, end = [o for o in out if o["command"] == "info"]
    events = next(o for o in out if o["command"] == "t2")["events"]
    assert start["bubbles"] == 5002 and start["euler"] == 0
    first = events[0]  # (the run's first T2: the lozenge's smaller triangle)
    assert first["bubble"] == 5001 and len(first["neighbours"]) == 3 and 5002 in first["neighbours"]
    lens = [e for e in events if len(e["neighbours"]) == 2]
    assert len(lens) == 1  # (the lozenge's other triangle, renumbered 5001 by the first T2)
    assert lens[0]["bubble"] == 5001
    assert sorted(lens[0]["neighbours"]) == sorted(set(first["neighbours"]) - {5002})
    assert lens[0]["area"] < 7.7e-4  # (below the lens threshold 1.75 l_min^2, l_min 0.021)
    assert end["time"] == pytest.approx(0.1, abs=1e-12)
    assert end["bubbles"] == 5002 - end["t2"] and end["euler"] == 0
    assert end["total_area"] == pytest.approx(end["box_area"], rel=1e-12)
    assert end["surfactant_mass"] == pytest.approx(start["surfactant_mass"], rel=1e-12)


def test_the_lozenge_across_the_torus_corner_goes_the_same_way():
    # the same foam moved so the lozenge sits on the box's corner (its films cross both
    # periods): the T2s unwrap the loops, so the foam left is the same honeycomb, its
    # invariants to rounding
    from froth.kernel.topology import rewrap

    foam = froth.load(LOZENGE)
    centre = foam.pos[foam.seg_a[foam.film_start[foam.bubble_film[foam.bubble_start[4]]]]]
    foam.pos = foam.pos - centre
    rewrap(foam)
    wraps = foam.seg_wrap[foam.film_start[foam.bubble_film[foam.bubble_start[4] :]]]
    assert np.abs(wraps).sum() > 0  # (the lozenge's films do cross the box)
    mass, gas = foam.seg_mass.sum(), foam.target_area.sum()
    t2(foam, 4)
    t2(foam, 4)  # the lens
    validate(foam)
    assert list(np.diff(foam.bubble_start)) == [6, 6, 6, 6]
    assert list(_film_ends_per_vertex(foam)) == [3] * foam.n_vertices
    assert abs(foam.seg_mass.sum() - mass) <= 1e-14 * mass
    assert abs(foam.target_area.sum() - gas) <= 1e-14 * gas
    assert bubble_areas(foam).sum() == pytest.approx(foam.box_area, rel=1e-14)
    assert np.all(bubble_areas(foam) > 0.08)  # (hexagons of 0.09 and their share)


@pytest.mark.integration
def test_a_squeezed_triangle_below_the_lens_threshold_goes_by_a_t2_through_froth_run(tmp_path):
    # t2.squeezed: a three-sided bubble above the T2 threshold (1.9e-4 at l_min 0.021) but
    # below the lens threshold (7.7e-4) whose area is below half its target goes at once.
    # The lozenge's bubble 5 (area 4.1e-4) with its target tripled, as the T1s that turned
    # such a triangle inside out left it (area 0.31 - 0.33 of its target in scaling seeds 2
    # and 3 at ARC_END_TURN inf: docs/coarsening.md, "Squeezed triangles"); the control, its
    # target as loaded, lives on (it goes at t = 0.0118 in the test above)
    def run(squeeze: str) -> tuple[dict, dict, list]:
        (tmp_path / "c.froth").write_text(
            f'load "{LOZENGE}"\n{squeeze}info\nset diffusion 0.01\nrelax 0.001\ninfo\nt2\n'
            'dump "end.froth"\n'
        )
        r = froth_run("run", "c.froth", "--json", cwd=tmp_path, timeout=300)
        assert r.returncode == 0, r.stderr
        out = [json.loads(line) for line in r.stdout.splitlines()]
        start, end = [o for o in out if o["command"] == "info"]
        return start, end, next(o for o in out if o["command"] == "t2")["events"]

    start, end, events = run("set bubble[5].target_area 3 * bubble[5].target_area\n")
    assert len(events) == 1 and events[0]["bubble"] == 5 and len(events[0]["neighbours"]) == 3
    assert events[0]["time"] == 0.0  # (the run's first check, before any step)
    # its area as loaded, to the 2 digits of scripts/coarsening/lozenge.py's 4.1e-4
    assert events[0]["area"] == pytest.approx(4.1e-4, rel=0.02)
    assert end["bubbles"] == 5 and end["euler"] == 0
    # the gas (the targets), the surfactant and the box area: moved in thirds, rounding only
    loaded = froth.load(LOZENGE)
    gas = loaded.target_area.sum() + 2.0 * loaded.target_area[4]  # (bubble 5's tripled)
    assert froth.load(tmp_path / "end.froth").target_area.sum() == pytest.approx(gas, rel=1e-13)
    assert end["surfactant_mass"] == pytest.approx(start["surfactant_mass"], rel=1e-13)
    assert end["total_area"] == pytest.approx(end["box_area"], rel=1e-13)
    _, end, events = run("")
    assert events == [] and end["bubbles"] == 6


@pytest.mark.slow
def test_scaling_seed_2_without_the_end_segments_refinement_goes_past_its_squeezed_triangle(
    monkeypatch,
):
    # scripts/coarsening/rate_cause.py scaling --seed 2 --turn inf: stopped at t = 1.33 with
    # "film ... could not T1 ... no T2 could remove it", a triangle squeezed by a T1 (area
    # 0.31 of its target) having turned inside out at t = 1.32 (area -4.0 at a kernel call's
    # end). With t2.squeezed it reaches t = 1.4, and after every T2 check no bubble has a
    # negative area (docs/coarsening.md, "Squeezed triangles"; about 60 s of CPU)
    from froth.kernel import arc_ends, run

    monkeypatch.setattr(arc_ends, "ARC_END_TURN", math.inf)
    inverted, after = [], [math.inf]
    vanish = run.Run._vanish

    def watched(self):
        areas = bubble_areas(self.foam)
        sides = np.diff(self.foam.bubble_start)
        inverted.extend(int(sides[b]) for b in np.flatnonzero(areas < 0.0))
        out = vanish(self)
        after[0] = min(after[0], float(bubble_areas(self.foam).min()))
        return out

    monkeypatch.setattr(run.Run, "_vanish", watched)
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 2500 seed 2 area 0.09\nset E_hat 0\nset diffusion 0.1\n")
    for _ in range(7):
        s.run(f"relax {0.02 / 0.1}\n")
    assert s.foam.time == pytest.approx(1.4, abs=1e-9)
    # a triangle still turned inside out once within a call (t = 0.766, area -5.6e-4): three
    # sides, so its area below the threshold took it by a T2 at that call's end
    assert len(inverted) <= 2 and all(n == 3 for n in inverted), inverted
    assert after[0] > 0.0
    assert bubble_areas(s.foam).sum() == pytest.approx(s.foam.box_area, rel=1e-12)
    s.close()


def test_a_triangle_below_the_lens_threshold_whose_film_is_below_l_min_is_collapsed(relaxed):
    # t2.collapsed: bubble 14 (0-based 13, three sides) is picked at an l_min just above its
    # shortest film, where its area is below the lens threshold 1.75 l_min^2; not at an
    # l_min just below that film (no film whose T1 is refused), nor without a target area
    # (a free bubble: froth.kernel.run.Run._collapsing's), nor with a four-sided bubble's
    from froth.kernel.t2 import collapsed
    from froth.mesh.geometry import film_lengths

    b = 13
    films = relaxed.bubble_film[relaxed.bubble_start[b] : relaxed.bubble_start[b + 1]]
    assert len(films) == 3
    shortest = float(film_lengths(relaxed)[films].min())
    area = float(bubble_areas(relaxed)[b])
    above = shortest * 1.001
    assert area < lens_threshold(above)  # (the case the rule is for: checked, not assumed)
    assert b in collapsed(relaxed, above)
    assert b not in collapsed(relaxed, shortest * 0.999)
    free = relaxed.copy()
    free.target_area[b] = 0.0
    assert b not in collapsed(free, above)
    # and a larger l_min keeps it (its film shorter still), a smaller one whose lens threshold
    # is below its area does not: the pick is exactly the two conditions
    assert b in collapsed(relaxed, 2.0 * shortest)
    small = math.sqrt(area / lens_threshold(1.0)) * 0.999  # lens threshold just below its area
    assert area >= lens_threshold(small)
    assert b not in collapsed(relaxed, min(small, 0.999 * shortest))


@pytest.mark.integration
@pytest.mark.parametrize(
    ("scene", "relaxes"),
    [("voronoi 200 seed 2 area 0.01 channel 1", 1), ("voronoi 200 seed 1 area 0.01", 5)],
)
def test_a_triangle_whose_film_shrinks_away_goes_by_a_t2_through_froth_run(
    tmp_path, scene, relaxes
):
    # docs/coarsening.md, "A triangle whose film shrinks away": before t2.collapsed the
    # channel stopped at t = 0.0786 (film 166 of bubble 63 shrank to 3.4e-11, its T1 refused
    # since the bubble would be a lens, the bubble at 4.5e-5, twice the T2 threshold at
    # l_min 0.007, and at its target, so not squeezed) and the torus at t = 0.877 (the same:
    # film 1 at 2.5e-11, bubble 1 at 4.9e-5); both now reach the end, default settings
    lines = ["set progress off", scene, 'dump "start.froth"', "set diffusion 0.1"]
    lines += ["relax 0.1" if relaxes == 1 else "relax 0.2"] * relaxes
    lines += ["info", "t2", 'dump "end.froth"']
    (tmp_path / "c.froth").write_text("\n".join(lines) + "\n")
    r = froth_run("run", "c.froth", "--json", cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    out = [json.loads(line) for line in r.stdout.splitlines()]
    end = next(o for o in out if o["command"] == "info")
    assert end["time"] == pytest.approx(0.1 if relaxes == 1 else 1.0, abs=1e-12)
    assert end["bubbles"] == 200 - end["t2"] and end["euler"] == 0
    start, left = froth.load(tmp_path / "start.froth"), froth.load(tmp_path / "end.froth")
    validate(left)
    from froth.kernel.t2 import collapsed

    # after the run's last T2 check none is left that the rule would take
    l_min = 0.007  # (the default, following the mean area 0.01: printed by `show l_min`)
    assert collapsed(left, l_min) == []
    # the gas (the targets, as the foam was made: its areas) and the box's area to rounding;
    # the films' surfactant (a wall piece's mass is its length: not counted) moved exactly
    # by the T2s, summed over ~1,500 segments (measured drift 4e-14 over ten relaxes)
    assert left.target_area.sum() == pytest.approx(bubble_areas(start).sum(), rel=1e-13)
    assert bubble_areas(left).sum() == pytest.approx(bubble_areas(start).sum(), rel=1e-13)

    def mass(foam):
        if foam.constraints is None:
            return float(foam.seg_mass.sum())
        return float(foam.seg_mass[foam.constraints.film_con[foam.seg_film()] < 0].sum())

    assert mass(left) == pytest.approx(mass(start), rel=1e-12)
