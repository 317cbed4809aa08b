"""The bubbles' areas and the area system both kernels share: the segment vectors of a state
(``segments``), the areas from them (``areas_from_d``, walls' arcs added by the caller), the
area gradient J and its products (``j_times``, ``area_rates_of``), K = J^T M J and its solves
(``apply_k``, ``k_product``, ``cg``, ``cg_held``: the pressures that hold the areas), and the
projection of a state back onto the target areas (``project_areas``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import overload

from froth.kernel.mobility import mobility
from froth.kernel.modes import FAST
from froth.kernel.wall_k import k_times


@njit(cache=True, fastmath=FAST)
def areas_from_d(
    dx, dy, pos, seg_a, seg_b, film_start, bubble_start, bubble_film, bubble_sign, out
):
    """Bubble areas as bubble_areas(), reusing segment vectors already computed this step."""
    for b in range(len(bubble_start) - 1):
        acc = 0.0
        k0 = bubble_start[b]
        f0 = bubble_film[k0]
        p0 = seg_a[film_start[f0]] if bubble_sign[k0] > 0 else seg_b[film_start[f0 + 1] - 1]
        qx = pos[p0, 0]
        qy = pos[p0, 1]
        for k in range(k0, bubble_start[b + 1]):
            f = bubble_film[k]
            lo = film_start[f]
            hi = film_start[f + 1]
            if bubble_sign[k] > 0:
                for s in range(lo, hi):
                    acc += qx * dy[s] - qy * dx[s]
                    qx += dx[s]
                    qy += dy[s]
            else:
                for s in range(hi - 1, lo - 1, -1):
                    acc -= qx * dy[s] - qy * dx[s]
                    qx -= dx[s]
                    qy -= dy[s]
        out[b] = 0.5 * acc


@njit(cache=True, fastmath=FAST)
def segments(pos, seg_a, seg_b, seg_wrap, periods, dx, dy, ln):
    for s in range(len(seg_a)):
        a = seg_a[s]
        b = seg_b[s]
        x = pos[b, 0] - pos[a, 0] + seg_wrap[s, 0] * periods[0, 0] + seg_wrap[s, 1] * periods[1, 0]
        y = pos[b, 1] - pos[a, 1] + seg_wrap[s, 0] * periods[0, 1] + seg_wrap[s, 1] * periods[1, 1]
        dx[s] = x
        dy[s] = y
        ln[s] = np.sqrt(x * x + y * y)


@njit(cache=True, fastmath=FAST)
def j_times(pmult, seg_a, seg_b, seg_left, seg_right, dx, dy, g):
    """g = J p per point (P, 2): the force of bubble pressures (or multipliers) p on each point,
    c = (p_left - p_right) / 2 along each segment's normal at both its ends (nothing outside)."""
    g[:, :] = 0.0
    for s in range(len(seg_a)):
        pl = pmult[seg_left[s]] if seg_left[s] >= 0 else 0.0
        pr = pmult[seg_right[s]] if seg_right[s] >= 0 else 0.0
        c = 0.5 * (pl - pr)
        gx = c * dy[s]
        gy = -c * dx[s]
        g[seg_a[s], 0] += gx
        g[seg_a[s], 1] += gy
        g[seg_b[s], 0] += gx
        g[seg_b[s], 1] += gy


@njit(cache=True, fastmath=FAST)
def area_rates_of(v, seg_a, seg_b, seg_left, seg_right, dx, dy, scale, out):
    """out = J v (times ``scale`` per point): the bubbles' area rates under point velocities v
    (``apply_k``'s second half, for a v that is not a scalar mobility times J^T p)."""
    out[:] = 0.0
    for s in range(len(seg_a)):
        a = seg_a[s]
        b = seg_b[s]
        val = 0.5 * (
            dy[s] * (scale[a] * v[a, 0] + scale[b] * v[b, 0])
            - dx[s] * (scale[a] * v[a, 1] + scale[b] * v[b, 1])
        )
        if seg_left[s] >= 0:
            out[seg_left[s]] += val
        if seg_right[s] >= 0:
            out[seg_right[s]] -= val


@njit(cache=True, fastmath=FAST)
def apply_k(pmult, seg_a, seg_b, seg_left, seg_right, dx, dy, mob, g, out):
    """out = J^T M J p: area-rate response of every bubble to multipliers p (matrix-free)."""
    j_times(pmult, seg_a, seg_b, seg_left, seg_right, dx, dy, g)
    area_rates_of(g, seg_a, seg_b, seg_left, seg_right, dx, dy, mob, out)


@njit(cache=True)
def no_k():
    """The ``ka`` of ``cg`` for K applied matrix-free (no assembled rows, no shift, no
    preconditioner)."""
    return (
        np.zeros((0, 0), np.int64),
        np.zeros((0, 0)),
        np.zeros(0, np.int64),
        np.zeros(0),
        np.zeros(0),
    )


@njit(cache=True, fastmath=FAST)
def k_product(x, kf, ka, out):
    """out = K x, K = J^T M J: matrix-free from kf = (seg_a, seg_b, seg_left, seg_right, dx,
    dy, mob, g) (``apply_k``), or, when ka = (k_id, k_val, k_cnt, shift, inv_diag) has rows
    (froth.kernel.pressures.k_assemble), from them with diag(shift) added."""
    k_id, k_val, k_cnt, shift, _ = ka
    if len(k_cnt) > 0:
        for b in range(len(x)):
            acc = shift[b] * x[b]
            for k in range(k_cnt[b]):
                acc += k_val[b, k] * x[k_id[b, k]]
            out[b] = acc
    else:
        seg_a, seg_b, seg_left, seg_right, dx, dy, mob, g = kf
        apply_k(x, seg_a, seg_b, seg_left, seg_right, dx, dy, mob, g, out)


@njit(cache=True, fastmath=FAST)
def cg(rhs, x, kf, ka, torus, tol, maxit, floor2=0.0):
    """Solve K x = rhs by conjugate gradients (x is the warm start, updated in place), K as
    ``k_product`` applies it: matrix-free (ka = ``no_k()``: on a torus K's uniform null space
    is projected out of rhs) or assembled with a shift, Jacobi-preconditioned by ka's
    inv_diag. Stops when the RMS residual is below tol x the mean |rhs|, or its squared norm
    below ``floor2`` (an absolute bound; 0: none); returns the iterations."""
    nb = len(rhs)
    inv_diag = ka[4]
    precond = len(inv_diag) > 0
    r = np.empty(nb)
    z = np.empty(nb)
    p = np.empty(nb)
    kp = np.empty(nb)
    if torus and len(ka[2]) == 0:
        rhs -= rhs.mean()
    k_product(x, kf, ka, kp)
    diag_scale = 0.0
    for b in range(nb):
        r[b] = rhs[b] - kp[b]
        diag_scale += abs(rhs[b])
    rr = 0.0
    rz = 0.0
    for b in range(nb):
        z[b] = inv_diag[b] * r[b] if precond else r[b]
        p[b] = z[b]
        rr += r[b] * r[b]
        rz += r[b] * z[b]
    target = max((tol * (diag_scale / nb + 1e-300)) ** 2 * nb, floor2)
    it = 0
    while rr > target and it < maxit:
        k_product(p, kf, ka, kp)
        pkp = 0.0
        for b in range(nb):
            pkp += p[b] * kp[b]
        if pkp <= 0.0:
            break
        alpha = rz / pkp
        rr = 0.0
        rz_new = 0.0
        for b in range(nb):
            x[b] += alpha * p[b]
            r[b] -= alpha * kp[b]
            z[b] = inv_diag[b] * r[b] if precond else r[b]
            rr += r[b] * r[b]
            rz_new += r[b] * z[b]
        beta = rz_new / rz
        rz = rz_new
        for b in range(nb):
            p[b] = z[b] + beta * p[b]
        it += 1
    return it


def _product(cons, x, kf, out):
    """out = K x: ``apply_k`` of kf without walls (cons None), ``wall_k.k_times`` with them;
    chosen when numba types the caller (``_product_impl``), so each case compiles only its
    own product."""
    raise NotImplementedError("called from numba only")


@overload(_product, inline="always", jit_options={"fastmath": FAST})
def _product_impl(cons, x, kf, out):
    if cons is None or isinstance(cons, (types.NoneType, types.Omitted)):

        def plain(cons, x, kf, out):
            apply_k(x, kf[0], kf[1], kf[2], kf[3], kf[4], kf[5], kf[6], kf[7], out)

        return plain

    def walled(cons, x, kf, out):
        k_times(cons, x, kf, out)

    return walled


@njit(cache=True, fastmath=FAST)
def cg_held(rhs, x, kf, target_area, tol, maxit, cons=None, project_mean=False):
    """Conjugate gradients (matrix-free, unpreconditioned) for K x = rhs on the held bubbles
    only: K restricted to the bubbles with a target (target_area > 0), the free ones' entries
    of x held at 0 (their multipliers: a free bubble is no constraint), x the warm start,
    updated in place. K restricted is not singular on a torus while any bubble is free, so
    nothing is projected out. Without walls (``cons`` None) K is ``apply_k`` of kf = (seg_a,
    seg_b, seg_left, seg_right, dx, dy, mob, g); with walls it is ``wall_k.k_times`` of the
    walls ``cons`` and kf = (seg_a, seg_b, seg_left, seg_right, is_vertex, dx, dy, mob, mobt,
    g), and with ``project_mean`` (the walls close the foam: ``wall_k.closed``) and every
    bubble held, rhs's mean is projected out first (K's uniform null space, as on a torus;
    ``wall_areas.k_solve``). Stops when the RMS residual is below tol x the mean |rhs|;
    returns the iterations."""
    nb = len(rhs)
    r = np.empty(nb)
    p = np.empty(nb)
    kp = np.empty(nb)
    any_free = False
    for b in range(nb):
        if target_area[b] <= 0.0:
            any_free = True
            x[b] = 0.0
            rhs[b] = 0.0
    if project_mean and not any_free and nb > 0:
        mean = rhs.mean()
        for b in range(nb):
            rhs[b] -= mean
    _product(cons, x, kf, kp)
    scale = 0.0
    rr = 0.0
    for b in range(nb):
        r[b] = rhs[b] - kp[b] if target_area[b] > 0.0 else 0.0
        p[b] = r[b]
        scale += abs(rhs[b])
        rr += r[b] * r[b]
    target = (tol * (scale / max(nb, 1) + 1e-300)) ** 2 * nb
    it = 0
    while rr > target and it < maxit:
        _product(cons, p, kf, kp)
        pkp = 0.0
        for b in range(nb):
            if target_area[b] > 0.0:
                pkp += p[b] * kp[b]
        if pkp <= 0.0:
            break
        alpha = rr / pkp
        rr_new = 0.0
        for b in range(nb):
            if target_area[b] > 0.0:
                x[b] += alpha * p[b]
                r[b] -= alpha * kp[b]
                rr_new += r[b] * r[b]
        beta = rr_new / rr
        rr = rr_new
        for b in range(nb):
            p[b] = r[b] + beta * p[b] if target_area[b] > 0.0 else 0.0
        it += 1
    return it


@njit(cache=True, fastmath=FAST)
def project_areas(pos, periods, mesh, lam, vertex_pressure, torus, work, pres, pressure_scale):
    """Project positions onto the area constraints, dx_p = mob_p sum_b c_b grad_p A_b with
    K c = A0 - A (Newton, until every area is within 1e-13 relative). Adds
    pressure_scale * c to ``pres`` (the Lagrange multipliers as pressures when it is 1/dt).
    mesh: (seg_a, seg_b, seg_wrap, film_start, bubble_start, bubble_film, bubble_sign,
    seg_left, seg_right, is_vertex, fixed, target_area); work: the scratch arrays (dx, dy,
    ln, areas, err, mult, hsum, mob, g)."""
    (
        seg_a, seg_b, seg_wrap, film_start, bubble_start, bubble_film, bubble_sign,
        seg_left, seg_right, is_vertex, fixed, target_area,
    ) = mesh  # fmt: skip
    dx, dy, ln, areas, err, mult, hsum, mob, g = work
    P = len(pos)
    S = len(seg_a)
    nb = len(target_area)
    any_free = False  # (a free bubble, target 0, is no constraint: cg_held leaves it out)
    for b in range(nb):
        if target_area[b] <= 0.0:
            any_free = True
    for _it in range(8):
        segments(pos, seg_a, seg_b, seg_wrap, periods, dx, dy, ln)
        areas_from_d(
            dx, dy, pos, seg_a, seg_b, film_start, bubble_start, bubble_film, bubble_sign, areas
        )
        emax = 0.0
        for b in range(nb):
            if target_area[b] <= 0.0:
                err[b] = 0.0
                continue
            err[b] = target_area[b] - areas[b]
            if abs(err[b]) > emax * target_area[b]:
                emax = abs(err[b]) / target_area[b]
        if emax < 1e-13:
            return
        for p in range(P):
            hsum[p] = 0.0
        for s in range(S):
            hsum[seg_a[s]] += ln[s]
            hsum[seg_b[s]] += ln[s]
        mobility(is_vertex, fixed, hsum, lam, vertex_pressure, mob)
        for b in range(nb):
            mult[b] = 0.0
        kf = (seg_a, seg_b, seg_left, seg_right, dx, dy, mob, g)
        if any_free:
            cg_held(err, mult, kf, target_area, 1e-14, 500)
        else:
            cg(err, mult, kf, no_k(), torus, 1e-14, 500, 0.0)
        apply_k(mult, seg_a, seg_b, seg_left, seg_right, dx, dy, mob, g, err)
        for p in range(P):
            pos[p, 0] += mob[p] * g[p, 0]
            pos[p, 1] += mob[p] * g[p, 1]
        for b in range(nb):
            pres[b] += pressure_scale * mult[b]
