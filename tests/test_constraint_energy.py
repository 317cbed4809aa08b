"""Surface Evolver's constraint `energy:` integrals in the string model (`e1: EXPR`), through
`froth run`: E1 summed over the foam's vertices on the curve (film ends and corners, fixed
ones too) counts in `total_energy`, and its force -grad E1, less the normal part the wall
takes, moves the film ends sliding on the curve in both integrators and in Newton
(docs/physics.md, "Constraint energy").

The analytic answer: a film of tension gamma from a fixed point at (0, H) to an end on the
wall y = 0 whose constraint has e1 = -push x is pulled along x by push, so at rest it leans
from the wall's normal by theta with gamma sin(theta) = push: the end at
x = H push / sqrt(gamma^2 - push^2), the energy gamma L - push x = H sqrt(gamma^2 - push^2).
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import pytest

from froth.errors import FrothError
from froth.interp.checkpoint import decode_foam, encode_foam
from froth.lang.datafile import load, loads
from froth.mesh.geometry import energy
from froth.mesh.writers import dumps_fe, dumps_froth
from tests.test_newton_walls import run_script
from tests.test_wall_energy import cap

DATA = Path(__file__).parent / "data" / "walls"
PUSH, HEIGHT = 0.3, 1.0  # tilt_energy.fe's
STIFF, X0 = 1.0, 0.5  # spring_energy.fe's
TAU = 0.4  # wetting_drop.fe's
SAME_MESH = "set E_hat 0\nset curved_films off\nset l_min 0.05\nset l_max 10\n"
END = 'printf "= %.17g %.17g %.17g\\n", total_energy, vertex[1].x, vertex[1].y\n'
needs_se = pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver absent")


def tilt() -> tuple[float, float]:
    """The tilted film's rest (energy, end x) at gamma = 1."""
    return HEIGHT * math.sqrt(1 - PUSH**2), HEIGHT * PUSH / math.sqrt(1 - PUSH**2)


def spring() -> tuple[float, float]:
    """spring_energy.fe's rest (energy, end x) at gamma = 1: x / L = STIFF (X0 - x), bisected."""
    lo, hi = 0.0, X0
    for _ in range(200):
        x = 0.5 * (lo + hi)
        lo, hi = (x, hi) if x / math.hypot(x, HEIGHT) < STIFF * (X0 - x) else (lo, x)
    return math.hypot(x, HEIGHT) + STIFF * (x - X0) ** 2 / 2, x


def evolver(tmp_path, path: Path, values: str, iterations: int = 300) -> list[float]:
    """Surface Evolver on ``path``: conjugate gradients (`U`) and `g` (its `hessian`
    crashes, a segmentation fault, on a constraint energy in the string model: SE 2.70a),
    then the numbers ``values`` (a comma-separated list) prints."""
    cmds = tmp_path / "cmds.txt"
    fmt = " ".join(["%.17g"] * len(values.split(",")))
    cmds.write_text(f'U\ng {iterations}\nprintf "= {fmt}\\n", {values}\nq\n')
    se = subprocess.run(
        ["evolver", "-x", "-f", str(cmds), str(path)],
        capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=120,
    )  # fmt: skip
    line = next(ln for ln in se.stdout.splitlines() if ln.startswith("="))
    return [float(x) for x in line.split()[1:]]


@pytest.mark.integration
def test_newton_leans_a_pulled_film_until_its_tension_balances_the_pull(tmp_path):
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "tilt_energy.fe"}"\n{SAME_MESH}{END}relax until 1e-12\n{END}'
        'printf "= %.17g %.17g\\n", constraint[1].fx, constraint[1].fy\n',
    )
    (e0, x0, _), (e, x, y), (fx, fy) = ([float(v) for v in ln.split()[1:]] for ln in lines)
    # at load: the two edges' lengths and e1 = -push x at the end on the wall (the fixed
    # point is on no constraint): the sum as Surface Evolver reads it
    assert e0 == pytest.approx(2 * math.hypot(0.1, 0.5) - PUSH * 0.2, rel=1e-15)
    e_rest, x_rest = tilt()
    # Newton to a residual of 1e-12: measured 1e-16 from both (rounding)
    assert e == pytest.approx(e_rest, rel=1e-12) and x == pytest.approx(x_rest, rel=1e-10)
    assert y == 0.0  # on its wall exactly (a straight line: the snap is exact)
    # the wall bears the film's whole pull at the end: along it through the energy (the
    # wall pushes the end with +push, the end pushes it back), across it the normal part
    # (measured: -0.29999999999999999 and 0.95393920141694577)
    assert fx == pytest.approx(-PUSH, rel=1e-12)
    assert fy == pytest.approx(math.sqrt(1 - PUSH**2), rel=1e-12)


@pytest.mark.integration
@pytest.mark.parametrize("integrator", ["rkc", "explicit"])
def test_the_dynamics_lean_a_pulled_film_as_newton_does(tmp_path, integrator):
    # E_hat 0 (gamma = 1, the analytic answer) and the default E_hat 1, where the film's
    # tension at rest is its own (its surfactant spread over a longer film): the balance
    # gamma sin(theta) = push read with it
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "tilt_energy.fe"}"\nset integrator {integrator}\nset E_hat 0\n'
        f"relax 20\n{END}"
        f'load "{DATA / "tilt_energy.fe"}"\nset E_hat 1\nrelax 40\n'
        'printf "= %.17g %.17g %.17g\\n", vertex[1].x, film[1].tension, film[1].length\n',
    )
    _, x, y = (float(v) for v in lines[0].split()[1:])
    assert x == pytest.approx(tilt()[1], rel=1e-6) and y == 0.0  # measured: 1e-15 (rkc)
    x, gamma, length = (float(v) for v in lines[1].split()[1:])
    # the film is straight at rest: sin(theta) = x / L
    assert gamma * x / length == pytest.approx(PUSH, rel=1e-6)


@pytest.mark.integration
@needs_se
@pytest.mark.parametrize("name, rest", [("tilt_energy.fe", tilt), ("spring_energy.fe", spring)])
def test_surface_evolver_and_froth_rest_a_film_end_under_an_energy_alike(tmp_path, name, rest):
    # the same file in both, the same mesh (froth: no split, no merge): a constant pull, and
    # a spring (e1 quadratic in x: Newton's curvature term t^T H t is its stiffness)
    lines, objects = run_script(
        tmp_path, f'load "{DATA / name}"\n{SAME_MESH}relax until 1e-12\n{END}', json_out=True
    )
    relax = next(o for o in objects if o["command"] == "relax")
    assert relax["method"] == "newton" and relax["splits"] == 0 and relax["merges"] == 0
    e, x, _ = (float(v) for v in lines[0].split()[1:])
    se_e, se_x, _ = evolver(tmp_path, DATA / name, "total_energy, vertex[1].x, vertex[1].y")
    e_rest, x_rest = rest()
    # SE after 300 conjugate-gradient steps: the end within 3e-10 (tilt) and 4e-9 (spring)
    # of the analytic rest, the energies within 1e-15; froth within 1e-15 of both
    assert e == pytest.approx(se_e, rel=1e-6) and x == pytest.approx(se_x, rel=1e-6)
    assert e == pytest.approx(e_rest, rel=1e-12) and x == pytest.approx(x_rest, rel=1e-9)


@pytest.mark.integration
def test_an_energy_on_a_boundary_rests_the_film_as_on_the_constraint(tmp_path):
    # tilt_boundary.fe: the wall y = 0 as a parametric boundary (x1: p1, x2: 0) carrying the
    # energy (Surface Evolver 2.70a crashes on loading it: no peer here)
    lines, _ = run_script(
        tmp_path, f'load "{DATA / "tilt_boundary.fe"}"\n{SAME_MESH}relax until 1e-12\n{END}'
    )
    e, x, y = (float(v) for v in lines[0].split()[1:])
    e_rest, x_rest = tilt()
    # the boundary's foot point is Newton's on its sampled curve (rounding, 1e-15 measured)
    assert e == pytest.approx(e_rest, rel=1e-12) and x == pytest.approx(x_rest, rel=1e-9)
    assert abs(y) < 1e-12


@pytest.mark.integration
@needs_se
def test_a_content_and_an_energy_on_one_wall_bound_a_drop_that_wets_it(tmp_path):
    # wetting_drop.fe: the drop's facet has no edge along y = 0 (the content integral closes
    # it) and e1 = -tau |x| at its two ends is a wall piece of tension -tau under it. On the
    # file's own mesh (3 edges, the area held at 2) froth's Newton and Surface Evolver agree
    lines, _ = run_script(
        tmp_path,
        f'load "{DATA / "wetting_drop.fe"}"\n{SAME_MESH}set pressure exact\n'
        "relax until 1e-12\n"
        'printf "= %.17g %.17g %.17g\\n", total_energy, vertex[1].x, vertex[2].x\n',
    )
    # then the paper's mesh, under the gas law: the cap of cos(theta) = tau / gamma
    more, _ = run_script(
        tmp_path,
        f'load "{DATA / "wetting_drop.fe"}"\nset E_hat 0\nset l_max 0.12\nset l_min 0.021\n'
        "relax until 1e-10\n"
        'printf "= %.17g %.17g %.17g\\n", total_energy, bubble[1].area, '
        "bubble[1].pressure - C_w / bubble[1].target_area\n",
    )
    e, xa, xb = (float(v) for v in lines[0].split()[1:])
    se_e, se_xa, se_xb = evolver(
        tmp_path, DATA / "wetting_drop.fe", "total_energy, vertex[1].x, vertex[2].x", 500
    )
    assert e == pytest.approx(se_e, rel=1e-6)
    assert xa == pytest.approx(se_xa, rel=1e-6) and xb == pytest.approx(se_xb, rel=1e-6)
    e, area, dp = (float(v) for v in more[0].split()[1:])
    e_cap, p_cap, _ = cap(area, 1.0, -TAU)
    # the inscribed polygon of l_max 0.12 (about 30 segments, as the wetted cap's): within
    # 1e-3 (tests/test_wall_energy.py measured 3.3e-4 there)
    assert e == pytest.approx(e_cap, rel=1e-3) and dp == pytest.approx(p_cap, rel=1e-3)


def test_the_sum_runs_over_every_vertex_on_the_curve_fixed_corners_too():
    # box_energy.fe: e1 = 2 + x on the bottom wall, its two corners (one fixed) and the
    # film's end on it; Surface Evolver 2.70a's total_energy at load: 9.8770329614269006
    # (the film 1.0770329614269007 + (2 + 0) + (2 + 2) + (2 + 0.8))
    foam = load(DATA / "box_energy.fe").foam
    assert energy(foam) == pytest.approx(9.8770329614269006, rel=1e-15)


def test_a_checkpoint_keeps_the_energy():
    foam = load(DATA / "spring_energy.fe").foam
    back = decode_foam(json.loads(json.dumps(encode_foam(foam))))  # (as a checkpoint is)
    assert back.constraints == foam.constraints
    assert energy(back) == energy(foam)  # the programs too: the same bits


def test_a_dump_keeps_the_energy():
    foam = load(DATA / "spring_energy.fe").foam
    for text, name in ((dumps_fe(foam), "d.fe"), (dumps_froth(foam), "d.froth")):
        again = loads(text, name).foam
        assert again.constraints == foam.constraints
        assert energy(again) == energy(foam)


HEAD = "STRING\nSPACE_DIMENSION 2\nparameter q = 1\nconstraint 1\nformula: y = 0\n"
BODY = "vertices\n1 0 0 constraint 1\n2 0 1 fixed\nedges\n1 1 2\n"


@pytest.mark.parametrize(
    "energy_text, where, message",
    [
        ("energy:\ne1: q*x + w\n", "7:11", "constraint 1's energy e1: unknown name 'w'"),
        ("energy:\ne1: (x\n", "7:5", "constraint 1's energy e1: not an arithmetic expression"),
        # Surface Evolver then integrates e1 dx + e2 dy along the curve's edges instead
        # (measured: a fixed edge of length 2 under e1: 1, e2: 0 adds 2, after refine too)
        ("energy:\ne1: x\ne2: 0\n", "8:1", "constraint 1's energy has a component e2"),
        ("energy:\n", "6:1", "constraint 1's energy integral needs its integrand"),
        ("energy: x\n", "6:9", "constraint 1's energy integral: expected `e1: EXPR`"),
        ("energy:\ne1: x\nenergy:\ne1: y\n", "8:1", "constraint 1 has two energy integrals"),
    ],
)
def test_bad_energies_are_refused_with_their_place(energy_text, where, message):
    with pytest.raises(FrothError) as err:
        loads(HEAD + energy_text + BODY, "e.fe")
    text = str(err.value)
    assert text.startswith(f"e.fe:{where}") and message in text, text
    assert "^" in text


def test_a_vertex_inside_a_wall_piece_on_a_curve_with_an_energy_is_refused_by_name():
    # inner_energy.fe: SE sums e1 over the piece's middle vertex too (e1: 1 on three vertices
    # gives 3, 5 after refine), froth over film ends and corners alone
    with pytest.raises(FrothError) as err:
        load(DATA / "inner_energy.fe")
    text = str(err.value)
    assert text.startswith(f"{DATA / 'inner_energy.fe'}:15:1") or ":15:1:" in text, text
    assert "vertex 3 lies inside a wall piece on constraint 1, which has an energy" in text


@pytest.mark.integration
@pytest.mark.parametrize("integrator", ["rkc", "explicit"])
@pytest.mark.parametrize("pressure", ["gas", "exact"])
def test_an_energy_at_a_drop_s_ends_moves_it_as_a_wall_piece_s_tension_does(
    tmp_path, integrator, pressure
):
    # e1 = -tau |x| with tau := -0.5 (a parameter moved from the script reaches the energy)
    # at the ends of wetting_drop.fe's drop is 0.5 times its wetted length: the wall piece of
    # tension 0.5 under wetted_cap.froth's same drop on the same mesh. So at the default
    # physics (E_hat 1), from the same start, the dynamics move both alike
    script = ""
    for path, extra in (
        (DATA / "wetting_drop.fe", "tau := -0.5\n"),
        (DATA / "wetted_cap.froth", ""),
    ):
        script += (
            f'load "{path}"\n{extra}set pressure {pressure}\nset integrator {integrator}\n'
            "set l_max 0.12\nset l_min 0.021\nrelax 20\n"
            'printf "= %.17g %.17g %.17g\\n", total_energy, bubble[1].area, vertex[2].x\n'
        )
    lines, _ = run_script(tmp_path, script)
    ours, theirs = ([float(v) for v in ln.split()[1:]] for ln in lines)
    # measured: explicit gas the same bits, explicit exact 1.5e-14, rkc exact 1.7e-13 and
    # rkc gas 8.4e-8 in the energy (its step controller reads a wall piece's tension in its
    # stiffness estimate, and the energy's not: other steps, each within accuracy 1e-3)
    assert ours == pytest.approx(theirs, rel=1e-6)
