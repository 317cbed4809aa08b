"""dt and l_max convergence of the pre-yield stress curve (docs/convergence.md). The study itself is
bench/convergence.py (docs/convergence.md has the figures); these tests run it.

The foam (n = 40, seed 3) has no T1 up to strain 0.4: a T1 is a discontinuous topology change
whose timing shifts with dt and l_min, and would make any order meaningless. Each test checks
that precondition first.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parent.parent / "bench" / "convergence.py"


def _bench():
    spec = importlib.util.spec_from_file_location("froth_bench_convergence", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


conv = _bench()


def _no_t1(res: dict, key: str) -> None:
    assert all(not t for t in res[key]), f"T1s in the convergence window: {res[key]}"


def _check_dt(res: dict) -> None:
    _no_t1(res, "t1_during_shear")
    assert res["dt"][0] <= res["auto_dt"] * (1 + 1e-12)  # dt0 no larger than the stable auto step
    (p,) = res["p_richardson_max"]
    # Forward Euler is first order: sigma_h = sigma + C h + O(h^2), so the successive
    # differences halve and p = 1 + O(h). Measured: p = 1.00. The band 0.7 < p < 1.4 allows the
    # O(h) correction and the remeshing events (a split lands on a step boundary, shifting by
    # up to one step), and still separates first order from zeroth (p ~ 0, no convergence)
    # and from second (p ~ 2, which forward Euler cannot give).
    assert 0.7 < p < 1.4, f"observed dt order {p}"
    e = res["error_vs_finest_max"]
    assert e[0] > e[1] > 0


def _check_lmax(res: dict) -> None:
    _no_t1(res, "t1_during_run")
    d = res["diff_successive_max"]
    e = res["error_vs_finest_max"]
    # the error must decrease with l_max: against the finest run, and between successive
    # levels. Measured: successive differences 1.6e-3 then 8.5e-4 (p = 0.92).
    assert e[0] > e[1] > 0
    assert d[0] > d[1] > 0
    # and it converges rather than stalls: halving l_max removes at least a quarter of the
    # difference (p > 0.4; measured 0.92 — first order, see docs/convergence.md)
    (p,) = res["p_richardson_max"]
    assert p > 0.4, f"observed l_max order {p}"


@pytest.fixture(scope="module")
def quick_foam():
    # relaxed for time 2 (the full study relaxes until the speed is below 1e-4, ~14 s)
    foam, _ = conv.relaxed_foam(n=40, seed=3, relax_time=2.0)
    return foam


def test_dt_convergence_is_first_order(quick_foam):
    res = conv.dt_study(quick_foam, strain=0.2)
    _check_dt(res)


def test_lmax_error_decreases(quick_foam):
    res = conv.lmax_study(quick_foam, strain=0.2)
    _check_lmax(res)


def test_orders_helper_on_known_sequences():
    # s_h = 1 + h + h^2 at h = 1/8, 1/16, 1/32: the successive differences are h/2 + 3h^2/4 at
    # h = 1/8 and 1/16, so p = log2((1/16 + 3/256) / (1/32 + 3/1024)) exactly
    hs = [1 / 8, 1 / 16, 1 / 32]
    res = conv.orders([[1 + h + h * h, 5.0] for h in hs])
    expected = math.log2((1 / 16 + 3 / 256) / (1 / 32 + 3 / 1024))
    assert res["p_richardson_max"][0] == pytest.approx(expected, rel=1e-12)
    # an exactly linear error: Richardson gives 1, the error against the finest log2(3)
    res = conv.orders([[1 + h] for h in hs])
    assert res["p_richardson_max"][0] == pytest.approx(1.0, rel=1e-12)
    assert res["p_vs_finest_max"][0] == pytest.approx(math.log2(3), rel=1e-12)


@pytest.mark.slow
def test_full_convergence_study():
    res = conv.study(quick=False)
    assert res["dt_study"]["strain"][-1] == pytest.approx(0.3, rel=1e-9)
    _check_dt(res["dt_study"])
    _check_lmax(res["lmax_study"])
