"""T1s at corners that carry films, and films from a corner to a wall, through ``froth run``
with the default settings (docs/scenes.md, "T1s next to walls", "Two films at a corner").

corner2_leave.froth: six bubbles in a 2 x 1 box; the bottom-left corner carries two films
(bubble 2, the wedge, between them) besides its two wall pieces, and bubble 1's wall piece
from the corner to the film end at vertex 6 is 0.035 long, below l_min = 0.0404. Bubble 1
leaves the bottom wall beside the corner (``froth.kernel.wall_t1.two_film_leave_t1``): the
corner's first film and the film at vertex 6 meet off the wall, a new film between bubbles 3
and 2 goes down to the bottom wall, and the wedge fills the corner.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from froth.kernel import topology
from froth.lang.datafile import load
from froth.mesh.geometry import bubble_areas
from froth.mesh.validate import validate
from tests.test_corner_two_films import _corner, _run
from tests.test_newton_walls import froth_and_se_at_rest
from tests.test_wall_corner import _wall_points_off

DATA = Path(__file__).parent / "data" / "walls"
TWO = DATA / "corner2_leave.froth"


def _films_at(foam, p: int) -> list[int]:
    c = foam.constraints
    first, last = foam.seg_a[foam.film_start[:-1]], foam.seg_b[foam.film_start[1:] - 1]
    return [int(f) for f in np.flatnonzero((c.film_con < 0) & ((first == p) | (last == p)))]


def _pieces_at(foam, p: int) -> list[int]:
    c = foam.constraints
    first, last = foam.seg_a[foam.film_start[:-1]], foam.seg_b[foam.film_start[1:] - 1]
    return [int(f) for f in np.flatnonzero((c.film_con >= 0) & ((first == p) | (last == p)))]


def test_the_leave_beside_a_two_film_corner_makes_a_valid_foam_and_keeps_the_surfactant():
    foam = load(TWO).foam
    validate(foam)
    corner = _corner(foam, 0.0, 0.0)
    assert len(_films_at(foam, corner)) == 2
    films = foam.constraints.film_con < 0

    def film_mass() -> float:
        seg_film = np.repeat(np.arange(foam.n_films), np.diff(foam.film_start))
        return float(np.sum(foam.seg_mass[films[seg_film]]))

    before = film_mass()
    assert topology.t1_blocked_reason(foam, 5) is None  # (the file's edge 6)
    event = topology.t1(foam, 5, 1.2 * 0.0404)
    validate(foam)
    # bubble 1 leaves the wall: lost (1, outside), gained (3, 2) in the log's 1-based terms
    assert (event.lost, event.gained) == ((0, -1), (2, 1))
    films = foam.constraints.film_con < 0
    # the films' surfactant is shared among the two films' end segments and the new film:
    # kept in sum to rounding (three terms of about 0.1: 1e-15)
    assert film_mass() == pytest.approx(before, abs=1e-15)
    # the corner now carries one film and its two pieces; the wedge (bubble 2) fills it
    assert len(_films_at(foam, corner)) == 1
    pieces = _pieces_at(foam, corner)
    assert len(pieces) == 2
    inside = {int(max(foam.film_left[g], foam.film_right[g])) for g in pieces}
    assert inside == {1, 5}  # (0-based: the wedge on the bottom wall, bubble 6 on the left)
    sides = np.diff(foam.bubble_start)
    assert list(sides) == [3, 5, 6, 4, 6, 3]  # (bubble 1 lost its piece; 2 and 3 gained)
    # the box stays filled: its six areas sum to 2 to rounding
    assert float(np.sum(bubble_areas(foam))) == pytest.approx(2.0, abs=1e-15)
    assert _wall_points_off(foam) <= 1e-15


@pytest.mark.integration
def test_a_bubble_leaves_the_wall_beside_a_two_film_corner_through_froth_run(tmp_path):
    # default settings, the gas law: the first upkeep makes the leave (lost (1, 0), gained
    # (3, 2)); the new film then shrinks and bubble 1 reaches the wall again beyond it (lost
    # (3, 2), gained (1, 0)): bubble 1 keeps the wall, the wedge keeps the corner. The
    # wedge's new piece from the corner then shrinks and the wedge leaves the wall beside
    # the one-film corner ((2, 0) -> (6, 1)), and one bulk T1 follows: 4 T1s, then rest
    # (measured at this commit; each one of the kinds docs/scenes.md derives)
    printed, records = _run(
        tmp_path,
        f'load "{TWO}"\nrelax until 1e-8\nprintf "= %.17g\\n", energy\nt1\ndump "end.froth"\n',
    )
    relax = next(o for o in records if o["command"] == "relax")
    assert relax["settled"]
    events = next(o for o in records if o["command"] == "t1")["events"]
    kinds = [(e["lost"], e["gained"]) for e in events]
    assert kinds[0] == ([1, 0], [3, 2])
    assert kinds[1] == ([3, 2], [1, 0])
    assert len(events) == 4
    foam = load(tmp_path / "end.froth").foam
    validate(foam)
    # the box is filled to rounding and the wall points are on their lines (the dump's 17
    # digits: 1e-15)
    assert float(np.sum(bubble_areas(foam))) == pytest.approx(2.0, abs=1e-14)
    assert _wall_points_off(foam) <= 1e-15
    # the energy falls: 3.2726 -> 2.1577 (measured)
    assert relax["energy_before"] == pytest.approx(3.272551969576897, rel=1e-12)
    assert float(printed[0][0]) < relax["energy_before"] - 1.0


@pytest.mark.integration
def test_exact_pressure_holds_the_areas_through_the_two_film_corner_t1s(tmp_path):
    # `pressure exact`: the same first T1, and every area on its target after the relax to
    # the projection's 1e-13 relative (its stopping rule)
    area = ", ".join(f"bubble[{i}].area, bubble[{i}].target_area" for i in range(1, 7))
    printed, records = _run(
        tmp_path,
        f'load "{TWO}"\nset pressure exact\nrelax until 1e-8\n'
        f'printf "= {" ".join(["%.17g"] * 12)}\\n", {area}\nt1\n',
    )
    events = next(o for o in records if o["command"] == "t1")["events"]
    assert (events[0]["lost"], events[0]["gained"]) == ([1, 0], [3, 2])
    values = [float(x) for x in printed[0]]
    for a, t in zip(values[::2], values[1::2], strict=True):
        assert abs(a - t) <= 1e-13 * t


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
def test_surface_evolver_rests_the_two_film_corner_s_t1_state_at_froth_s_energy(tmp_path):
    # froth makes the T1s on an unrefined mesh (each film one edge: E_hat 0, curved_films
    # off, l_max 10; the default l_min, so the 0.035 piece swaps) and rests by Newton; its
    # rest state, dumped as an .fe (after the T1s: the same mesh), goes to Surface Evolver
    # with bodies 1-5 held at froth's rest areas and body 6 free (the box holds the sum), by
    # `hessian`. Measured: energies 2.7027132072632356 and ...361, pressures to 3e-11: the
    # same discrete minimum. The 1e-6 relative.
    fmt = " ".join(["%.17g"] * 13)
    values = "total_energy, " + ", ".join(
        [f"bubble[{i}].area" for i in range(1, 7)] + [f"bubble[{i}].pressure" for i in range(1, 7)]
    )
    printed, records = _run(
        tmp_path,
        f'load "{TWO}"\nset E_hat 0\nset curved_films off\nset l_max 10\n'
        f'relax until 1e-12\nprintf "= {fmt}\\n", {values}\nt1\ndump "rest.fe"\n',
    )
    relax = next(o for o in records if o["command"] == "relax")
    assert relax["method"] == "newton" and relax["splits"] == 0 and relax["t1"] >= 1
    events = next(o for o in records if o["command"] == "t1")["events"]
    assert (events[0]["lost"], events[0]["gained"]) == ([1, 0], [3, 2])
    v = [float(x) for x in printed[0]]
    energy, areas, pres = v[0], v[1:7], v[7:13]
    cmds = tmp_path / "cmds.txt"
    targets = "".join(f"set body[{i}] target {areas[i - 1]!r}\n" for i in range(1, 6))
    cmds.write_text(
        "hessian_normal off\n" + targets + "g 20\n" + "hessian\n" * 8
        + 'printf "= %.17g %.17g %.17g %.17g %.17g %.17g %.17g\\n", sum(edge, length*density), '
        "body[6].volume, body[1].pressure, body[2].pressure, body[3].pressure, "
        "body[4].pressure, body[5].pressure\nq\n"
    )  # fmt: skip
    se = subprocess.run(
        ["evolver", "-x", "-f", str(cmds), str(tmp_path / "rest.fe")],
        capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=120,
    )  # fmt: skip
    se_line = next(ln for ln in se.stdout.splitlines() if ln.startswith("="))
    se_v = [float(x) for x in se_line.split()[1:]]
    assert se_v[0] == pytest.approx(energy, rel=1e-6)
    assert se_v[1] == pytest.approx(areas[5], rel=1e-6)  # (the free body: the box's rest)
    for i in range(5):
        assert se_v[2 + i] == pytest.approx(pres[i] - pres[5], rel=1e-6)


# ------------------------------------------------ films from a corner to a wall: no T1, a note

LENS = DATA / "corner_lens.froth"
GAP = DATA / "corner_gap.fe"


@pytest.mark.integration
@pytest.mark.parametrize(
    ("path", "why", "domain"),
    [
        (
            LENS,
            "the film joins a corner to a point on one of its walls (the bubble between is a lens)",
            math.pi / 4,  # (the quarter disk)
        ),
        (
            GAP,
            "the film spans the gap from a corner to a point on a wall not through it",
            1 - math.pi * 0.14**2,  # (the box less the obstacle)
        ),
    ],
)
def test_a_film_from_a_corner_to_a_wall_is_kept_with_a_note_not_a_stop(tmp_path, path, why, domain):
    # corner_lens.froth: the 0.03 film from the quarter disk's corner (1, 0) to a point on
    # the circle, below l_min = 0.0358, cuts off a lens of area 2.2e-6; corner_gap.fe: the
    # 0.0297 film from the box's corner to a circular obstacle, below l_min = 0.0392. Neither
    # has a T1 (docs/scenes.md, "A film from a corner to a wall"): the run keeps the film,
    # settles, and the relax report names it in a note
    printed, records = _run(
        tmp_path,
        f'load "{path}"\nrelax until 1e-8\nt1\ndump "end.froth"\n'
        'printf "= %.17g %.17g %.17g\\n", bubble[1].area, bubble[2].area, bubble[3].area\n',
    )
    # the gas law: the bubbles fill the domain (the walls' arcs counted exactly), to rounding
    assert sum(float(x) for x in printed[0]) == pytest.approx(domain, abs=1e-14)
    relax = next(o for o in records if o["command"] == "relax")
    assert relax["settled"] and relax["t1"] == 0
    # (in the lens the arc's wall piece from the corner to the film's end is as short, and
    # is named too: its swap would leave the lens's four bubbles not distinct)
    assert relax["note"].startswith(f"kept shorter than l_min with no T1 at a wall: film 1: {why}")
    foam = load(tmp_path / "end.froth").foam
    validate(foam)
    # the points stay on their curves: the lines exactly, the circles to rounding (the
    # dump's 17 digits: 1e-15)
    assert _wall_points_off(foam) <= 1e-15


@pytest.mark.integration
@pytest.mark.skipif(shutil.which("evolver") is None, reason="Surface Evolver is not installed")
def test_surface_evolver_rests_the_corner_gap_at_froth_s_energy(tmp_path):
    # corner_gap.fe in both codes on the same mesh (tests/test_newton_walls.py's comparison:
    # each film one edge, no refinement; froth's l_min 0.05 is above the gap film, whose T1
    # is refused, so the mesh stays SE's). Measured: energies 0.26915626951304938 and
    # ...394 (2e-14 relative), the free bubble's area to 3e-14; bubbles 1 and 3 are mirror
    # images across the box's diagonal, so their pressure difference is 0 in both (SE's
    # 3.2e-13, froth's to rounding): compared within 1e-9 of bubble 2's 13.7
    (energy, a1, a2, a3, p1, p2, p3), (se_energy, se_a3, se_p1, se_p2) = froth_and_se_at_rest(
        tmp_path, GAP
    )
    assert se_energy == pytest.approx(energy, rel=1e-6)
    assert se_a3 == pytest.approx(a3, rel=1e-6)
    assert se_p1 == pytest.approx(p1 - p3, abs=1e-9)
    assert se_p2 == pytest.approx(p2 - p3, rel=1e-6)
