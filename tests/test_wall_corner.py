"""T1s of a film that ends at a corner (froth.kernel.wall_t1.from_corner_t1), and corner T1s
in a sheared box of walls, through ``froth run`` with the default settings (docs/scenes.md,
"T1s next to walls").

corner_film.froth: four bubbles in a 2 x 1 box; the film between bubbles 1 (on the bottom
wall) and 2 (on the left wall) ends at the bottom-left corner itself and is 0.046 long,
below l_min = 0.0495 (0.07 sqrt(A_av), A_av = 0.5). It leans towards the bottom wall (40.6
degrees from it, 49.4 from the left wall), so its end leaves the corner onto the bottom wall
and bubble 2 fills the corner. With the corner `fixed` (a user pinned it) the film never
T1s and rests pinned there, at a higher energy.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from froth.kernel import topology
from froth.kernel.wall_t1 import CORNER_LEAVE
from froth.lang.datafile import load
from froth.mesh.constraints import distance, point_con
from froth.mesh.geometry import bubble_areas, seg_lengths
from froth.mesh.validate import validate
from tests.conftest import froth_run

DATA = Path(__file__).parent / "data" / "walls"
CORNER_FILM = DATA / "corner_film.froth"


def _run(tmp_path, text: str, *args) -> tuple[list[str], list[dict]]:
    script = tmp_path / "s.froth"
    script.write_text(text)
    r = froth_run("run", str(script), "--json", *args, cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    # (with --json the records are stdout's lines, what a script prints goes to stderr)
    printed = [ln.split()[1:] for ln in r.stderr.splitlines() if ln.startswith("=")]
    records = [json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith("{")]
    return printed, records


def _fixed_corner(tmp_path) -> Path:
    text = CORNER_FILM.read_text()
    assert "\n1 0 0 constraint 1 2 " in text
    out = tmp_path / "fixed_corner.froth"
    out.write_text(text.replace("\n1 0 0 constraint 1 2 ", "\n1 0 0 constraint 1 2 fixed "))
    return out


def _wall_points_off(foam) -> float:
    """The largest distance of a point held on a wall from that wall's curve (|f| / |grad f|:
    exact for the straight walls here)."""
    c = foam.constraints
    point = point_con(
        c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b, foam.film_start
    )
    return max(
        distance(c, int(point[p, k]), *map(float, foam.pos[p]), foam.time)
        for p, k in zip(*np.nonzero(point >= 0), strict=True)
    )


@pytest.mark.integration
def test_a_film_at_a_corner_leaves_it_onto_the_wall_it_leans_towards(tmp_path):
    fixed = _fixed_corner(tmp_path)
    printed, records = _run(
        tmp_path,
        f'load "{CORNER_FILM}"\n'
        'printf "= %.17g\\n", energy\n'
        "relax until 1e-8\n"
        'printf "= %d %d %d %d %d %.17g %.17g\\n", t1.count, bubble[1].sides, '
        "bubble[2].sides, bubble[3].sides, bubble[4].sides, energy, sum(bubble, area) - 2\n"
        'dump "rest.froth"\n'
        "t1\n"
        f'load "{fixed}"\n'
        "relax until 1e-8\n"
        'printf "= %d %.17g\\n", t1.count, energy\n',
    )
    e0 = float(printed[0][0])
    t1, s1, s2, s3, s4 = (int(x) for x in printed[1][:5])
    energy, darea = (float(x) for x in printed[1][5:])
    t1_pinned, e_pinned = int(printed[2][0]), float(printed[2][1])
    # one T1; bubble 2 gains a side (a wall piece on the bottom wall, from the corner to the
    # film's new end), no bubble loses one
    assert t1 == 1 and (s1, s2, s3, s4) == (3, 4, 6, 4)
    (event,) = next(r for r in records if r.get("command") == "t1")["events"]
    # bubble 1 loses the corner to bubble 2 (the outside is bubble 0), at the film's midpoint
    assert event["lost"] == [1, 0] and event["gained"] == [2, 0]
    assert event["x"] == pytest.approx(0.0175, abs=1e-15)
    assert event["y"] == pytest.approx(0.015, abs=1e-15)
    # the energy falls, and below the pinned film's rest (measured 1.4573 against 2.0620 at
    # the start and 1.5622 pinned: the T1 lets the film's end slide to meet the wall at 90
    # degrees); 2% is far inside the 7% measured
    assert energy < e0 and energy < 0.98 * e_pinned
    assert abs(darea) < 1e-12  # the box stays filled (measured 0)
    # a fixed corner is a user's pin: never a T1 there
    assert t1_pinned == 0
    foam = load(tmp_path / "rest.froth").foam
    validate(foam)
    assert _wall_points_off(foam) < 1e-12  # straight walls: the snap is exact to rounding
    c = foam.constraints
    # the corner (point 0, at the origin) keeps only its two wall pieces
    at_corner = [
        g
        for g in range(foam.n_films)
        if 0 in (foam.seg_a[foam.film_start[g]], foam.seg_b[foam.film_start[g + 1] - 1])
    ]
    assert sorted(int(c.film_con[g]) for g in at_corner) == [0, 1]
    # the film between bubbles 1 and 2 now ends on the bottom wall and meets it at about 90
    # degrees: its first segment's chord leans by half its turning (measured 84.5 degrees)
    (f,) = [
        g
        for g in range(foam.n_films)
        if c.film_con[g] < 0 and {int(foam.film_left[g]), int(foam.film_right[g])} == {0, 1}
    ]
    lo, hi = foam.film_start[f], foam.film_start[f + 1]
    a, b = foam.seg_a[lo], foam.seg_b[hi - 1]
    end, s = (a, lo) if foam.pos[a, 1] == 0.0 else (b, hi - 1)
    assert foam.pos[end, 1] == 0.0 and c.vertex_con[end, 0] == 0
    d = foam.pos[foam.seg_b[s]] - foam.pos[foam.seg_a[s]]
    assert abs(abs(math.degrees(math.atan2(d[1], d[0]))) - 90) < 8


@pytest.mark.integration
@pytest.mark.parametrize("integrator", ["rkc", "explicit"])
def test_both_integrators_make_the_corner_t1(tmp_path, integrator):
    printed, _ = _run(
        tmp_path,
        f'load "{CORNER_FILM}"\n'
        f"set integrator {integrator}\n"
        "relax 3\n"
        'printf "= %d %d %d %d %d %.17g %.17g\\n", t1.count, bubble[1].sides, '
        "bubble[2].sides, bubble[3].sides, bubble[4].sides, film[1].length, "
        "sum(bubble, area) - 2\n"
        'dump "rest.froth"\n',
    )
    t1, s1, s2, s3, s4 = (int(x) for x in printed[0][:5])
    length, darea = (float(x) for x in printed[0][5:])
    assert t1 == 1 and (s1, s2, s3, s4) == (3, 4, 6, 4)
    # the film's length at t = 3: 0.186388 (rkc) and 0.186367 (explicit), 1.1e-4 apart; 1e-3
    # is the default accuracy's scale. (0.185484 and 0.185456 under the difference form of
    # Eq. 3's tangential force, before walled scenes took the whole tangential force:
    # docs/physics.md)
    assert length == pytest.approx(0.18638, rel=1e-3)
    assert abs(darea) < 1e-12
    foam = load(tmp_path / "rest.froth").foam
    validate(foam)
    assert _wall_points_off(foam) < 1e-12


@pytest.mark.integration
def test_a_film_leaves_a_corner_of_a_line_and_a_circle_onto_the_line(tmp_path):
    # corner_film_arc.froth: the film at the corner (1, 0) of the bottom wall and the circle
    # leans towards the bottom wall (cos 0.8, against 0.6 to the circle's tangent): its end
    # goes onto it and bubble 2, on the circle, fills the corner
    printed, records = _run(
        tmp_path,
        f'load "{DATA / "corner_film_arc.froth"}"\n'
        'printf "= %.17g\\n", energy\n'
        "relax until 1e-8\n"
        'printf "= %d %d %d %d %.17g %.17g\\n", t1.count, bubble[1].sides, bubble[2].sides, '
        "bubble[3].sides, energy, sum(bubble, area) - pi / 4\n"
        'dump "rest.froth"\nt1\n',
    )
    e0 = float(printed[0][0])
    t1, s1, s2, s3 = (int(x) for x in printed[1][:4])
    energy, darea = (float(x) for x in printed[1][4:])
    assert t1 == 1 and (s1, s2, s3) == (3, 4, 5)
    (event,) = next(r for r in records if r.get("command") == "t1")["events"]
    assert event["lost"] == [1, 0] and event["gained"] == [2, 0]
    assert energy < e0  # measured 0.3123 from 1.0067
    # the quarter disk stays filled: its arcs' areas are exact for a circle (measured 0)
    assert abs(darea) < 1e-12
    foam = load(tmp_path / "rest.froth").foam
    validate(foam)
    assert _wall_points_off(foam) < 1e-12  # the circle's points by Newton's snap (measured 0)


@pytest.mark.integration
def test_a_bubble_leaves_the_wall_beside_a_corner_that_carries_a_film(tmp_path):
    # corner_leave.froth: bubble 1's wall piece runs 0.035 (< l_min 0.0443) from the corner,
    # where the film between bubbles 1 and 2 ends, to the film end between 1 and 3. The first
    # upkeep swaps it: bubble 1 leaves the bottom wall, a new film between 2 and 3 goes to
    # the corner and its end at once onto the wall it leans towards, the left one (bubble 3
    # fills the corner). Then the foam comes to rest with no other T1: the dynamics' own rest
    # (`relax 1111` from the file: this T1 alone, the same sides, energy 2.37540), which
    # Newton's is since it balances what the dynamics do with walls (each segment's mass its
    # own; docs/physics.md, "Eq. 1 and Eq. 3"). (Newton's earlier energy, one tension a
    # component of films, let the films trade surfactant freely and went on to two more T1s,
    # which the dynamics do not make.)
    fixed = tmp_path / "fixed_corner.froth"
    text = (DATA / "corner_leave.froth").read_text()
    assert "\n1 0 0 constraint 1 2 " in text
    fixed.write_text(text.replace("\n1 0 0 constraint 1 2 ", "\n1 0 0 constraint 1 2 fixed "))
    printed, records = _run(
        tmp_path,
        f'load "{DATA / "corner_leave.froth"}"\n'
        'printf "= %.17g\\n", energy\n'
        "relax until 1e-8\n"
        'printf "= %d %d %d %d %d %d %.17g %.17g\\n", t1.count, bubble[1].sides, '
        "bubble[2].sides, bubble[3].sides, bubble[4].sides, bubble[5].sides, energy, "
        "sum(bubble, area) - 2\n"
        'dump "rest.froth"\nt1\n'
        f'load "{fixed}"\n'
        "relax until 1e-8\n"
        'printf "= %.17g %d %d %d %d %d %d\\n", energy, t1.count, bubble[1].sides, '
        "bubble[2].sides, bubble[3].sides, bubble[4].sides, bubble[5].sides\n",
    )
    e0 = float(printed[0][0])
    t1, *sides = (int(x) for x in printed[1][:6])
    energy, darea = (float(x) for x in printed[1][6:])
    pinned = [int(x) for x in printed[2][1:]]
    events = next(r for r in records if r.get("command") == "t1")["events"]
    assert t1 == 1 and sides == [3, 4, 7, 4, 5], (t1, sides)
    # first the leave beside the corner: bubble 1 and the outside lose their contact, 2 and
    # 3 gain one, at the wall piece's midpoint
    assert events[0]["lost"] == [1, 0] and events[0]["gained"] == [2, 3]
    assert (events[0]["x"], events[0]["y"]) == (pytest.approx(0.0175, abs=1e-15), 0.0)
    # (Newton's rest 2.37617 against the dynamics' 2.37540, 0.03% apart: the masses at
    # rest are each path's; 0.2% allowed. 2.9115 at the start)
    assert energy < 0.9 * e0 and energy == pytest.approx(2.3754, rel=0.002)
    # with the corner fixed the wall piece cannot swap: a bulk T1 happens instead, and the
    # rest is another foam (sides 3 4 6 4 4 measured)
    assert pinned[0] == 1 and pinned[1:] != sides, pinned
    assert abs(darea) < 1e-12  # the box stays filled (measured 0)
    foam = load(tmp_path / "rest.froth").foam
    validate(foam)
    assert _wall_points_off(foam) < 1e-12


def test_the_corner_t1_keeps_the_films_surfactant_and_makes_a_valid_foam():
    foam = load(CORNER_FILM).foam
    l_min = 0.07 * math.sqrt(0.5)
    films = foam.constraints.film_con < 0
    seg_film = foam.seg_film()
    mass_f = float(foam.seg_mass[foam.film_start[0]])
    mass_films = float(np.sum(foam.seg_mass[films[seg_film]]))
    areas = bubble_areas(foam)
    event = topology.t1(foam, 0, 1.2 * l_min)
    validate(foam)
    assert (event.lost, event.gained) == ((0, -1), (1, -1))
    # the film keeps its own mass exactly; the films' total is unchanged exactly (a wall
    # piece's mass is its length and does not count)
    seg_film = foam.seg_film()
    films = foam.constraints.film_con < 0
    assert float(foam.seg_mass[foam.film_start[0]]) == mass_f
    assert float(np.sum(foam.seg_mass[films[seg_film]])) == mass_films
    walls = ~films[seg_film]
    assert np.array_equal(foam.seg_mass[walls], seg_lengths(foam)[walls])
    # the new film end: on the bottom wall, 1.2 l_min from the corner; the film 1.2 l_min
    # long and perpendicular to the wall
    u = foam.n_points - 1
    assert foam.pos[u, 1] == 0.0 and foam.pos[u, 0] == pytest.approx(1.2 * l_min, rel=1e-15)
    s = foam.film_start[0]
    d = foam.pos[foam.seg_b[s]] - foam.pos[foam.seg_a[s]]
    assert abs(d[0]) < 1e-15 and abs(d[1]) == pytest.approx(1.2 * l_min, rel=1e-15)
    # the box stays filled; the two bubbles trade the area the move sweeps (O(l_min^2))
    new = bubble_areas(foam)
    assert abs(new.sum() - areas.sum()) < 1e-15
    assert np.max(np.abs(new - areas)) < 2 * l_min**2


def _walked_against(foam, width: float, height: float, floor: float = 0.0) -> list[int]:
    """The wall pieces of a box [0, width] x [floor, height] whose bubble is not on the box's
    side of them: a piece's first segment, a -> b, has its film_left bubble on its left
    (the rotation of b - a by +90 degrees), so a piece with its bubble on its left must have
    the box there, and one with its bubble on its right the outside."""
    bad = []
    for g in np.flatnonzero(foam.constraints.film_con >= 0):
        s = int(foam.film_start[g])
        a, b = foam.pos[foam.seg_a[s]], foam.pos[foam.seg_b[s]]
        d = b - a
        probe = 0.5 * (a + b) + 1e-6 * np.array([-d[1], d[0]]) / np.hypot(*d)
        box_on_left = 0 < probe[0] < width and floor < probe[1] < height
        if box_on_left != (foam.film_left[g] >= 0):
            bad.append(int(g))
    return bad


@pytest.mark.integration
def test_a_box_sheared_in_quasi_static_steps_makes_corner_t1s_and_stays_valid(tmp_path):
    # voronoi 40 in a box of walls, sheared at constant area: height x 0.95 and width / 0.95,
    # twelve times, each step relaxed to rest by Newton and dumped
    steps = 12
    text = "voronoi 40 seed 1 area 0.09 walls\nrelax until 1e-8\n"
    text += 'printf "= %.17g %.17g %.17g\\n", width, height, sum(bubble, target_area)\n'
    for k in range(1, steps + 1):
        text += "height := height * 0.95\nwidth := width / 0.95\nrelax until 1e-8\n"
        text += f'dump "step{k}.froth"\n'
        text += 'printf "= %.17g %.17g %.17g\\n", width, height, sum(bubble, area)\n'
    text += "t1\n"
    printed, records = _run(tmp_path, text)
    w0, h0, gas0 = (float(x) for x in printed[0])
    events = next(r for r in records if r.get("command") == "t1")["events"]
    # every relax until comes to rest: residual below 1e-8 on a mesh that needs no change,
    # and no "the mesh keeps changing" (steps 11 and 12 stopped so after 500 rounds and
    # 3,435 T1s each when a reach on a film the moving top wall had turned inside out made
    # a wall piece walked against its bubble: docs/scenes.md)
    relaxes = [r for r in records if r.get("command") == "relax"]
    assert len(relaxes) == steps + 1
    for r in relaxes:
        assert r["settled"] and r["residual"] < 1e-8 and r.get("note") is None, r
    # T1s: 37 measured on this kernel, 32 on 8cba4eb (before the wall ends' Newton energy):
    # on both the same 26 in the bulk, one corner T1 and a bubble leaving the left wall; the
    # rest at the top wall, which each step brings down by 4.8 to 2.6 l_min: 4 reaches each
    # undone by a leave within its step and one that stays here, 1 and 2 there. A cycle
    # makes thousands; a step at most 11 (the first rest's, from the raw Voronoi foam)
    assert 30 <= len(events) <= 45
    assert all(r["t1"] <= 11 for r in relaxes)
    # corner T1s (the outside on both sides of the swap: a film end passing a corner, or a
    # film leaving one): measured 1
    corner = [e for e in events if 0 in e["lost"] and 0 in e["gained"]]
    assert len(corner) >= 1
    for k in range(1, steps + 1):
        width, height, area = (float(x) for x in printed[k])
        assert width * height == pytest.approx(w0 * h0, rel=1e-12)  # the shear keeps area
        assert abs(area - width * height) < 1e-12 * width * height  # the box stays filled
        foam = load(tmp_path / f"step{k}.froth").foam
        validate(foam)  # loops, sides, wall points on their lines to 1e-9 x size
        assert foam.n_bubbles == 40  # nothing lost
        assert float(np.sum(foam.target_area)) == pytest.approx(gas0, rel=1e-14)
        assert _wall_points_off(foam) < 1e-12
        # at rest every point is in the box (to rounding: the wall points are on its
        # lines to 1e-12) and every wall piece has its bubble on the box's side
        lo, hi = foam.pos.min(axis=0), foam.pos.max(axis=0)
        assert min(lo) > -1e-12 and hi[0] < width + 1e-12 and hi[1] < height + 1e-12
        assert _walked_against(foam, width, height) == []


def test_the_leave_beside_a_corner_keeps_the_films_surfactant_and_makes_a_valid_foam():
    foam = load(DATA / "corner_leave.froth").foam
    l_min = 0.07 * math.sqrt(0.4)

    def film_mass() -> float:
        films = foam.constraints.film_con < 0
        return float(np.sum(foam.seg_mass[films[foam.seg_film()]]))

    mass, area = film_mass(), float(bubble_areas(foam).sum())
    (f,) = [g for g in range(foam.n_films) if topology.wall_t1_kind(foam, g)[0] == CORNER_LEAVE]
    event = topology.t1(foam, f, 1.2 * l_min)
    validate(foam)
    assert (event.lost, event.gained) == ((0, -1), (1, 2))
    # the films of the swap share their mass at one concentration and the new film's end
    # keeps it as it leaves the corner: the films' total to rounding (measured exact)
    assert film_mass() == pytest.approx(mass, rel=1e-15)
    assert float(bubble_areas(foam).sum()) == pytest.approx(area, rel=1e-15)
    # the corner keeps only its two wall pieces
    c = foam.constraints
    (corner,) = np.flatnonzero((c.vertex_con[:, 1] >= 0) & (np.hypot(*foam.pos.T) == 0))
    ends = [
        g
        for g in range(foam.n_films)
        if corner in (foam.seg_a[foam.film_start[g]], foam.seg_b[foam.film_start[g + 1] - 1])
    ]
    assert sorted(int(c.film_con[g]) for g in ends) == [0, 1]


@pytest.mark.integration
def test_a_wall_moved_past_a_film_s_free_end_brings_its_bubble_onto_the_wall_once(tmp_path):
    # reach_past.froth: the middle bubble hangs 0.015 above the bottom wall by a short film;
    # the box moved up by 0.03 (floor := 0.03, top := 1.03) leaves that film's free end 0.015
    # below the wall, outside the box, the film turned inside out and shorter than l_min
    # (0.07 here). Its reach brings the bubble onto the wall, its new piece's ends in the
    # order of the pieces beside them; before, the labels of the inside-out film put them
    # the wrong way round, the leave that followed put the new vertex below the wall, and
    # relax until stopped after 500 rounds and 417 T1s (measured on e0cafc5)
    printed, records = _run(
        tmp_path,
        f'load "{DATA / "reach_past.froth"}"\nfloor := 0.03\ntop := 1.03\n'
        "relax until 1e-8\n"
        'printf "= %d %d %.17g\\n", t1.count, bubble[2].sides, sum(bubble, area) - 3\n'
        'dump "rest.froth"\nt1\n',
    )
    (relax,) = [r for r in records if r.get("command") == "relax"]
    assert relax["settled"] and relax["residual"] < 1e-8 and relax.get("note") is None, relax
    t1, sides = int(printed[0][0]), int(printed[0][1])
    assert t1 == 1 and sides == 4  # the one reach; the bubble keeps the wall (measured 1, 4)
    (event,) = next(r for r in records if r.get("command") == "t1")["events"]
    assert sorted(event["lost"]) == [1, 3] and sorted(event["gained"]) == [0, 2]
    assert abs(float(printed[0][2])) < 1e-12  # the box (3 x 1) stays filled
    foam = load(tmp_path / "rest.froth").foam
    validate(foam)
    assert _wall_points_off(foam) < 1e-12
    lo, hi = foam.pos.min(axis=0), foam.pos.max(axis=0)  # every point in the moved box
    assert lo[0] > -1e-12 and lo[1] > 0.03 - 1e-12 and hi[0] < 3 + 1e-12 and hi[1] < 1.03 + 1e-12
    assert _walked_against(foam, 3.0, 1.03, floor=0.03) == []
