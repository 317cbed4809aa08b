"""Equilibrium by minimisation (froth.kernel.minimize): derivatives, moduli, Plateau and Laplace."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

from froth.errors import FrothInterrupted
from froth.kernel import minimize, protocols, topology
from froth.mesh import geometry
from froth.mesh.generate import honeycomb, voronoi
from froth.settings import Settings

HONEYCOMB_G = 0.5 * math.sqrt(math.sqrt(3.0) / 2.0)  # docs/physics.md: 0.465302...
EPS = 0.004  # the quasi-static strain


def settle(foam, s, tol=1e-10, counts=None):
    """froth.kernel.protocols.settle: equilibrate, fixing the mesh when it asks."""
    return protocols.settle(foam, s, tol, counts=counts, max_rounds=200)


def shear_affinely(foam, eps):
    F = np.array([[1.0, eps], [0.0, 1.0]])
    foam.pos = foam.pos @ F.T
    foam.periods = foam.periods @ F.T
    foam.strain += eps


def honeycomb_modulus(s):
    foam, _ = honeycomb(2, 2, area=0.09)
    topology.remesh(foam, s.l_min, s.l_max, protocols.CURVE_FACTOR * s.l_min)
    r0 = settle(foam, s)
    assert r0["status"] == "converged"
    before = geometry.stress(foam, s.E_hat)["sxy"]
    shear_affinely(foam, EPS)
    r = settle(foam, s)
    assert r["status"] == "converged" and r["residual"] < 1e-10
    return (geometry.stress(foam, s.E_hat)["sxy"] - before) / EPS, foam, r


# --------------------------------------------------------------- derivatives
CASES = [(0.0, 0.0), (0.5, 0.0), (0.7, "auto")]  # (E_hat, D_m): plain, per-segment mass, uniform


@pytest.fixture(scope="module")
def rough_foam():
    """A small Voronoi foam with interior points, jittered, with uneven surfactant masses."""
    foam, _ = voronoi(8, seed=2, area=0.03)
    topology.remesh(foam, 0.01, 0.04, 0.022)
    rng = np.random.default_rng(0)
    foam.pos = foam.pos + rng.normal(0.0, 0.002, foam.pos.shape)
    foam.seg_mass = foam.seg_mass * rng.uniform(0.8, 1.2, foam.n_segments)
    return foam


def _setup(foam, E, Dm, pressure, rng):
    s = Settings(E_hat=E, D_m=Dm, pressure=pressure)
    m = minimize._Model(foam, s, ())
    st = minimize._State(m, foam.pos.copy())
    minimize._multipliers(m, st)
    if pressure == "exact":
        # arbitrary multipliers: the Lagrangian W - sum lam (A - A0) is tested, not a KKT point
        st.lam = rng.normal(0.0, 30.0, m.B)
        st.area_w = -st.lam
        st.g = st.gW - m.area_force(st.d, st.lam)
    return m, st


def _merit(m, lam, x):
    t = minimize._State(m, x)
    W = m.film_energy(t.l)
    if m.pressure == "gas":
        return W - np.sum(m.gas_c * np.log(t.A)) + m.p_out * np.sum(t.A)
    return W - np.sum(lam * (t.A - m.target))


def _grad(m, lam, x):
    t = minimize._State(m, x)
    if m.pressure == "gas":
        return (t.gW + m.area_force(t.d, m.p_out - m.gas_c / t.A)).ravel()
    return (t.gW - m.area_force(t.d, lam)).ravel()


@pytest.mark.parametrize("pressure", ["gas", "exact"])
@pytest.mark.parametrize("E,Dm", CASES)
def test_gradient_and_hessian_match_central_differences(rough_foam, E, Dm, pressure):
    # Central differences with h = 1e-6: truncation ~h^2 |f'''| ~ 1e-12 / l_min^2 and rounding
    # ~1e-16 |merit| / h; both are far below 1e-6 of the largest entry, the asserted bound.
    rng = np.random.default_rng(1)
    m, st = _setup(rough_foam, E, Dm, pressure, rng)
    x0 = rough_foam.pos.copy()
    n = x0.size
    h = 1e-6
    fd = np.empty(n)
    for i in range(n):
        e = np.zeros(n)
        e[i] = h
        fd[i] = (
            _merit(m, st.lam, x0 + e.reshape(-1, 2)) - _merit(m, st.lam, x0 - e.reshape(-1, 2))
        ) / (2 * h)
    g = st.g.ravel()
    assert np.max(np.abs(fd - g)) < 1e-6 * np.max(np.abs(g))
    # the full Hessian: the reference per-segment blocks plus the rank-one terms
    H = m.hessian(st.d, st.l, st.gam, st.f2, st.area_w).toarray()
    if pressure == "gas":
        J = m.area_jacobian(st.d).toarray()
        H += J @ np.diag(m.gas_c / st.A**2) @ J.T
    if m.case == "uniform":
        G = m.length_gradients(st.d, st.l).toarray()
        H += G @ np.diag(m.comp_g0 * m.E / st.L) @ G.T
    Hfd = np.empty((n, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = h
        Hfd[:, i] = (
            _grad(m, st.lam, x0 + e.reshape(-1, 2)) - _grad(m, st.lam, x0 - e.reshape(-1, 2))
        ) / (2 * h)
    assert np.max(np.abs(Hfd - H)) < 1e-6 * np.max(np.abs(H))
    # the reduced assembly is B^T H B exactly (to rounding), B the DOF basis
    Bm = np.zeros((n, m.n_dof))
    for k in (0, 1):
        for p in np.nonzero(m.dof[:, k] >= 0)[0]:
            Bm[2 * p : 2 * p + 2, m.dof[p, k]] = st.basis[p, k]
    r, c, v = m.hessian_r(st.basis, st.d, st.l, st.gam, st.f2, st.area_w)
    Hr = np.zeros((m.n_dof, m.n_dof))
    np.add.at(Hr, (r, c), v)
    H0 = m.hessian(st.d, st.l, st.gam, st.f2, st.area_w).toarray()
    assert np.max(np.abs(Hr - Bm.T @ H0 @ Bm)) < 1e-12 * np.max(np.abs(H0))
    r2, c2, v2 = m.hessian_r_numpy(st.basis, st.d, st.l, st.gam, st.f2, st.area_w)
    Hr2 = np.zeros((m.n_dof, m.n_dof))
    np.add.at(Hr2, (r2, c2), v2)
    assert np.max(np.abs(Hr2 - Hr)) < 1e-13 * np.max(np.abs(H0))  # numba == numpy reference
    # the quadratic model's curvature along a random step is step^T H step
    step = rng.normal(size=(m.P, 2)) * 1e-3
    assert m.quadratic(st, step) == pytest.approx(step.ravel() @ H @ step.ravel(), rel=1e-10)


def test_normal_rotation_term_is_the_derivative_of_the_normal_residual(rough_foam):
    # The normal-only rows of the residual Jacobian, d(n_p(x) . g_p(x))/dDOF, with n_p re-taken
    # from the moved chord, equal B^T H B plus the basis correction. Central differences, 1e-6.
    s = Settings(E_hat=0.0, pressure="gas")
    m = minimize._Model(rough_foam, s, ())
    st = minimize._State(m, rough_foam.pos.copy())
    minimize._multipliers(m, st)
    rows = m.dof[m.normal, 0]

    def normal_residual(x):
        t = minimize._State(m, x)
        minimize._multipliers(m, t)
        return np.sum(t.g[m.normal] * t.nrm, axis=1)

    sysm = minimize._System(m, st)
    K = np.zeros((m.n_dof, m.n_dof))
    sel = (sysm.rows < m.n_dof) & (sysm.cols < m.n_dof)
    np.add.at(K, (sysm.rows[sel], sysm.cols[sel]), sysm.vals[sel])
    J = m.area_jacobian(st.d).toarray()
    Bm = np.zeros((m.P * 2, m.n_dof))
    for k in (0, 1):
        for p in np.nonzero(m.dof[:, k] >= 0)[0]:
            Bm[2 * p : 2 * p + 2, m.dof[p, k]] = st.basis[p, k]
    Jr = Bm.T @ J
    K += Jr @ np.diag(m.gas_c / st.A**2) @ Jr.T  # the gas block, eliminated
    h = 1e-6
    fd = np.empty((len(rows), m.n_dof))
    for j in range(m.n_dof):
        e = np.zeros(m.n_dof)
        e[j] = h
        xp = rough_foam.pos + m.expand(st.basis, e)
        xm = rough_foam.pos - m.expand(st.basis, e)
        fd[:, j] = (normal_residual(xp) - normal_residual(xm)) / (2 * h)
    assert np.max(np.abs(fd - K[rows])) < 1e-6 * np.max(np.abs(K[rows]))


# --------------------------------------------------------------- moduli
@pytest.mark.parametrize("pressure", ["gas", "exact"])
def test_honeycomb_quasistatic_modulus_is_the_derived_value(pressure):
    # G = (1/2) (sqrt 3 / 2)^(1/2) = 0.465302 (docs/physics.md). Tolerance 1e-4 (the issue's):
    # at eps = 0.004 the response's nonlinear part is O(eps^2) ~ 1e-5 relative, and the
    # residual 1e-10 moves positions by ~1e-10 / (gamma / l).
    G, foam, r = honeycomb_modulus(Settings(E_hat=0.0, pressure=pressure))
    assert G == pytest.approx(HONEYCOMB_G, abs=1e-4)
    if pressure == "exact":
        err = np.abs(geometry.bubble_areas(foam) - foam.target_area) / foam.target_area
        assert err.max() < 1e-12


@pytest.mark.parametrize("pressure", ["gas", "exact"])
@pytest.mark.parametrize("E", [0.5, 1.0])
def test_fixed_film_masses_stiffen_the_honeycomb_by_the_derived_factor(E, pressure):
    # With each film keeping its mass (D_m = 0) a stretched film's tension rises by
    # E_hat dl / l. Minimising sum F(l; m) over the internal relaxation delta gives
    # delta = (1 - E)/(1 + E) (s eps / 2)(sin 3t0, -cos 3t0) and sigma_xy A = (3/4) s eps
    # (1 + 3E)/(1 + E), so G/G0 = (1 + 3 E)/(1 + E) = 1 + 2E/(1 + E): 5/3 and 2
    # (docs/equilibrium.md). Tolerance 1e-4 as in the issue (nonlinear part O(eps^2)).
    G0, _, _ = honeycomb_modulus(Settings(E_hat=0.0, pressure=pressure))
    G, foam, _ = honeycomb_modulus(Settings(E_hat=E, D_m=0.0, pressure=pressure))
    assert G / G0 == pytest.approx((1 + 3 * E) / (1 + E), abs=1e-4)


def test_exchange_gives_one_tension_and_the_plain_modulus():
    # D_m > 0: at rest every film has the tension gamma* = 1 - E ln(M/L); a shear changes L
    # only at second order, so G = gamma* G0 = G0 to O(eps^2) (1e-4 asserted). Surfactant is
    # conserved to rounding (1e-12 relative) and the concentration is uniform.
    s = Settings(E_hat=1.0, D_m="auto", pressure="gas")
    foam, _ = honeycomb(2, 2, area=0.09)
    topology.remesh(foam, s.l_min, s.l_max, protocols.CURVE_FACTOR * s.l_min)
    rng = np.random.default_rng(4)
    foam.seg_mass = foam.seg_mass * rng.uniform(0.9, 1.1, foam.n_segments)
    mass = foam.seg_mass.sum()
    settle(foam, s)
    before = geometry.stress(foam, s.E_hat)["sxy"]
    shear_affinely(foam, EPS)
    r = settle(foam, s)
    assert r["status"] == "converged"
    G = (geometry.stress(foam, s.E_hat)["sxy"] - before) / EPS
    gamma = geometry.seg_tensions(foam, s.E_hat)
    assert abs(foam.seg_mass.sum() - mass) < 1e-12 * mass
    assert np.ptp(gamma) < 1e-12
    assert G == pytest.approx(gamma[0] * HONEYCOMB_G, abs=1e-4)


# --------------------------------------------------------------- a relaxed Voronoi foam
@pytest.fixture(scope="module")
def voronoi_near_rest():
    """A 16-bubble Voronoi foam with fine segments, relaxed by the dynamics to speed 1e-2."""
    foam, _ = voronoi(16, seed=5, area=0.09)
    s = Settings(E_hat=0.0, l_min=0.008, l_max=0.03, integrator="explicit")
    protocols.relax(foam, s, until=1e-2, method="speed")
    return foam


@pytest.mark.parametrize("pressure", ["gas", "exact"])
def test_relaxed_voronoi_obeys_plateau_and_laplace(voronoi_near_rest, pressure):
    s = Settings(E_hat=0.0, l_min=0.008, l_max=0.03, pressure=pressure)
    foam = voronoi_near_rest.copy()
    r = settle(foam, s)
    assert r["status"] == "converged" and r["residual"] < 1e-10
    # Plateau: the film tangents meet at 120 degrees. 0.1 degree: the tangent estimate (chord
    # turned back by K l / 2) is exact for arcs; what is left is O((K l)^2) ~ 0.05 degree here.
    angles = np.concatenate(geometry.vertex_angles(foam, tangent=True))
    assert np.max(np.abs(angles - 120.0)) < 0.1
    # Laplace: gamma K = P_left - P_right at every interior point. For points on an arc the
    # discrete balance is Delta P = 2 gamma tan(phi/2) / h (phi the turning angle, K = phi/h),
    # so gamma K differs from Delta P by gamma K phi^2/12 + O(phi^4): asserted with 1% slack
    # on that term — a Laplace law off by more than ~1e-5 relative would fail.
    P = r["pressures"]
    d = foam.seg_vectors()
    tested = 0
    for f, k in enumerate(geometry.film_curvatures(foam)):
        if len(k) == 0:
            continue
        jump = P[foam.film_left[f]] - P[foam.film_right[f]]
        lo, hi = foam.film_start[f], foam.film_start[f + 1]
        length = np.hypot(d[lo:hi, 0], d[lo:hi, 1])
        phi = k * 0.5 * (length[:-1] + length[1:])
        assert np.all(np.abs(k - jump) <= 1.01 * np.abs(k) * phi**2 / 12 + 1e-9)
        tested += len(k)
    assert tested > 100
    if pressure == "exact":
        err = np.abs(geometry.bubble_areas(foam) - foam.target_area) / foam.target_area
        assert err.max() < 1e-12
    # at rest the mesh stops changing: another call converges without asking for topology
    # work and moves no point by more than rounding (measured 3e-14; asserted 1e-12)
    pos, W = foam.pos.copy(), geometry.energy(foam, 0.0)
    again = minimize.equilibrate(foam, s, 1e-10)
    assert again["status"] == "converged"
    assert np.max(np.abs(foam.pos - pos)) < 1e-12
    assert abs(geometry.energy(foam, 0.0) - W) < 1e-13 * W


def test_relaxing_with_fixed_masses_conserves_every_segment_mass(voronoi_near_rest):
    # E_hat > 0, D_m = 0: positions move, masses do not: equilibrate never touches seg_mass
    # (bit for bit), and with the remeshing between calls the total holds to 1e-12.
    s = Settings(E_hat=0.5, D_m=0.0, l_min=0.008, l_max=0.03, pressure="gas")
    foam = voronoi_near_rest.copy()
    mass = foam.seg_mass.copy()
    r = minimize.equilibrate(foam, s, 1e-10, max_iter=3)
    assert np.array_equal(foam.seg_mass, mass)
    r = settle(foam, s)
    assert r["status"] == "converged" and r["residual"] < 1e-10
    assert abs(foam.seg_mass.sum() - mass.sum()) < 1e-12 * mass.sum()
    # the rest state balances each segment's own tension: at a vertex sum gamma_i u_i + F_P = 0
    # to the residual, so the tensions differ film to film (they would be 1 with E_hat = 0)
    gamma = geometry.seg_tensions(foam, s.E_hat)
    assert np.ptp(gamma) > 1e-3


# --------------------------------------------------------------- statuses
def test_vertex_pressure_off_is_unsupported():
    foam, _ = honeycomb(2, 2, area=0.09)
    r = minimize.equilibrate(foam, Settings(vertex_pressure=False), 1e-10)
    assert r["status"] == "unsupported" and "vertex_pressure" in r["reason"]


def test_uneven_tensions_with_exchange_are_unsupported():
    foam, _ = honeycomb(2, 2, area=0.09)
    foam.film_tension = foam.film_tension.copy()
    foam.film_tension[0] = 2.0
    r = minimize.equilibrate(foam, Settings(E_hat=1.0, D_m="auto"), 1e-10)
    assert r["status"] == "unsupported" and "tension" in r["reason"]


def test_a_mesh_that_needs_remeshing_is_handed_back_untouched():
    # honeycomb(2, 2, area 0.09) has one-segment films of 0.186 > l_max = 0.12
    foam, _ = honeycomb(2, 2, area=0.09)
    s = Settings()
    pos = foam.pos.copy()
    assert minimize.needs_topology(foam, s.l_min, s.l_max)
    r = minimize.equilibrate(foam, s, 1e-10)
    assert r["status"] == "topology" and r["iterations"] == 0
    assert np.array_equal(foam.pos, pos)
    topology.remesh(foam, s.l_min, s.l_max, protocols.CURVE_FACTOR * s.l_min)
    assert not minimize.needs_topology(foam, s.l_min, s.l_max, protocols.CURVE_FACTOR * s.l_min)


def test_interrupt_raises_with_the_foam_at_an_accepted_iterate(voronoi_near_rest):
    foam = voronoi_near_rest.copy()
    s = Settings(E_hat=0.0, l_min=0.008, l_max=0.03)
    ev = threading.Event()
    ev.set()
    pos = foam.pos.copy()
    with pytest.raises(FrothInterrupted):
        minimize.equilibrate(foam, s, 1e-10, interrupt=ev)
    assert np.array_equal(foam.pos, pos)


def test_a_strain_cycle_returns_the_energy_at_fixed_areas(voronoi_near_rest):
    # Exact areas: +-0.002 quasi-static cycles must bring W back (the explicit kernel drifts by
    # 1.2e-3: docs/equilibrium.md). What can remain is path dependence of where the normal-only interior
    # points sit along their films, O(eps^2 (K h)^2): measured 3e-12 relative on this fine
    # mesh (1e-9 on the coarse 30-bubble foam of docs/equilibrium.md), asserted < 1e-9.
    # The modulus from W's curvature, d2W/deps2 / box (normalised), and from the stress slope
    # must agree: at normal-only points the tangential forces do not vanish, so
    # dW/deps = box sigma_xy holds to O((K h)^2) only: measured 3e-6, asserted 1e-4.
    s = Settings(E_hat=0.0, l_min=0.008, l_max=0.03, pressure="exact")
    foam = voronoi_near_rest.copy()
    assert settle(foam, s)["status"] == "converged"
    W0 = geometry.energy(foam, 0.0)
    W, sxy = {}, {}
    for e in (0.002, -0.002):
        g = foam.copy()
        shear_affinely(g, e)
        assert settle(g, s)["status"] == "converged"
        assert len(g.t1_log) == len(foam.t1_log)  # no T1 at this strain
        W[e], sxy[e] = geometry.energy(g, 0.0), geometry.stress(g, 0.0)["sxy"]
        shear_affinely(g, -e)
        assert settle(g, s)["status"] == "converged"
        assert abs(geometry.energy(g, 0.0) - W0) < 1e-9 * W0
    G_energy = (W[0.002] + W[-0.002] - 2 * W0) / (0.002**2 * foam.box_area)
    G_energy *= math.sqrt(geometry.mean_area(foam))
    G_stress = (sxy[0.002] - sxy[-0.002]) / 0.004
    assert G_energy == pytest.approx(G_stress, rel=1e-4)


@pytest.mark.parametrize(
    "E,Dm,pressure",
    [(0.0, 0.0, "gas"), (0.0, 0.0, "exact"), (1.0, 0.0, "gas"), (1.0, "auto", "exact")],
)
def test_a_raw_voronoi_foam_reaches_rest_through_its_t1s(E, Dm, pressure):
    # The globalisation from far away: straight from the generator (films meeting at any
    # angle, short films to swap), with the remeshing and T1s equilibrate asks for, every
    # energy case reaches a force residual of 1e-10; exact areas hold to 1e-12 and the
    # surfactant is conserved to 1e-12 through the splits, merges and T1s.
    foam, _ = voronoi(30, seed=1, area=0.03)
    s = Settings(E_hat=E, D_m=Dm, pressure=pressure)
    mass = foam.seg_mass.sum()
    r = settle(foam, s)
    assert r["status"] == "converged" and r["residual"] < 1e-10
    assert len(foam.t1_log) > 5  # it did go through T1s
    assert abs(foam.seg_mass.sum() - mass) < 1e-12 * mass
    if pressure == "exact":
        err = np.abs(geometry.bubble_areas(foam) - foam.target_area) / foam.target_area
        assert err.max() < 1e-12
