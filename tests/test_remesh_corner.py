"""The remesh on a degenerate corner triangle (docs/scenes.md, "A film from a corner to a
wall"): it never dies with a numpy error, and the corner T1 that made the degenerate state is
refused.

corner_triangle.froth: a quarter disk whose bubble 1 fills the corner (1, 0) of the bottom
wall and the circle, a triangle with sides of about l_min = 0.0358: its piece of the circle
from the corner is 0.03 long. Its corner T1 (the film end passing the corner onto the bottom
wall) would leave bubble 1 two sides, its one-segment film lying along the bottom wall: a
lens of area 0 that no pressure can change. Under `pressure exact` its target area then blew
the foam up (points at 1e65) and the remesh's split count, summed from segments 1e57 long,
overflowed to a negative number that sized its new arrays ("cannot assign slice of shape
(18, 2) from input of shape (26, 2)").
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from froth.errors import StabilityError
from froth.kernel import topology
from froth.lang.datafile import load
from froth.mesh.validate import validate
from tests.test_corner_two_films import _run
from tests.test_wall_corner import _wall_points_off

DATA = Path(__file__).parent / "data" / "walls"
TRIANGLE = DATA / "corner_triangle.froth"
AREAS = 'printf "= %.17g %.17g %.17g\\n", bubble[1].area, bubble[2].area, bubble[3].area\n'
WHY = "bubble 1 would be left a lens of one straight film on a wall"


@pytest.mark.integration
@pytest.mark.parametrize("law", ["exact", "gas"])
def test_the_corner_triangle_rests_with_its_short_piece_kept_and_named(tmp_path, law):
    # measured: under `pressure exact` the areas after `relax until 1e-8` are the file's to
    # 2.3e-15 relative (bubble 1's 6.4715315310583e-4), so 1e-12 (Newton's area constraint
    # is solved to rounding); under the gas law bubble 1 is compressed (5.386e-4) and only
    # the sum is fixed. Both settle with no T1, the short piece named in relax's note
    printed, records = _run(
        tmp_path,
        f'load "{TRIANGLE}"\n{AREAS}'
        + ("set pressure exact\n" if law == "exact" else "")
        + f'relax until 1e-8\n{AREAS}dump "end.froth"\n',
    )
    before, after = ([float(x) for x in row] for row in printed)
    relax = next(o for o in records if o["command"] == "relax")
    assert relax["settled"] and relax["t1"] == 0
    assert f": {WHY}" in relax["note"]
    # the bubbles fill the quarter disk (the circle's arcs counted exactly), to rounding
    assert sum(after) == pytest.approx(math.pi / 4, abs=1e-14)
    if law == "exact":
        assert after == pytest.approx(before, rel=1e-12)
    else:  # the small bubble at higher pressure is compressed, by 17% (measured 5.386e-4)
        assert 4.5e-4 < after[0] < 6.0e-4
    foam = load(tmp_path / "end.froth").foam
    validate(foam)
    # the lines exactly, the circle to the dump's 17 digits (1e-15)
    assert _wall_points_off(foam) <= 1e-15


@pytest.mark.integration
def test_the_corner_triangle_holds_its_areas_through_the_dynamics_under_pressure_exact(
    tmp_path,
):
    # `relax 1` (rkc, the default accuracy): measured, bubble 1's area moves by 5e-11
    # relative and the run's worst area error is 2.4e-10; the projection's tolerance is
    # what holds them, so 1e-8
    printed, records = _run(
        tmp_path, f'load "{TRIANGLE}"\n{AREAS}set pressure exact\nrelax 1\n{AREAS}'
    )
    before, after = ([float(x) for x in row] for row in printed)
    relax = next(o for o in records if o["command"] == "relax")
    assert relax["t1"] == 0 and relax["time"] == pytest.approx(1.0)
    assert after == pytest.approx(before, rel=1e-8)


def test_its_corner_t1_is_refused_by_name():
    foam = load(TRIANGLE).foam
    validate(foam)
    corner = int(np.flatnonzero(np.all(foam.pos == (1.0, 0.0), axis=1))[0])
    # w, the film end on the circle (snapped onto it by the loader: the last bit moves)
    w = int(np.argmin(np.hypot(*(foam.pos - (math.cos(0.03), math.sin(0.03))).T)))
    (piece,) = [
        f
        for f in range(foam.n_films)
        if {int(foam.seg_a[foam.film_start[f]]), int(foam.seg_b[foam.film_start[f + 1] - 1])}
        == {corner, w}
        and foam.constraints.film_con[f] >= 0
    ]
    # the circle's piece from the corner to w, the chord of 0.03 radians (below l_min): no
    # corner T1
    length = topology.segment_lengths(foam, [foam.film_start[piece]])[0]
    assert length == pytest.approx(2 * math.sin(0.015), rel=1e-12)
    assert topology.wall_t1_kind(foam, piece) == (None, WHY)


def test_the_remesh_refuses_a_blown_up_segment_by_name_and_leaves_the_foam_as_it_was():
    foam = load(TRIANGLE).foam
    p = int(np.flatnonzero(np.all(foam.pos == (0.7, 0.25), axis=1))[0])
    foam.pos[p] = (1e50, 0.0)
    pos, start = foam.pos.copy(), foam.film_start.copy()
    with pytest.raises(StabilityError) as err:
        topology.remesh(foam, 0.0358, 0.2, 0.08)
    # (vertex 7 of the file joins its two edges into one film: p is inside that film)
    s = int(np.flatnonzero((foam.seg_a == p) | (foam.seg_b == p))[0])
    first = int(np.searchsorted(foam.film_start, s, side="right") - 1)
    assert f"cannot split film {first + 1}: a segment of it is 1e+50 long" in str(err.value)
    assert "blown up" in str(err.value)
    assert np.array_equal(foam.pos, pos) and np.array_equal(foam.film_start, start)


def test_the_split_count_stays_a_count_for_segments_no_split_can_make():
    # eight segments 1e45 long (l_max 0.2): each ceil(l / l_max) cast to int64 was INT_MIN,
    # and eight of them summed to 0, so the bound came out -8; now they are left whole and
    # the first such film named. A NaN length too
    start = np.array([0, 2, 10, 11])
    ln = np.full(11, 0.1)
    ln[2:10] = 1e45
    ln[10] = np.nan
    needs, extra, longest, bad = topology._films_from_lengths(
        start, ln, 0.03, 0.2, np.inf, np.bool_(True)
    )
    assert bad == 1 and extra >= 0 and longest == 8
    ln[2:10] = 0.1
    assert topology._films_from_lengths(start, ln, 0.03, 0.2, np.inf, np.bool_(False))[3] == 2
    ln[10] = 0.5  # (an ordinary split: 3 pieces, 2 new points)
    needs, extra, _, bad = topology._films_from_lengths(
        start, ln, 0.03, 0.2, np.inf, np.bool_(False)
    )
    assert bad == -1 and extra == 2 and list(needs) == [False, False, True]
