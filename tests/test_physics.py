"""Validation of the viscous froth kernel against what we did not write: analytic solutions,
conservation laws and Plateau's laws. Each test states its tolerance and why."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from froth.errors import StabilityError
from froth.kernel import protocols, run, topology
from froth.mesh import geometry
from froth.mesh.build import EdgeSpec, VertexSpec, build_foam
from froth.mesh.generate import honeycomb, voronoi
from froth.settings import Settings


class Rows:
    def __init__(self):
        self.rows = []

    def row(self, r):
        self.rows.append(r)

    def col(self, k):
        return np.array([r[k] for r in self.rows])


def pinned_film(n=40, amp=0.01, length=1.0):
    """A film pinned at (0, 0) and (L, 0) with a sinusoidal bump y = amp sin(pi x / L)."""
    xs = np.linspace(0.0, length, n + 1)
    verts = [
        VertexSpec(i + 1, x, amp * math.sin(math.pi * x / length), fixed=i in (0, n))
        for i, x in enumerate(xs)
    ]
    edges = [EdgeSpec(i + 1, i + 1, i + 2) for i in range(n)]
    return build_foam(verts, edges, [])


def bump_amplitude(foam, length=1.0):
    x, y = foam.pos[:, 0], foam.pos[:, 1]
    basis = np.sin(math.pi * x / length)
    return float(basis @ y / (basis @ basis))


def test_pinned_film_decays_at_the_curve_shortening_rate():
    # lambda dy/dt = gamma y''  =>  amp(t) = amp0 exp(-gamma (pi/L)^2 t / lambda).
    # Tolerance 1%: the discrete Laplacian with h = L/40 gives pi^2 (1 - pi^2 h^2 / 12), a
    # 5e-4 error, and the bump's nonlinearity (amp pi)^2 ~ 1e-3.
    foam = pinned_film()
    ends = foam.pos[[0, -1]].copy()
    s = Settings(E_hat=0.0, l_min=0.005, l_max=0.05)
    a0 = bump_amplitude(foam)
    protocols.relax(foam, s, time=0.05)
    rate = -math.log(bump_amplitude(foam) / a0) / 0.05
    assert rate == pytest.approx(math.pi**2, rel=0.01)
    # fixed vertices stay put exactly
    fixed = np.nonzero(foam.fixed)[0]
    assert np.array_equal(np.sort(foam.pos[fixed], axis=0), np.sort(ends, axis=0))


def test_pinned_film_rate_scales_with_tension_over_drag():
    # the same decay with lambda = 2: the rate halves (tolerance as above)
    foam = pinned_film()
    s = Settings(E_hat=0.0, l_min=0.005, l_max=0.05)
    s.set("lambda", 2.0)
    a0 = bump_amplitude(foam)
    protocols.relax(foam, s, time=0.05)
    rate = -math.log(bump_amplitude(foam) / a0) / 0.05
    assert rate == pytest.approx(math.pi**2 / 2, rel=0.01)


HONEYCOMB_G = 0.5 * math.sqrt(math.sqrt(3) / 2)  # docs/physics.md: G = (3/4) gamma s / A


@pytest.mark.parametrize("angle", [0.0, 90.0])
def test_honeycomb_quasistatic_modulus_matches_the_derived_value(angle):
    # Straight films and 120-degree vertices: sigma_xy / eps = (1/2) (sqrt(3)/2)^(1/2) in units of
    # gamma/sqrt(A) (docs/physics.md). Tolerance 1e-3: the response at eps = 0.01 carries an
    # O(eps) nonlinear correction and the relaxation stops at speed 1e-7.
    foam, _ = honeycomb(4, 4, area=0.09, angle=angle)
    s = Settings(E_hat=0.0, relax_tol=1e-7)
    protocols.relax(foam, s, until=1e-7)
    before = geometry.stress(foam, 0.0)["sxy"]
    protocols.shear(foam, s, 0.01)
    G = (geometry.stress(foam, 0.0)["sxy"] - before) / 0.01
    assert G == pytest.approx(HONEYCOMB_G, rel=1e-3)


@pytest.fixture(scope="module")
def relaxed_voronoi():
    """A 16-bubble Voronoi foam relaxed to rest with uniform tension and fine segments."""
    foam, _ = voronoi(16, seed=5, area=0.09)
    s = Settings(E_hat=0.0, l_min=0.008, l_max=0.03)
    protocols.relax(foam, s, until=1e-5)
    return foam, s


def test_relaxed_voronoi_obeys_plateau_120_degrees(relaxed_voronoi):
    # At rest the films meet at 120 degrees (between their tangents at the vertex); tolerance
    # 1 degree as the issue asks. The end segments themselves are chords and meet at
    # 120 + O(K l) degrees, a few degrees here, which the tangent measure removes.
    foam, _ = relaxed_voronoi
    angles = np.concatenate(geometry.vertex_angles(foam, tangent=True))
    assert np.max(np.abs(angles - 120.0)) < 1.0


def test_relaxed_voronoi_has_uniform_curvature_and_laplace_law(relaxed_voronoi):
    # Each film at rest is a circular arc: its discrete curvature is uniform, and
    # gamma K = P_right - P_left... (the film bulges away from the higher pressure).
    # Tolerances: curvature uniform to 2% of the foam's typical curvature, Laplace within 3%
    # of it: the discrete curvature of a chord polygon differs from the arc's by O((K h)^2)
    # and the pressure is the gas law's P = C_b / A.
    foam, s = relaxed_voronoi
    areas = geometry.bubble_areas(foam)
    pressure = protocols.gas_constants(foam, s) / areas
    curv = [(f, k) for f, k in enumerate(geometry.film_curvatures(foam)) if len(k) >= 2]
    scale = np.median([np.abs(k).mean() for _, k in curv])
    for f, k in curv:
        assert np.ptp(k) < 0.02 * scale
        jump = pressure[foam.film_right[f]] - pressure[foam.film_left[f]]
        # turning left (K > 0) means the centre of curvature is on the left: the left is the
        # high-pressure side, so P_left - P_right = gamma K
        assert -jump == pytest.approx(k.mean(), abs=0.03 * scale)


def test_surfactant_mass_is_conserved_through_shear_with_t1s_and_remeshing():
    # Splits divide, merges add, T1s share, vertex exchange is pairwise antisymmetric: the total
    # changes only by rounding. Tolerance 1e-12 relative (the number; rounding gives
    # ~1e-15 per operation).
    foam, _ = voronoi(30, seed=4, area=0.09)
    s = Settings()
    m0 = geometry.surfactant_mass(foam)
    protocols.relax(foam, s, time=0.05)
    out = protocols.shear(foam, s, 3.0, rate=1.0)
    assert len(foam.t1_log) > 0 and out["splits"] > 0 and out["merges"] > 0
    assert abs(geometry.surfactant_mass(foam) - m0) / m0 < 1e-12
    # the topology stayed a valid torus foam
    assert foam.euler == 0
    assert geometry.bubble_areas(foam).sum() == pytest.approx(foam.box_area, rel=1e-9)
    assert np.all(foam.film_left >= 0) and np.all(foam.film_right >= 0)
    for ev in foam.t1_log:
        assert len({*ev.lost, *ev.gained}) == 4


def test_wraps_stay_right_at_large_strain():
    # Shear to strain 5: the Lees-Edwards reduction keeps the box tilt within half a period,
    # every bubble loop still closes through its wraps and the areas tile the box (1e-9).
    foam, _ = voronoi(20, seed=8, area=0.09)
    s = Settings(E_hat=0.0)
    protocols.shear(foam, s, 5.0, rate=1.0)
    p1, p2 = foam.periods
    assert abs(p2[0]) <= 0.5 * p1[0] + 1e-12
    # the strain is a sum of ~1.5e5 increments: rounding bound N * eps ~ 3e-11
    assert foam.strain == pytest.approx(5.0, rel=1e-10)
    for b in range(foam.n_bubbles):
        total = np.zeros(2, dtype=int)
        for k in range(foam.bubble_start[b], foam.bubble_start[b + 1]):
            f, sign = foam.bubble_film[k], foam.bubble_sign[k]
            total += sign * foam.seg_wrap[foam.film_start[f] : foam.film_start[f + 1]].sum(axis=0)
        assert not total.any()
    areas = geometry.bubble_areas(foam)
    assert np.all(areas > 0)
    assert areas.sum() == pytest.approx(foam.box_area, rel=1e-9)


def test_exact_pressure_holds_areas_to_1e10():
    # The projection solves the area constraints to 1e-13 relative each step; the issue asks
    # for 1e-10.
    foam, _ = voronoi(16, seed=6, area=0.09)
    s = Settings(pressure="exact")
    rows = Rows()
    protocols.shear(foam, s, 0.3, rate=1.0, recorder=rows)
    err = np.abs(geometry.bubble_areas(foam) - foam.target_area) / foam.target_area
    assert err.max() < 1e-10
    # every recorded state after the first projection
    assert rows.col("area_error")[1:].max() < 1e-10


def test_gas_area_drift_per_step_is_small():
    # The gas law lets areas breathe by Delta P / P ~ 1% (Laplace pressure over C_w / A_av),
    # but from one step to the next the change is tiny. Measured here (docs/physics.md): we
    # assert < 1e-5 relative per step in steady shear at the paper's settings.
    foam, _ = voronoi(20, seed=7, area=0.09)
    s = Settings(integrator="explicit")  # the paper's scheme, one step per command below
    protocols.relax(foam, s, time=0.2)
    protocols.shear(foam, s, 0.2, rate=1.0)
    worst = 0.0
    prev = geometry.bubble_areas(foam)
    for _ in range(50):
        protocols.shear(foam, s, 1e-4, rate=1.0)
        now = geometry.bubble_areas(foam)
        worst = max(worst, float(np.max(np.abs(now - prev) / prev)))
        prev = now
    assert worst < 1e-5


def test_e_hat_zero_is_the_plain_viscous_froth_exactly():
    # With E_hat = 0 the tangential (surfactant) term vanishes identically: mu_hat cannot
    # matter and no surfactant moves. Exact equality.
    runs = []
    for mu_hat in (0.1, 10.0):
        foam, _ = voronoi(12, seed=9, area=0.09)
        s = Settings(E_hat=0.0, mu_hat=mu_hat, dt=2e-5)
        protocols.shear(foam, s, 0.2, rate=1.0)
        runs.append(foam)
    a, b = runs
    assert np.array_equal(a.pos, b.pos)
    assert np.array_equal(a.seg_mass, b.seg_mass)


def test_no_bubbles_means_no_pressure():
    # A film network without faces equals the same network with bubbles whose gas constant is
    # negligible (C_w = 1e-300): the pressure term is then below rounding. Exact equality.
    # A jittered honeycomb: it moves, but has no short film, so no T1 (which needs bubbles).
    def network(with_faces):
        foam, _ = honeycomb(4, 4, area=0.09)
        rng = np.random.default_rng(3)
        foam.pos = foam.pos + rng.uniform(-0.01, 0.01, foam.pos.shape)
        if not with_faces:
            foam.bubble_start = np.zeros(1, dtype=np.int64)
            foam.bubble_film = np.zeros(0, dtype=np.int64)
            foam.bubble_sign = np.zeros(0, dtype=np.int64)
            foam.target_area = np.zeros(0)
            foam.film_left[:] = -1
            foam.film_right[:] = -1
        return foam

    s = Settings(E_hat=0.0, dt=5e-5, C_w=1e-300)
    a, b = network(True), network(False)
    protocols.relax(a, s, time=0.01)
    protocols.relax(b, s, time=0.01)
    assert not a.t1_log and not b.t1_log
    assert np.array_equal(a.pos, b.pos)


def test_a_step_above_the_curvature_limit_is_refused_with_the_limit_named():
    # C_w = 1 puts the gas limit far above the curvature limit lambda l_min^2 / 2 = 2.2e-4
    foam, _ = voronoi(10, seed=1, area=0.09)
    s = Settings(dt=1e-3, C_w=1.0, integrator="explicit")  # the explicit limits
    with pytest.raises(StabilityError, match="curvature"):
        protocols.relax(foam, s, time=0.01)


def test_auto_step_names_the_gas_limit_when_it_binds():
    # C_w = 5000: the gas stiffness limit lambda A^2/(C_b perimeter) drops ~100x below the
    # curvature limit; dt auto must respect it and the run must stay bounded.
    foam, _ = voronoi(10, seed=1, area=0.09)
    s = Settings(C_w=5000.0, integrator="explicit")  # the explicit step's own limits
    out = protocols.relax(foam, s, time=0.002)
    assert "gas" in out["dt_reason"]
    lim = protocols.stability_limits(foam, s)
    assert out["dt"] <= lim.gas
    assert np.all(np.isfinite(foam.pos))


def test_blowup_stops_with_a_message_and_keeps_the_last_good_state(tmp_path, monkeypatch):
    # the kernel hands back the last good foam; the Session (not the kernel) writes the dump
    from froth.interp.session import Session

    monkeypatch.chdir(tmp_path)
    session = Session(out=io.StringIO(), err=io.StringIO())
    session.settings.integrator = "explicit"  # a forced explicit step 500x its limit
    session.voronoi(10, seed=1, area=0.09)

    def forced(foam, settings, period=None):
        return 0.05, "forced"

    # (the protocol's choice, and the run's own when it retries after the blow-up)
    monkeypatch.setattr(protocols, "choose_dt", forced)
    monkeypatch.setattr(run, "choose_dt", forced)
    with pytest.raises(StabilityError, match="unstable") as err:
        session.relax(time=1.0)
    assert err.value.foam is None  # written, then dropped
    assert "froth-blowup" in str(err.value)
    assert np.all(np.isfinite(session.foam.pos))
    assert list(tmp_path.glob("froth-blowup-*.froth"))


def test_t1_conserves_areas_to_first_order_and_topology():
    # One forced T1 on the shortest film of a Voronoi foam: the areas change only by O(l_min^2)
    # and V - E + F, the box tiling and two-sidedness survive.
    foam, _ = voronoi(20, seed=2, area=0.09)
    lengths = geometry.film_lengths(foam)
    order = np.argsort(lengths)
    for f in order:
        if (
            topology.t1_blocked_reason(foam, int(f)) is None
            and foam.film_start[f + 1] - foam.film_start[f] == 1
        ):
            break
    before = geometry.bubble_areas(foam)
    ev = topology.t1(foam, int(f), 0.025)
    after = geometry.bubble_areas(foam)
    assert foam.euler == 0
    assert after.sum() == pytest.approx(foam.box_area, rel=1e-12)
    assert np.max(np.abs(after - before)) < 0.05**2
    assert len({*ev.lost, *ev.gained}) == 4


def test_open_plane_bubble_relaxes_to_a_laplace_circle():
    # One bubble in the open plane (no torus, so no wraps): a wobbly 64-gon relaxes to a circle
    # whose gas pressure exceeds the ambient C_w / A_av by the Laplace pressure gamma / R.
    # Tolerances: the radius is uniform to 1e-3 R; Laplace within 1% (the discrete curvature of
    # a 64-gon is off by O((pi/64)^2) ~ 2e-3).
    n, R0 = 64, 0.3
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = R0 * (1 + 0.05 * np.cos(3 * theta))
    verts = [VertexSpec(i + 1, r[i] * np.cos(t), r[i] * np.sin(t)) for i, t in enumerate(theta)]
    edges = [EdgeSpec(i + 1, i + 1, (i + 1) % n + 1) for i in range(n)]
    from froth.mesh.build import FaceSpec

    foam = build_foam(verts, edges, [FaceSpec(1, list(range(1, n + 1)))])
    s = Settings(E_hat=0.0, l_min=0.01, l_max=0.06)
    protocols.relax(foam, s, until=1e-6)
    assert not foam.seg_wrap.any()
    centre = foam.pos.mean(axis=0)
    radius = np.hypot(*(foam.pos - centre).T)
    R = radius.mean()
    assert np.ptp(radius) < 1e-3 * R
    area = geometry.bubble_areas(foam)[0]
    pressure = protocols.gas_constants(foam, s)[0] / area
    ambient = s.C_w / foam.target_area[0]
    assert pressure - ambient == pytest.approx(1.0 / R, rel=0.01)


def test_cyclic_exchange_conserves_mass_and_differs_from_pairwise():
    # The literal (cyclic) reading of Eq. 5 also conserves surfactant exactly (each vertex's
    # three rates sum to zero), but moves it differently from the pairwise reading.
    # Tolerance 1e-12 relative, as for the pairwise test.
    out = {}
    for mode in ("pairwise", "cyclic"):
        foam, _ = voronoi(16, seed=12, area=0.09)
        s = Settings(exchange=mode, D_m=20.0)
        m0 = geometry.surfactant_mass(foam)
        protocols.shear(foam, s, 0.2, rate=1.0)
        assert abs(geometry.surfactant_mass(foam) - m0) / m0 < 1e-12
        out[mode] = geometry.stress(foam, s.E_hat)["sxy"]
    assert out["pairwise"] != out["cyclic"]
