"""A plain-numpy version of the kernel's steps: the readable reference for ``froth.kernel.step``
(forward Euler) and ``froth.kernel.rkc`` (Runge-Kutta-Chebyshev).

It computes the same right-hand side (Eqs. 1, 3, 4, 5, 6 as read in docs/physics.md) with
whole-array operations and ``np.bincount`` scatters, in every mode the kernels have: pressure
gas or exact (dense area gradient J, mobility M and a dense solve of K c = r with K = J M J^T),
exchange pairwise or cyclic (the films at each vertex ordered counter-clockwise from the
geometry), strain steady or oscillating. It is used to check the numba kernels
(tests/test_kernel_reference.py) and to measure what numba buys (bench/numba_vs_numpy.py); the
integrators never call it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.polynomial import chebyshev as C

from froth.mesh.foam import Foam
from froth.mesh.geometry import bubble_areas

DRAG_FLOOR = 0.125  # the kernels' (froth.kernel.mobility.DRAG_FLOOR), stated again: a reference


def _scatter(index: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
    return np.bincount(index, weights=values, minlength=n)


def velocities(
    foam: Foam,
    gas_c: np.ndarray | None,
    E_hat: float,
    mu: float,
    lam: float,
    vertex_pressure: bool = True,
    pressures: np.ndarray | None = None,
    p_out: float | None = None,
    vertex_drag: str = "paper",
) -> tuple[np.ndarray, np.ndarray]:
    """(P, 2) point velocities and (S,) tensions of the current state.

    Bubble pressures: ``pressures`` if given (the exact-area multipliers), else the gas
    P_b = gas_c / A_b; with neither (gas_c None) there is no pressure force. ``p_out`` is the
    pressure outside an open foam (default the ambient C_w / A_av of the gas constants).
    ``vertex_drag``: "paper" (Eq. 4, lambda sum l isotropic) or "consistent" (the drag of the
    vertex's half-segments, sum (l/2)(lambda n n^T + mu_t t t^T), mu_t = mu with surfactant and
    0 without, its smaller eigenvalue held at least DRAG_FLOOR lambda sum l)."""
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
    if foam.n_bubbles and (pressures is not None or gas_c is not None):
        pressure = gas_c / bubble_areas(foam) if pressures is None else np.asarray(pressures)
        left, right = foam.film_left[seg_film], foam.film_right[seg_film]
        if p_out is None:
            # = C_w / A_av, the ambient pressure
            p_out = (
                gas_c.sum() / foam.target_area.sum() if gas_c is not None and gas_c.any() else 0.0
            )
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
    if vertex_drag == "consistent":
        # M = sum over the vertex's segments of (l/2)(lam n n^T + mu_t t t^T), t = d / l
        mu_t = mu if E_hat > 0 else 0.0
        tt = d[:, :, None] * d[:, None, :] / ln[:, None, None]  # l t t^T
        nn = ln[:, None, None] * np.eye(2) - tt  # l n n^T
        seg_m = 0.5 * (lam * nn + mu_t * tt)
        M = np.zeros((P, 2, 2))
        np.add.at(M, a, seg_m)
        np.add.at(M, b, seg_m)
        Mv = M[vert]
        e_min = np.linalg.eigvalsh(Mv)[:, 0]
        floor = DRAG_FLOOR * lam * hsum[vert]
        Mv = Mv + np.maximum(floor - e_min, 0.0)[:, None, None] * np.eye(2)
        rhs_v = F[vert] + (Fp[vert] if vertex_pressure else 0.0)
        v[vert] = np.linalg.solve(Mv, rhs_v[:, :, None])[:, :, 0]
    else:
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


def cyclic_order(foam: Foam) -> np.ndarray:
    """(V, 3) the end segments of every free vertex with three films, counter-clockwise.

    Derived from the geometry at each vertex: its three segment ends (found from seg_a and
    seg_b, pointing away from it) taken in any order, and two of them swapped when the
    triangle of their unit directions turns clockwise (three points on a circle are in
    counter-clockwise order exactly when their triangle is counter-clockwise)."""
    d = foam.seg_vectors()
    u = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    ends = [[] for _ in range(foam.n_points)]
    for s in range(foam.n_segments):
        ends[foam.seg_a[s]].append((s, u[s]))
        ends[foam.seg_b[s]].append((s, -u[s]))
    rows = []
    for p in np.flatnonzero(foam.is_vertex & ~foam.fixed):
        if len(ends[p]) != 3:
            continue
        (s1, u1), (s2, u2), (s3, u3) = ends[p]
        e, f = u2 - u1, u3 - u1
        rows.append((s1, s2, s3) if e[0] * f[1] - e[1] * f[0] > 0 else (s1, s3, s2))
    return np.array(rows, np.int64).reshape(-1, 3)


def exchange(foam: Foam, gamma: np.ndarray, D_m: float, mode: str = "pairwise") -> np.ndarray:
    """(S,) dm/dt of Eq. 5. pairwise: D_m sum_{j != i} (gamma_i - gamma_j) at each vertex;
    cyclic (the literal reading): films 1, 2, 3 counter-clockwise at each three-film vertex,
    dm_i/dt = D_m (gamma_i - gamma_k), k = 2, 3, 1."""
    if mode == "cyclic":
        ring = cyclic_order(foam)
        nxt = np.roll(ring, -1, axis=1)
        return D_m * _scatter(ring.ravel(), (gamma[ring] - gamma[nxt]).ravel(), foam.n_segments)
    P = foam.n_points
    a, b = foam.seg_a, foam.seg_b
    va, vb = foam.is_vertex[a], foam.is_vertex[b]
    gsum = _scatter(a[va], gamma[va], P) + _scatter(b[vb], gamma[vb], P)
    gcnt = _scatter(a[va], np.ones(va.sum()), P) + _scatter(b[vb], np.ones(vb.sum()), P)
    rate = np.where(va, gcnt[a] * gamma - gsum[a], 0.0) + np.where(
        vb, gcnt[b] * gamma - gsum[b], 0.0
    )
    return D_m * rate


# ----------------------------------------------------------------------------- exact areas
def area_gradient(foam: Foam) -> np.ndarray:
    """(B, 2P) dense J = dA_b/dx: the shoelace area A_b = 1/2 sum over its loop of
    x_a y_b - x_b y_a differentiated point by point, a segment a -> b with bubble L on its left
    giving dA_L/dp_a = dA_L/dp_b = 1/2 (d_y, -d_x) (and minus that to its right bubble)."""
    d = foam.seg_vectors()
    seg_film = foam.seg_film()
    half = 0.5 * np.stack([d[:, 1], -d[:, 0]], axis=1)
    J = np.zeros((foam.n_bubbles, foam.n_points, 2))
    for side, sign in ((foam.film_left, 1.0), (foam.film_right, -1.0)):
        bub = side[seg_film]
        ok = bub >= 0
        for end in (foam.seg_a, foam.seg_b):
            np.add.at(J, (bub[ok], end[ok]), sign * half[ok])
    return J.reshape(foam.n_bubbles, 2 * foam.n_points)


def mobility(foam: Foam, lam: float, vertex_pressure: bool = True) -> np.ndarray:
    """(2P,) the diagonal M of the pressure response v = M F_P, per coordinate: an interior
    point 1 / (lam h) = 2 / (lam sum l), a vertex 1 / (lam sum l) (0 without vertex pressure),
    a fixed or isolated point 0."""
    d = foam.seg_vectors()
    ln = np.hypot(d[:, 0], d[:, 1])
    hsum = _scatter(foam.seg_a, ln, foam.n_points) + _scatter(foam.seg_b, ln, foam.n_points)
    with np.errstate(divide="ignore"):
        m = np.where(foam.is_vertex, 1.0 if vertex_pressure else 0.0, 2.0) / (lam * hsum)
    m[foam.fixed | (hsum == 0)] = 0.0
    return np.repeat(m, 2)


def solve_k(foam: Foam, lam: float, vertex_pressure: bool, rhs: np.ndarray):
    """c with K c = rhs, K = J M J^T (dense; least squares: on a torus K is singular along
    c = const, which moves nothing), and the (P, 2) displacement M J^T c it gives."""
    J = area_gradient(foam)
    M = mobility(foam, lam, vertex_pressure)
    K = (J * M) @ J.T
    c = np.linalg.lstsq(K, rhs, rcond=None)[0]
    return c, (M * (J.T @ c)).reshape(-1, 2)


def project_areas(
    foam: Foam, lam: float = 1.0, vertex_pressure: bool = True, rtol: float = 1e-13
) -> None:
    """In place: Newton on the area constraints, x += M J^T c with K c = A0 - A, until every
    area is within ``rtol`` of its target (at most 8 rounds, as the kernel)."""
    for _ in range(8):
        err = foam.target_area - bubble_areas(foam)
        if np.max(np.abs(err) / foam.target_area) < rtol:
            return
        _, dx = solve_k(foam, lam, vertex_pressure, err)
        foam.pos = foam.pos + dx


def exact_multipliers(
    foam: Foam, E_hat: float, mu: float, lam: float, vertex_pressure: bool = True, p_out=0.0
) -> np.ndarray:
    """The multipliers of ``pressure exact`` for the state: K p = -J v0, v0 the velocities with
    every bubble pressure zero, so that the areas are stationary to first order."""
    v0, _ = velocities(foam, None, E_hat, mu, lam, vertex_pressure, np.zeros(foam.n_bubbles), p_out)
    J = area_gradient(foam)
    return solve_k(foam, lam, vertex_pressure, -(J @ v0.ravel()))[0]


def gas_implicit_pressures(
    foam: Foam,
    gas_c,
    E_hat: float,
    mu: float,
    lam: float,
    vertex_pressure: bool,
    h: float,
    p_out=0.0,
    vertex_drag: str = "paper",
) -> np.ndarray:
    """The pressures the RKC kernel holds over a first step of size h under ``gas_implicit``
    (pressures.gas_pressures): p* = p0 + dp, (K + E) dp = -dA/dt(p0), p0 = c / A the gas law of
    the start, E = diag(A / (h p0)), K = J M J^T, dA/dt = J v(p0) (dense solve). With the
    consistent vertex drag M is not diagonal: K is taken column by column from the
    velocities' response to each bubble's pressure (they are affine in the pressures)."""
    A = bubble_areas(foam)
    p0 = gas_c / A
    v0, _ = velocities(foam, None, E_hat, mu, lam, vertex_pressure, p0, p_out, vertex_drag)
    J = area_gradient(foam)
    if vertex_drag == "consistent":
        nb = foam.n_bubbles
        base, _ = velocities(foam, None, E_hat, mu, lam, vertex_pressure, np.zeros(nb), 0.0,
                             vertex_drag)  # fmt: skip
        cols = []
        for b in range(nb):
            unit = np.zeros(nb)
            unit[b] = 1.0
            vb, _ = velocities(foam, None, E_hat, mu, lam, vertex_pressure, unit, 0.0,
                               vertex_drag)  # fmt: skip
            cols.append((vb - base).ravel())
        K = J @ np.array(cols).T
    else:
        M = mobility(foam, lam, vertex_pressure)
        K = (J * M) @ J.T
    dp = np.linalg.solve(K + np.diag(A / (h * p0)), -(J @ v0.ravel()))
    return p0 + dp


# ----------------------------------------------------------------------------- strain
def steady(rate: float, t0: float = 0.0):
    """The strain protocol eps(t) = rate (t - t0): t -> (eps, d eps / dt)."""
    return lambda t: (rate * (t - t0), rate)


def oscillation(amp: float, omega: float, t0: float = 0.0):
    """The strain protocol eps(t) = amp sin(omega (t - t0)): t -> (eps, d eps / dt)."""
    return lambda t: (amp * np.sin(omega * (t - t0)), amp * omega * np.cos(omega * (t - t0)))


# ----------------------------------------------------------------------------- forward Euler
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
    pressure: str = "gas",
    exchange_mode: str = "pairwise",
    vertex_drag: str = "paper",
) -> None:
    """One forward-Euler step in place: affine shear increment, then relaxation. With pressure
    exact the step has no pressure force and is then projected onto the areas."""
    gas = gas_c if pressure == "gas" else None
    v, gamma = velocities(foam, gas, E_hat, mu, lam, vertex_pressure, vertex_drag=vertex_drag)
    dm = exchange(foam, gamma, D_m, exchange_mode) * dt if (E_hat > 0 and D_m > 0) else 0.0
    if shear_increment:
        foam.pos[:, 0] += shear_increment * foam.pos[:, 1]
        foam.periods = foam.periods.copy()
        foam.periods[:, 0] += shear_increment * foam.periods[:, 1]
        foam.strain += shear_increment
    foam.pos += dt * v
    foam.seg_mass = foam.seg_mass + dm
    foam.time += dt
    if pressure == "exact" and foam.n_bubbles:
        project_areas(foam, lam, vertex_pressure)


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


class Model(NamedTuple):
    """The model's constants as the oracle's whole-model functions take them: the bubbles'
    gas constants (None: no gas law), Eq. 6's E_hat, Eq. 3's mu, Eq. 1's lambda, Eq. 5's D_m,
    the pressure force at vertices, Eq. 5's reading and the vertex drag."""

    gas_c: np.ndarray | None
    E_hat: float
    mu: float
    lam: float
    D_m: float
    vertex_pressure: bool = True
    exchange_mode: str = "pairwise"
    vertex_drag: str = "paper"


def rhs_of(
    foam: Foam,
    model: Model,
    rate=0.0,
    t0=0.0,
    *,
    strain=None,
    pressures=None,
    p_out=None,
    t_box=None,
):
    """The RKC kernel's right-hand side as a function of (y, t) for ``rkc_step``: y packs the
    positions (P, 2) and the masses (S,) as one vector. The box is foam's box (taken as the
    box at time ``t_box``) sheared by eps(t) - eps(t_box), and the affine velocity is
    d eps/dt (t) y, for the protocol ``strain`` (t -> (eps, d eps/dt), e.g. ``oscillation``;
    default: steady at ``rate`` from t0). t_box defaults to foam.time with a ``strain``, to t0
    without (the box shears at ``rate`` from t0). ``pressures``: bubble pressures held over the
    step (the exact-area multipliers) instead of the gas law."""
    gas_c, E_hat, mu, lam, D_m, vertex_pressure, exchange_mode, vertex_drag = model
    P = foam.n_points
    base = foam.periods.copy() if foam.periods is not None else None
    shear = strain if strain is not None else steady(rate, t0)
    if t_box is None:
        t_box = foam.time if strain is not None else t0
    eps0 = shear(t_box)[0]

    def rhs(y: np.ndarray, t: float) -> np.ndarray:
        f = foam.copy()
        f.pos = y[: 2 * P].reshape(P, 2).copy()
        f.seg_mass = y[2 * P :].copy()
        eps, erate = shear(t)
        if base is not None:
            f.periods = base.copy()
            f.periods[:, 0] += (eps - eps0) * base[:, 1]
        v, gamma = velocities(
            f, gas_c, E_hat, mu, lam, vertex_pressure, pressures, p_out, vertex_drag
        )
        v[:, 0] += erate * f.pos[:, 1]
        dm = (
            exchange(f, gamma, D_m, exchange_mode)
            if (E_hat > 0 and D_m > 0)
            else np.zeros(foam.n_segments)
        )
        return np.concatenate([v.ravel(), dm])

    return rhs


def rkc_foam_step(
    foam: Foam,
    h: float,
    stages: int,
    eps: float,
    model: Model,
    *,
    strain=None,
    pressure: str = "gas",
    p_out=None,
    gas_implicit: bool = False,
) -> Foam:
    """One RKC step of the whole model from foam (a new Foam at foam.time + h). With pressure
    exact: the multipliers of the start state (``exact_multipliers``) held over the stages,
    then the completed step projected onto the areas (``project_areas``). With pressure gas
    and ``gas_implicit``: the pressures of ``gas_implicit_pressures`` held over the stages."""
    gas_c, E_hat, mu, lam, _, vertex_pressure, _, vertex_drag = model
    if p_out is None:  # the ambient C_w / A_av outside an open foam
        p_out = gas_c.sum() / foam.target_area.sum() if gas_c is not None and gas_c.any() else 0.0
    pressures = None
    if pressure == "exact" and foam.n_bubbles:
        pressures = exact_multipliers(foam, E_hat, mu, lam, vertex_pressure, p_out)
    if pressure == "gas" and gas_implicit and foam.n_bubbles:
        pressures = gas_implicit_pressures(
            foam, gas_c, E_hat, mu, lam, vertex_pressure, h, p_out, vertex_drag
        )
    shear = strain if strain is not None else steady(0.0)
    rhs = rhs_of(foam, model, strain=shear, pressures=pressures, p_out=p_out)
    y = rkc_step(rhs, np.concatenate([foam.pos.ravel(), foam.seg_mass]), foam.time, h, stages, eps)
    out = foam.copy()
    P = foam.n_points
    out.pos = y[: 2 * P].reshape(P, 2).copy()
    out.seg_mass = y[2 * P :].copy()
    de = shear(foam.time + h)[0] - shear(foam.time)[0]
    if out.periods is not None:
        out.periods = foam.periods.copy()
        out.periods[:, 0] += de * foam.periods[:, 1]
    out.strain = foam.strain + de
    out.time = foam.time + h
    if pressure == "exact" and out.n_bubbles:
        project_areas(out, lam, vertex_pressure)
    return out
