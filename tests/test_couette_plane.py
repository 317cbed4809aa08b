"""Plane Couette flow of a Voronoi foam (scripts/scenes/couette_plane.froth; docs/scenes.md,
"Plane Couette") and `profile` across a channel, through ``froth run`` with the defaults.

The force balance behind the numbers: with no inertia every free point's force (the films'
tensions and the bubbles' pressures) is balanced by its drag against the plates, -lambda l v.
Summing y times the x force over all points gives, exactly, the bulk's Eq. 7 stress times the
foam's area: L W sigma_bulk = -W fx_top - sum_i y_i lambda l_i v_i (the bottom wall is at
y = 0; pressures add nothing to the xy part). So the top wall's shear stress -fx_top / L
exceeds the bulk's by the drag's first moment over L W, which is linear in the wall's speed U
(at a fixed velocity profile's shape) and vanishes at rest; likewise the bulk exceeds the
bottom wall's fx / L by the moment about the top. At rest every point balances in full (an
interior point's Eq. 3 takes its tension force's whole tangential part where there are
walls), so the drag's moments vanish and the walls' stresses equal the bulk's
(couette_plane_rest.froth measures how they close).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import froth_run

SCENES = Path(__file__).parent.parent / "scripts" / "scenes"
DATA = Path(__file__).parent / "data" / "walls"


def _run(tmp_path, text: str | None = None, script: Path | None = None, timeout: int = 300):
    """(the `print "=", ...` numbers, the JSON results, the stderr) of a --json run."""
    if script is None:
        script = tmp_path / "s.froth"
        script.write_text(text)
    r = froth_run("run", str(script), "--json", cwd=tmp_path, timeout=timeout)
    assert r.returncode == 0, r.stderr
    eq = [[float(x) for x in ln.split()[1:]] for ln in r.stderr.splitlines() if ln[:1] == "="]
    results = [json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith("{")]
    return eq, results, r.stderr


@pytest.mark.integration
def test_the_profile_across_a_bamboo_channel_at_rest_is_its_straight_films_stress(tmp_path):
    # channel.froth: four films across a channel of length 4 between y = 1 and y = 2, their
    # ends 0.4 apart along x. Both walls hold their film ends, so at rest (E_hat 0: one
    # tension, 1) each film is straight, tilted by atan(0.4), and pulls across every height
    # with gamma sin(theta) along x: the shear stress through every height is
    # 4 sin(theta) / L = 0.4 / sqrt(1.16), the walls' and the bulk Eq. 7 stress's too (A_av 1)
    eq, results, err = _run(
        tmp_path,
        f'set progress off\nload "{DATA / "channel.froth"}"\nset E_hat 0\n'
        "constraint[1].slip = 0\nconstraint[2].slip = 0\nrelax until 1e-12\n"
        "profile mark\nrelax 1\nprofile 4\n"
        'print "=", stress.sxy\n',
    )
    want = 0.4 / math.sqrt(1.16)
    prof = [x for x in results if x.get("command") == "profile" and "y" in x][-1]
    assert prof["y"] == pytest.approx([1.125, 1.375, 1.625, 1.875], abs=1e-15)
    # the bubbles' centroids are at y = 1.5, the edge between the middle bins, to rounding
    # (1.4999999999999996 to 1.5000000000000002 measured): which side is rounding's
    assert prof["count"][0] == 0 and prof["count"][3] == 0
    assert prof["count"][1] + prof["count"][2] == 4
    # Newton's rest state to 1e-12: the films straight to rounding
    assert np.max(np.abs(np.array(prof["sxy"]) - want)) <= 1e-12
    assert np.max(np.abs(np.array(prof["walls"]) - want)) <= 1e-12
    assert abs(eq[0][0] - want) <= 1e-9  # (print's 10 digits)
    assert abs(prof["v_x"][2]) <= 1e-12 and prof["t1"] == [0, 0, 0, 0]
    assert "v_newtonian" not in prof  # (neither wall moves)


QUICK = """set progress off
voronoi 60 seed 1 area 1 lloyd 5 channel 6
relax 2
constraint[1].slip = 0
constraint[2].vx = 0.1
relax 60
profile mark
for j = 1 to 20 {
  relax 4
  profile 6
}
print "=", t1.count
"""


@pytest.mark.integration
def test_a_small_voronoi_couette_cell_carries_its_top_layer_and_is_at_rest_below(tmp_path):
    # 60 bubbles of size 1 between walls 6 apart (L = 10), the top wall at U = 0.1 for a
    # travel of 6, then 20 profiles over a travel of 8
    _, results, _ = _run(tmp_path, QUICK)
    prof = [x for x in results if x.get("command") == "profile" and "y" in x]
    last = prof[-1]
    assert len(prof) == 20 and last["samples"] == 20
    U, H = 0.1, 6.0
    y = np.array(last["y"])
    v = np.array(last["v_x"])
    # the Newtonian line between a held wall and one at U (no slip both): U y / H
    assert np.max(np.abs(np.array(last["v_newtonian"]) - U * y / H)) <= 1e-15
    # no slip carries the bubbles touching the top wall with it: their centroids move at U
    # (within 5%: the films below them lag, 0.1006 measured). The shear is localised
    # there: the plates' drag takes the stress down from the top layer's, below the yield
    # stress, so the layer below it moves at less than 20% of U (11% measured) and the
    # lower half of the gap at less than 5% of U (0.5%, 2.1% and 3.2% measured: a creep)
    assert abs(v[-1] / U - 1) < 0.05
    assert abs(v[-2]) < 0.2 * U
    assert np.all(np.abs(v[:3]) < 0.05 * U) and np.all(np.abs(v[:2]) < 0.025 * U)
    # the T1s are where the foam flows: in the two layers at the top (the stress is the
    # highest there: the carried layer's drag adds to it), at least 90% of them (64 of 67)
    t1 = np.array(last["t1"])
    assert t1.sum() > 20 and t1[-2:].sum() >= 0.9 * t1.sum()
    # the two lowest layers only creep (less than 2.5% of U, above), so between the bottom
    # wall and them the plates' drag is small, and the stress through them is the bottom
    # wall's: within 5%, the bound that drag puts on it, lambda (the films' length per
    # area, 1.86 for hexagons of area 1) x (their speed, at most 0.0025) x (their depth, 2)
    # = 0.0093, 5% of the bottom's 0.18 (-2.3% and +1.1% measured)
    bottom = last["walls_mean"][0]
    s = np.array(last["sxy_mean"])
    assert np.max(np.abs(s[:2] / bottom - 1)) < 0.05
    # and the top wall's stress is above the bulk's by the carried layer's drag (0.38 and
    # 0.35 in the top layer, 0.18 at the bottom, measured)
    assert last["walls_mean"][1] > s[-1] > s[0]


REST_ROW = re.compile(r"^\s*" + r"\s+".join([r"(-?[\d.e+-]+)"] * 8) + r"\s+(\d+)$")


@pytest.mark.integration
def test_at_rest_the_walls_shear_stresses_close_on_the_bulk_eq7_stress_at_the_default_mesh(
    tmp_path,
):
    # scripts/scenes/couette_plane_rest.froth: the 240-bubble cell sheared at U = 0.05 to a
    # strain of 1, stopped, relaxed 20 x 20 at the default mesh (l_max 0.4, l_min 0.07), then
    # 4 x 20 at half of it and 4 x 20 at a quarter. At rest L W sigma_bulk = -W fx_top
    # exactly when every point balances in full; the drag of the relaxing foam is what is left
    _, _, err = _run(tmp_path, script=SCENES / "couette_plane_rest.froth", timeout=900)
    rows = [[float(x) for x in m.groups()] for ln in err.splitlines() if (m := REST_ROW.match(ln))]
    assert [r[0] for r in rows] == [0.4] * 20 + [0.2] * 4 + [0.1] * 4, err
    top, bot = np.array([r[6] for r in rows]), np.array([r[7] for r in rows])
    default = 19  # the default mesh's last row, t = 562
    # within the 1% at the default mesh, both walls: +0.058% and -0.061% measured
    # (+1.65% and -1.35% when interior points balanced only their normal force, levelled off)
    assert abs(top[default]) < 0.01 and abs(bot[default]) < 0.01, (top, bot)
    # and no floor under it: over the last 200 of rest the differences fell by 4 (0.24% and
    # 0.23% at t = 362); a residual of the rest state would level off (1.88% -> 1.65% before)
    assert abs(top[default]) < 0.5 * abs(top[default - 10]), top
    assert abs(bot[default]) < 0.5 * abs(bot[default - 10]), bot
    # the bulk's own convergence with the mesh (each mesh's last row): with an error c l^2
    # (bulk_default - bulk_quarter) / (bulk_half - bulk_quarter) is 5, with c l it is 3;
    # measured 6.9 (0.206193, 0.205976, 0.205939; the refined foams still relax a little)
    b = [rows[i][5] for i in (default, 23, 27)]
    assert (b[0] - b[2]) / (b[1] - b[2]) > 4.0, b
    assert all(r[8] == rows[0][8] for r in rows)  # (no T1 after the stop)


NEWTON_ROW = re.compile(r"^\s+rest\s+" + r"\s+".join([r"(-?[\d.e+-]+)"] * 6) + r"\s+(\d+)$")


def _points(path: Path) -> np.ndarray:
    """(P, 2) the points of a `dump` datafile, in its order."""
    lines = path.read_text().splitlines()
    block = lines[lines.index("vertices") + 1 : lines.index("edges")]
    return np.array([[float(x) for x in ln.split()[1:3]] for ln in block if ln.strip()])


@pytest.mark.integration
def test_newtons_rest_state_is_the_dynamics_and_its_walls_carry_the_bulk_stress(tmp_path):
    # scripts/scenes/couette_plane_newton.froth: couette_plane_rest.froth's cell, sheared at
    # U = 0.05 to a strain of 1 and stopped, brought to rest by `relax until 1e-9`; then the
    # dynamics for 1 and 99 more. Newton now drives the dynamics' own balance to zero (every
    # free point in full, an interior point along its chord too; docs/physics.md, "Eq. 1 and
    # Eq. 3"), so L W sigma_bulk = -W fx_top - sum_i y_i F_x,i holds with every |F_i| below
    # the residual (5e-13 reached): over ~2,000 points at y <= 8 that bounds |top - bulk| by
    # 2e-10 of the bulk's 0.21. Measured 2e-16 (top) and 1.3e-15 (bottom); Newton's
    # difference form gave +1.44% and -1.38% from this state (+0.52% and -0.37% from the
    # dynamics' t = 362), against the dynamics' own +0.058% and -0.061% after 400 of rest
    _, results, err = _run(tmp_path, script=SCENES / "couette_plane_newton.froth")
    rows = [
        [float(x) for x in m.groups()] for ln in err.splitlines() if (m := NEWTON_ROW.match(ln))
    ]
    assert [r[0] for r in rows] == [162.0, 163.0, 262.0], err
    newton = [r for r in results if r.get("method") == "newton"]
    assert len(newton) == 1 and newton[0]["settled"] and newton[0]["residual"] < 1e-9
    assert newton[0]["dynamics_bursts"] == 0  # (Newton alone: its state, not a burst's)
    t, top, bot, bulk, rtop, rbot, t1 = rows[0]
    assert abs(rtop) < 1e-9 and abs(rbot) < 1e-9, rows[0]  # (the bound above, x 5)
    # the dynamics from Newton's state stay there: the points move by the residual's
    # velocity (|F| / (lambda h) over the time 1: 3.4e-13 measured; the difference form's
    # state moved by 4.6e-3, its walls from +1.44% to +1.26% in that time)
    moved = _points(tmp_path / "couette_plane_newton_1.froth") - _points(
        tmp_path / "couette_plane_newton.froth"
    )
    moved[:, 0] -= 30.0 * np.round(moved[:, 0] / 30.0)  # (x is periodic, L = 30)
    assert np.max(np.hypot(moved[:, 0], moved[:, 1])) < 1e-10
    assert abs(rows[1][4]) < 1e-11 and abs(rows[1][5]) < 1e-11, rows[1]  # (1.8e-14, 2.8e-14)
    # 100 later the integrator's own error (accuracy 1e-3 a step, error estimate 4e-8) has
    # moved the walls by 7e-8 and 7e-7 of the bulk: still 900x inside the dynamics' 0.06%
    assert abs(rows[2][4]) < 1e-5 and abs(rows[2][5]) < 1e-5, rows[2]
    assert rows[2][3] == pytest.approx(bulk, rel=1e-5) and rows[2][6] == t1  # (no T1)


QS_ROW = re.compile(r"^\s*(\d+)\s+" + r"\s+".join([r"(-?[\d.e+-]+)"] * 7) + r"\s+(\d+)$")


@pytest.mark.integration
def test_quasi_static_plane_couette_the_walls_carry_the_bulk_stress_at_every_step(tmp_path):
    # scripts/scenes/couette_plane_qs.froth, its first 6 steps: the 240-bubble cell at rest
    # (`relax until 1e-9`), then the top wall's points moved by D = 0.05 along x and `relax
    # until 1e-9`, each step. At each rest state the force balance gives L W sigma_bulk =
    # -W fx_top = W fx_bottom to the solver's residual (below 1e-9 at each point, ~2,000
    # points at y <= 8: at most 2e-7 of a stress of 0.001 to 0.02, relative 2e-4 at the
    # first step's 0.0012, far less after), so both walls are on the bulk within the
    # issue's 1% with a margin; measured 5.5e-10 at most over the script's 240 steps
    text = (SCENES / "couette_plane_qs.froth").read_text()
    assert text.count("for k = 0 to 240 {") == 1
    _, results, err = _run(tmp_path, text.replace("for k = 0 to 240 {", "for k = 0 to 6 {"))
    rows = [[float(x) for x in m.groups()] for ln in err.splitlines() if (m := QS_ROW.match(ln))]
    assert [r[0] for r in rows] == list(range(7)), err
    newton = [r for r in results if r.get("method") == "newton"]
    assert len(newton) == 7 and all(r["settled"] and r["residual"] < 1e-9 for r in newton)
    for k, travel, strain, top, bot, bulk, rtop, rbot, _ in rows:
        assert travel == pytest.approx(0.05 * k, abs=1e-12)
        assert strain == pytest.approx(travel / 8, abs=1e-4)  # (printed to 4 places)
        assert abs(top - bulk) <= 1e-6 * abs(bulk) + 2e-9, (k, top, bulk)  # (the bound)
        assert abs(bot - bulk) <= 1e-6 * abs(bulk) + 2e-9, (k, bot, bulk)
        assert abs(rtop) < 0.01 and abs(rbot) < 0.01  # (the 1%)
    # the wall's steps load the foam elastically: the bulk stress rises by the same amount at
    # each (0.00301 to 0.00302 measured, G = 0.482 in Eq. 7's units: a strain step of
    # 0.00625), no T1 yet
    rise = np.diff([r[5] for r in rows])
    assert np.all(np.abs(rise - 0.003014) < 0.0001), rise
    assert len({r[8] for r in rows}) == 1


ROW = re.compile(r"^\s*(\d[\d.e-]*)\s+(\d+)\s+" + r"\s+".join([r"(-?[\d.]+)"] * 9) + r"\s+(\d+)$")


def _moment(p: dict, top: bool) -> float:
    """The drag's first moment over L H from a profile's layers, per unit drag per area:
    sum_k (y_k or H - y_k) v_k dy / H (the module's docstring)."""
    y, v = np.array(p["y"]), np.array(p["v_x"])
    lo, hi = p["walls_y"]
    H = hi - lo
    return float(np.sum(((y - lo) if top else (hi - y)) * v * (H / len(y))) / H)


@pytest.mark.slow
@pytest.mark.integration
def test_plane_couette_the_wall_stresses_differ_from_the_bulks_by_the_plates_drag(tmp_path):
    # scripts/scenes/couette_plane.froth: 240 bubbles, U from 0.1 down to 0.003125, 40
    # samples over a travel of 16 d each (docs/scenes.md, "Plane Couette")
    _, results, err = _run(tmp_path, script=SCENES / "couette_plane.froth", timeout=7200)
    rows = [[float(x) for x in m.groups()] for ln in err.splitlines() if (m := ROW.match(ln))]
    windows = []  # each window's last profile: the means over it
    for x in results:
        if x.get("command") == "profile" and x.get("mark"):
            windows.append(None)
        elif x.get("command") == "profile" and "y" in x:
            windows[-1] = x
    assert len(rows) == len(windows) == 6, err
    assert all(r[1] == 40 for r in rows)
    bulk = np.array([r[4] for r in rows])
    for top, (col, se_col) in ((True, (7, 8)), (False, (9, 10))):
        d = np.array([r[col] for r in rows])
        se = np.array([r[se_col] for r in rows])
        m = np.array([_moment(p, top) for p in windows])
        # top - bulk = a + C m_top (bulk - bottom = a + C m_bottom): the drag's moment,
        # from each speed's own velocity profile (its shape changes with U: at 0.00625 the
        # whole gap flowed), and a the rest state's residual. The weighted line through the
        # six speeds: each within 3 standard errors of it (1.25 at most measured)
        w = 1 / se**2
        A = np.column_stack([np.ones_like(m), m])
        cov = np.linalg.inv(A.T @ (A * w[:, None]))
        a, C = cov @ (A.T @ (w * d))
        assert np.all(np.abs(d - (a + C * m)) <= 3 * se), (top, a, C, (d - a - C * m) / se)
        # C is the plates' drag per area of foam: lambda = 1 times the points' drag lengths
        # per area, between the films' length per area (1.86 for hexagons of area 1, less
        # where films slide along themselves, which drags nothing) and about 3 (the
        # vertices' drag counts their segments whole): 1.74 and 2.43 measured
        assert 1.0 < C < 3.0, (top, C)
        # the quasi-static limit, no drag: the walls' stresses equal the bulk's within 1%,
        # to three standard errors of the intercept (1.1% +- 0.6% and 0.1% +- 0.5% measured
        # before interior points balanced their tangential force with walls; since, the six
        # speeds run one by one through the script give +1.8% +- 0.65% and +0.3% +- 0.4%,
        # every speed within 2.86 standard errors, C 1.78 and 2.21: docs/scenes.md; this
        # test itself was not re-run)
        assert abs(a) < 0.01 * bulk.mean() + 3 * math.sqrt(cov[0, 0]), (top, a, cov[0, 0])
