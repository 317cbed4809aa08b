"""A corner (a vertex on two constraints) that ends two films, as a Surface Evolver vertex on
two constraints may (docs/scenes.md, "Two films at a corner").

corner_two_films.froth: four bubbles in a 2 x 1 box; the bottom-left corner carries a wall
piece on each wall and two films, bubble 3 the wedge between them. A point on two curves is
held, so both films stay pinned there at any angle, as in Surface Evolver.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from froth.lang.datafile import load
from froth.mesh.geometry import bubble_areas
from froth.mesh.validate import validate
from tests.conftest import froth_run

DATA = Path(__file__).parent / "data" / "walls"
TWO = DATA / "corner_two_films.froth"


def _run(tmp_path, text: str) -> tuple[list[list[str]], list[dict]]:
    script = tmp_path / "s.froth"
    script.write_text(text)
    r = froth_run("run", str(script), "--json", cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    printed = [ln.split()[1:] for ln in r.stderr.splitlines() if ln.startswith("=")]
    records = [json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith("{")]
    return printed, records


def _corner(foam, x: float, y: float) -> int:
    """The corner (a point on two constraints) at (x, y)."""
    c = foam.constraints
    return int(np.flatnonzero((c.vertex_con >= 0).all(axis=1)
                              & (foam.pos == (x, y)).all(axis=1))[0])  # fmt: skip


def _films_at(foam, p: int) -> int:
    """How many films (positive tension) end at point p."""
    c = foam.constraints
    first, last = foam.seg_a[foam.film_start[:-1]], foam.seg_b[foam.film_start[1:] - 1]
    films = c.film_con < 0
    return int(np.sum(films & (first == p)) + np.sum(films & (last == p)))


def test_a_corner_with_two_films_loads_with_both_ending_there():
    foam = load(TWO).foam
    validate(foam)
    corner = int(np.flatnonzero((foam.constraints.vertex_con >= 0).all(axis=1))[0])
    assert np.all(foam.pos[corner] == 0.0)  # (the file's vertex 1)
    assert _films_at(foam, corner) == 2
    # the file's polygons (0.3, 1.25, 0.35, 0.1), by the shoelace to rounding: the wall
    # pieces are straight, so their arcs add nothing
    assert bubble_areas(foam) == pytest.approx([0.3, 1.25, 0.35, 0.1], rel=1e-14)


@pytest.mark.integration
def test_the_films_at_a_corner_stay_pinned_there_through_a_relax(tmp_path):
    # the default settings: the corner is held, so both films still end at (0, 0) at rest,
    # the areas held (gas law) and no T1 (both films far above l_min = 0.0495)
    _, records = _run(tmp_path, f'load "{TWO}"\nrelax until 1e-8\ninfo\nt1\ndump "end.froth"\n')
    relax = next(o for o in records if o["command"] == "relax")
    assert relax["settled"] and relax["t1"] == 0
    foam = load(tmp_path / "end.froth").foam
    validate(foam)
    corner = _corner(foam, 0.0, 0.0)
    assert _films_at(foam, corner) == 2


@pytest.mark.integration
def test_a_short_film_at_a_two_film_corner_leaves_it_onto_the_wall_beside_it(tmp_path):
    # the film from the corner to vertex 5 made 0.046 long (vertex 5 at (0.035, 0.03), below
    # l_min = 0.0495): its end leaves the corner onto the bottom wall, the only wall whose
    # piece is next to it around the corner (the corner's other film is on its other side),
    # and bubble 3, the wedge, fills the corner: the log's lost (1, 0), gained (3, 0). The
    # corner keeps its other film.
    text = TWO.read_text()
    assert "\n5 0.6 0.5\n" in text
    short = tmp_path / "short.froth"
    short.write_text(text.replace("\n5 0.6 0.5\n", "\n5 0.035 0.03\n"))
    _, records = _run(tmp_path, f'load "{short}"\nrelax until 1e-8\nt1\ndump "end.froth"\n')
    events = next(o for o in records if o["command"] == "t1")["events"]
    assert len(events) == 1
    assert events[0]["lost"] == [1, 0] and events[0]["gained"] == [3, 0]
    foam = load(tmp_path / "end.froth").foam
    validate(foam)
    corner = _corner(foam, 0.0, 0.0)
    assert _films_at(foam, corner) == 1


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
def test_surface_evolver_rests_the_two_film_corner_at_froth_s_energy(tmp_path):
    # as tests/test_boundary.py's comparison: each film one edge and neither side refining
    # (curved_films off, l_min and l_max beyond the edges), so the mesh is the same; froth
    # relaxes under the gas law (Newton), SE holds bubbles 1, 3 and 4 at froth's rest areas,
    # bubble 2 free, with `hessian`. Measured: the energies agree to every printed digit
    # (2.988825072810664) and the pressure differences to 1e-13: the same discrete minimum.
    # The 1e-6 relative.
    (line,), records = _run(
        tmp_path,
        f'load "{TWO}"\nset E_hat 0\nset curved_films off\nset l_min 0.05\nset l_max 10\n'
        "relax until 1e-12\n"
        'printf "= %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\\n", total_energy, '
        "bubble[1].area, bubble[2].area, bubble[3].area, bubble[4].area, bubble[1].pressure, "
        "bubble[2].pressure, bubble[3].pressure, bubble[4].pressure\n",
    )
    relax = next(o for o in records if o["command"] == "relax")
    assert relax["method"] == "newton" and relax["splits"] == 0 and relax["t1"] == 0
    energy, a1, a2, a3, a4, p1, p2, p3, p4 = (float(x) for x in line)
    cmds = tmp_path / "cmds.txt"
    cmds.write_text(
        f"hessian_normal off\nset body[1] target {a1!r}\nset body[3] target {a3!r}\n"
        f"set body[4] target {a4!r}\nunset body[2] target\ng 20\n" + "hessian\n" * 8
        + 'printf "= %.17g %.17g %.17g %.17g %.17g\\n", sum(edge, length*density), '
        "body[2].volume, body[1].pressure, body[3].pressure, body[4].pressure\nq\n"
    )  # fmt: skip
    se = subprocess.run(
        ["evolver", "-x", "-f", str(cmds), str(DATA / "corner_two_films.fe")],
        capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=120,
    )  # fmt: skip
    se_line = next(ln for ln in se.stdout.splitlines() if ln.startswith("="))
    se_energy, se_a2, se_p1, se_p3, se_p4 = (float(x) for x in se_line.split()[1:])
    assert se_energy == pytest.approx(energy, rel=1e-6)
    assert se_a2 == pytest.approx(a2, rel=1e-6)  # (the free bubble's area: the rest)
    assert se_p1 == pytest.approx(p1 - p2, rel=1e-6)
    assert se_p3 == pytest.approx(p3 - p2, rel=1e-6)
    assert se_p4 == pytest.approx(p4 - p2, rel=1e-6)


CORNER_5 = """constraint 1
formula: y = 0
constraint 2
formula: x = 0
vertices
1 0 0 constraint 1 2
2 1 0 constraint 1
3 0 1 constraint 2
4 1 1 fixed
5 0.5 1 fixed
6 1 0.5 fixed
edges
1 1 2 tension 0 constraint 1
2 3 1 tension 0 constraint 2
3 1 4
4 1 5
5 1 6
"""


def test_a_corner_with_three_films_is_refused_naming_what_to_do(tmp_path):
    path = tmp_path / "c.froth"
    path.write_text(CORNER_5)
    (tmp_path / "s.froth").write_text('load "c.froth"\n')
    r = froth_run("run", "s.froth", cwd=tmp_path, timeout=300)
    assert r.returncode != 0 and "Traceback" not in r.stderr
    assert "c.froth:6:1: vertex 1 has 5 edges" in r.stderr
    assert "a corner two wall pieces and at most two films" in r.stderr
    assert "end each film beyond the first two at its own point on a wall" in r.stderr
