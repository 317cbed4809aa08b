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
