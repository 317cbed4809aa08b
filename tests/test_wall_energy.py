"""Wall pieces with a tension (a wall energy): through `froth run`.

A wall piece of tension sigma adds sigma times its chords' length to the energy, and its pull
acts on the film ends on it, the wall taking the pull's normal part (docs/physics.md, "Wall
energy"). A film of tension gamma ending on a wall between pieces a and b is at rest when
gamma cos(theta_a) = sigma_b - sigma_a, theta_a the angle between the film and piece a. A
bubble of area A on a straight wall whose wetted piece has tension sigma (nothing outside it)
is then a circular cap meeting the wall at theta inside the bubble, cos(theta) = -sigma /
gamma, of radius R with A = R^2 (theta - sin(theta) cos(theta)); its energy is
gamma 2 theta R + sigma 2 R sin(theta) = 2 gamma A / R and its pressure gamma / R above the
outside's (Laplace).
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from froth.lang.datafile import load, loads
from froth.mesh.writers import dumps_fe, dumps_froth
from tests.test_newton_walls import froth_and_se_at_rest, run_script

DATA = Path(__file__).parent / "data" / "walls"
SIGMA = 0.5  # the wetted piece's tension in wetted_cap.froth


def cap(area: float, gamma: float, sigma: float) -> tuple[float, float, float]:
    """The cap's (energy, pressure above the outside, arc length) for its area."""
    theta = math.acos(-sigma / gamma)
    R = math.sqrt(area / (theta - math.sin(theta) * math.cos(theta)))
    return gamma * 2 * theta * R + sigma * 2 * R * math.sin(theta), gamma / R, 2 * theta * R


@pytest.mark.integration
def test_newton_puts_a_bubble_on_a_wetted_wall_at_the_cap_converging_in_l_max(tmp_path):
    l_maxes = (0.12, 0.06, 0.03)
    script = ""
    for l_max in l_maxes:
        # tests/test_walls.py's meshes (l_min at the default ratio); E_hat 0: gamma = 1
        script += (
            f'load "{DATA / "wetted_cap.froth"}"\nset E_hat 0\nset l_max {l_max}\n'
            f"set l_min {l_max * 0.175}\nrelax until 1e-10\n"
            'printf "= %.15g %.15g %.15g\\n", bubble[1].area, total_energy, '
            "bubble[1].pressure - C_w / bubble[1].target_area\n"
        )
    lines, _ = run_script(tmp_path, script)
    errors = []
    for line in lines:
        area, energy, dp = (float(x) for x in line.split()[1:])
        e, p, _ = cap(area, 1.0, SIGMA)
        errors.append((energy / e - 1, dp / p - 1))
    # at the paper's l_max 0.12 within 1e-3 (measured 3.3e-4 for both: the inscribed polygon
    # of about 30 segments, as the semicircle's, tests/test_walls.py)
    assert abs(errors[0][0]) < 1e-3 and abs(errors[0][1]) < 1e-3, errors
    for coarse, fine in zip(errors[:-1], errors[1:], strict=True):
        for e_coarse, e_fine in zip(coarse, fine, strict=True):
            order = math.log2(abs(e_coarse / e_fine))
            # second order, as the semicircle's (each halving of l_max divides the error by
            # about 4; the remesher's segment counts are whole numbers): 1.6 to 2.5 tells
            # second order from first and third
            assert 1.6 < order < 2.5, errors


@pytest.mark.integration
@pytest.mark.parametrize("integrator", ["rkc", "explicit"])
def test_the_dynamics_relax_a_bubble_on_a_wetted_wall_to_the_cap(tmp_path, integrator):
    # the default physics (E_hat 1, surfactant on the films, none on the wall piece) on the
    # paper's mesh: the film's tension at rest is its own (its surfactant spread over a longer
    # film), so the cap's angle is read with it
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "wetted_cap.froth"}"\nset integrator {integrator}\n'
        "set l_min 0.021\nset l_max 0.12\nrelax 20\n"
        'printf "= %.15g %.15g %.15g %.15g %.15g %.15g\\n", bubble[1].area, total_energy, '
        "bubble[1].pressure - C_w / bubble[1].target_area, film[2].tension, film[2].length, "
        "film[1].tension\n",
    )
    area, energy, dp, gamma, length, sigma = (float(x) for x in lines[0].split()[1:])
    # the wall piece keeps its tension (no surfactant), the film's is below 1 (stretched)
    assert sigma == SIGMA
    assert 0.85 < gamma < 0.95
    e, p, arc = cap(area, gamma, SIGMA)
    # the discretisation as in Newton's test (3.3e-4 at E_hat 0) and what relax 20 leaves
    # of the motion: measured 5.2e-4 (energy and pressure) and 1.7e-4 (the arc) under rkc;
    # 1e-3 bounds them, and a film meeting the wall at 90 degrees (a semicircle of the same
    # area) is 8% off in energy
    assert energy == pytest.approx(e, rel=1e-3)
    assert dp == pytest.approx(p, rel=1e-3)
    assert length == pytest.approx(arc, rel=1e-3)


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
def test_surface_evolver_and_froth_agree_on_a_box_whose_wall_pieces_have_tensions(tmp_path):
    # newton_box.fe with tensions 0.3, 0.1 (bottom), 0.25 (right), 0.2 (top), 0.15 (left, corner
    # to corner: a constant) on its wall pieces: each film end slides to Young's angle. Both
    # count each wall piece's tension times its length (SE's sum(edge, length*density)).
    (energy, a1, a2, a3, p1, p2, p3), (se_energy, se_a3, se_p1, se_p2) = froth_and_se_at_rest(
        tmp_path, DATA / "wall_tension.fe"
    )
    # the brief's 1e-6 relative: the same discrete minimum on the same mesh
    assert se_energy == pytest.approx(energy, rel=1e-6)
    assert se_a3 == pytest.approx(a3, rel=1e-6)
    assert se_p1 == pytest.approx(p1 - p3, rel=1e-6)
    assert se_p2 == pytest.approx(p2 - p3, rel=1e-6)


def test_a_wall_piece_s_tension_loads_dumps_and_counts_in_the_energy():
    foam = load(DATA / "wall_tension.fe").foam
    c = foam.constraints
    pieces = sorted(float(t) for t, k in zip(foam.film_tension, c.film_con, strict=True) if k >= 0)
    # the seven wall pieces, five of them with a tension, and the three films of tension 1
    assert pieces == [0.0, 0.0, 0.1, 0.15, 0.2, 0.25, 0.3]
    for text in (dumps_froth(foam), dumps_fe(foam)):
        again = loads(text).foam
        assert sorted(again.film_tension.tolist()) == sorted(foam.film_tension.tolist())
        assert again.constraints.film_con.tolist() == c.film_con.tolist()


@pytest.mark.integration
def test_on_a_curved_wall_the_dynamics_rest_where_newton_does(tmp_path):
    # wetted_circle.froth: a bubble outside the unit circle on a wall piece of tension 0.5.
    # The pieces' chords pull the film ends along the curve (each chord's direction turning
    # with it); Newton minimises the same energy. Newton, then each integrator from the file.
    script = ""
    for how in (
        "relax until 1e-10",
        "set integrator explicit\nrelax 20",
        "set integrator rkc\nrelax 20",
    ):
        script += (
            f'load "{DATA / "wetted_circle.froth"}"\nset E_hat 0\n{how}\n'
            'printf "= %.15g %.15g\\n", total_energy, vertex[1].x\n'
        )
    lines, _ = run_script(tmp_path, script)
    (e_newton, x_newton), *dynamics = [tuple(float(x) for x in ln.split()[1:]) for ln in lines]
    # the film end leaves x = -0.5 (where it starts, and where a wall piece of tension 0
    # leaves it: -0.492 at rest) for -0.3351
    assert -0.34 < x_newton < -0.33
    for energy, x in dynamics:
        # relax 20 at E_hat 0 leaves the slow tangential modes a little way from rest
        # (docs/scenes.md, "Rest states"): measured 4.9e-8 (explicit) and 4.5e-8 (rkc) in
        # the energy and 1.4e-6 at the end; 1e-6 and 1e-5 bound them
        assert energy == pytest.approx(e_newton, rel=1e-6)
        assert abs(x - x_newton) < 1e-5


@pytest.mark.integration
def test_a_wall_piece_of_tension_on_a_parametric_boundary_rests_as_on_a_constraint(tmp_path):
    # the same cap with its wall written as `boundary 1 parameters 1` and the piece as
    # `boundary 1 density 0.5`: the same points, the same minimum
    script = ""
    for name in ("wetted_cap.froth", "wetted_cap_boundary.fe"):
        script += (
            f'load "{DATA / name}"\nset E_hat 0\nset l_max 0.12\nset l_min 0.021\n'
            'relax until 1e-10\nprintf "= %.15g %.15g\\n", total_energy, film[1].tension\n'
        )
    lines, _ = run_script(tmp_path, script)
    (e_con, s_con), (e_bnd, s_bnd) = [tuple(float(x) for x in ln.split()[1:]) for ln in lines]
    assert s_con == s_bnd == SIGMA
    # measured equal to the last digit printed; 1e-12 is Newton's residual's reach
    assert e_bnd == pytest.approx(e_con, rel=1e-12)


@pytest.mark.integration
def test_the_walls_take_the_pieces_pulls_at_their_corners_and_balance_at_rest(tmp_path):
    # wall_tension.fe at Newton's rest: a wall's force along itself is its pieces' pulls on
    # its corners (its film end slides, so the wall takes only that end's normal force):
    # the bottom wall, pieces 0.3 and 0.1 between corners at x = 0 and 2, is pulled along +x
    # by 0.3 - 0.1; the top (0.2 and 0) along -x by 0.2; the right (0.25 from its bottom
    # corner, 0) up by 0.25; the left piece (0.15, corner to corner) pulls both its corners
    # and adds nothing along it. In a closed box the foam's forces on its walls sum to zero.
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "wall_tension.fe"}"\nset E_hat 0\nset curved_films off\n'
        "set l_min 0.05\nset l_max 10\nrelax until 1e-12\n"
        'printf "= %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\\n", constraint[1].fx, '
        "constraint[1].fy, constraint[2].fx, constraint[2].fy, constraint[3].fx, "
        "constraint[3].fy, constraint[4].fx, constraint[4].fy\n",
    )
    f = [float(x) for x in lines[0].split()[1:]]
    fx, fy = f[0::2], f[1::2]
    # the tangential loads are sums of the pieces' tensions: rounding (1e-12)
    assert fx[0] == pytest.approx(0.2, abs=1e-12)
    assert fx[2] == pytest.approx(-0.2, abs=1e-12)
    assert fy[1] == pytest.approx(0.25, abs=1e-12)
    assert abs(fy[3]) < 1e-12
    # the balance: measured 6e-15 and 5e-14 (Newton's residual 1e-12 bounds it)
    assert abs(sum(fx)) < 1e-11 and abs(sum(fy)) < 1e-11


@pytest.mark.integration
def test_a_bubble_that_reaches_a_wetted_wall_wets_it_with_the_wall_s_tension(tmp_path):
    # reach.froth (the middle bubble 0.015 above the bottom wall by a short film; its T1
    # brings the bubble onto the wall, tests/test_walls.py) with every wall piece of tension
    # 0.5: the box is filled, so the whole wall (length 8) is wetted before and after the T1,
    # the pieces' pulls cancel at every film end on a straight wall, and the run is the
    # tension-0 run's with 0.5 x 8 = 4 more energy. The new piece (film 8) takes the tension
    # of the pieces beside it; before, it was made with tension 0 and the energy was 0.25 less
    wetted = tmp_path / "reach_wetted.froth"
    text = (DATA / "reach.froth").read_text()
    assert text.count(" tension 0 constraint") == 7
    wetted.write_text(text.replace(" tension 0 constraint", " tension 0.5 constraint"))
    out = {}
    for name, path in (("dry", DATA / "reach.froth"), ("wetted", wetted)):
        lines, _ = run_script(
            tmp_path,
            f'load "{path}"\nrelax 10\n'
            'printf "= %d %d %.15g %.15g %.15g\\n", t1.count, film[8].bubble1 * film[8].bubble2, '
            "film[8].tension, film[8].length, energy\n",
        )
        out[name] = [float(x) for x in lines[0].split()[1:]]
    (t1_d, pair_d, sig_d, len_d, e_d), (t1_w, pair_w, sig_w, len_w, e_w) = out["dry"], out["wetted"]
    assert (t1_d, pair_d, sig_d) == (1, 0, 0)  # film 8 a wall piece (outside: bubble 0)
    assert (t1_w, pair_w, sig_w) == (1, 0, 0.5)  # the same T1; the new piece wets at 0.5
    # the same rest state: the cancelling pulls change the rounding, not the forces, and rkc's
    # error control leaves each run ~1e-7 from rest (film 8's lengths measured 1.3e-7 apart;
    # 1e-6 bounds it); the energy, stationary at rest, 4 + 1e-13 apart (1e-9 bounds it)
    assert len_w == pytest.approx(len_d, abs=1e-6)
    assert e_w - e_d == pytest.approx(4.0, abs=1e-9)
