"""Geometry, energy and stress: pure functions of (foam, settings). Nothing here mutates.

Units are the paper's dimensionless ones: lengths in the datafile's units, tensions in units
of gamma_eq, surfactant concentration in units of Gamma_eq.
"""

from __future__ import annotations

import numpy as np

from froth import laws
from froth.mesh import primitives
from froth.mesh.constraints import (
    OP_END,
    arc_areas,
    centres,
    con_eval,
    point_con,
    point_energy,
    unit_normal,
)
from froth.mesh.foam import Foam


def seg_lengths(foam: Foam) -> np.ndarray:
    """(S,) segment lengths."""
    d = foam.seg_vectors()
    return np.hypot(d[:, 0], d[:, 1])


def seg_tensions(foam: Foam, E_hat: float) -> np.ndarray:
    """(S,) tension gamma = gamma_eq * (1 - E_hat ln Gamma), Gamma = m / l (Eq. 6); a wall
    piece's is its own, carrying no surfactant (its wall energy per length, often 0)."""
    gamma_eq = np.repeat(foam.film_tension, np.diff(foam.film_start))
    if E_hat == 0.0:
        return gamma_eq.copy()
    conc = foam.seg_mass / seg_lengths(foam)
    gam = laws.tension.py_func(gamma_eq, E_hat, np.log(conc))
    if foam.constraints is not None:
        wall = foam.constraints.film_con[foam.seg_film()] >= 0
        gam[wall] = gamma_eq[wall]
    return gam


def bubble_areas(foam: Foam) -> np.ndarray:
    """(B,) signed areas of the bubbles (counter-clockwise loops are positive)."""
    periods = foam.periods if foam.periods is not None else np.zeros((2, 2))
    areas = primitives.bubble_areas(
        foam.pos,
        foam.seg_a,
        foam.seg_b,
        foam.seg_wrap,
        periods,
        foam.film_start,
        foam.bubble_start,
        foam.bubble_film,
        foam.bubble_sign,
    )
    c = foam.constraints
    if c is not None and foam.n_bubbles:  # curved walls: their arcs' areas (exact for circles)
        code, val = c.program(foam.time)
        seg_film = foam.seg_film()
        d = foam.seg_vectors()
        arc_areas(code, val, c.par, c.film_con[seg_film].astype(np.int64), foam.pos, foam.seg_a,
                  d[:, 0].copy(), d[:, 1].copy(), foam.film_left[seg_film],
                  foam.film_right[seg_film], areas)  # fmt: skip
    return areas


def film_lengths(foam: Foam) -> np.ndarray:
    """(F,) film lengths (sum of their segments)."""
    return np.add.reduceat(seg_lengths(foam), foam.film_start[:-1]) if foam.n_films else np.zeros(0)


def energy(foam: Foam, E_hat: float = 0.0) -> float:
    """Total film energy: sum of length x tension (with E_hat = 0, sum of gamma_eq*l), and
    the constraints' energies (``constraint_energy``) where a constraint has one."""
    films = float(np.sum(seg_tensions(foam, E_hat) * seg_lengths(foam)))
    return films + constraint_energy(foam)


def constraint_energy(foam: Foam) -> float:
    """The constraints' ``energy:`` integrals in Surface Evolver's string model: each
    curve's E1 summed over the foam's vertices on it (film ends and corners, fixed ones
    too), froth.mesh.constraints.point_energy; 0 without."""
    c = foam.constraints
    if c is None or all(k.ecode is None for k in c.items):
        return 0.0
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    ecode, evals = c.energy_program()
    return float(point_energy(point, ecode, evals, c.par.astype(float), foam.pos,
                              foam.is_vertex))  # fmt: skip


def mu2(areas: np.ndarray) -> float:
    """Polydispersity mu2 = <(A - A_av)^2> / A_av^2."""
    if len(areas) == 0:
        return float("nan")
    a = np.asarray(areas, dtype=float)
    return float(np.mean((a - a.mean()) ** 2) / a.mean() ** 2)


def mean_area(foam: Foam) -> float:
    """A_av: box area / n on a torus, else the mean target area (nan with no bubbles)."""
    if foam.n_bubbles == 0:
        return float("nan")
    if foam.periods is not None and foam.constraints is None:
        return foam.box_area / foam.n_bubbles
    held = foam.target_area > 0.0  # (a free bubble, target 0, has no target: its area)
    if not np.all(held):
        return float(np.mean(np.where(held, foam.target_area, np.abs(bubble_areas(foam)))))
    return float(np.mean(foam.target_area))  # (with walls too: a channel's box is not its foam)


def free_bubbles(foam) -> np.ndarray:
    """(B,) bool: the free bubbles, those with no target area (target_area 0: Surface
    Evolver's bodies without `volume`). A free bubble holds no gas (P = 0 under the gas law)
    and is no area constraint; it moves by its films' tension alone (grain growth)."""
    return foam.target_area == 0.0


def area_errors(foam, areas: np.ndarray) -> np.ndarray:
    """(B,) |A - A0| / A0 of every bubble, 0 for a free bubble (it has no target)."""
    target = foam.target_area
    held = target > 0.0
    return np.where(held, np.abs(areas - target) / np.where(held, target, 1.0), 0.0)


def stress(foam: Foam, E_hat: float) -> dict[str, float]:
    """The film (tension) part of the 2D stress tensor by the paper's Eq. 7, normalised.

    sigma_ij = (1 / (n A_av)) * sum_segments gamma_i l_i t_i t_j, with t the unit segment
    vector, then divided by gamma_eq / sqrt(A_av) (gamma_eq = 1). ``sxy_uniform`` uses the
    length-weighted mean tension gamma_av on every segment (the paper's dashed curves).
    Pressure contributes only to the isotropic part and is left out, as in the paper.
    """
    d = foam.seg_vectors()
    length = np.hypot(d[:, 0], d[:, 1])
    gamma = seg_tensions(foam, E_hat)
    total_len = float(length.sum())
    gamma_av = float(np.sum(gamma * length) / total_len) if total_len > 0 else float("nan")
    a_av = mean_area(foam)
    area = (
        foam.box_area
        if foam.periods is not None and foam.constraints is None
        else a_av * foam.n_bubbles
    )
    scale = np.sqrt(a_av) / area  # 1/(n A_av), then normalised by gamma_eq/sqrt(A_av)
    # gamma l t_i t_j = gamma d_i d_j / l (laws.film_stress)
    s_xx, s_yy, s_xy = laws.film_stress.py_func(gamma, d[:, 0], d[:, 1], length)
    sxx = float(np.sum(s_xx) * scale)
    syy = float(np.sum(s_yy) * scale)
    sxy = float(np.sum(s_xy) * scale)
    sxy_uniform = float(gamma_av * np.sum(d[:, 0] * d[:, 1] / length) * scale)
    return {
        "sxx": sxx,
        "syy": syy,
        "sxy": sxy,
        "sxy_uniform": sxy_uniform,
        "gamma_av": gamma_av,
        "strain": float(foam.strain),
        "time": float(foam.time),
    }


def surfactant_mass(foam: Foam) -> float:
    return float(np.sum(foam.seg_mass))


def film_curvatures(foam: Foam) -> list[np.ndarray]:
    """Per film, the discrete curvature at each interior point (turning angle over the mean
    of its two segment lengths), positive when the film turns left (centre on its left)."""
    d = foam.seg_vectors()
    out = []
    for f in range(foam.n_films):
        lo, hi = foam.film_start[f], foam.film_start[f + 1]
        d1, d2 = d[lo : hi - 1], d[lo + 1 : hi]
        turn = np.arctan2(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0], np.sum(d1 * d2, axis=1))
        h = 0.5 * (np.hypot(d1[:, 0], d1[:, 1]) + np.hypot(d2[:, 0], d2[:, 1]))
        out.append(turn / h)
    return out


def _rotate(v: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def vertex_angles(foam: Foam, tangent: bool = True) -> list[np.ndarray]:
    """For every free three-film vertex, the three angles (degrees) between its films.

    tangent=True measures between the films' tangents at the vertex: each end segment is a
    chord of the film's arc, so it is turned back by half the angle it subtends (K l / 2, K
    the film's mean discrete curvature) — Plateau's 120 degrees is a law about tangents.
    tangent=False measures between the end segments themselves.
    """
    d = foam.seg_vectors()
    curv = film_curvatures(foam) if tangent else None
    dirs: dict[int, list[np.ndarray]] = {}
    for f in range(foam.n_films):
        s0, s1 = foam.film_start[f], foam.film_start[f + 1] - 1
        k = float(curv[f].mean()) if tangent and len(curv[f]) else 0.0
        t0 = _rotate(d[s0], -0.5 * k * np.hypot(*d[s0]))
        t1 = _rotate(-d[s1], 0.5 * k * np.hypot(*d[s1]))
        dirs.setdefault(int(foam.seg_a[s0]), []).append(t0)
        dirs.setdefault(int(foam.seg_b[s1]), []).append(t1)
    out = []
    for p, vs in dirs.items():
        if len(vs) != 3 or foam.fixed[p]:
            continue
        ang = np.sort(np.mod([np.arctan2(v[1], v[0]) for v in vs], 2 * np.pi))
        gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))
        out.append(np.degrees(gaps))
    return out


def wall_forces(foam: Foam, E_hat: float, pressures: np.ndarray, p_out: float) -> np.ndarray:
    """(C, 2) the force the foam exerts on each constraint: ``wall_loads``' first columns."""
    return wall_loads(foam, E_hat, pressures, p_out)[:, :2]


def wall_loads(
    foam: Foam,
    E_hat: float,
    pressures: np.ndarray,
    p_out: float,
    lam: float = 1.0,
    wall_drag: float = 0.0,
) -> np.ndarray:
    """(C, 3) the force the foam exerts on each constraint (fx, fy) and, on a circle, its
    torque about the centre (z of sum (r - c) x f over the points, NaN on another curve;
    docs/scenes.md): at every point on it, the films' tensions that end there and the
    bubbles' pressures on the half-segments around it (``p_out`` outside), less the
    outside's; of a point that slides along the curve the part along the curve's normal (the
    rest moves the point against its drag; on a circle it is radial, so it turns nothing), of
    a held point (a wall piece's interior point) all of it; a corner gives each curve the
    push on its own wall piece's half-segment (a film's pull there is split evenly). A film
    between walls y = 0 and y = H pulls the top one with fy = -gamma.

    With a sliding drag X (``wall_drag``, or the wall's own ``constraint[N].drag``,
    docs/physics.md) a sliding film end also drags its
    wall along: the tangential force X lambda L (v_t - W_t) of its velocity v_t relative to
    the wall's W_t there, L the length of its films' segments (Eq. 4's), with
    v_t = (F_t + X lambda L W_t) / ((1 + X) lambda L), the isotropic drag's motion."""
    c = foam.constraints
    if c is None:
        return np.zeros((0, 3))
    P = foam.n_points
    d = foam.seg_vectors()
    ln = np.hypot(d[:, 0], d[:, 1])
    gam = seg_tensions(foam, E_hat)
    t = gam[:, None] * d / ln[:, None]
    force = np.zeros((P, 2))
    np.add.at(force, foam.seg_a, t)
    np.add.at(force, foam.seg_b, -t)
    seg_film = foam.seg_film()
    left = foam.film_left[seg_film]
    right = foam.film_right[seg_film]
    pl = np.where(left >= 0, pressures[np.maximum(left, 0)], p_out) if len(pressures) else p_out
    pr = np.where(right >= 0, pressures[np.maximum(right, 0)], p_out) if len(pressures) else p_out
    half = 0.5 * (pl - pr)
    push = np.stack([half * d[:, 1], -half * d[:, 0]], axis=1)
    np.add.at(force, foam.seg_a, push)
    np.add.at(force, foam.seg_b, push)
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    code, val = c.program(foam.time)
    ecode, evals = c.energy_program()
    out = np.zeros((len(c.items), 3))
    ctr = centres(foam, point, code, val, c.par.astype(float))

    Lx = float(foam.periods[0, 0]) if foam.periods is not None else 0.0

    def load(k, p, f):  # the force f at point p on constraint k, and its torque
        out[k, :2] += f
        rx, ry = foam.pos[p, 0] - ctr[k, 0], foam.pos[p, 1] - ctr[k, 1]
        if Lx > 0:  # (a channel: the nearest image of the point)
            rx -= Lx * np.floor(rx / Lx + 0.5)
        out[k, 2] += rx * f[1] - ry * f[0]

    seg_con = c.film_con[seg_film]
    corner = point[:, 1] >= 0
    for s in np.flatnonzero(corner[foam.seg_a] | corner[foam.seg_b]):
        # at a corner each half-segment's push goes to the curve its wall piece is on (a
        # film's tension or push there is split evenly between the two)
        for p, sign in ((foam.seg_a[s], 1.0), (foam.seg_b[s], -1.0)):
            if not corner[p]:
                continue
            f = push[s] + sign * t[s]
            if seg_con[s] >= 0 and seg_con[s] in point[p]:
                load(seg_con[s], p, f)
            else:
                load(point[p, 0], p, 0.5 * f)
                load(point[p, 1], p, 0.5 * f)
    noslip = np.array([not k.slip for k in c.items], bool)
    motion = c.motion(ctr, foam.time, wall_drag)  # (its column 9: each wall's sliding drag)
    if np.any(motion[:, 9] > 0.0):  # the films' Eq. 4 drag length at each point (wall pieces
        wall_seg = seg_con >= 0  # carry none)
        hsum = np.zeros(P)
        np.add.at(hsum, foam.seg_a[~wall_seg], ln[~wall_seg])
        np.add.at(hsum, foam.seg_b[~wall_seg], ln[~wall_seg])
    for p in np.flatnonzero(point[:, 0] >= 0):
        c1 = int(point[p, 0])
        if corner[p]:
            continue  # (above, by segment)
        if not foam.is_vertex[p] or noslip[c1]:  # held or carried: the wall takes it all
            load(c1, p, force[p])
        else:
            nx, ny = unit_normal(code, val, c.par, c1, foam.pos[p, 0], foam.pos[p, 1])
            ge = None  # the curve's energy e1: -grad E1 pushes the point, +grad E1 the
            if ecode.shape[0] and ecode[c1, 0] != OP_END:  # wall (docs/physics.md)
                ge = np.array(con_eval(ecode, evals, c.par, c1, foam.pos[p, 0], foam.pos[p, 1])[1:])
                force[p] -= ge
            fn = force[p, 0] * nx + force[p, 1] * ny
            f = fn * np.array([nx, ny])
            if ge is not None:
                f = f + ge
            X = motion[c1, 9]
            if X > 0.0:
                m = motion[c1]
                sx, sy = c.items[c1].shift(foam.time)
                cx, cy = m[4] + sx, m[5] + sy
                wx = m[0] - m[3] * (foam.pos[p, 1] - cy)
                wy = m[1] + m[3] * (foam.pos[p, 0] - cx)
                tx, ty = -ny, nx
                drag = lam * hsum[p]
                ft = force[p, 0] * tx + force[p, 1] * ty
                wt = wx * tx + wy * ty
                rel = ft / drag - wt if drag > 0 else 0.0  # (v_t - W_t)(1 + X)
                f = f + X * drag * rel / (1.0 + X) * np.array([tx, ty])
            load(c1, p, f)
    return out


def torque_through(foam: Foam, E_hat: float, centre, radii) -> np.ndarray:
    """(R,) the torque the foam outside each circle of radius ``radii`` about ``centre``
    exerts on the foam inside it: z of sum (x - c) x gamma t over the segments that cross
    the circle, x the crossing and t the segment's unit vector pointing outward. The pressures push across the circle radially and turn nothing;
    at rest, with no drag, every circle carries the inner wall's torque (the shear stress at
    r is T / (2 pi r^2)). A film crossing twice counts twice, once each way."""
    d = foam.seg_vectors()
    a = foam.pos[foam.seg_a] - np.asarray(centre, float)
    b = a + d
    ra, rb = np.hypot(a[:, 0], a[:, 1]), np.hypot(b[:, 0], b[:, 1])
    ln = np.hypot(d[:, 0], d[:, 1])
    gam = seg_tensions(foam, E_hat)
    out = np.zeros(len(radii))
    # (x x t is a x t wherever along the segment x is: the crossing need not be found)
    arm = (a[:, 0] * d[:, 1] - a[:, 1] * d[:, 0]) / np.where(ln > 0, ln, 1.0) * gam
    for k, r in enumerate(radii):
        cross = (np.minimum(ra, rb) < r) & (np.maximum(ra, rb) >= r)
        out[k] = float(np.sum(np.where(rb[cross] > ra[cross], 1.0, -1.0) * arm[cross]))
    return out


def t1_place(foam: Foam, f: int) -> tuple[float, float]:
    """The midpoint of film f's first segment: where a T1 of the one-segment film f happens
    (the swap turns the segment about it; the T1 log's x and y). Not wrapped into the box."""
    s = int(foam.film_start[f])
    a, b = int(foam.seg_a[s]), int(foam.seg_b[s])
    w0, w1 = int(foam.seg_wrap[s, 0]), int(foam.seg_wrap[s, 1])
    periods = foam.periods if foam.periods is not None else np.zeros((2, 2))
    x, y = primitives.seg_vector(foam.pos, a, b, w0, w1, periods)
    return float(foam.pos[a, 0] + 0.5 * x), float(foam.pos[a, 1] + 0.5 * y)
