"""The stabilised integrator: second-order Runge-Kutta-Chebyshev (RKC) steps of the whole model.

The explicit kernel (``froth.kernel.step``) takes forward-Euler steps that the stiffest mode
bounds: the curvature zig-zag (rate 4 gamma / lambda l^2), surfactant diffusion
(2 E_hat gamma_eq / mu l^2) and the gas stiffness, while the dt error they buy is ~1000x below
the spatial error. RKC (Sommeijer, Shampine & Verwer 1998; Verwer's rkc.f) takes s Euler-like
stages per step whose real stability interval grows as 0.65 s^2, so a step h costs
s ~ sqrt(1.54 h rho) evaluations instead of h rho / 2: the step is set by accuracy, estimated
from the embedded second-order error estimate (step control as in rkc.f), not by stability.

The right-hand side is the explicit kernel's, read as an ODE in (positions, segment masses):

    dx/dt = v(x, m, box(t)) + strain_rate(t) * (y, 0)      (Eqs. 1, 3, 4 and the affine shear)
    dm/dt = exchange(gamma)                                  (Eq. 5; Eq. 6 gives gamma)

with the box a known function of time (the strain protocol). ``pressure exact`` uses no
pressure force in the stages and projects the completed step onto the area constraints
(pressures = multipliers / h), as the explicit kernel does each step.

Layout of the arguments: ``Mesh`` (connectivity and per-segment constants, rebuilt after each
topology change) and ``Params`` (the physics and the protocol), two named tuples built once
per chunk; see ``froth.mesh.foam`` for the arrays.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from froth.kernel.step import (
    BLOWUP,
    DONE,
    FAST,
    ROW_WIDTH,
    SETTLED,
    TOPOLOGY,
    _areas_from_d,
    _mobility,
    _project_areas,
    _record,
    _segments,
)

# pressure modes
PRESSURE_NONE, PRESSURE_GAS, PRESSURE_EXACT = 0, 1, 2
# strain protocols
SHEAR_NONE, SHEAR_RATE, SHEAR_OSCILLATE = 0, 1, 2

Mesh = namedtuple(
    "Mesh",
    "seg_a seg_b seg_wrap seg_gamma0 seg_left seg_right seg_single is_vertex fixed "
    "film_start bubble_start bubble_film bubble_sign gas_c target_area ring",
)
Params = namedtuple(
    "Params",
    "E_hat mu lam D_m p_out l_min l_max l_curve vertex_pressure pressure_mode "
    "shear_mode rate amp omega t0 strain0 a_av box_area",
)
__all__ = ["Mesh", "Params", "run_rkc", "stages_for", "ROW_WIDTH"]

EPS_DAMP = 2.0 / 13.0  # rkc.f's damping: stability interval ~0.653 s^2
MAX_STAGES = 400


@njit(cache=True)
def stages_for(h, rho):
    """Number of RKC stages that make step h stable for spectral radius rho (rkc.f)."""
    s = 1 + int(np.sqrt(1.54 * h * rho + 1.0))
    if s < 2:
        s = 2
    return s


@njit(cache=True)
def strain_at(prm, t):
    """The protocol's strain at time t, relative to the strain at t0 (= prm.strain0)."""
    if prm.shear_mode == SHEAR_RATE:
        return prm.strain0 + prm.rate * (t - prm.t0)
    if prm.shear_mode == SHEAR_OSCILLATE:
        return prm.strain0 + prm.amp * np.sin(prm.omega * (t - prm.t0))
    return prm.strain0


@njit(cache=True)
def strain_rate_at(prm, t):
    if prm.shear_mode == SHEAR_RATE:
        return prm.rate
    if prm.shear_mode == SHEAR_OSCILLATE:
        return prm.amp * prm.omega * np.cos(prm.omega * (t - prm.t0))
    return 0.0


@njit(cache=True)
def _box_at(prm, periods_ref, strain_ref, t, out):
    """The box at time t: the reference box sheared by strain(t) - strain_ref."""
    de = strain_at(prm, t) - strain_ref
    for i in range(2):
        out[i, 0] = periods_ref[i, 0] + de * periods_ref[i, 1]
        out[i, 1] = periods_ref[i, 1]


@njit(cache=True, fastmath=FAST)
def _rhs(mesh, prm, t, pos, mass, periods, w, vel, dmass):
    """Velocities (P, 2) and surfactant rates dm/dt (S,) of the state (pos, mass) at time t in
    the box ``periods``; ``w`` holds the work arrays. Returns the largest speed."""
    seg_a, seg_b = mesh.seg_a, mesh.seg_b
    S = len(seg_a)
    P = len(pos)
    nb = len(mesh.bubble_start) - 1
    dx, dy, ln, gam = w.dx, w.dy, w.ln, w.gam
    _segments(pos, seg_a, seg_b, mesh.seg_wrap, periods, dx, dy, ln)
    surf = prm.E_hat > 0.0
    # Eq. 6
    for s in range(S):
        if surf:
            gam[s] = mesh.seg_gamma0[s] * (1.0 - prm.E_hat * np.log(mass[s] / ln[s]))
        else:
            gam[s] = mesh.seg_gamma0[s]
    pres = w.pres
    if prm.pressure_mode == PRESSURE_GAS and nb > 0:
        _areas_from_d(
            dx,
            dy,
            pos,
            seg_a,
            seg_b,
            mesh.film_start,
            mesh.bubble_start,
            mesh.bubble_film,
            mesh.bubble_sign,
            w.areas,
        )
        for b in range(nb):
            pres[b] = mesh.gas_c[b] / w.areas[b]
    fx, fy, cx, cy, hsum, tg, px, py = w.fx, w.fy, w.cx, w.cy, w.hsum, w.tg, w.px, w.py
    for p in range(P):
        fx[p] = 0.0
        fy[p] = 0.0
        cx[p] = 0.0
        cy[p] = 0.0
        hsum[p] = 0.0
        tg[p] = 0.0
        px[p] = 0.0
        py[p] = 0.0
    gas = prm.pressure_mode == PRESSURE_GAS
    for s in range(S):
        a = seg_a[s]
        b = seg_b[s]
        ux = dx[s] / ln[s]
        uy = dy[s] / ln[s]
        tx = gam[s] * ux
        ty = gam[s] * uy
        fx[a] += tx
        fy[a] += ty
        fx[b] -= tx
        fy[b] -= ty
        cx[a] += dx[s]
        cy[a] += dy[s]
        cx[b] += dx[s]
        cy[b] += dy[s]
        hsum[a] += ln[s]
        hsum[b] += ln[s]
        tg[a] += gam[s]
        tg[b] -= gam[s]
        if gas:
            pl = pres[mesh.seg_left[s]] if mesh.seg_left[s] >= 0 else prm.p_out
            pr = pres[mesh.seg_right[s]] if mesh.seg_right[s] >= 0 else prm.p_out
            c = 0.5 * (pl - pr)
            px[a] += c * dy[s]
            py[a] -= c * dx[s]
            px[b] += c * dy[s]
            py[b] -= c * dx[s]
    mob = w.mob
    _mobility(mesh.is_vertex, mesh.fixed, hsum, prm.lam, prm.vertex_pressure, mob)
    # Eq. 1 (normal, drag lambda), Eq. 3 (tangential, drag mu), Eq. 4 (vertices)
    erate = strain_rate_at(prm, t)
    vmax = 0.0
    for p in range(P):
        if mesh.fixed[p] or hsum[p] == 0.0:
            vel[p, 0] = 0.0
            vel[p, 1] = 0.0
            continue
        if mesh.is_vertex[p]:
            vx = fx[p] / (prm.lam * hsum[p]) + mob[p] * px[p]
            vy = fy[p] / (prm.lam * hsum[p]) + mob[p] * py[p]
        else:
            h = 0.5 * hsum[p]
            cl = np.sqrt(cx[p] * cx[p] + cy[p] * cy[p])
            tx = cx[p] / cl
            ty = cy[p] / cl
            fn = fy[p] * tx - fx[p] * ty
            vx = -ty * fn / (prm.lam * h) + mob[p] * px[p]
            vy = tx * fn / (prm.lam * h) + mob[p] * py[p]
            if surf:
                vt = tg[p] / (prm.mu * h)
                vx += vt * tx
                vy += vt * ty
        sp = vx * vx + vy * vy
        if sp > vmax:
            vmax = sp
        vel[p, 0] = vx + erate * pos[p, 1]
        vel[p, 1] = vy
    # fixed points are carried by the affine shear as the explicit kernel carries them
    for p in range(P):
        if mesh.fixed[p] or hsum[p] == 0.0:
            vel[p, 0] = erate * pos[p, 1]
    # Eq. 5
    for s in range(S):
        dmass[s] = 0.0
    if surf and prm.D_m > 0.0:
        ring = mesh.ring
        if ring.shape[0] > 0:
            for r in range(ring.shape[0]):
                s1 = ring[r, 0]
                s2 = ring[r, 1]
                s3 = ring[r, 2]
                dmass[s1] += prm.D_m * (gam[s1] - gam[s2])
                dmass[s2] += prm.D_m * (gam[s2] - gam[s3])
                dmass[s3] += prm.D_m * (gam[s3] - gam[s1])
        else:
            gsum, gcnt = w.gsum, w.gcnt
            for p in range(P):
                gsum[p] = 0.0
                gcnt[p] = 0.0
            for s in range(S):
                if mesh.is_vertex[seg_a[s]]:
                    gsum[seg_a[s]] += gam[s]
                    gcnt[seg_a[s]] += 1.0
                if mesh.is_vertex[seg_b[s]]:
                    gsum[seg_b[s]] += gam[s]
                    gcnt[seg_b[s]] += 1.0
            for s in range(S):
                d = 0.0
                if mesh.is_vertex[seg_a[s]]:
                    d += gcnt[seg_a[s]] * gam[s] - gsum[seg_a[s]]
                if mesh.is_vertex[seg_b[s]]:
                    d += gcnt[seg_b[s]] * gam[s] - gsum[seg_b[s]]
                dmass[s] = prm.D_m * d
    return np.sqrt(vmax)


Work = namedtuple(
    "Work", "dx dy ln gam areas pres fx fy cx cy hsum tg px py mob gsum gcnt err mult g"
)


@njit(cache=True)
def _work(P, S, nb):
    return Work(
        np.empty(S),
        np.empty(S),
        np.empty(S),
        np.empty(S),
        np.zeros(nb),
        np.zeros(nb),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.zeros(nb),
        np.zeros(nb),
        np.empty((P, 2)),
    )


@njit(cache=True, fastmath=FAST)
def _needs_topology(mesh, prm, ln):
    for s in range(len(ln)):
        l = ln[s]
        if (
            l > prm.l_max
            or (l < prm.l_min and mesh.seg_single[s] != 2)
            or (mesh.seg_single[s] != 0 and l > prm.l_curve)
        ):
            return True
    return False


@njit(cache=True, fastmath=FAST)
def _spectral_radius(mesh, prm, ln, gam, rho_gas):
    """Upper estimate of the stiffest rate of the current state: the curvature zig-zag on the
    shortest segment (floored at l_min / 2: shorter ones are remeshed or swapped at once),
    surfactant diffusion on it, vertex exchange, and the gas modes (from the mesh, given)."""
    lmin = 1e300
    gmax = 0.0
    g0 = 0.0
    for s in range(len(ln)):
        if ln[s] < lmin:
            lmin = ln[s]
        if gam[s] > gmax:
            gmax = gam[s]
        if mesh.seg_gamma0[s] > g0:
            g0 = mesh.seg_gamma0[s]
    if lmin < 0.5 * prm.l_min:
        lmin = 0.5 * prm.l_min
    rho = 4.0 * gmax / (prm.lam * lmin * lmin)
    if prm.E_hat > 0.0:
        r = 4.0 * prm.E_hat * g0 / (prm.mu * lmin * lmin)
        if r > rho:
            rho = r
        if prm.D_m > 0.0:
            r = 3.0 * prm.D_m * prm.E_hat * g0 / lmin
            if r > rho:
                rho = r
    if rho_gas > rho:
        rho = rho_gas
    return rho


@njit(cache=True, fastmath=FAST)
def run_rkc(
    mesh,
    prm,
    pos,
    mass,
    periods,
    pressure_out,
    time,
    strain,
    t_end,
    h,
    h_max,
    accuracy,
    len_scale,
    rho_gas,
    max_steps,
    tol,
    rows,
    t1_count,
    record,
):
    """Advance by RKC steps until t_end (or ``max_steps`` steps, a topology event, settling
    below ``tol`` > 0, or a blow-up). Mutates pos, mass, periods, pressure_out.

    h: the first step to try (adapted from the error estimate, at most h_max). accuracy: the
    target local error, relative for masses and in units of ``len_scale`` for positions
    (weighted max norm). rho_gas: the gas modes' rate (0: none). record: write a row (the
    state at the start of every step) into ``rows``.
    Returns (steps, evaluations, status, rows_written, time, strain, h_next, vmax, worst_area,
    largest accepted error estimate, stages of the last step).
    """
    P = len(pos)
    S = len(mass)
    nb = len(mesh.bubble_start) - 1
    torus = periods[0, 0] != 0.0 or periods[1, 1] != 0.0 or periods[0, 1] != 0.0
    w = _work(P, S, nb)
    f0x = np.empty((P, 2))
    f0m = np.empty(S)
    fjx = np.empty((P, 2))
    fjm = np.empty(S)
    y1x = np.empty((P, 2))
    y1m = np.empty(S)
    y2x = np.empty((P, 2))
    y2m = np.empty(S)
    yjx = np.empty((P, 2))
    yjm = np.empty(S)
    box = np.empty((2, 2))
    box_ref = periods.copy()
    strain_ref = strain_at(prm, time)  # the box is a function of the protocol's strain
    base_strain = strain
    nrows = 0
    steps = 0
    evals = 0
    worst = 0.0
    err_max = 0.0
    last_s = 0
    vmax = 0.0
    h_prev = 0.0
    err_prev = 0.0
    have_f0 = False
    while steps < max_steps:
        if t_end - time <= 1e-12 * max(1.0, abs(t_end)):
            break
        _box_at(prm, box_ref, strain_ref, time, box)
        _segments(pos, mesh.seg_a, mesh.seg_b, mesh.seg_wrap, box, w.dx, w.dy, w.ln)
        if _needs_topology(mesh, prm, w.ln):
            _store(periods, box)
            return (steps, evals, TOPOLOGY, nrows, time, strain, h, vmax, worst, err_max, last_s)
        if not have_f0:
            vmax = _rhs(mesh, prm, time, pos, mass, box, w, f0x, f0m)
            evals += 1
            have_f0 = True
        else:
            vmax = _speed(mesh, f0x, pos, prm, time)
        # area error and the record row (state at the start of the step)
        if nb > 0:
            _areas_from_d(
                w.dx,
                w.dy,
                pos,
                mesh.seg_a,
                mesh.seg_b,
                mesh.film_start,
                mesh.bubble_start,
                mesh.bubble_film,
                mesh.bubble_sign,
                w.areas,
            )
        worst_now = 0.0
        for b in range(nb):
            e = abs(w.areas[b] - mesh.target_area[b]) / mesh.target_area[b]
            if e > worst_now:
                worst_now = e
        if worst_now > worst:
            worst = worst_now
        if record and nrows < rows.shape[0]:
            _record(
                rows[nrows],
                w.dx,
                w.dy,
                w.ln,
                w.gam,
                time,
                strain,
                t1_count,
                worst_now,
                prm.a_av,
                prm.box_area,
            )
            nrows += 1
        if not np.isfinite(vmax):
            _store(periods, box)
            return (steps, evals, BLOWUP, nrows, time, strain, h, vmax, worst, err_max, last_s)
        if tol > 0.0 and vmax < tol:
            _store(periods, box)
            return (steps, evals, SETTLED, nrows, time, strain, h, vmax, worst, err_max, last_s)
        rho = _spectral_radius(mesh, prm, w.ln, w.gam, rho_gas)
        # no point may move more than a third of l_min in one step: topology is checked
        # between steps, and a film must not jump past its T1
        h_geo = prm.l_min / (3.0 * vmax + 1e-300)
        rejected = 0
        while True:
            hh = min(h, h_max, h_geo, t_end - time)
            if hh <= 0.0:
                hh = t_end - time
            s = stages_for(hh, rho)
            if s > MAX_STAGES:
                s = MAX_STAGES
                hh = min(hh, ((s - 1) ** 2 - 1.0) / (1.54 * rho))
            ok = _rkc_step(
                mesh,
                prm,
                pos,
                mass,
                box_ref,
                strain_ref,
                time,
                hh,
                s,
                w,
                f0x,
                f0m,
                fjx,
                fjm,
                y1x,
                y1m,
                y2x,
                y2m,
                yjx,
                yjm,
                box,
            )
            evals += s
            if ok:
                # the embedded estimate needs F at the new point (FSAL: the next step's F0)
                _box_at(prm, box_ref, strain_ref, time + hh, box)
                _rhs(mesh, prm, time + hh, yjx, yjm, box, w, fjx, fjm)
                evals += 1
                err = _error(pos, mass, yjx, yjm, f0x, f0m, fjx, fjm, hh, accuracy, len_scale)
                ok = np.isfinite(err)
            else:
                err = np.inf
            if ok and err <= 1.0:
                break
            rejected += 1
            if rejected > 30 or hh < 1e-12:
                _store(periods, box)
                return (steps, evals, BLOWUP, nrows, time, strain, hh, vmax, worst, err_max, s)
            # rkc.f: shrink on rejection
            if np.isfinite(err):
                h = 0.8 * hh / err ** (1.0 / 3.0)
                if h < 0.1 * hh:
                    h = 0.1 * hh
            else:
                h = 0.25 * hh
        # accept
        for p in range(P):
            pos[p, 0] = yjx[p, 0]
            pos[p, 1] = yjx[p, 1]
            f0x[p, 0] = fjx[p, 0]
            f0x[p, 1] = fjx[p, 1]
        for q in range(S):
            mass[q] = yjm[q]
            f0m[q] = fjm[q]
        time += hh
        strain = base_strain + strain_at(prm, time) - strain_ref
        _box_at(prm, box_ref, strain_ref, time, box)
        if prm.pressure_mode == PRESSURE_EXACT and nb > 0:
            for b in range(nb):
                w.pres[b] = 0.0
            _project_areas(
                pos,
                mesh.seg_a,
                mesh.seg_b,
                mesh.seg_wrap,
                box,
                mesh.film_start,
                mesh.bubble_start,
                mesh.bubble_film,
                mesh.bubble_sign,
                mesh.seg_left,
                mesh.seg_right,
                mesh.is_vertex,
                mesh.fixed,
                mesh.target_area,
                prm.lam,
                prm.vertex_pressure,
                torus,
                w.dx,
                w.dy,
                w.ln,
                w.areas,
                w.err,
                w.mult,
                w.hsum,
                w.mob,
                w.g,
                w.pres,
                1.0 / hh,
            )
            for b in range(nb):
                pressure_out[b] = w.pres[b]
            have_f0 = False  # the projection moved the points
        steps += 1
        last_s = s
        if err > err_max:
            err_max = err
        # step control (rkc.f): h_new = 0.8 h / err^(1/3), with the predictive correction
        fac = 10.0
        if err > 0.0:
            if h_prev > 0.0 and err_prev > 0.0:
                fac = (hh / h_prev) * (err_prev / err) ** (1.0 / 3.0) * 0.8 / err ** (1.0 / 3.0)
                fac2 = 0.8 / err ** (1.0 / 3.0)
                if fac2 < fac:
                    fac = fac2
            else:
                fac = 0.8 / err ** (1.0 / 3.0)
        if fac > 10.0:
            fac = 10.0
        if fac < 0.1:
            fac = 0.1
        if rejected > 0 and fac > 1.0:
            fac = 1.0
        h_prev = hh
        err_prev = err
        h = fac * hh
    if prm.pressure_mode == PRESSURE_GAS and nb > 0:
        for b in range(nb):
            pressure_out[b] = w.pres[b]
    _box_at(prm, box_ref, strain_ref, time, box)
    _store(periods, box)
    status = DONE
    return (steps, evals, status, nrows, time, strain, h, vmax, worst, err_max, last_s)


@njit(cache=True)
def _store(periods, box):
    for i in range(2):
        periods[i, 0] = box[i, 0]
        periods[i, 1] = box[i, 1]


@njit(cache=True, fastmath=FAST)
def _speed(mesh, vel, pos, prm, t):
    """Largest relaxation speed in a velocity array (the affine shear taken out)."""
    erate = strain_rate_at(prm, t)
    vmax = 0.0
    for p in range(len(pos)):
        vx = vel[p, 0] - erate * pos[p, 1]
        sp = vx * vx + vel[p, 1] * vel[p, 1]
        if sp > vmax:
            vmax = sp
    return np.sqrt(vmax)


@njit(cache=True, fastmath=FAST)
def _error(pos, mass, yx, ym, f0x, f0m, f1x, f1m, h, accuracy, len_scale):
    """rkc.f's embedded estimate, est = 0.8 (y_n - y_n+1) + 0.4 h (F_n + F_n+1), in the
    weighted max norm: positions against accuracy * len_scale, masses relative."""
    err = 0.0
    atol = accuracy * len_scale
    for p in range(len(pos)):
        for k in range(2):
            est = 0.8 * (pos[p, k] - yx[p, k]) + 0.4 * h * (f0x[p, k] + f1x[p, k])
            e = abs(est) / atol
            if e > err:
                err = e
    for q in range(len(mass)):
        est = 0.8 * (mass[q] - ym[q]) + 0.4 * h * (f0m[q] + f1m[q])
        e = abs(est) / (accuracy * max(abs(mass[q]), abs(ym[q])) + 1e-300)
        if e > err:
            err = e
    return err


@njit(cache=True, fastmath=FAST)
def _rkc_step(
    mesh,
    prm,
    pos,
    mass,
    box_ref,
    strain_ref,
    time,
    h,
    s,
    w,
    f0x,
    f0m,
    fjx,
    fjm,
    y1x,
    y1m,
    y2x,
    y2m,
    yjx,
    yjm,
    box,
):
    """One s-stage RKC step of size h from (pos, mass) with F0 = (f0x, f0m) given; the result
    goes to (yjx, yjm). False if a stage became non-finite or a mass non-positive."""
    P = len(pos)
    S = len(mass)
    w0 = 1.0 + EPS_DAMP / (s * s)
    temp1 = w0 * w0 - 1.0
    temp2 = np.sqrt(temp1)
    arg = s * np.log(w0 + temp2)
    w1 = np.sinh(arg) * temp1 / (np.cosh(arg) * s * temp2 - w0 * np.sinh(arg))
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
    for _j in range(2, s + 1):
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
        _box_at(prm, box_ref, strain_ref, time + h * thjm1, box)
        v = _rhs(mesh, prm, time + h * thjm1, y1x, y1m, box, w, fjx, fjm)
        if not np.isfinite(v):
            return False
        c0 = 1.0 - mu - nu
        for p in range(P):
            for k in range(2):
                yjx[p, k] = (
                    mu * y1x[p, k]
                    + nu * y2x[p, k]
                    + c0 * pos[p, k]
                    + h * mus * (fjx[p, k] - ajm1 * f0x[p, k])
                )
        for q in range(S):
            yjm[q] = mu * y1m[q] + nu * y2m[q] + c0 * mass[q] + h * mus * (fjm[q] - ajm1 * f0m[q])
        thj = mu * thjm1 + nu * thjm2 + mus * (1.0 - ajm1)
        # shift
        for p in range(P):
            for k in range(2):
                y2x[p, k] = y1x[p, k]
                y1x[p, k] = yjx[p, k]
        for q in range(S):
            y2m[q] = y1m[q]
            y1m[q] = yjm[q]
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
