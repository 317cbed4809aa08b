"""froth.laws: each law against what it must be by its derivation (Eq. 6's free energy and
derivatives, the gas law's), and the compiled law equal to ``.py_func`` on the same numbers
(the kernels call the first, the minimiser and the geometry the second)."""

from __future__ import annotations

import numpy as np
import pytest

from froth import laws

G0, E, M = 1.3, 0.4, 0.07  # a film's gamma_eq, E_hat and surfactant mass
L = np.linspace(0.02, 0.3, 15)  # lengths about the paper's l_min to l_max


def central(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


def test_the_tension_is_the_free_energys_length_derivative():
    # dW/dl at fixed m = gamma (Eq. 6): W = g0 l (1 - E - E ln(m/l)), so dW/dl =
    # g0 (1 - E - E ln(m/l)) + g0 E = g0 (1 - E ln(m/l)). Central differences at h = 1e-6 l:
    # truncation (h^2 W''' ~ 1e-12) and rounding (1e-16 W / h ~ 1e-10) below 1e-8 relative
    W = laws.film_free_energy.py_func
    gamma = laws.tension.py_func(G0, E, np.log(M / L))
    dW = central(lambda x: W(G0, E, M, x), L, 1e-6 * L)
    np.testing.assert_allclose(dW, gamma, rtol=1e-8)


def test_the_film_stiffness_is_the_tensions_length_derivative():
    # d gamma / dl at fixed m = E g0 / l, and d gamma / d ln Gamma = -E g0 (the law is linear
    # in ln Gamma): differences at 1e-6 relative, 1e-8 as above
    def gamma(x):
        return laws.tension.py_func(G0, E, np.log(M / x))

    np.testing.assert_allclose(
        central(gamma, L, 1e-6 * L), laws.film_stiffness.py_func(G0, E, L), rtol=1e-8
    )
    log_c = np.log(M / L)
    slope = central(lambda y: laws.tension.py_func(G0, E, y), log_c, 1e-6)
    np.testing.assert_allclose(slope, laws.tension_slope.py_func(G0, E), rtol=1e-8)


def test_the_linearised_tension_is_first_order():
    # gamma(m (1 + a), l (1 + b)) - gamma(m, l) = tension_change(a, b) + O(a^2 + b^2): at
    # a, b ~ 1e-4 the remainder is E g0 (a^2 + b^2) / 2 ~ 1e-8 of E g0, against a change of
    # ~1e-4: within 1e-3 of the change
    a, b = 1.2e-4, -0.7e-4
    exact = laws.tension.py_func(G0, E, np.log(M * (1 + a) / (L * (1 + b))))
    exact -= laws.tension.py_func(G0, E, np.log(M / L))
    np.testing.assert_allclose(laws.tension_change.py_func(G0, E, a, b), exact, rtol=1e-3)


def test_the_free_energy_change_is_accurate_where_the_difference_is_not():
    # W(l1) - W(l0) term by term equals the plain difference where that is accurate (dl =
    # 0.01 l0: the difference has 1e-14 of W's rounding against a change of 1e-2 W: 1e-11),
    # and keeps its digits at dl = 1e-12 l0, where the plain difference has none left
    W = laws.film_free_energy.py_func
    change = laws.film_free_energy_change.py_func
    dl = 0.01 * L
    np.testing.assert_allclose(
        change(G0, E, M, L, L + dl, dl), W(G0, E, M, L + dl) - W(G0, E, M, L), rtol=1e-11
    )
    tiny = 1e-12 * L
    # the first-order change gamma dl, within 1e-9 (the next term, W'' dl^2 / 2, is 1e-12 of it)
    gamma = laws.tension.py_func(G0, E, np.log(M / L))
    np.testing.assert_allclose(change(G0, E, M, L, L + tiny, tiny), gamma * tiny, rtol=1e-9)


def test_the_gas_stiffness_is_minus_the_pressures_area_derivative():
    A = np.linspace(0.01, 0.2, 10)
    C = 4.5
    dP = central(lambda a: laws.gas_pressure.py_func(C, a), A, 1e-6 * A)
    np.testing.assert_allclose(-dP, laws.gas_stiffness.py_func(C, A), rtol=1e-8)


@pytest.mark.parametrize(
    "law, args",
    [
        (laws.tension, (G0, E, -0.3)),
        (laws.tension_slope, (G0, E)),
        (laws.tension_change, (G0, E, 1e-3, -2e-3)),
        (laws.film_free_energy, (G0, E, M, 0.1)),
        (laws.film_stiffness, (G0, E, 0.1)),
        (laws.film_free_energy_change, (G0, E, M, 0.1, 0.1 + 1e-5, 1e-5)),
        (laws.gas_pressure, (4.5, 0.09)),
        (laws.gas_stiffness, (4.5, 0.09)),
        (laws.curvature_rate, (G0, 1.0, 0.021)),
        (laws.marangoni_rate, (G0, E, 0.1, 0.021)),
        (laws.exchange_rate, (8.0, 3.0, E, 20.0)),
    ],
)
def test_the_compiled_law_is_the_numpy_law(law, args):
    # the same arithmetic in the same order: equal to the last bit for these scalars (the laws'
    # flags allow contracting a * b + c, which may move the last bit: 1 ulp allowed)
    got, want = law(*args), law.py_func(*args)
    assert got == pytest.approx(want, rel=2.3e-16, abs=0.0)


def test_the_rates_are_the_laws_derivatives():
    # the zig-zag mode of a straight film's interior points (Eq. 1): displacements +-d on
    # segments of length l pull each point back by 2 gamma (2 d / l) over a drag lambda h,
    # h = l: rate 4 gamma / (lambda l^2); Eq. 3's surfactant mode is the same with mu for
    # lambda and |d gamma / d ln Gamma| = E g0 for gamma
    gamma, lam, mu, length = 0.9, 1.0, 0.1, 0.021
    d = 1e-9
    assert laws.curvature_rate(gamma, lam, length) == pytest.approx(
        (2 * gamma * (2 * d / length)) / (lam * length) / d, rel=1e-12
    )
    slope = -laws.tension_slope(G0, E)
    assert laws.marangoni_rate(G0, E, mu, length) == pytest.approx(
        laws.curvature_rate(slope, mu, length), rel=1e-12
    )


def test_the_film_stress_is_gamma_l_t_t():
    # Eq. 7's segment term gamma l t t^T: a segment at angle theta of length l and tension
    # gamma gives gamma l (cos^2, sin^2, cos sin); its trace gamma l at every angle and its
    # shear gamma l / 2 at 45 degrees, to rounding (1e-14 relative)
    gamma, length = 0.8, 0.13
    for theta in np.linspace(0.0, np.pi, 7):
        dx, dy = length * np.cos(theta), length * np.sin(theta)
        sxx, syy, sxy = laws.film_stress(gamma, dx, dy, length)
        assert sxx + syy == pytest.approx(gamma * length, rel=1e-14)
        assert sxy == pytest.approx(gamma * length * np.cos(theta) * np.sin(theta), abs=1e-15)
    sxx, syy, sxy = laws.film_stress(gamma, 1.0, 1.0, np.sqrt(2.0))
    assert sxy == pytest.approx(gamma * np.sqrt(2.0) / 2, rel=1e-14)
