"""A plain-numpy version of one kernel step: the readable reference for ``froth.kernel.step``.

It computes the same forward-Euler step (gas pressure, Eqs. 1, 3, 4, 5, 6 as read in
docs/physics.md) with whole-array operations and ``np.bincount`` scatters. It is used to check
the numba kernel (tests/test_kernel_reference.py) and to measure what numba buys
(bench/numba_vs_numpy.py); the integrator never calls it.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev as C

from froth.mesh.foam import Foam
from froth.mesh.geometry import bubble_areas


def _scatter(index: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
    return np.bincount(index, weights=values, minlength=n)


def velocities(
    foam: Foam,
    gas_c: np.ndarray,
    E_hat: float,
    mu: float,
    lam: float,
    vertex_pressure: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """(P, 2) point velocities and (S,) tensions of the current state (gas pressure)."""
    P = foam.n_points
    a, b = foam.seg_a, foam.seg_b
    d = foam.seg_vectors()
    ln = np.hypot(d[:, 0], d[:, 1])
    seg_film = foam.seg_film()
    gamma0 = foam.film_tension[seg_film]
    gamma = gamma0 * (1.0 - E_hat * np.log(foam.seg_mass / ln)) if E_hat > 0 else gamma0.copy()
    u = d / ln[:, None]
    pull = gamma[:, None] * u
    F = np.stack([_scatter(a, pull[:, k], P) - _scatter(b, pull[:, k], P) for k in (0, 1)], axis=1)
    chord = np.stack([_scatter(a, d[:, k], P) + _scatter(b, d[:, k], P) for k in (0, 1)], axis=1)
    hsum = _scatter(a, ln, P) + _scatter(b, ln, P)
    tg = _scatter(a, gamma, P) - _scatter(b, gamma, P)
    # pressure force: 0.5 (P_left - P_right) rot_cw(d) on both ends of each segment
    if foam.n_bubbles:
        pressure = gas_c / bubble_areas(foam)
        left, right = foam.film_left[seg_film], foam.film_right[seg_film]
        p_out = gas_c.sum() / foam.target_area.sum()  # = C_w / A_av, the ambient pressure
        pl = np.where(left >= 0, pressure[np.maximum(left, 0)], p_out)
        pr = np.where(right >= 0, pressure[np.maximum(right, 0)], p_out)
        c = 0.5 * (pl - pr)
        fp_seg = np.stack([c * d[:, 1], -c * d[:, 0]], axis=1)
        Fp = np.stack(
            [_scatter(a, fp_seg[:, k], P) + _scatter(b, fp_seg[:, k], P) for k in (0, 1)], axis=1
        )
    else:
        Fp = np.zeros((P, 2))
    v = np.zeros((P, 2))
    vert = foam.is_vertex & ~foam.fixed & (hsum > 0)
    inner = ~foam.is_vertex & ~foam.fixed & (hsum > 0)
    mob_v = 1.0 / (lam * hsum[vert])
    v[vert] = F[vert] * mob_v[:, None]
    if vertex_pressure:
        v[vert] += Fp[vert] * mob_v[:, None]
    h = 0.5 * hsum[inner]
    t = chord[inner] / np.hypot(chord[inner, 0], chord[inner, 1])[:, None]
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)
    fn = np.sum(F[inner] * n, axis=1)
    v[inner] = n * (fn / (lam * h))[:, None] + Fp[inner] * (2.0 / (lam * hsum[inner]))[:, None]
    if E_hat > 0:
        v[inner] += t * (tg[inner] / (mu * h))[:, None]
    return v, gamma


def exchange(foam: Foam, gamma: np.ndarray, D_m: float) -> np.ndarray:
    """(S,) dm/dt of Eq. 5 read pairwise: D_m sum_{j != i} (gamma_i - gamma_j) at each vertex."""
    P = foam.n_points
    a, b = foam.seg_a, foam.seg_b
    va, vb = foam.is_vertex[a], foam.is_vertex[b]
    gsum = _scatter(a[va], gamma[va], P) + _scatter(b[vb], gamma[vb], P)
    gcnt = _scatter(a[va], np.ones(va.sum()), P) + _scatter(b[vb], np.ones(vb.sum()), P)
    rate = np.where(va, gcnt[a] * gamma - gsum[a], 0.0) + np.where(
        vb, gcnt[b] * gamma - gsum[b], 0.0
    )
    return D_m * rate


def step(
    foam: Foam,
    gas_c: np.ndarray,
    dt: float,
    E_hat: float = 1.0,
    mu: float = 1.0,
    lam: float = 1.0,
    D_m: float = 0.0,
    vertex_pressure: bool = True,
    shear_increment: float = 0.0,
) -> None:
    """One forward-Euler step in place: affine shear increment, then relaxation."""
    v, gamma = velocities(foam, gas_c, E_hat, mu, lam, vertex_pressure)
    dm = exchange(foam, gamma, D_m) * dt if (E_hat > 0 and D_m > 0) else 0.0
    if shear_increment:
        foam.pos[:, 0] += shear_increment * foam.pos[:, 1]
        foam.periods = foam.periods.copy()
        foam.periods[:, 0] += shear_increment * foam.periods[:, 1]
        foam.strain += shear_increment
    foam.pos += dt * v
    foam.seg_mass = foam.seg_mass + dm
    foam.time += dt


# ----------------------------------------------------------------------------- RKC
def rkc_coefficients(s: int, eps: float) -> list[tuple[float, float, float, float, float]]:
    """Per stage j = 2..s of an s-stage second-order RKC step (Sommeijer, Shampine & Verwer
    1998) with damping eps: (mu_j, nu_j, mus_j, a_{j-1}, c_{j-1}), where
    Y_j = (1 - mu - nu) Y_0 + mu Y_{j-1} + nu Y_{j-2} + h mus (F(Y_{j-1}) - a_{j-1} F(Y_0)) and
    c_{j-1} is the time fraction of Y_{j-1}; index 0 holds stage 1's (w1 b1, ...). Built from
    the Chebyshev polynomials directly (not the kernel's running recurrences)."""
    w0 = 1.0 + eps / s**2
    Ts = C.Chebyshev.basis(s)
    w1 = Ts.deriv(1)(w0) / Ts.deriv(2)(w0)

    def b(j: int) -> float:
        j = max(j, 2)
        T = C.Chebyshev.basis(j)
        return T.deriv(2)(w0) / T.deriv(1)(w0) ** 2

    def T(j: int) -> float:
        return C.Chebyshev.basis(j)(w0)

    out = [(w1 * b(1), 0.0, 0.0, 0.0, 0.0)]
    c = [0.0, w1 * b(1)]  # stage time fractions c_0, c_1
    for j in range(2, s + 1):
        mu = 2.0 * w0 * b(j) / b(j - 1)
        nu = -b(j) / b(j - 2)
        mus = 2.0 * w1 * b(j) / b(j - 1)
        a_prev = 1.0 - b(j - 1) * T(j - 1)
        out.append((mu, nu, mus, a_prev, c[j - 1]))
        c.append(mu * c[j - 1] + nu * c[j - 2] + mus * (1.0 - a_prev))
    return out


def rkc_step(rhs, y0: np.ndarray, t: float, h: float, s: int, eps: float) -> np.ndarray:
    """One s-stage RKC step of dy/dt = rhs(y, t) from y0 (any shape), in plain numpy."""
    coef = rkc_coefficients(s, eps)
    f0 = rhs(y0, t)
    prev2, prev1 = y0, y0 + h * coef[0][0] * f0
    for j in range(2, s + 1):
        mu, nu, mus, a_prev, c_prev = coef[j - 1]
        fj = rhs(prev1, t + c_prev * h)
        y = (1.0 - mu - nu) * y0 + mu * prev1 + nu * prev2 + h * mus * (fj - a_prev * f0)
        prev2, prev1 = prev1, y
    return prev1


def rhs_of(foam: Foam, gas_c, E_hat, mu, lam, D_m, vertex_pressure=True, rate=0.0, t0=0.0):
    """The RKC kernel's right-hand side as a function of (y, t) for ``rkc_step``: y packs the
    positions (P, 2) and the masses (S,) as one vector; the box shears at ``rate`` from t0."""
    P = foam.n_points
    base = foam.periods.copy() if foam.periods is not None else None

    def rhs(y: np.ndarray, t: float) -> np.ndarray:
        f = foam.copy()
        f.pos = y[: 2 * P].reshape(P, 2).copy()
        f.seg_mass = y[2 * P :].copy()
        if base is not None:
            f.periods = base.copy()
            f.periods[:, 0] += rate * (t - t0) * base[:, 1]
        v, gamma = velocities(f, gas_c, E_hat, mu, lam, vertex_pressure)
        v[:, 0] += rate * f.pos[:, 1]
        dm = exchange(f, gamma, D_m) if (E_hat > 0 and D_m > 0) else np.zeros(foam.n_segments)
        return np.concatenate([v.ravel(), dm])

    return rhs
