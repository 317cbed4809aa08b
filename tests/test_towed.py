"""Walls driven at a speed (docs/scenes.md, "Walls driven at a speed"): `constraint[N].vx`,
`.vy` translate the whole curve, its points with it (the normal part imposed on the film ends
that slide on it), the sliding drag `set wall_drag X`, and the wall forces as record columns,
through `froth run` (and the Session API the CLI uses) with the default settings.

The answers: the curve at time t is the curve as written moved by V (t - t0), so its points
are on x = x0 + V t to rounding; a closed box whose wall moves still has its bubbles filling
it exactly; a bubble pushed by a wall at a speed small against gamma / (lambda R) keeps its
shape and area and is pushed with the force its pressure and its film exert, at rest zero.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

import froth
from froth.kernel.walls import kernel_cons
from froth.lang.datafile import load
from froth.mesh.geometry import bubble_areas
from tests.conftest import froth_run

DATA = Path(__file__).parent / "data" / "walls"


def run_script(tmp_path, text: str) -> list[list[float]]:
    """The numbers of the script's `print "=", ...` lines."""
    script = tmp_path / "s.froth"
    script.write_text(text)
    r = froth_run("run", str(script), cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    return [[float(x) for x in ln.split()[1:]] for ln in r.stdout.splitlines() if ln[:1] == "="]


def _on(foam, cid: int) -> np.ndarray:
    """The positions of the points on constraint ``cid`` (its film ends, corners and wall
    pieces' points)."""
    point = kernel_cons(foam).point
    i = foam.constraints.index(cid)
    return foam.pos[(point[:, 0] == i) | (point[:, 1] == i)]


@pytest.mark.integration
@pytest.mark.parametrize("integrator", ["rkc", "explicit"])
def test_a_box_whose_wall_moves_at_a_speed_stays_filled_and_on_its_walls(tmp_path, integrator):
    # box_film.froth (2 x 1, one film across): the right wall x = width moved at 0.05 for
    # 2, sliding its ends (there are none but its corners); the corners follow the walls'
    # crossing and the wall piece's points the wall, so the bubbles fill the box 2.1 x 1
    line = "" if integrator == "rkc" else f"set integrator {integrator}\n"
    (tmp_path / "s").mkdir()
    rows = run_script(
        tmp_path,
        f'load "{DATA / "box_film.froth"}"\nset E_hat 0\n{line}relax 2\n'
        "constraint[4].vx = 0.05\nconstraint[4].slip = 1\nrelax 2\n"
        'print "=", constraint[4].dx, bubble[1].area + bubble[2].area, constraint[4].fx, '
        "bubble[2].pressure - 50 / bubble[2].target_area, bubble[1].area, bubble[2].area\n"
        'dump "moved.froth"\n',
    )
    dx, total, fx, dp2, a1, a2 = rows[0]
    # the shift is V (t - t0) on the run's clock: exact but for the clock's rounding
    assert dx == pytest.approx(0.1, abs=1e-12)
    foam = load(str(tmp_path / "moved.froth")).foam
    right = _on(foam, 4)
    assert len(right) >= 2  # (its two corners at least)
    assert np.abs(right[:, 0] - 2.1).max() < 1e-12  # on the moved wall to rounding
    # the bubbles fill the moved box (straight walls: the chords are the walls) to rounding
    assert total == pytest.approx(2.1, abs=1e-12)
    assert bubble_areas(foam).sum() == pytest.approx(2.1, abs=1e-12)
    # the wall, no film ending on it, takes bubble 2's pressure over its length 1, less the
    # outside's (C_w / A_av, the target areas 1): fx = (P_2 - p_out) x 1, to rounding
    assert fx == pytest.approx(dp2, abs=1e-9)
    # the gas law shares the new room: the film follows the wall, the two areas within a
    # few percent of each other (the film lags by its drag: lambda V over gamma's pull)
    assert a1 + a2 == pytest.approx(2.1, abs=1e-12)
    assert abs(a1 - a2) < 0.05


@pytest.mark.integration
def test_a_bubble_pushed_by_a_wall_keeps_its_area_and_feels_its_pressure_and_film(tmp_path):
    # corner.froth: a bubble in the corner of walls y = 0 and x = 0, at rest a quarter
    # circle (R = 1). The wall x = 0 is then pushed at V = 0.02 (its points sliding along
    # it), for a travel of 0.1: the bubble moves with it
    rows = run_script(
        tmp_path,
        f'load "{DATA / "corner.froth"}"\nset E_hat 0\nrelax 5\n'
        'print "=", bubble[1].area, constraint[2].fx\n'
        "constraint[2].vx = 0.02\nconstraint[2].slip = 1\nrelax 5\n"
        "dp = bubble[1].pressure - 50 / bubble[1].target_area\n"
        'print "=", bubble[1].area, constraint[2].fx, constraint[2].dx, dp, film[3].length, '
        "film[2].length\n"
        'dump "pushed.froth"\n',
    )
    (a0, fx0), (a1, fx, dx, dp, wet, arc) = rows
    # at rest the film's pull and the pressure's push cancel, to the discretisation's residue
    # (a point inside a film at E_hat 0 relaxes tangentially slowly; measured 1.8e-4 under
    # rkc's error control on c4c2f99, 1.0e-3 before interior points moved along their films,
    # 3e-14 with the explicit integrator)
    assert abs(fx0) < 2e-3
    assert dx == pytest.approx(0.1, abs=1e-12)
    foam = load(str(tmp_path / "pushed.froth")).foam
    assert np.abs(_on(foam, 2)[:, 0] - 0.1).max() < 1e-12  # the wall's points at x = 0.1
    # the area: the gas law lets it change by its pressure's change over C_w / A, the drag's
    # share lambda V / R = 0.02 at most: 0.02 x 0.79 / 50 = 3e-4; 1e-3 bounds it
    assert a1 == pytest.approx(a0, rel=1e-3)
    # the force on the wall is its film's pull, gamma (the film leaves the wall at 90
    # degrees, along +x), less the pressure over its wetted length: 1e-2 of gamma bounds the
    # half-segment of film next to the wall that the wall point also carries, tilted by the
    # drag (measured 4.3e-3 under both integrators)
    assert fx == pytest.approx(1.0 - dp * wet, abs=1e-2)
    # and it resists the push: the films' drag lambda V per length, over a quarter circle
    # lambda V pi R / 4 = 0.0157 for the normal part alone (the film ends drag too)
    assert fx < -0.5 * 0.02 * math.pi / 4
    assert fx > -10 * 0.02 * arc  # (at most the drag of the whole film moving at V)


@pytest.mark.integration
def test_a_towed_obstacle_crosses_the_channels_end_on_its_image():
    # the channel of 40 bubbles of test_obstacle.py, the obstacle towed at 0.25 (its film
    # ends sliding on it) from L/2 for 2.5: its centre at ox + 0.625 - L, past the end. The
    # generator's circle reads x - ox modulo L, and the shift moves x: its points stay in
    # the box and on the image to rounding
    s = froth.Session()
    s.run(
        "voronoi 40 seed 1 area 0.01 lloyd 3 channel 0.4 obstacle 0.05\nset E_hat 0\n"
        "set l_min 0.01\nset l_max 0.04\nset progress off\nconstraint[1].slip = 0\n"
        "constraint[2].slip = 0\nrelax 0.1"
    )
    L = s.foam.periods[0, 0]
    total = bubble_areas(s.foam).sum()
    s.run("constraint[3].vx = 0.25\nconstraint[3].slip = 1\nrelax 2.5")
    c = s.foam.constraints
    ox, oy, r = (c.par[c.par_names.index(n)] for n in ("ox", "oy", "radius"))
    dx, dy = c.items[c.index(3)].shift(s.foam.time)
    assert dx == pytest.approx(0.625, abs=1e-12) and dy == 0.0
    xy = _on(s.foam, 3)
    assert ox + dx - r > L
    assert xy[:, 0].max() < L and xy[:, 0].min() >= 0
    assert np.abs(np.hypot(xy[:, 0] - (ox + dx - L), xy[:, 1] - oy) - r).max() < 1e-13 * r
    # the bubbles fill the channel less the disc: the arcs' areas exact for a circle (1e-9:
    # the sum of 40 areas' rounding and the arcs' sagitta solve)
    assert bubble_areas(s.foam).sum() == pytest.approx(total, rel=1e-9)


@pytest.mark.integration
def test_the_record_has_the_wall_forces_as_columns_at_each_rows_time(tmp_path):
    # `record ... columns`: the contract's columns first, then the wall columns; each row's
    # force is the foam's at that row's time, so the last row's is what `print` gives then
    rows = run_script(
        tmp_path,
        f'load "{DATA / "corner.froth"}"\nset E_hat 0\nrelax 2\n'
        'record "r.csv" columns constraint[2].fx, constraint[1].fy, constraint[2].torque\n'
        "constraint[2].vx = 0.02\nconstraint[2].slip = 1\nrelax 0.2\nrecord off\n"
        'print "=", constraint[2].fx, constraint[1].fy\n',
    )
    with open(tmp_path / "r.csv") as f:
        table = list(csv.reader(f))
    head, body = table[0], [[float(x) for x in row] for row in table[1:]]
    assert head[:11] == ["t", "strain", "sxy", "sxy_uniform", "sxx", "syy", "gamma_av", "t1",
                         "energy", "area_error", "t2"]  # fmt: skip
    assert head[11:] == ["constraint[2].fx", "constraint[1].fy", "constraint[2].torque"]
    assert len(body) >= 100  # (every 1e-3 of the 0.2: about 200 rows)
    fx = np.array([row[11] for row in body])
    assert np.all(np.isfinite(fx))
    assert all(math.isnan(row[13]) for row in body)  # a straight wall has no torque: NaN
    # the last row is the foam at the end: as printed, to the digits print gives (1e-9)
    assert fx[-1] == pytest.approx(rows[0][0], abs=1e-9)
    assert body[-1][12] == pytest.approx(rows[0][1], abs=1e-9)
    # at rest before the push the force is near 0; pushed, the drag builds up against it
    assert abs(fx[0]) < 1e-2 and fx[-1] < -1e-3


def test_record_columns_name_a_constraint_the_foam_has(tmp_path):
    script = tmp_path / "s.froth"
    script.write_text(f'load "{DATA / "corner.froth"}"\nrecord "r.csv" columns constraint[7].fx\n')
    r = froth_run("run", str(script), cwd=tmp_path, timeout=600)
    assert r.returncode != 0
    assert "s.froth:2:" in r.stderr and "no constraint 7" in r.stderr
    assert "Traceback" not in r.stderr


def _top_wall_ends(f):
    """The film ends on the top wall (constraint 2) and their x."""
    point = kernel_cons(f).point
    top = np.flatnonzero((point[:, 0] == f.constraints.index(2)) & f.is_vertex)
    return top, f.pos[top, 0].copy()


@pytest.mark.integration
@pytest.mark.parametrize("drag", [0.0, 3.0])
def test_a_wall_s_sliding_drag_carries_the_films_at_the_speed_the_drags_balance(drag):
    # channel.froth: four straight films across a channel (gap L = 1) between walls y = 1
    # and y = 2; the top wall slides along itself at U = 0.01, the film ends sliding on both
    # walls with the sliding drag X (`set wall_drag`). In steady state a film translates at
    # v: the top wall drags its end forward, X lambda l (U - v), the bottom one drags its end
    # back, X lambda l v, and the plates drag the film, lambda v (L + l) (its interior points'
    # normal drag over L - l and its two ends' Eq. 4 drag, l each, l the end segment's
    # length): v = X l U / (2 X l + L + l); 0 with X = 0 (the free slide)
    s = froth.Session()
    s.run(
        f'load "{DATA / "channel.froth"}"\nset E_hat 0\nrelax 5\nset wall_drag {drag}\n'
        "constraint[2].vx = 0.01\nconstraint[2].slip = 1\nrelax 10"
    )
    f = s.foam

    top, x0 = _top_wall_ends(f)
    s.run("relax 1")
    top1, x1 = _top_wall_ends(f)
    assert np.array_equal(top, top1)  # (no remesh in between: the same points)
    v = x1 - x0
    wall = f.constraints.film_con[f.seg_film()] >= 0
    d = f.seg_vectors()
    ln = np.hypot(d[:, 0], d[:, 1])
    for p, vp in zip(top, v, strict=True):
        own = ((f.seg_a == p) | (f.seg_b == p)) & ~wall
        l_end = ln[own].sum()  # (the film's end segment: Eq. 4's length at the end)
        expected = drag * l_end * 0.01 / (2 * drag * l_end + 1.0 + l_end)
        # 1e-3 of U: the films' tilt (their normal is off x by the ends' lag) and the
        # transient's tail after 10 relaxation times (measured: 4e-8 of U at X = 3)
        assert vp == pytest.approx(expected, abs=1e-5)
    # the force on the top wall is its ends' drag, X lambda l (v_t - U) each, at their
    # velocity at the end of the run (the mean over the last 1 is its steady value to 4e-8)
    s.run("fx_top = constraint[2].fx")
    l_end = np.array([ln[((f.seg_a == p) | (f.seg_b == p)) & ~wall].sum() for p in top])
    fx_top = s.interpreter.globals["fx_top"]
    assert fx_top == pytest.approx(float(np.sum(drag * l_end * (v - 0.01))), abs=1e-6)


def test_a_wall_translated_with_its_points_sliding_has_no_rest_state_for_newton():
    # a curve that moves (constraint[N].vy) moves the foam for ever even when its points
    # slide on it: Newton is `unsupported`, named, and `relax until` relaxes in time
    from froth.kernel import minimize
    from froth.settings import Settings

    foam = load(DATA / "box_film.froth").foam
    s = Settings(E_hat=0.0)
    assert minimize.equilibrate(foam.copy(), s, 1e-10)["status"] != "unsupported"  # (still)
    foam.constraints.items[1].set_velocity(0.0, 0.05, foam.time)  # the top wall rises
    assert foam.constraints.items[1].slip  # (its points slide: only the curve moves)
    r = minimize.equilibrate(foam, s, 1e-10)
    assert r["status"] == "unsupported" and "moves" in r["reason"]


@pytest.mark.parametrize("top, bottom, setting", [(3.0, 0.0, 0.0), (1.0, 2.0, 5.0)])
def test_a_drag_per_wall_carries_the_films_at_the_speed_the_two_drags_balance(top, bottom, setting):
    # As above, with each wall's own sliding drag (`constraint[N].drag`, overriding `set
    # wall_drag`): the top wall drags a film end forward, X_t lambda l (U - v), the bottom
    # one back, X_b lambda l v, the plates the film, lambda v (L + l): in steady state
    # v = X_t l U / ((X_t + X_b) l + L + l)
    s = froth.Session()
    s.run(
        f'load "{DATA / "channel.froth"}"\nset E_hat 0\nrelax 5\nset wall_drag {setting}\n'
        f"constraint[2].drag = {top}\nconstraint[1].drag = {bottom}\n"
        "constraint[2].vx = 0.01\nconstraint[2].slip = 1\nrelax 10"
    )
    f = s.foam
    s.run("x_top = constraint[2].drag\nx_bottom = constraint[1].drag")
    assert (s.interpreter.globals["x_top"], s.interpreter.globals["x_bottom"]) == (top, bottom)

    ends0, x0 = _top_wall_ends(f)
    s.run("relax 1")
    ends1, x1 = _top_wall_ends(f)
    assert np.array_equal(ends0, ends1)  # (no remesh in between: the same points)
    wall = f.constraints.film_con[f.seg_film()] >= 0
    d = f.seg_vectors()
    ln = np.hypot(d[:, 0], d[:, 1])
    for p, vp in zip(ends0, x1 - x0, strict=True):
        l_end = ln[((f.seg_a == p) | (f.seg_b == p)) & ~wall].sum()
        expected = top * l_end * 0.01 / ((top + bottom) * l_end + 1.0 + l_end)
        # 1e-3 of U, as above (the films' tilt and the transient's tail)
        assert vp == pytest.approx(expected, abs=1e-5)
    # the top wall's force is its ends' drag at its own X, X_t lambda l (v - U) each
    s.run("fx_top = constraint[2].fx")
    l_end = np.array([ln[((f.seg_a == p) | (f.seg_b == p)) & ~wall].sum() for p in ends0])
    assert s.interpreter.globals["fx_top"] == pytest.approx(
        float(np.sum(top * l_end * (x1 - x0 - 0.01))), abs=1e-6
    )
