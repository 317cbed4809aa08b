"""Walls in the Newton solver (``froth.kernel.minimize``): which points slide along a
constraint curve, which are held, the curves' frames and curvatures, and the forces on the
walls as the constraints' multipliers. docs/equilibrium.md, "Walls", derives what is here.

    NewtonWalls(foam, is_vertex, fixed, deg) -> the walls of one equilibrate call

A point on one curve (a film's end on a wall that lets it slide) has one degree of freedom,
along the curve's unit tangent t; after every Newton update it is put back on the curve
(``walls.snap``, Newton along the gradient). A corner (on two curves), a wall piece's
interior point and a point on a wall without slip have none: they stay where the dynamics
and the remesh put them. A wall piece carries no energy; the area it bounds is its chords'
plus each chord's circular segment (``walls.add_arc_areas``). Along the curve, that area's
derivative at a sliding end is the film's alone: the chord's push ½ ΔP rot(d) loses its part
along t (the arc's derivative cancels it exactly on a circle and a line). So a wall chord
pushes a sliding end along the curve's normal only, and adds nothing to the reduced system.

Units as minimize's: lengths, gamma_eq, gamma_eq / length.
"""

from __future__ import annotations

import numpy as np

from froth.kernel import walls
from froth.mesh.constraints import OP_END, con_eval, point_energy, unit_normal

FRAME_STEP = 1e-5  # central differences of the unit normal along t, x (1 + |x| + |y|)


class NewtonWalls:
    """The walls of one ``minimize._Model``: per point ``slide`` (on one curve, free along
    it), ``held`` (on a curve, no freedom), per segment ``seg_wall`` (a wall piece's chord);
    ``reason`` is non-empty where Newton has no rest state to find (a wall that moves)."""

    def __init__(self, foam, deg: np.ndarray):
        cons = walls.kernel_cons(foam)
        self.cons = cons
        self.n_con = cons.code.shape[0]
        c1, c2 = cons.point[:, 0], cons.point[:, 1]
        on = c1 >= 0
        noslip = np.zeros(len(c1), bool)
        noslip[on] = cons.motion[c1[on], 2] != 0.0
        slide = on & (c2 < 0) & foam.is_vertex & ~noslip & ~foam.fixed & (deg > 0)
        self.slide = np.flatnonzero(slide)  # (k,) points with one DOF, along their curve
        self.held = on & ~slide  # (P,) points on a curve that do not move
        self.slide_con = c1[self.slide]
        self.seg_wall = cons.seg_wall.astype(bool)  # (S,)
        self.reason = ""
        # the constraints' energies (e1): summed over the vertices on their curves, a force
        # along the curve at the sliding points on one with an energy (``e_slide``)
        self.is_vertex = foam.is_vertex
        self.energy = cons.ecode.shape[0] > 0
        self.e_slide = np.zeros(0, np.int64)
        if self.energy:
            self.e_slide = np.flatnonzero(cons.ecode[self.slide_con, 0] != OP_END)
        motion = cons.motion
        for c in range(self.n_con):
            # (a translated curve moves, sliding or not; a circle turns only what it carries)
            if np.any(motion[c, [0, 1]] != 0.0) or (motion[c, 2] != 0.0 and motion[c, 3] != 0.0):
                if np.any(c1 == c) or np.any(c2 == c):
                    self.reason = (
                        f"walls: constraint {foam.constraints.items[c].id} moves (vx, vy or "
                        "omega set), so the foam has no rest state"
                    )

    # ------------------------------------------------------------------ geometry
    def frame(self, pos: np.ndarray):
        """(k, 2) unit tangents t, (k, 2) unit normals n (grad f / |grad f|, t = rot n) and
        (k,) curvatures kappa = t . (dn/ds) of the sliding points' curves (moving along t
        and back onto the curve, a point goes to x + s t - kappa s^2 n / 2)."""
        k = len(self.slide)
        n = np.empty((k, 2))
        kappa = np.empty(k)
        code, val, par = self.cons.code, self.cons.val, self.cons.par
        for i in range(k):
            p, c = self.slide[i], self.slide_con[i]
            x, y = float(pos[p, 0]), float(pos[p, 1])
            nx, ny = unit_normal(code, val, par, c, x, y)
            n[i] = nx, ny
            h = FRAME_STEP * (1.0 + abs(x) + abs(y))
            ax, ay = unit_normal(code, val, par, c, x - h * ny, y + h * nx)
            bx, by = unit_normal(code, val, par, c, x + h * ny, y - h * nx)
            kappa[i] = (-ny * (ax - bx) + nx * (ay - by)) / (2.0 * h)
        t = np.stack([-n[:, 1], n[:, 0]], axis=1) if k else np.zeros((0, 2))
        return t, n, kappa

    # ------------------------------------------------------------------ energies (e1)
    def potential(self, pos: np.ndarray) -> float:
        """The constraints' energies: E1 summed over the vertices on each curve with one
        (``froth.mesh.constraints.point_energy``: fixed ones and corners too)."""
        c = self.cons
        return float(point_energy(c.point, c.ecode, c.evals, c.par, pos, self.is_vertex))

    def _grad(self, i: int, x: float, y: float) -> tuple[float, float]:
        c = self.cons
        _, gx, gy = con_eval(c.ecode, c.evals, c.par, self.slide_con[i], x, y)
        return gx, gy

    def potential_gradient(self, pos: np.ndarray) -> np.ndarray:
        """(P, 2) grad E1 at the sliding points on a curve with an energy (0 elsewhere: a
        held point's energy does not change)."""
        g = np.zeros((len(pos), 2))
        for i in self.e_slide:
            p = self.slide[i]
            g[p] = self._grad(i, float(pos[p, 0]), float(pos[p, 1]))
        return g

    def potential_curvature(self, pos: np.ndarray, t: np.ndarray) -> np.ndarray:
        """(k,) t^T (Hessian of E1) t at the sliding points (0 on a curve with no energy), by
        central differences of the exact gradient along t (step FRAME_STEP (1 + |x| + |y|):
        the Newton matrix's entry, not the rest state, depends on it). With the curve's
        curvature term -kappa (grad E1 . n), which ``minimize`` takes from the whole
        gradient, this is d2 E1 / ds2 along the curve."""
        out = np.zeros(len(self.slide))
        for i in self.e_slide:
            p = self.slide[i]
            x, y = float(pos[p, 0]), float(pos[p, 1])
            h = FRAME_STEP * (1.0 + abs(x) + abs(y))
            ax, ay = self._grad(i, x + h * t[i, 0], y + h * t[i, 1])
            bx, by = self._grad(i, x - h * t[i, 0], y - h * t[i, 1])
            out[i] = ((ax - bx) * t[i, 0] + (ay - by) * t[i, 1]) / (2.0 * h)
        return out

    def snap(self, pos: np.ndarray) -> None:
        """Every point on a curve back on it (in place)."""
        walls.snap(self.cons, pos)

    def add_arcs(self, pos, seg_a, seg_b, d, left, right, areas) -> None:
        """The bubbles' chord areas (in place) made their curved walls' (arc segments)."""
        walls.add_arc_areas(
            self.cons,
            pos,
            seg_a,
            seg_b,
            np.ascontiguousarray(d[:, 0]),
            np.ascontiguousarray(d[:, 1]),
            left,
            right,
            areas,
        )

    def wall_push(self, seg_a, seg_b, d, c, P: int, t: np.ndarray) -> np.ndarray:
        """(P, 2) the wall chords' share of sum_b w_b grad A_b (``c`` (S,) = ½ (w_left -
        w_right) per segment): ½ rot(d) c at both ends, less its part along t at the
        sliding ends (the arc's derivative)."""
        m = self.seg_wall
        fx, fy = c[m] * d[m, 1], -c[m] * d[m, 0]
        out = np.zeros((P, 2))
        for ends in (seg_a[m], seg_b[m]):
            out[:, 0] += np.bincount(ends, fx, P)
            out[:, 1] += np.bincount(ends, fy, P)
        if len(self.slide):
            along = np.sum(out[self.slide] * t, axis=1)
            out[self.slide] -= along[:, None] * t
        return out

    # ------------------------------------------------------------------ the walls' forces
    def forces(self, pos, seg_a, seg_b, d, length, gam, left, right, pressures, p_out):
        """(C, 2) the force the foam exerts on each constraint, as the constraints'
        multipliers at this state: at a sliding point mu n with mu = F . n (F the force on
        the point: the films' tensions that end there, and the bubbles' pushes on the
        half-segments around it with ``p_out`` outside, a wall chord's along n only); at a
        held point on one curve (a wall piece's interior, or no slip) all of F; at a corner
        F = mu1 n1 + mu2 n2, each curve its own part. At rest F . t = 0 at a sliding point,
        so mu n is all of F there: the sum is froth's `constraint[N].fx, .fy` (docs/scenes.md)
        but for a film that ends at a corner (which that measurement splits evenly)."""
        P = len(pos)
        tension = gam[:, None] * d / length[:, None]
        force = np.zeros((P, 2))
        for k in (0, 1):
            force[:, k] = np.bincount(seg_a, tension[:, k], P) - np.bincount(
                seg_b, tension[:, k], P
            )
        pl = np.where(left >= 0, pressures[np.maximum(left, 0)], p_out) if len(pressures) else 0
        pr = np.where(right >= 0, pressures[np.maximum(right, 0)], p_out) if len(pressures) else 0
        c = 0.5 * (pl - pr) * np.ones(len(seg_a))
        film = ~self.seg_wall
        for ends in (seg_a[film], seg_b[film]):
            force[:, 0] += np.bincount(ends, c[film] * d[film, 1], P)
            force[:, 1] += np.bincount(ends, -c[film] * d[film, 0], P)
        t, n, _ = self.frame(pos)
        force += self.wall_push(seg_a, seg_b, d, c, P, t)
        out = np.zeros((self.n_con, 2))
        point = self.cons.point
        code, val, par = self.cons.code, self.cons.val, self.cons.par
        ge = self.potential_gradient(pos) if self.energy else np.zeros((P, 2))
        for i, p in enumerate(self.slide):  # (a curve's energy: -grad E1 on the point, +grad
            # E1 on the wall)
            out[self.slide_con[i]] += float((force[p] - ge[p]) @ n[i]) * n[i] + ge[p]
        for p in np.flatnonzero(self.held):
            a, b = point[p]
            if b < 0:
                out[a] += force[p]
                continue
            n1 = np.array(unit_normal(code, val, par, a, pos[p, 0], pos[p, 1]))
            n2 = np.array(unit_normal(code, val, par, b, pos[p, 0], pos[p, 1]))
            mu = np.linalg.solve(np.stack([n1, n2], axis=1), force[p])
            out[a] += mu[0] * n1
            out[b] += mu[1] * n2
        return out
