"""Walls in the kernels: points held on constraint curves, and wall pieces (films of zero
tension on a curve, ``froth.mesh.constraints``).

``Cons`` is the part of ``step.Mesh`` the walls add: per point the constraints it is on
(``point``, (P, 2), -1: none), the curves' programs (``code``, ``val``) and parameters
(``par``), per segment whether it is a wall piece (``seg_wall``) and per film its constraint
(``film``). A scene without walls has empty arrays (``no_cons``) and every kernel tests
``has_walls`` once, so it takes the same steps and bits as before walls existed.

The motion (docs/scenes.md): a point on one curve moves as it would free, less its velocity's
part along the curve's normal, which the wall takes: with the isotropic drag of Eq. 4 this is
the motion of least dissipation along the curve; under the consistent drag the velocity is
t (t . F) / (t . M t) for the drag tensor M and tangent t. A point on two curves (a corner)
and the interior points of wall pieces do not move along their curves. A wall piece carries no
drag (the drag on a film end at a wall is its films', and with ``wall_drag`` X the wall's
sliding drag, X times it), no surfactant and no exchange; its tension is 0 or its own
constant (a wall energy: ``wall_tensions``), which pulls the points it ends at.

A wall driven at a speed (``Cons.motion``: a translation (vx, vy) from (sx, sy) at t0, a
circle's omega) moves with the clock: ``set_time`` shifts the curves' programs to each state's
time, a sliding point gets the wall's normal velocity, a wall piece's interior point and a
corner move with their curves (``_held``), a point carried without slip moves with the wall
(``turn``: exactly, on a turning circle). docs/physics.md derives the motion and the drag.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from froth.errors import FrothError
from froth.mesh.constraints import (
    MOTION,
    OP_END,
    arc_area,
    centres,
    con_eval,
    point_con,
    shift_program,
    snap_all,
    straight_lines,
    unit_normal,
)
from froth.mesh.geometry import bubble_areas

Cons = namedtuple("Cons", "point code val par seg_wall film seg_con motion ecode evals")


def no_cons() -> Cons:
    """The Cons of a scene without walls: empty arrays of the kernels' types."""
    return Cons(
        np.zeros((0, 2), np.int64),
        np.zeros((0, 1), np.int64),
        np.zeros((0, 1)),
        np.zeros(0),
        np.zeros(0, np.bool_),
        np.zeros(0, np.int64),
        np.zeros(0, np.int64),
        np.zeros((0, MOTION)),
        np.zeros((0, 1), np.int64),
        np.zeros((0, 1)),
    )


@njit(cache=True)
def has_walls(cons) -> bool:
    return cons.point.shape[0] > 0


@njit(cache=True, inline="always")
def has_energy(cons) -> bool:
    """Whether a constraint of the scene has an energy (``e1:``, ``Cons.ecode``)."""
    return cons.ecode.shape[0] > 0


@njit(cache=True)
def energy_push(point, ecode, evals, par, p, x, y):
    """The force -grad E1 at point p (at (x, y)) of the energy of the one curve it slides
    on; (0, 0) on no curve, at a corner (held: its two curves' energies are constants) or on
    a curve with no energy. The wall takes its normal part, as it does the films'."""
    c = point[p, 0]
    if c < 0 or point[p, 1] >= 0 or ecode[c, 0] == OP_END:
        return 0.0, 0.0
    _, gx, gy = con_eval(ecode, evals, par, c, x, y)
    return -gx, -gy


@njit(cache=True)
def add_energy_push(cons, pos, is_vertex, fx, fy):
    """The constraints' energies' forces (``energy_push``) added to the vertices' forces
    (fx, fy) in place: the explicit integrator's, before its velocities."""
    if not has_energy(cons):
        return
    for p in range(cons.point.shape[0]):
        if is_vertex[p] and cons.point[p, 0] >= 0:
            ex, ey = energy_push(cons.point, cons.ecode, cons.evals, cons.par, p, pos[p, 0],
                                 pos[p, 1])  # fmt: skip
            fx[p] += ex
            fy[p] += ey


@njit(cache=True, inline="always")
def tangent_at(cons, p, pos, is_vertex):
    """(kind, tx, ty) at point p: kind 0 free, 1 on one curve (unit tangent t), 2 held (a
    corner or a wall piece's interior point)."""
    c1 = cons.point[p, 0]
    if c1 < 0:
        return 0, 0.0, 0.0
    if cons.point[p, 1] >= 0 or not is_vertex[p]:
        return 2, 0.0, 0.0
    if cons.motion[c1, 10] != 0.0:  # a straight line: its normal (constraints.straight_lines)
        return 1, -cons.motion[c1, 12], cons.motion[c1, 11]
    nx, ny = unit_normal(cons.code, cons.val, cons.par, c1, pos[p, 0], pos[p, 1])
    return 1, -ny, nx


@njit(cache=True, inline="always")
def _tangent(point, m, code, val, par, p, pos, is_vertex):
    """``tangent_at`` on the arrays themselves (the hot loops' form: a call that passes the
    Cons tuple pays its eight arrays' reference counts)."""
    c1 = point[p, 0]
    if c1 < 0:
        return 0, 0.0, 0.0
    if point[p, 1] >= 0 or not is_vertex[p]:
        return 2, 0.0, 0.0
    if m[c1, 10] != 0.0:  # a straight line: its normal (constraints.straight_lines)
        return 1, -m[c1, 12], m[c1, 11]
    nx, ny = unit_normal(code, val, par, c1, pos[p, 0], pos[p, 1])
    return 1, -ny, nx


@njit(cache=True, inline="always")
def _carried(m, c, x, y):
    return m[c, 0] - m[c, 3] * (y - m[c, 5]), m[c, 1] + m[c, 3] * (x - m[c, 4])


@njit(cache=True, inline="always")
def carried_velocity(cons, c, x, y):
    """The velocity of a point (x, y) that wall c carries (no slip): its (vx, vy), and on a
    turning circle omega z x (p - centre)."""
    m = cons.motion
    return m[c, 0] - m[c, 3] * (y - m[c, 5]), m[c, 1] + m[c, 3] * (x - m[c, 4])


@njit(cache=True)
def set_time(cons, t):
    """The curves at time t: a translated curve's program shifted by its motion to then
    (``froth.mesh.constraints.shift_program``); the kernels call it at every state they
    evaluate, so that the curve at t is the curve as written moved by v (t - t0) exactly."""
    shift_program(cons.code, cons.val, cons.motion, t)


@njit(cache=True, inline="always")
def _translating(cons, c):
    return cons.motion[c, 0] != 0.0 or cons.motion[c, 1] != 0.0


@njit(cache=True)
def turn(cons, src, dst, dt, t=0.0):
    """The points a turning wall carries (on one circle, no slip, omega != 0) put in ``dst``
    at ``src`` (the state at time t) turned about the centre then by omega dt exactly (and
    moved by (vx, vy) dt), so that they stay on the circle to rounding: stepping along the
    tangent would leave it by (omega dt)^2 R / 2 and a snap back would turn them by
    atan(omega dt), not omega dt. Returns whether any point was turned."""
    m = cons.motion
    turned = False
    for p in range(cons.point.shape[0]):
        c = cons.point[p, 0]
        if c < 0 or cons.point[p, 1] >= 0 or m[c, 2] == 0.0 or m[c, 3] == 0.0:
            continue
        a = m[c, 3] * dt
        ca, sa = np.cos(a), np.sin(a)
        # the centre at t: the centre of the curve as written, moved by its shift then
        cx = m[c, 4] + (m[c, 6] + m[c, 0] * (t - m[c, 8]))
        cy = m[c, 5] + (m[c, 7] + m[c, 1] * (t - m[c, 8]))
        rx, ry = src[p, 0] - cx, src[p, 1] - cy
        dst[p, 0] = cx + ca * rx - sa * ry + m[c, 0] * dt
        dst[p, 1] = cy + sa * rx + ca * ry + m[c, 1] * dt
        turned = True
    return turned


@njit(cache=True)
def turn_xy(cons, pos, vx, vy, dt, t):
    """``turn`` for the explicit integrator, in place before its update pos += dt v: the
    turned points' velocities are then zeroed, so the update leaves them where turned."""
    turn(cons, pos, pos, dt, t)
    m = cons.motion
    for p in range(cons.point.shape[0]):
        c = cons.point[p, 0]
        if c >= 0 and cons.point[p, 1] < 0 and m[c, 2] != 0.0 and m[c, 3] != 0.0:
            vx[p] = 0.0
            vy[p] = 0.0


@njit(cache=True)
def wall_tensions(cons, gamma0, dx, dy, ln, gam, tx, ty):
    """A wall piece's tension is its own (its wall energy per length, ``gamma0``), whatever
    the surfactant law gives its mass: a wall piece carries no surfactant. Its pull acts on
    the points it ends at as a film's does, and the wall takes the pull's normal part. Only
    pieces of positive tension are touched (a tension-0 piece keeps its bits)."""
    for s in range(len(gam)):
        if cons.seg_wall[s] and gamma0[s] != 0.0:
            gam[s] = gamma0[s]
            tx[s] = gam[s] * (dx[s] / ln[s])
            ty[s] = gam[s] * (dy[s] / ln[s])


@njit(cache=True)
def drop_wall_lengths(cons, seg_a, seg_b, ln, hsum):
    """hsum (the length sums of each point's segments) less the wall pieces' lengths: a wall
    piece carries no drag."""
    for s in range(len(seg_a)):
        if cons.seg_wall[s]:
            hsum[seg_a[s]] -= ln[s]
            hsum[seg_b[s]] -= ln[s]


@njit(cache=True)
def _held(point, m, code, val, par, p, pos):
    """The velocity of a point that does not move along its curve(s): a wall piece's
    interior point moves with its curve's translation (carried, with no slip: also turned);
    a corner where two curves meet moves as their crossing does, n_i . v = n_i . V_i for the
    curves' normals n_i and translations V_i (0 where neither moves)."""
    c1, c2 = point[p, 0], point[p, 1]
    if c2 < 0:
        if m[c1, 2] != 0.0:
            return _carried(m, c1, pos[p, 0], pos[p, 1])
        return m[c1, 0], m[c1, 1]
    if not (m[c1, 0] != 0.0 or m[c1, 1] != 0.0 or m[c2, 0] != 0.0 or m[c2, 1] != 0.0):
        return 0.0, 0.0
    ax, ay = unit_normal(code, val, par, c1, pos[p, 0], pos[p, 1])
    bx, by = unit_normal(code, val, par, c2, pos[p, 0], pos[p, 1])
    det = ax * by - ay * bx
    if det == 0.0:
        return 0.0, 0.0
    ua = ax * m[c1, 0] + ay * m[c1, 1]
    ub = bx * m[c2, 0] + by * m[c2, 1]
    return (ua * by - ub * ay) / det, (ub * ax - ua * bx) / det


@njit(cache=True)
def held_velocity(cons, p, pos):
    """``_held`` of a Cons."""
    return _held(cons.point, cons.motion, cons.code, cons.val, cons.par, p, pos)


@njit(cache=True)
def hold_velocities(cons, pos, vel, mob, is_vertex, mobt, tensor):
    """The velocities (P, 2) of the points on walls, in place: along the curve (its normal
    part taken by the wall), or zero where held; their mobilities (``mob``, and with
    ``tensor`` the vertex tensors ``mobt``: (m_xx in mob; m_xy, m_yy)) made the same
    projection's, so that the pressures' share (the implicit gas law, exact areas) moves
    them along the curve too.

    A wall that moves (``Constraints.motion``: translated at (vx, vy), turned at omega)
    imposes its velocity's normal part W . n on a point sliding on it; the tangential part
    is the least dissipation's with the wall's sliding drag X (``wall_drag``, docs/physics.md):
    a drag X (t . M t) against the wall's own tangential velocity W . t besides the films'
    t . M t, v_t = (t . F - (W . n) t . M n + X (t . M t) W . t) / ((1 + X) t . M t).
    X = 0 and a still wall give the free slide."""
    m = cons.motion
    point, code, val, par = cons.point, cons.code, cons.val, cons.par
    for p in range(point.shape[0]):
        if point[p, 0] < 0:  # (a free point, before any call: a call passes the
            continue  # tuple's arrays, whose reference counts cost more than the test)
        kind, tx, ty = _tangent(point, m, code, val, par, p, pos, is_vertex)
        carried = kind == 1 or point[p, 1] < 0  # (a corner is held)
        c = point[p, 0]
        if kind == 2 or m[c, 2] != 0.0:  # held, or no slip
            moving = carried and m[c, 2] != 0.0
            if moving:
                vel[p, 0], vel[p, 1] = _carried(m, c, pos[p, 0], pos[p, 1])
            elif kind == 2:
                vel[p, 0], vel[p, 1] = _held(point, m, code, val, par, p, pos)
            else:
                vel[p, 0] = 0.0
                vel[p, 1] = 0.0
            mob[p] = 0.0
            if tensor:
                mobt[p, 0] = 0.0
                mobt[p, 1] = 0.0
            continue
        if tensor:
            mxx, mxy, myy = mob[p], mobt[p, 0], mobt[p, 1]
        else:
            mxx, mxy, myy = mob[p], 0.0, mob[p]
        drag = m[c, 9]
        wall_moves = (m[c, 0] != 0.0 or m[c, 1] != 0.0) or m[c, 3] != 0.0
        # the free velocity v = M^-1 F: F = M v, then v_t = t (t . F) / (t . M t), with the
        # drag M the inverse of the mobility (m_xx, m_xy; m_xy, m_yy)
        det = mxx * myy - mxy * mxy
        vx, vy = vel[p, 0], vel[p, 1]
        if not (wall_moves or drag != 0.0):  # (a still wall, no sliding drag: the free slide)
            if det > 0.0:
                fx = (myy * vx - mxy * vy) / det
                fy = (-mxy * vx + mxx * vy) / det
                tmt = (tx * tx * myy - 2.0 * tx * ty * mxy + ty * ty * mxx) / det
                m_t = 1.0 / tmt
                vt = m_t * (tx * fx + ty * fy)
            else:  # no mobility (a vertex the pressures do not push): project the velocity
                m_t = 0.0
                vt = tx * vx + ty * vy
            vel[p, 0] = vt * tx
            vel[p, 1] = vt * ty
        else:
            wx, wy = _carried(m, c, pos[p, 0], pos[p, 1])
            nx, ny = ty, -tx  # (the normal: t = (-n_y, n_x))
            wn = wx * nx + wy * ny
            wt = wx * tx + wy * ty
            if det > 0.0:
                fx = (myy * vx - mxy * vy) / det
                fy = (-mxy * vx + mxx * vy) / det
                tmt = (tx * tx * myy - 2.0 * tx * ty * mxy + ty * ty * mxx) / det
                tmn = (tx * nx * myy - (tx * ny + ty * nx) * mxy + ty * ny * mxx) / det
                m_t = 1.0 / ((1.0 + drag) * tmt)
                vt = m_t * (tx * fx + ty * fy - wn * tmn + drag * tmt * wt)
            else:
                m_t = 0.0
                vt = (tx * vx + ty * vy + drag * wt) / (1.0 + drag)
            vel[p, 0] = vt * tx + wn * nx
            vel[p, 1] = vt * ty + wn * ny
        if tensor:
            mob[p] = m_t * tx * tx
            mobt[p, 0] = m_t * tx * ty
            mobt[p, 1] = m_t * ty * ty
        # (scalar mobilities: the explicit integrator's, whose gas pressures are explicit, in
        # the velocity projected above; its exact areas: froth.kernel.wall_areas)


@njit(cache=True)
def hold_xy(cons, pos, vx, vy, is_vertex):
    """``hold_velocities`` for the explicit integrator's velocities (vx, vy) and its scalar
    mobilities (the tension's and the gas pressures' push together, projected; with the
    isotropic drag, v_t = (t . v + X W . t) / (1 + X), the normal part W . n). Returns the
    largest squared speed."""
    m = cons.motion
    point, code, val, par = cons.point, cons.code, cons.val, cons.par
    for p in range(point.shape[0]):
        if point[p, 0] < 0:  # (a free point: no call, as in hold_velocities)
            continue
        kind, tx, ty = _tangent(point, m, code, val, par, p, pos, is_vertex)
        c = point[p, 0]
        if m[c, 2] != 0.0 and point[p, 1] < 0:  # no slip: carried
            vx[p], vy[p] = _carried(m, c, pos[p, 0], pos[p, 1])
        elif kind == 1:
            vt = tx * vx[p] + ty * vy[p]
            drag = m[c, 9]
            if (m[c, 0] != 0.0 or m[c, 1] != 0.0) or m[c, 3] != 0.0 or drag != 0.0:
                wx, wy = _carried(m, c, pos[p, 0], pos[p, 1])
                wn = wx * ty - wy * tx  # (the normal (t_y, -t_x))
                vt = (vt + drag * (wx * tx + wy * ty)) / (1.0 + drag)
                vx[p] = vt * tx + wn * ty
                vy[p] = vt * ty - wn * tx
            else:
                vx[p] = vt * tx
                vy[p] = vt * ty
        else:
            vx[p], vy[p] = _held(point, m, code, val, par, p, pos)
    vmax = 0.0
    for p in range(len(vx)):
        sp = vx[p] * vx[p] + vy[p] * vy[p]
        if sp > vmax:
            vmax = sp
    return vmax


@njit(cache=True, inline="always")
def curved_chord(cons, s):
    """Whether segment s is a wall piece's chord on a curve that is not a straight line: its
    arc's area (``add_arc_areas``) then counts, and its push on its ends is not all normal."""
    c = cons.seg_con[s]
    return c >= 0 and cons.motion[c, 10] == 0.0


@njit(cache=True)
def drop_arc_push(cons, seg_a, seg_b, seg_left, seg_right, dx, dy, pres, p_out, gx, gy):
    """The curved wall chords' pressure push (c rot(d) at both ends, c = (p_left - p_right) / 2,
    ``p_out`` outside) taken out of the per-point forces (gx, gy), in place.

    The area a wall chord bounds is the chord's and its arc's (``add_arc_areas``): moving the
    chord's end along the curve moves the arc's end along the curve, which changes the area by
    nothing to first order, so the derivative along t of the arc-inclusive area is the film
    segments' alone; the chord's push along the normal is the wall's to take. So at a point
    sliding on the curve the chord pushes nothing the motion sees (the velocity keeps t . F,
    ``hold_velocities``), and at a held point (a corner, a wall piece's interior point) the
    velocity is the wall's: the whole push can go. This is Newton's force
    (``froth.kernel.newton_walls.NewtonWalls.wall_push``), so both rest at the same state. A
    straight line's chords push along its normal only and are left as they are (the bits of
    straight walls do not move)."""
    for s in range(len(seg_a)):
        if not curved_chord(cons, s):
            continue
        pl = pres[seg_left[s]] if seg_left[s] >= 0 else p_out
        pr = pres[seg_right[s]] if seg_right[s] >= 0 else p_out
        c = 0.5 * (pl - pr)
        gx[seg_a[s]] -= c * dy[s]
        gy[seg_a[s]] += c * dx[s]
        gx[seg_b[s]] -= c * dy[s]
        gy[seg_b[s]] += c * dx[s]


@njit(cache=True)
def drop_arc_gradient(cons, seg_a, seg_b, seg_left, seg_right, dx, dy, pmult, g):
    """``drop_arc_push`` for ``froth.kernel.areas.j_times``'s g = J p (P, 2), nothing outside:
    J made the arc-inclusive areas' gradient where a mobility that moves a wall's points along
    it only (or not at all) reads it."""
    for s in range(len(seg_a)):
        if not curved_chord(cons, s):
            continue
        pl = pmult[seg_left[s]] if seg_left[s] >= 0 else 0.0
        pr = pmult[seg_right[s]] if seg_right[s] >= 0 else 0.0
        c = 0.5 * (pl - pr)
        g[seg_a[s], 0] -= c * dy[s]
        g[seg_a[s], 1] += c * dx[s]
        g[seg_b[s], 0] -= c * dy[s]
        g[seg_b[s], 1] += c * dx[s]


@njit(cache=True)
def arc_rates(cons, pos, seg_a, seg_b, seg_left, seg_right, dx, dy, vel, out):
    """The bubbles' area rates J v (``out``, from their chords: +1/2 rot(d) . v on a segment's
    left) made the arc-inclusive areas', in place. A curved wall chord's end that moves along
    its curve relative to it, at u = (v - V) . t (V the curve's translation, t its tangent
    there), moves its arc's end with it, which changes the area by nothing to first order
    (``drop_arc_push``): the chord's share loses (g . t) u. What the curve's translation
    sweeps stays (a chord moved with its curve sweeps exactly what its arc does:
    the integral of n ds along an arc is its chord turned by 90 degrees), and a turning
    circle's points slide along it as any others do."""
    m = cons.motion
    code, val, par = cons.code, cons.val, cons.par
    for s in range(len(seg_a)):
        if not curved_chord(cons, s):
            continue
        c = cons.seg_con[s]
        gx = 0.5 * dy[s]
        gy = -0.5 * dx[s]
        for end in range(2):
            p = seg_a[s] if end == 0 else seg_b[s]
            nx, ny = unit_normal(code, val, par, c, pos[p, 0], pos[p, 1])
            tx, ty = -ny, nx
            v = (gx * tx + gy * ty) * ((vel[p, 0] - m[c, 0]) * tx + (vel[p, 1] - m[c, 1]) * ty)
            if seg_left[s] >= 0:
                out[seg_left[s]] -= v
            if seg_right[s] >= 0:
                out[seg_right[s]] += v


@njit(cache=True)
def snap(cons, pos):
    """Every point on a wall back on its curve(s), in place; whether any moved."""
    return snap_all(cons.point, cons.code, cons.val, cons.par, pos)


# ----------------------------------------------------------------------- the Python side
def kernel_cons(foam, wall_drag: float = 0.0) -> Cons:
    """The Cons of a foam as it is now, its curves at the foam's time (``no_cons()`` without
    walls); ``wall_drag`` the sliding drag X of film ends on walls (``set wall_drag``)."""
    c = foam.constraints
    if c is None:
        return no_cons()
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    code, val = c.program(foam.time)
    seg_film = np.repeat(np.arange(foam.n_films), np.diff(foam.film_start))
    seg_con = c.film_con[seg_film].astype(np.int64)
    par = c.par.astype(float)
    motion = c.motion(centres(foam, point, code, val, par), foam.time, float(wall_drag))
    box = np.ptp(foam.pos, axis=0).max() if foam.n_points else 1.0
    straight_lines(code, val, par, motion, float(box) if box > 0 else 1.0)
    ecode, evals = c.energy_program()
    return Cons(point, code, val, par, seg_con >= 0, c.film_con.astype(np.int64), seg_con,
                motion, ecode, evals)  # fmt: skip


def adopt(foam, cons: Cons) -> None:
    """Take the walls' per-point arrays of a mesh the RKC kernel remeshed."""
    foam.constraints.vertex_con = np.where(foam.is_vertex[:, None], cons.point, -1)


def check_scene(foam, settings, label: str) -> None:
    """Refuse, before a run, what walls do not have yet (each named, docs/scenes.md)."""
    if foam.constraints is None:
        return
    if foam.periods is not None and (foam.periods[0, 1] != 0 or foam.periods[1, 0] != 0):
        raise FrothError(
            "walls on a torus make a channel, periodic along x: its periods must be (Lx, 0) "
            "and (0, Ly), the walls lying inside the box",
            hint="write the periods as two rows `Lx 0` and `0 Ly`",
        )
    if settings.pressure == "exact" and foam.n_bubbles:
        _check_exact(foam)
    for k in foam.constraints.items:
        if k.omega != 0.0 and not np.all(np.isfinite(centres(foam)[foam.constraints.index(k.id)])):
            raise FrothError(
                f"constraint {k.id} turns (omega = {k.omega:g}) but is not a circle with "
                f"points on it ({k.formula}): only a circle turns about its centre",
                hint=f"constraint[{k.id}].omega = 0",
            )
    if label in ("shear", "oscillate"):
        raise FrothError(
            f"{label} strains the foam affinely, which would carry the walls with it: a scene "
            "with walls is driven by moving its walls (constraint parameters), not by `"
            f"{label}`",
            hint="change a parameter the constraint reads (`NAME := value`) and `relax`",
        )


def _check_exact(foam) -> None:
    """Refuse exact areas that cannot all hold: where the walls close the foam (every film
    between two bubbles, every bubble held), the areas add up to what the walls enclose, which
    the targets must too; and a wall driven at a speed changes what a closed foam's walls
    enclose (``wall_areas.project_walls`` would chase targets it cannot reach)."""
    c = foam.constraints
    seg_film = np.repeat(np.arange(foam.n_films), np.diff(foam.film_start))
    film = c.film_con[seg_film] < 0
    left = foam.film_left[seg_film]
    right = foam.film_right[seg_film]
    held = foam.target_area > 0
    if not (np.all(left[film] >= 0) and np.all(right[film] >= 0) and np.all(held)):
        return
    moving = [k.id for k in c.items if k.vx != 0.0 or k.vy != 0.0]
    if moving:
        raise FrothError(
            f"pressure exact in a foam its walls close, with constraint {moving[0]} moving at a "
            "speed: the area the walls enclose changes, and the bubbles' exact areas cannot "
            "follow it",
            hint="set pressure gas (the gas law lets the areas change)",
        )
    enclosed = float(np.sum(bubble_areas(foam)))
    targets = float(np.sum(foam.target_area))
    if abs(targets - enclosed) > 1e-9 * enclosed:
        raise FrothError(
            f"pressure exact: the target areas sum to {targets:.12g}, but the walls enclose "
            f"{enclosed:.12g}, so the exact areas cannot all hold",
            hint="set pressure gas, or set the bubbles' targets (body[N] target V) to fill "
            "the walls",
        )


@njit(cache=True)
def add_arc_areas(cons, pos, seg_a, seg_b, dx, dy, seg_left, seg_right, areas):
    """The bubbles' areas (from their chords) made their curved walls'
    (``froth.mesh.constraints.arc_areas``, which this is but for the straight lines' chords,
    whose arcs are 0 and are not evaluated)."""
    for s in range(len(seg_a)):
        c = cons.seg_con[s]
        if c < 0 or cons.motion[c, 10] != 0.0:
            continue
        a = arc_area(cons.code, cons.val, cons.par, pos[seg_a[s], 0], pos[seg_a[s], 1], dx[s],
                     dy[s], c)  # fmt: skip
        if a == 0.0:
            continue
        if seg_left[s] >= 0:
            areas[seg_left[s]] -= a
        if seg_right[s] >= 0:
            areas[seg_right[s]] += a


def move(foam, k: int, value: float) -> None:
    """Parameter ``k`` of the constraints set to ``value``, and the walls that read it moved:
    the film ends and corners onto the moved curves (Newton, ``snap``), each wall piece's
    interior points moved as its ends did, in proportion along it, then onto its curve. A
    wall piece that the move would turn round (a film end passed by a corner, or two walls
    crossing) is refused, with the foam as it was."""
    c = foam.constraints
    old_par, old_pos = c.par.copy(), foam.pos.copy()
    c.par[k] = float(value)
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    code, val = c.program(foam.time)
    ends = np.where(foam.is_vertex[:, None], point, -1)
    snap_all(ends, code, val, c.par, foam.pos)
    problem = (
        None if np.all(np.isfinite(foam.pos)) else "leaves points with no place on their walls"
    )
    P = foam.periods if foam.periods is not None else np.zeros((2, 2))
    old_d = old_pos[foam.seg_b] - old_pos[foam.seg_a] + foam.seg_wrap @ P
    for f in np.flatnonzero(c.film_con >= 0):
        lo, hi = foam.film_start[f], foam.film_start[f + 1]
        a, b = foam.seg_a[lo], foam.seg_b[hi - 1]
        # (the piece's ends as its segments reach them: a piece may cross a channel's
        # periodic end, its wraps adding up to W)
        W = foam.seg_wrap[lo:hi].sum(axis=0)
        before = old_d[lo:hi].sum(axis=0)
        after = foam.pos[b] + W @ P - foam.pos[a]
        if problem is None and float(before @ after) <= 0.0 and np.hypot(*before) > 0:
            problem = (
                f"turns a wall piece round (the film end at ({old_pos[a][0]:.4g}, "
                f"{old_pos[a][1]:.4g}) or ({old_pos[b][0]:.4g}, {old_pos[b][1]:.4g}) would be "
                "passed by a corner, or two walls would cross)"
            )
        if hi - lo > 1:  # the interior points: moved as its ends moved, in proportion to
            # how far along the piece they are (a translated curve's points are translated;
            # the points keep their places in the box, and the wraps stay as they were)
            inner = foam.seg_b[lo : hi - 1]
            steps = np.hypot(old_d[lo:hi, 0], old_d[lo:hi, 1])
            t = (np.cumsum(steps)[:-1] / max(steps.sum(), 1e-300))[:, None]
            da, db = foam.pos[a] - old_pos[a], foam.pos[b] - old_pos[b]
            foam.pos[inner] = old_pos[inner] + (1.0 - t) * da + t * db
    snap_all(point, code, val, c.par, foam.pos)
    if problem is not None:
        c.par[:] = old_par
        foam.pos[:] = old_pos
        raise FrothError(
            f"this move {problem}",
            hint="move the wall in smaller steps, relaxing between them",
        )
