"""The Runge-Kutta-Chebyshev method itself: the damped Chebyshev stage coefficients, the stage
count a step needs for a spectral radius, and one s-stage step of an ODE.

Second-order RKC (Sommeijer, Shampine & Verwer 1998; Verwer's rkc.f): s Euler-like stages
whose real stability interval grows as beta(s) ~ 0.59 s^2 with the damping EPS_DAMP = 1
(rkc.f's 2/13 gives ~0.65 s^2), so a step h costs s ~ sqrt(1.69 h rho) evaluations instead of
h rho / 2. ``damped`` gives the recursion's coefficients from the Chebyshev polynomials
T_j(w0) and their derivatives, as rkc.f's RKCSTP; ``stability_length`` is beta(s);
``stages_for`` the least s whose interval holds h rho. tests/test_chebyshev.py checks them
against rkc.f's closed forms.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from froth.kernel.modes import FAST_RKC
from froth.kernel.ode import box_at, rhs

EPS_DAMP = 1.0  # stronger than rkc.f (2/13): |R| <= 0.75 over the damped interval, ~0.59 s^2 long
MAX_STAGES = 400
STAGE_COEF = 1.0 / 0.58  # beta(s) >= 0.58 (s - 1)^2 at every s: the first guess of stages_for


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def damped(s):
    """(w0, w1) of the damped s-stage Chebyshev polynomial (rkc.f): w0 = 1 + EPS_DAMP / s^2,
    w1 = T_s'(w0) / T_s''(w0) in closed form."""
    w0 = 1.0 + EPS_DAMP / (s * s)
    temp1 = w0 * w0 - 1.0
    temp2 = np.sqrt(temp1)
    arg = s * np.log(w0 + temp2)
    w1 = np.sinh(arg) * temp1 / (np.cosh(arg) * s * temp2 - w0 * np.sinh(arg))
    return w0, w1


@njit(cache=True)
def stability_length(s):
    """beta(s): the real stability interval [-beta, 0] of an s-stage step with damping
    EPS_DAMP. The stage polynomial is a + b T_s(w0 + w1 z), bounded by |a| + |b| while its
    argument stays in [-1, 1], i.e. down to z = -(1 + w0) / w1 (``damped``, as rkc_step
    takes them). 1.8 at s = 2, 4.8 at 3, 14.2 at 5, 58.6 at 10, -> ~0.59 s^2
    (tests/test_kernel_reference.py checks it against the step itself)."""
    w0, w1 = damped(s)
    return (1.0 + w0) / w1


@njit(cache=True)
def stages_for(h, rho):
    """The fewest RKC stages (at least 2) whose stability interval holds h rho: from the
    uniform bound beta(s) >= 0.58 (s - 1)^2, then to the exact beta(s) (which is up to 2x
    longer at the few stages most steps take)."""
    x = h * rho
    s = 1 + int(np.sqrt(STAGE_COEF * x + 1.0))
    if s < 2:
        s = 2
    while s > 2 and stability_length(s - 1) >= x:
        s -= 1
    while stability_length(s) < x and s <= MAX_STAGES:
        s += 1
    return s


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def rkc_step(
    mesh,
    prm,
    pos,
    mass,
    ref,
    time,
    h,
    s,
    w,
    stage,
    box,
    extras=True,
):
    """One s-stage RKC step of size h from (pos, mass) with F0 = (f0x, f0m) given; the result
    goes to (yjx, yjm). ``stage``: the stage vectors as ``arrays`` makes them, (f0x, f0m,
    fjx, fjm, y1x, y1m, y2x, y2m, yjx, yjm). False if a stage became non-finite or a mass
    non-positive."""
    box_ref, strain_ref = ref  # (the box and strain the protocol's box is reckoned from)
    f0x, f0m, fjx, fjm, y1x, y1m, y2x, y2m, yjx, yjm = stage
    P = len(pos)
    S = len(mass)
    w0, w1 = damped(s)
    bjm1 = 1.0 / (2.0 * w0) ** 2
    bjm2 = bjm1
    # stage 1: y2 holds Y_{j-2} = Y0 (pos), y1 holds Y_{j-1}
    mus = w1 * bjm1
    for p in range(P):
        y2x[p, 0] = pos[p, 0]
        y2x[p, 1] = pos[p, 1]
        y1x[p, 0] = pos[p, 0] + h * mus * f0x[p, 0]
        y1x[p, 1] = pos[p, 1] + h * mus * f0x[p, 1]
    for q in range(S):
        y2m[q] = mass[q]
        y1m[q] = mass[q] + h * mus * f0m[q]
    thjm2 = 0.0
    thjm1 = mus
    zjm1 = w0
    zjm2 = 1.0
    dzjm1 = 1.0
    dzjm2 = 0.0
    d2zjm1 = 0.0
    d2zjm2 = 0.0
    for j in range(2, s + 1):
        zj = 2.0 * w0 * zjm1 - zjm2
        dzj = 2.0 * w0 * dzjm1 - dzjm2 + 2.0 * zjm1
        d2zj = 2.0 * w0 * d2zjm1 - d2zjm2 + 4.0 * dzjm1
        bj = d2zj / (dzj * dzj)
        ajm1 = 1.0 - zjm1 * bjm1
        mu = 2.0 * w0 * bj / bjm1
        nu = -bj / bjm2
        mus = mu * w1 / w0
        for q in range(S):
            if not (y1m[q] > 0.0):
                return False
        box_at(prm, box_ref, strain_ref, time + h * thjm1, box)
        v = rhs(mesh, prm, time + h * thjm1, y1x, y1m, box, w, fjx, fjm, extras, np.bool_(False))
        if not np.isfinite(v):
            return False
        c0 = 1.0 - mu - nu
        # Y_j into the buffer of Y_{j-2}, which each element is read from just before it is
        # written, and the two then trade names (y1 the newest): no copies between stages;
        # the last stage's into yjx, the step's end
        outx, outm = (yjx, yjm) if j == s else (y2x, y2m)
        for p in range(P):
            for k in range(2):
                outx[p, k] = (
                    mu * y1x[p, k]
                    + nu * y2x[p, k]
                    + c0 * pos[p, k]
                    + h * mus * (fjx[p, k] - ajm1 * f0x[p, k])
                )
        for q in range(S):
            outm[q] = mu * y1m[q] + nu * y2m[q] + c0 * mass[q] + h * mus * (fjm[q] - ajm1 * f0m[q])
        thj = mu * thjm1 + nu * thjm2 + mus * (1.0 - ajm1)
        y1x, y2x = outx, y1x
        y1m, y2m = outm, y1m
        thjm2 = thjm1
        thjm1 = thj
        bjm2 = bjm1
        bjm1 = bj
        zjm2 = zjm1
        zjm1 = zj
        dzjm2 = dzjm1
        dzjm1 = dzj
        d2zjm2 = d2zjm1
        d2zjm1 = d2zj
    for q in range(S):
        if not (yjm[q] > 0.0):
            return False
    return True
