"""The limits agree with their own computations (docs/extremes.md, "Limits").

Each test runs scripts through the Session `froth run` uses and compares a run at (or near) a
limit of the model with the model the limit gives:

* lambda enters only through rate x T_lambda (T_lambda = lambda A_av / gamma_eq), as long as
  every other setting that carries a time scales with it (mu = mu_hat lambda through mu_hat
  fixed; D_m auto = 1 / (mu_hat lambda sqrt(A_av)); dt_max, dt, max_time by hand);
* E_hat -> 0 is the constant-tension viscous froth (E_hat 0);
* mu_hat -> infinity freezes the surfactant on the films (no Marangoni sliding, and D_m auto
  -> 0: no exchange), so a sheared honeycomb relaxes to the fixed-mass modulus
  (1 + 3 E_hat) / (1 + E_hat) G0 of docs/equilibrium.md;
* D_m -> infinity equalises the tensions of every vertex's films: on a honeycomb (every
  segment touches a vertex) one tension everywhere, the constant-tension response.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from froth.mesh.geometry import seg_tensions

G0 = 0.5 * math.sqrt(math.sqrt(3) / 2)  # the honeycomb's modulus, docs/physics.md (0.4653)
RELAXED = "voronoi 16 seed 1 area 0.09\nrelax until 1e-8\n"  # T_lambda = 0.09 at lambda 1


def _series(q, text: str) -> tuple[np.ndarray, np.ndarray, dict]:
    q.run(text)
    s = q.session.series
    return np.asarray(s["strain"]), np.asarray(s["sxy"]), q.session.results[-1]


def _trace(q) -> float:
    """sxx + syy of the current foam: the tension scale `accuracy` is relative to."""
    q.run("stress\n")
    r = q.session.results[-1]
    return float(r["sxx"] + r["syy"])


def _quasi_static(quiet, strain: float, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """The quasi-static path: `shear strain/steps` (Newton to rest) `steps` times."""
    q = quiet()
    q.run(RELAXED + "stress\n")
    out = [(0.0, q.session.results[-1]["sxy"])]
    for _ in range(steps):
        q.run(f"shear {strain / steps!r}\nstress\n")
        out.append((q.session.results[-1]["strain"], q.session.results[-1]["sxy"]))
    return np.array(out).T


def _lambda_pair(quiet, strain: float):
    # (a) set lambda 1e-4, rate 1 against lambda 1, rate 1e-4: rate x T_lambda = 9e-6 in both.
    # dt_max is the setting that carries a time here (the record spacing record_every x
    # dt_max, and the explicit step's cap): scaled by the same 1e4 (1e-4 -> 1), so both series
    # are sampled at the same strains.
    qa, qb = quiet(), quiet()
    sa, xa, ra = _series(qa, RELAXED + f"set lambda 1e-4\nshear {strain} rate 1\n")
    sb, xb, rb = _series(qb, RELAXED + f"set dt_max 1\nshear {strain} rate 1e-4\n")
    assert ra["t1"] == rb["t1"] == 0
    assert len(sa) == len(sb) and np.allclose(sa, sb, rtol=0, atol=1e-12)  # the same strains
    return (sa, xa, ra, qa), (sb, xb, rb, qb)


def test_lambda_enters_only_through_rate_times_T_lambda(quiet):
    (sa, xa, ra, qa), (sb, xb, rb, qb) = _lambda_pair(quiet, 0.05)
    trace = _trace(qa)
    # `accuracy` (1e-3) bounds the time-stepping error of the recorded stress relative to the
    # stress trace (docs/physics.md, "Error control"); the two runs solve the same equations
    # in strain, so they differ by at most the sum of their errors. Measured: 1.08e-6, 6.3e-7
    # of the trace (6,575 and 10,047 steps).
    assert np.max(np.abs(xa - xb)) <= 1e-3 * trace
    # ... and the tighter figure measured, with a factor 10 of room for other machines
    assert np.max(np.abs(xa - xb)) <= 1e-5 * trace


def test_slow_shear_approaches_the_quasi_static_path_linearly_in_the_rate(quiet):
    # A foam sheared at rate x T_lambda = r lambda A_av lags the quasi-static path (Newton at
    # every 0.01 of strain) by a viscous stress proportional to the rate. Measured at strain
    # 0.05, lambda 1e-4, 1e-3, 1e-2 (rate 1): 1.4e-6, 1.68e-5, 1.87e-4 (the same at accuracy
    # 1e-5: not time-stepping error). What does not scale with the rate (~3e-5 at strain 0.01,
    # decaying) is the mesh: the two paths remesh at different strains (the quasi-static path
    # in steps of 0.002 differs from the one in steps of 0.01 by 2.6e-5 at strain 0.02), so the
    # comparison is at 0.05, where that has died out (1.4e-6 at lambda 1e-4 bounds it).
    qs = _quasi_static(quiet, 0.05, 5)
    lags = []
    for lam in ("1e-4", "1e-3", "1e-2"):
        q = quiet()
        s, x, r = _series(q, RELAXED + f"set lambda {lam}\nshear 0.05 rate 1\n")
        assert r["t1"] == 0 and s[-1] == pytest.approx(0.05)
        lags.append(abs(float(x[-1]) - float(qs[1][-1])))
    trace = _trace(q)
    assert lags[0] <= 5e-6 * trace  # the slowest run is on the quasi-static curve (8e-7)
    # tenfold rate, tenfold lag: measured 12x between 1e-3 and 1e-2 (the lag is still growing
    # towards its steady value over 0.05 of strain at the higher rate); 8-15 is linear within
    # that and excludes both no dependence (1) and a quadratic one (100)
    assert 8.0 <= lags[2] / lags[1] <= 15.0, lags


@pytest.mark.slow
def test_lambda_scaling_over_the_paper_window_and_what_breaks_it(quiet):
    # the runs in full: shear 0.3 (~20 s the pair). Measured: max |sxy_A - sxy_B| =
    # 1.1e-6 (6e-7 of the trace), both within 1.3e-4 of the quasi-static path (30 steps).
    (sa, xa, ra, qa), (sb, xb, rb, qb) = _lambda_pair(quiet, 0.3)
    trace = _trace(qa)
    assert np.max(np.abs(xa - xb)) <= 1e-5 * trace
    qs = _quasi_static(quiet, 0.3, 30)
    assert np.max(np.abs(np.interp(qs[0], sa, xa) - qs[1])) <= 1e-4 * trace
    # what breaks it: D_m set to a number carries its own time (Eq. 5 is a rate), so at
    # lambda 1e-4 the lambda-1 value 3.33 exchanges 1e4 times slower relative to the drag
    q = quiet()
    s, x, _r = _series(q, RELAXED + "set lambda 1e-4\nset D_m 3.333333\nshear 0.3 rate 1\n")
    assert np.max(np.abs(np.interp(sb, s, x) - xb)) > 10 * np.max(np.abs(xa - xb))


def test_E_hat_to_zero_is_the_constant_tension_froth(quiet):
    # gamma = 1 - E_hat ln Gamma: the tensions differ from 1 by E_hat |ln Gamma| (< 1 here), so
    # the stress by at most E_hat x the trace; the surfactant rates (Eq. 3, Eq. 5) vanish with
    # E_hat, so the integrator takes the same steps and the difference is linear in E_hat.
    # Measured: 3.170e-9 at 1e-8 and 3.170e-7 at 1e-6 (92 steps each, as E_hat 0).
    runs = {}
    for e in ("0", "1e-8", "1e-6"):
        q = quiet()
        runs[e] = _series(q, RELAXED + f"set E_hat {e}\nshear 0.3 rate 1\n")
    trace = _trace(q)
    s0, x0, r0 = runs["0"]
    d = {}
    for e in ("1e-8", "1e-6"):
        s, x, r = runs[e]
        assert r["steps"] == r0["steps"] and np.array_equal(s, s0)
        d[e] = float(np.max(np.abs(x - x0)))
        assert d[e] <= float(e) * trace
    # linear in E_hat to 1% (a second-order term would be E_hat^2 relative: 1e-6 of it)
    assert d["1e-6"] / d["1e-8"] == pytest.approx(100.0, rel=1e-2)


def test_mu_hat_to_infinity_freezes_the_surfactant(quiet):
    # mu_hat -> infinity: Eq. 3 gives v_t = (d gamma/ds) / mu -> 0 and D_m auto = 1 / (mu_hat
    # lambda sqrt(A_av)) -> 0, so every segment keeps its surfactant and Gamma changes only by
    # stretching. A honeycomb sheared by 0.01 and relaxed for t = 1 (11 T_lambda) then sits at
    # the fixed-mass rest state, modulus (1 + 3 E_hat)/(1 + E_hat) G0 = 2 G0 = 0.93060
    # (docs/equilibrium.md); at mu_hat 1 the exchange equalises the tensions and it is G0.
    # The exchange over the relaxation moves G by ~ D_m E_hat t / l ~ 1/mu_hat: measured
    # 0.90615 at mu_hat 1e3 (2.6%), 0.930568 at 1e6 (4.0e-5), 0.465302 at 1.
    G = {}
    for mu in ("1", "1e3", "1e6"):
        q = quiet()
        q.run(f"honeycomb 4 4 area 0.09\nset mu_hat {mu}\nshear 0.01 rate 1\nrelax 1\nstress\n")
        r = q.session.results[-1]
        G[mu] = r["sxy"] / r["strain"]
    frozen = 2 * G0
    assert G["1e6"] == pytest.approx(frozen, rel=1e-4)  # 2.5x the 4.0e-5 measured
    off_3, off_6 = frozen - G["1e3"], frozen - G["1e6"]
    assert off_3 > 0 and off_6 > 0
    # ~1/mu_hat (1000); measured 660: the exchange over the relaxation is not linear in
    # time at 1e3 (2.6% relaxed); 300-3000 excludes no dependence and 1/mu_hat^2
    assert 300 <= off_3 / off_6 <= 3000
    assert G["1"] == pytest.approx(G0, rel=1e-4)  # exchange at work: one tension, G0


def test_D_m_to_infinity_is_one_tension_at_every_vertex(quiet):
    # D_m -> infinity: Eq. 5 equalises the tensions of the films at every vertex; on a
    # honeycomb every segment touches a vertex, so all tensions are one, gamma* = 1 - E_hat
    # ln(M / L) = 1 + O(strain^2) (the total length changes at second order under shear), and
    # the rate response is the constant-tension one (E_hat 0). The gap closes as 1/D_m:
    # measured max |sxy - sxy(E_hat 0)| = 1.40e-4, 1.46e-5, 1.93e-6 at D_m 1e2, 1e3, 1e4. At
    # the default accuracy the integration error (3e-5) would hide the last two: accuracy
    # 1e-6 (what `accuracy` is for) resolves them.
    acc = "set accuracy 1e-6\n"
    base = "honeycomb 4 4 area 0.09\n"
    _s0, x0, _r = _series(quiet(), base + acc + "set E_hat 0\nshear 0.01 rate 1\n")
    gaps, spreads = [], []
    for dm in ("1e2", "1e3", "1e4"):
        q = quiet()
        s, x, _r = _series(q, base + acc + f"set D_m {dm}\nshear 0.01 rate 1\n")
        gaps.append(float(np.max(np.abs(np.interp(_s0, s, x) - x0))))
        gam = seg_tensions(q.session.foam, 1.0)
        spreads.append(float(np.max(gam) - np.min(gam)))
    # each tenfold D_m closes the gap at least 5x (ideal 10x; measured 9.6x and 7.6x)
    assert gaps[0] / gaps[1] >= 5 and gaps[1] / gaps[2] >= 5, gaps
    assert gaps[2] <= 5e-4 * float(np.max(np.abs(x0)))  # measured 3.0e-4 of sxy at 1e4
    # the limit itself: the tensions at the end are one to ~1/D_m (measured spreads 3.9e-5 and
    # 3.9e-6 at 1e3 and 1e4; 5.7e-3 at D_m auto = 3.33)
    assert spreads[1] / spreads[2] >= 5 and spreads[2] <= 1e-5, spreads


def test_D_m_to_infinity_on_a_disordered_foam_equalises_each_vertex_not_the_foam(quiet):
    # On a Voronoi foam with curved films the limit is equal tensions among each vertex's
    # films; along a film Eq. 3 still relaxes the tension at the finite rate of mu_hat, so the
    # foam as a whole keeps a spread. After shear 0.05 rate 1 (voronoi 16 seed 1 area 0.09)
    # the largest spread at a vertex was measured 7.2e-4, 7.3e-5, 8.5e-6 at D_m 1e2, 1e3,
    # 1e4 (1.6e-2 at D_m auto), while the spread over the foam stays 8.6e-3, 7.9e-3, 7.8e-3.
    at_vertex, overall = [], []
    for dm in ("1e2", "1e3", "1e4"):
        q = quiet()
        q.run(RELAXED + f"set D_m {dm}\nshear 0.05 rate 1\n")
        foam = q.session.foam
        gam = seg_tensions(foam, 1.0)
        worst = 0.0
        for v in np.flatnonzero(foam.is_vertex):
            g = gam[(foam.seg_a == v) | (foam.seg_b == v)]
            worst = max(worst, float(np.max(g) - np.min(g)))
        at_vertex.append(worst)
        overall.append(float(np.max(gam) - np.min(gam)))
    # each tenfold D_m: at least 5x closer at the vertices (ideal 10x; measured 9.8x, 8.6x)
    assert at_vertex[0] / at_vertex[1] >= 5 and at_vertex[1] / at_vertex[2] >= 5, at_vertex
    # ... and the foam-wide spread is what Eq. 3 leaves: it converges (to 2%), not to zero
    assert overall[2] == pytest.approx(overall[1], rel=2e-2) and overall[2] > 100 * at_vertex[2]
