"""The right-hand side RKC integrates: the whole model as an ODE in (positions, segment masses),

    dx/dt = v(x, m, box(t)) + strain_rate(t) * (y, 0)      (Eqs. 1, 3, 4 and the affine shear)
    dm/dt = exchange(gamma)                                  (Eq. 5; Eq. 6 gives gamma)

with the box a known function of time (the strain protocol: ``strain_at``, ``box_at``).
``rhs`` evaluates it (the same physics as the explicit ``froth.kernel.step.run_chunk``, to
rounding), ``logs`` is the tension law's logarithm done once per segment, ``mobility_kind``
says how the pressures' share of the motion reads the mobilities.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from froth.kernel.areas import areas_from_d, segments
from froth.kernel.mobility import (
    DRAG_CONSISTENT,
    interior_velocity,
    vertex_mobility,
    vertex_velocity,
)
from froth.kernel.modes import FAST_RKC, PRESSURE_GAS, PRESSURE_NONE, SHEAR_OSCILLATE, SHEAR_RATE
from froth.kernel.walls import (
    add_arc_areas,
    energy_push,
    has_energy,
    has_walls,
    hold_velocities,
    set_time,
    wall_tensions,
)
from froth.laws import cyclic_exchange, gas_pressure, pairwise_exchange, tension

# logs: ln 2 in two parts (fdlibm's), and the bounds of the positive normal numbers
LN2_HI = 6.93147180369123816490e-01
LN2_LO = 1.90821492927058770002e-10
TINY = 2.2250738585072014e-308
HUGE = 1.7976931348623157e308


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def logs(x, out, scratch):
    """out = log(x), in loops that vectorise (np.log is a call per element, the step's largest
    single cost): x = 2^e m with m in [1/sqrt 2, sqrt 2), log m = 2 atanh(z), z = (m - 1) /
    (m + 1), |z| <= 0.172, by its series to z^23 (the next term is below 1e-17 of it), log x =
    e ln 2 + log m. Within 2 ulp of np.log (tests/test_kernel_reference.py). Zero, negative,
    non-finite and subnormal x go to np.log (its -inf and nan are what the blow-up checks
    read). scratch: a float array as long as x (its bits hold the mantissas)."""
    xi = x.view(np.int64)
    mi = scratch.view(np.int64)
    n = len(x)
    for i in range(n):
        b = xi[i]
        mi[i] = (b & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000
        out[i] = ((b >> 52) & 0x7FF) - 1023
    for i in range(n):
        m0 = scratch[i]
        big = m0 > 1.4142135623730951
        m = 0.5 * m0 if big else m0
        e = out[i] + (1.0 if big else 0.0)
        z = (m - 1.0) / (m + 1.0)
        z2 = z * z
        p = 1.0 / 23.0
        p = p * z2 + 1.0 / 21.0
        p = p * z2 + 1.0 / 19.0
        p = p * z2 + 1.0 / 17.0
        p = p * z2 + 1.0 / 15.0
        p = p * z2 + 1.0 / 13.0
        p = p * z2 + 1.0 / 11.0
        p = p * z2 + 1.0 / 9.0
        p = p * z2 + 1.0 / 7.0
        p = p * z2 + 1.0 / 5.0
        p = p * z2 + 1.0 / 3.0
        out[i] = e * LN2_HI + ((2.0 * z + 2.0 * z * z2 * p) + e * LN2_LO)
    for i in range(n):
        if not (x[i] >= TINY and x[i] <= HUGE):
            out[i] = np.log(x[i])


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def tensions(mass, ln, gamma0, E_hat, surf, dx, dy, gam, tx, ty, cs):
    """Eq. 6 and the tension vectors (tx, ty), per segment, as ``rhs`` forms them (tx, ty, cs
    are scratch until filled): of all the segments (``rhs``) or of one chunk's slices
    (``froth.kernel.parallel``: a loop from 0 over a slice vectorises, one over a range of
    the whole arrays did not)."""
    n = len(ln)
    if surf:
        for s in range(n):
            tx[s] = mass[s] / ln[s]
        logs(tx, ty, cs)
        for s in range(n):
            gam[s] = tension(gamma0[s], E_hat, ty[s])
    else:
        for s in range(n):
            gam[s] = gamma0[s]
    for s in range(n):
        tx[s] = gam[s] * (dx[s] / ln[s])
        ty[s] = gam[s] * (dy[s] / ln[s])


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def jumps(pres, left, right, p_out, held, cs):
    """Each segment's pressure jump / 2 (``rhs``'s cs; 0 unless the pressures are held), of
    all the segments or of one chunk's slices. (The test of ``held`` outside the loops: inside
    it, the serial rhs took 2% longer.)"""
    if held:
        for s in range(len(cs)):
            pl = pres[left[s]] if left[s] >= 0 else p_out
            pr = pres[right[s]] if right[s] >= 0 else p_out
            cs[s] = 0.5 * (pl - pr)
    else:
        for s in range(len(cs)):
            cs[s] = 0.0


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
def box_at(prm, periods_ref, strain_ref, t, out):
    """The box at time t: the reference box sheared by strain(t) - strain_ref."""
    de = strain_at(prm, t) - strain_ref
    for i in range(2):
        out[i, 0] = periods_ref[i, 0] + de * periods_ref[i, 1]
        out[i, 1] = periods_ref[i, 1]


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def rhs(mesh, prm, t, pos, mass, periods, w, vel, dmass, extras=True, seg_known=False):
    """Velocities (P, 2) and surfactant rates dm/dt (S,) of the state (pos, mass) at time t in
    the box ``periods``; ``w`` holds the work arrays (on return: the segment vectors, lengths,
    tensions and the mobilities of this state). Returns the largest speed.

    Per segment first (vectors, Eq. 6, the tension vectors, the pressure jump), in loops that
    vectorise apart from the logarithm's; then each point gathers from its segments: an
    interior point from its film's two consecutive segments (Eqs. 1, 3), a vertex from the
    end segments ``w.pt.vtab`` lists for it in segment order (Eq. 4, and Eq. 5's sums). The sums
    are those ``froth.kernel.step._scatter`` forms for the explicit kernel, in the same order,
    without scattering into per-point accumulators. extras: None for a scene without walls
    and the cyclic exchange, whose code is then pruned from the compile (numba drops the
    branches on a None argument: ``froth.kernel.rkc.run_rkc``); True (the default) keeps it,
    the mesh deciding at run time. seg_known: w.seg.dx, dy, ln already hold the segments of
    (pos, periods) (``segments``, the same function: the same bits), as at a fresh F0 after the
    step loop's topology check; they are not computed again."""
    seg_a, seg_b = mesh.seg_a, mesh.seg_b
    is_vertex, fixed = mesh.is_vertex, mesh.fixed
    S = len(seg_a)
    P = len(pos)
    nb = len(mesh.bubble_start) - 1
    dx, dy, ln, gam, tx, ty, cs = (
        w.seg.dx,
        w.seg.dy,
        w.seg.ln,
        w.seg.gam,
        w.seg.tx,
        w.seg.ty,
        w.seg.cs,
    )
    surf = prm.E_hat > 0.0
    lam = prm.lam
    if extras is not None and has_walls(mesh.cons):  # the curves where they are at t
        set_time(mesh.cons, t)
    if not seg_known:
        segments(pos, seg_a, seg_b, mesh.seg_wrap, periods, dx, dy, ln)
    # Eq. 6 (tx, ty, cs are scratch until filled below)
    tensions(mass, ln, mesh.seg_gamma0, prm.E_hat, surf, dx, dy, gam, tx, ty, cs)
    if extras is not None and surf and has_walls(mesh.cons):  # a wall piece's own tension
        wall_tensions(mesh.cons, mesh.seg_gamma0, dx, dy, ln, gam, tx, ty)
    pres = w.bub.pres
    if prm.pressure_mode == PRESSURE_GAS and nb > 0:
        areas_from_d(
            dx,
            dy,
            pos,
            seg_a,
            seg_b,
            mesh.film_start,
            mesh.bubble_start,
            mesh.bubble_film,
            mesh.bubble_sign,
            w.bub.areas,
        )
        if extras is not None and has_walls(mesh.cons):  # curved walls: their arcs' areas
            add_arc_areas(mesh.cons, pos, seg_a, seg_b, dx, dy, mesh.seg_left, mesh.seg_right,
                          w.bub.areas)  # fmt: skip
        for b in range(nb):
            pres[b] = gas_pressure(mesh.gas_c[b], w.bub.areas[b])
    # each segment's pressure jump / 2 (exact areas: the multipliers in w.bub.pres, solved at the
    # start of the step, held over it)
    held = prm.pressure_mode != PRESSURE_NONE and nb > 0
    jumps(pres, mesh.seg_left, mesh.seg_right, prm.p_out, held, cs)
    erate = strain_rate_at(prm, t)
    vmax = 0.0
    # with walls, the whole tangential force moves interior points (mobility.py), at E_hat = 0
    # too, over the normal drag lam (docs/physics.md, "Walls at E_hat = 0")
    full = has_walls(mesh.cons)
    tang = surf or full
    mu_i = prm.mu if surf else lam
    # the interior points: Eq. 1 (normal, drag lambda), Eq. 3 (tangential, drag mu), each
    # between its film's segments s and u
    for s in range(S):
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
            w.pt.mob[q] = 0.0
            vel[q, 0] = erate * pos[q, 1]
            vel[q, 1] = 0.0
            continue
        fqx = -tx[s] + tx[u]
        fqy = -ty[s] + ty[u]
        cqx = dx[s] + dx[u]
        cqy = dy[s] + dy[u]
        pqx = cs[s] * dy[s] + cs[s] * dy[u]
        pqy = -(cs[s] * dx[s]) - cs[s] * dx[u]
        # (m = 1 / (lam h) = 2 / (lam hs) exactly: the mobility of Eq. 1)
        m, vx, vy = interior_velocity(
            fqx, fqy, cqx, cqy, pqx, pqy, -gam[s] + gam[u], 0.5 * hs, lam, mu_i, tang, full
        )
        w.pt.mob[q] = m
        sp = vx * vx + vy * vy
        if sp > vmax:
            vmax = sp
        vel[q, 0] = vx + erate * pos[q, 1]
        vel[q, 1] = vy
    # the vertices: Eq. 4 (fixed points are carried by the affine shear, as the explicit
    # kernel carries them), and the sums of the pairwise Eq. 5
    vtab = w.pt.vtab
    D = vtab.shape[1]
    pairwise = surf and prm.D_m > 0.0 and mesh.ring.shape[0] == 0
    consistent = prm.vertex_drag == DRAG_CONSISTENT
    walls = has_walls(mesh.cons)
    seg_wall = mesh.cons.seg_wall
    seg_con, wall_motion = mesh.cons.seg_con, mesh.cons.motion
    mu_t = prm.mu if surf else 0.0  # (the consistent drag: no sliding drag without surfactant)
    energy = walls and has_energy(mesh.cons)  # (a constraint's e1: a force on its film ends)
    for s in range(S):
        dmass[s] = 0.0
    for p in range(P):
        if not is_vertex[p]:
            continue
        fvx = 0.0
        fvy = 0.0
        hs = 0.0
        pvx = 0.0
        pvy = 0.0
        gs = 0.0
        sxx = 0.0
        sxy = 0.0
        syy = 0.0
        n = 0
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
            if walls and seg_wall[sg]:  # a wall piece: no drag, no exchange (walls.py); a
                # curved one's push is the wall's to take (walls.drop_arc_push)
                if wall_motion[seg_con[sg], 10] != 0.0:
                    pvx += cs[sg] * dy[sg]
                    pvy -= cs[sg] * dx[sg]
                continue
            pvx += cs[sg] * dy[sg]
            pvy -= cs[sg] * dx[sg]
            hs += ln[sg]
            gs += gam[sg]
            if consistent:
                sxx += dx[sg] * dx[sg] / ln[sg]
                sxy += dx[sg] * dy[sg] / ln[sg]
                syy += dy[sg] * dy[sg] / ln[sg]
            n += 1
        if pairwise:  # dm_i/dt = D_m sum_{j != i} (gamma_i - gamma_j) at each vertex
            for k in range(D):
                e = vtab[p, k]
                if e < 0:
                    break
                sg = e >> 1
                if not (walls and seg_wall[sg]):
                    dmass[sg] += pairwise_exchange(float(n), gam[sg], gs)
        if energy:  # -grad E1 of the curve the point slides on (walls.energy_push)
            ex, ey = energy_push(mesh.cons.point, mesh.cons.ecode, mesh.cons.evals,
                                 mesh.cons.par, p, pos[p, 0], pos[p, 1])  # fmt: skip
            fvx += ex
            fvy += ey
        if fixed[p] or hs == 0.0:
            w.pt.mob[p] = 0.0
            if consistent or walls:  # (the tensor's other entries too: _push reads them)
                w.pt.mobt[p, 0] = 0.0
                w.pt.mobt[p, 1] = 0.0
            vel[p, 0] = erate * pos[p, 1]
            vel[p, 1] = 0.0
            continue
        if consistent:
            mxx, mxy, myy = vertex_mobility(lam, mu_t, hs, sxx, sxy, syy)
            if not prm.vertex_pressure:
                pvx = 0.0
                pvy = 0.0
            vx = mxx * (fvx + pvx) + mxy * (fvy + pvy)
            vy = mxy * (fvx + pvx) + myy * (fvy + pvy)
            # the pressures' share (K, _push): M^-1, or nothing without vertex_pressure
            keep = 1.0 if prm.vertex_pressure else 0.0
            w.pt.mob[p] = keep * mxx
            w.pt.mobt[p, 0] = keep * mxy
            w.pt.mobt[p, 1] = keep * myy
        else:
            m, vx, vy = vertex_velocity(fvx, fvy, pvx, pvy, hs, lam, prm.vertex_pressure)
            w.pt.mob[p] = m
            if walls:  # the tensor form the walls' projection reads (walls.hold_velocities)
                w.pt.mobt[p, 0] = 0.0
                w.pt.mobt[p, 1] = m
        sp = vx * vx + vy * vy
        if sp > vmax:
            vmax = sp
        vel[p, 0] = vx + erate * pos[p, 1]
        vel[p, 1] = vy
    if pairwise:
        for s in range(S):
            dmass[s] = prm.D_m * dmass[s]
    elif extras is not None and surf and prm.D_m > 0.0:  # cyclic: around each vertex (mesh.ring)
        ring = mesh.ring
        for r in range(ring.shape[0]):
            s1 = ring[r, 0]
            s2 = ring[r, 1]
            s3 = ring[r, 2]
            if walls and (seg_wall[s1] or seg_wall[s2] or seg_wall[s3]):
                continue  # (a film ending on a wall exchanges with no wall piece)
            dmass[s1] += prm.D_m * cyclic_exchange(gam[s1], gam[s2])
            dmass[s2] += prm.D_m * cyclic_exchange(gam[s2], gam[s3])
            dmass[s3] += prm.D_m * cyclic_exchange(gam[s3], gam[s1])
    if extras is not None and walls:  # the points on walls move along them (walls.py)
        hold_velocities(mesh.cons, pos, vel, w.pt.mob, is_vertex, w.pt.mobt, True)
        vmax = 0.0
        for p in range(P):
            sp = vel[p, 0] * vel[p, 0] + vel[p, 1] * vel[p, 1]
            if sp > vmax:
                vmax = sp
    return np.sqrt(vmax)


@njit(cache=True)
def mobility_kind(mesh, prm):
    """How the pressures' share of the motion reads the mobilities: the vertices' tensors
    (DRAG_CONSISTENT) under the consistent drag, and wherever walls project them."""
    if prm.vertex_drag == DRAG_CONSISTENT or has_walls(mesh.cons):
        return DRAG_CONSISTENT
    return prm.vertex_drag
