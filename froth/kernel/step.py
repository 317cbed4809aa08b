"""The explicit kernel: forward-Euler steps of the whole model (``run_chunk``), its record
row (``record_row``), the gas modes' rate (``gas_rate_max``), the films' gas flux and the
diffusion (``film_flux``, ``diffuse``), and the two named tuples both integrators take
(``Mesh``, ``Params``). What it shares with RKC has its own modules: ``froth.kernel.areas``
(the areas and the area system), ``froth.kernel.mobility`` (the drag), ``froth.kernel.modes``
(the codes and flags).

See ``froth.mesh.foam`` for the layout. Every function here works on plain arrays so it can be
compiled once and reused; the Python layer (``froth.kernel.protocols``) owns the state.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from froth.kernel.areas import (
    apply_k,
    area_rates_of,
    areas_from_d,
    j_times,
    project_areas,
    segments,
)
from froth.kernel.mobility import (
    DRAG_CONSISTENT,
    drag_sums,
    interior_velocity,
    mobility,
    times_mobility,
    vertex_mobility,
    vertex_velocity,
)
from froth.kernel.modes import (
    FAST,
    FAST_RKC,
    PRESSURE_EXACT,
    PRESSURE_GAS,
    SHEAR_OSCILLATE,
    SHEAR_RATE,
    SINGLE_BLOCKED,
    SINGLE_NO,
)
from froth.kernel.wall_areas import project_walls
from froth.kernel.walls import (
    add_arc_areas,
    add_energy_push,
    drop_arc_push,
    drop_wall_lengths,
    has_walls,
    hold_xy,
    set_time,
    snap,
    turn_xy,
)
from froth.laws import (
    cyclic_exchange,
    film_stress,
    gas_pressure,
    pairwise_exchange,
    tension,
)
from froth.mesh.primitives import bubble_areas  # noqa: F401 - part of the kernel API

# ----------------------------------------------------------------------------- the step
# the two named structures both integrators take (built once per kernel call): the mesh's
# connectivity and per-segment constants (rebuilt after each topology change; froth.mesh.foam
# for the arrays), and the physics with the strain protocol
Mesh = namedtuple(
    "Mesh",
    "seg_a seg_b seg_wrap seg_gamma0 seg_left seg_right seg_single is_vertex fixed "
    "film_start bubble_start bubble_film bubble_sign gas_c target_area ring cons",
)
# the steps one explicit kernel call is asked for (``run_chunk``)
Chunk = namedtuple("Chunk", "dt time strain nsteps tol record_every step_offset")
Params = namedtuple(
    "Params",
    "E_hat mu lam D_m p_out l_min l_max l_curve vertex_pressure pressure_mode "
    "shear_mode rate amp omega t0 strain0 a_av box_area vertex_drag diffusion C_w "
    "t2_area t2_rate",
    # diffusion: K of Surface Evolver's DIFFUSION (0: none, not a bit changed); C_w: the gas
    # law's constant, which the diffused gas contents are recomputed from (gas_constants);
    # t2_area, t2_rate: with diffusion, rkc's watch for T2s (gas_flow.t2_watch; 0: none)
    defaults=(0.0, 0.0, 0.0, 0.0),
)

# status codes returned by run_chunk
DONE = 0  # all requested steps taken
TOPOLOGY = 1  # a segment left [l_min, l_max] or a one-segment film is shorter than l_min
BLOWUP = 2  # the next step would give a non-finite or negative state (not applied)
SETTLED = 3  # the fastest point is slower than the tolerance (relax until)

# columns of a record row (docs/contract.md's record columns, t1 filled in by the caller)
ROW_T, ROW_STRAIN, ROW_SXY, ROW_SXYU, ROW_SXX, ROW_SYY, ROW_GAV, ROW_T1, ROW_E, ROW_AERR = range(10)
ROW_WIDTH = 10


@njit(cache=True, fastmath=FAST)
def _scatter(P, seg, d, gam, pressure, pres, p_out, sums):
    """The per-point sums of the segments at points 0..P-1, zeroed first, that Eqs. 1, 3 and
    4 read: ``sums`` = (fx, fy, cx, cy, hsum, tg, px, py), the tension force, the chord sum,
    the length sum, the tension difference and, with ``pressure``, the pressure force from
    the bubble pressures ``pres`` (p_out outside an open foam). seg: (seg_a, seg_b, seg_left,
    seg_right); d: the segment vectors and lengths (dx, dy, ln); gam: the tensions. The
    explicit step's (run_chunk); the RKC right-hand side (ode.rhs) gathers the same sums in
    the same order point by point (both tested against the numpy reference,
    tests/test_kernel_reference.py)."""
    seg_a, seg_b, seg_left, seg_right = seg
    dx, dy, ln = d
    fx, fy, cx, cy, hsum, tg, px, py = sums
    for p in range(P):
        fx[p] = 0.0
        fy[p] = 0.0
        cx[p] = 0.0
        cy[p] = 0.0
        hsum[p] = 0.0
        tg[p] = 0.0
        px[p] = 0.0
        py[p] = 0.0
    for s in range(len(seg_a)):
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
        if pressure:
            pl = pres[seg_left[s]] if seg_left[s] >= 0 else p_out
            pr = pres[seg_right[s]] if seg_right[s] >= 0 else p_out
            c = 0.5 * (pl - pr)
            px[a] += c * dy[s]
            py[a] -= c * dx[s]
            px[b] += c * dy[s]
            py[b] -= c * dx[s]


@njit(cache=True, fastmath=FAST_RKC)
def film_flux(seg_left, seg_right, ln, pres, K, out):
    """out[b] = sum over b's segments of K (p_b - p_c) l: the gas bubble b loses a unit of
    time through its films (Surface Evolver's DIFFUSION K), at the pressures ``pres`` and the
    lengths ``ln``. Films on the outside of an open foam or on a wall (a side -1) carry none;
    antisymmetric, so the total is 0 to rounding. The one home of the films' gas flux
    (``diffuse``, ``gas_flow.drain_limit``)."""
    for b in range(len(out)):
        out[b] = 0.0
    for s in range(len(seg_left)):
        a = seg_left[s]
        c = seg_right[s]
        if a < 0 or c < 0 or a == c:
            continue
        q = K * (pres[a] - pres[c]) * ln[s]
        out[a] += q
        out[c] -= q


@njit(cache=True, fastmath=FAST_RKC)
def diffuse(seg_left, seg_right, ln, pres, K, dt, C_w, a_av, gas, gas_c, target_area, flow):
    """Gas diffusion through the films over dt (Surface Evolver's DIFFUSION K): a segment of
    length l between bubbles L and R carries dt K (p_L - p_R) l of gas, counted as area at
    the reference pressure C_w / A_av (under the gas law P A = gas_c = C_w A0 / A_av, so
    that is the bubble's target area A0), from L to R. Adds it to ``target_area`` and, under
    the gas law (``gas``), sets ``gas_c`` from the new targets as
    ``froth.kernel.limits.gas_constants`` does, to the bit (no reciprocal estimates here:
    FAST_RKC), so that a run resumed from a checkpoint, which recomputes them, goes on
    exactly. Films on the outside of an open foam or on a wall (a side -1) carry none.
    Antisymmetric: the total is conserved to rounding. ``flow``: (B,) scratch, left holding
    each bubble's loss rate -dA0/dt (``film_flux``)."""
    film_flux(seg_left, seg_right, ln, pres, K, flow)
    for b in range(len(flow)):
        target_area[b] -= dt * flow[b]
        if gas:
            gas_c[b] = C_w * target_area[b] / a_av


@njit(cache=True)
def segment_due(l, single, l_min, l_max, l_curve):
    """Whether a segment of length l needs the mesh changed before the next step (both
    kernels' topology test): longer than l_max, shorter than l_min unless its film cannot T1
    (``single``: modes.SINGLE_*), or a one-segment film longer than l_curve (split to curve)."""
    return (
        l > l_max
        or (l < l_min and single != SINGLE_BLOCKED)
        or (single != SINGLE_NO and l > l_curve)
    )


@njit(cache=True)
def _empty4(n):
    return np.empty(n), np.empty(n), np.empty(n), np.empty(n)


@njit(cache=True, fastmath=FAST)
def run_chunk(mesh, prm, pos, seg_mass, periods, pressure_out, chunk, rows, t1_count):
    """Advance the foam by up to ``nsteps`` forward-Euler steps of the viscous froth with
    surfactant (Eqs. 1, 3, 4, 5, 6 of Zaccagnino & Cox 2020). Mutates pos, seg_mass, periods,
    pressure_out in place.

    mesh: ``Mesh`` (connectivity and per-segment constants); prm: ``Params`` (the physics and
    the protocol; its t0, strain0 the oscillation's origin). Of Params: l_curve, a one-segment
    film longer than this is handed back to be split (inf: never); pressure_mode
    (``froth.kernel.modes``) PRESSURE_NONE, PRESSURE_GAS (the ideal gas P_b = gas_c[b] / A_b)
    or PRESSURE_EXACT (exact areas, by projection); p_out, the gas pressure outside an open
    foam (bubble index -1), the ambient C_w / A_av; shear_mode SHEAR_NONE, SHEAR_RATE (simple
    shear at ``rate``) or SHEAR_OSCILLATE (strain0 + amp sin(omega (t - t0))). Of Mesh: ring, (V, 3) end
    segments of each three-film vertex counter-clockwise for the cyclic reading of Eq. 5, or
    shape (0, 3) for the pairwise reading.
    chunk: a ``Chunk`` (the steps asked: nsteps of dt from (time, strain), a row into ``rows``
    every record_every steps counted from step_offset, t1_count T1s so far for the rows, and
    a stop when the fastest point is slower than tol > 0).
    Returns (steps_taken, status, rows_written, time, strain, vmax, worst_area_err).
    """
    dt, time, strain, nsteps, tol, record_every, step_offset = chunk
    seg_a, seg_b, seg_wrap = mesh.seg_a, mesh.seg_b, mesh.seg_wrap
    seg_gamma0, seg_left, seg_right = mesh.seg_gamma0, mesh.seg_left, mesh.seg_right
    seg_single, is_vertex, fixed = mesh.seg_single, mesh.is_vertex, mesh.fixed
    film_start, bubble_start = mesh.film_start, mesh.bubble_start
    bubble_film, bubble_sign = mesh.bubble_film, mesh.bubble_sign
    gas_c, target_area, ring = mesh.gas_c, mesh.target_area, mesh.ring
    E_hat, mu, lam, D_m, p_out = prm.E_hat, prm.mu, prm.lam, prm.D_m, prm.p_out
    l_min, l_max, l_curve = prm.l_min, prm.l_max, prm.l_curve
    vertex_pressure, pressure_mode, shear_mode = (
        prm.vertex_pressure,
        prm.pressure_mode,
        prm.shear_mode,
    )
    rate, amp, omega, t0 = prm.rate, prm.amp, prm.omega, prm.t0  # (strain0: RKC only)
    a_av, box_area = prm.a_av, prm.box_area
    P = len(pos)
    S = len(seg_a)
    nb = len(bubble_start) - 1
    torus = periods[0, 0] != 0.0 or periods[1, 1] != 0.0 or periods[0, 1] != 0.0
    # work arrays: per segment, per point, per bubble
    dx, dy, ln, gam = _empty4(S)
    fx, fy, cx, cy = _empty4(P)
    hsum, tg, px, py = _empty4(P)
    sums = (fx, fy, cx, cy, hsum, tg, px, py)  # what _scatter fills
    seg4 = (seg_a, seg_b, seg_left, seg_right)
    d3 = (dx, dy, ln)
    vx, vy, mob, gsum = _empty4(P)
    consistent = prm.vertex_drag == DRAG_CONSISTENT
    sxx, sxy, syy, _ = _empty4(P if consistent else 0)  # the consistent drag's sum d d^T / l
    mu_t = mu if E_hat > 0.0 else 0.0  # a film without surfactant does not resist sliding
    cons = mesh.cons
    walls = has_walls(cons)
    seg_wall = cons.seg_wall
    gcnt = np.empty(P)
    dm = np.empty(S)
    g = np.empty((P, 2))
    pres = np.zeros(nb)
    areas = np.zeros(nb)
    mult = np.zeros(nb)
    err = np.zeros(nb)
    # what project_areas reads and works in
    area_mesh = (
        seg_a, seg_b, seg_wrap, film_start, bubble_start, bubble_film, bubble_sign,
        seg_left, seg_right, is_vertex, fixed, target_area,
    )  # fmt: skip
    area_work = (dx, dy, ln, areas, err, mult, hsum, mob, g)
    wall_work = (dx, dy, ln, areas, err, mult, hsum, mob, g, np.zeros((P if walls else 0, 2)))
    surf = E_hat > 0.0
    mu_i = mu if surf else lam  # (walls at E_hat = 0: the tangential drag, ode.rhs)
    K = prm.diffusion
    diffusing = K > 0.0 and nb > 0
    flow = np.zeros(nb if diffusing else 0)
    nrows = 0
    vmax = 0.0
    worst = 0.0
    for step in range(nsteps + 1):
        if pressure_mode == PRESSURE_EXACT and nb > 0:
            # project the last step onto the area constraints (at step 0: restore the areas a
            # topology change (merge, recentred point, T1) moved, before anything is recorded)
            scale = 0.0 if step == 0 else 1.0 / dt
            if walls:  # the walls' arcs, the points on walls moved along them
                project_walls(cons, pos, periods, area_mesh, lam, vertex_pressure, wall_work,
                              pres, scale)  # fmt: skip
            else:
                project_areas(
                    pos, periods, area_mesh, lam, vertex_pressure, torus, area_work, pres, scale
                )
            if step > 0:
                for b in range(nb):
                    pressure_out[b] = pres[b]
                    pres[b] = 0.0
                if diffusing:
                    # the last step's gas flow, at its (Laplace) pressures, the multipliers
                    # just found: the targets move, the next step's projection follows them
                    segments(pos, seg_a, seg_b, seg_wrap, periods, dx, dy, ln)
                    diffuse(
                        seg_left, seg_right, ln, pressure_out, K, dt, prm.C_w, a_av, False,
                        gas_c, target_area, flow,
                    )  # fmt: skip
                    if step == nsteps and walls:  # (the chunk's end: onto the moved targets)
                        project_walls(cons, pos, periods, area_mesh, lam, vertex_pressure,
                                      wall_work, pres, 0.0)  # fmt: skip
                    elif step == nsteps:
                        project_areas(
                            pos, periods, area_mesh, lam, vertex_pressure, torus, area_work,
                            pres, 0.0,
                        )  # fmt: skip
        if step == nsteps:
            break
        segments(pos, seg_a, seg_b, seg_wrap, periods, dx, dy, ln)
        # topology check before moving: the caller remeshes / swaps and calls again
        for s in range(S):
            if segment_due(ln[s], seg_single[s], l_min, l_max, l_curve):
                return step, TOPOLOGY, nrows, time, strain, vmax, worst
        # tensions (Eq. 6)
        for s in range(S):
            if surf and not (walls and seg_wall[s]):  # (a wall piece: no surfactant)
                gam[s] = tension(seg_gamma0[s], E_hat, np.log(seg_mass[s] / ln[s]))
            else:
                gam[s] = seg_gamma0[s]
        # bubble areas and pressures
        areas_from_d(
            dx, dy, pos, seg_a, seg_b, film_start, bubble_start, bubble_film, bubble_sign, areas
        )
        if walls:  # curved walls: their arcs' areas
            add_arc_areas(cons, pos, seg_a, seg_b, dx, dy, seg_left, seg_right, areas)
        worst_now = 0.0
        for b in range(nb):
            if target_area[b] > 0.0:  # (a free bubble, target 0, has no area error)
                e = abs(areas[b] - target_area[b]) / target_area[b]
                if e > worst_now:
                    worst_now = e
        if worst_now > worst:
            worst = worst_now
        if pressure_mode == PRESSURE_GAS:
            for b in range(nb):
                pres[b] = gas_pressure(gas_c[b], areas[b])
        # record (state at the start of the step)
        if record_every > 0 and (step_offset + step) % record_every == 0 and nrows < rows.shape[0]:
            record_row(
                rows[nrows], dx, dy, ln, gam, time, strain, t1_count, worst_now, a_av, box_area
            )
            nrows += 1
        # scatter forces over segments
        _scatter(P, seg4, d3, gam, pressure_mode == PRESSURE_GAS, pres, p_out, sums)
        if walls and pressure_mode == PRESSURE_GAS:  # a curved wall chord's push: the wall's
            drop_arc_push(cons, seg_a, seg_b, seg_left, seg_right, dx, dy, pres, p_out, px, py)
        if walls:  # a wall piece carries no drag (froth.kernel.walls)
            drop_wall_lengths(cons, seg_a, seg_b, ln, hsum)
            add_energy_push(cons, pos, is_vertex, fx, fy)  # (a constraint's e1, if any)
        mobility(is_vertex, fixed, hsum, lam, vertex_pressure, mob)
        # velocities: Eq. 1 (normal, drag lambda), Eq. 3 (tangential, drag mu), Eq. 4 (vertices)
        vmax = 0.0
        if consistent:
            drag_sums(seg_a, seg_b, dx, dy, ln, sxx, sxy, syy)
        for p in range(P):
            if fixed[p] or hsum[p] == 0.0:
                vx[p] = 0.0
                vy[p] = 0.0
                continue
            if is_vertex[p] and consistent:
                mxx, mxy, myy = vertex_mobility(lam, mu_t, hsum[p], sxx[p], sxy[p], syy[p])
                bx = fx[p] + (px[p] if vertex_pressure else 0.0)
                by = fy[p] + (py[p] if vertex_pressure else 0.0)
                vx[p] = mxx * bx + mxy * by
                vy[p] = mxy * bx + myy * by
            elif is_vertex[p]:
                _, vx[p], vy[p] = vertex_velocity(
                    fx[p], fy[p], px[p], py[p], hsum[p], lam, vertex_pressure
                )
            else:
                _, vx[p], vy[p] = interior_velocity(
                    fx[p], fy[p], cx[p], cy[p], px[p], py[p], tg[p], 0.5 * hsum[p], lam, mu_i,
                    surf or walls, walls,
                )  # fmt: skip
            sp = vx[p] * vx[p] + vy[p] * vy[p]
            if sp > vmax:
                vmax = sp
        if walls:  # the points on walls move along them; the speed is theirs
            vmax = hold_xy(cons, pos, vx, vy, is_vertex)
        vmax = np.sqrt(vmax)
        if not np.isfinite(vmax) or vmax * dt > l_min:
            return step, BLOWUP, nrows, time, strain, vmax, worst
        if tol > 0.0 and vmax < tol:
            return step, SETTLED, nrows, time, strain, vmax, worst
        # surfactant exchange across vertices (Eq. 5)
        if surf and D_m > 0.0 and ring.shape[0] > 0:
            # cyclic (literal) reading: around each vertex, counter-clockwise films 1, 2, 3,
            # dm_i/dt = D_m (gamma_i - gamma_k) with k the next film
            for s in range(S):
                dm[s] = 0.0
            for r in range(ring.shape[0]):
                s1 = ring[r, 0]
                s2 = ring[r, 1]
                s3 = ring[r, 2]
                if walls and (seg_wall[s1] or seg_wall[s2] or seg_wall[s3]):
                    continue  # (a film ending on a wall exchanges with no wall piece)
                dm[s1] += dt * D_m * cyclic_exchange(gam[s1], gam[s2])
                dm[s2] += dt * D_m * cyclic_exchange(gam[s2], gam[s3])
                dm[s3] += dt * D_m * cyclic_exchange(gam[s3], gam[s1])
            for s in range(S):
                if not (seg_mass[s] + dm[s] > 0.0):
                    return step, BLOWUP, nrows, time, strain, vmax, worst
        elif surf and D_m > 0.0:
            # pairwise reading: dm_i/dt = D_m sum_{j != i} (gamma_i - gamma_j) at each vertex
            for p in range(P):
                gsum[p] = 0.0
                gcnt[p] = 0.0
            for s in range(S):
                if walls and seg_wall[s]:
                    continue  # a wall piece exchanges nothing
                if is_vertex[seg_a[s]]:
                    gsum[seg_a[s]] += gam[s]
                    gcnt[seg_a[s]] += 1.0
                if is_vertex[seg_b[s]]:
                    gsum[seg_b[s]] += gam[s]
                    gcnt[seg_b[s]] += 1.0
            for s in range(S):
                if walls and seg_wall[s]:
                    dm[s] = 0.0
                    continue
                d = 0.0
                if is_vertex[seg_a[s]]:
                    d += pairwise_exchange(gcnt[seg_a[s]], gam[s], gsum[seg_a[s]])
                if is_vertex[seg_b[s]]:
                    d += pairwise_exchange(gcnt[seg_b[s]], gam[s], gsum[seg_b[s]])
                dm[s] = dt * D_m * d
                if not (seg_mass[s] + dm[s] > 0.0):
                    return step, BLOWUP, nrows, time, strain, vmax, worst
        # affine shear increment, then the relaxation step
        if shear_mode == SHEAR_RATE:
            de = rate * dt
        elif shear_mode == SHEAR_OSCILLATE:
            de = amp * (np.sin(omega * (time + dt - t0)) - np.sin(omega * (time - t0)))
        else:
            de = 0.0
        if de != 0.0:
            for p in range(P):
                pos[p, 0] += de * pos[p, 1]
            periods[0, 0] += de * periods[0, 1]
            periods[1, 0] += de * periods[1, 1]
            strain += de
        if walls:  # a turning wall's points turned exactly (walls.turn_xy)
            turn_xy(cons, pos, vx, vy, dt, time)
        for p in range(P):
            pos[p, 0] += dt * vx[p]
            pos[p, 1] += dt * vy[p]
        if walls:  # onto the curves where they are at the step's end
            set_time(cons, time + dt)
            snap(cons, pos)
        if surf and D_m > 0.0:
            for s in range(S):
                seg_mass[s] += dm[s]
        if diffusing and pressure_mode == PRESSURE_GAS:
            # the gas through the films over the step, at its start's pressures and lengths
            diffuse(
                seg_left, seg_right, ln, pres, K, dt, prm.C_w, a_av, True, gas_c, target_area, flow
            )
        time += dt
    if pressure_mode == PRESSURE_GAS:
        for b in range(nb):
            pressure_out[b] = pres[b]
    return nsteps, DONE, nrows, time, strain, vmax, worst


@njit(cache=True, fastmath=FAST)
def record_row(row, dx, dy, ln, gam, time, strain, t1_count, area_err, a_av, box_area):
    sxx = 0.0
    syy = 0.0
    sxy = 0.0
    geo = 0.0
    glen = 0.0
    tl = 0.0
    for s in range(len(ln)):
        a, b, c = film_stress(gam[s], dx[s], dy[s], ln[s])
        sxx += a
        syy += b
        sxy += c
        geo += dx[s] * dy[s] / ln[s]
        glen += gam[s] * ln[s]
        tl += ln[s]
    scale = np.sqrt(a_av) / box_area
    gav = glen / tl
    row[ROW_T] = time
    row[ROW_STRAIN] = strain
    row[ROW_SXY] = sxy * scale
    row[ROW_SXYU] = gav * geo * scale
    row[ROW_SXX] = sxx * scale
    row[ROW_SYY] = syy * scale
    row[ROW_GAV] = gav
    row[ROW_T1] = t1_count
    row[ROW_E] = glen
    row[ROW_AERR] = area_err


@njit(cache=True)
def gas_rate_max(segs, sides, periods, stiffness, lam, vertex_pressure, iters, drag, mu_t):
    """Largest decay rate of area perturbations under the gas law: the top eigenvalue of
    D^(1/2) K D^(1/2), K = J^T M J the area-rate response to pressures and D = dP/dA
    (= C_b / A_b^2), by power iteration. Forward Euler is stable for dt < 2 / rate. With the
    consistent vertex drag (``drag`` DRAG_CONSISTENT, tangential drag mu_t) a vertex's M is
    its ``vertex_mobility``. segs: (pos, seg_a, seg_b, seg_wrap); sides: each segment's
    bubbles (seg_left, seg_right) and the points' kinds (is_vertex, fixed)."""
    pos, seg_a, seg_b, seg_wrap = segs
    seg_left, seg_right, is_vertex, fixed = sides
    P = len(pos)
    S = len(seg_a)
    nb = len(stiffness)
    dx = np.empty(S)
    dy = np.empty(S)
    ln = np.empty(S)
    segments(pos, seg_a, seg_b, seg_wrap, periods, dx, dy, ln)
    hsum = np.zeros(P)
    for s in range(S):
        hsum[seg_a[s]] += ln[s]
        hsum[seg_b[s]] += ln[s]
    mob = np.empty(P)
    mobility(is_vertex, fixed, hsum, lam, vertex_pressure, mob)
    tensor = drag == DRAG_CONSISTENT and vertex_pressure
    mobt = np.zeros((P if tensor else 0, 2))  # a vertex's (m_xy, m_yy); m_xx in mob
    if tensor:
        sxx, sxy, syy, _ = _empty4(P)
        drag_sums(seg_a, seg_b, dx, dy, ln, sxx, sxy, syy)
        for p in range(P):
            if is_vertex[p] and not fixed[p] and hsum[p] > 0.0:
                mob[p], mobt[p, 0], mobt[p, 1] = vertex_mobility(
                    lam, mu_t, hsum[p], sxx[p], sxy[p], syy[p]
                )
    ones = np.ones(P)
    g = np.empty((P, 2))
    x = np.empty(nb)
    y = np.empty(nb)
    root = np.sqrt(stiffness)
    z = np.empty(nb)
    for b in range(nb):
        x[b] = 1.0 + 0.37 * np.sin(1.0 + 7.3 * b)  # deterministic, not orthogonal to the top mode
    rate = 0.0
    for _it in range(iters):
        norm = 0.0
        for b in range(nb):
            norm += x[b] * x[b]
        norm = np.sqrt(norm)
        if norm == 0.0:
            return 0.0
        for b in range(nb):
            x[b] /= norm
            z[b] = root[b] * x[b]
        if tensor:
            # K z = J M J^T z with M a tensor at the vertices: J^T z, times M, then J
            j_times(z, seg_a, seg_b, seg_left, seg_right, dx, dy, g)
            times_mobility(is_vertex, mob, mobt, 1.0, g)
            area_rates_of(g, seg_a, seg_b, seg_left, seg_right, dx, dy, ones, y)
        else:
            apply_k(z, seg_a, seg_b, seg_left, seg_right, dx, dy, mob, g, y)
        rate = 0.0
        for b in range(nb):
            y[b] *= root[b]
            rate += y[b] * x[b]  # Rayleigh quotient of the unit vector x
        for b in range(nb):
            x[b] = y[b]
    return rate
