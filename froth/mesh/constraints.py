"""Constraints: curves f(x, y) = 0 that points are held on (Surface Evolver's ``constraint N
formula: ...``), as arrays the kernels read.

A constraint's formula is compiled (``froth.lang.formula``) into a small postfix program,
evaluated here with its gradient (forward-mode: every stack entry carries its value and its x
and y derivatives), so any formula Surface Evolver accepts in 2D runs in the compiled kernels
without compiling them again; the parameters it reads are an array (``par``), so a parameter
changed from a script moves the constraint at once.

Who is on a constraint
----------------------
``vertex_con`` (P, 2): the constraints a film-ending vertex is on (-1: none; two: a corner,
where the point is held at their intersection). ``film_con`` (F,): the constraint a wall piece
lies on (-1: an ordinary film). A wall piece is a film on a constraint, of tension 0 or of its
own tension (a wall energy, docs/scenes.md): it bounds bubbles (its side of a wall) and
carries no drag, surfactant or surfactant exchange; its interior points are on its
constraint. ``point_con(foam)`` is the per-point view the kernels
take: a vertex's own constraints, a wall piece's interior points its constraint.

The motion on a constraint (docs/scenes.md): a point moves as it would free, less the part of
its velocity along the curve's normal (the wall takes the normal force); at a corner it does
not move. After each step a point is put back on its curve by Newton's method along the
gradient (``snap``), which is exact for a straight wall and quadratic for a curved one.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

# the program's operations (one int64 per entry of ``code``; ``val`` holds a constant or a
# parameter's index)
OP_END, OP_CONST, OP_X, OP_Y, OP_PAR = 0, 1, 2, 3, 4
OP_ADD, OP_SUB, OP_MUL, OP_DIV, OP_POW, OP_NEG = 5, 6, 7, 8, 9, 10
OP_SQRT, OP_SIN, OP_COS, OP_TAN, OP_EXP, OP_LOG, OP_ABS = 11, 12, 13, 14, 15, 16, 17
OP_ASIN, OP_ACOS, OP_ATAN, OP_ATAN2 = 18, 19, 20, 21
# the top entry made its nearest image modulo a period (``val``: the period): a closed curve in
# a channel reads (x - ox) through it, so it stays one curve where it crosses the channel's
# periodic end (the generators' obstacles; a datafile's formula has no such operation)
OP_PWRAP = 22
# a parametric curve (Surface Evolver's ``boundary N parameters 1``, froth.mesh.boundary): a
# row starting with OP_CURVE is no formula but the curve (x1(p1), x2(p1)), its value at a point
# the signed distance to its foot point there (``curve_eval``); its layout is CURVE_HEAD entries
# (OP_CURVE, OP_X and OP_Y carrying its shift, then OP_DATA: where the x2 program starts, where
# the sampling table starts, the sampled range p_lo, p_hi), the x1 program and the x2 program in
# p1 (OP_P), each ended by OP_SEP, and the table (OP_DATA: p, x, y of CURVE_SAMPLES points)
OP_CURVE, OP_P, OP_SEP, OP_DATA = 23, 24, 25, 26
CURVE_HEAD = 7
CURVE_SAMPLES = 256
CURVE_NEWTON = 40  # Newton steps for a foot point (from the nearest sample: 3 to 6)
# Gauss-Legendre nodes and weights on [0, 1] for the area between a chord and its arc
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
GL_X = 0.5 * (_GL_X + 1.0)
GL_W = 0.5 * _GL_W
UNARY = {
    "sqrt": OP_SQRT,
    "sin": OP_SIN,
    "cos": OP_COS,
    "tan": OP_TAN,
    "exp": OP_EXP,
    "log": OP_LOG,
    "abs": OP_ABS,
    "asin": OP_ASIN,
    "acos": OP_ACOS,
    "atan": OP_ATAN,
}
MAX_STACK = 64
MOTION = 13  # the columns of Constraints.motion (the last three: ``straight_lines``)
SNAP_ITERATIONS = 8  # Newton steps back onto a curve (a line needs one, a circle two or three)


@dataclass
class Constraint:
    """One constraint as the user wrote it: its id (1-based, as in the file), the formula's
    text (``lhs = rhs``) and the program of ``lhs - rhs``."""

    id: int
    formula: str
    code: np.ndarray
    val: np.ndarray
    # the wall's motion: the curve translated at (vx, vy) (below) and, a circle, turned about
    # its centre at the angular velocity omega (counter-clockwise); with slip (the default)
    # its points slide under the films' forces (the normal part of its velocity imposed);
    # without, they are carried with it (at rest: held)
    vx: float = 0.0
    vy: float = 0.0
    slip: bool = True
    omega: float = 0.0
    # the curve's translation: at time t it is the curve as written moved by
    # (sx + vx (t - t0), sy + vy (t - t0)) (``shift``), exactly, so a wall driven at a speed
    # does not drift; (sx, sy, t0) are re-based when its velocity is set
    sx: float = 0.0
    sy: float = 0.0
    t0: float = 0.0
    # the sliding drag X of film ends on this wall (``constraint[N].drag``); None: the
    # setting's (`set wall_drag`)
    drag: float | None = None
    # Surface Evolver's ``energy:`` integral in the string model (``e1: EXPR``): a potential
    # E1(x, y) summed over the foam's vertices on the curve (docs/physics.md, "Constraint
    # energy"); its text ("" none) and its program (``froth.lang.formula.compile_expr``)
    energy: str = ""
    ecode: np.ndarray | None = None
    evals: np.ndarray | None = None

    def is_curve(self) -> bool:
        """Whether this is a parametric curve (a boundary: ``curve_eval``), not a formula."""
        return len(self.code) > 0 and self.code[0] == OP_CURVE

    def curve_row(self) -> tuple[np.ndarray, np.ndarray]:
        """A boundary's row with room for its sampling table (filled by ``program``)."""
        n = len(self.code)
        code = np.concatenate([self.code, np.full(3 * CURVE_SAMPLES, OP_DATA, np.int64)])
        val = np.concatenate([self.val, np.zeros(3 * CURVE_SAMPLES)])
        val[4] = n
        return code, val

    def shift(self, time: float) -> tuple[float, float]:
        """How far the curve has moved from its formula at ``time``."""
        return self.sx + self.vx * (time - self.t0), self.sy + self.vy * (time - self.t0)

    def set_velocity(self, vx: float, vy: float, time: float) -> None:
        """The translation's velocity from ``time`` on, the curve where it is then."""
        self.sx, self.sy = self.shift(time)
        self.t0 = float(time)
        self.vx, self.vy = float(vx), float(vy)


def _key(c: Constraint) -> tuple:
    """What ``Constraints.__eq__`` compares of one constraint (its programs follow from
    these texts)."""
    return (c.id, c.formula, c.vx, c.vy, c.slip, c.omega, c.sx, c.sy, c.t0, c.drag, c.energy)


@dataclass
class Constraints:
    """The constraints of a scene and the parameters their formulas read."""

    items: list[Constraint]
    par_names: list[str]
    par: np.ndarray
    vertex_con: np.ndarray  # (P, 2) int64
    film_con: np.ndarray  # (F,) int64

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Constraints):
            return NotImplemented
        return (
            [_key(c) for c in self.items] == [_key(c) for c in other.items]
            and self.par_names == other.par_names
            and np.array_equal(self.par, other.par)
            and np.array_equal(self.vertex_con, other.vertex_con)
            and np.array_equal(self.film_con, other.film_con)
        )

    def copy(self) -> Constraints:
        return Constraints(
            [replace(c) for c in self.items],
            list(self.par_names),
            self.par.copy(),
            self.vertex_con.copy(),
            self.film_con.copy(),
        )

    def index(self, user_id: int) -> int:
        for i, c in enumerate(self.items):
            if c.id == user_id:
                return i
        raise KeyError(user_id)

    def program(self, time: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(C, K) int64 codes and (C, K) float values, each row ended by OP_END, of the
        curves at ``time`` (the foam's: a translated curve's x and y entries read x - sx,
        y - sy, its shift then; ``shift_program``)."""
        rows = [(c.code, c.val) if not c.is_curve() else c.curve_row() for c in self.items]
        k = max((len(r[0]) for r in rows), default=0) + 1
        code = np.zeros((len(self.items), k), np.int64)
        val = np.zeros((len(self.items), k))
        par = np.asarray(self.par, float)
        for i, c in enumerate(self.items):
            n = len(rows[i][0])
            code[i, :n] = rows[i][0]
            val[i, :n] = rows[i][1]
            if c.is_curve():  # (its table from the parameters as they are now)
                fill_curve_table(code, val, par, i)
            sx, sy = c.shift(time)
            if sx != 0.0 or sy != 0.0:
                val[i, :n][code[i, :n] == OP_X] = sx
                val[i, :n][code[i, :n] == OP_Y] = sy
        return code, val

    def energy_program(self) -> tuple[np.ndarray, np.ndarray]:
        """(C, K) codes and values of the constraints' energies E1 (a row OP_END: none), as
        ``program``'s rows; (0, 1) arrays where no constraint has one (the kernels then take
        no energy branch)."""
        rows = [(c.ecode, c.evals) for c in self.items]
        if all(r[0] is None for r in rows):
            return np.zeros((0, 1), np.int64), np.zeros((0, 1))
        k = max(len(r[0]) for r in rows if r[0] is not None) + 1
        code = np.zeros((len(rows), k), np.int64)
        val = np.zeros((len(rows), k))
        for i, (c, v) in enumerate(rows):
            if c is not None:
                code[i, : len(c)] = c
                val[i, : len(c)] = v
        return code, val

    def motion(
        self, centres: np.ndarray | None = None, time: float = 0.0, wall_drag: float = 0.0
    ) -> np.ndarray:
        """(C, MOTION) each wall's (vx, vy, 1 without slip / 0 with, omega, cx, cy, sx, sy,
        t0, the sliding drag (its own ``drag``, else ``wall_drag``), and 1, nx, ny for a
        straight line: ``straight_lines``): ``centres``
        (C, 2) the circles' centres at ``time`` a turning wall
        turns about (``circle_centre``), kept as the centre of the curve as written (less
        its shift then), so that the centre at t is (cx, cy) + shift(t)."""
        out = np.zeros((len(self.items), MOTION))
        for i, c in enumerate(self.items):
            out[i, :4] = c.vx, c.vy, 0.0 if c.slip else 1.0, c.omega
            if centres is not None and np.all(np.isfinite(centres[i])):
                sx, sy = c.shift(time)
                out[i, 4:6] = centres[i, 0] - sx, centres[i, 1] - sy
                # (else 0: a wall that is no circle does not turn)
            out[i, 6:10] = c.sx, c.sy, c.t0, wall_drag if c.drag is None else c.drag
        return out


@dataclass
class Program:
    """The arrays the kernels read (``froth.kernel.step.Mesh.cons``)."""

    point: np.ndarray  # (P, 2) int64, or (0, 2): no constraints
    code: np.ndarray
    val: np.ndarray
    par: np.ndarray
    seg_wall: np.ndarray  # (S,) bool, or (0,)
    film: np.ndarray  # (F,) int64, or (0,)
    extra: dict = field(default_factory=dict)


_COORD = re.compile(r"\b(x1|x2|x|y)\b", re.IGNORECASE)


def shifted_formula(text: str, sx: float, sy: float) -> str:
    """A formula's text with the curve moved by (sx, sy): x read as (x - sx), y as (y - sy)
    (the dump of a translated wall)."""
    if sx == 0.0 and sy == 0.0:
        return text

    def sub(m: re.Match) -> str:
        along_x = m.group(1).lower() in ("x", "x1")
        d = sx if along_x else sy
        name = m.group(1)
        return f"({name} - {d!r})" if d >= 0 else f"({name} + {-d!r})"

    return _COORD.sub(sub, text)


def point_con(vertex_con, film_con, is_vertex, seg_a, seg_b, film_start) -> np.ndarray:
    """(P, 2) the constraints of every point: a vertex's own, a wall piece's interior points
    the piece's constraint."""
    out = np.where(is_vertex[:, None], vertex_con, -1).astype(np.int64)
    for f in np.flatnonzero(film_con >= 0):
        lo, hi = film_start[f], film_start[f + 1]
        inner = seg_b[lo : hi - 1]
        out[inner, 0] = film_con[f]
        out[inner, 1] = -1
    return out


@njit(cache=True)
def con_eval(code, val, par, c, x, y):
    """(f, df/dx, df/dy) of constraint c at (x, y) (a boundary's: ``curve_eval``)."""
    if code[c, 0] == OP_CURVE:
        return curve_eval(code, val, par, c, x, y)
    sv = np.empty(MAX_STACK)
    sx = np.empty(MAX_STACK)
    sy = np.empty(MAX_STACK)
    n = 0
    for k in range(code.shape[1]):
        op = code[c, k]
        if op == OP_END:
            break
        if op == OP_CONST:
            sv[n] = val[c, k]
            sx[n] = 0.0
            sy[n] = 0.0
            n += 1
        elif op == OP_X:  # (val: the curve's shift along x, 0 unless it was translated)
            sv[n] = x - val[c, k]
            sx[n] = 1.0
            sy[n] = 0.0
            n += 1
        elif op == OP_Y:
            sv[n] = y - val[c, k]
            sx[n] = 0.0
            sy[n] = 1.0
            n += 1
        elif op == OP_PAR:
            sv[n] = par[int(val[c, k])]
            sx[n] = 0.0
            sy[n] = 0.0
            n += 1
        elif op <= OP_POW:  # binary: a (n-2), b (n-1) -> a op b
            av, ax, ay = sv[n - 2], sx[n - 2], sy[n - 2]
            bv, bx, by = sv[n - 1], sx[n - 1], sy[n - 1]
            n -= 1
            if op == OP_ADD:
                rv, rx, ry = av + bv, ax + bx, ay + by
            elif op == OP_SUB:
                rv, rx, ry = av - bv, ax - bx, ay - by
            elif op == OP_MUL:
                rv, rx, ry = av * bv, ax * bv + av * bx, ay * bv + av * by
            elif op == OP_DIV:
                rv = av / bv
                rx = (ax - rv * bx) / bv
                ry = (ay - rv * by) / bv
            else:  # a^b
                if bx == 0.0 and by == 0.0:  # a constant power (also of a negative base)
                    rv = av**bv
                    d = bv * av ** (bv - 1.0) if bv != 0.0 else 0.0
                    rx, ry = d * ax, d * ay
                else:
                    rv = av**bv
                    la = np.log(av)
                    rx = rv * (bx * la + bv * ax / av)
                    ry = rv * (by * la + bv * ay / av)
            sv[n - 1], sx[n - 1], sy[n - 1] = rv, rx, ry
        elif op == OP_ATAN2:
            av, ax, ay = sv[n - 2], sx[n - 2], sy[n - 2]  # atan2(a, b) = atan2(y-like, x-like)
            bv, bx, by = sv[n - 1], sx[n - 1], sy[n - 1]
            n -= 1
            r2 = av * av + bv * bv
            sv[n - 1] = np.arctan2(av, bv)
            sx[n - 1] = (bv * ax - av * bx) / r2
            sy[n - 1] = (bv * ay - av * by) / r2
        elif op == OP_PWRAP:  # v - L round(v / L): the derivatives are unchanged
            L = val[c, k]
            sv[n - 1] = sv[n - 1] - L * np.floor(sv[n - 1] / L + 0.5)
        else:  # unary on the top entry
            v = sv[n - 1]
            if op == OP_NEG:
                r, d = -v, -1.0
            elif op == OP_SQRT:
                r = np.sqrt(v)
                d = 0.5 / r
            elif op == OP_SIN:
                r, d = np.sin(v), np.cos(v)
            elif op == OP_COS:
                r, d = np.cos(v), -np.sin(v)
            elif op == OP_TAN:
                r = np.tan(v)
                d = 1.0 + r * r
            elif op == OP_EXP:
                r = np.exp(v)
                d = r
            elif op == OP_LOG:
                r, d = np.log(v), 1.0 / v
            elif op == OP_ABS:
                r = abs(v)
                d = 1.0 if v >= 0.0 else -1.0
            elif op == OP_ASIN:
                r, d = np.arcsin(v), 1.0 / np.sqrt(1.0 - v * v)
            elif op == OP_ACOS:
                r, d = np.arccos(v), -1.0 / np.sqrt(1.0 - v * v)
            else:  # OP_ATAN
                r, d = np.arctan(v), 1.0 / (1.0 + v * v)
            sv[n - 1] = r
            sx[n - 1] = d * sx[n - 1]
            sy[n - 1] = d * sy[n - 1]
    return sv[0], sx[0], sy[0]


@njit(cache=True)
def point_energy(point, ecode, evals, par, pos, is_vertex):
    """The constraints' energies: E1 of each curve with one summed over the foam's vertices
    on it (film ends and corners, fixed ones too: a corner counts each of its two curves'),
    Surface Evolver's string-model sum where no wall piece has interior vertices
    (docs/physics.md, "Constraint energy")."""
    total = 0.0
    if ecode.shape[0] == 0:
        return total
    for p in range(point.shape[0]):
        if not is_vertex[p]:
            continue
        for k in range(2):
            c = point[p, k]
            if c >= 0 and ecode[c, 0] != OP_END:
                e, _, _ = con_eval(ecode, evals, par, c, pos[p, 0], pos[p, 1])
                total += e
    return total


@njit(cache=True)
def shift_program(code, val, motion, t):
    """The curves' x and y entries of ``val`` (in place) made their shifts at time t:
    (sx + vx (t - t0), sy + vy (t - t0)) from ``motion`` (``Constraints.motion``); a curve
    that never moved is left as it is (0)."""
    for c in range(code.shape[0]):
        vx, vy, sx, sy, t0 = motion[c, 0], motion[c, 1], motion[c, 6], motion[c, 7], motion[c, 8]
        if vx == 0.0 and vy == 0.0 and sx == 0.0 and sy == 0.0:
            continue
        ax = sx + vx * (t - t0)
        ay = sy + vy * (t - t0)
        for k in range(code.shape[1]):
            if code[c, k] == OP_X:
                val[c, k] = ax
            elif code[c, k] == OP_Y:
                val[c, k] = ay


@njit(cache=True)
def snap_point(code, val, par, c1, c2, x, y):
    """(x, y) moved onto constraint c1 (and c2 too where c2 >= 0: their intersection nearest
    the point) by Newton's method along the gradient(s)."""
    for _ in range(SNAP_ITERATIONS):
        f1, g1x, g1y = con_eval(code, val, par, c1, x, y)
        if c2 < 0:
            g2 = g1x * g1x + g1y * g1y
            if g2 == 0.0:
                break
            dx = -f1 * g1x / g2
            dy = -f1 * g1y / g2
        else:
            f2, g2x, g2y = con_eval(code, val, par, c2, x, y)
            det = g1x * g2y - g1y * g2x
            if det == 0.0:
                break
            dx = (-f1 * g2y + f2 * g1y) / det
            dy = (-f2 * g1x + f1 * g2x) / det
        x += dx
        y += dy
        if abs(dx) + abs(dy) <= 1e-15 * (1.0 + abs(x) + abs(y)):
            break
    return x, y


@njit(cache=True)
def snap_all(point, code, val, par, pos):
    """Every constrained point of ``pos`` (in place) back on its constraint(s). Returns
    whether any point moved."""
    moved = False
    for p in range(point.shape[0]):
        c1 = point[p, 0]
        if c1 >= 0:
            x, y = snap_point(code, val, par, c1, point[p, 1], pos[p, 0], pos[p, 1])
            if x != pos[p, 0] or y != pos[p, 1]:
                moved = True
            pos[p, 0] = x
            pos[p, 1] = y
    return moved


@njit(cache=True)
def unit_normal(code, val, par, c, x, y):
    """The unit normal (nx, ny) of constraint c at (x, y): its gradient's direction."""
    _, gx, gy = con_eval(code, val, par, c, x, y)
    g = np.sqrt(gx * gx + gy * gy)
    if g == 0.0:
        return 0.0, 0.0
    return gx / g, gy / g


def straight_lines(code, val, par, motion, scale: float) -> None:
    """Mark in ``motion`` (columns 10, 11, 12: 1, the unit normal) each constraint that is a
    straight line: its gradient the same, bit for bit, at five points spread over ``scale``
    (an affine f, whose zero set is a line; a curve's gradient turns). The kernels then take
    its normal from there and give its chords no arc, as they would find (a line's sagitta
    is 0), without evaluating the formula at every point."""
    probe = ((0.0, 0.0), (scale, 0.0), (0.0, scale), (-0.7 * scale, 0.3 * scale),
             (0.37 * scale, -1.3 * scale))  # fmt: skip
    for c in range(code.shape[0]):
        grads = {con_eval(code, val, par, c, x, y)[1:] for x, y in probe}
        if len(grads) == 1:
            gx, gy = grads.pop()
            nx, ny = unit_normal(code, val, par, c, 0.0, 0.0)
            if (gx != 0.0 or gy != 0.0) and math.isfinite(gx) and math.isfinite(gy):
                motion[c, 10:13] = 1.0, nx, ny


CIRCLE_TOL = 1e-9  # relative to R: how near a circle a curve must be to have a centre


def _normal_line_cross(p, n, q, m):
    """Where the lines p + s n and q + u m meet (None if parallel)."""
    det = n[0] * (-m[1]) - n[1] * (-m[0])
    if abs(det) < 1e-12:
        return None
    dx, dy = q[0] - p[0], q[1] - p[1]
    s = (dx * (-m[1]) - dy * (-m[0])) / det
    return p[0] + s * n[0], p[1] + s * n[1]


def circle_centre(code, val, par, c: int, x: float, y: float) -> tuple[float, float, float]:
    """(cx, cy, R) of constraint c if it is a circle, from a point (x, y) on it; NaNs if it is
    not. A circle's normals all pass through its centre, however its formula is written
    (x^2 + y^2 = R^2, sqrt(x^2 + y^2) = R, SE's x1, x2): the centre is where the normals at
    (x, y) and at a nearby point of the curve meet, then again with the point a quarter turn
    round (a well-conditioned crossing); the curve is a circle if the points a quarter, a half
    and three quarters round are on it, at R from the centre and normal to the radius, to
    CIRCLE_TOL x R."""
    nan = (math.nan, math.nan, math.nan)

    def on_curve(px, py):
        qx, qy = snap_point(code, val, par, c, -1, px, py)
        nx, ny = unit_normal(code, val, par, c, qx, qy)
        return (qx, qy), (nx, ny)

    p, n = on_curve(x, y)
    if n == (0.0, 0.0) or not all(map(math.isfinite, (*p, *n))):
        return nan
    h = 1e-3 * (1.0 + abs(p[0]) + abs(p[1]))
    q, m = on_curve(p[0] - h * n[1], p[1] + h * n[0])
    cen = _normal_line_cross(p, n, q, m)
    if cen is None:
        return nan
    for _ in range(2):  # the crossing again with the point a quarter turn round
        rx, ry = p[0] - cen[0], p[1] - cen[1]
        q, m = on_curve(cen[0] - ry, cen[1] + rx)
        cen = _normal_line_cross(p, n, q, m)
        if cen is None or not all(map(math.isfinite, cen)):
            return nan
    R = math.hypot(p[0] - cen[0], p[1] - cen[1])
    if not R > 0:
        return nan
    rx, ry = p[0] - cen[0], p[1] - cen[1]
    for ca, sa in ((0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)):
        want = (cen[0] + ca * rx - sa * ry, cen[1] + sa * rx + ca * ry)
        q, m = on_curve(*want)
        if not math.hypot(q[0] - want[0], q[1] - want[1]) <= CIRCLE_TOL * R:
            return nan  # (off the circle, or no point of the curve near: NaN)
        if not abs(m[0] * (want[1] - cen[1]) - m[1] * (want[0] - cen[0])) <= CIRCLE_TOL * R:
            return nan
    return cen[0], cen[1], R


def centres(foam, point=None, code=None, val=None, par=None) -> np.ndarray:
    """(C, 2) the centre of each constraint that is a circle (``circle_centre``, read at a
    point on it), NaN for another curve or one with no point on it."""
    c = foam.constraints
    if point is None:
        point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                          foam.film_start)  # fmt: skip
        code, val = c.program(foam.time)
        par = c.par.astype(float)
    out = np.full((len(c.items), 2), np.nan)
    for i in range(len(c.items)):
        on = np.flatnonzero((point[:, 0] == i) | (point[:, 1] == i))
        if len(on):
            x, y = foam.pos[on[0]]
            out[i] = circle_centre(code, val, par, i, float(x), float(y))[:2]
    return out


def distance(cons: Constraints, c: int, x: float, y: float, time: float = 0.0) -> float:
    """How far (x, y) is from constraint c at ``time`` (first order: |f| / |grad f|)."""
    code, val = cons.program(time)
    f, gx, gy = con_eval(code, val, cons.par, c, x, y)
    g = float(np.hypot(gx, gy))
    return abs(f) / g if g > 0 else float("inf") if f != 0 else 0.0


@njit(cache=True)
def arc_area(code, val, par, ax, ay, dx, dy, c):
    """The area between a wall piece's chord, from (ax, ay) along (dx, dy), and its curve c,
    signed + where the curve bulges to the chord's left: the circular segment through the
    chord's ends and the curve's point on the chord's perpendicular bisector (its midpoint
    put on the curve, ``snap``), R^2 (theta - sin theta) / 2. Exact for a circle (and 0 for a
    line); for another curve the osculating circle's, an error of fifth order in the chord; a
    boundary's from its parametrisation (``curve_arc_area``)."""
    if code[c, 0] == OP_CURVE:
        return curve_arc_area(code, val, par, ax, ay, dx, dy, c)
    mx = ax + 0.5 * dx
    my = ay + 0.5 * dy
    qx, qy = snap_point(code, val, par, c, np.int64(-1), mx, my)
    bx = qx - mx
    by = qy - my
    sag = np.sqrt(bx * bx + by * by)
    chord = np.sqrt(dx * dx + dy * dy)
    if sag <= 1e-15 * chord:
        return 0.0
    half = 0.5 * chord
    R = (sag * sag + half * half) / (2.0 * sag)
    theta = 2.0 * np.arcsin(min(1.0, half / R))
    if sag > R:  # (the bulge is more than a half circle: the major arc)
        theta = 2.0 * np.pi - theta
    a = 0.5 * R * R * (theta - np.sin(theta))
    return a if (-dy * bx + dx * by) > 0.0 else -a


@njit(cache=True)
def arc_areas(code, val, par, seg_con, pos, seg_a, dx, dy, seg_left, seg_right, areas):
    """The bubbles' areas (from their chords, in place) made their curved walls': each wall
    piece's segment (seg_con >= 0: its curve) adds ``arc_area`` to the bubble its curve bulges
    into's loss and the other's gain."""
    for s in range(len(seg_a)):
        c = seg_con[s]
        if c < 0:
            continue
        a = arc_area(code, val, par, pos[seg_a[s], 0], pos[seg_a[s], 1], dx[s], dy[s], c)
        if a == 0.0:
            continue
        if seg_left[s] >= 0:
            areas[seg_left[s]] -= a
        if seg_right[s] >= 0:
            areas[seg_right[s]] += a


# ----------------------------------------------------------------------- parametric curves
@njit(cache=True)
def p_eval(code, val, par, c, start, p, sv, s1, s2):
    """(v, dv/dp, d2v/dp2) of the program of row c from ``start`` to its OP_SEP at p (a
    boundary's x1 or x2; forward mode to second order: each stack entry carries its value and
    its first and second derivatives in p, in the scratch stacks sv, s1, s2)."""
    n = 0
    for k in range(start, code.shape[1]):
        op = code[c, k]
        if op == OP_SEP or op == OP_END:
            break
        if op == OP_CONST or op == OP_PAR or op == OP_P:
            if op == OP_CONST:
                sv[n] = val[c, k]
                s1[n] = 0.0
            elif op == OP_PAR:
                sv[n] = par[int(val[c, k])]
                s1[n] = 0.0
            else:
                sv[n] = p
                s1[n] = 1.0
            s2[n] = 0.0
            n += 1
        elif op <= OP_POW or op == OP_ATAN2:  # binary: a (n-2), b (n-1) -> a op b
            a, a1, a2 = sv[n - 2], s1[n - 2], s2[n - 2]
            b, b1, b2 = sv[n - 1], s1[n - 1], s2[n - 1]
            n -= 1
            if op == OP_ADD:
                r, r1, r2 = a + b, a1 + b1, a2 + b2
            elif op == OP_SUB:
                r, r1, r2 = a - b, a1 - b1, a2 - b2
            elif op == OP_MUL:
                r, r1, r2 = a * b, a1 * b + a * b1, a2 * b + 2.0 * a1 * b1 + a * b2
            elif op == OP_DIV:
                r = a / b
                r1 = (a1 - r * b1) / b
                r2 = (a2 - 2.0 * r1 * b1 - r * b2) / b
            elif op == OP_ATAN2:
                d = a * a + b * b
                r = np.arctan2(a, b)
                num = b * a1 - a * b1
                r1 = num / d
                r2 = ((b * a2 - a * b2) * d - num * 2.0 * (a * a1 + b * b1)) / (d * d)
            else:  # a^b
                r = a**b
                if b1 == 0.0 and b2 == 0.0:  # a constant power (also of a negative base)
                    d1 = b * a ** (b - 1.0) if b != 0.0 else 0.0
                    d2 = b * (b - 1.0) * a ** (b - 2.0) if b != 0.0 and b != 1.0 else 0.0
                    r1 = d1 * a1
                    r2 = d2 * a1 * a1 + d1 * a2
                else:  # exp(g), g = b log a
                    la = np.log(a)
                    g1 = b1 * la + b * a1 / a
                    g2 = b2 * la + 2.0 * b1 * a1 / a + b * (a2 / a - a1 * a1 / (a * a))
                    r1 = r * g1
                    r2 = r * (g2 + g1 * g1)
            sv[n - 1], s1[n - 1], s2[n - 1] = r, r1, r2
        else:  # unary on the top entry: f(u), f'(u), f''(u)
            u = sv[n - 1]
            if op == OP_NEG:
                r, d1, d2 = -u, -1.0, 0.0
            elif op == OP_SQRT:
                r = np.sqrt(u)
                d1 = 0.5 / r
                d2 = -0.25 / (r * r * r)
            elif op == OP_SIN:
                r, d1, d2 = np.sin(u), np.cos(u), -np.sin(u)
            elif op == OP_COS:
                r, d1, d2 = np.cos(u), -np.sin(u), -np.cos(u)
            elif op == OP_TAN:
                r = np.tan(u)
                d1 = 1.0 + r * r
                d2 = 2.0 * r * d1
            elif op == OP_EXP:
                r = np.exp(u)
                d1, d2 = r, r
            elif op == OP_LOG:
                r, d1, d2 = np.log(u), 1.0 / u, -1.0 / (u * u)
            elif op == OP_ABS:
                r = abs(u)
                d1 = 1.0 if u >= 0.0 else -1.0
                d2 = 0.0
            elif op == OP_ASIN or op == OP_ACOS:
                w = 1.0 - u * u
                d1 = 1.0 / np.sqrt(w)
                d2 = u / (w * np.sqrt(w))
                if op == OP_ASIN:
                    r = np.arcsin(u)
                else:
                    r, d1, d2 = np.arccos(u), -d1, -d2
            else:  # OP_ATAN
                w = 1.0 + u * u
                r, d1, d2 = np.arctan(u), 1.0 / w, -2.0 * u / (w * w)
            u1 = s1[n - 1]
            sv[n - 1] = r
            s2[n - 1] = d2 * u1 * u1 + d1 * s2[n - 1]
            s1[n - 1] = d1 * u1
    return sv[0], s1[0], s2[0]


@njit(cache=True)
def curve_at(code, val, par, c, p):
    """(x, y, x', y', x'', y'') of boundary c at parameter p, as written (no shift)."""
    return curve_at_in(code, val, par, c, p, np.empty((3, MAX_STACK)))


@njit(cache=True)
def curve_at_in(code, val, par, c, p, st):
    """``curve_at`` with the scratch stacks ``st`` (3, MAX_STACK) of its caller."""
    # (np.int64: a bare CURVE_HEAD is a literal to numba, and p_eval compiled a second time)
    x, x1, x2 = p_eval(code, val, par, c, np.int64(CURVE_HEAD), p, st[0], st[1], st[2])
    y, y1, y2 = p_eval(code, val, par, c, int(val[c, 3]), p, st[0], st[1], st[2])
    return x, y, x1, y1, x2, y2


@njit(cache=True)
def fill_curve_table(code, val, par, c):
    """The sampling table of boundary c (in place): CURVE_SAMPLES points evenly spaced in p
    over its range (``val[c, 5:7]``), for ``foot``'s first guess."""
    kt = int(val[c, 4])
    lo, hi = val[c, 5], val[c, 6]
    st = np.empty((3, MAX_STACK))
    for i in range(CURVE_SAMPLES):
        p = lo + (hi - lo) * i / (CURVE_SAMPLES - 1)
        x, y, _, _, _, _ = curve_at_in(code, val, par, c, p, st)
        val[c, kt + 3 * i] = p
        val[c, kt + 3 * i + 1] = x
        val[c, kt + 3 * i + 2] = y


@njit(cache=True)
def foot_from(code, val, par, c, x, y, p, step):
    """The parameter of the foot point of (x, y) (the curve's coordinates, unshifted) on
    boundary c by Newton's method on (X(p) - P) . X'(p) = 0 from p, each step at most
    ``step``, which doubles each time it holds a step back (so a point far along an open
    curve beyond its sampled range is reached in a few steps more); Gauss-Newton where the
    distance's second derivative is not positive."""
    st = np.empty((3, MAX_STACK))
    for _ in range(CURVE_NEWTON):
        cx, cy, tx, ty, ax, ay = curve_at_in(code, val, par, c, p, st)
        ex = cx - x
        ey = cy - y
        g = ex * tx + ey * ty
        t2 = tx * tx + ty * ty
        h = t2 + ex * ax + ey * ay
        if not h > 0.0:
            h = t2
        if not h > 0.0:
            break
        dp = -g / h
        if abs(dp) > step:
            dp = step if dp > 0.0 else -step
            step *= 2.0
        p += dp
        if abs(dp) <= 1e-15 * (1.0 + abs(p)):
            break
    return p


@njit(cache=True)
def foot(code, val, par, c, x, y):
    """The parameter of the foot point of (x, y) (unshifted) on boundary c: the nearest point
    of its sampling table, then ``foot_from``."""
    kt = int(val[c, 4])
    best, bd = 0, np.inf
    for i in range(CURVE_SAMPLES):
        dx = val[c, kt + 3 * i + 1] - x
        dy = val[c, kt + 3 * i + 2] - y
        d = dx * dx + dy * dy
        if d < bd:
            best, bd = i, d
    step = (val[c, 6] - val[c, 5]) / (CURVE_SAMPLES - 1)
    return foot_from(code, val, par, c, x, y, val[c, kt + 3 * best], abs(step) + 1e-300)


@njit(cache=True)
def curve_eval(code, val, par, c, x, y):
    """(f, df/dx, df/dy) of boundary c at (x, y): the signed distance to its foot point X(p)
    along the curve's unit normal there, n = (y', -x') / |X'| (to the right of the direction
    of increasing p: outward for a counter-clockwise closed curve), and its gradient n."""
    xs = x - val[c, 1]
    ys = y - val[c, 2]
    p = foot(code, val, par, c, xs, ys)
    cx, cy, tx, ty, _, _ = curve_at(code, val, par, c, p)
    t = np.sqrt(tx * tx + ty * ty)
    if not t > 0.0:
        return np.nan, 0.0, 0.0
    nx = ty / t
    ny = -tx / t
    return (xs - cx) * nx + (ys - cy) * ny, nx, ny


@njit(cache=True)
def curve_arc_area(code, val, par, ax, ay, dx, dy, c):
    """``arc_area`` on boundary c: the area between the chord from A = (ax, ay) along (dx, dy)
    and the curve between the ends' foot points p_a, p_b (p_b found from p_a, so a closed curve
    gives the short arc), signed + where the curve bulges to the chord's left:
    -1/2 of the integral of (X(p) - A) x X'(p) dp from p_a to p_b (the chord adds nothing to
    it), by 16-point Gauss-Legendre: exact for a polynomial of degree 31 in p, so to rounding
    for an arc short beside the curve's features (its error is of the 32nd order in p_b - p_a;
    a circle's arc of 120 degrees: 1e-16 of its area)."""
    ax -= val[c, 1]
    ay -= val[c, 2]
    pa = foot(code, val, par, c, ax, ay)
    _, _, tx, ty, _, _ = curve_at(code, val, par, c, pa)
    t2 = tx * tx + ty * ty
    guess = pa + (dx * tx + dy * ty) / t2 if t2 > 0.0 else pa
    span = abs(guess - pa) + 1e-300
    pb = foot_from(code, val, par, c, ax + dx, ay + dy, guess, span)
    if pb == pa:
        return 0.0
    total = 0.0
    st = np.empty((3, MAX_STACK))
    for i in range(len(GL_X)):
        p = pa + (pb - pa) * GL_X[i]
        cx, cy, tx, ty, _, _ = curve_at_in(code, val, par, c, p, st)
        total += GL_W[i] * ((cx - ax) * ty - (cy - ay) * tx)
    return -0.5 * total * (pb - pa)
