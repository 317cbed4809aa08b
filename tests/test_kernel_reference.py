"""The numba kernel against the plain-numpy reference step (froth/reference.py), written
separately from the same equations: they must agree to rounding."""

from __future__ import annotations

import numpy as np
import pytest

from froth.kernel import protocols as dynamics
from froth.kernel import reference
from froth.mesh.generate import voronoi
from froth.settings import Settings


@pytest.mark.parametrize("E_hat,vertex_pressure", [(1.0, True), (0.0, True), (2.0, False)])
def test_kernel_step_matches_the_numpy_reference(E_hat, vertex_pressure):
    # 20 steps with shear, gas pressure and exchange; tolerance 1e-12 in positions and masses:
    # the two differ only in summation order (bincount vs sequential scatter).
    foam, _ = voronoi(24, seed=3, area=0.09)
    s = Settings(E_hat=E_hat, vertex_pressure=vertex_pressure, dt=5e-5, integrator="explicit")
    dynamics.relax(foam, s, time=0.02)  # refine films and settle the Voronoi transient
    ref = foam.copy()
    dt, rate, n = 5e-5, 1.0, 20
    # no remeshing or T1 during the comparison (bounds far outside the segment lengths); the
    # step itself is stable at dt = 5e-5 on this mesh (curvature limit 2.2e-4)
    frozen = s.copy()
    frozen.l_min, frozen.l_max = 0.005, 10.0
    frozen.curved_films = False
    run = dynamics._Run(foam, frozen, None, None, "test")
    run.run(n * dt, dt, shear_mode=1, rate=rate)
    assert run.splits == run.merges == 0 and not run.t1_new
    gas_c = dynamics.gas_constants(ref, s)
    mu = s.mu_hat * s.get("lambda")
    for _ in range(n):
        reference.step(
            ref, gas_c, dt, E_hat, mu, 1.0, dynamics.d_m(ref, s), vertex_pressure, rate * dt
        )
    # the kernel run may have rewrapped points into the box: compare segment vectors and masses
    assert foam.n_segments == ref.n_segments
    assert np.max(np.abs(foam.seg_vectors() - ref.seg_vectors())) < 1e-12
    assert np.max(np.abs(foam.seg_mass - ref.seg_mass)) < 1e-12
    assert foam.strain == pytest.approx(ref.strain, abs=1e-15)


@pytest.mark.parametrize("E_hat,rate", [(1.0, 1.0), (0.0, 0.0)])
@pytest.mark.parametrize("stages", [2, 7])
def test_rkc_step_matches_the_numpy_reference(E_hat, rate, stages):
    # one RKC step of the kernel (froth.kernel.rkc._rkc_step with its _rhs) against the numpy
    # reference (reference.rkc_step: coefficients from the Chebyshev polynomials themselves,
    # the explicit reference's velocities and exchange); gas pressure, shear at `rate`.
    # Tolerance 1e-12: they differ in summation order only (the step is 5e-4 at 7 stages).
    from froth.kernel import rkc

    foam, _ = voronoi(24, seed=3, area=0.09)
    s = Settings(E_hat=E_hat, integrator="explicit")
    dynamics.relax(foam, s, time=0.02)
    run = dynamics._Run(foam, s, None, None, "test")
    run._topology()
    lam, mu, dm = 1.0, s.mu_hat, dynamics.d_m(foam, s)
    gas_c = dynamics.gas_constants(foam, s)
    h = 1e-4 * stages
    prm = rkc.Params(
        E_hat, mu, lam, dm, float(run.p_out), s.l_min, s.l_max, float(run.l_curve), True,
        rkc.PRESSURE_GAS, rkc.SHEAR_RATE if rate else rkc.SHEAR_NONE, rate, 0.0, 0.0, 0.0, 0.0,
        float(run.a_av), float(run.box_area),
    )  # fmt: skip
    mesh = rkc.Mesh(
        foam.seg_a, foam.seg_b, foam.seg_wrap, run.seg_gamma0, run.seg_left, run.seg_right,
        run.seg_single, foam.is_vertex, foam.fixed, foam.film_start, foam.bubble_start,
        foam.bubble_film, foam.bubble_sign, gas_c, foam.target_area, run.ring,
    )  # fmt: skip
    P, S, nb = foam.n_points, foam.n_segments, foam.n_bubbles
    w = rkc._work(P, S, nb)
    f0x, f0m = np.empty((P, 2)), np.empty(S)
    box = np.empty((2, 2))
    rkc._rhs(mesh, prm, 0.0, foam.pos, foam.seg_mass, foam.periods, w, f0x, f0m)
    arrays = [np.empty((P, 2)) if k % 2 == 0 else np.empty(S) for k in range(8)]
    ok = rkc._rkc_step(
        mesh, prm, foam.pos, foam.seg_mass, foam.periods.copy(), 0.0, 0.0, h, stages, w,
        f0x, f0m, *arrays, box,
    )  # fmt: skip
    assert ok
    got_x, got_m = arrays[6], arrays[7]
    rhs = reference.rhs_of(foam, gas_c, E_hat, mu, lam, dm, rate=rate)
    y0 = np.concatenate([foam.pos.ravel(), foam.seg_mass])
    want = reference.rkc_step(rhs, y0, 0.0, h, stages, rkc.EPS_DAMP)
    assert np.max(np.abs(got_x.ravel() - want[: 2 * P])) < 1e-12
    assert np.max(np.abs(got_m - want[2 * P :])) < 1e-12
    # and the step really moved the foam (a test that could not fail would not)
    assert np.max(np.abs(got_x - foam.pos)) > 1e-6
