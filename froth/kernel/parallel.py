"""The RKC kernel's hot loops on all cores, for large plain foams (docs/performance.md, "Two
cores"): ``par_rhs`` (the right-hand side, ``froth.kernel.ode.rhs``) and ``par_step`` (one
RKC step, ``froth.kernel.chebyshev.rkc_step``), with numba's ``parallel=True`` and
``prange``.

Every loop is in gather form: each output element (a segment's vector, length, tension and
mass rate, a point's velocity and mobility) is computed by exactly one iteration, from the
same values in the same order as the serial kernel computes it, so the bits depend neither on
the thread count nor on how numba splits the loops, and they are the serial kernel's bits
(tests/test_threads.py checks both). The loops are fused into few parallel regions (two an
evaluation, one a stage's update): each region ends in a barrier where every thread waits
for the slowest, and on a loaded machine a thread the scheduler has put aside holds the
others for its time slice (docs/performance.md, "Two cores"). No prange reductions and no scatters: the fastest
point's speed is a maximum over fixed chunks (CHUNKS of them) combined in chunk order (a
maximum is exact in any order), and the pairwise surfactant exchange, which the serial
kernel scatters from each vertex into its end segments in point order, is gathered by each
segment from its two end vertices in point order (each vertex's film count and tension sum
taken over its row of the vertex table, in the vertex loop's order). The serial kernel's
0.0 + c1 + c2 is the same sum. (The held gas pressures' error, ``pressures.gas_error``, was
gathered too, but its push J d rounds differently from ``areas.j_times``'s scatter, about an
ulp, though summed in the same order: it stays serial, and the parallel path keeps the
serial bits.)

Only plain scenes take this path (``froth.kernel.run_rkc.par_of``: no walls, no pressure
exact, no cyclic exchange, no gas diffusion: ``rkc.run_rkc``'s extras None), only from
PAR_POINTS points and only with 2 threads or more: with one the serial kernel is faster
(this module's loops on one thread take 2.1-2.4x the serial ones' time, docs/performance.md), and
since the two give the same bits the choice cannot move a result. The small scenes (the
golden ones, the quick-start) run the serial kernel, which does not compile this module at
all (``run_rkc``'s ``par`` argument is None for them, and numba prunes the calls).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from froth.kernel.areas import areas_from_d
from froth.kernel.chebyshev import damped
from froth.kernel.mobility import (
    DRAG_CONSISTENT,
    interior_velocity,
    vertex_mobility,
    vertex_velocity,
)
from froth.kernel.modes import FAST_RKC, PRESSURE_GAS, PRESSURE_NONE
from froth.kernel.ode import box_at, logs, strain_rate_at
from froth.laws import gas_pressure, pairwise_exchange, tension

# the parallel kernels run from this many points (a relaxed 10,000-bubble foam has ~70,000,
# the quick-start's 64 bubbles ~700): below it the serial kernel
PAR_POINTS = 20_000
# the fixed chunks a maximum is taken over (whatever the thread count)
CHUNKS = 64


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _chunk(n, c):
    """The range [lo, hi) of chunk c of CHUNKS over n items."""
    return (n * c) // CHUNKS, (n * (c + 1)) // CHUNKS


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy", parallel=True)
def _segments(mesh, prm, pos, mass, periods, w, jumps):
    """Per segment: its vector and length (``areas.segments``), its tension (Eq. 6, by
    ``ode.logs`` on each chunk), its tension vector and, with ``jumps``, its pressure jump / 2
    (cs), as ``rhs`` forms them. One parallel region."""
    seg_a, seg_b, wrap = mesh.seg_a, mesh.seg_b, mesh.seg_wrap
    dx, dy, ln, gam, tx, ty, cs = (
        w.seg.dx, w.seg.dy, w.seg.ln, w.seg.gam, w.seg.tx, w.seg.ty, w.seg.cs,
    )  # fmt: skip
    gamma0 = mesh.seg_gamma0
    pres = w.bub.pres
    left, right = mesh.seg_left, mesh.seg_right
    p_out = prm.p_out
    held = prm.pressure_mode != PRESSURE_NONE and len(mesh.bubble_start) > 1
    S = len(seg_a)
    E_hat = prm.E_hat
    surf = E_hat > 0.0
    # the box's entries read once (in the loop they were read again at every segment: the
    # loop did not vectorise, 1.7x the serial loop's time on one thread)
    p00, p01, p10, p11 = periods[0, 0], periods[0, 1], periods[1, 0], periods[1, 1]
    for c in prange(CHUNKS):
        lo, hi = _chunk(S, c)
        for s in range(lo, hi):
            a = seg_a[s]
            b = seg_b[s]
            x = pos[b, 0] - pos[a, 0] + wrap[s, 0] * p00 + wrap[s, 1] * p10
            y = pos[b, 1] - pos[a, 1] + wrap[s, 0] * p01 + wrap[s, 1] * p11
            dx[s] = x
            dy[s] = y
            ln[s] = np.sqrt(x * x + y * y)
        if surf:
            for s in range(lo, hi):
                tx[s] = mass[s] / ln[s]
            logs(tx[lo:hi], ty[lo:hi], cs[lo:hi])
            for s in range(lo, hi):
                gam[s] = tension(gamma0[s], E_hat, ty[s])
        else:
            for s in range(lo, hi):
                gam[s] = gamma0[s]
        for s in range(lo, hi):
            tx[s] = gam[s] * (dx[s] / ln[s])
            ty[s] = gam[s] * (dy[s] / ln[s])
        if jumps:
            for s in range(lo, hi):
                if held:
                    pl = pres[left[s]] if left[s] >= 0 else p_out
                    pr = pres[right[s]] if right[s] >= 0 else p_out
                    cs[s] = 0.5 * (pl - pr)
                else:
                    cs[s] = 0.0


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy", parallel=True)
def _jumps(mesh, prm, w):
    """Each segment's pressure jump / 2 (``rhs``'s cs), after the gas law's pressures."""
    pres, cs = w.bub.pres, w.seg.cs
    left, right = mesh.seg_left, mesh.seg_right
    p_out = prm.p_out
    for s in prange(len(cs)):
        pl = pres[left[s]] if left[s] >= 0 else p_out
        pr = pres[right[s]] if right[s] >= 0 else p_out
        cs[s] = 0.5 * (pl - pr)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy", parallel=True)
def _points(mesh, prm, pos, erate, w, vel, dmass, top, pairwise):
    """One parallel region of 3 x CHUNKS chunks: Eqs. 1 and 3 at the interior points, each
    from its film's segments s and u (chunks of the segments); Eq. 4 at the vertices, each
    from the end segments w.pt.vtab lists for it (chunks of the points, no walls); and each
    segment's dm/dt, the pairwise Eq. 5 gathered from its end vertices in point order, each
    vertex's film count and tension sum taken over its vtab row in the vertex loop's order
    (chunks of the segments). top[c] = the largest squared speed in chunk c."""
    seg_a, seg_b = mesh.seg_a, mesh.seg_b
    is_vertex, fixed = mesh.is_vertex, mesh.fixed
    dx, dy, ln, gam, tx, ty, cs = (
        w.seg.dx, w.seg.dy, w.seg.ln, w.seg.gam, w.seg.tx, w.seg.ty, w.seg.cs,
    )  # fmt: skip
    mob, mobt, vtab = w.pt.mob, w.pt.mobt, w.pt.vtab
    D = vtab.shape[1]
    S = len(seg_a)
    P = len(pos)
    surf = prm.E_hat > 0.0
    lam = prm.lam
    mu = prm.mu
    consistent = prm.vertex_drag == DRAG_CONSISTENT
    mu_t = prm.mu if surf else 0.0
    vertex_pressure = prm.vertex_pressure
    d_m = prm.D_m
    for c in prange(3 * CHUNKS):
        vmax = 0.0
        if c < CHUNKS:  # the interior points, by the segments s that end at them
            lo, hi = _chunk(S, c)
            for s in range(lo, hi):
                q = seg_b[s]
                if is_vertex[q]:
                    continue
                u = s + 1
                if u == S or seg_a[u] != q:  # the last segment of a closed film: u is its first
                    u = s
                    while u > 0 and seg_a[u] == seg_b[u - 1]:
                        u -= 1
                hs = ln[s] + ln[u]
                if fixed[q] or hs == 0.0:
                    mob[q] = 0.0
                    vel[q, 0] = erate * pos[q, 1]
                    vel[q, 1] = 0.0
                    continue
                fqx = -tx[s] + tx[u]
                fqy = -ty[s] + ty[u]
                cqx = dx[s] + dx[u]
                cqy = dy[s] + dy[u]
                pqx = cs[s] * dy[s] + cs[s] * dy[u]
                pqy = -(cs[s] * dx[s]) - cs[s] * dx[u]
                m, vx, vy = interior_velocity(
                    fqx, fqy, cqx, cqy, pqx, pqy, -gam[s] + gam[u], 0.5 * hs, lam, mu, surf, False
                )
                mob[q] = m
                sp = vx * vx + vy * vy
                if sp > vmax:
                    vmax = sp
                vel[q, 0] = vx + erate * pos[q, 1]
                vel[q, 1] = vy
        elif c < 2 * CHUNKS:  # the vertices
            lo, hi = _chunk(P, c - CHUNKS)
            for p in range(lo, hi):
                if not is_vertex[p]:
                    continue
                fvx = 0.0
                fvy = 0.0
                hs = 0.0
                pvx = 0.0
                pvy = 0.0
                sxx = 0.0
                sxy = 0.0
                syy = 0.0
                for k in range(D):
                    e = vtab[p, k]
                    if e < 0:
                        break
                    sg = e >> 1
                    if e & 1 == 0:  # the segment starts here
                        fvx += tx[sg]
                        fvy += ty[sg]
                    else:
                        fvx -= tx[sg]
                        fvy -= ty[sg]
                    pvx += cs[sg] * dy[sg]
                    pvy -= cs[sg] * dx[sg]
                    hs += ln[sg]
                    if consistent:
                        sxx += dx[sg] * dx[sg] / ln[sg]
                        sxy += dx[sg] * dy[sg] / ln[sg]
                        syy += dy[sg] * dy[sg] / ln[sg]
                if fixed[p] or hs == 0.0:
                    mob[p] = 0.0
                    if consistent:
                        mobt[p, 0] = 0.0
                        mobt[p, 1] = 0.0
                    vel[p, 0] = erate * pos[p, 1]
                    vel[p, 1] = 0.0
                    continue
                if consistent:
                    mxx, mxy, myy = vertex_mobility(lam, mu_t, hs, sxx, sxy, syy)
                    if not vertex_pressure:
                        pvx = 0.0
                        pvy = 0.0
                    vx = mxx * (fvx + pvx) + mxy * (fvy + pvy)
                    vy = mxy * (fvx + pvx) + myy * (fvy + pvy)
                    keep = 1.0 if vertex_pressure else 0.0
                    mob[p] = keep * mxx
                    mobt[p, 0] = keep * mxy
                    mobt[p, 1] = keep * myy
                else:
                    m, vx, vy = vertex_velocity(fvx, fvy, pvx, pvy, hs, lam, vertex_pressure)
                    mob[p] = m
                sp = vx * vx + vy * vy
                if sp > vmax:
                    vmax = sp
                vel[p, 0] = vx + erate * pos[p, 1]
                vel[p, 1] = vy
        else:  # the segments' exchange
            lo, hi = _chunk(S, c - 2 * CHUNKS)
            for s in range(lo, hi):
                acc = 0.0
                if pairwise:
                    a = seg_a[s]
                    b = seg_b[s]
                    for end in range(2):  # (its two ends in point order, as the scatter)
                        v = (a if a <= b else b) if end == 0 else (b if a <= b else a)
                        if not is_vertex[v]:
                            continue
                        gs = 0.0
                        n = 0
                        for k in range(D):
                            e = vtab[v, k]
                            if e < 0:
                                break
                            gs += gam[e >> 1]
                            n += 1
                        acc += pairwise_exchange(float(n), gam[s], gs)
                    acc = d_m * acc
                dmass[s] = acc
        top[c] = vmax


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def par_rhs(mesh, prm, t, pos, mass, periods, w, vel, dmass):
    """``froth.kernel.ode.rhs`` of a plain scene (extras None) on all cores, in two parallel
    regions (three with the explicit gas law, whose pressures need the areas first): the
    same velocities, rates, work arrays and largest speed, bit for bit."""
    nb = len(mesh.bubble_start) - 1
    gas = prm.pressure_mode == PRESSURE_GAS and nb > 0
    _segments(mesh, prm, pos, mass, periods, w, not gas)
    if gas:
        areas_from_d(
            w.seg.dx, w.seg.dy, pos, mesh.seg_a, mesh.seg_b, mesh.film_start,
            mesh.bubble_start, mesh.bubble_film, mesh.bubble_sign, w.bub.areas,
        )  # fmt: skip
        for b in range(nb):
            w.bub.pres[b] = gas_pressure(mesh.gas_c[b], w.bub.areas[b])
        _jumps(mesh, prm, w)
    erate = strain_rate_at(prm, t)
    top = np.zeros(3 * CHUNKS)
    pairwise = prm.E_hat > 0.0 and prm.D_m > 0.0 and mesh.ring.shape[0] == 0
    _points(mesh, prm, pos, erate, w, vel, dmass, top, pairwise)
    vmax = 0.0
    for c in range(3 * CHUNKS):
        if top[c] > vmax:
            vmax = top[c]
    return np.sqrt(vmax)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy", parallel=True)
def _combine(x, m, coef, stage, flags):
    """One parallel region: a stage's Y_j = mu Y_j-1 + nu Y_j-2 + (1 - mu - nu) Y0 + hm (F_j-1
    - a F0) and the shift (y2 = y1, y1 = Y_j), as ``rkc_step`` forms them, for the positions
    (flattened, x) and the masses (m), by CHUNKS chunks of each; coef = (mu, nu, hm, ajm1),
    and stage 1 (y2 = Y0, y1 = Y0 + hm F0) where ajm1 is nan. flags[c]: every mass of chunk c
    of the new Y_j is > 0 (nan is not)."""
    mu, nu, hm, ajm1 = coef
    first = not (ajm1 == ajm1)
    c0 = 1.0 - mu - nu
    f0x, f0m, fjx, fjm, y1x, y1m, y2x, y2m, yjx, yjm = stage
    for c in prange(CHUNKS):
        lo, hi = _chunk(len(x), c)
        for i in range(lo, hi):
            if first:
                y2x[i] = x[i]
                y1x[i] = x[i] + hm * f0x[i]
            else:
                yjx[i] = mu * y1x[i] + nu * y2x[i] + c0 * x[i] + hm * (fjx[i] - ajm1 * f0x[i])
                y2x[i] = y1x[i]
                y1x[i] = yjx[i]
        lo, hi = _chunk(len(m), c)
        ok = True
        for q in range(lo, hi):
            if first:
                y2m[q] = m[q]
                y1m[q] = m[q] + hm * f0m[q]
            else:
                yjm[q] = mu * y1m[q] + nu * y2m[q] + c0 * m[q] + hm * (fjm[q] - ajm1 * f0m[q])
                y2m[q] = y1m[q]
                y1m[q] = yjm[q]
            if not (y1m[q] > 0.0):
                ok = False
        flags[c] = ok


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _all(flags):
    for c in range(len(flags)):
        if not flags[c]:
            return False
    return True


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def par_step(mesh, prm, pos, mass, ref, time, h, s, w, stage, box):
    """``froth.kernel.chebyshev.rkc_step`` of a plain scene on all cores (its stages by
    ``par_rhs``, its vector updates by ``_combine``): the same result, bit for bit. The
    masses' check before each stage's evaluation and after the last reads the flags the
    update before it left (the same test of the same values)."""
    box_ref, strain_ref = ref
    f0x, f0m, fjx, fjm, y1x, y1m, y2x, y2m, yjx, yjm = stage
    # the positions flattened (p, k) -> 2 p + k: the same elements in the same formulas
    flat = (
        f0x.reshape(-1), f0m, fjx.reshape(-1), fjm, y1x.reshape(-1), y1m, y2x.reshape(-1), y2m,
        yjx.reshape(-1), yjm,
    )  # fmt: skip
    pos1 = pos.reshape(-1)
    flags = np.empty(CHUNKS, np.bool_)
    w0, w1 = damped(s)
    bjm1 = 1.0 / (2.0 * w0) ** 2
    bjm2 = bjm1
    mus = w1 * bjm1
    _combine(pos1, mass, (0.0, 0.0, h * mus, np.nan), flat, flags)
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
        if not _all(flags):
            return False
        box_at(prm, box_ref, strain_ref, time + h * thjm1, box)
        v = par_rhs(mesh, prm, time + h * thjm1, y1x, y1m, box, w, fjx, fjm)
        if not np.isfinite(v):
            return False
        _combine(pos1, mass, (mu, nu, h * mus, ajm1), flat, flags)
        thj = mu * thjm1 + nu * thjm2 + mus * (1.0 - ajm1)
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
    return _all(flags)
