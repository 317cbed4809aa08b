"""The pressures RKC holds over a step's stages: ``pressure exact``'s area multipliers
(``exact_pressures``: K p = -dA/dt of the tension-driven motion, solved by CG, and ``project``
onto the areas after the step) and ``pressure gas``'s linearly implicit gas pressures
(``gas_start``, ``k_assemble``, ``gas_pressures``; ``gas_error`` is what holding them costs
the step's accuracy). Checked against dense numpy solves in tests/test_kernel_reference.py.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from froth.kernel.areas import cg, cg_held, j_times, no_k, project_areas
from froth.kernel.events import mesh_areas
from froth.kernel.gas_flow import add_laplacian, laplacian_times
from froth.kernel.mobility import DRAG_CONSISTENT, times_mobility
from froth.kernel.modes import FAST_RKC
from froth.kernel.ode import mobility_kind, rhs, strain_rate_at
from froth.kernel.wall_areas import k_solve, project_walls
from froth.kernel.walls import arc_rates, curved_chord, drop_arc_gradient, has_walls
from froth.laws import gas_pressure

# the gas pressures' CG: to this fraction of its right-hand side, at most this many products.
# Read by protocols at each kernel call (run_rkc's gas_tol; the reference tests solve to 1e-11).
# What the residual leaves in the held pressures is in the gas-law error of the step
# (``gas_error``). Measured against 1e-9 (2 seeds, default accuracy): G' and G'' of the
# section-4 foam within 5e-5, G and sigma_M of section 3.1 within 4e-5 (sigma_Y within 1.2%,
# a T1 sequence that differs: its seed spread is 1.2%); ~30% fewer products, 3-7% of the run
GAS_CG_TOL = 1e-6
# ... or, under error control, until the rest could move the points by at most a fraction of
# the step's position tolerance (``gas_pressures``), GAS_CG_FLOOR x the local tolerance (0.01
# at accuracy 1e-2, 1e-3 at the default: the solve's share of the error vanishes as the
# accuracy asked tightens, as an inexact Newton's forcing term does); a bubble's perimeter
# taken as PERIMETER sqrt(area) (a regular hexagon's: 2 sqrt(2 sqrt(3)))
GAS_CG_FLOOR = 10.0
PERIMETER = 3.7224
GAS_CG_MAXIT = 500
# K is reassembled every this many steps (and at the start of a kernel call) and kept across
# splits and merges: it moves with the geometry slowly, and what a stale K mispredicts of the
# areas is in the gas-law error of the step (``gas_error``) and pulled back by the next step
GAS_K_REUSE = 8


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def project(mesh, prm, pos, box, torus, w):
    """Move the points onto the area constraints (froth.kernel.areas.project_areas)."""
    area_mesh = (
        mesh.seg_a, mesh.seg_b, mesh.seg_wrap, mesh.film_start, mesh.bubble_start,
        mesh.bubble_film, mesh.bubble_sign, mesh.seg_left, mesh.seg_right, mesh.is_vertex,
        mesh.fixed, mesh.target_area,
    )  # fmt: skip
    area_work = (
        w.seg.dx,
        w.seg.dy,
        w.seg.ln,
        w.bub.areas,
        w.bub.err,
        w.bub.mult,
        w.pt.hsum,
        w.pt.mob,
        w.pt.g,
    )
    # the multipliers are not wanted here: scale 0 adds nothing to w.seg.mlow
    if has_walls(mesh.cons):  # the walls' arcs, the points on walls moved along them
        project_walls(mesh.cons, pos, box, area_mesh, prm.lam, prm.vertex_pressure,
                      area_work + (w.pt.mobt,), w.seg.mlow, 0.0)  # fmt: skip
        return
    project_areas(
        pos, box, area_mesh, prm.lam, prm.vertex_pressure, torus, area_work, w.seg.mlow, 0.0
    )


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def exact_pressures(mesh, prm, t, pos, mass, box, w, vel, dmass, torus):
    """The area multipliers (pressures) of ``pressure exact`` for the state: K p = -dA/dt of
    the tension-driven motion, K = J^T M J (the area response to pressures), so that the
    areas are stationary to first order over the step; warm-started from w.bub.pres. The
    projection after the step removes what is left. Returns the evaluations it used."""
    nb = len(mesh.bubble_start) - 1
    keep = w.bub.err
    for b in range(nb):
        keep[b] = w.bub.pres[b]
        w.bub.pres[b] = 0.0
    rhs(mesh, prm, t, pos, mass, box, w, vel, dmass)  # tension only (pressures zero)
    rate = w.bub.areas
    dx, dy = w.seg.dx, w.seg.dy
    _area_rates(mesh, strain_rate_at(prm, t), pos, vel, dx, dy, rate)
    for b in range(nb):
        rate[b] = -rate[b]
        w.bub.pres[b] = keep[b]
    if has_walls(mesh.cons):  # K with the walls' arcs and projected mobilities (wall_areas)
        kw = (mesh.seg_a, mesh.seg_b, mesh.seg_left, mesh.seg_right, mesh.is_vertex, dx, dy,
              w.pt.mob, w.pt.mobt, w.pt.g)  # fmt: skip
        k_solve(mesh.cons, rate, w.bub.pres, kw, mesh.target_area, 1e-12, 500)
        return 1
    kf = (mesh.seg_a, mesh.seg_b, mesh.seg_left, mesh.seg_right, dx, dy, w.pt.mob, w.pt.g)
    held = True  # (free bubbles, target 0: no constraint, multiplier 0)
    for b in range(nb):
        if mesh.target_area[b] <= 0.0:
            held = False
    if held:
        cg(rate, w.bub.pres, kf, no_k(), torus, 1e-12, 500, 0.0)
    else:
        cg_held(rate, w.bub.pres, kf, mesh.target_area, 1e-12, 500)
    return 1


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _area_rates(mesh, erate, pos, vel, dx, dy, out):
    """out = dA/dt of every bubble under the velocities ``vel`` (segment vectors dx, dy), the
    affine part (rate ``erate``) left out: it keeps every area (det = 1)."""
    for b in range(len(out)):
        out[b] = 0.0
    for s in range(len(mesh.seg_a)):
        a = mesh.seg_a[s]
        b = mesh.seg_b[s]
        vx = vel[a, 0] - erate * pos[a, 1] + vel[b, 0] - erate * pos[b, 1]
        vy = vel[a, 1] + vel[b, 1]
        val = 0.5 * (dy[s] * vx - dx[s] * vy)  # the left bubble's dA/dt from this segment
        if mesh.seg_left[s] >= 0:
            out[mesh.seg_left[s]] += val
        if mesh.seg_right[s] >= 0:
            out[mesh.seg_right[s]] -= val
    if has_walls(mesh.cons):  # the arcs' areas: a curved wall chord's end sliding on it
        arc_rates(mesh.cons, pos, mesh.seg_a, mesh.seg_b, mesh.seg_left, mesh.seg_right, dx,
                  dy, vel, out)  # fmt: skip


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def gas_start(mesh, prm, t, pos, w, f0x, assemble, extras=True, h_last=0.0):
    """What every attempt of a step's ``gas_pressures`` starts from, kept while the stages
    overwrite the work arrays: F0 and the pressures it was evaluated at (w.pt.fb, w.bub.pold), the
    segments and mobilities of the step's start (w.seg.dx0, w.seg.dy0, w.pt.mob0) and the bubbles' area
    rates at F0 (w.bub.ra, the affine part left out: it keeps every area); and K, if ``assemble``;
    and the area rates' drift over the last step, of size ``h_last`` (``drift_rates``; 0: none)."""
    for p in range(len(pos)):
        w.pt.fb[p, 0] = f0x[p, 0]
        w.pt.fb[p, 1] = f0x[p, 1]
        w.pt.mob0[p] = w.pt.mob[p]
        w.pt.mobt0[p, 0] = w.pt.mobt[p, 0]
        w.pt.mobt0[p, 1] = w.pt.mobt[p, 1]
    for b in range(len(mesh.bubble_start) - 1):
        w.bub.pold[b] = w.bub.pres[b]
    for s in range(len(mesh.seg_a)):
        w.seg.dx0[s] = w.seg.dx[s]
        w.seg.dy0[s] = w.seg.dy[s]
    _area_rates(mesh, strain_rate_at(prm, t), pos, f0x, w.seg.dx, w.seg.dy, w.bub.ra)
    if assemble:
        k_assemble(mesh, w.seg.dx0, w.seg.dy0, w.pt.mob0, w.pt.mobt0, mobility_kind(mesh, prm), w)
        if extras is not None and prm.diffusion > 0.0:  # the gas flow, implicit (gas_flow)
            add_laplacian(mesh.seg_left, mesh.seg_right, w.seg.dx0, w.seg.dy0, prm.diffusion, w)
    drift_rates(w, len(mesh.bubble_start) - 1, h_last)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def drift_rates(w, nb, h_last):
    """w.gas.drift: how fast the bubbles' area rates at fixed pressures move with the
    geometry, from the last step (of size h_last; 0: not known, the drift taken as 0): the area
    rates at its end at the pressures it held (this step's F0's, w.bub.ra: run_rkc passes
    h_last only where F0 is at them) less those its solve predicted at its start at the same
    pressures (w.gas.pred), over h_last. ``gas_pressures`` takes the rates at the step's
    middle from it."""
    for b in range(nb):
        w.gas.drift[b] = 0.0 if h_last <= 0.0 else (w.bub.ra[b] - w.gas.pred[b]) / h_last


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _k_add(w, bi, bj, v):
    """K_bi,bj += v in K's rows (an entry is made the first time a pair is met); returns the
    entry's place in row bi."""
    n = w.gas.k_cnt[bi]
    k = 0
    while k < n and w.gas.k_id[bi, k] != bj:
        k += 1
    if k == n:
        w.gas.k_id[bi, n] = bj
        w.gas.k_val[bi, n] = 0.0
        w.gas.k_cnt[bi] = n + 1
    w.gas.k_val[bi, k] += v
    return k


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def k_assemble(mesh, dx, dy, mob, mobt, drag, w):
    """K = J^T M J (the bubbles' area response to their pressures, which ``apply_k`` applies
    matrix-free) as rows: K_bc = sum_p mob_p dA_b/dx_p . dA_c/dx_p, dA_b/dx_p half the
    perpendicular of the segments at p on b's boundary (+ on a segment's left, - on its right,
    as in apply_k). An interior point borders only its film's two bubbles, with gradients g
    and -g, so a film adds k_f = sum mob |g|^2 over its interior points to K_LL and K_RR and
    -k_f to K_LR and K_RL; a vertex borders three bubbles (or as many as its segments), its
    gradients gathered in slots (rows and slots are wide enough by construction, arrays).
    Assembled every GAS_K_REUSE steps, a product then costs ~7 nb instead of two passes over
    the segments.

    Where an entry sits in its row is remembered (a film's four, a bubble's diagonal) as it is
    made, so that a vertex finds the entries of its pairs through the film between them
    instead of searching the rows: the same entries, made in the same order, and the same
    sums (only where no film at the vertex joins a pair, or its entry is not made yet, is the
    row searched)."""
    P = len(mob)
    nb = len(w.gas.k_cnt)
    F = len(mesh.film_start) - 1
    slot_b, slot_g = w.pt.slot_b, w.pt.slot_g
    D = slot_b.shape[1]
    for b in range(nb):
        w.gas.k_cnt[b] = 0
    at_diag = np.full(nb, -1, np.int64)
    at_lr = np.full(F, -1, np.int64)  # the (left, right) entry in the left bubble's row
    at_rl = np.full(F, -1, np.int64)
    seg_film = np.empty(len(mesh.seg_a), np.int64)
    for f in range(F):
        lo = mesh.film_start[f]
        hi = mesh.film_start[f + 1]
        for s in range(lo, hi):
            seg_film[s] = f
        kf = 0.0
        for s in range(lo, hi):
            q = mesh.seg_b[s]
            if mesh.is_vertex[q] or mob[q] == 0.0:
                continue
            t = s + 1 if s + 1 < hi else lo  # the segment after q (a closed film wraps)
            gx = 0.5 * (dy[s] + dy[t])
            gy = -0.5 * (dx[s] + dx[t])
            kf += mob[q] * (gx * gx + gy * gy)
        left = mesh.seg_left[lo]
        right = mesh.seg_right[lo]
        if kf == 0.0:
            continue
        if left >= 0:
            at_diag[left] = _k_add(w, left, left, kf)
        if right >= 0:
            at_diag[right] = _k_add(w, right, right, kf)
        if left >= 0 and right >= 0:
            at_lr[f] = _k_add(w, left, right, -kf)
            at_rl[f] = _k_add(w, right, left, -kf)
    for p in range(P):
        if mesh.is_vertex[p]:
            for k in range(D):
                slot_b[p, k] = -1
                slot_g[p, k, 0] = 0.0
                slot_g[p, k, 1] = 0.0
    walls = has_walls(mesh.cons)
    for s in range(len(mesh.seg_a)):
        if walls and curved_chord(mesh.cons, s):
            continue  # (its ends slide along the curve or are held: walls.drop_arc_push)
        vx = 0.5 * dy[s]
        vy = -0.5 * dx[s]
        for end in range(2):
            q = mesh.seg_a[s] if end == 0 else mesh.seg_b[s]
            if not mesh.is_vertex[q]:
                continue
            for side in range(2):
                bub = mesh.seg_left[s] if side == 0 else mesh.seg_right[s]
                if bub < 0:
                    continue
                sg = 1.0 if side == 0 else -1.0
                for k in range(D):
                    if slot_b[q, k] == bub or slot_b[q, k] == -1:
                        slot_b[q, k] = bub
                        slot_g[q, k, 0] += sg * vx
                        slot_g[q, k, 1] += sg * vy
                        break
    vtab = w.pt.vtab
    for p in range(P):
        m = mob[p]
        if not mesh.is_vertex[p]:
            continue
        if m == 0.0 and (drag != DRAG_CONSISTENT or (mobt[p, 0] == 0.0 and mobt[p, 1] == 0.0)):
            continue  # (a wall's projection may leave m_xx 0 and m_yy not: a vertical wall)
        for i in range(D):
            bi = slot_b[p, i]
            if bi < 0:
                continue
            for j in range(D):
                bj = slot_b[p, j]
                if bj < 0:
                    continue
                if drag == DRAG_CONSISTENT:  # g_i^T M^-1 g_j, M^-1 = (mob, mobt)
                    v = (
                        m * slot_g[p, i, 0] * slot_g[p, j, 0]
                        + mobt[p, 0]
                        * (slot_g[p, i, 0] * slot_g[p, j, 1] + slot_g[p, i, 1] * slot_g[p, j, 0])
                        + mobt[p, 1] * slot_g[p, i, 1] * slot_g[p, j, 1]
                    )
                else:
                    v = m * (slot_g[p, i, 0] * slot_g[p, j, 0] + slot_g[p, i, 1] * slot_g[p, j, 1])
                # the entry's place: the diagonal's, or that of the film here between bi, bj
                k = -1
                f = -1
                lr = True
                if bi == bj:
                    k = at_diag[bi]
                else:
                    for e in range(vtab.shape[1]):
                        code = vtab[p, e]
                        if code < 0:
                            break
                        s = code >> 1
                        if mesh.seg_left[s] == bi and mesh.seg_right[s] == bj:
                            f = seg_film[s]
                            k = at_lr[f]
                            break
                        if mesh.seg_left[s] == bj and mesh.seg_right[s] == bi:
                            f = seg_film[s]
                            k = at_rl[f]
                            lr = False
                            break
                if k >= 0:
                    w.gas.k_val[bi, k] += v
                else:
                    k = _k_add(w, bi, bj, v)
                    if bi == bj:
                        at_diag[bi] = k
                    elif f >= 0:
                        if lr:
                            at_lr[f] = k
                        else:
                            at_rl[f] = k
    for b in range(nb):
        w.gas.kdiag[b] = 0.0
        for k in range(w.gas.k_cnt[b]):
            if w.gas.k_id[b, k] == b:
                w.gas.kdiag[b] = w.gas.k_val[b, k]


@njit(cache=True)
def keep_gas(old, new):
    """Carry K and the last pressure change over to a remeshed mesh's work arrays (their
    GasMatrix parts, ``Work.gas``)."""
    for b in range(len(old.k_cnt)):
        new.k_cnt[b] = old.k_cnt[b]
        new.kdiag[b] = old.kdiag[b]
        new.dp_last[b] = old.dp_last[b]
        for k in range(old.k_cnt[b]):
            new.k_id[b, k] = old.k_id[b, k]
            new.k_val[b, k] = old.k_val[b, k]


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def gas_pressures(mesh, h, w, f0x, torus, guess, tol, pos_tol, drag, kd, extras=True):
    """The gas pressures of a step of size h, linearly implicit, held over its stages.

    The gas law p_b = c_b / A_b makes the area modes stiff (their rate grows with C_w): taken
    explicitly they would set RKC's stage count. Here the step's pressures p* are those of the
    areas at its end, linearised: p* = p0 - (p0 / A) h dA/dt(p*), with dA/dt linear in the
    pressures, dA/dt(p) = dA/dt(p_old) + K (p - p_old), K = J^T M J (the area response that
    ``pressure exact`` solves with). So (K + E) dp = E (p0 - p_old) - dA/dt(p_old), E =
    diag(A / (h p0)), p* = p_old + dp: backward Euler for the area modes (stable at any h, and
    areas off their gas-law value are pulled back), the pressure part of the velocity moved by
    M J dp. As h -> 0 this is the explicit gas law, as C_w -> oo the exact area constraint.

    dA/dt(p_old) is the start's, but the geometry moves over the step: where the last step's
    drift of the area rates is known (w.gas.drift, ``drift_rates``) the solve takes the rates
    at the step's middle, dA/dt(p_old) + (h / 2) drift, so that the areas the stages reach sit
    on the gas law to second order in h, not first (docs/physics.md, "The gas pressures'
    drift"); the rates it predicts at the start at p*, dA/dt(p_old) + K dp, are kept for the
    next step's drift (w.gas.pred).

    The CG stops at ``tol`` relative to the right-hand side, or once what is left of it can
    move the points by no more than ``pos_tol`` (a fraction of the step's position tolerance,
    GAS_CG_FLOOR; 0: no such bound): a residual r leaves an error e with (K + E) e = r, so
    the area rates are off by K e = r - E e, of the size of r; bubble b's, spread over its
    perimeter (~PERIMETER sqrt(A_b)), is a normal speed r_b / perimeter, which over the step
    moves the points by h r_b / perimeter.

    With gas diffusion (``kd`` = K > 0) the gas the step moves is implicit in the same solve
    (``froth.kernel.gas_flow``: kd L in K, and -kd L p_old on the right).

    In: what ``gas_start`` kept, w.bub.areas (the areas at the step's start). Out: w.bub.pres = p*,
    f0x = F0 at p*."""
    nb = len(mesh.bubble_start) - 1
    rhs_b = w.bub.err
    dp = w.bub.mult
    floor2 = 0.0
    c = pos_tol * PERIMETER / h
    for b in range(nb):
        floor2 += c * c * w.bub.areas[b]
    for b in range(nb):
        p0 = gas_pressure(mesh.gas_c[b], w.bub.areas[b])
        w.bub.shift[b] = w.bub.areas[b] / (h * p0)
        w.bub.inv_diag[b] = 1.0 / (w.gas.kdiag[b] + w.bub.shift[b])
        rhs_b[b] = w.bub.shift[b] * (p0 - w.bub.pold[b]) - w.bub.ra[b] - 0.5 * h * w.gas.drift[b]
        dp[b] = guess * w.gas.dp_last[b]
    if extras is not None and kd > 0.0:
        flow = w.bub.dpe  # (free until gas_error)
        laplacian_times(mesh.seg_left, mesh.seg_right, w.seg.dx0, w.seg.dy0, kd, w.bub.pold, flow)
        for b in range(nb):
            rhs_b[b] -= flow[b]
    kf = (
        mesh.seg_a,
        mesh.seg_b,
        mesh.seg_left,
        mesh.seg_right,
        w.seg.dx0,
        w.seg.dy0,
        w.pt.mob0,
        w.pt.g,
    )
    ka = (w.gas.k_id, w.gas.k_val, w.gas.k_cnt, w.bub.shift, w.bub.inv_diag)
    cg(rhs_b, dp, kf, ka, torus, tol, GAS_CG_MAXIT, floor2)
    for b in range(nb):
        w.bub.pres[b] = w.bub.pold[b] + dp[b]
    if has_walls(mesh.cons) and kd == 0.0:  # (where run_rkc takes the drift: walls, no flow)
        # the area rates the solve predicts at the step's start at p*, dA/dt(p_old) + K dp
        # from K's rows (the CG's residual in them: drift_rates reads them)
        for b in range(nb):
            kdp = 0.0
            for k in range(w.gas.k_cnt[b]):
                kdp += w.gas.k_val[b, k] * dp[w.gas.k_id[b, k]]
            w.gas.pred[b] = w.bub.ra[b] + kdp
    # F0 at p*: the pressure force is linear in the pressures, M J dp added
    _push(mesh, dp, w.seg.dx0, w.seg.dy0, 1.0, w.pt.mob0, w.pt.mobt0, drag, w.pt.g)
    for p in range(len(f0x)):
        f0x[p, 0] = w.pt.fb[p, 0] + w.pt.g[p, 0]
        f0x[p, 1] = w.pt.fb[p, 1] + w.pt.g[p, 1]


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _push(mesh, dp, dx, dy, scale, mob, mobt, drag, out):
    """out = scale M J dp per point: how the pressure changes dp move the points (J dp by
    ``areas.j_times``, times the point's mobility: with the consistent drag a vertex's is the
    tensor (mob, mobt))."""
    j_times(dp, mesh.seg_a, mesh.seg_b, mesh.seg_left, mesh.seg_right, dx, dy, out)
    if has_walls(mesh.cons):  # the arcs' areas (walls.drop_arc_push)
        drop_arc_gradient(mesh.cons, mesh.seg_a, mesh.seg_b, mesh.seg_left, mesh.seg_right, dx,
                          dy, dp, out)  # fmt: skip
    if drag == DRAG_CONSISTENT:
        times_mobility(mesh.is_vertex, mob, mobt, scale, out)
        return
    for p in range(len(out)):
        out[p, 0] *= scale * mob[p]
        out[p, 1] *= scale * mob[p]


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def gas_error(mesh, h, y, w, drag, kd, p_ref, extras=True):
    """The error of holding the gas pressures at p* over a step, into w.pt.eg (per point): the
    pressures of the gas law move from p0 = c / A(t) to p1 = c / A(t + h) over it, and p*
    (about p1 when the area modes are fast) stands for their mean, (p0 + p1) / 2, so the
    points move by h M J (p* - (p0 + p1) / 2) more than they should: first order in h, what
    the embedded estimate of the stages, which see p* as constant, cannot see. y: the step's
    end, whose segments are in w.seg.dx, w.seg.dy (the evaluation there); its areas are left in
    w.bub.a_end, the next step's start's. With gas diffusion (``kd`` > 0) p1 has the gas the step
    moves at p* (dc/dt = -p_ref kd L p*, the end's segments), as ``step.diffuse`` moves it."""
    nb = len(mesh.bubble_start) - 1
    mesh_areas(mesh, w, y, w.bub.a_end, extras)
    d = w.bub.dpe
    if extras is not None and kd > 0.0:
        laplacian_times(mesh.seg_left, mesh.seg_right, w.seg.dx, w.seg.dy, kd, w.bub.pres, d)
        for b in range(nb):
            p0 = gas_pressure(mesh.gas_c[b], w.bub.areas[b])
            p1 = (mesh.gas_c[b] - h * p_ref * d[b]) / w.bub.a_end[b]
            d[b] = w.bub.pres[b] - 0.5 * (p0 + p1)
    else:
        for b in range(nb):
            p0 = gas_pressure(mesh.gas_c[b], w.bub.areas[b])
            p1 = gas_pressure(mesh.gas_c[b], w.bub.a_end[b])
            d[b] = w.bub.pres[b] - 0.5 * (p0 + p1)
    _push(mesh, d, w.seg.dx0, w.seg.dy0, h, w.pt.mob0, w.pt.mobt0, drag, w.pt.eg)
