"""One copy of each formula, pinned: the kernel's recorded row (Eqs. 6-7 computed inside the
numba step) equals froth.mesh.geometry of the same state, and the one JSON conversion
(froth.jsonio) is the one the library uses."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from froth.kernel import protocols
from froth.mesh import geometry
from froth.mesh.generate import voronoi
from froth.settings import REGISTRY, Settings

TOL = 1e-12
INTEGRATORS = REGISTRY["integrator"].choices if "integrator" in REGISTRY else ("explicit",)


class Rows:
    """A recorder that keeps every row it is given."""

    def __init__(self):
        self.rows: list[dict] = []

    def row(self, values: dict) -> None:
        self.rows.append(dict(values))


@pytest.fixture(scope="module")
def sheared():
    """A small foam relaxed a little and sheared, so that tensions and stresses are uneven."""
    foam, _ = voronoi(16, seed=2, area=0.09)
    s = Settings(progress=False)
    protocols.relax(foam, s, time=0.05)
    protocols.shear(foam, s, 0.05, rate=1.0)
    return foam


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_the_kernels_record_row_is_geometry_of_the_same_state(sheared, integrator):
    """One step recorded at every step: the kernel's row, taken at the start of the step, is
    geometry.stress, geometry.energy and the area error of the state the step started from."""
    foam = sheared.copy()
    before = foam.copy()
    s = Settings(progress=False, record_every=1, dt=1e-5)
    if "integrator" in REGISTRY:
        s.integrator = integrator
    rec = Rows()
    summary = protocols.relax(foam, s, time=1e-5, recorder=rec)
    assert summary.get("splits", 0) == summary.get("merges", 0) == summary.get("t1", 0) == 0, (
        "a topology change before the step: the recorded state is not the one given"
    )
    assert len(rec.rows) >= 2, "the kernel recorded no row of its own (record_every = 1)"
    kernel = rec.rows[0]  # the kernel's row at the start of the only (first) step
    E = float(s.E_hat)
    want = geometry.stress(before, E)
    areas = geometry.bubble_areas(before)
    want.update(
        energy=geometry.energy(before, E),
        area_error=float(np.max(np.abs(areas - before.target_area) / before.target_area)),
    )
    assert kernel["t"] == want["time"] and kernel["strain"] == want["strain"]
    assert kernel["t1"] == len(before.t1_log)
    for key in ("sxx", "syy", "sxy", "sxy_uniform", "gamma_av", "energy", "area_error"):
        assert math.isclose(kernel[key], want[key], rel_tol=TOL, abs_tol=TOL), (
            f"{key}: kernel {kernel[key]!r}, geometry {want[key]!r}"
        )
    assert abs(want["sxy"]) > 1e-3 and abs(want["gamma_av"] - 1.0) > 1e-4  # not a trivial state


def test_the_rows_keys_are_the_record_columns(sheared):
    from froth.record import COLUMNS

    rec = Rows()
    protocols.relax(
        sheared.copy(), Settings(progress=False, record_every=1, dt=1e-5), time=2e-5, recorder=rec
    )
    assert rec.rows and all(tuple(r) == COLUMNS for r in rec.rows)


def test_jsonio_plain_makes_results_strict_json():
    from froth.jsonio import dumps, plain

    value = {
        1: np.float64(0.5),
        "a": np.arange(3),
        "b": (np.int32(2), np.bool_(True)),
        "nan": float("nan"),
        "inf": np.float64("inf"),
        "set": {3, 1, 2},
        "nested": [{"x": np.float32(1.5)}],
        "none": None,
    }
    got = plain(value)
    assert got == {
        "1": 0.5,
        "a": [0, 1, 2],
        "b": [2, True],
        "nan": None,
        "inf": None,
        "set": [1, 2, 3],
        "nested": [{"x": 1.5}],
        "none": None,
    }
    assert type(got["b"][1]) is bool and type(got["a"][0]) is int
    assert json.loads(dumps(value)) == got


def test_the_library_uses_the_one_json_conversion():
    """froth run --json goes through froth.jsonio (session.to_json agrees with it)."""
    from froth.interp import session
    from froth.jsonio import dumps

    result = {"command": "x", "v": np.float64(1.25), "w": [np.nan]}
    assert json.loads(session.to_json(result)) == json.loads(dumps(result))
