"""The Runge-Kutta-Chebyshev method alone (froth.kernel.chebyshev), against the closed forms
of Verwer's rkc.f (Sommeijer, Shampine & Verwer 1998), computed here from numpy's Chebyshev
polynomials: the damped coefficients, the stability polynomial's order and interval, and the
stage count. (The step on a foam is checked against a numpy RKC step in
tests/test_kernel_reference.py.)"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import chebyshev as C

from froth.kernel import chebyshev

STAGES = range(2, 41)


def t_and_derivatives(s: int, x: float) -> tuple[float, float, float]:
    """T_s(x), T_s'(x), T_s''(x) from numpy's Chebyshev series."""
    coef = np.zeros(s + 1)
    coef[s] = 1.0
    return C.chebval(x, coef), C.chebval(x, C.chebder(coef)), C.chebval(x, C.chebder(coef, 2))


def stability_polynomial(s: int):
    """rkc.f's R_s(z) = a_s + b_s T_s(w0 + w1 z), b_s = T_s''(w0) / T_s'(w0)^2, a_s = 1 - b_s
    T_s(w0), with the kernel's w0, w1."""
    w0, w1 = chebyshev.damped(s)
    t, dt, ddt = t_and_derivatives(s, w0)
    b = ddt / dt**2
    a = 1.0 - b * t
    coef = np.zeros(s + 1)
    coef[s] = 1.0
    return lambda z: a + b * C.chebval(w0 + w1 * z, coef), w0, w1


@pytest.mark.parametrize("s", STAGES)
def test_damped_coefficients_are_rkc_f_closed_forms(s):
    # w0 = 1 + eps / s^2 and w1 = T_s'(w0) / T_s''(w0) (rkc.f); the kernel's sinh/cosh form
    # against numpy's polynomial derivatives: 1e-10 relative (the closed form loses a few
    # digits to the cancellation in w0^2 - 1 at s = 40, where w0 - 1 = 6e-4)
    w0, w1 = chebyshev.damped(s)
    assert w0 == 1.0 + chebyshev.EPS_DAMP / s**2
    _, dt, ddt = t_and_derivatives(s, w0)
    assert w1 == pytest.approx(dt / ddt, rel=1e-10)


@pytest.mark.parametrize("s", STAGES)
def test_stability_polynomial_is_second_order_and_stable_on_the_interval(s):
    R, w0, w1 = stability_polynomial(s)
    # second order: R(z) = 1 + z + z^2/2 + O(z^3); by finite differences at 1e-4 / w1 (the
    # polynomial's scale), R'(0) and R''(0) within 1e-6
    d = 1e-4
    r1 = (R(d) - R(-d)) / (2 * d)
    r2 = (R(d) - 2 * R(0.0) + R(-d)) / d**2
    assert R(0.0) == pytest.approx(1.0, abs=1e-13)
    assert r1 == pytest.approx(1.0, abs=1e-6)
    assert r2 == pytest.approx(1.0, abs=1e-4 * max(1.0, s * s * 1e-2))
    # |R| <= 1 over [-beta, 0] (2,000 points; 1e-12 for rounding). (The damping keeps |R|
    # below 1 a little beyond -beta too: the kernel takes the interval where T_s's argument
    # stays in [-1, 1], the bound |a| + |b| holds there, not the last z with |R| <= 1.)
    beta = chebyshev.stability_length(s)
    z = -np.linspace(0.0, beta, 2000)
    assert np.max(np.abs(R(z))) <= 1.0 + 1e-12
    # the interval's end is where the argument reaches -1
    assert w0 + w1 * (-beta) == pytest.approx(-1.0, abs=1e-12)


def test_stability_interval_grows_as_s_squared():
    # beta(s) / s^2 -> 2 (1 + w0) / (s^2 w1) -> (2 - 4 eps / 3) at eps -> 0; with eps = 1 the
    # measured limit is 0.59 (the kernel's docstring): within 1% at s = 40 and 200
    ratio = [chebyshev.stability_length(s) / s**2 for s in (40, 200)]
    assert ratio[0] == pytest.approx(0.59, rel=0.01)
    assert ratio[1] == pytest.approx(0.59, rel=0.01)
    # and the uniform bound stages_for starts from holds at every s: beta(s) >= 0.58 (s - 1)^2
    assert all(chebyshev.stability_length(s) >= 0.58 * (s - 1) ** 2 for s in range(2, 401))


@pytest.mark.parametrize("s", range(2, 60))
def test_stage_count_is_the_fewest_whose_interval_holds_h_rho(s):
    beta = chebyshev.stability_length(s)
    assert chebyshev.stages_for(beta, 1.0) == s
    assert chebyshev.stages_for(1.000001 * beta, 1.0) == s + 1
    assert chebyshev.stages_for(0.5, 1.0) == 2  # (at least 2 stages)
