"""Walls: constraints in datafiles, points held on them, wall pieces and the forces on walls,
through ``froth run`` with the default settings (docs/scenes.md).

The analytic answers: a bubble of area A on a straight wall, with no wall energy, is at rest a
semicircle of radius R = sqrt(2 A / pi) meeting the wall at 90 degrees, its film's length pi R
and its pressure above the outside's gamma / R (Laplace); a film across a box between two
walls is straight, perpendicular to both, and pulls each with its tension gamma.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from froth.errors import FrothError
from froth.lang.datafile import load, loads
from froth.mesh.geometry import bubble_areas
from froth.mesh.writers import dumps_fe, dumps_froth
from tests.conftest import froth_run

DATA = Path(__file__).parent / "data" / "walls"


def run_script(tmp_path, text: str) -> tuple[list[str], subprocess.CompletedProcess]:
    script = tmp_path / "s.froth"
    script.write_text(text)
    r = froth_run("run", str(script), cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    return [ln for ln in r.stdout.splitlines() if ln.startswith("=")], r


@pytest.mark.integration
def test_a_bubble_on_a_wall_relaxes_to_a_semicircle(tmp_path):
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "semicircle.froth"}"\n'
        "set E_hat 0\n"
        # the paper's mesh, set (by default the lengths follow the bubble's size, A = 2:
        # l_max 0.57, a polygon of 7 segments)
        "set l_min 0.021\nset l_max 0.12\n"
        "relax 20\n"
        'print "=", bubble[1].area, film[2].length, bubble[1].pressure - C_w / '
        "bubble[1].target_area\n"
        'dump "rest.froth"\n',
    )
    area, length, dp = (float(x) for x in lines[0].split()[1:])
    R = math.sqrt(2 * area / math.pi)
    # the default mesh (l_max 0.12 on a film of length ~3.5: ~30 segments): an inscribed
    # polygon's length is short of the arc by (pi/N)^2/6 ~ 2e-3 relative; 0.5% bounds it
    assert length == pytest.approx(math.pi * R, rel=5e-3)
    # Laplace: the pressure jump across the film is gamma / R; discretised curvature and the
    # remaining motion (relax 20 = 20 T_lambda): 2%
    assert dp == pytest.approx(1.0 / R, rel=2e-2)
    foam = load(tmp_path / "rest.froth").foam
    film = foam.film_start[1], foam.film_start[2]
    pts = foam.pos[foam.seg_a[film[0] : film[1]]]
    centre_x = 0.5 * (foam.pos[0, 0] + foam.pos[1, 0])
    r = np.hypot(pts[:, 0] - centre_x, pts[:, 1])
    # every point of the film on the circle of radius R about the wall's midpoint: 1%
    assert np.max(np.abs(r / R - 1)) < 1e-2
    # the wall's points stay on the wall (y = 0) to rounding
    on_wall = foam.pos[foam.seg_a[foam.film_start[0] : foam.film_start[1]]]
    assert np.max(np.abs(on_wall[:, 1])) < 1e-14


@pytest.mark.integration
def test_a_film_across_a_box_is_straight_and_pulls_each_wall_with_its_tension(tmp_path):
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "box_film.froth"}"\n'
        "set E_hat 0\n"
        "relax 20\n"
        'print "=", film[7].length, constraint[2].fy, constraint[1].fy, constraint[2].fx, '
        "constraint[3].fx + constraint[4].fx, bubble[1].area, bubble[2].area\n"
        # (the rest state held for 40 more: the side walls' sum at t = 40 and 60)
        'relax 20\nprint "=", constraint[3].fx + constraint[4].fx\n'
        'relax 20\nprint "=", constraint[3].fx + constraint[4].fx\n',
    )
    length, fy_top, fy_bottom, fx_top, fx_sides, a1, a2 = (float(x) for x in lines[0].split()[1:])
    later = [float(ln.split()[1]) for ln in lines[1:]]
    # at rest the film is the shortest path between the walls: straight and vertical, of
    # length H = 1 (its ends slide along the walls until it meets them at 90 degrees); the
    # approach is exponential in time, and 20 T_lambda leave it within 1e-6
    assert length == pytest.approx(1.0, abs=1e-6)
    # the equal bubbles have the outside's pressure: the top wall is pulled down by the
    # film's tension alone, gamma = 1, the bottom one up (1e-6: the film's remaining tilt)
    assert fy_top == pytest.approx(-1.0, abs=1e-6)
    assert fy_bottom == pytest.approx(1.0, abs=1e-6)
    assert abs(fx_top) < 1e-6
    # the side walls take the bubbles' pressures, which differ by 2 C_w delta / A where the
    # film stands delta off the middle: the time stepping's error control (default accuracy)
    # leaves the film wandering about the middle, the sum 100 delta. Measured at t = 20, 40
    # and 60 (25 Dec 2026): -1.8e-6, 1.0e-5, 1.5e-5 before the gas pressures' drift on walls,
    # -1.8e-5, -2.3e-6, 1.6e-5 with it (delta up to 1.8e-7, where 1e-5 at t = 20 alone had been
    # set from one sample, 2.6e-8; the error control's own RMS bound on a step, 30 x accuracy
    # x l_min, is thousands of times larger); 5e-5 bounds the wander at all three
    assert len(later) == 2
    assert max(abs(fx_sides), *map(abs, later)) < 5e-5
    assert a1 == pytest.approx(1.0, abs=1e-6) and a2 == pytest.approx(1.0, abs=1e-6)


def test_a_walled_foam_dumps_and_loads_back_the_same(tmp_path):
    foam = load(DATA / "box_film.froth").foam
    again = loads(dumps_froth(foam), "again.froth").foam
    assert again.same_as(foam)
    fe = loads(dumps_fe(foam), "again.fe").foam
    assert np.array_equal(fe.pos, foam.pos)
    assert fe.constraints == foam.constraints


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "vertices\n1 0 0 fixed\n2 1 0 fixed\nedges\n1 1 2 tension 0\n",
            "has tension 0 but is on no constraint",
        ),
        (
            "constraint 1\nformula: y = 0\nvertices\n1 0 0.5 constraint 1\n2 1 0 fixed\n"
            "edges\n1 1 2\n",
            "is 0.5 from constraint 1 (y = 0)",
        ),
        ("constraint 1\nformula: y = Q\nvertices\n1 0 0 fixed\n", "unknown name 'Q'"),
        (
            "constraint 1\nformula: x^2 + y^2 = 1\nenergy:\ne1: 0\ne2: x\nvertices\n1 0 0 fixed\n",
            "constraint 1's energy has a component e2: in the string model",
        ),
        (
            "constraint 1\nformula: y = 0\ncontent:\nvertices\n1 0 0 fixed\n",
            "constraint 1's content integral needs its integrand",
        ),
        ("constraint 1\nvertices\n1 0 0 fixed\n", "constraint 1 needs a formula"),
        (
            "constraint 1\nformula: y = 0\nvertices\n1 0 0 constraint 2\n",
            "there is no constraint 2",
        ),
    ],
)
def test_bad_constraints_are_refused_with_their_line(text, message):
    with pytest.raises(FrothError) as info:
        loads(text, "bad.froth")
    assert message in str(info.value)
    assert info.value.loc is not None and info.value.loc.line is not None


def test_a_point_a_little_off_its_wall_is_put_on_it():
    text = (
        (DATA / "box_film.froth")
        .read_text()
        .replace("5 0.8 0 constraint 1", "5 0.8 1e-5 constraint 1")
    )
    r = loads(text, "near.froth")
    assert r.foam.pos[4, 1] == 0.0
    assert any("moved onto their constraints" in s for s in r.ignored)


@pytest.mark.integration
def test_walls_refuse_what_they_do_not_have_yet(tmp_path):
    script = tmp_path / "s.froth"
    script.write_text(f'load "{DATA / "box_film.froth"}"\nshear 0.1\n')
    r = froth_run("run", str(script), timeout=600)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert "s.froth:2:1" in r.stderr and "driven by moving its walls" in r.stderr


def test_relax_until_with_walls_is_solved_by_newton(tmp_path):
    # (it relaxed in time before Newton had constraints: tests/test_newton_walls.py)
    from froth.interp.session import Session

    s = Session()
    s.run(f'load "{DATA / "box_film.froth"}"\nset E_hat 0\n')
    out = json.dumps(s.run("relax until 1e-6\n"), default=str)
    assert "newton" in out and "relaxed in time" not in out and "no constraints" not in out


@pytest.mark.integration
def test_moving_a_wall_by_its_parameter_carries_the_film_s_end(tmp_path):
    # height := 1.5 moves the top wall (constraint 2: y = height) up by 0.5 with the point on it; the
    # film then relaxes to the new height: straight, of length 1.5, pulling with -gamma
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "box_film.froth"}"\n'
        "set E_hat 0\n"
        "relax 5\n"
        "height = 1.5\n"
        'print "=", vertex[6].y, vertex[3].y\n'
        "relax 20\n"
        'print "=", film[7].length, constraint[2].fy\n',
    )
    y6, y3 = (float(x) for x in lines[0].split()[1:])
    assert y6 == 1.5 and y3 == 1.5  # on y = H exactly (a line: one Newton step)
    length, fy = (float(x) for x in lines[1].split()[1:])
    # the film is straight again (1e-6, as in the box test); the bubbles were stretched, so
    # their gas pressures differ from the outside's by C_w (1 - 1.5) / 1.5 each side: the
    # top wall also feels that on its length W = 2: fy = -1 + 2 (p - p_out) with
    # p - p_out = 50 (1/1.5 - 1) = -16.67: about -34.3
    assert length == pytest.approx(1.5, abs=1e-6)
    assert fy == pytest.approx(-1.0 + 2.0 * 50.0 * (1.0 / 1.5 - 1.0), rel=1e-4)


def test_a_curved_wall_bounds_its_bubble_with_the_arc_not_the_chords():
    # a disk of radius 1 bounded by a circular wall drawn as 8 chords: the chords enclose
    # 2 sqrt(2) = 2.83; the wall's arcs (each chord's circular segment added) enclose pi,
    # exactly to rounding (froth.mesh.constraints.arc_area)
    from froth.mesh import geometry

    foam = load(DATA / "disk.froth").foam
    assert geometry.bubble_areas(foam)[0] == pytest.approx(math.pi, rel=1e-13)
    # the target area a datafile without `area` gets is the bubble's area as loaded: the arc's
    assert foam.target_area[0] == pytest.approx(math.pi, rel=1e-13)


@pytest.mark.integration
def test_a_bubble_bounded_by_wall_pieces_only_relaxes_and_rests(tmp_path):
    # disk.froth has no film with tension: its one bubble is bounded by the circle's wall
    # pieces alone, so nothing pulls and nothing moves. `relax 1` and `relax until` used to
    # stop with "float division by zero" (the exchange's stability limit divided by a rate of
    # 0); now both run, the energy stays 0 and the area pi (the arcs', exact to 1e-12)
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "disk.froth"}"\n'
        "relax 1\n"
        'printf "=E %.17g\\n", energy\n'
        "relax until 1e-8\n"
        'printf "=E %.17g\\n", energy\n'
        'printf "=A %.17g\\n", body[1].area\n',
    )
    values = [float(ln.split()[1]) for ln in lines]
    assert values[0] == 0.0 and values[1] == 0.0
    assert values[2] == pytest.approx(math.pi, rel=1e-12)


def test_a_walled_foam_survives_a_checkpoint_s_encoding():
    # a checkpoint stores the foam field by field (froth.interp.checkpoint): the walls with it
    import json as _json

    from froth.interp import checkpoint as ck

    foam = load(DATA / "box_film.froth").foam
    foam.constraints.items[1].drag = 2.5  # (a wall's own sliding drag goes with it)
    back = ck.decode_foam(_json.loads(_json.dumps(ck.encode_foam(foam))))
    assert back.same_as(foam) and back.constraints == foam.constraints
    assert [k.drag for k in back.constraints.items] == [None, 2.5, None, None]


@pytest.mark.integration
def test_a_voronoi_foam_in_a_box_of_walls_relaxes_and_its_walls_balance(tmp_path):
    lines, _ = run_script(
        tmp_path,
        "voronoi 30 seed 1 area 0.09 walls\n"
        "set E_hat 0\n"
        "relax 5\n"
        'print "=", sum(bubble, area) - width * height, constraint[1].fy, constraint[3].fy, '
        "constraint[1].fx + constraint[2].fx + constraint[3].fx + constraint[4].fx, "
        "constraint[1].fy + constraint[2].fy + constraint[3].fy + constraint[4].fy\n",
    )
    darea, fy_bottom, fy_top, fx_net, fy_net = (float(x) for x in lines[0].split()[1:])
    # the bubbles fill the box: their areas sum to it to rounding
    assert abs(darea) < 1e-12
    # the foam pushes (its films pull) each wall: the bottom one down... the forces are ~4
    assert fy_bottom > 1 and fy_top < -1
    # at rest the forces on the four walls cancel (Newton's third law), up to the model's
    # discretisation and the slow tangential relaxation of interior points at E_hat 0 (they
    # move along their films over the normal drag, docs/physics.md "Walls at E_hat 0"):
    # measured 0.045% of the wall force at the default l_max on c4c2f99 (0.5% when interior
    # points moved along their normals only); 1% bounds the default
    assert math.hypot(fx_net, fy_net) < 1e-2 * abs(fy_bottom)


@pytest.mark.integration
def test_a_bubble_leaves_a_wall_and_another_reaches_it(tmp_path):
    # leave.froth: the middle bubble touches the bottom wall along 0.02 < l_min; the first
    # upkeep swaps that wall piece (froth.kernel.wall_t1): the bubble is off the wall (four
    # sides to three), the piece is now a film of tension 1 between the bubbles beside it
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "leave.froth"}"\n'
        "set E_hat 0\n"
        "relax 10\n"
        'print "=", t1.count, bubble[2].sides, film[2].bubble1 * film[2].bubble2, '
        "film[2].rest_tension, film[2].length, sum(bubble, area) - 3\n"
        f'load "{DATA / "reach.froth"}"\n'
        "relax 10\n"
        'print "=", t1.count, bubble[2].sides, film[8].bubble1 * film[8].bubble2, '
        "film[8].rest_tension, film[8].length, sum(bubble, area) - 3\n",
    )
    t1, sides, pair, tension, length, darea = (float(x) for x in lines[0].split()[1:])
    assert (t1, sides, pair, tension) == (1, 3, 3, 1)  # bubbles 1 and 3 share film 2
    assert length > 0.021  # it grew from 1.2 l_min and did not swap back
    assert abs(darea) < 1e-12  # the box stays filled
    # reach.froth: the middle bubble hangs 0.015 above the bottom wall by a short film; the
    # swap brings it onto the wall: four sides, film 8 a wall piece (outside: bubble 0) that
    # then spreads under it
    t1, sides, pair, tension, length, darea = (float(x) for x in lines[1].split()[1:])
    assert (t1, sides, pair, tension) == (1, 4, 0, 0)
    assert length > 0.1 and abs(darea) < 1e-12


@pytest.mark.integration
def test_the_box_compression_scene_gives_the_gas_law_s_force(tmp_path):
    # scripts/scenes/box_compress.froth: 60 bubbles in a box, the top wall lowered 3% ten
    # times. Every bubble's gas is compressed by the box's area ratio r, so the foam pushes
    # the top wall up by (C_w / A_av)(1/r - 1) x its width more than at the start (the films'
    # pull on it changes little): 459.8 at r = 0.97^10; 1% bounds the pressures' spread and
    # the pull's change (measured 0.04%)
    script = Path(__file__).parent.parent / "scripts" / "scenes" / "box_compress.froth"
    r = froth_run("run", str(script), cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = [ln.split() for ln in r.stdout.splitlines() if ln.strip()[:1].isdigit()]
    rows = [[float(x) for x in row] for row in rows if len(row) == 4]
    assert len(rows) == 11
    h0, fy0 = rows[0][0], rows[0][1]
    h, fy = rows[-1][0], rows[-1][1]
    width = 60 * 0.09 / h0  # the square box: side sqrt(60 x 0.09), height h0 at the start
    expected = (50 / 0.09) * (h0 / h - 1) * width
    assert fy - fy0 == pytest.approx(expected, rel=1e-2)
    assert (tmp_path / "box_compress.png").stat().st_size > 10_000


def test_a_wall_move_that_would_cross_another_is_refused_and_nothing_moves():
    from froth.interp.session import Session

    s = Session()
    s.run(f'load "{DATA / "box_film.froth"}"\n')
    before = s.foam.pos.copy()
    with pytest.raises(FrothError) as info:
        s.run("height = -1\n")
    assert "turns a wall piece round" in str(info.value)
    assert np.array_equal(s.foam.pos, before)
    assert s.interpreter.globals["height"] == 1.0


@pytest.mark.integration
def test_plane_couette_the_wall_stress_tends_to_the_bulk_stress_as_the_speed_falls(tmp_path):
    # scripts/scenes/plane_couette.froth: a bamboo foam in a channel, the top wall carried at
    # U (no slip) until it has moved 0.1, the bottom held. The bulk stress (Eq. 7) is that of
    # straight films tilted by atan(0.1): 4 gamma sin(theta) / L = 0.0995 whatever U. The top
    # wall feels it plus the films' drag, lambda U/2 per length on each film: an excess linear
    # in U (measured: the ratios of the excesses at U, U/2, U/4 are 2.000 and 2.000)
    script = Path(__file__).parent.parent / "scripts" / "scenes" / "plane_couette.froth"
    r = froth_run("run", str(script), timeout=600)
    assert r.returncode == 0, r.stderr
    rows = [
        [float(x) for x in ln.split()] for ln in r.stdout.splitlines() if ln[:8].strip()[:1] == "0"
    ]
    assert [row[0] for row in rows] == [0.01, 0.005, 0.0025]
    L = 4.0
    theta = math.atan(0.1)
    bulk = 4 * math.sin(theta) / L
    for _, _, _, sxy, moved in rows:
        assert moved == pytest.approx(0.1, abs=1e-9)  # no slip: carried exactly U t
        assert sxy == pytest.approx(bulk, rel=1e-3)  # straight films: 1e-3 of their lag
    excess = [-fx_top / L - sxy for _, fx_top, _, sxy, _ in rows]
    # linear in U: halving the speed halves the excess (5%: the films' lag is not exactly
    # linear), and at the slowest the wall stress is the bulk's within 1%
    assert excess[0] / excess[1] == pytest.approx(2.0, rel=0.05)
    assert excess[1] / excess[2] == pytest.approx(2.0, rel=0.05)
    assert abs(excess[2]) < 1e-2 * bulk


@pytest.mark.integration
def test_a_channel_periodic_in_x_relaxes_its_films_straight_across(tmp_path):
    # channel.froth: four tilted films across a channel of period 4 between y = 1 and y = 2;
    # at rest each is straight across (length 1: energy 4), and the four pull the top wall
    # with fy = -4 (the bubbles at the outside's pressure); the bubbles fill the channel
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "channel.froth"}"\n'
        "set E_hat 0\n"
        "relax 20\n"
        'print "=", total_energy, constraint[2].fy, sum(bubble, area), vertex[5].x - vertex[1].x\n',
    )
    energy, fy, area, dx = (float(x) for x in lines[0].split()[1:])
    assert energy == pytest.approx(4.0, abs=1e-6)  # (1e-6: as the box test)
    assert fy == pytest.approx(-4.0, abs=1e-5)
    assert area == pytest.approx(4.0, abs=1e-12)
    assert abs(dx) < 1e-6


# (file, R from the area A, the film's length at rest): a bubble on one wall is a semicircle
# (A = pi R^2 / 2, length pi R); in the corner of two perpendicular walls a quarter circle
# (A = pi R^2 / 4, length pi R / 2); both at the Laplace pressure gamma / R above the outside
SHAPES = {
    "semicircle.froth": (lambda a: math.sqrt(2 * a / math.pi), math.pi),
    "corner.froth": (lambda a: math.sqrt(4 * a / math.pi), math.pi / 2),
}


@pytest.mark.integration
@pytest.mark.parametrize("name", sorted(SHAPES))
def test_a_bubble_on_a_wall_and_in_a_corner_converge_at_second_order_in_l_max(tmp_path, name):
    radius, arc = SHAPES[name]
    l_maxes = (0.12, 0.06, 0.03)
    script = ""
    for l_max in l_maxes:
        # l_min scaled with l_max at the default ratio 0.021 / 0.12
        script += (
            f'load "{DATA / name}"\nset E_hat 0\nset l_max {l_max}\nset l_min {l_max * 0.175}\n'
            "relax 20\n"
            'print "=", bubble[1].area, total_energy, '
            "bubble[1].pressure - C_w / bubble[1].target_area\n"
        )
    lines, _ = run_script(tmp_path, script)
    errors = []
    for line in lines:
        area, energy, dp = (float(x) for x in line.split()[1:])
        R = radius(area)
        # the energy (gamma = 1 at E_hat 0; the wall pieces carry none) against the arc's
        # length, and the pressure jump against Laplace's gamma / R
        errors.append((energy / (arc * R) - 1, dp * R - 1))
    # at the default l_max (0.12) within 1e-3 (measured 3.3e-4 on the wall, 4.7e-4 in the
    # corner: an inscribed polygon of about 30 and 15 segments)
    assert abs(errors[0][0]) < 1e-3 and abs(errors[0][1]) < 1e-3
    for coarse, fine in zip(errors[:-1], errors[1:], strict=True):
        for e_coarse, e_fine in zip(coarse, fine, strict=True):
            order = math.log2(abs(e_coarse / e_fine))
            # second order: each halving of l_max divides the error by 4 (measured orders
            # 1.8 to 2.3: the remesher's segment counts are whole numbers, so the halving is
            # not exact); 1.6 to 2.5 tells second order from first and third
            assert 1.6 < order < 2.5, (name, errors)


@pytest.mark.integration
def test_a_honeycomb_in_a_channel_is_at_rest_as_made(tmp_path):
    # 4 rows of 6 hexagons of area 0.09 (side s) between walls on the lattice's mirror lines:
    # the vertical films of the rows against a wall run down to it (length 2 s), the others
    # are s: 12 s + 24 s vertical and 3 x 12 s slanted films, 72 s in all; six films end on
    # each wall, pulling it with tension 1 each; the cells against a wall are 1.5 x 0.09
    lines, _ = run_script(
        tmp_path,
        "honeycomb 6 4 area 0.09 channel\n"
        'printf "= %.17g %.17g %.17g\\n", total_energy, constraint[2].fy, constraint[1].fy\n'
        "relax 2\n"
        'printf "= %.17g %.17g %.17g\\n", total_energy, constraint[2].fy, constraint[1].fy\n'
        'printf "= %.17g %.17g %d %d\\n", max(bubble, area), min(bubble, area), '
        "count(bubble, id), t1.count\n",
    )
    s = math.sqrt(2 * 0.09 / (3 * math.sqrt(3)))
    made, rested, areas = ([float(x) for x in line.split()[1:]] for line in lines)
    # the energy is the films' length (E_hat 1 at rest: gamma = 1): to rounding as made;
    # after relax 2 still (at rest: a move of 1e-9 of s would change it by less than 1e-12)
    assert made[0] == pytest.approx(72 * s, rel=1e-12)
    assert rested[0] == pytest.approx(72 * s, rel=1e-12)
    # the pressures all equal the outside's (straight films): the walls feel the tensions only
    for fy in (made, rested):
        assert fy[1] == pytest.approx(-6.0, abs=1e-9) and fy[2] == pytest.approx(6.0, abs=1e-9)
    # the areas after the relax: Qhull's vertices are exact to about 1e-15 of the box, and the
    # relax moves the foam by as much: 2e-11 relative measured; 1e-9 bounds it
    assert areas == pytest.approx([0.135, 0.09, 24, 0], rel=1e-9)


def test_a_content_integral_closes_the_bubble_along_its_wall():
    # drop_content.fe bounds its bubble as Surface Evolver's slidestr.fe does: the facet has
    # no edge along the wall y = 0, whose constraint has a content integral; froth closes the
    # loop with a wall piece on the constraint, so the foam is semicircle.froth's (which
    # gives the wall piece itself) exactly: the same points, films, areas and wall
    content = load(DATA / "drop_content.fe").foam
    piece = load(DATA / "semicircle.froth").foam
    assert content.n_bubbles == piece.n_bubbles == 1
    assert content.n_films == piece.n_films
    assert float(bubble_areas(content)[0]) == float(bubble_areas(piece)[0]) == 2.0
    np.testing.assert_array_equal(np.sort(content.film_tension), np.sort(piece.film_tension))
    assert sorted(map(tuple, content.pos.tolist())) == sorted(map(tuple, piece.pos.tolist()))


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
def test_surface_evolver_and_froth_relax_the_content_bounded_drop_to_a_semicircle(tmp_path):
    # the same file in both: SE (`r` three times: 24 edges, then g 200 and hessian) and froth
    # (relax 20 at E_hat 0, the paper's mesh, set); each energy against the semicircle of its own
    # area (SE holds the volume at 2; froth's gas law lets it settle at 1.93)
    cmds = tmp_path / "cmds.txt"
    cmds.write_text(
        'r\nr\nr\ng 200\nhessian\nhessian\nprintf "= %.12f %.12f %.12f\\n", total_energy, '
        "body[1].volume, body[1].pressure\nq\n"
    )
    se = subprocess.run(
        ["evolver", "-x", "-f", str(cmds), str(DATA / "drop_content.fe")],
        capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=120,
    )  # fmt: skip
    se_line = next(ln for ln in se.stdout.splitlines() if ln.startswith("="))
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "drop_content.fe"}"\nset E_hat 0\nset l_min 0.021\nset l_max 0.12\n'
        "relax 20\n"
        'printf "= %.12f %.12f %.12f\\n", total_energy, bubble[1].area, '
        "bubble[1].pressure - C_w / bubble[1].target_area\n",
    )
    for line in (se_line, lines[0]):
        energy, area, dp = (float(x) for x in line.split()[1:])
        R = math.sqrt(2 * area / math.pi)
        # an inscribed polygon of 24 (SE) or about 30 (froth) edges is long by about
        # (pi/N)^2/6 relative: 1.1e-3 and 3.4e-4 measured; 2e-3 bounds both
        assert energy == pytest.approx(math.pi * R, rel=2e-3)
        # Laplace's pressure gamma / R: 9.7e-4 (SE) and 2.2e-4 (froth) measured
        assert dp == pytest.approx(1 / R, rel=2e-3)


@pytest.mark.integration
def test_a_film_end_carried_into_a_corner_passes_it_onto_the_other_wall(tmp_path):
    # into_corner.froth: a small bubble on the left wall of a 2 x 1 box; the wall moves down
    # along itself (no slip) and carries the bubble's lower film end into the bottom-left
    # corner, where the big bubble's wall piece beneath it shrinks below l_min: the T1 at the
    # corner (froth.kernel.wall_t1.corner_t1) passes the end onto the bottom wall, and the
    # small bubble fills the corner. The wall then stops and lets its ends slide: the bubble
    # rests as a quarter circle
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "into_corner.froth"}"\n'
        "set l_max 0.05\nset l_min 0.00875\nrelax 1\n"
        "constraint[2].vy = -0.2\nrelax 1.5\n"
        "constraint[2].vy = 0\nconstraint[2].slip = 1\nrelax 10\n"
        'printf "= %d %d %.17g %.17g\\n", t1.count, bubble[1].sides, bubble[1].area, '
        "sum(bubble, area) - 2\n"
        'dump "rest.froth"\n',
    )
    t1, sides, area, darea = (float(x) for x in lines[0].split()[1:])
    assert t1 == 1 and sides == 3  # one T1; the bubble bounded by two wall pieces and its film
    assert abs(darea) < 1e-12  # the box stays filled (measured 4e-16)
    foam = load(tmp_path / "rest.froth").foam
    c = foam.constraints
    # every point on a wall exactly on it (straight walls: Newton's snap is exact)
    for k, fixed_coord in ((0, (1, 0.0)), (1, (0, 0.0)), (2, (0, 2.0)), (3, (1, 1.0))):
        on = np.zeros(foam.n_points, bool)
        for f in np.flatnonzero(c.film_con == k):
            lo, hi = foam.film_start[f], foam.film_start[f + 1]
            on[foam.seg_a[lo:hi]] = on[foam.seg_b[lo:hi]] = True
        axis, value = fixed_coord
        assert np.max(np.abs(foam.pos[on, axis] - value)) < 1e-14
    # the bubble's film: a quarter circle about the corner, R = sqrt(4A/pi); its points (an
    # inscribed polygon of ~16 segments) within 0.5% of R (measured 0.1%)
    film = (c.film_con < 0) & ((foam.film_left == 0) | (foam.film_right == 0))
    (f,) = np.flatnonzero(film)  # (bubble 1's one film)
    lo, hi = foam.film_start[f], foam.film_start[f + 1]
    pts = foam.pos[np.r_[foam.seg_a[lo:hi], foam.seg_b[hi - 1]]]
    R = math.sqrt(4 * area / math.pi)
    assert np.max(np.abs(np.hypot(pts[:, 0], pts[:, 1]) / R - 1)) < 5e-3


@pytest.mark.integration
def test_the_t1_at_a_corner_is_logged_where_it_happens(tmp_path):
    script = tmp_path / "s.froth"
    script.write_text(
        f'load "{DATA / "into_corner.froth"}"\nset l_max 0.05\nset l_min 0.00875\nrelax 1\n'
        "constraint[2].vy = -0.2\nrelax 1.5\nt1\n"
    )
    r = froth_run("run", str(script), "--json", cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    t1 = next(json.loads(ln) for ln in r.stdout.splitlines() if '"command": "t1"' in ln)
    (event,) = t1["events"]
    # the big bubble (2) loses the corner to the small one (1); the outside is bubble 0
    assert event["lost"] == [2, 0] and event["gained"] == [1, 0]
    # at the corner's wall piece on the left wall, shorter than l_min: x = 0, y < l_min
    assert event["x"] == 0.0 and 0.0 < event["y"] < 0.00875
