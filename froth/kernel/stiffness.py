"""The stiffness RKC's stage count needs: a Gershgorin-type bound of the spectral radius
(``spectral_radius``), the cap the cyclic exchange's rotating modes set (``cyclic_limit``), and
the measured radius by nonlinear power iteration (``power_rho``, rkc.f's RKCRHO), whose ratio
to the bound scales the bound between measurements (``measure_stiffness``; RHO_SAFETY is
rkc.f's 1.2).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from froth.kernel.mobility import DRAG_CONSISTENT
from froth.kernel.modes import FAST_RKC
from froth.kernel.ode import rhs
from froth.laws import curvature_rate, exchange_rate, marangoni_rate

# the cyclic (literal) Eq. 5 rotates: at a three-film vertex its modes are -(I - S) C, C the
# diagonal of c_i = D_m E_hat gamma0_i / m_i, eigenvalues up to 30 degrees off the negative real
# axis (|Im| <= 0.86 max c). RKC's stability region is a thin band about the real axis, so no
# stage count holds them beyond h max c = 2.27 (the damped Chebyshev polynomials of every s,
# unequal masses sampled: docs/physics.md). The step is capped at this x 1 / max c.
CYCLIC_HC = 2.0
# the stiffness under error control (dt auto): the Gershgorin-type bound of spectral_radius
# (2.0-2.3x the true radius on the paper's foams) scaled by the ratio of the measured spectral
# radius (nonlinear power iteration, rkc.f's RKCRHO, ``power_rho``) to that bound, times
# RHO_SAFETY. The ratio is measured again every RHO_EVERY steps (rkc.f: 25; on
# the section-3.1 foam it stays within 0.37-0.57 over a run, so 100) and when a step is
# rejected twice, and carried across kernel calls; between measurements the bound follows a
# new stiff spot (the ratio multiplies it). At least RHO_FLOOR. A set dt keeps the bound itself:
# no error control would catch a step outside the stable interval. (1.1 was tried: 4% fewer
# evaluations on the section-3.1 runs, but the dynamics' rest state on a walled corner drifted
# 5x further in area, 1.9e-7 over relax 40, tests/test_newton_walls.py: docs/performance.md)
RHO_SAFETY = 1.2
RHO_EVERY = 100
RHO_ITERS = 20  # power iterations at most (rkc.f: 50)
RHO_TOL = 0.01  # converged when the estimate changes by less than this fraction
RHO_EPS = 1e-7  # the perturbation, relative (masses) and in units of len_scale (positions)
RHO_SEED = 1.5  # the start vector is concentrated on segments within this of the stiffest
RHO_FLOOR = 0.05
# the measured stiffness carried across kernel calls (rkc.Logs.rho_state, (3,) float): the
# ratio of the measured radius to the bound (0: not measured yet), the steps since it was
# measured, and the evaluations the measurements took
RHO_RATIO, RHO_AGE, RHO_EVALS = range(3)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def cyclic_limit(mesh, prm, mass):
    """The longest step that keeps the cyclic exchange's rotating modes stable (CYCLIC_HC /
    max c over the vertex rings, c = D_m E_hat gamma0 / m); inf for the pairwise reading."""
    ring = mesh.ring
    if ring.shape[0] == 0 or not (prm.E_hat > 0.0 and prm.D_m > 0.0):
        return 1e300
    cmax = 0.0
    for r in range(ring.shape[0]):
        for k in range(3):
            q = ring[r, k]
            c = mesh.seg_gamma0[q] / mass[q]
            if c > cmax:
                cmax = c
    return CYCLIC_HC / exchange_rate(1.0, prm.D_m, prm.E_hat, cmax)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def spectral_radius(mesh, prm, ln, gam, mass, rho_gas):
    """Upper estimate of the stiffest rate of the current state: the curvature zig-zag on the
    shortest segment (floored at l_min / 2: shorter ones are remeshed or swapped at once),
    surfactant diffusion on it, vertex exchange, and the gas modes (from the mesh, given).

    Exchange: Eq. 5 linearised is dm/dt = -D_m A diag(c) dm, c_s = E_hat gamma0_s / m_s; by
    Gershgorin each row of A sums to at most 2 (k - 1) per three-film vertex the segment ends
    at (pairwise: k = 3, so 4 per end, 8 for a one-segment film between two vertices; cyclic: 2
    per end, 4), against the 3 c of an isolated vertex: measured on the extremes foams, the
    pairwise modes reach 4.7 max c (docs/physics.md)."""
    lmin = 1e300
    gmax = 0.0
    g0 = 0.0
    cmax = 0.0  # max gamma0 / m, the segment length floored as below
    for s in range(len(ln)):
        if ln[s] < lmin:
            lmin = ln[s]
        if gam[s] > gmax:
            gmax = gam[s]
        if mesh.seg_gamma0[s] > g0:
            g0 = mesh.seg_gamma0[s]
        c = mesh.seg_gamma0[s] * ln[s] / (mass[s] * max(ln[s], 0.5 * prm.l_min))
        if c > cmax:
            cmax = c
    if lmin < 0.5 * prm.l_min:
        lmin = 0.5 * prm.l_min
    rho = curvature_rate(gmax, prm.lam, lmin)
    if prm.vertex_drag == DRAG_CONSISTENT:
        rho *= 2.0  # a vertex's rate under the consistent drag (froth.kernel.limits)
    if prm.E_hat > 0.0:
        r = marangoni_rate(g0, prm.E_hat, prm.mu, lmin)
        if r > rho:
            rho = r
        if prm.D_m > 0.0:
            rows = 4.0 if mesh.ring.shape[0] > 0 else 8.0
            r = exchange_rate(rows, prm.D_m, prm.E_hat, cmax)
            if r > rho:
                rho = r
    if rho_gas > rho:
        rho = rho_gas
    return rho


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _weighted_norm(vx, vm, mass, len_scale):
    acc = 0.0
    for p in range(len(vx)):
        acc += (vx[p, 0] * vx[p, 0] + vx[p, 1] * vx[p, 1]) / (len_scale * len_scale)
    for q in range(len(vm)):
        acc += (vm[q] / mass[q]) ** 2
    return np.sqrt(acc)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def power_rho(mesh, prm, t, pos, mass, box, w, f0x, f0m, scratch, len_scale, extras=True):
    """The spectral radius of the right-hand side's Jacobian at (pos, mass), where F = (f0x,
    f0m), by nonlinear power iteration (rkc.f's RKCRHO): v <- (F(y + v) - F(y)) rescaled to a
    small norm, the estimate |F(y + v) - F(y)| / |v|, until it changes by less than RHO_TOL.
    The norm weighs positions in units of len_scale and masses relatively (the eigenvalues do
    not depend on it, only how fast the iteration finds them). The stiff modes are local (the
    curvature zig-zag on the shortest segments, exchange on the smallest masses), so the start
    is a zig-zag on the segments within RHO_SEED of the shortest and on the masses within it
    of the fastest exchange, over a small deterministic background that holds every mode.
    Pressures are held as the step holds them. Overwrites the work arrays' evaluation state
    and the three scratch stage vectors (v, y + v, F). Returns (rho, evaluations)."""
    vx, vm, yx, ym, fx, fm = scratch
    P = len(pos)
    S = len(mass)
    ln = w.seg.ln
    lmin = 1e300
    cmax = 0.0
    for q in range(S):
        if ln[q] < lmin:
            lmin = ln[q]
        c = mesh.seg_gamma0[q] / mass[q]
        if c > cmax:
            cmax = c
    for p in range(P):  # background: a fixed pseudo-random pattern, 0.1 of the seeds
        vx[p, 0] = 0.1 * len_scale * (((p * 7919 + 13) % 199) / 99.0 - 1.0)
        vx[p, 1] = 0.1 * len_scale * (((p * 104729 + 7) % 197) / 98.0 - 1.0)
    for q in range(S):
        vm[q] = 0.1 * mass[q] * (((q * 7919 + 3) % 193) / 96.0 - 1.0)
    for q in range(S):
        sg = 1.0 if q % 2 == 0 else -1.0
        if ln[q] < RHO_SEED * lmin:
            nx = -w.seg.dy[q] / ln[q] * len_scale * sg
            ny = w.seg.dx[q] / ln[q] * len_scale * sg
            a = mesh.seg_a[q]
            b = mesh.seg_b[q]
            vx[a, 0] += nx
            vx[a, 1] += ny
            vx[b, 0] -= nx
            vx[b, 1] -= ny
        if mesh.seg_gamma0[q] / mass[q] * RHO_SEED > cmax:
            vm[q] += sg * mass[q]
    vn = _weighted_norm(vx, vm, mass, len_scale)
    target = RHO_EPS * np.sqrt(2.0 * P + S)
    sigma = 0.0
    evals = 0
    for it in range(RHO_ITERS):
        f = target / vn
        for p in range(P):
            yx[p, 0] = pos[p, 0] + f * vx[p, 0]
            yx[p, 1] = pos[p, 1] + f * vx[p, 1]
        for q in range(S):
            ym[q] = mass[q] + f * vm[q]
        rhs(mesh, prm, t, yx, ym, box, w, fx, fm, extras, np.bool_(False))
        evals += 1
        for p in range(P):
            vx[p, 0] = fx[p, 0] - f0x[p, 0]
            vx[p, 1] = fx[p, 1] - f0x[p, 1]
        for q in range(S):
            vm[q] = fm[q] - f0m[q]
        vn = _weighted_norm(vx, vm, mass, len_scale)
        if not (vn > 0.0) or not np.isfinite(vn):
            break
        old = sigma
        sigma = vn / target
        if it >= 2 and abs(sigma - old) <= RHO_TOL * sigma:
            break
    return sigma, evals


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def measure_stiffness(mesh, prm, t, y, box, w, f0, scratch, len_scale, ratio, keep_larger,
                      extras=True):  # fmt: skip
    """Measure the ratio of the spectral radius (``power_rho``) at the state y = (pos, mass),
    F there f0 = (f0x, f0m), to the bound into rho_state (at least RHO_FLOOR; 1 without a
    bound), ``ratio`` = (bound, rho_state), or, with ``keep_larger``, keep the larger of it and
    the ratio held; restart the step count. Returns the evaluations."""
    bound, rho_state = ratio
    pos, mass = y
    f0x, f0m = f0
    rho_p, n_ev = power_rho(mesh, prm, t, pos, mass, box, w, f0x, f0m, scratch, len_scale, extras)
    if not keep_larger:
        rho_state[RHO_RATIO] = max(rho_p / bound, RHO_FLOOR) if bound > 0.0 else 1.0
    elif bound > 0.0 and rho_p / bound > rho_state[RHO_RATIO]:
        rho_state[RHO_RATIO] = rho_p / bound
    rho_state[RHO_AGE] = 0.0
    rho_state[RHO_EVALS] += n_ev
    return n_ev
