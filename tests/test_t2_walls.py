"""T2s at walls and at a fixed vertex (froth.kernel.t2; docs/coarsening.md, "T2s at walls and
at fixed points").

Each case on a small scene of tests/data/walls (a 2 x 1 box, walls y = 0, x = 0, x = 2,
y = 1): a wall triangle (two films and a wall piece), a wall lens (one film and a wall piece),
a bubble in a corner (one film, two wall pieces); and a triangle with one fixed vertex on the
torus. Each conserves the films' surfactant (a wall piece's mass is its length, Gamma = 1, and
does not count), the gas (the target areas) and the box's area to rounding (1e-12: sums of a
few dozen terms, each moved once), leaves the points on their walls and a valid foam; a walled
coarsening run in a box and in a channel through `froth run` goes from 200 bubbles to about 50
with no blocked T2, every state valid."""

from __future__ import annotations

import io
import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from conftest import froth_run

from froth.interp.checkpoint import decode_foam, encode_foam
from froth.interp.session import Session
from froth.kernel.t2 import _triangle_plan, t2, t2_reason
from froth.kernel.topology import rewrap
from froth.lang.datafile import load
from froth.mesh.constraints import distance, point_con
from froth.mesh.geometry import bubble_areas, film_lengths, seg_lengths
from froth.mesh.validate import validate

DATA = Path(__file__).parent / "data" / "walls"
TOL = 1e-12  # rounding: sums of a few dozen terms, each moved once


def _film_mass(foam) -> float:
    films = foam.constraints.film_con < 0
    return float(np.sum(foam.seg_mass[films[foam.seg_film()]]))


def _film_masses(foam) -> np.ndarray:
    return np.add.reduceat(foam.seg_mass, foam.film_start[:-1])


def _ordinary(foam, b: int) -> tuple[int, int]:
    """(bubble b's film, the other film) of a scene with two films."""
    films = [int(f) for f in np.flatnonzero(foam.constraints.film_con < 0)]
    mine = [f for f in films if b in (foam.film_left[f], foam.film_right[f])]
    assert len(films) == 2 and len(mine) == 1
    return mine[0], next(f for f in films if f != mine[0])


def _wall_off(foam) -> float:
    """The largest distance of a point held on a wall from its curve."""
    c = foam.constraints
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    return max(
        distance(c, int(point[p, k]), *map(float, foam.pos[p]), foam.time)
        for p, k in zip(*np.nonzero(point >= 0), strict=True)
    )


def _check_conserved(before, after) -> None:
    validate(after)
    assert abs(_film_mass(after) - _film_mass(before)) <= TOL * _film_mass(before)
    gas = float(np.sum(before.target_area))
    assert abs(float(np.sum(after.target_area)) - gas) <= TOL * gas
    # the box: the wall pieces still tile the walls, the bubbles the box
    assert abs(float(np.sum(bubble_areas(after))) - 2.0) <= TOL * 2.0
    pieces = after.constraints.film_con[after.seg_film()] >= 0
    assert abs(float(np.sum(seg_lengths(after)[pieces])) - 6.0) <= TOL * 6.0
    # a wall piece's mass is its length
    assert np.max(np.abs(after.seg_mass[pieces] - seg_lengths(after)[pieces])) <= 1e-15
    assert _wall_off(after) <= 1e-15  # (straight walls: the snap is exact)


def test_a_wall_triangle_leaves_one_film_ending_on_the_wall_at_the_middle_of_its_wall_piece():
    foam = load(DATA / "t2_wall_triangle.froth").foam
    before = foam.copy()
    assert list(np.diff(foam.bubble_start)) == [3, 5, 5] and t2_reason(foam, 0) is None
    mass = _film_masses(foam)
    lost = float(mass[1] + mass[2])  # the triangle's two films (edges 2, 3)
    h = float(mass[3])  # the film from its vertex to the top wall (edges 4, 5)
    gas = foam.target_area.copy()
    event = t2(foam, 0)
    _check_conserved(before, foam)
    assert event.neighbours == (-1, 2, 1)  # the outside across its wall piece
    # its three sides and two of its three vertices went: 10 films and 9 points before
    assert (foam.n_bubbles, foam.n_films, foam.n_points) == (2, 7, 7)
    # bubbles 2 and 3 lost a side each; the gas in halves to them
    assert list(np.diff(foam.bubble_start)) == [4, 4]
    assert foam.target_area[0] == pytest.approx(gas[1] + 0.5 * gas[0], rel=1e-15)
    assert foam.target_area[1] == pytest.approx(gas[2] + 0.5 * gas[0], rel=1e-15)
    # the film to the top wall now ends on the bottom wall, at the middle of the vanished
    # wall piece's ends (0.9, 0) and (1.1, 0): a film end on one wall, with its two films
    f = int(np.flatnonzero(foam.constraints.film_con < 0)[0])
    first, last = foam.film_vertices()
    end = int(first[f])
    assert foam.pos[end, 1] == 0.0 and foam.pos[end, 0] == pytest.approx(1.0, abs=1e-15)
    assert list(foam.constraints.vertex_con[end]) == [0, -1]
    assert foam.is_vertex[end]
    # it took both films' surfactant (the only film left at the joint)
    assert float(np.sum(_film_masses(foam)[f])) == pytest.approx(h + lost, rel=1e-14)


def test_a_wall_lens_leaves_its_wall_piece_joined_to_its_neighbours():
    foam = load(DATA / "t2_wall_lens.froth").foam
    before = foam.copy()
    assert list(np.diff(foam.bubble_start)) == [2, 6, 4] and t2_reason(foam, 0) is None
    lens_film, right_film = _ordinary(foam, 0)
    mass = _film_masses(foam)
    lens, right = float(mass[lens_film]), float(mass[right_film])
    gas = foam.target_area.copy()
    event = t2(foam, 0)
    _check_conserved(before, foam)
    assert event.neighbours == (-1, 1)
    # bubble 2 lost the lens's film and one of the two wall pieces beside it: its wall piece
    # now runs from the corner (0, 0) to (1.2, 0), through the lens's middle, on the wall
    assert list(np.diff(foam.bubble_start)) == [4, 4]
    assert foam.target_area[0] == pytest.approx(gas[1] + gas[0], rel=1e-15)
    first, last = foam.film_vertices()
    c = foam.constraints
    bottom = [int(f) for f in np.flatnonzero(c.film_con == 0)]
    ends = sorted((float(foam.pos[first[f], 0]), float(foam.pos[last[f], 0])) for f in bottom)
    assert ends == [(0.0, 1.2), (1.2, 2.0)]
    joined = next(f for f in bottom if foam.pos[first[f], 0] == 0.0)
    inner = foam.seg_b[foam.film_start[joined] : foam.film_start[joined + 1] - 1]
    assert len(inner) == 1 and not foam.is_vertex[inner[0]]
    assert list(c.vertex_con[inner[0]]) == [-1, -1]  # (on the wall through its wall piece)
    assert foam.pos[inner[0], 1] == 0.0 and foam.pos[inner[0], 0] == pytest.approx(0.6, 1e-15)
    # the lens's surfactant: to the films of bubble 2 next to the joined wall piece, both
    # ways round its loop the one film from (1.2, 0) to (1.2, 1)
    f = int(np.flatnonzero(c.film_con < 0)[0])
    assert float(_film_masses(foam)[f]) == pytest.approx(right + lens, rel=1e-14)


def test_a_bubble_in_a_corner_leaves_the_corner_to_its_neighbour():
    foam = load(DATA / "t2_corner.froth").foam
    before = foam.copy()
    assert list(np.diff(foam.bubble_start)) == [3, 5, 4] and t2_reason(foam, 0) is None
    film, right_film = _ordinary(foam, 0)
    mass = _film_masses(foam)
    corner_film, right = float(mass[film]), float(mass[right_film])
    gas = foam.target_area.copy()
    event = t2(foam, 0)
    _check_conserved(before, foam)
    assert sorted(event.neighbours) == [-1, -1, 1]
    assert list(np.diff(foam.bubble_start)) == [4, 4]  # bubble 2: one film fewer
    assert foam.target_area[0] == pytest.approx(gas[1] + gas[0], rel=1e-15)
    # the corner is bubble 2's now: its wall pieces reach it from (1.2, 0) and (0, 1)
    c = foam.constraints
    corner = int(np.flatnonzero((c.vertex_con[:, 0] >= 0) & (c.vertex_con[:, 1] >= 0)
                                & (np.hypot(*foam.pos.T) == 0.0))[0])  # fmt: skip
    first, last = foam.film_vertices()
    at = [int(f) for f in np.flatnonzero((first == corner) | (last == corner))]
    assert sorted(int(c.film_con[f]) for f in at) == [0, 1]
    assert sorted(film_lengths(foam)[at]) == pytest.approx([1.0, 1.2], rel=1e-15)
    assert all(0 in (foam.film_left[f], foam.film_right[f]) for f in at)
    f = int(np.flatnonzero(c.film_con < 0)[0])
    assert float(_film_masses(foam)[f]) == pytest.approx(right + corner_film, rel=1e-14)


def test_a_fixed_vertex_is_kept_where_it_is_as_the_joint():
    # Surface Evolver's `delete` shrinks an edge to its fixed end; froth's T2 joins the
    # triangle's films at its one fixed vertex, which does not move. The foam of
    # tests/test_t2.py: voronoi 60 seed 3 after relax 0.1, its one three-sided bubble 14
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 60 seed 3 area 0.09\nrelax 0.1\n")
    foam = s.foam.copy()
    s.close()
    b = 13
    films = foam.bubble_film[foam.bubble_start[b] : foam.bubble_start[b + 1]]
    ends = {int(v) for f in films for v in (foam.seg_a[foam.film_start[f]],
                                            foam.seg_b[foam.film_start[f + 1] - 1])}  # fmt: skip
    for v in sorted(ends):
        fixed = foam.copy()
        fixed.fixed[v] = True
        where = fixed.pos[v].copy()
        mass, gas = float(np.sum(fixed.seg_mass)), float(np.sum(fixed.target_area))
        assert t2_reason(fixed, b) is None
        t2(fixed, b)
        validate(fixed)
        kept = int(np.flatnonzero(fixed.fixed)[0])
        assert fixed.fixed.sum() == 1 and np.array_equal(fixed.pos[kept], where)
        first, last = fixed.film_vertices()
        assert int(np.sum(first == kept) + np.sum(last == kept)) == 3  # the three outer films
        assert abs(float(np.sum(fixed.seg_mass)) - mass) <= TOL * mass
        assert abs(float(np.sum(fixed.target_area)) - gas) <= TOL * gas
        assert abs(float(np.sum(bubble_areas(fixed))) - fixed.box_area) <= TOL * fixed.box_area
        back = decode_foam(json.loads(json.dumps(encode_foam(fixed))))
        assert back.same_as(fixed)


def test_wall_t2s_that_cannot_be_made_are_refused_with_the_reason():
    foam = load(DATA / "t2_wall_triangle.froth").foam
    fixed = foam.copy()
    fixed.fixed[foam.seg_a[foam.film_start[0]]] = True  # an end of its wall piece
    assert t2_reason(fixed, 0) == "a vertex of its films is fixed and it lies on a wall"
    inside = foam.copy()
    inside.fixed[foam.seg_b[foam.film_start[3]]] = True  # inside the film to the top wall:
    assert t2_reason(inside, 0) is None  # not the triangle's
    lens = load(DATA / "t2_wall_lens.froth").foam
    lens.fixed[lens.seg_b[lens.film_start[1]]] = True  # inside the lens's film
    assert t2_reason(lens, 0) == "a point of its films is fixed"
    corner = load(DATA / "t2_corner.froth").foam
    corner.fixed[corner.seg_a[corner.film_start[0]]] = True  # its film's end on the wall
    assert t2_reason(corner, 0) == "a point of its film is fixed"


def _coarsen(tmp_path, generator: str, relaxes: int, dt: float) -> tuple[list, dict, Counter]:
    """`generator`, `set diffusion 0.1` and `relaxes` x `relax dt` through `froth run`, with
    default settings, each state dumped; every state valid, its films' surfactant that of the
    start, and every bubble of three sides or two in it that a T2 can remove removed on a copy
    (each kind's count) with the conservation of a T2; (printed rows, the t2 log, kinds)."""
    lines = [generator, "set diffusion 0.1"]
    row = 'printf "= %d %d %.17g %.17g\\n", count(body, id), t2.count, '
    row += "sum(bubble, target_area), sum(bubble, area)"
    lines += [row, 'dump "s0.froth"']
    for k in range(1, relaxes + 1):
        lines += [f"relax {dt}", row, f'dump "s{k}.froth"']
    lines.append("t2")
    (tmp_path / "c.froth").write_text("\n".join(lines) + "\n")
    r = froth_run("run", "c.froth", "--json", cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    printed = [ln.split()[1:] for ln in r.stderr.splitlines() if ln.startswith("=")]
    out = [json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith("{")]
    kinds: Counter = Counter()
    mass0 = _film_mass(load(tmp_path / "s0.froth").foam)
    for k in range(relaxes + 1):
        foam = load(tmp_path / f"s{k}.froth").foam
        validate(foam)
        assert _wall_off(foam) < 1e-9 * 5.0  # (validate's WALL_TOL x the scene's size)
        # the surfactant through all the run's T2s, T1s and remeshes: rounding (6.8e-14 and
        # 3.4e-14 measured)
        assert abs(_film_mass(foam) - mass0) <= 1e-12 * mass0
        sides = np.diff(foam.bubble_start)
        for b in (int(b) for b in np.flatnonzero(sides <= 3)):
            if t2_reason(foam, b) is None:
                kinds[_triangle_plan(foam, b)[1][4] if sides[b] == 3 else "lens"] += 1
                after = foam.copy()
                t2(after, b)
                validate(after)
                assert abs(_film_mass(after) - _film_mass(foam)) <= TOL * mass0
                gas = float(np.sum(foam.target_area))
                assert abs(float(np.sum(after.target_area)) - gas) <= TOL * gas
                area = float(np.sum(bubble_areas(foam)))
                assert abs(float(np.sum(bubble_areas(after))) - area) <= TOL * area
    log = next(o for o in out if o["command"] == "t2")
    return printed, log, kinds


@pytest.mark.integration
@pytest.mark.parametrize(
    ("generator", "want"),
    [
        ("voronoi 200 seed 1 area 0.01 walls", {"wall": 10, "corner": 10}),
        ("voronoi 200 seed 1 area 0.01 channel 1", {"wall": 2}),
    ],
)
def test_a_walled_foam_coarsens_from_200_bubbles_to_about_50_with_t2s_at_its_walls(
    tmp_path, generator, want
):
    # measured (docs/coarsening.md, "T2s at walls and at fixed points"): the box 200 -> 52
    # bubbles by t = 2, 148 T2s, 24 of them wall triangles; the channel 200 -> 51, 149 T2s,
    # 32 at its walls (with t2.collapsed; before it 54, 146, 23 and 51, 149, 32)
    # (18 and 16 s of CPU). Before wall T2s (e0cafc5) the box stopped at t = 0.018: a wall
    # triangle on x = width that no T2 could remove ("a point of its films is fixed or on a
    # wall") shrank to 5e-8 and turned inside out
    printed, log, kinds = _coarsen(tmp_path, generator, 10, 0.2)
    # the T2s every state allows, made on copies (a bubble counted in each state it is in):
    # the box's 14 wall triangles, 16 corner bubbles (corner bubbles of one film, which
    # shrink at half a free triangle's rate) and 16 free ones; the channel's 3 wall triangles
    # and 18 free ones (measured)
    assert all(kinds[k] >= n for k, n in want.items()), kinds
    n0, _, gas0, area0 = printed[0]
    assert int(n0) == 200
    for n, count, gas, area in printed[1:]:
        assert int(n) + int(count) == 200  # every bubble that went is a T2
        assert abs(float(gas) - float(gas0)) <= TOL * float(gas0)
        assert abs(float(area) - float(area0)) <= TOL * float(area0)
    assert int(printed[-1][0]) <= 60  # (to about 50: 52 and 51 measured)
    wall = [e for e in log["events"] if 0 in e["neighbours"]]
    assert len(wall) >= 15, len(wall)  # T2s at the walls (24 and 32 measured)
    assert math.isclose(float(printed[-1][2]), 2.0, rel_tol=TOL)  # the gas: the box's area


def test_a_wall_triangle_across_the_channels_periodic_end_goes_as_it_does_inside():
    # voronoi 200 seed 1 area 0.01 channel 1 (2 x 1, periodic in x) has two wall triangles,
    # bubbles 162 and 197; the channel moved along x so that each straddles x = 0 (its films
    # then wrap) gives the same T2 moved by as much: the same joint, to rounding
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 200 seed 1 area 0.01 channel 1\n")
    foam = s.foam.copy()
    s.close()
    length = float(foam.periods[0, 0])
    for b in (161, 196):
        assert t2_reason(foam, b) is None
        films = foam.bubble_film[foam.bubble_start[b] : foam.bubble_start[b + 1]]
        ends = [int(foam.seg_a[foam.film_start[f]]) for f in films]
        shift = length - float(np.mean(foam.pos[ends, 0]))
        moved = foam.copy()
        moved.pos[:, 0] += shift
        rewrap(moved)
        assert any(np.any(moved.seg_wrap[moved.film_start[f] : moved.film_start[f + 1]])
                   for f in films)  # fmt: skip
        plain = foam.copy()
        t2(plain, b)
        t2(moved, b)
        for after, before in ((plain, foam), (moved, foam)):
            validate(after)
            assert abs(_film_mass(after) - _film_mass(before)) <= TOL * _film_mass(before)
            gas = float(np.sum(before.target_area))
            assert abs(float(np.sum(after.target_area)) - gas) <= TOL * gas
            area = float(np.sum(bubble_areas(before)))
            assert abs(float(np.sum(bubble_areas(after))) - area) <= TOL * area
            assert _wall_off(after) <= 1e-15
        # the same points, moved by the shift modulo the channel's length
        d = moved.pos - plain.pos
        d[:, 0] = (d[:, 0] - shift + 0.5 * length) % length - 0.5 * length
        assert np.max(np.abs(d)) <= 1e-14
        # (rounding: a wall piece's mass is its length, from the shifted coordinates)
        assert np.max(np.abs(moved.seg_mass - plain.seg_mass)) <= 1e-14 * np.max(plain.seg_mass)


@pytest.mark.integration
def test_a_bubble_with_a_fixed_vertex_vanishes_there_through_froth_run(tmp_path):
    # voronoi 60 seed 3: bubble 26 (four sides, area 0.012) has vertex 72; fixed, the bubble
    # shrinks by diffusion, loses a side by a T1 elsewhere and vanishes at t = 0.17 with its
    # films joined at the fixed vertex, which has not moved (its id falls to 70: two points
    # before it went). Before (e0cafc5) the run stopped at t = 0.19: "no T2 could remove it
    # (a point of its films is fixed or on a wall)"
    row = 'foreach vertex v where v.fixed do printf "= %d %.17g %.17g\\n", v.id, v.x, v.y\n'
    (tmp_path / "c.froth").write_text(
        "voronoi 60 seed 3 area 0.09\nfix vertex[72]\nset diffusion 0.1\n" + row
        + "relax 0.3\n" + row + 'dump "end.froth"\nt2\n'
    )  # fmt: skip
    r = froth_run("run", "c.froth", "--json", cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    printed = [ln.split()[1:] for ln in r.stderr.splitlines() if ln.startswith("=")]
    log = next(json.loads(ln) for ln in r.stdout.splitlines() if '"command": "t2"' in ln)
    assert log["count"] == 2 and log["events"][0]["bubble"] == 26
    (before, after) = printed
    assert before[0] == "72" and after[0] == "70" and before[1:] == after[1:]  # not moved
    foam = load(tmp_path / "end.froth").foam
    validate(foam)
    (kept,) = np.flatnonzero(foam.fixed)
    first, last = foam.film_vertices()
    assert int(np.sum(first == kept) + np.sum(last == kept)) == 3
