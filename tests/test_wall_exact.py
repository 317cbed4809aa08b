"""`pressure exact` with walls (froth.kernel.wall_areas): the bubbles' areas held exactly, the
arcs of curved walls counted, the points on walls moved along them, under both integrators,
through `froth run` (docs/scenes.md, "Exact areas").

The answers: the projection holds every area to 1e-13 relative after each step (its stopping
rule), so a printed area is its target to rounding; at rest a bubble of area A on a straight
wall is a semicircle, R = sqrt(2A/pi), its multiplier (the pressure above the outside's) 1/R;
Newton with exact areas (`relax until`) and Surface Evolver with fixed volumes find the same
minimum on the same mesh.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.conftest import froth_run

DATA = Path(__file__).parent / "data" / "walls"


def run_script(tmp_path, text: str, ok: bool = True):
    script = tmp_path / "s.froth"
    script.write_text(text)
    r = froth_run("run", str(script), cwd=tmp_path, timeout=900)
    if ok:
        assert r.returncode == 0, r.stderr
    return [ln.split()[1:] for ln in r.stdout.splitlines() if ln.startswith("=")], r


AREAS = 'printf "= %.17g %.17g\\n", bubble[1].area, bubble[1].target_area\n'


@pytest.mark.integration
@pytest.mark.parametrize("integrator", ["rkc", "explicit"])
@pytest.mark.parametrize(
    "name", ["semicircle.froth", "corner.froth", "cap.froth", "box_film.froth", "disk.froth"]
)
def test_exact_areas_with_walls_hold_to_rounding(tmp_path, name, integrator):
    # a straight wall, a corner, a bubble on a circle (its wall chord's arc counted), a closed
    # box (K's uniform null space), a disk bounded by a circular wall only
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / name}"\nset pressure exact\nset integrator {integrator}\n'
        f"{AREAS}relax 1\n{AREAS}relax 1\n{AREAS}",
    )
    target = float(lines[0][1])
    for area, t in lines:
        assert float(t) == target
        # the projection's stopping rule, 1e-13 relative, and rounding (measured <= 2.6e-14)
        assert abs(float(area) - target) <= 1e-13 * target


@pytest.mark.integration
def test_with_exact_areas_a_bubble_on_a_wall_rests_as_a_semicircle_and_newton_agrees(tmp_path):
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "semicircle.froth"}"\nset pressure exact\nset E_hat 0\n'
        "set l_min 0.021\nset l_max 0.12\nrelax 1500\n"
        'printf "= %.17g %.17g %.17g\\n", total_energy, bubble[1].area, bubble[1].pressure\n'
        "relax until 1e-10\n"
        'printf "= %.17g %.17g %.17g\\n", total_energy, bubble[1].area, bubble[1].pressure\n',
    )
    (e_dyn, a_dyn, p_dyn), (e_newton, a_newton, p_newton) = (map(float, ln) for ln in lines)
    assert a_dyn == pytest.approx(2.0, rel=1e-13) and a_newton == pytest.approx(2.0, rel=1e-13)
    R = math.sqrt(2 * 2.0 / math.pi)
    # the semicircle at this mesh: 1e-3, as under the gas law (the inscribed polygon: 3e-4)
    assert e_dyn == pytest.approx(math.pi * R, rel=1e-3)
    # the multiplier is the pressure above the outside's, Laplace's 1/R (measured 2.8e-4)
    assert p_dyn == pytest.approx(1.0 / R, rel=1e-3)
    # the dynamics' rest state is Newton's: the same energy to the time stepping's error. At
    # E_hat 0 the points slide along the arc to it on the slow time of its soft tangential
    # modes (docs/physics.md, "Walls at Ê = 0"): 7e-6 above Newton's energy at t = 30, 2.3e-7
    # at 300, 1.3e-10 at 1000, 6.6e-13 at 1500, 4e-14 at 3000 (measured; the pressure 1.7e-8 at
    # 1000 and 1.2e-9 at 1500): t = 1500 leaves both checks about 1e4 of margin at half the cost
    assert e_dyn == pytest.approx(e_newton, rel=1e-8)
    assert p_dyn == pytest.approx(p_newton, rel=1e-5)


SE_FILES = ["newton_box.fe", "newton_obstacle.fe"]


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
@pytest.mark.parametrize("name", SE_FILES)
def test_surface_evolver_and_the_dynamics_with_exact_areas_rest_at_the_same_state(tmp_path, name):
    # Three bubbles between straight walls, or round a circular obstacle (its arcs closing the
    # bubbles), each film and wall piece one edge in both (froth: curved_films off, l_min and
    # l_max beyond the edges): the same mesh. froth relaxes in time under pressure exact at the
    # file's areas; SE holds the same volumes (one free: the box holds their sum) and relaxes
    # with `hessian`. (froth reads exact pressures from its films' curvatures, Laplace's law,
    # and a film of one edge has none, so the pressures are Newton's test's:
    # tests/test_newton_walls.py compares SE's with Newton's multipliers.)
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / name}"\nset pressure exact\nset E_hat 0\nset curved_films off\n'
        "set l_min 0.05\nset l_max 10\nrelax 40\n"
        'printf "= %.17g %.17g %.17g %.17g\\n", total_energy, '
        "bubble[1].area - bubble[1].target_area, bubble[2].area - bubble[2].target_area, "
        "bubble[3].area - bubble[3].target_area\n",
    )
    energy, *da = (float(x) for x in lines[0])
    assert max(abs(x) for x in da) < 1e-12  # (areas of order 1, held to 1e-13 relative)
    cmds = tmp_path / "cmds.txt"
    cmds.write_text(
        "hessian_normal off\nunset body[3] target\ng 10\n" + "hessian\n" * 8 + 'printf "= '
        '%.17g\\n", sum(edge, length*density)\nq\n'
    )
    se = subprocess.run(
        ["evolver", "-x", "-f", str(cmds), str(DATA / name)],
        capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=120,
    )  # fmt: skip
    se_line = next(ln for ln in se.stdout.splitlines() if ln.startswith("="))
    se_energy = float(se_line.split()[1])
    # 1e-6 relative, the scenes issue's bound for Surface Evolver at rest (measured: the
    # same minimum as Newton's to 5e-14 on newton_obstacle.fe)
    assert energy == pytest.approx(se_energy, rel=1e-6)


@pytest.mark.integration
@pytest.mark.parametrize(
    "moves, message",
    [
        # the box's top lowered: its bubbles' targets no longer fill it
        ("height := 0.9\n", "but the walls enclose 1.8"),
        # its right wall driven at a speed: what it encloses changes with time
        ("constraint[4].vx = 0.05\n", "constraint 4 moving at a speed"),
    ],
)
def test_exact_areas_a_closed_box_cannot_hold_are_refused_before_the_run(tmp_path, moves, message):
    _, r = run_script(
        tmp_path,
        f'load "{DATA / "box_film.froth"}"\n{moves}set pressure exact\nrelax 1\n',
        ok=False,
    )
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert "s.froth:4:1" in r.stderr and message in r.stderr
