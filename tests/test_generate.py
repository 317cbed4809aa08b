"""The foam generators: periodic Voronoi (with Lloyd smoothing to a mu2 target) and honeycomb."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Voronoi

from froth.errors import FrothError
from froth.mesh.foam import Foam
from froth.mesh.generate import MU2_TOL, honeycomb, voronoi, voronoi_from_points
from froth.mesh.geometry import bubble_areas, film_lengths, mu2, seg_lengths, vertex_angles

# Poisson-Voronoi cells in the plane: variance of the area / mean area^2 (Weaire et al. 1986;
# Kiang's gamma fit gives 2/7 ~ 0.286, the numerical value is 0.2802).
POISSON_VORONOI_MU2 = 0.2802


def check_dry_torus(foam: Foam) -> None:
    """The invariants every generated foam must satisfy (exact integer checks, area to 1e-9)."""
    a, b = foam.film_vertices()
    degree = np.bincount(np.concatenate([a, b]), minlength=foam.n_points)
    assert np.all(degree == 3)  # dry foam: three films at every vertex
    assert foam.n_points == foam.n_vertices  # no interior points: one segment per film
    assert np.array_equal(foam.film_start, np.arange(foam.n_films + 1))
    assert foam.euler == 0  # V - E + F on a torus
    assert np.all(foam.film_left >= 0) and np.all(foam.film_right >= 0)
    # each film appears exactly twice among the bubble loops, once in each direction
    plus = np.bincount(foam.bubble_film[foam.bubble_sign > 0], minlength=foam.n_films)
    minus = np.bincount(foam.bubble_film[foam.bubble_sign < 0], minlength=foam.n_films)
    assert np.all(plus == 1) and np.all(minus == 1)
    areas = bubble_areas(foam)
    assert np.all(areas > 0)  # counter-clockwise loops
    # rounding in the shoelace sums is ~1e-16 per term; 1e-9 leaves a wide margin
    assert abs(areas.sum() - foam.box_area) <= 1e-9 * foam.box_area
    # surfactant mass = length (Gamma = 1), to rounding
    np.testing.assert_allclose(foam.seg_mass, seg_lengths(foam), rtol=1e-14)
    assert np.all(foam.film_tension == 1.0)
    assert np.all(seg_lengths(foam) > 0)


# ------------------------------------------------------------------------------ voronoi
@pytest.mark.parametrize("n", [2, 3, 5, 12, 60, 250])
@pytest.mark.parametrize("seed", range(6))
def test_voronoi_invariants(n, seed):
    foam, report = voronoi(n, seed=seed)
    check_dry_torus(foam)
    assert foam.n_bubbles == n and foam.n_vertices == 2 * n and foam.n_films == 3 * n
    assert report["n"] == n and report["seed"] == seed and report["lloyd_steps"] == 0
    # vertices are the circumcentres wrapped into the box
    assert np.all(foam.pos >= 0.0) and np.all(foam.pos <= 1.0)


@pytest.mark.parametrize("seed", range(4))
def test_voronoi_invariants_after_lloyd(seed):
    foam, _ = voronoi(80, seed=seed, lloyd=5)
    check_dry_torus(foam)


def test_poisson_voronoi_mu2():
    # 20 independent foams of 500 cells: one foam's mu2 has a standard deviation of about
    # 0.026 (measured over 200 seeds), so the mean of 20 has a standard error of ~0.006;
    # allow three standard errors. Finite n and the fixed mean area bias it by < 0.001.
    values = [voronoi(500, seed=seed)[1]["mu2"] for seed in range(20)]
    assert values[0] == pytest.approx(voronoi(500, seed=0, lloyd=1)[1]["mu2_unsmoothed"], abs=1e-12)
    assert abs(np.mean(values) - POISSON_VORONOI_MU2) < 0.018


def test_report_mu2_is_the_foams():
    foam, report = voronoi(200, seed=4, lloyd=1)
    assert report["mu2"] == pytest.approx(mu2(bubble_areas(foam)), abs=1e-15)


@pytest.mark.parametrize("seed", range(4))
def test_lloyd_lowers_mu2(seed):
    # Lloyd smoothing is not guaranteed to lower the area variance at every step, but from a
    # Poisson start it does so strictly in practice: check the first 8 steps.
    values = [voronoi(100, seed=seed, lloyd=k)[1]["mu2"] for k in range(9)]
    assert np.all(np.diff(values) < 0), values
    assert values[-1] < 0.05  # 8 steps take mu2 from ~0.28 to a few per cent


@pytest.mark.parametrize(
    "n, area, target, seed",
    [(320, 0.09, 0.22, 0), (320, 0.09, 0.22, 1), (100, 0.03, 0.11, 0), (100, 0.03, 0.11, 1)],
)
def test_mu2_target(n, area, target, seed):
    # the paper's foams: n = 320, A_av = 0.09, mu2 = 0.22 and n = 100, A_av = 0.03, mu2 = 0.11
    foam, report = voronoi(n, seed=seed, area=area, mu2=target)
    check_dry_torus(foam)
    assert abs(report["mu2"] - target) <= 0.002
    assert abs(report["mu2"] - target) <= MU2_TOL + 1e-12  # the documented tolerance
    assert report["mu2"] == pytest.approx(mu2(bubble_areas(foam)), abs=1e-15)
    assert 0.0 <= report["alpha"] < 1.0 and report["lloyd_steps"] >= 0


def test_mu2_target_replays_as_lloyd_steps():
    # a target equal to the mu2 after 3 full steps is met by exactly those steps (alpha = 0),
    # giving the very foam `lloyd 3` gives
    _, free = voronoi(100, seed=2, lloyd=3)
    foam, report = voronoi(100, seed=2, mu2=free["mu2"])
    assert report["lloyd_steps"] == 3 and report["alpha"] == 0.0
    assert foam.same_as(voronoi(100, seed=2, lloyd=3)[0])


def test_mu2_target_above_unsmoothed_is_an_error():
    _, report = voronoi(100, seed=0)
    with pytest.raises(FrothError, match="can only lower mu2"):
        voronoi(100, seed=0, mu2=report["mu2"] + 0.05)
    # seed 6's unsmoothed n = 320 foam has mu2 = 0.200 < 0.22: the hint names a seed that works
    with pytest.raises(FrothError, match="0.2003") as err:
        voronoi(320, seed=6, mu2=0.22)
    assert err.value.hint.startswith("seed 7 reaches it")
    assert voronoi(320, seed=7, mu2=0.22)[1]["mu2"] == pytest.approx(0.22, abs=MU2_TOL)


@pytest.mark.parametrize("n, area", [(320, 0.09), (100, 0.03), (50, None)])
def test_mean_area(n, area):
    foam, report = voronoi(n, seed=7, area=area, mu2=0.22 if n == 320 else None)
    expected = 1.0 / n if area is None else area
    # the box is sqrt(n A) square; areas sum to the box area to rounding
    assert report["area"] == pytest.approx(expected, rel=1e-14)
    assert foam.box_area == pytest.approx(n * expected, rel=1e-14)
    assert bubble_areas(foam).mean() == pytest.approx(expected, rel=1e-9)
    side = math.sqrt(n * expected)
    assert np.allclose(foam.periods, [[side, 0.0], [0.0, side]], rtol=1e-15, atol=0)


def test_rectangular_box():
    foam, report = voronoi(60, seed=1, box=(3.0, 1.0))
    check_dry_torus(foam)
    assert foam.box_area == pytest.approx(3.0, rel=1e-15) and report["area"] == pytest.approx(
        0.05, rel=1e-15
    )


def test_same_seed_same_foam():
    a, ra = voronoi(150, seed=11, mu2=0.2)
    b, rb = voronoi(150, seed=11, mu2=0.2)
    assert a.same_as(b) and ra == rb
    for name in ("pos", "seg_a", "seg_b", "seg_wrap", "seg_mass", "bubble_film", "bubble_sign"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes()
    assert not a.same_as(voronoi(150, seed=12, mu2=0.2)[0])


FINGERPRINT = """
import hashlib
from froth.mesh.generate import honeycomb, voronoi
digest = hashlib.sha256()
for foam in (voronoi(120, seed=5, mu2=0.15)[0], honeycomb(6, 4, angle=90)[0]):
    for name in foam.__dataclass_fields__:
        value = getattr(foam, name)
        if hasattr(value, "tobytes"):
            digest.update(value.tobytes())
print(digest.hexdigest())
"""


@pytest.mark.integration
def test_same_foam_in_another_process():
    # nothing may depend on string hashing or set order: different PYTHONHASHSEEDs agree
    digests = set()
    for hash_seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        out = subprocess.run(
            [sys.executable, "-c", FINGERPRINT], env=env, capture_output=True, text=True, check=True
        )
        digests.add(out.stdout.strip())
    assert len(digests) == 1


def test_near_cocircular_points():
    # a square grid is fully degenerate (four cells at every vertex); jittered by 1e-9 it
    # must still give a valid foam, with very short films where the grid had 4-fold vertices
    grid = (np.stack(np.meshgrid(np.arange(6), np.arange(6)), axis=-1).reshape(-1, 2) + 0.5) / 6
    jitter = 1e-9 * np.random.default_rng(0).standard_normal(grid.shape)
    foam = voronoi_from_points(grid + jitter, 1.0)
    check_dry_torus(foam)
    short = film_lengths(foam) < 1e-6
    assert short.sum() == 36  # one tiny film per grid vertex, the others ~1/6 long
    assert np.all(film_lengths(foam)[~short] > 0.1)
    with pytest.raises(FrothError, match="degenerate"):
        voronoi_from_points(grid, 1.0)


def reference_cell_areas(points: np.ndarray, side: float) -> np.ndarray:
    """Cell areas from scipy's (float-based) Voronoi of 5 x 5 periodic images: an independent
    reference for the combinatorial construction."""
    offsets = np.array([(i, j) for i in range(-2, 3) for j in range(-2, 3)])
    images = (points[None, :, :] + side * offsets[:, None, :]).reshape(-1, 2)
    vor = Voronoi(images)
    central = int(np.flatnonzero((offsets == 0).all(axis=1))[0]) * len(points)
    areas = []
    for k in range(len(points)):
        region = vor.regions[vor.point_region[central + k]]
        assert -1 not in region
        areas.append(ConvexHull(vor.vertices[region]).volume)
    return np.array(areas)


@pytest.mark.parametrize("seed", range(3))
def test_voronoi_areas_match_scipy(seed):
    # same generators, areas from scipy.spatial.Voronoi: agreement to rounding (1e-12 rel)
    # checks positions, wraps and loops together
    foam, _ = voronoi(40, seed=seed)
    points = np.random.default_rng(seed).random((40, 2))
    np.testing.assert_allclose(bubble_areas(foam), reference_cell_areas(points, 1.0), rtol=1e-12)


def test_clustered_points_enlarge_the_margin():
    # 20 generators packed in a corner of the unit box leave huge cells, whose circumdiscs
    # reach past the first image margin: the margin must grow until the triangulation is proven
    points = np.random.default_rng(0).random((20, 2)) * 0.1
    foam = voronoi_from_points(points, 1.0)
    check_dry_torus(foam)
    np.testing.assert_allclose(bubble_areas(foam), reference_cell_areas(points, 1.0), rtol=1e-9)


def test_voronoi_of_a_triangular_lattice_is_the_honeycomb():
    # cross-check the Delaunay-based topology against the exact honeycomb construction
    hc, report = honeycomb(4, 6)
    s, h = report["side"], math.sqrt(3) * report["side"] / 2
    i, j = np.meshgrid(np.arange(4), np.arange(6), indexing="ij")
    centres = np.stack([1.5 * s * i, h * (2 * j + i % 2)], axis=-1).reshape(-1, 2) + 0.01
    foam = voronoi_from_points(centres, report["box"])
    check_dry_torus(foam)
    np.testing.assert_allclose(film_lengths(foam), s, rtol=1e-12)
    np.testing.assert_allclose(bubble_areas(foam), report["area"], rtol=1e-12)
    np.testing.assert_allclose(np.array(vertex_angles(foam)), 120.0, atol=1e-9)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"n": 1}, "at least 2"),
        ({"n": 10, "lloyd": 2, "mu2": 0.1}, "not both"),
        ({"n": 10, "lloyd": -1}, "whole number"),
        ({"n": 10, "area": -1.0}, "positive"),
        ({"n": 10, "mu2": 0.0}, "positive"),
        ({"n": 10, "area": 0.5, "box": 1.0}, "does not match"),
        ({"n": 2.5}, "integer"),
    ],
)
def test_voronoi_errors(kwargs, message):
    with pytest.raises(FrothError, match=message):
        voronoi(**kwargs)


def test_coincident_points_are_an_error():
    points = np.random.default_rng(0).random((10, 2))
    points[3] = points[5] + [1.0, 0.0]  # the same point one period away
    with pytest.raises(FrothError, match="points 3 and 5 coincide"):
        voronoi_from_points(points, 1.0)
    with pytest.raises(FrothError, match="box must be"):
        voronoi_from_points(points, (1.0, 2.0, 3.0))


def test_lloyd_to_a_degenerate_lattice_is_a_clear_error():
    # two generators converge to a square lattice (four-fold vertices) under Lloyd smoothing
    with pytest.raises(FrothError, match="Lloyd step"):
        voronoi(2, seed=0, lloyd=50)


# ------------------------------------------------------------------------------ honeycomb
@pytest.mark.parametrize(
    "nx, ny, area, angle",
    [
        (4, 3, None, 0.0),
        (6, 5, 0.09, 0.0),
        (2, 2, 1.0, 60.0),
        (3, 4, None, 90.0),
        (5, 6, 0.03, 30.0),
        (4, 4, 2.0, -30.0),
        (8, 8, 0.01, 150.0),
    ],
)
def test_honeycomb(nx, ny, area, angle):
    foam, report = honeycomb(nx, ny, area=area, angle=angle)
    check_dry_torus(foam)
    a = 1.0 / (nx * ny) if area is None else area
    s = report["side"]
    assert foam.n_bubbles == nx * ny
    assert a == pytest.approx(1.5 * math.sqrt(3.0) * s**2, rel=1e-15)
    # exact integer construction: only the rounding of coordinates ~ 1e-16 s remains
    assert np.all(np.abs(film_lengths(foam) - s) <= 1e-12 * s)
    assert np.all(np.abs(np.array(vertex_angles(foam)) - 120.0) <= 1e-9)
    assert np.all(np.abs(bubble_areas(foam) - a) <= 1e-12 * a)
    assert report["mu2"] < 1e-24 and report["nx"] == nx and report["ny"] == ny
    assert foam.box_area == pytest.approx(nx * ny * a, rel=1e-14)


def film_directions(foam: Foam) -> np.ndarray:
    """(F,) film directions in degrees modulo 180."""
    d = foam.seg_vectors()
    return np.round(np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 180.0, 9) % 180.0


def test_honeycomb_orientation():
    flat, report = honeycomb(4, 4, angle=0)
    assert report["orientation"] == "flat"
    assert sorted(set(film_directions(flat))) == [0.0, 60.0, 120.0]  # a family along x
    pointy, report = honeycomb(4, 4, angle=90)
    assert report["orientation"] == "pointy"
    assert sorted(set(film_directions(pointy))) == [30.0, 90.0, 150.0]  # a family along y
    # rotations by 60 degrees are symmetries of the lattice: the same foam
    assert honeycomb(4, 4, angle=30)[0].same_as(pointy)
    assert honeycomb(4, 4, angle=60)[0].same_as(flat)


@pytest.mark.parametrize(
    "args, kwargs, message",
    [
        ((4, 4), {"angle": 45.0}, "multiples of 30"),
        ((4, 4), {"angle": 10.0}, "allowed angles"),
        ((3, 4), {"angle": 0.0}, "nx must be even"),
        ((4, 3), {"angle": 90.0}, "ny must be even"),
        ((0, 4), {}, "positive whole number"),
        ((4, 4), {"area": 0.0}, "positive"),
    ],
)
def test_honeycomb_errors(args, kwargs, message):
    with pytest.raises(FrothError, match=message):
        honeycomb(*args, **kwargs)
