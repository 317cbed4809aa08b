"""froth.analysis against closed forms: each test states its number, tolerance and why."""

from __future__ import annotations

import math

import numpy as np
import pytest

from froth import analysis as an
from froth.errors import FrothError


def cycles(omega, n_cycles, per_cycle, t0=0.0):
    """Uniform times over n_cycles periods starting at t0, both ends included."""
    period = 2 * math.pi / omega
    return np.linspace(t0, t0 + n_cycles * period, int(round(n_cycles * per_cycle)) + 1)


def elastoplastic(strain, G, sigma_y):
    """Ideal elastic-perfectly-plastic stress by exact return mapping (strain monotone per step)."""
    s = np.zeros_like(strain)
    for i in range(1, len(strain)):
        s[i] = min(max(s[i - 1] + G * (strain[i] - strain[i - 1]), -sigma_y), sigma_y)
    return s


def elastoplastic_moduli(G, sigma_y, eps0):
    """Closed form of docs/analysis.md: phi = arccos(1 - 2 r), r = sigma_y / (G eps0)."""
    r = sigma_y / (G * eps0)
    phi = math.acos(1 - 2 * r)
    return G / math.pi * (phi - math.sin(phi) * math.cos(phi)), 4 * sigma_y / (math.pi * eps0) * (
        1 - r
    )


# ------------------------------------------------------------------ modulus
def test_modulus_of_a_line_is_exact():
    # sigma = 1.7 eps + 0.2: the least-squares slope of exact data is the slope, up to
    # rounding (1e-12), and the residuals vanish so stderr is rounding-level (< 1e-12).
    eps = np.linspace(0, 1, 201)
    G, err = an.modulus(eps, 1.7 * eps + 0.2)
    assert G == pytest.approx(1.7, abs=1e-12)
    assert err < 1e-12


def test_modulus_uses_only_the_window():
    # slope 1 inside [0.05, 0.35], slope 100 outside: only the window counts (1e-12).
    eps = np.linspace(0, 2, 2001)
    sig = np.where(eps <= 0.35, eps, 0.35 + 100 * (eps - 0.35))
    assert an.modulus(eps, sig)[0] == pytest.approx(1.0, abs=1e-12)
    # and a window of our choosing picks the other branch
    assert an.modulus(eps, sig, window=(0.5, 1.5))[0] == pytest.approx(100.0, abs=1e-9)


def test_modulus_stderr_matches_the_analytic_value():
    # With white noise of sd s_n on the stress, the slope's standard error is
    # s_n / sqrt(sum (x - xbar)^2). Over 400 realisations (fixed seed):
    #  - the mean reported stderr matches it within 1% (one stderr estimate has relative sd
    #    1/sqrt(2(n-2)) ~ 2.6% for n = 751 points; the mean of 400 has 0.13%, so 1% is > 7 sd);
    #  - the sd of the 400 slopes matches it within 15% (relative sd 1/sqrt(2*399) = 3.5%, 4 sd).
    rng = np.random.default_rng(7)
    eps = np.linspace(0, 0.4, 1001)
    sel = (eps >= 0.05) & (eps <= 0.35)
    noise = 0.02
    analytic = noise / math.sqrt(np.sum((eps[sel] - eps[sel].mean()) ** 2))
    fits = np.array(
        [an.modulus(eps, 0.9 * eps + rng.normal(0, noise, eps.shape)) for _ in range(400)]
    )
    assert fits[:, 1].mean() == pytest.approx(analytic, rel=0.01)
    assert fits[:, 0].std(ddof=1) == pytest.approx(analytic, rel=0.15)
    assert fits[:, 0].mean() == pytest.approx(0.9, abs=4 * analytic / math.sqrt(400))


def test_modulus_rejects_bad_input():
    eps = np.linspace(0, 1, 101)
    with pytest.raises(FrothError, match="at least 3"):
        an.modulus(eps, eps, window=(0.101, 0.115))  # holds 0.11 only
    with pytest.raises(FrothError, match="101 values but stress has 100"):
        an.modulus(eps, eps[:-1])
    bad = eps.copy()
    bad[40] = np.nan
    with pytest.raises(FrothError, match="non-finite value .* index 40"):
        an.modulus(eps, bad)
    with pytest.raises(FrothError, match="empty"):
        an.modulus(eps, eps, window=(0.3, 0.1))


# ------------------------------------------------------------------ yield, max
def test_yield_stress_of_a_known_plateau():
    # for strain > 3 the stress is 0.4 + 0.05 sin(8 pi eps): eight whole periods sampled
    # uniformly on (3, 5], so the sample mean is 0.4 and the population sd 0.05/sqrt(2)
    # exactly (discrete sin^2 sums over whole periods), to rounding: 1e-12.
    eps = np.linspace(0, 5, 5001)
    sig = np.where(eps > 3, 0.4 + 0.05 * np.sin(8 * np.pi * eps), 2.0 * eps)
    mean, sd = an.yield_stress(eps, sig)
    assert mean == pytest.approx(0.4, abs=1e-12)
    assert sd == pytest.approx(0.05 / math.sqrt(2), abs=1e-12)
    with pytest.raises(FrothError, match="strain > 6"):
        an.yield_stress(eps, sig, after=6)


def test_max_stress_finds_the_overshoot():
    # sigma = sM (eps/eM) exp(1 - eps/eM) peaks at eps = eM with value sM; eM = 0.8 is on the
    # grid, so both are exact to rounding (1e-14).
    eps = np.linspace(0, 5, 501)
    sig = 0.7 * (eps / 0.8) * np.exp(1 - eps / 0.8)
    sM, eM = an.max_stress(eps, sig)
    assert sM == pytest.approx(0.7, abs=1e-14)
    assert eM == pytest.approx(0.8, abs=1e-14)


# ------------------------------------------------------------------ oscillation
def test_kelvin_voigt_moduli():
    # sigma = G eps + eta d eps/dt with eps = eps0 sin wt gives G' = G, G'' = eta w exactly
    # (Eq. 8); the trapezoid rule over whole periods of a trigonometric polynomial is exact to
    # rounding, so 1e-9 (the brief asks 1e-6).
    G, eta, eps0, w = 1.3, 0.45, 0.8, 2.0
    t = cycles(w, 5, 2000)
    sig = G * eps0 * np.sin(w * t) + eta * eps0 * w * np.cos(w * t)
    G1, G2 = an.moduli(t, sig, eps0, w)
    assert G1 == pytest.approx(G, abs=1e-9)
    assert G2 == pytest.approx(eta * w, abs=1e-9)
    F1, F2 = an.moduli_fit(t, sig, eps0, w)
    assert F1 == pytest.approx(G, abs=1e-9)
    assert F2 == pytest.approx(eta * w, abs=1e-9)


def test_phase_shifted_sinusoid_reads_eq8_not_eq9_as_printed():
    # sigma = s0 sin(wt + d) = s0 (cos d sin wt + sin d cos wt), so by Eq. 8
    # G' = (s0/eps0) cos d and G'' = (s0/eps0) sin d; the printed Eq. 9 has them swapped
    # (docs/analysis.md). d = 0.3 makes the two readings differ by 0.83, far above 1e-9.
    s0, eps0, w, d = 2.0, 0.5, 0.7, 0.3
    t = cycles(w, 4, 1000)
    G1, G2 = an.moduli(t, s0 * np.sin(w * t + d), eps0, w)
    assert G1 == pytest.approx(s0 / eps0 * math.cos(d), abs=1e-9)
    assert G2 == pytest.approx(s0 / eps0 * math.sin(d), abs=1e-9)


def test_nonuniform_sampling_offset_start_and_partial_last_cycle():
    # random sample times from t0 = 0.37 over 4.6 periods: cycles 2-4 are used, the 0.6 cycle
    # tail is dropped. With ~20k random samples per cycle the trapezoid error is O(h^2) ~ 1e-8;
    # tolerance 1e-6.
    G, eta, eps0, w = 1.3, 0.45, 0.8, 3.0
    T = 2 * math.pi / w
    rng = np.random.default_rng(3)
    t0 = 0.37
    t = np.sort(np.concatenate([[t0, t0 + 4.6 * T], t0 + 4.6 * T * rng.random(92000)]))
    sig = G * eps0 * np.sin(w * t) + eta * eps0 * w * np.cos(w * t)
    ref = an.moduli(t, sig, eps0, w)
    assert ref[0] == pytest.approx(G, abs=1e-6)
    assert ref[1] == pytest.approx(eta * w, abs=1e-6)
    assert an.moduli_fit(t, sig, eps0, w) == pytest.approx((G, eta * w), abs=1e-6)
    # junk in the first cycle (a transient) and in the partial last cycle changes nothing:
    junk = sig.copy()
    junk[t < t0 + 0.999 * T] = 50.0
    junk[t > t0 + 4.001 * T] = -80.0
    assert an.moduli(t, junk, eps0, w) == pytest.approx(ref, abs=1e-12)
    # ...but junk inside the analysed cycles does change it (the test above can fail)
    junk[(t > t0 + 2 * T) & (t < t0 + 2.1 * T)] = 50.0
    assert abs(an.moduli(t, junk, eps0, w)[0] - ref[0]) > 0.1


def test_oscillation_started_at_t0_after_a_relaxation():
    # froth.kernel.protocols.oscillate runs strain = strain0 + amp sin(w (t - t0)) from the foam's
    # clock t0. A record of 2.7 time units of relaxation (junk stress) then 3 cycles: with
    # t0 the phase and the cycle count start at t0, and G' = G, G'' = eta w to 1e-9 (uniform
    # samples, whole cycles). Without t0 the phase is off by w t0 = 5.4 rad: G' is wrong by
    # far more than 1e-9 (here by > 0.5).
    G, eta, eps0, w, t0 = 1.3, 0.45, 0.8, 2.0, 2.7
    t = np.concatenate([np.linspace(0, t0, 500, endpoint=False), cycles(w, 3, 4000, t0=t0)])
    x = w * (t - t0)
    sig = np.where(t < t0, 7.0, G * eps0 * np.sin(x) + eta * eps0 * w * np.cos(x))
    G1, G2 = an.moduli(t, sig, eps0, w, t0=t0)
    assert (G1, G2) == pytest.approx((G, eta * w), abs=1e-9)
    assert an.moduli_fit(t, sig, eps0, w, t0=t0) == pytest.approx((G, eta * w), abs=1e-9)
    assert abs(an.moduli(t[t >= t0], sig[t >= t0], eps0, w)[0] - G) > 0.5
    le, _ = an.lissajous(t, eps0 * np.sin(x), sig, w, cycle=1, t0=t0)
    assert le[0] == pytest.approx(0.0, abs=1e-12) and le.max() == pytest.approx(eps0, abs=1e-6)
    assert len(le) == 4001


def test_moduli_needs_a_whole_cycle_after_the_first():
    w = 1.0
    t = cycles(w, 1.9, 1000)
    with pytest.raises(FrothError, match="at least 2 whole cycles"):
        an.moduli(t, np.sin(w * t), 1.0, w)
    # exactly two cycles (float end point) is enough: G' = 1 for sigma = sin wt, eps0 = 1
    t = cycles(w, 2, 1000)
    assert an.moduli(t, np.sin(w * t), 1.0, w)[0] == pytest.approx(1.0, abs=1e-9)
    with pytest.raises(FrothError, match="increase strictly"):
        an.moduli(t[::-1], np.sin(w * t), 1.0, w)
    with pytest.raises(FrothError, match="freq must be a positive"):
        an.moduli(t, np.sin(w * t), 1.0, 0.0)


@pytest.mark.parametrize("eps0", [0.3, 1.0, 3.0])
def test_elastoplastic_moduli_match_the_closed_form(eps0):
    # The steady loop of an ideal elastic-perfectly-plastic material (G = 2, sigma_y = 0.5,
    # eps_y = 0.25 < eps0) is a parallelogram; docs/analysis.md derives
    # G' = (G/pi)(phi - sin phi cos phi), G'' = (4 sigma_y/(pi eps0))(1 - eps_y/eps0),
    # cos phi = 1 - 2 eps_y/eps0. The first cycle's quarter-cycle transient is discarded.
    # With 20k samples per cycle the trapezoid error at the loop's corners is O(h^2) ~ 1e-9
    # (measured 3e-9 at 20k, 3e-7 at 2k): tolerance 1e-6.
    G, sigma_y, w = 2.0, 0.5, 1.3
    t = cycles(w, 4, 20000)
    sig = elastoplastic(eps0 * np.sin(w * t), G, sigma_y)
    G1, G2 = an.moduli(t, sig, eps0, w)
    want1, want2 = elastoplastic_moduli(G, sigma_y, eps0)
    assert G1 == pytest.approx(want1, abs=1e-6)
    assert G2 == pytest.approx(want2, abs=1e-6)
    # the sinusoid fit over whole cycles is the same projection (sin, cos, 1 orthogonal),
    # so it agrees with the first harmonic even for this nonlinear loop: 1e-9
    assert an.moduli_fit(t, sig, eps0, w) == pytest.approx((G1, G2), abs=1e-9)
    # energy check: pi eps0^2 G'' is the parallelogram's area 4 sigma_y (eps0 - eps_y)
    assert math.pi * eps0**2 * want2 == pytest.approx(4 * sigma_y * (eps0 - sigma_y / G), rel=1e-14)


def test_elastoplastic_limits():
    # eps0 -> eps_y: no plastic flow, G' -> G, G'' -> 0; eps0 >> eps_y: G' ~ (16/3pi) G r^(3/2)
    # (phi ~ 2 sqrt r), G'' ~ 4 sigma_y/(pi eps0). Relative 1e-6 at the ends of the range.
    G, sy = 2.0, 0.5
    g1, g2 = elastoplastic_moduli(G, sy, sy / G * (1 + 1e-12))
    assert g1 == pytest.approx(G, rel=1e-5) and g2 == pytest.approx(0, abs=1e-9)
    eps0 = 1e4
    r = sy / (G * eps0)
    g1, g2 = elastoplastic_moduli(G, sy, eps0)
    assert g1 == pytest.approx(16 / (3 * math.pi) * G * r**1.5, rel=1e-3)
    assert g2 == pytest.approx(4 * sy / (math.pi * eps0), rel=1e-4)


def test_harmonic_ratio():
    # pure sinusoid: I3/I1 = 0 (rounding, 1e-10). Square wave sign(sin wt) = (4/pi) sum
    # sin(k wt)/k over odd k: I3/I1 = 1/3; the jumps cost O(h) in the trapezoid rule,
    # h = 1/20000 cycle, so tolerance 1e-3.
    w = 2.5
    t = cycles(w, 3, 20000, t0=0.1)
    assert an.harmonic_ratio(t, 0.7 * np.sin(w * t + 0.4), w) < 1e-10
    sq = np.sign(np.sin(w * t))
    assert an.harmonic_ratio(t, sq, w) == pytest.approx(1 / 3, abs=1e-3)


def test_lissajous_returns_one_closed_cycle():
    # cycle 2 of eps0 sin(wt): 1000 samples + the interpolated end, closes to rounding (1e-12),
    # spans -eps0..eps0 (grid hits the extremes: 1e-12).
    w, eps0 = 1.0, 0.6
    t = cycles(w, 3, 1000)
    e = eps0 * np.sin(w * t)
    s = 0.2 * np.cos(w * t)
    le, ls = an.lissajous(t, e, s, w, cycle=2)
    assert len(le) == 1001
    assert le[0] == pytest.approx(le[-1], abs=1e-12) and ls[0] == pytest.approx(ls[-1], abs=1e-12)
    assert le.max() == pytest.approx(eps0, abs=1e-12)
    assert le.min() == pytest.approx(-eps0, abs=1e-12)
    with pytest.raises(FrothError, match="cycle 4 is not in the record"):
        an.lissajous(t, e, s, w, cycle=4)


# ------------------------------------------------------------------ Herschel-Bulkley
HB = {"sigma0": 0.3, "K": 0.5, "n": 0.4}
RATES = np.logspace(-1, 0, 10)  # the paper's range of shear rates


def hb(rates):
    return HB["sigma0"] + HB["K"] * rates ** HB["n"]


def test_herschel_bulkley_noise_free_is_exact():
    # exact data: the fit reaches the true parameters to the optimiser's tolerance (1e-6)
    fit = an.herschel_bulkley(RATES, hb(RATES))
    for k, v in HB.items():
        assert fit[k] == pytest.approx(v, abs=1e-6)


def test_herschel_bulkley_errors_are_calibrated():
    # noise sd 0.005 with sigma_err = 0.005: across 300 seeds the pulls (fit - true)/err of
    # each parameter have sd 1 within 20% (sampling sd of an sd from 300 draws is 4%, and the
    # model's nonlinearity adds a few % more), and each single fit is within 5 of its errors.
    rng = np.random.default_rng(11)
    err = np.full(len(RATES), 0.005)
    pulls = {k: [] for k in HB}
    for _ in range(300):
        fit = an.herschel_bulkley(RATES, hb(RATES) + rng.normal(0, 0.005, len(RATES)), err)
        for k, v in HB.items():
            assert abs(fit[k] - v) < 5 * fit[k + "_err"]
            pulls[k].append((fit[k] - v) / fit[k + "_err"])
    for k in HB:
        assert np.std(pulls[k]) == pytest.approx(1.0, abs=0.2), k


def test_herschel_bulkley_rejects_bad_input():
    with pytest.raises(FrothError, match="at least 4"):
        an.herschel_bulkley(RATES[:3], hb(RATES[:3]))
    with pytest.raises(FrothError, match="positive"):
        an.herschel_bulkley(-RATES, hb(RATES))
    with pytest.raises(FrothError, match="sigma_err"):
        an.herschel_bulkley(RATES, hb(RATES), np.zeros(len(RATES)))
