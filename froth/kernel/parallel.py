"""The RKC kernel's hot loops on all cores, for large plain foams (docs/performance.md, "Two
cores"): ``par_rhs`` (the right-hand side, ``froth.kernel.ode.rhs``) and ``par_step`` (one
RKC step, ``froth.kernel.chebyshev.rkc_step``), with numba's ``parallel=True`` and
``prange``.

Every output element (a segment's vector, length, tension and mass rate, a point's velocity
and mobility) is written by exactly one loop iteration, from the same values in the same
order as the serial kernel computes it, so the bits depend neither on the thread count nor
on how numba splits the loops, and they are the serial kernel's bits (tests/test_threads.py
checks both). The loops are fused into few parallel regions (two an evaluation, one a
stage's update): each region ends in a barrier where every thread waits for the slowest,
and on a loaded machine a thread the scheduler has put aside holds the others for its time
slice. No prange reductions: the fastest point's speed is a maximum over fixed chunks
(CHUNKS of them) combined in chunk order (a maximum is exact in any order). The pairwise
surfactant exchange, which the serial kernel scatters from each vertex into its end segments
in point order, is written by the vertex loop for every segment only one vertex ends (0.0 +
c, as the scatter forms it), and for a one-segment film between two vertices by the later
vertex, which sums the earlier one's terms again (``_vertex_exchange``). (The held gas
pressures' error, ``pressures.gas_error``, was gathered too, but its push J d rounds
differently from ``areas.j_times``'s scatter, about an ulp, though summed in the same order:
it stays serial, and the parallel path keeps the serial bits.)

Each chunk runs the serial kernel's own loops where they can take slices (``areas.segments``,
``ode.tensions``, the stage updates): a loop from 0 over a slice vectorises, one over
range(lo, hi) of the whole arrays did not (numba cannot prove such an index non-negative and
keeps its wraparound test), 1.6-4.3x slower on one thread (docs/performance.md, "Two
cores"); the gather loops (interior points, vertices) are functions of their own.

Only plain scenes take this path (``froth.kernel.run_rkc.par_of``: no walls, no pressure
exact, no cyclic exchange, no gas diffusion: ``rkc.run_rkc``'s extras None), only from
PAR_POINTS points and only with 2 threads or more: with one the serial kernel is faster
(an evaluation here on one thread takes about 1.5x the serial one's time), and since the
two give the same bits the choice cannot move a result. The small scenes (the golden ones,
the quick-start) run the serial kernel, which does not compile this module at all
(``run_rkc``'s ``par`` argument is None for them, and numba prunes the calls).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from froth.kernel.areas import areas_from_d, segments
from froth.kernel.chebyshev import damped
from froth.kernel.mobility import (
    DRAG_CONSISTENT,
    interior_velocity,
    vertex_mobility,
    vertex_velocity,
)
from froth.kernel.modes import FAST_RKC, PRESSURE_GAS, PRESSURE_NONE
from froth.kernel.ode import box_at, jumps, strain_rate_at, tensions
from froth.laws import gas_pressure, pairwise_exchange

# the parallel kernels run from this many points (a relaxed 10,000-bubble foam has ~70,000,
# the quick-start's 64 bubbles ~700): below it the serial kernel
PAR_POINTS = 20_000
# the fixed chunks a maximum is taken over (whatever the thread count; a power of 2, _spread)
CHUNKS = 64


@njit(cache=True)
def _spread(i):
    """i's bits reversed (CHUNKS a power of 2): the chunks in an order whose every
    contiguous half, quarter, ... takes chunks from all over the range."""
    j = 0
    b = 1
    k = CHUNKS >> 1
    while b < CHUNKS:
        if i & b:
            j |= k
        b <<= 1
        k >>= 1
    return j


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _chunk(n, c):
    """The range [lo, hi) of chunk c of CHUNKS over n items."""
    return (n * c) // CHUNKS, (n * (c + 1)) // CHUNKS


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy", parallel=True)
def _segments(mesh, prm, pos, mass, periods, w, with_jumps):
    """Per segment: its vector and length (``areas.segments``, the serial kernel's own
    function), its tension (Eq. 6), its tension vector and, with ``with_jumps``, its pressure jump
    / 2 (cs), as ``rhs`` forms them, each chunk on slices. One parallel region."""
    # (the named tuples' fields read before the loop: numba's parfor lowering cannot take a
    # named tuple into the loop's body)
    dx, dy, ln, gam, tx, ty, cs = (
        w.seg.dx, w.seg.dy, w.seg.ln, w.seg.gam, w.seg.tx, w.seg.ty, w.seg.cs,
    )  # fmt: skip
    seg_a, seg_b, wrap = mesh.seg_a, mesh.seg_b, mesh.seg_wrap
    gamma0 = mesh.seg_gamma0
    pres = w.bub.pres
    left, right = mesh.seg_left, mesh.seg_right
    p_out = prm.p_out
    held = prm.pressure_mode != PRESSURE_NONE and len(mesh.bubble_start) > 1
    S = len(seg_a)
    E_hat = prm.E_hat
    surf = E_hat > 0.0
    for c in prange(CHUNKS):
        lo, hi = _chunk(S, c)
        segments(
            pos, seg_a[lo:hi], seg_b[lo:hi], wrap[lo:hi], periods, dx[lo:hi], dy[lo:hi], ln[lo:hi]
        )
        tensions(
            mass[lo:hi], ln[lo:hi], gamma0[lo:hi], E_hat, surf, dx[lo:hi], dy[lo:hi],
            gam[lo:hi], tx[lo:hi], ty[lo:hi], cs[lo:hi],
        )  # fmt: skip
        if with_jumps:
            jumps(pres, left[lo:hi], right[lo:hi], p_out, held, cs[lo:hi])


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy", parallel=True)
def _jumps(mesh, prm, w):
    """Each segment's pressure jump / 2 (``rhs``'s cs), after the gas law's pressures."""
    pres, cs = w.bub.pres, w.seg.cs
    left, right = mesh.seg_left, mesh.seg_right
    p_out = prm.p_out
    S = len(cs)
    for c in prange(CHUNKS):
        lo, hi = _chunk(S, c)
        jumps(pres, left[lo:hi], right[lo:hi], p_out, True, cs[lo:hi])


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _sums(p, vtab, gam):
    """Vertex p's film count and tension sum over its vtab row, in the order the vertex loop
    of ``rhs`` sums them (no walls)."""
    gs = 0.0
    n = 0
    for k in range(vtab.shape[1]):
        e = vtab[p, k]
        if e < 0:
            break
        gs += gam[e >> 1]
        n += 1
    return float(n), gs


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy", inline="always")
def _vertex_exchange(p, n, gs, vtab, ends, is_vertex, gam, d_m, dmass):
    """The pairwise Eq. 5 at vertex p (n films, tensions summing to gs), written as dm/dt of
    the end segments whose rate no other vertex adds to: the serial kernel scatters each
    vertex's terms into its segments in point order from 0.0, so a segment whose other end is
    an interior point gets D_m (0.0 + c); one from vertex p back to itself, both its ends
    here, D_m (0.0 + c + c); and a one-segment film between two vertices is written by the
    later of the two in point order, D_m (0.0 + c_first + c_later), the first's terms summed
    again from its row (``_sums``). Every segment has exactly one writer (or none: 0, by
    ``_interior``), so the chunks never write the same element."""
    seg_a, seg_b = ends
    for k in range(vtab.shape[1]):
        e = vtab[p, k]
        if e < 0:
            break
        sg = e >> 1
        o = seg_b[sg] if e & 1 == 0 else seg_a[sg]  # (the segment's other end)
        c = pairwise_exchange(n, gam[sg], gs)
        if o == p:
            if e & 1 == 0:
                dmass[sg] = d_m * (0.0 + c + c)
        elif not is_vertex[o]:
            dmass[sg] = d_m * (0.0 + c)
        elif o < p:
            no, gso = _sums(o, vtab, gam)
            dmass[sg] = d_m * (0.0 + pairwise_exchange(no, gam[sg], gso) + c)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _interior(lo, hi, topo, sw, pos, law, mob, vel, dmass):
    """Eqs. 1 and 3 at the interior points that end the segments [lo, hi), each from its
    film's segments s and u, as ``rhs`` forms them; dm/dt = 0 for the segments of [lo, hi)
    with neither end a vertex (every one without the pairwise exchange). A function of its
    own, as the serial kernel's loop is part of one (inline in the parallel loop's body, the
    same loop took about twice the time). Returns the largest squared speed."""
    seg_a, seg_b, is_vertex, fixed = topo
    dx, dy, ln, gam, tx, ty, cs = sw
    lam, mu, surf, erate, pairwise = law[:5]
    S = len(seg_a)
    vmax = 0.0
    for s in range(lo, hi):
        q = seg_b[s]
        if not pairwise or not (is_vertex[seg_a[s]] or is_vertex[q]):
            dmass[s] = 0.0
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
    return vmax


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _vertices(lo, hi, topo, sw, pos, law, pt, vel, dmass):
    """Eq. 4 at the vertices among the points [lo, hi), each from the end segments vtab lists
    for it (no walls), with the pairwise Eq. 5 (``_vertex_exchange``), as ``rhs`` forms
    them; pt = (vtab, mob, mobt). Returns the largest squared speed."""
    seg_a, seg_b, is_vertex, fixed = topo
    dx, dy, ln, gam, tx, ty, cs = sw
    lam, mu, surf, erate, pairwise, consistent, mu_t, vertex_pressure, d_m = law
    vtab, mob, mobt = pt
    ends = (seg_a, seg_b)
    D = vtab.shape[1]
    vmax = 0.0
    for p in range(lo, hi):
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
            pvx += cs[sg] * dy[sg]
            pvy -= cs[sg] * dx[sg]
            hs += ln[sg]
            gs += gam[sg]
            if consistent:
                sxx += dx[sg] * dx[sg] / ln[sg]
                sxy += dx[sg] * dy[sg] / ln[sg]
                syy += dy[sg] * dy[sg] / ln[sg]
            n += 1
        if pairwise:
            _vertex_exchange(p, float(n), gs, vtab, ends, is_vertex, gam, d_m, dmass)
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
    return vmax


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy", parallel=True)
def _points(mesh, prm, pos, erate, w, vel, dmass, top, pairwise):
    """One parallel region of 2 x CHUNKS chunks: Eqs. 1 and 3 at the interior points
    (``_interior``, chunks of the segments, which also set dm/dt = 0 where neither end of a
    segment is a vertex, or everywhere without the pairwise exchange); Eq. 4 at the vertices
    (``_vertices``, chunks of the points, no walls), with the pairwise Eq. 5
    (``_vertex_exchange``). top[c] = the largest squared speed in chunk c."""
    # (plain tuples: numba's parfor lowering cannot take a named tuple into the loop's body)
    topo = (mesh.seg_a, mesh.seg_b, mesh.is_vertex, mesh.fixed)
    sw = (w.seg.dx, w.seg.dy, w.seg.ln, w.seg.gam, w.seg.tx, w.seg.ty, w.seg.cs)
    pt = (w.pt.vtab, w.pt.mob, w.pt.mobt)
    mob = w.pt.mob
    surf = prm.E_hat > 0.0
    law = (
        prm.lam, prm.mu, surf, erate, pairwise, prm.vertex_drag == DRAG_CONSISTENT,
        prm.mu if surf else 0.0, prm.vertex_pressure, prm.D_m,
    )  # fmt: skip
    S = len(mesh.seg_a)
    P = len(pos)
    # (the two kinds of chunk alternate, and the vertices' chunks go in bit-reversed order:
    # numba hands each thread one contiguous run of the iterations, which would otherwise be
    # all the interior points for one thread and all the vertices for the other, or, the
    # vertices being numbered first in a foam as made, every vertex for the first thread)
    for c in prange(2 * CHUNKS):
        if c % 2 == 0:
            lo, hi = _chunk(S, c // 2)
            top[c] = _interior(lo, hi, topo, sw, pos, law, mob, vel, dmass)
        else:
            lo, hi = _chunk(P, _spread(c // 2))
            top[c] = _vertices(lo, hi, topo, sw, pos, law, pt, vel, dmass)


@njit(cache=True)
def _pairwise(mesh, prm):
    """The pairwise Eq. 5 runs (as ``rhs`` decides it)."""
    return prm.E_hat > 0.0 and prm.D_m > 0.0 and mesh.ring.shape[0] == 0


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
    top = np.zeros(2 * CHUNKS)
    _points(mesh, prm, pos, erate, w, vel, dmass, top, _pairwise(mesh, prm))
    vmax = 0.0
    for c in range(2 * CHUNKS):
        if top[c] > vmax:
            vmax = top[c]
    return np.sqrt(vmax)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _first_stage(x, f, hm, y1, y2):
    """Stage 1 on one chunk (slices): y2 = Y0, y1 = Y0 + hm F0."""
    for i in range(len(x)):
        y2[i] = x[i]
        y1[i] = x[i] + hm * f[i]


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _next_stage(x, f0, fj, coef, y1, y2, yj):
    """A stage's Y_j = mu Y_j-1 + nu Y_j-2 + (1 - mu - nu) Y0 + hm (F_j-1 - a F0) and the
    shift (y2 = y1, y1 = Y_j) on one chunk (slices), as ``rkc_step`` forms them; coef = (mu,
    nu, hm, ajm1)."""
    mu, nu, hm, ajm1 = coef
    c0 = 1.0 - mu - nu
    for i in range(len(x)):
        yj[i] = mu * y1[i] + nu * y2[i] + c0 * x[i] + hm * (fj[i] - ajm1 * f0[i])
        y2[i] = y1[i]
        y1[i] = yj[i]


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _positive(m):
    """Every element of m is > 0 (nan is not)."""
    ok = True
    for i in range(len(m)):
        if not (m[i] > 0.0):
            ok = False
    return ok


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _update(lo, hi, x, m, coef, stage, c):
    """Stage 1 (coef's ajm1 nan) or stage j's update (``_next_stage``) of the flattened
    positions' chunk c and of the masses' [lo, hi); True if every new mass is > 0."""
    f0x, f0m, fjx, fjm, y1x, y1m, y2x, y2m, yjx, yjm = stage
    a, b = _chunk(len(x), c)
    if not (coef[3] == coef[3]):
        _first_stage(x[a:b], f0x[a:b], coef[2], y1x[a:b], y2x[a:b])
        _first_stage(m[lo:hi], f0m[lo:hi], coef[2], y1m[lo:hi], y2m[lo:hi])
    else:
        _next_stage(x[a:b], f0x[a:b], fjx[a:b], coef, y1x[a:b], y2x[a:b], yjx[a:b])
        _next_stage(
            m[lo:hi], f0m[lo:hi], fjm[lo:hi], coef, y1m[lo:hi], y2m[lo:hi], yjm[lo:hi]
        )  # fmt: skip
    return _positive(y1m[lo:hi])


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy", parallel=True)
def _combine(x, m, coef, stage, flags):
    """One parallel region: stage 1 (y2 = Y0, y1 = Y0 + hm F0; coef's ajm1 nan) or stage j's
    update (``_next_stage``) for the positions (flattened, x) and the masses (m), by CHUNKS
    chunks of each. flags[c]: every mass of chunk c of the new Y_j is > 0."""
    for c in prange(CHUNKS):
        lo, hi = _chunk(len(m), c)
        flags[c] = _update(lo, hi, x, m, coef, stage, c)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def _all(flags):
    for c in range(len(flags)):
        if not flags[c]:
            return False
    return True


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def par_step(mesh, prm, pos, mass, ref, time, h, s, w, stage, box):
    """``froth.kernel.chebyshev.rkc_step`` of a plain scene on all cores (its stages by
    ``par_rhs``, its vector updates by ``_combine``: three parallel regions a stage): the
    same result, bit for bit. The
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
