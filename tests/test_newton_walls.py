"""Newton's equilibria with walls (froth.kernel.minimize with froth.kernel.newton_walls;
docs/equilibrium.md, "Walls"): `relax until` on scenes with constraints, through `froth run`.

The analytic answers are tests/test_walls.py's: a bubble of area A on a straight wall is at
rest a semicircle of radius R = sqrt(2A/pi), its film pi R long and its pressure gamma / R
above the outside's; in a corner a quarter circle, R = sqrt(4A/pi), length pi R / 2; a film
across a box is straight, perpendicular to both walls, and pulls each with its tension.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from froth.kernel import minimize, topology
from froth.lang.datafile import load
from froth.settings import Settings
from tests.conftest import froth_run

DATA = Path(__file__).parent / "data" / "walls"


def run_script(tmp_path, text: str, json_out: bool = False):
    script = tmp_path / "s.froth"
    script.write_text(text)
    r = froth_run("run", str(script), *(["--json"] if json_out else []), cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    # (with --json the results are JSON on stdout and print's lines go to stderr)
    text = r.stdout + "\n" + r.stderr
    lines = [ln for ln in text.splitlines() if ln.startswith("=")]
    objects = [json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith("{")]
    return lines, objects


SHAPES = {  # the bubble's radius from its area, and its arc as a multiple of R
    "semicircle.froth": (lambda a: math.sqrt(2 * a / math.pi), math.pi),
    "corner.froth": (lambda a: math.sqrt(4 * a / math.pi), math.pi / 2),
}


@pytest.mark.integration
@pytest.mark.parametrize("name", sorted(SHAPES))
def test_newton_puts_a_bubble_on_a_wall_or_in_a_corner_at_rest_converging_in_l_max(tmp_path, name):
    radius, arc = SHAPES[name]
    l_maxes = (0.12, 0.06, 0.03)
    script = ""
    for l_max in l_maxes:
        # the dynamic test's meshes (tests/test_walls.py): l_min at the default ratio
        script += (
            f'load "{DATA / name}"\nset E_hat 0\nset l_max {l_max}\nset l_min {l_max * 0.175}\n'
            "relax until 1e-10\n"
            'printf "= %.15g %.15g %.15g\\n", bubble[1].area, total_energy, '
            "bubble[1].pressure - C_w / bubble[1].target_area\n"
            'foreach film f where f.rest_tension > 0 do printf "= n %d\\n", f.points - 1\n'
        )
    lines, objects = run_script(tmp_path, script, json_out=True)
    relaxes = [o for o in objects if o["command"] == "relax"]
    assert len(relaxes) == 3
    for o in relaxes:
        # Newton's rest state, not the dynamics': no fallback, no note, residual reached (from
        # the square start the finest mesh's trust radius, l_min / 2, lets 200 iterations
        # stall once, and the usual short dynamics burst carries it on: that is allowed)
        assert o["method"] == "newton" and "note" not in o and o["settled"], o
        assert o["residual"] < 1e-10 and o["dynamics_bursts"] <= 1
    counts = [int(ln.split()[2]) for ln in lines if ln.split()[1] == "n"]
    lines = [ln for ln in lines if ln.split()[1] != "n"]
    errors = []
    for line in lines:
        area, energy, dp = (float(x) for x in line.split()[1:])
        R = radius(area)
        errors.append((energy / (arc * R) - 1, dp * R - 1))
    # the arc's segments at each mesh: the order is in the mesh's spacing, arc / n. The arc's
    # points slide along it at E_hat 0 (docs/physics.md, "Walls at Ê = 0"), so n follows the
    # remeshing's history, not l_max alone: 35, 64, 133 on the wall (errors x n^2 = 0.41,
    # 0.41, 0.41), 14, 28, 56 in the corner (measured)
    assert len(counts) == 3 and len(errors) == 3
    # at l_max 0.12 within the dynamic test's 1e-3 (Newton: 3.2e-4 and 2.8e-4 on the wall,
    # 4.7e-4 and 3.6e-4 in the corner, as the dynamics: the inscribed polygon's error)
    assert abs(errors[0][0]) < 1e-3 and abs(errors[0][1]) < 1e-3
    pairs = zip(errors[:-1], errors[1:], counts[:-1], counts[1:], strict=True)
    for coarse, fine, n_coarse, n_fine in pairs:
        for e_coarse, e_fine in zip(coarse, fine, strict=True):
            # second order, the dynamic test's bounds: 1.6 to 2.5 tells it from first and third
            order = math.log(abs(e_coarse / e_fine)) / math.log(n_fine / n_coarse)
            assert 1.6 < order < 2.5, (name, errors, counts)


@pytest.mark.integration
def test_newton_straightens_a_film_across_a_box_perpendicular_to_both_walls(tmp_path):
    lines, objects = run_script(
        tmp_path,
        f'load "{DATA / "box_film.froth"}"\nset E_hat 0\nrelax until 1e-10\n'
        'printf "= %.15g %.15g %.15g %.15g %.15g %.15g %.15g\\n", film[7].length, '
        "constraint[2].fy, constraint[1].fy, constraint[2].fx, vertex[5].x, vertex[6].x, "
        "bubble[1].area\n",
        json_out=True,
    )
    relax = next(o for o in objects if o["command"] == "relax")
    assert relax["method"] == "newton" and "note" not in relax
    length, fy_top, fy_bottom, fx_top, x5, x6, a1 = (float(x) for x in lines[0].split()[1:])
    # straight and vertical: the ends at the same x to the residual 1e-10 over the film's
    # stiffness gamma / H = 1, so the length is H to (1e-10)^2; 1e-9 bounds both
    assert abs(x5 - x6) < 1e-9 and length == pytest.approx(1.0, abs=1e-9)
    # the film pulls each wall with its tension gamma = 1 (the equal bubbles' pressures are
    # the outside's to 1e-10 x C_w / A): 1e-8
    assert fy_top == pytest.approx(-1.0, abs=1e-8) and fy_bottom == pytest.approx(1.0, abs=1e-8)
    assert abs(fx_top) < 1e-8
    # the film's ends in the middle (equal areas): the residual over the gas stiffness
    assert x5 == pytest.approx(1.0, abs=1e-9) and a1 == pytest.approx(1.0, abs=1e-9)


def _session(scene: str, settings: str = ""):
    from froth.interp.session import Session

    s = Session()
    s.run(f'load "{scene}"\n{settings}\n')
    return s


def _print(s, expr: str) -> list[float]:
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        s.run(f'printf "%.17g %.17g\\n", {expr}\n')
    return [float(x) for x in buf.getvalue().split()]


@pytest.mark.parametrize(
    "name, settings",
    [
        ("semicircle.froth", ""),  # the defaults: E_hat 1, D_m auto (one tension per film)
        ("corner.froth", "set E_hat 0"),
        ("box_film.froth", "set E_hat 1\nset D_m 0"),  # each segment keeps its mass
        ("cap.froth", "set E_hat 0\nset l_min 0.021\nset l_max 0.12"),  # a circular wall
        ("channel.froth", ""),
    ],
)
def test_the_constraints_multipliers_are_froth_s_forces_on_the_walls(name, settings):
    s = _session(DATA / name, settings)
    s.run("relax until 1e-10\n")
    # at rest: Newton called again converges at once, and its multipliers are the walls'
    r = minimize.equilibrate(s.foam, s.settings, 1e-10)
    assert r["status"] == "converged" and r["iterations"] <= 1
    measured = np.array(
        [_print(s, f"constraint[{k + 1}].fx, constraint[{k + 1}].fy") for k in range(len(r["wall_forces"]))]
    )  # fmt: skip
    scale = max(1.0, float(np.max(np.abs(measured))))
    # the same forces: the multiplier of a sliding point is its normal force, and at rest
    # the rest of it (along the wall) is the residual, 1e-10; 1e-8 (the brief's bound)
    assert np.max(np.abs(r["wall_forces"] - measured)) < 1e-8 * scale


@pytest.mark.integration
@pytest.mark.parametrize("name", ["semicircle.froth", "corner.froth", "box_film.froth"])
def test_newton_s_rest_state_is_the_dynamics_rest_state_on_straight_walls(name):
    s = _session(DATA / name, "set E_hat 0\nset l_min 0.021\nset l_max 0.12")
    s.run("relax until 1e-10\n")
    energy = _print(s, "total_energy, bubble[1].area")
    before = s.foam.pos.copy()
    s.run("relax 40\n")  # the dynamics, for long, from Newton's rest state
    after = _print(s, "total_energy, bubble[1].area")
    # the dynamics leaves it where it is: the points move by the time stepping's error
    # (measured 4.5e-8 and 1.9e-8 of a unit of length; box_film remeshes, 1e-7 of its
    # energy); 1e-6 bounds them, and the energies agree to 1e-7 relative (measured 4e-8)
    if s.foam.pos.shape == before.shape:
        assert np.max(np.abs(s.foam.pos - before)) < 1e-6
    assert after[0] == pytest.approx(energy[0], rel=1e-7)
    assert after[1] == pytest.approx(energy[1], rel=1e-7)


@pytest.mark.parametrize(
    "l_max, accuracy, bound",
    [
        # the default accuracy: RKC's error control leaves the resting foam wandering about
        # Newton's state, its energy within 8.5e-8 relative of Newton's at t = 40, 80 and 160
        # (one realisation gave 2.0e-10, another, after rounding-level changes elsewhere in the
        # kernel, 8.5e-8); 1e-6 holds that, and the old force (the chord's whole push: 1.7e-5)
        # fails it by 17 times. The tight-accuracy case below carries the 1e-10 claim.
        (0.12, "", 1e-6),
        # a tighter accuracy takes the time stepping's error out: measured 1.1e-12 (6.9e-7
        # before); 1e-10, the brief's Newton tolerance
        (0.03, "set accuracy 1e-6", 1e-10),
    ],
)
def test_on_a_circular_wall_newton_and_the_dynamics_rest_at_the_same_state(l_max, accuracy, bound):
    # The dynamics pushes a film's end on a curved wall with the arc-inclusive area's
    # derivative along the wall (walls.drop_arc_push: the wall chord's push is the wall's),
    # the force of Newton's energy, so both rest at its minimum (docs/scenes.md)
    s = _session(
        DATA / "cap.froth",
        f"set E_hat 0\nset l_min {l_max * 0.175}\nset l_max {l_max}\n{accuracy}",
    )
    # Newton to 1e-12: at E_hat 0 the interior points move along their films too, whose soft
    # tangential modes (stiffness O((K h)^2)) leave the points 1.6e-9 from the rest state at a
    # residual of 1e-10 (measured; 2.4e-13 at 1e-12, the energy the same to 2e-11 either way)
    s.run("relax until 1e-12\n")
    newton, area = _print(s, "total_energy, bubble[1].area")
    before = s.foam.pos.copy()
    s.run("relax 40\n")  # the dynamics, for long, from Newton's rest state
    dynamic, area_after = _print(s, "total_energy, bubble[1].area")
    assert s.foam.pos.shape == before.shape  # (the same mesh: no remesh in between)
    assert abs(dynamic - newton) / newton < bound
    assert abs(area_after - area) / area < 10 * bound  # (the gas law's area moves with it)
    # the points stay where Newton put them: measured 3e-10 and 1e-7 (two realisations, as
    # above) at the default accuracy
    assert np.max(np.abs(s.foam.pos - before)) < 10 * bound


# ----------------------------------------------------------------------- derivatives
def _rough_cap(E: float, Dm):
    """cap.froth remeshed (a wall piece on the circle with held interior points, the film's
    ends sliding on it) with its film points moved off rest."""
    foam = load(DATA / "cap.froth").foam
    topology.remesh(foam, 0.05, 0.2, math.inf)
    rng = np.random.default_rng(3)
    free = foam.constraints.vertex_con[:, 0] < 0
    wall = np.zeros(foam.n_points, bool)
    for f in np.flatnonzero(foam.constraints.film_con >= 0):
        wall[foam.seg_a[foam.film_start[f] : foam.film_start[f + 1]]] = True
    free &= ~wall
    foam.pos[free] += rng.normal(0.0, 0.01, (int(free.sum()), 2))
    foam.seg_mass = foam.seg_mass * rng.uniform(0.8, 1.2, foam.n_segments)
    return foam, Settings(E_hat=E, D_m=Dm, pressure="gas")


def _moved(m, st, e):
    x = st.pos + m.expand(st.basis, e)
    m.walls.snap(x)  # (a sliding point moved along t, then back onto its curve)
    t = minimize._State(m, x)
    minimize._multipliers(m, t)
    return t


@pytest.mark.parametrize("E, Dm", [(0.0, 0.0), (1.0, 0.0), (1.0, "auto")])
def test_with_walls_the_reduced_gradient_and_jacobian_match_central_differences(E, Dm):
    # The merit (film energy, gas, areas with the arc's segment) along the DOFs, a sliding
    # point moved along its tangent and snapped back onto the circle: its derivative is the
    # reduced gradient and the reduced gradient's is the assembled Newton matrix (the gas
    # block eliminated), curvature terms included. Central differences, h = 1e-6: truncation
    # ~h^2 |f'''| and rounding ~1e-16 |f| / h, far below 1e-6 of the largest entry.
    foam, s = _rough_cap(E, Dm)
    m = minimize._Model(foam, s, ())
    assert len(m.slide) == 2 and not m.reason
    st = minimize._State(m, foam.pos.copy())
    minimize._multipliers(m, st)

    def merit(t):
        W = m.film_energy(t.l)
        return W - np.sum(m.gas_c * np.log(t.A)) + m.p_out * np.sum(t.A)

    n, h = m.n_dof, 1e-6
    grad_fd = np.empty(n)
    jac_fd = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        tp, tm = _moved(m, st, e), _moved(m, st, -e)
        grad_fd[j] = (merit(tp) - merit(tm)) / (2 * h)
        jac_fd[:, j] = (m.reduce(tp.basis, tp.g) - m.reduce(tm.basis, tm.g)) / (2 * h)
    g = m.reduce(st.basis, st.g)
    assert np.max(np.abs(grad_fd - g)) < 1e-6 * np.max(np.abs(g))
    sysm = minimize._System(m, st)
    K = np.zeros((sysm.size, sysm.size))
    np.add.at(K, (sysm.rows, sysm.cols), sysm.vals)
    # eliminate the auxiliary unknowns (gas, and the uniform tension's): the Schur complement
    A, B, D = K[:n, :n], K[:n, n:], K[n:, n:]
    J = A - B @ np.linalg.solve(D, B.T) if D.size else A
    assert np.max(np.abs(jac_fd - J)) < 1e-6 * np.max(np.abs(J))


# ----------------------------------------------------------------------- Surface Evolver
def froth_and_se_at_rest(tmp_path, path: Path):
    """Three bubbles of ``path`` relaxed on one unrefined mesh by both codes: froth by
    Newton under the gas law (E_hat 0, curved_films off, l_min and l_max beyond the edges),
    then Surface Evolver by `hessian` with bodies 1 and 2 held at froth's rest areas and body
    3 free. Returns froth's (energy, a1, a2, a3, p1, p2, p3) and SE's (energy, a3, p1, p2);
    asserts froth's relax was Newton's, with no split or merge (the same mesh)."""
    lines, objects = run_script(
        tmp_path,
        f'load "{path}"\nset E_hat 0\nset curved_films off\nset l_min 0.05\n'
        "set l_max 10\nrelax until 1e-12\n"
        'printf "= %.17g %.17g %.17g %.17g %.17g %.17g %.17g\\n", total_energy, '
        "bubble[1].area, bubble[2].area, bubble[3].area, bubble[1].pressure, "
        "bubble[2].pressure, bubble[3].pressure\n",
        json_out=True,
    )
    relax = next(o for o in objects if o["command"] == "relax")
    assert relax["method"] == "newton" and relax["splits"] == 0 and relax["merges"] == 0
    ours = tuple(float(x) for x in lines[0].split()[1:])
    a1, a2 = ours[1], ours[2]
    cmds = tmp_path / "cmds.txt"
    cmds.write_text(
        f"hessian_normal off\nset body[1] target {a1!r}\nset body[2] target {a2!r}\n"
        "unset body[3] target\ng 10\n" + "hessian\n" * 8 + 'printf "= %.17g %.17g %.17g '
        '%.17g\\n", sum(edge, length*density), body[3].volume, body[1].pressure, '
        "body[2].pressure\nq\n"
    )
    se = subprocess.run(
        ["evolver", "-x", "-f", str(cmds), str(path)],
        capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=120,
    )  # fmt: skip
    se_line = next(ln for ln in se.stdout.splitlines() if ln.startswith("="))
    return ours, tuple(float(x) for x in se_line.split()[1:])


SE_FILES = ["newton_box.fe", "newton_obstacle.fe"]


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
@pytest.mark.parametrize("name", SE_FILES)
def test_surface_evolver_s_hessian_and_froth_s_newton_agree_on_the_same_mesh(tmp_path, name):
    # The same file in both: three bubbles in a box of straight walls, or round a circular
    # obstacle whose arcs close the bubbles through a content integral (froth: a wall piece
    # whose area is the chord's plus the circular segment). Each film is one edge and each
    # wall piece one edge, and neither side refines (froth: curved_films off, l_min and l_max
    # beyond the edges), so the mesh is the same and its minimum unique. froth relaxes it
    # under the gas law; SE holds the volumes at froth's rest areas (its ideal-gas mode stops
    # `hessian` with "Log argument is 0"), one volume free (the box holds their sum), and
    # relaxes with `hessian`; its pressures are then froth's less the free bubble's.
    (energy, a1, a2, a3, p1, p2, p3), (se_energy, se_a3, se_p1, se_p2) = froth_and_se_at_rest(
        tmp_path, DATA / name
    )
    # the brief's 1e-6 relative; measured 1e-16 (box) and 2e-13 (obstacle) for the energy,
    # 1e-12 for the pressures: the same discrete minimum
    assert se_energy == pytest.approx(energy, rel=1e-6)
    assert se_a3 == pytest.approx(a3, rel=1e-6)  # (the free bubble's area: the box's rest)
    assert se_p1 == pytest.approx(p1 - p3, rel=1e-6)
    assert se_p2 == pytest.approx(p2 - p3, rel=1e-6)


# ----------------------------------------------------------------------- exact pressure
def test_with_exact_areas_newton_holds_the_bubble_on_a_wall_at_its_area():
    # Newton called as protocols.settle calls it: Newton and mesh upkeep (the dynamics with
    # exact areas and walls: tests/test_wall_exact.py)
    from froth.kernel import protocols

    foam = load(DATA / "semicircle.froth").foam
    s = Settings(E_hat=0.0, pressure="exact", l_min=0.021, l_max=0.12)
    r = protocols.settle(foam, s, 1e-10)
    assert r["status"] == "converged"
    m = minimize._Model(foam, s, ())
    area = float(m.areas(foam.pos)[0])
    # the area held to the projection's 1e-13 relative
    assert area == pytest.approx(2.0, rel=1e-13)
    R = math.sqrt(2 * area / math.pi)
    # the semicircle at the default mesh: 1e-3 as under the gas law (measured 3.2e-4 for the
    # length; the multiplier, the pressure above the outside's, 2.8e-4 against 1/R)
    assert r["energy"] == pytest.approx(math.pi * R, rel=1e-3)
    assert r["pressures"][0] == pytest.approx(1 / R, rel=1e-3)


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
@pytest.mark.parametrize("name", SE_FILES)
def test_surface_evolver_and_froth_hold_the_same_volumes_to_the_same_rest_state(tmp_path, name):
    # Both at the file's volumes, each relaxing on its own: SE (`hessian`, one volume free,
    # as the box holds their sum) and froth's Newton with exact areas (one constraint
    # dropped for the same reason, the multipliers' mean zero); the pressures compare as
    # differences from the free bubble's
    from froth.kernel import protocols

    foam = load(DATA / name).foam
    s = Settings(E_hat=0.0, pressure="exact", curved_films=False, l_min=0.05, l_max=10.0)
    r = protocols.settle(foam, s, 1e-12)
    assert r["status"] == "converged"
    lam = r["pressures"]
    cmds = tmp_path / "cmds.txt"
    cmds.write_text(
        "hessian_normal off\nunset body[3] target\ng 10\n" + "hessian\n" * 8 + 'printf "= '
        '%.17g %.17g %.17g\\n", sum(edge, length*density), body[1].pressure, '
        "body[2].pressure\nq\n"
    )
    se = subprocess.run(
        ["evolver", "-x", "-f", str(cmds), str(DATA / name)],
        capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=120,
    )  # fmt: skip
    se_line = next(ln for ln in se.stdout.splitlines() if ln.startswith("="))
    se_energy, se_p1, se_p2 = (float(x) for x in se_line.split()[1:])
    # 1e-6 relative, the brief's bound (measured: the same minimum to rounding)
    assert se_energy == pytest.approx(r["energy"], rel=1e-6)
    assert se_p1 == pytest.approx(lam[0] - lam[2], rel=1e-6)
    assert se_p2 == pytest.approx(lam[1] - lam[2], rel=1e-6)


@pytest.mark.integration
def test_newton_brings_a_voronoi_foam_in_a_box_to_rest_with_its_t1s_at_the_walls(tmp_path):
    lines, objects = run_script(
        tmp_path,
        "voronoi 30 seed 1 area 0.09 walls\nset E_hat 0\nrelax until 1e-8\n"
        'printf "= %.17g %.17g %.17g %.17g %.17g\\n", sum(bubble, area) - width * height, '
        "constraint[1].fy, constraint[3].fy, "
        "constraint[1].fx + constraint[2].fx + constraint[3].fx + constraint[4].fx, "
        "constraint[1].fy + constraint[2].fy + constraint[3].fy + constraint[4].fy\n",
        json_out=True,
    )
    relax = next(o for o in objects if o["command"] == "relax")
    # Newton's rest state, with the mesh upkeep's T1s (some at the walls) between solves
    assert relax["method"] == "newton" and relax["settled"] and "note" not in relax
    assert relax["residual"] < 1e-8 and relax["t1"] > 0
    darea, fy_bottom, fy_top, fx_net, fy_net = (float(x) for x in lines[0].split()[1:])
    # the bubbles fill the box to rounding, and the walls balance as in the dynamic test
    # (tests/test_walls.py: the normal-only points' tangential forces, 0.5% at this l_max)
    assert abs(darea) < 1e-12
    assert fy_bottom > 1 and fy_top < -1
    assert math.hypot(fx_net, fy_net) < 1e-2 * abs(fy_bottom)


def test_a_moving_wall_has_no_rest_state_for_newton():
    # a wall that carries its points (constraint[N].vx, no slip) moves the foam for ever:
    # `unsupported`, named, so that `relax until` relaxes in time and says why
    foam = load(DATA / "channel.froth").foam
    foam.constraints.items[1].slip = False
    s = Settings(E_hat=0.0)
    assert minimize.equilibrate(foam.copy(), s, 1e-10)["status"] != "unsupported"  # (held)
    foam.constraints.items[1].vx = 0.1
    r = minimize.equilibrate(foam, s, 1e-10)
    assert r["status"] == "unsupported" and "moves" in r["reason"]
