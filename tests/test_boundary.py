"""Surface Evolver's parametric boundaries (`boundary N parameters 1`, `x1:`, `x2:`; a vertex
on one gives its parameter p1): froth.lang.datafile_boundary reads them into constraint
curves (froth.mesh.constraints' OP_CURVE rows: the signed distance to the foot point, the
unit normal, a wall chord's arc area from the parametrisation). docs/scenes.md, "Parametric
boundaries".

The files are tests/data/boundary/: obstacle.fe is tests/data/walls/newton_obstacle.fe with
its circular obstacle a boundary instead of a level-set constraint (the same circle, the same
mesh); ellipse.fe three bubbles in an elliptic container whose films meet at a free vertex.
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
from froth.lang.expr import parse as parse_expr
from froth.lang.formula import compile_curve
from froth.mesh import constraints as C
from froth.mesh.geometry import bubble_areas
from tests.conftest import froth_run
from tests.test_newton_walls import froth_and_se_at_rest

DATA = Path(__file__).parent / "data" / "boundary"
WALLS = Path(__file__).parent / "data" / "walls"
SE = Path(__file__).parent / "data" / "se"


def run_script(tmp_path, text: str, ok: bool = True):
    script = tmp_path / "s.froth"
    script.write_text(text)
    r = froth_run("run", str(script), "--json", cwd=tmp_path, timeout=900)
    if not ok:
        return r
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in (r.stdout + "\n" + r.stderr).splitlines() if ln.startswith("=")]
    objects = [json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith("{")]
    return [[float(x) for x in ln.split()[1:]] for ln in lines], objects


def _curve(x1: str, x2: str, env: dict, span=(0.0, 2 * math.pi)):
    names: list[str] = []
    code, val = compile_curve(parse_expr(x1), parse_expr(x2), names, env, span)
    cons = C.Constraints([C.Constraint(1, "", code, val)], names,
                         np.array([env[n] for n in names], float), np.zeros((0, 2), np.int64),
                         np.zeros(0, np.int64))  # fmt: skip
    prog, pval = cons.program()
    return prog, pval, cons.par


# ----------------------------------------------------------------------- the curve itself
def test_a_boundary_s_value_is_the_signed_distance_and_its_gradient_the_unit_normal():
    a, b = 1.5, 1.0
    code, val, par = _curve("a*cos(p1)", "b*sin(p1)", {"a": a, "b": b})
    ps = np.linspace(0.0, 2 * math.pi, 400_001)
    for x, y in [(2.0, 0.5), (0.3, 0.2), (-1.2, -0.9), (0.1, -1.4)]:
        f, gx, gy = C.con_eval(code, val, par, 0, x, y)
        d = np.hypot(a * np.cos(ps) - x, b * np.sin(ps) - y)
        k = int(np.argmin(d))
        # the distance to the densest sampling (spacing 1.6e-5: its error 1e-10 at most);
        # outside positive (the ellipse runs counter-clockwise)
        inside = (x / a) ** 2 + (y / b) ** 2 < 1
        assert f == pytest.approx(-d[k] if inside else d[k], abs=1e-9)
        # the gradient is the unit normal at the foot point, along (point - foot) / f
        fx, fy = a * math.cos(ps[k]), b * math.sin(ps[k])
        assert math.hypot(gx, gy) == pytest.approx(1.0, abs=1e-15)
        assert (gx, gy) == pytest.approx(((x - fx) / f, (y - fy) / f), abs=1e-4)
        # one Newton step along it (snap) lands on the curve to rounding
        sx, sy = C.snap_point(code, val, par, 0, -1, x, y)
        assert (sx / a) ** 2 + (sy / b) ** 2 == pytest.approx(1.0, abs=1e-15)


def test_a_point_far_along_an_open_boundary_beyond_its_samples_finds_its_foot():
    # a parabola sampled over p1 in [-1, 1] (its vertices' range, and half again each side:
    # [-2, 2]); a point near p1 = 30, far beyond the samples, is found by Newton's doubling
    # steps from the end sample
    code, val, par = _curve("p1", "p1^2/10", {}, span=(-2.0, 2.0))
    f, gx, gy = C.con_eval(code, val, par, 0, 30.0, 90.0 + 0.01)
    x, y = C.snap_point(code, val, par, 0, -1, 30.0, 90.0 + 0.01)
    assert y == pytest.approx(x * x / 10, abs=1e-12)
    # the distance, against a dense sampling near p1 = 30 and a denser one about its best
    # (spacing 1e-12: the sampling's error is second order in that over d, 1e-21); both
    # round p1^2 / 10 = 90 to 1.4e-14, so 5e-14 (measured 1.2e-15)
    ps = np.linspace(29.9, 30.1, 2_000_001)
    best = ps[np.argmin(np.hypot(ps - 30.0, ps * ps / 10 - 90.01))]
    ps = np.linspace(best - 1e-6, best + 1e-6, 2_000_001)
    d = np.hypot(ps - 30.0, ps * ps / 10 - 90.01).min()
    assert -f == pytest.approx(d, abs=5e-14)  # (above the parabola: on its left, negative)


@pytest.mark.parametrize(
    "p0, dp",
    [(0.1, 0.4), (0.0, 2 * math.pi / 3), (2.0, 2.0), (6.0, 0.5), (1.0, -0.5), (5.9, 0.9)],
)
def test_a_wall_chord_s_arc_area_on_an_ellipse_is_its_exact_segment(p0, dp):
    # the segment between the chord and the ellipse's arc from p0 to p0 + dp is
    # a b (|dp| - sin |dp|) / 2 (an affine image of a circle's); on the chord's right (the
    # ellipse runs counter-clockwise) for dp > 0, so negative (arc_area's sign); also across
    # p = 2 pi (5.9 + 0.9): the foot point of the chord's end is found from its start's
    a, b = 1.5, 1.0
    code, val, par = _curve("a*cos(p1)", "b*sin(p1)", {"a": a, "b": b})
    ax, ay = a * math.cos(p0), b * math.sin(p0)
    bx, by = a * math.cos(p0 + dp), b * math.sin(p0 + dp)
    area = C.arc_area(code, val, par, ax, ay, bx - ax, by - ay, 0)
    exact = -math.copysign(a * b * (abs(dp) - math.sin(abs(dp))) / 2, dp)
    # 16-point Gauss-Legendre on an arc of up to 2 rad: measured 2.9e-15 relative at most (the
    # 0.4 rad arc's small segment: rounding of the integrand, of the chord's size)
    assert area == pytest.approx(exact, rel=1e-13)


# ----------------------------------------------------------------------- loading
def test_a_boundary_loads_as_its_level_set_twin():
    # the same circle as a boundary and as `(x - ox)^2 + (y - oy)^2 = radius^2`: the vertices
    # at p1 = 0, 2 pi / 3, 4 pi / 3 are the twin's points, and the areas (chords and arcs) agree
    boundary = load(DATA / "obstacle.fe").foam
    twin = load(WALLS / "newton_obstacle.fe").foam
    # (the twin's file gives its points to 16 digits; X(p1) rounds once)
    assert np.max(np.abs(boundary.pos - twin.pos)) < 1e-15
    # the circular segments by Gauss-Legendre and by the circle's formula: 1e-15 of an area 2
    assert np.max(np.abs(bubble_areas(boundary) - bubble_areas(twin))) < 1e-14
    assert boundary.constraints.items[4].is_curve()
    assert not twin.constraints.items[4].is_curve()


@pytest.mark.integration
def test_the_boundary_and_its_twin_run_alike_under_default_settings(tmp_path):
    # froth's dynamics with the defaults (curved films, remeshing along the films and walls)
    # then Newton, on the circle as a boundary and as a formula
    out = {}
    for name, path in (("boundary", DATA / "obstacle.fe"), ("twin", WALLS / "newton_obstacle.fe")):
        lines, objects = run_script(
            tmp_path,
            f'load "{path}"\nrelax 2\n'
            'printf "= %.17g %.17g %.17g\\n", total_energy, bubble[1].area, bubble[2].area\n'
            "relax until 1e-10\n"
            'printf "= %.17g %.17g %.17g\\n", total_energy, bubble[1].area, bubble[2].area\n'
            'printf "= %.17g %.17g\\n", constraint[5].fx, constraint[5].fy\n',
        )
        relax = [o for o in objects if o["command"] == "relax"]
        assert relax[-1]["method"] == "newton" and relax[-1]["settled"]
        out[name] = lines
    # the two curves differ by rounding only (the foot point's p to 1e-16): after the
    # dynamics' 2 units of time and Newton's rest state the same numbers to 1e-9 relative
    for b_line, t_line in zip(out["boundary"], out["twin"], strict=True):
        assert b_line == pytest.approx(t_line, rel=1e-9, abs=1e-12)


def test_a_parameter_the_boundary_reads_moves_it():
    from froth.interp.session import Session

    for path in (DATA / "obstacle.fe", WALLS / "newton_obstacle.fe"):
        s = Session()
        s.run(f'load "{path}"\nradius := 0.5\nox := 1.55\n')
        foam = s.foam
        # the film ends on the obstacle moved onto the new circle (Newton to rounding)
        for p in (4, 5, 6):
            r = math.hypot(foam.pos[p, 0] - 1.55, foam.pos[p, 1] - 1.0)
            assert r == pytest.approx(0.5, abs=1e-14)
        if path.parent == DATA:
            moved = foam.pos.copy()
        else:
            # ...to the twin's points: both project along the radius
            assert np.max(np.abs(foam.pos - moved)) < 1e-14


# ----------------------------------------------------------------------- Surface Evolver
SE_FILES = ["obstacle.fe", "ellipse.fe"]


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
@pytest.mark.parametrize("name", SE_FILES)
def test_surface_evolver_and_froth_rest_at_the_same_state_on_a_boundary(tmp_path, name):
    # tests/test_newton_walls.py's comparison with the obstacle a boundary, and in an
    # elliptic container: each film one edge and the bubbles closed along the boundary by its
    # content (froth: wall pieces, their arcs' areas from the parametrisation), neither side
    # refining (curved_films off, l_min and l_max beyond the edges), so the mesh is the same.
    # froth relaxes under the gas law (Newton); SE holds the volumes at froth's rest areas,
    # one free, and relaxes with `hessian`; its pressures are then froth's less the free
    # bubble's.
    (energy, a1, a2, a3, p1, p2, p3), (se_energy, se_a3, se_p1, se_p2) = froth_and_se_at_rest(
        tmp_path, DATA / name
    )
    # the 1e-6 relative; measured: the energies to rounding (obstacle 4e-16, ellipse
    # 0), the pressures to 1e-13 (obstacle) and 2e-12 (ellipse): the same discrete minimum
    assert se_energy == pytest.approx(energy, rel=1e-6)
    assert se_a3 == pytest.approx(a3, rel=1e-6)  # (the free bubble's area: the rest)
    assert se_p1 == pytest.approx(p1 - p3, rel=1e-6)
    assert se_p2 == pytest.approx(p2 - p3, rel=1e-6)


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
@pytest.mark.parametrize("name", SE_FILES)
def test_surface_evolver_s_areas_are_froth_s_on_the_file_s_mesh(name):
    # the loaded mesh before any step: SE's volumes (chords, and content along the boundary,
    # volconst) are froth's areas (chords and the arcs from the parametrisation)
    cmds = DATA.parent / "boundary" / "volumes_cmds.txt"
    se = subprocess.run(
        ["evolver", "-x", "-f", str(cmds), str(DATA / name)],
        capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=120,
    )  # fmt: skip
    se_line = next(ln for ln in se.stdout.splitlines() if ln.startswith("="))
    volumes = [float(x) for x in se_line.split()[1:]]
    # the arcs by 16-point Gauss-Legendre against SE's content potential: measured 1e-16
    assert bubble_areas(load(DATA / name).foam) == pytest.approx(volumes, rel=1e-13)


# ----------------------------------------------------------------------- what is refused
HEAD = "STRING\nSPACE_DIMENSION 2\nparameter r = 1\n"
BODY = "vertices\n1 0 boundary 1\n2 1 boundary 1\n3 0 0\nedges\n1 1 3\n2 3 2\n"


@pytest.mark.parametrize(
    "header, body, where, message",
    [
        (  # a name that is neither p1 nor a parameter: at the name
            "boundary 1 parameters 1\nx1: r*cos(p1)\nx2: rr*sin(p1)\n",
            BODY,
            "6:5",
            "boundary 1: its x2: unknown name 'rr'",
        ),
        (  # a vertex on a boundary of one parameter given x and y: at the second
            "boundary 1 parameters 1\nx1: r*cos(p1)\nx2: r*sin(p1)\n",
            BODY.replace("2 1 boundary 1", "2 0.5 0.8 boundary 1"),
            "9:7",
            "vertex 2 is on boundary 1, which has one parameter: give its parameter p1 alone",
        ),
        (  # ... or none
            "boundary 1 parameters 1\nx1: r*cos(p1)\nx2: r*sin(p1)\n",
            BODY.replace("2 1 boundary 1", "2 boundary 1"),
            "9:3",
            "vertex 2 is on a boundary: give its parameter p1 first",
        ),
        (  # a surface
            "boundary 1 parameters 2\nx1: r*cos(p1)\nx2: r*sin(p1)\n",
            BODY,
            "4:23",
            "boundary 1 has 2 parameters: a boundary of two is a surface, in 3D",
        ),
        (  # a curve in space
            "boundary 1 parameters 1\nx1: r*cos(p1)\nx2: r*sin(p1)\nx3: p1\n",
            BODY,
            "7:1",
            "boundary 1 has a third coordinate (x3:): a curve in 3D space",
        ),
        (  # an undefined boundary named by a vertex
            "boundary 1 parameters 1\nx1: r*cos(p1)\nx2: r*sin(p1)\n",
            BODY.replace("2 1 boundary 1", "2 1 boundary 3"),
            "9:14",
            "vertex 2: there is no boundary 3",
        ),
        (  # a coordinate missing
            "boundary 1 parameters 1\nx1: r*cos(p1)\n",
            BODY,
            "4:1",
            "boundary 1 needs its coordinates `x1: EXPR` and `x2: EXPR` in p1 (its x2 is missing)",
        ),
        (  # not an expression
            "boundary 1 parameters 1\nx1: r*cos(p1\nx2: r*sin(p1)\n",
            BODY,
            "5:",
            "boundary 1: its x1: not an arithmetic expression",
        ),
        (  # an energy with a name that is no parameter
            "boundary 1 parameters 1\nx1: r*cos(p1)\nx2: r*sin(p1)\nenergy:\ne1: x + q\n",
            BODY,
            "8:9",
            "boundary 1's energy e1: unknown name 'q'",
        ),
    ],
)
def test_bad_boundaries_are_refused_with_their_place(header, body, where, message):
    with pytest.raises(FrothError) as err:
        loads(HEAD + header + body, "b.fe")
    text = str(err.value)
    assert text.startswith(f"b.fe:{where}") and message in text, text
    assert "^" in text  # (the line and a caret under the column)


def test_knotty_is_refused_for_its_third_dimension_not_its_boundary():
    # Surface Evolver's knotty.fe: a trefoil on a torus, `boundary 1 parameter 1` with x1, x2
    # and x3; the boundary is read, and the file refused for the curve's third coordinate
    with pytest.raises(FrothError) as err:
        load(SE / "knotty.fe")
    assert str(err.value).startswith(f"{SE / 'knotty.fe'}:15:1: boundary 1 has a third")
    assert "3D space" in str(err.value)


def test_a_boundary_numbered_as_a_constraint_takes_the_next_free_number():
    text = (
        HEAD + "constraint 1\nformula: y = -2\n"
        "boundary 1 parameters 1\nx1: r*cos(p1)\nx2: r*sin(p1)\n" + BODY
    )
    result = loads(text, "b.fe")
    ids = [c.id for c in result.foam.constraints.items]
    assert ids == [1, 2] and result.foam.constraints.items[1].is_curve()
    assert any("boundary 1 is constraint 2 in froth" in s for s in result.ignored)
    # the vertices on it at (cos p1, sin p1)
    assert result.foam.pos[1] == pytest.approx([math.cos(1.0), math.sin(1.0)], abs=1e-16)


# ----------------------------------------------------------------------- dumps
@pytest.mark.parametrize("fmt", ["fe", "froth"])
def test_a_foam_on_a_boundary_dumps_and_loads_back(tmp_path, fmt):
    from froth.interp.session import Session

    s = Session()
    # the dynamics remesh the walls: wall pieces with interior points on the boundary
    s.run(f'load "{DATA / "obstacle.fe"}"\nrelax 0.5\ndump "{tmp_path / ("d." + fmt)}"\n')
    before = s.foam
    on = before.constraints.items[4]
    text = (tmp_path / f"d.{fmt}").read_text()
    assert "boundary 5 parameters 1" in text and " boundary 5" in text.lower().split("\nedges\n")[1]
    after = load(tmp_path / f"d.{fmt}").foam
    assert after.constraints.items[4].is_curve() and after.constraints.items[4].id == on.id
    # each point on the circle written as its p1 and placed at X(p1): the same point to
    # rounding (1e-16 of the obstacle's size, two evaluations of cos and sin)
    assert after.pos.shape == before.pos.shape
    assert np.max(np.abs(after.pos - before.pos)) < 1e-14
    assert bubble_areas(after) == pytest.approx(bubble_areas(before), rel=1e-13)


def test_a_checkpoint_keeps_a_boundary():
    # (froth.interp.checkpoint stores a constraint's program: a boundary's row without its
    # sampling table, which the kernels' arrays are made with again)
    import json as _json

    from froth.interp.checkpoint import decode_foam, encode_foam

    foam = load(DATA / "obstacle.fe").foam
    back = decode_foam(_json.loads(_json.dumps(encode_foam(foam))))
    assert back.constraints == foam.constraints and back.constraints.items[4].is_curve()
    code, val = back.constraints.program()
    ref_code, ref_val = foam.constraints.program()
    assert np.array_equal(code, ref_code) and np.array_equal(val, ref_val)


# ----------------------------------------------------------------------- the exact arcs
@pytest.mark.integration
def test_bubbles_fill_an_elliptic_boundary_exactly_through_the_dynamics_and_remeshing(tmp_path):
    # three bubbles tile the ellipse: with the boundary's exact arcs their areas add up to
    # pi a b whatever the mesh (the remesh splits the wall pieces, the films curve), with the
    # formula's osculating circles to the arcs' error
    out = {}
    for name in ("ellipse.fe", "ellipse_formula.fe"):
        lines, _ = run_script(
            tmp_path,
            f'load "{DATA / name}"\nrelax 3\n'
            'printf "= %.17g %.17g\\n", sum(bubble, area), total_energy\n'
            "set E_hat 0\nrelax until 1e-10\n"
            'printf "= %.17g %.17g\\n", sum(bubble, area), total_energy\n'
            "set l_max 0.05\nset l_min 0.00875\nrelax until 1e-10\n"
            'printf "= %.17g %.17g\\n", sum(bubble, area), total_energy\n',
        )
        out[name] = lines
    exact = math.pi * 1.5 * 1.0
    # the boundary: pi a b to rounding at every stage (measured 0 and 2.2e-16); 1e-13
    for total, _ in out["ellipse.fe"]:
        assert total == pytest.approx(exact, rel=1e-13)
    # the formula: off by its osculating circles' error, 2.8e-6 and 2.3e-6 at the default
    # mesh (which the assertion above would catch), 2.1e-10 at l_max 0.05: fifth order in the
    # chord, the default l_max (0.4 sqrt(A_av) = 0.5) ten times 0.05, so at least 1,000 times
    # less (measured 10,700)
    err = [abs(total / exact - 1) for total, _ in out["ellipse_formula.fe"]]
    assert err[1] > 1e-7 and err[2] < err[1] / 1000
    # the energies at rest converge to each other with it: 1.4e-6 relative apart at the
    # default mesh, 8e-10 at l_max 0.05 (1,800 times less; at least 100)
    gap = [
        abs(b[1] - f[1]) for b, f in zip(out["ellipse.fe"], out["ellipse_formula.fe"], strict=True)
    ]
    assert gap[2] < gap[1] / 100
