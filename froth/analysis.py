"""Rheology from stress series: plain functions, arrays in, floats out (see docs/analysis.md).

Nothing here knows about foams: every function works on any recorded series, simulated or
experimental. Units are whatever the caller's are; the paper's are dimensionless stress
sigma / (gamma_eq / sqrt(A_av)), dimensionless strain and time in units of lambda.

Shear (paper section 3): ``modulus`` (slope over a strain window), ``yield_stress`` (plateau
mean and spread), ``max_stress`` (the overshoot), ``herschel_bulkley`` (flow-curve fit).
Oscillation (section 4), strain = amp * sin(freq * t) with ``freq`` the angular frequency:
``moduli`` (first Fourier harmonic over whole cycles after the first), ``moduli_fit`` (the
sinusoid fit of Eqs. 8-9), ``harmonic_ratio`` (I3/I1) and ``lissajous`` (one cycle's loop).
Bad input raises FrothError with a plain message.
"""

from __future__ import annotations

import math

import numpy as np

from froth.errors import FrothError

# A record that stops within this fraction of a period short of a whole cycle (float rounding
# in t = k * 2 pi / omega) still counts the cycle as whole.
CYCLE_RTOL = 1e-9
# The fewest samples a cycle (period / the largest gap between samples over the analysed
# cycles) that ``moduli``, ``moduli_fit`` and ``harmonic_ratio`` accept. Measured on a clean
# sinusoid (G'' = 0.1 G') sampled evenly from a random phase, worst of 20: the first-harmonic
# error is about 0.14 / n^2 of |G*| (4 samples: 3.6e-2, 8: 5.3e-3, 12: 1.6e-3, 16: 7.0e-4,
# 20: 3.6e-4; with a strong 3rd and 5th harmonic 1.4e-3 at 16), and at 2 samples a cycle it
# is the whole modulus (9.8e-1). 16 keeps a clean sinusoid within the default accuracy, 1e-3
# (docs/analysis.md); froth's oscillate records 20 a cycle at least (steps_per_cycle).
MIN_SAMPLES_PER_CYCLE = 16


# ------------------------------------------------------------------ input checks
def _series(name: str, x, min_len: int = 1) -> np.ndarray:
    """x as a finite 1-D float array of at least ``min_len`` values, else FrothError."""
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as err:
        raise FrothError(f"{name} must be an array of numbers ({err})") from None
    if a.ndim != 1:
        raise FrothError(f"{name} must be one-dimensional, not of shape {a.shape}")
    if len(a) < min_len:
        raise FrothError(f"{name} has {len(a)} values; at least {min_len} are needed")
    bad = ~np.isfinite(a)
    if bad.any():
        i = int(np.argmax(bad))
        raise FrothError(f"{name} has a non-finite value ({a[i]}) at index {i}")
    return a


def _pair(xname: str, x, yname: str, y, min_len: int = 1) -> tuple[np.ndarray, np.ndarray]:
    a, b = _series(xname, x, min_len), _series(yname, y, min_len)
    if len(a) != len(b):
        raise FrothError(f"{xname} has {len(a)} values but {yname} has {len(b)}")
    return a, b


def _positive(name: str, v) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise FrothError(f"{name} must be a number, not {v!r}") from None
    if not (math.isfinite(f) and f > 0):
        raise FrothError(f"{name} must be a positive number, not {v!r}")
    return f


def _nonzero(name: str, v) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise FrothError(f"{name} must be a number, not {v!r}") from None
    if not (math.isfinite(f) and f != 0):
        raise FrothError(f"{name} must be a non-zero number, not {v!r}")
    return f


def _times(t, stress) -> tuple[np.ndarray, np.ndarray]:
    t, s = _pair("t", t, "stress", stress, min_len=2)
    if np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0))
        raise FrothError(f"t must increase strictly; t[{i + 1}] = {t[i + 1]} after t[{i}] = {t[i]}")
    return t, s


# ------------------------------------------------------------------ simple shear
def modulus(strain, stress, window=(0.05, 0.35)) -> tuple[float, float]:
    """Shear modulus G: least-squares slope of stress against strain in a strain window.

    strain, stress: (N,) arrays (stress in the caller's units, strain dimensionless).
    window: (lo, hi); the points with lo <= strain <= hi are fitted by stress = G strain + c
    (the intercept absorbs any pre-stress). Returns (G, stderr) in stress units, stderr the
    usual standard error of the slope, sqrt(sum r^2 / (n - 2) / sum (x - x_mean)^2).
    The paper's section 3.3 uses the default window 0.05 <= strain <= 0.35.
    """
    x, y = _pair("strain", strain, "stress", stress)
    try:
        lo, hi = (float(w) for w in window)
    except (TypeError, ValueError):
        raise FrothError(f"window must be a pair (lo, hi), not {window!r}") from None
    if not lo < hi:
        raise FrothError(f"window ({lo}, {hi}) is empty: lo must be below hi")
    sel = (x >= lo) & (x <= hi)
    n = int(sel.sum())
    if n < 3:
        raise FrothError(
            f"the strain window [{lo}, {hi}] holds {n} point(s); a slope with an error needs "
            "at least 3"
        )
    xs, ys = x[sel], y[sel]
    dx = xs - xs.mean()
    sxx = float(np.dot(dx, dx))
    if sxx == 0.0:
        raise FrothError(f"all {n} points in the strain window have the same strain")
    slope = float(np.dot(dx, ys - ys.mean()) / sxx)
    resid = ys - ys.mean() - slope * dx
    stderr = math.sqrt(float(np.dot(resid, resid)) / (n - 2) / sxx)
    return slope, stderr


def yield_stress(strain, stress, after=3.0) -> tuple[float, float]:
    """Yield stress sigma_Y: mean and standard deviation of the stress where strain > after.

    strain, stress: (N,) arrays. Returns (mean, std) in stress units; std is the population
    standard deviation (ddof = 0) of the recorded stress, a measure of the fluctuations of the
    flowing foam (the paper's Fig. 7 error bars), not the standard error of the mean.
    The paper's section 3.4 uses after = 3. At least 2 points must lie beyond ``after``.
    """
    x, y = _pair("strain", strain, "stress", stress)
    after = float(after)
    sel = x > after
    n = int(sel.sum())
    if n < 2:
        raise FrothError(
            f"{n} point(s) have strain > {after} (the largest strain is {x.max():.6g}); "
            "the plateau needs at least 2"
        )
    ys = y[sel]
    return float(ys.mean()), float(ys.std())


def max_stress(strain, stress) -> tuple[float, float]:
    """The stress overshoot sigma_M: (largest stress, the strain where it first occurs).

    strain, stress: (N,) arrays; returns floats in stress and strain units.
    """
    x, y = _pair("strain", strain, "stress", stress)
    i = int(np.argmax(y))
    return float(y[i]), float(x[i])


def _hb(rate, sigma0, K, n):
    return sigma0 + K * np.power(rate, n)


def herschel_bulkley(rates, sigma_y, sigma_err=None) -> dict[str, float]:
    """Fit the flow curve sigma = sigma0 + K * rate**n (Herschel-Bulkley).

    rates: (N,) positive shear rates; sigma_y: (N,) plateau stresses (e.g. ``yield_stress``
    means); sigma_err: (N,) their standard errors, or None for unweighted least squares.
    N >= 4. Returns dict with ``sigma0``, ``K``, ``n``, their standard errors ``sigma0_err``,
    ``K_err``, ``n_err`` (square roots of the diagonal of scipy.optimize.curve_fit's
    covariance; with sigma_err the errors are taken as absolute), ``cov`` (3, 3) and ``chi2``
    (the weighted residual sum of squares). Bounds: sigma0 >= 0, K >= 0, 0.01 <= n <= 5.
    """
    from scipy.optimize import curve_fit  # slow to import; only this fit needs it

    r, s = _pair("rates", rates, "sigma_y", sigma_y, min_len=4)
    if np.any(r <= 0):
        raise FrothError("rates must all be positive for a Herschel-Bulkley fit")
    if len(np.unique(r)) < 3:
        raise FrothError("a Herschel-Bulkley fit needs at least 3 distinct rates")
    err = None
    if sigma_err is not None:
        err = _series("sigma_err", sigma_err)
        if len(err) != len(r):
            raise FrothError(f"rates has {len(r)} values but sigma_err has {len(err)}")
        if np.any(err <= 0):
            raise FrothError("sigma_err must be positive (drop or floor zero errors)")
    # initial guess: sigma0 a little below the smallest stress, n = 1/2, K through the largest
    n0 = 0.5
    sigma0_0 = max(0.0, float(s.min()) - 0.1 * float(np.ptp(s)))
    K0 = max(float(s.max()) - sigma0_0, 1e-12) / float(r.max()) ** n0
    try:
        popt, pcov = curve_fit(
            _hb,
            r,
            s,
            p0=[sigma0_0, K0, n0],
            sigma=err,
            absolute_sigma=err is not None,
            bounds=([0.0, 0.0, 0.01], [np.inf, np.inf, 5.0]),
            maxfev=20000,
        )
    except (RuntimeError, ValueError) as e:
        raise FrothError(f"the Herschel-Bulkley fit did not converge: {e}") from None
    resid = s - _hb(r, *popt)
    if err is not None:
        resid = resid / err
    perr = np.sqrt(np.diag(pcov))
    return {
        "sigma0": float(popt[0]),
        "K": float(popt[1]),
        "n": float(popt[2]),
        "sigma0_err": float(perr[0]),
        "K_err": float(perr[1]),
        "n_err": float(perr[2]),
        "cov": pcov,
        "chi2": float(np.dot(resid, resid)),
    }


# ------------------------------------------------------------------ oscillation
def _origin(t: np.ndarray, t0) -> tuple[float, float]:
    """(phase reference, cycle origin): strain = amp sin(omega (t - ref)); cycles are counted
    from t[0], or from t0 when the record starts before the oscillation did."""
    if t0 is None:
        return 0.0, float(t[0])
    try:
        ref = float(t0)
    except (TypeError, ValueError):
        raise FrothError(f"t0 must be a number, not {t0!r}") from None
    if not math.isfinite(ref):
        raise FrothError(f"t0 must be finite, not {t0!r}")
    return ref, max(float(t[0]), ref)


def _cycle_window(
    t: np.ndarray, omega: float, origin: float, skip: int = 1
) -> tuple[float, float, int]:
    """(start, end, N): the N >= 1 whole periods after the first ``skip``, from ``origin``."""
    period = 2 * math.pi / omega
    total = (t[-1] - origin) / period
    whole = math.floor(total + CYCLE_RTOL * max(1.0, total))
    n = whole - skip
    if n < 1:
        raise FrothError(
            f"the record spans {total:.4g} period(s) of 2 pi / omega = {period:.6g}; at least "
            f"{skip + 1} whole cycles are needed (the first is discarded as a transient)"
        )
    start = origin + skip * period
    return start, min(start + n * period, float(t[-1])), n


def _check_resolved(t: np.ndarray, a: float, b: float, period: float) -> None:
    """Refuse a record whose samples over [a, b] are too sparse for a first harmonic: fewer
    than MIN_SAMPLES_PER_CYCLE a period where they are sparsest (its largest gap)."""
    i0 = max(int(np.searchsorted(t, a, side="right")) - 1, 0)
    i1 = min(int(np.searchsorted(t, b, side="left")), len(t) - 1)
    gap = float(np.max(np.diff(t[i0 : i1 + 1]))) if i1 > i0 else math.inf
    per_cycle = period / gap
    need = MIN_SAMPLES_PER_CYCLE
    if per_cycle < need * (1.0 - 1e-6):
        raise FrothError(
            f"the record has {per_cycle:.3g} samples a cycle where it is sparsest (a gap of "
            f"{gap:.3g} in a period of {period:.3g}); the first harmonic needs at least {need} "
            "(fewer alias the response: G'' can come out negative)",
            hint="record the oscillation more finely (froth's oscillate records at least "
            "steps_per_cycle samples a cycle, 20 by default: `set steps_per_cycle` raises it)",
        )


def _clip(t: np.ndarray, y: np.ndarray, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """The samples of y(t) in [a, b], with linearly interpolated end points at a and b."""
    inside = (t > a) & (t < b)
    ya, yb = np.interp([a, b], t, y)
    return np.concatenate([[a], t[inside], [b]]), np.concatenate([[ya], y[inside], [yb]])


def _trapezoid(y: np.ndarray, x: np.ndarray) -> float:
    return float(0.5 * np.sum((y[1:] + y[:-1]) * np.diff(x)))


def _harmonic(t: np.ndarray, s: np.ndarray, omega: float, k: int, t0) -> tuple[float, float]:
    """(a_k, b_k) with s ~ sum_k a_k sin(k w (t - ref)) + b_k cos(k w (t - ref)).

    a_k = (omega / (pi N)) * integral s sin(k omega (t - ref)) dt over the N whole cycles after
    the first, b_k likewise with cos; trapezoid rule, the window's ends interpolated linearly.
    """
    ref, origin = _origin(t, t0)
    a, b, n = _cycle_window(t, omega, origin)
    _check_resolved(t, a, b, 2 * math.pi / omega)
    phase = k * omega * (t - ref)
    tc, fs = _clip(t, s * np.sin(phase), a, b)
    _, fc = _clip(t, s * np.cos(phase), a, b)
    scale = omega / (math.pi * n)
    return scale * _trapezoid(fs, tc), scale * _trapezoid(fc, tc)


def moduli(t, stress, amp, freq, t0=None) -> tuple[float, float]:
    """Storage and loss moduli (G', G'') from the first Fourier harmonic of the stress.

    t: (N,) strictly increasing times, strain = amp * sin(freq * t) (t need not start at 0 or
    be uniform); stress: (N,); amp: the strain amplitude eps0 (non-zero); freq: the angular
    frequency omega > 0. Over the N whole cycles after discarding the first (counted from
    t[0]; a partial last cycle is dropped):

        G'  = (omega / (pi eps0 N)) * integral sigma(t) sin(omega t) dt
        G'' = (omega / (pi eps0 N)) * integral sigma(t) cos(omega t) dt

    so sigma = eps0 (G' sin wt + G'' cos wt) (Eq. 8) is recovered exactly, and a nonlinear
    response gives its first harmonic (Marmottant & Graner; the paper's section 4.2). Floats
    in stress units. Trapezoid rule; the window's ends are interpolated.

    t0: if the oscillation started at t0, i.e. strain = strain0 + amp sin(omega (t - t0)) as
    ``froth.kernel.protocols.oscillate`` runs it, pass t0 (the phase is then referred to t0 and the
    cycles are counted from max(t[0], t0)). The default None means the contract's
    strain = amp sin(omega t).
    """
    t, s = _times(t, stress)
    eps0 = _nonzero("amp", amp)
    omega = _positive("freq", freq)
    a1, b1 = _harmonic(t, s, omega, 1, t0)
    return a1 / eps0, b1 / eps0


def moduli_fit(t, stress, amp, freq, t0=None) -> tuple[float, float]:
    """(G', G'') by least squares of sigma = eps0 (G' sin wt + G'' cos wt) + c (Eqs. 8-9).

    Same arguments and cycle window (whole cycles after the first) as ``moduli``. Samples are
    weighted by their trapezoid share of time, so non-uniform sampling does not favour densely
    sampled parts. Over whole cycles sin, cos and 1 are orthogonal, so this fit equals the
    first harmonic even for a nonlinear loop (to the discretisation error): a cross-check of
    ``moduli``, and the paper's section 4.1 method, not a different measure.
    """
    t, s = _times(t, stress)
    eps0 = _nonzero("amp", amp)
    omega = _positive("freq", freq)
    ref, origin = _origin(t, t0)
    a, b, _ = _cycle_window(t, omega, origin)
    _check_resolved(t, a, b, 2 * math.pi / omega)
    tc, sc = _clip(t, s, a, b)
    dt = np.diff(tc)
    w = np.zeros(len(tc))
    w[:-1] += dt / 2
    w[1:] += dt / 2
    keep = w > 0
    tc, sc, w = tc[keep], sc[keep], np.sqrt(w[keep])
    ph = omega * (tc - ref)
    basis = np.column_stack([np.sin(ph), np.cos(ph), np.ones_like(tc)])
    coef, *_ = np.linalg.lstsq(basis * w[:, None], sc * w, rcond=None)
    return float(coef[0] / eps0), float(coef[1] / eps0)


def harmonic_ratio(t, stress, freq, t0=None) -> float:
    """I3/I1: amplitude of the stress's third harmonic over that of its first.

    t, stress: (N,) as for ``moduli``, over the same whole cycles after the first; freq is
    omega. 0 for a sinusoid, 1/3 for a square wave: a measure of how far the loop is from
    an ellipse.
    """
    t, s = _times(t, stress)
    omega = _positive("freq", freq)
    i1 = math.hypot(*_harmonic(t, s, omega, 1, t0))
    if i1 == 0.0:
        raise FrothError("the stress has no first harmonic; I3/I1 is undefined")
    return math.hypot(*_harmonic(t, s, omega, 3, t0)) / i1


def lissajous(t, strain, stress, freq, cycle=2, t0=None) -> tuple[np.ndarray, np.ndarray]:
    """One cycle's (strain, stress) loop for plotting, e.g. the paper's Fig. 10b (cycle 2).

    t, strain, stress: (M,) arrays; freq: omega. Cycle k (1-based) is the period
    [o + (k-1) T, o + k T], T = 2 pi / omega, o = t[0] (or max(t[0], t0) with t0 as in
    ``moduli``). Returns the (n,) strain and (n,) stress samples in it, both ends
    interpolated so that a periodic loop closes.
    """
    t, s = _times(t, stress)
    _, e = _pair("t", t, "strain", strain)
    omega = _positive("freq", freq)
    try:
        k = int(cycle)
    except (TypeError, ValueError):
        raise FrothError(f"cycle must be a positive whole number, not {cycle!r}") from None
    if k != cycle or k < 1:
        raise FrothError(f"cycle must be a positive whole number, not {cycle!r}")
    _, origin = _origin(t, t0)
    period = 2 * math.pi / omega
    a, b = origin + (k - 1) * period, origin + k * period
    if b > t[-1] + CYCLE_RTOL * period * k:
        have = (t[-1] - origin) / period
        raise FrothError(f"cycle {k} is not in the record, which spans {have:.4g} period(s)")
    b = min(b, float(t[-1]))
    _, ec = _clip(t, e, a, b)
    _, sc = _clip(t, s, a, b)
    return ec, sc
