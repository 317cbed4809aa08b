"""froth.mesh.validate: valid foams pass, and each broken invariant is named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from froth.errors import FrothError
from froth.lang.datafile import load
from froth.mesh import validate
from froth.mesh.generate import honeycomb, voronoi
from froth.mesh.geometry import bubble_areas

DATA = Path(__file__).parent / "data"
VALID = ["bricks.froth", "bricks.fe", "se/100grain.fe", "se/plane.fe"]


@pytest.mark.parametrize("name", VALID)
def test_loaded_foams_are_valid(name):
    validate(load(DATA / name).foam)


def test_a_refined_surface_evolver_foam_is_valid(grain_g5):
    validate(grain_g5)


def test_generated_foams_are_valid():
    validate(voronoi(50, seed=3, area=0.09)[0])
    validate(honeycomb(4, 2, area=0.09, angle=90)[0])


@pytest.fixture(scope="module")
def grain_g5():
    """Surface Evolver's 100-grain foam after 5 of its steps: films of many segments."""
    foam = load(DATA / "se" / "100grain_g5.dmp").foam
    assert np.any(np.diff(foam.film_start) > 2)
    return foam


@pytest.fixture
def grain(grain_g5):
    return grain_g5.copy()


def broken(foam, match: str) -> None:
    with pytest.raises(FrothError, match=match) as info:
        validate(foam)
    assert str(info.value).startswith("invalid foam: ")


def test_a_non_positive_or_non_finite_mass_is_named(grain):
    grain.seg_mass[7] = 0.0
    broken(grain, r"segment 7 has surfactant mass 0\.0")
    grain.seg_mass[7] = np.nan
    broken(grain, r"segment 7 has surfactant mass nan")


def test_a_non_finite_position_is_named(grain):
    grain.pos[11, 1] = np.inf
    broken(grain, r"point 11 has a non-finite position")


def test_a_gap_inside_a_film_is_named(grain):
    f = int(np.flatnonzero(np.diff(grain.film_start) > 2)[0])
    s = int(grain.film_start[f])
    grain.seg_b[s] = grain.seg_a[s]  # the first segment now ends where it starts
    broken(grain, rf"film {f} is not contiguous: segment {s} ends at point")


def test_a_film_used_twice_in_one_direction_is_named():
    foam = honeycomb(2, 2, area=0.09)[0]
    k = 0
    f = int(foam.bubble_film[k])
    foam.bubble_sign[k] = -foam.bubble_sign[k]
    broken(
        foam, rf"film {f} is in [02] bubble loops (forwards|backwards); it must be in exactly one"
    )


def test_film_sides_that_disagree_with_the_loops_are_named():
    foam = honeycomb(2, 2, area=0.09)[0]
    foam.film_left[3] = (foam.film_left[3] + 1) % foam.n_bubbles
    broken(foam, r"film 3 has film_left")


def test_a_loop_that_does_not_meet_itself_is_named():
    foam = honeycomb(2, 2, area=0.09)[0]
    lo = int(foam.bubble_start[1])
    seq = foam.bubble_film[lo : lo + 3].copy()
    sig = foam.bubble_sign[lo : lo + 3].copy()
    foam.bubble_film[lo : lo + 3] = seq[[1, 0, 2]]
    foam.bubble_sign[lo : lo + 3] = sig[[1, 0, 2]]
    broken(foam, r"the loop of bubble 1 does not close: film \d+ ends at point")


def test_a_loop_that_does_not_close_through_its_wraps_is_named():
    foam = honeycomb(2, 2, area=0.09)[0]
    foam.seg_wrap[0, 0] += 1
    broken(foam, r"the loop of bubble \d+ does not close through its wraps")


def test_a_negative_area_is_named():
    foam = honeycomb(2, 2, area=0.09)[0]
    for k in range(1, 20):
        moved = foam.copy()
        moved.pos[0, 0] -= 0.15 * k
        if bubble_areas(moved).min() <= 0:
            break
    else:
        pytest.fail("no displacement turned a bubble inside out")
    broken(moved, r"bubble \d+ has area -?[0-9.e-]+; a bubble's area must be positive")


def test_a_non_positive_target_area_is_named():
    foam = honeycomb(2, 2, area=0.09)[0]
    foam.target_area[2] = -1.0
    broken(foam, r"bubble 2 has target area -1\.0")


def test_wraps_without_a_torus_are_named():
    foam = load(DATA / "bricks.froth").foam
    if foam.periods is not None:
        foam = load(DATA / "se" / "plane.fe").foam
    foam.seg_wrap[0] = (1, 0)
    broken(foam, r"segment 0 wraps but there is no torus")


def test_inconsistent_arrays_are_named():
    foam = honeycomb(2, 2, area=0.09)[0]
    foam.seg_mass = foam.seg_mass[:-1]
    broken(foam, r"seg_mass has shape")
