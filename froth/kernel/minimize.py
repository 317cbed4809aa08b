"""Equilibrium by minimisation: damped Newton on the film energy (plus the gas energy, or with
the bubble areas as constraints) with a sparse Hessian, the Surface Evolver way.

    equilibrate(foam, settings, tol, *, max_iter=200, interrupt=None, blocked=()) -> dict
    needs_topology(foam, l_min, l_max, l_curve=inf, blocked=()) -> bool

The connectivity is never changed: when an accepted iterate needs remeshing or a T1 the call
returns status "topology" and the caller fixes the mesh and calls again. docs/equilibrium.md
has the energies, the degrees of freedom, the residual and the globalisation, and (its
"Walls") the constraints: a point on one wall slides along it (``newton_walls``).

Units are the paper's dimensionless ones (gamma_eq = 1): energies in gamma_eq x length,
forces (the residual) in gamma_eq, pressures in gamma_eq / length.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from froth import laws
from froth.errors import FrothInterrupted
from froth.kernel import limits, minimize_reference, newton_gauge
from froth.kernel.modes import SINGLE_BLOCKED, SINGLE_NO, SINGLE_REFUSED, SINGLE_T1
from froth.kernel.newton_coo import end_coo, hessian_coo
from froth.kernel.newton_walls import NewtonWalls
from froth.mesh import primitives
from froth.mesh.foam import Foam
from froth.settings import Settings

if TYPE_CHECKING:  # scipy.sparse is imported in the functions that use it: 0.2–0.3 s that a run
    import scipy.sparse as sp  # solving for no equilibrium does not wait for

MAX_MOVE = 0.5  # no point moves more than this x l_min in one iteration (a trust radius)
AREA_RTOL = 1e-13  # exact pressure: the projection holds every area to this, relative
MU_FLOOR = 1e-10  # Levenberg-Marquardt damping floor, x the mean film stiffness
MU_REJECT = 1e-4  # the damping after a first rejected step, x the mean film stiffness
MU_CEIL = 1e8  # give up ("stalled") when the damping must exceed this x the stiffness
MAX_FIT = 2  # dampings tried to fit a step into the trust radius before it is scaled
MAX_REJECT = 25  # rejected trial steps in a row before "stalled"
COLLAPSE = 0.05  # a blocked film shorter than this x l_min is handed back (status topology)
NOISE = 1e-13  # merit changes below this x sum gamma0 l are rounding
NOISE_GAS = 1e-14  # ... and below this x sum C_b (gas)

# SuperLU on the structurally symmetric Newton/KKT matrix: minimum degree on A + A^T and a
# preference for diagonal pivots (measured 2x faster than the defaults, same residual)
LU_OPTIONS = {
    "permc_spec": "MMD_AT_PLUS_A",
    "diag_pivot_thresh": 0.001,
    "options": {"SymmetricMode": True},
}

CONVERGED, TOPOLOGY, STALLED, UNSUPPORTED = "converged", "topology", "stalled", "unsupported"


# ----------------------------------------------------------------------------- topology
def _seg_single(foam: Foam, blocked=()) -> np.ndarray:
    """(S,) int8, the kernels' codes (modes.SINGLE_*): SINGLE_NO a segment of a film of
    several segments, SINGLE_T1 a one-segment film between two free vertices (T1 when shorter
    than l_min), SINGLE_BLOCKED a one-segment film that cannot T1 (ends at a fixed vertex),
    SINGLE_REFUSED one whose film index is in ``blocked`` (the caller refused its T1)."""
    nseg = np.diff(foam.film_start)
    single = (nseg == 1).astype(np.int8)
    v0, v1 = foam.film_vertices()
    pinned = foam.fixed[v0] | foam.fixed[v1]
    single[(single == SINGLE_T1) & pinned] = SINGLE_BLOCKED
    for f in blocked:
        if 0 <= f < len(single) and single[f] == SINGLE_T1:
            single[f] = SINGLE_REFUSED
    return np.repeat(single, nseg)


def _swap_needed(length, single, l_min, l_max) -> bool:
    """Mid-solve, with remeshing deferred to the end: only what must not wait — a film due its
    T1 (or a blocked one collapsing), or a segment far outside the bounds (below l_min / 4 in a
    film of several, above 2 l_max)."""
    return bool(
        np.any(
            ((length < l_min) & (single == SINGLE_T1))
            | ((single == SINGLE_REFUSED) & (length < COLLAPSE * l_min))
            | ((length < 0.25 * l_min) & (single == SINGLE_NO))
            | (length > 2.0 * l_max)
        )
    )


def _topology_needed(length, single, l_min, l_max, l_curve) -> bool:
    """The kernels' topology test (froth.kernel.step.segment_due) on (S,) lengths, plus: a
    film the caller blocked (SINGLE_REFUSED) that collapses below COLLAPSE x l_min is handed
    back too (the block was wrong: that topology has no rest state with the film)."""
    return bool(
        np.any(
            (length > l_max)
            | ((length < l_min) & (single <= SINGLE_T1))
            | ((single == SINGLE_REFUSED) & (length < COLLAPSE * l_min))
            | ((single != SINGLE_NO) & (length > l_curve))
        )
    )


def needs_topology(
    foam: Foam, l_min: float, l_max: float, l_curve: float = math.inf, blocked=()
) -> bool:
    """True if the mesh needs remeshing or a T1 before (or instead of) more relaxation: a
    segment longer than l_max, a segment shorter than l_min in a film of several segments, a
    one-segment film between two free vertices shorter than l_min, or (curved films) a
    one-segment film longer than l_curve. ``blocked``: film indices whose T1 was refused (they
    may stay shorter than l_min, down to COLLAPSE x l_min)."""
    if foam.n_segments == 0:
        return False
    d = foam.seg_vectors()
    return _topology_needed(
        np.hypot(d[:, 0], d[:, 1]), _seg_single(foam, blocked), l_min, l_max, l_curve
    )


# ----------------------------------------------------------------------------- the model
class _Model:
    """Everything about one call that the connectivity fixes: DOF classes, per-segment
    constants, the energy case. Arrays: S segments, P points, B bubbles, C exchange
    components (D_m > 0), n DOFs. ``dof`` (P, 2) maps each point's basis vectors to DOF
    indices (-1: none); the per-state basis vectors are ``_State.basis`` (P, 2, 2)."""

    def __init__(self, foam: Foam, settings: Settings, blocked):

        self.foam = foam
        P, S, B = foam.n_points, foam.n_segments, foam.n_bubbles
        self.P, self.S, self.B = P, S, B
        self.a = foam.seg_a.astype(np.int64)
        self.b = foam.seg_b.astype(np.int64)
        self.periods = foam.periods if foam.periods is not None else np.zeros((2, 2))
        self.wrap_shift = (foam.seg_wrap @ foam.periods) if foam.periods is not None else None
        seg_film = foam.seg_film()
        self.gamma0 = foam.film_tension[seg_film].astype(float)
        self.left = foam.film_left[seg_film]
        self.right = foam.film_right[seg_film]
        self.E = float(settings.E_hat)
        self.mass = foam.seg_mass
        self.reason = ""
        self.l_min = float(settings.l_min)
        self.l_max = float(settings.l_max)
        self.l_curve = limits.CURVE_FACTOR * self.l_min if settings.curved_films else math.inf
        self.single = _seg_single(foam, blocked)
        # energy case: "plain" (E_hat = 0), "film" (each segment keeps its mass), "uniform"
        # (D_m > 0: one tension per exchange component), "ends" (D_m > 0 with walls, where
        # Eq. 3 takes the whole tangential force: each segment keeps its mass but the end
        # segments that exchange at a vertex share one; docs/physics.md, "The rest state")
        dm = limits.d_m(foam, settings) if self.E > 0 else 0.0
        self.case = "plain" if self.E == 0 else ("film" if dm == 0 else "uniform")
        if self.case == "uniform" and foam.constraints is not None:
            self.case = "ends"
        self.pressure = "none"
        if B:
            self.pressure = settings.pressure
            if not settings.vertex_pressure:
                self.reason = (
                    "vertex_pressure off (the paper's literal Eq. 4: vertices feel no pressure) "
                    "makes the rest state a stationary point of no energy"
                )
        # degrees of freedom (deg: segments at each point)
        deg = np.bincount(self.a, minlength=P) + np.bincount(self.b, minlength=P)
        # walls (docs/equilibrium.md, "Walls"): points sliding along a curve, points held
        self.walls = NewtonWalls(foam, deg) if foam.constraints is not None else None
        if self.walls is not None and self.walls.reason:
            self.reason = self.walls.reason
        # a wall piece's tension (a wall energy) carries no surfactant: with E_hat > 0 it is
        # kept out of the law (gamma0 0 there) and added as sigma l (``tension``)
        self.sigma = None
        # the constraints' energies (e1, newton_walls): in the energy, its gradient and the
        # sliding DOFs' curvatures
        self.pot = self.walls if self.walls is not None and self.walls.energy else None
        if self.walls is not None and self.E > 0 and np.any(self.gamma0[self.walls.seg_wall]):
            self.sigma = np.where(self.walls.seg_wall, self.gamma0, 0.0)
            self.gamma0 = np.where(self.walls.seg_wall, 0.0, self.gamma0)
        self.gas_c = limits.gas_constants(foam, settings) if B else np.zeros(0)
        self.p_out = 0.0
        held = foam.target_area > 0.0  # (a free bubble, target 0, holds no gas: C_b = 0)
        if B and not np.any(held):
            self.pressure = "gas"  # (every pressure 0, under either model: no constraint)
        if B and foam.periods is None and np.any(held):
            self.p_out = float(settings.C_w) / float(np.mean(foam.target_area[held]))
        self.torus = foam.periods is not None
        # the bubbles tile the box (a torus without walls: a channel's walls lie inside it)
        self.tiles = self.torus and self.walls is None
        self.target = foam.target_area.astype(float)
        self.any_free = bool(B) and bool(np.any(~held))
        # ... or fill what walls close: every film between two bubbles, so the areas add up
        # to the walls' (fixed) area, as a torus's add up to the box's
        self.fills = self.tiles
        if self.walls is not None and B:
            films = ~self.walls.seg_wall
            self.fills = bool(np.all(self.left[films] >= 0) and np.all(self.right[films] >= 0))
        if self.pressure == "exact" and self.fills and B and not self.any_free:
            box = foam.box_area if self.tiles else float(np.sum(self.areas(foam.pos)))
            where = "the box area" if self.tiles else "the area the walls close"
            if abs(self.target.sum() - box) > 1e-11 * box:
                self.reason = (
                    f"the target areas sum to {self.target.sum():.15g}, not {where} "
                    f"{box:.15g}: exact areas cannot all hold"
                )
        # exact pressure on a torus (or in a closed box): the areas fill it, one constraint
        # is redundant
        self.n_con = B - 1 if (self.pressure == "exact" and self.fills and B) else B
        # the constrained bubbles: the first n_con, or with free bubbles (target 0, no
        # constraint) the held ones, all of them (on a torus the free ones take the rest)
        self.con = np.arange(self.n_con)
        if self.any_free:
            self.con = np.flatnonzero(held)
            self.n_con = len(self.con)
        self.rel_target = np.where(held, self.target, np.inf) if B else self.target
        if self.case in ("uniform", "ends"):
            self._components(foam, settings, seg_film)
        free = ~foam.fixed & (deg > 0)
        slide = np.zeros(P, bool)
        if self.walls is not None:
            slide[self.walls.slide] = True
            free &= ~self.walls.held & ~slide
        vert = foam.is_vertex & free
        inner = ~foam.is_vertex & free
        if self.case in ("film", "ends") or (self.case == "plain" and self.walls is not None):
            # (with walls at E_hat = 0 too: the rest state whose points all balance in full,
            # the dynamics' (ode.rhs moves them along their chords there) and the one whose
            # walls take the bulk's stress; docs/physics.md, "Walls at Ê = 0")
            two_d = vert | inner
            normal = np.zeros(P, bool)
        else:
            two_d = vert
            normal = inner
        self.pinned = -1
        if self.tiles and not foam.fixed.any() and not normal.any() and two_d.any():
            # every point moves in 2D: translation is an exact null mode; pin one vertex (at
            # equilibrium its force is minus the sum of all others', i.e. zero)
            cand = np.nonzero(vert)[0]
            self.pinned = int(cand[0] if len(cand) else np.nonzero(two_d)[0][0])
        self.two_d = np.nonzero(two_d)[0]  # points whose force is a 2-vector
        moving = two_d.copy()
        if self.pinned >= 0:
            moving[self.pinned] = False
        self.move2 = np.nonzero(moving)[0]
        self.normal = np.nonzero(normal)[0]
        # interior points: the segment arriving (prev) and leaving (next)
        seg_in = np.full(P, -1, np.int64)
        seg_out = np.full(P, -1, np.int64)
        seg_in[self.b] = np.arange(S)
        seg_out[self.a] = np.arange(S)
        self.n_in = seg_in[self.normal]
        self.n_out = seg_out[self.normal]
        self.n_prev = self.a[self.n_in]  # (N,) the neighbours of the normal-only points
        self.n_next = self.b[self.n_out]
        k = len(self.move2)
        self.slide = np.nonzero(slide)[0]  # (k,) points moving along a wall (its tangent)
        nn = len(self.normal)
        self.n_dof = 2 * k + nn + len(self.slide)
        # (P, 2) DOF index of each point's two basis vectors (-1: none)
        self.dof = np.full((P, 2), -1, np.int64)
        self.dof[self.move2, 0] = np.arange(0, 2 * k, 2)
        self.dof[self.move2, 1] = np.arange(1, 2 * k, 2)
        self.dof[self.normal, 0] = 2 * k + np.arange(nn)
        self.dof[self.slide, 0] = 2 * k + nn + np.arange(len(self.slide))
        # the segments whose pushes enter the reduced system: a wall chord's push at its
        # sliding ends is normal to the curve (its part along it the arc's derivative
        # cancels), and it has none at its held points, so it enters none of the area
        # gradients, the area Hessian or the steps' area changes
        self.area_left, self.area_right = self.left, self.right
        if self.walls is not None:
            self.area_left = np.where(self.walls.seg_wall, -1, self.left)
            self.area_right = np.where(self.walls.seg_wall, -1, self.right)

    def _components(self, foam, settings, seg_film) -> None:
        """Exchange components: films joined through vertices where Eq. 5 exchanges mass
        ("uniform"), or ("ends") segments joined there, a film's end segments to the
        vertex at each end, so that a segment inside a film is a component of its own."""
        F = foam.n_films
        v0, v1 = foam.film_vertices()
        ends_v = np.concatenate([v0, v1])
        ends_f = np.concatenate([np.arange(F), np.arange(F)])
        if self.case == "ends":  # (nodes: segments, the first and last of each film)
            F = self.S
            ends_f = np.concatenate([foam.film_start[:-1], foam.film_start[1:] - 1])
        count = np.bincount(ends_v, minlength=foam.n_points)
        ok = count[ends_v] >= 2
        if settings.exchange == "cyclic":
            ok &= (count[ends_v] == 3) & ~foam.fixed[ends_v]
        if self.case == "ends":  # (Eq. 5 acts at vertices only: a closed film's own
            ok &= foam.is_vertex[ends_v]  # junction is an interior point of it)
        if foam.constraints is not None:
            # a wall piece exchanges with nothing (walls.py): each its own component, of
            # tension 0 (its energy and stiffness are zero)
            ok &= np.concatenate([foam.constraints.film_con] * 2) < 0
        # bipartite film-vertex graph: films 0..F-1, vertices F..F+P-1
        rows = ends_f[ok]
        cols = F + ends_v[ok]
        n = F + foam.n_points
        import scipy.sparse as sp  # (scipy where it is used: TYPE_CHECKING above)
        from scipy.sparse.csgraph import connected_components

        g = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
        _, label = connected_components(g, directed=False)
        _, comp_f = np.unique(label[:F], return_inverse=True)
        # (S,) component of each segment
        self.comp = comp_f if self.case == "ends" else comp_f[seg_film]
        self.n_comp = int(comp_f.max()) + 1 if F else 0
        self.comp_mass = np.bincount(self.comp, weights=foam.seg_mass, minlength=self.n_comp)
        g0 = self.gamma0
        lo = np.full(self.n_comp, np.inf)
        hi = np.full(self.n_comp, -np.inf)
        np.minimum.at(lo, self.comp, g0)
        np.maximum.at(hi, self.comp, g0)
        if np.any(hi != lo):
            self.reason = (
                "non-uniform film tensions with E_hat > 0 and D_m > 0: the rest state of "
                "vertex exchange is not the minimum of one free energy here"
            )
        self.comp_g0 = lo
        # the components with a tension (not wall pieces): the uniform block's unknowns
        self.comp_live = np.flatnonzero(lo > 0)
        self.comp_index = np.full(self.n_comp, -1, np.int64)
        self.comp_index[self.comp_live] = np.arange(len(self.comp_live))

    # ---------------------------------------------------------------- geometry
    def seg(self, pos):
        """(S, 2) segment vectors and (S,) lengths."""
        d = pos[self.b] - pos[self.a]
        if self.wrap_shift is not None:
            d = d + self.wrap_shift
        return d, np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)

    def areas(self, pos, d=None) -> np.ndarray:
        """(B,) the bubble areas: their chords', and with walls each wall chord's arc."""
        if not self.B:
            return np.zeros(0)
        f = self.foam
        out = primitives.bubble_areas(
            pos,
            self.a,
            self.b,
            f.seg_wrap,
            self.periods,
            f.film_start,
            f.bubble_start,
            f.bubble_film,
            f.bubble_sign,
        )
        if self.walls is not None:
            if d is None:
                d, _ = self.seg(pos)
            self.walls.add_arcs(pos, self.a, self.b, d, self.left, self.right, out)
        return out

    # ---------------------------------------------------------------- film energy
    def tension(self, length):
        """(S,) dF/dl: the segment tensions, (S,) d2F/dl2 and the (C,) component lengths."""
        if self.case == "plain":
            return self.gamma0, np.zeros(self.S), None
        sigma = 0.0 if self.sigma is None else self.sigma  # (wall pieces' own tensions)
        if self.case == "film":
            g = laws.tension.py_func(self.gamma0, self.E, np.log(self.mass / length))
            return g + sigma, laws.film_stiffness.py_func(self.gamma0, self.E, length), None
        L = np.bincount(self.comp, weights=length, minlength=self.n_comp)
        gc = laws.tension.py_func(self.comp_g0, self.E, np.log(self.comp_mass / L))
        return gc[self.comp] + sigma, np.zeros(self.S), L

    def film_energy(self, length) -> float:
        """W: the film free energy."""
        E = self.E
        if self.case == "plain":
            return float(np.sum(self.gamma0 * length))
        walls = 0.0 if self.sigma is None else float(np.sum(self.sigma * length))
        if self.case == "film":
            w = np.sum(laws.film_free_energy.py_func(self.gamma0, E, self.mass, length))
            return float(w) + walls
        L = np.bincount(self.comp, weights=length, minlength=self.n_comp)
        w = np.sum(laws.film_free_energy.py_func(self.comp_g0, E, self.comp_mass, L))
        return float(w) + walls

    def film_energy_change(self, d0, l0, d1, l1) -> float:
        """W(new) - W(old), summed term by term so that it is accurate near a minimum."""
        dl = np.sum((d1 - d0) * (d1 + d0), axis=1) / (l1 + l0)
        E = self.E
        if self.case == "plain":
            return float(np.sum(self.gamma0 * dl))
        walls = 0.0 if self.sigma is None else float(np.sum(self.sigma * dl))
        if self.case == "film":
            change = laws.film_free_energy_change.py_func
            return float(np.sum(change(self.gamma0, E, self.mass, l0, l1, dl))) + walls
        L0 = np.bincount(self.comp, weights=l0, minlength=self.n_comp)
        dL = np.bincount(self.comp, weights=dl, minlength=self.n_comp)
        change = laws.film_free_energy_change.py_func
        return float(np.sum(change(self.comp_g0, E, self.comp_mass, L0, L0 + dL, dL))) + walls

    # ---------------------------------------------------------------- derivatives
    def across(self, w) -> np.ndarray:
        """(S,) per segment: the bubble value ``w`` (B,) on its left minus the one on its
        right (0 for a side with no bubble)."""
        wl = np.where(self.left >= 0, w[np.maximum(self.left, 0)], 0.0)
        wr = np.where(self.right >= 0, w[np.maximum(self.right, 0)], 0.0)
        return wl - wr

    def gradient(self, d, length, gam) -> np.ndarray:
        """(P, 2) gradient of W."""
        P = self.P
        tx = gam * d[:, 0] / length
        ty = gam * d[:, 1] / length
        g = np.empty((P, 2))
        g[:, 0] = np.bincount(self.b, tx, P) - np.bincount(self.a, tx, P)
        g[:, 1] = np.bincount(self.b, ty, P) - np.bincount(self.a, ty, P)
        return g

    # the full-space references (tests; froth.kernel.minimize_reference)
    area_jacobian = minimize_reference.area_jacobian
    length_gradients = minimize_reference.length_gradients
    hessian = minimize_reference.hessian
    hessian_r_numpy = minimize_reference.hessian_r_numpy

    def basis(self, d, frame=None) -> tuple[np.ndarray, np.ndarray]:
        """(P, 2, 2) basis vectors of every point's DOFs (basis[p, k] belongs to DOF
        dof[p, k]; zero where there is none) and the (N, 2) unit normals of the normal-only
        points, perpendicular to their chord p_next - p_prev (re-taken at every state);
        ``frame``: the walls' (t, n, kappa) at the sliding points (their basis is t)."""
        c = d[self.n_in] + d[self.n_out]
        cl = np.hypot(c[:, 0], c[:, 1])
        nrm = np.stack([-c[:, 1] / cl, c[:, 0] / cl], axis=1)
        basis = np.zeros((self.P, 2, 2))
        basis[self.move2, 0, 0] = 1.0
        basis[self.move2, 1, 1] = 1.0
        basis[self.normal, 0] = nrm
        if frame is not None:
            basis[self.slide, 0] = frame[0]
        return basis, nrm

    def reduce(self, basis, v) -> np.ndarray:
        """(n,) DOF components of a (P, 2) field (a gradient)."""
        out = np.zeros(self.n_dof)
        for k in (0, 1):
            m = self.dof[:, k] >= 0
            out[self.dof[m, k]] = np.sum(basis[m, k] * v[m], axis=1)
        return out

    def expand(self, basis, x) -> np.ndarray:
        """(P, 2) point displacements of a (n,) DOF vector."""
        out = np.zeros((self.P, 2))
        for k in (0, 1):
            m = self.dof[:, k] >= 0
            out[m] += basis[m, k] * x[self.dof[m, k], None]
        return out

    def area_force(self, d, w, basis=None) -> np.ndarray:
        """(P, 2) sum_b w_b grad A_b (the kernel's pressure force for w = P). With walls
        (``basis`` given), a wall chord's push at a sliding end is along the curve's normal
        only (``NewtonWalls.wall_push``)."""
        c = 0.5 * self.across(w)
        wall = None
        if self.walls is not None and basis is not None:
            wall = self.walls.wall_push(self.a, self.b, d, c, self.P, basis[self.slide, 0])
            c = np.where(self.walls.seg_wall, 0.0, c)
        fx, fy = c * d[:, 1], -c * d[:, 0]
        P = self.P
        out = np.empty((P, 2))
        out[:, 0] = np.bincount(self.a, fx, P) + np.bincount(self.b, fx, P)
        out[:, 1] = np.bincount(self.a, fy, P) + np.bincount(self.b, fy, P)
        return out if wall is None else out + wall

    def wall_part(self, st) -> np.ndarray:
        """(k,) the wall chords' pushes . n at the sliding points (in st.g): the part of
        the gradient that the curvature term of a sliding DOF leaves out."""
        if not len(self.slide) or not self.B:
            return np.zeros(len(self.slide))
        c = 0.5 * self.across(st.area_w)
        push = self.walls.wall_push(self.a, self.b, st.d, c, self.P, st.frame[0])
        return np.sum(push[self.slide] * st.frame[1], axis=1)

    def slide_curvature(self, st) -> np.ndarray:
        """(k,) the second-order term of each sliding DOF: moved s along t and back onto
        its curve, a point goes to x + s t - kappa s^2 n / 2, so the merit's curvature along
        the curve is t^T H t - kappa (g . n), g the gradient less the wall chords' pushes
        (whose normal part's own turn with n cancels it, docs/equilibrium.md)."""
        if not len(self.slide):
            return np.zeros(0)
        gn = np.sum(st.g[self.slide] * st.frame[1], axis=1) - self.wall_part(st)
        if self.pot is not None:  # (E1's own curvature along t: its kappa term is in gn)
            return -st.frame[2] * gn + self.pot.potential_curvature(st.pos, st.frame[0])
        return -st.frame[2] * gn

    def area_dot(self, d, step) -> np.ndarray:
        """(B,) grad A_b . step for a (P, 2) displacement."""
        h = 0.5 * (
            d[:, 1] * (step[self.a, 0] + step[self.b, 0])
            - d[:, 0] * (step[self.a, 1] + step[self.b, 1])
        )
        out = np.zeros(self.B)
        m = self.area_left >= 0
        out += np.bincount(self.area_left[m], h[m], self.B)
        m = self.area_right >= 0
        out -= np.bincount(self.area_right[m], h[m], self.B)
        return out

    def _end_coo(self, basis, vec_a, vec_b, col):
        """COO triplets of a (n, k) matrix with per-segment vectors at each end: entry
        (dof of end e, col[s]) = basis . vec_e[s] (col[s] < 0: no entry)."""
        return end_coo(self.a, self.b, self.dof, basis, vec_a, vec_b, col)

    def area_jacobian_r(self, basis, d):
        """COO (rows, cols, vals) of the (n, B) reduced area Jacobian."""
        h = 0.5 * np.stack([d[:, 1], -d[:, 0]], axis=1)
        r1, c1, v1 = self._end_coo(basis, h, h, self.area_left)
        r2, c2, v2 = self._end_coo(basis, h, h, self.area_right)
        return np.concatenate([r1, r2]), np.concatenate([c1, c2]), np.concatenate([v1, -v2])

    def length_gradients_r(self, basis, d, length):
        """COO of the (n, C) reduced gradients of the components' total lengths."""
        u = d / length[:, None]
        return self._end_coo(basis, -u, u, self.comp_index[self.comp])

    def hessian_r(self, basis, d, length, gam, f2, area_w):
        """COO of the (n, n) reduced Hessian B^T H B (see ``hessian``): the numba assembly,
        equal to ``hessian_r_numpy`` (tested)."""
        w = np.zeros(self.S)
        if area_w is not None and len(area_w):
            w = 0.5 * self.across(area_w)
            if self.walls is not None:
                w[self.walls.seg_wall] = 0.0
        return hessian_coo(self.a, self.b, self.dof, basis, d, length, gam, f2, w)

    def basis_correction(self, basis, nrm, d, g):
        """COO of d(n_p . g_p)/dx through the normal's rotation: the normal-only rows of the
        residual Jacobian beyond B^T H B (non-symmetric; zero when the films are straight)."""
        c = d[self.n_in] + d[self.n_out]
        cl = np.hypot(c[:, 0], c[:, 1])
        gp = g[self.normal]
        coef = (gp[:, 0] * c[:, 0] + gp[:, 1] * c[:, 1]) / cl**2  # (g . t) / |c|
        r = self.dof[self.normal, 0]
        rows, cols, vals = [], [], []
        for q, sgn in ((self.n_next, -1.0), (self.n_prev, 1.0)):
            for k in (0, 1):
                cq = self.dof[q, k]
                m = cq >= 0
                rows.append(r[m])
                cols.append(cq[m])
                vals.append(sgn * coef[m] * np.sum(nrm[m] * basis[q[m], k], axis=1))
        return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)

    def quadratic(self, st, step) -> float:
        """step^T H step for a (P, 2) displacement: the symmetric model's curvature."""
        dd = step[self.b] - step[self.a]
        ux, uy = st.d[:, 0] / st.l, st.d[:, 1] / st.l
        along = dd[:, 0] * ux + dd[:, 1] * uy
        q = float(np.sum(st.gam * (np.sum(dd * dd, axis=1) - along**2) / st.l + st.f2 * along**2))
        if self.B:
            cross = step[self.a, 0] * step[self.b, 1] - step[self.a, 1] * step[self.b, 0]
            if self.walls is not None:
                cross[self.walls.seg_wall] = 0.0
            q += float(np.sum(self.across(st.area_w) * cross))
            if self.pressure == "gas":
                q += float(
                    np.sum(
                        laws.gas_stiffness.py_func(self.gas_c, st.A)
                        * self.area_dot(st.d, step) ** 2
                    )
                )
        if self.case in ("uniform", "ends"):
            dL = np.bincount(self.comp, along, self.n_comp)
            q += float(np.sum(laws.film_stiffness.py_func(self.comp_g0, self.E, st.L) * dL**2))
        if len(self.slide):
            s = np.sum(step[self.slide] * st.frame[0], axis=1)
            q += float(np.sum(st.slide_k * s * s))
        return q

    def residual(self, force, nrm, tangent=None) -> float:
        """Max over the free points of |force| (2D points), |force . n| (normal-only) or
        |force . t| (sliding along a wall, ``tangent`` (k, 2))."""
        r = 0.0
        if len(self.two_d):
            f = force[self.two_d]
            r = float(np.max(np.hypot(f[:, 0], f[:, 1])))
        if len(self.normal):
            f = force[self.normal]
            r = max(r, float(np.max(np.abs(f[:, 0] * nrm[:, 0] + f[:, 1] * nrm[:, 1]))))
        if len(self.slide) and tangent is not None:
            f = force[self.slide]
            r = max(r, float(np.max(np.abs(np.sum(f * tangent, axis=1)))))
        return r


def _gram_solve(Jc, rhs):
    """Solve (Jc^T Jc) x = rhs for the (B', B') Gram matrix of the reduced area gradients:
    dense LAPACK up to 128 bubbles (0.2 ms at 100), SuperLU above (1.1 ms at 320 bubbles,
    where LAPACK took 4 ms at best and ~200 ms when its threads met a loaded machine)."""
    G = Jc.T @ Jc
    if G.shape[0] <= 128:
        return np.linalg.solve(G.toarray(), rhs)
    from scipy.sparse.linalg import splu

    return splu(G.tocsc(), permc_spec="MMD_AT_PLUS_A").solve(rhs)


class _State:
    """Derived quantities at one configuration."""

    def __init__(self, model: _Model, pos: np.ndarray):
        self.pos = pos
        self.d, self.l = model.seg(pos)
        self.A = model.areas(pos, self.d)
        self.gam, self.f2, self.L = model.tension(self.l)
        self.gW = model.gradient(self.d, self.l, self.gam)
        if model.pot is not None:  # (the constraints' energies: grad E1 at sliding points)
            self.gW = self.gW + model.pot.potential_gradient(pos)
        # the sliding points' (t, n, kappa) on their walls, and their curvature terms
        self.frame = model.walls.frame(pos) if model.walls is not None else None
        self.slide_k = np.zeros(len(model.slide))
        self.basis, self.nrm = model.basis(self.d, self.frame)
        self.lam = np.zeros(model.B)  # pressures (gas) or multipliers (exact)
        self.area_w = np.zeros(model.B)  # weights of the area Hessians
        self.g = self.gW  # gradient of the merit (gas) or of the Lagrangian (exact)
        self.gr = model.reduce(self.basis, self.gW)  # (n,) reduced gradient of W
        self.Jr = None  # (n, B) reduced area Jacobian (exact pressure)


def _jr(model: _Model, basis, d) -> sp.csc_matrix:
    r, c, v = model.area_jacobian_r(basis, d)
    import scipy.sparse as sp

    return sp.csc_matrix((v, (r, c)), shape=(model.n_dof, model.B))


def _multipliers(model: _Model, st: _State) -> None:
    """Fill st.lam, st.g, st.area_w: gas pressures, or least-squares Lagrange multipliers
    (the pressures that best balance the film forces on the free DOFs)."""
    if model.pressure == "gas":
        st.lam = laws.gas_pressure.py_func(model.gas_c, st.A)
        st.area_w = model.p_out - st.lam
        st.g = st.gW + model.area_force(st.d, st.area_w, st.basis)
        st.slide_k = model.slide_curvature(st)
        return
    if model.pressure != "exact":
        if model.pot is not None:  # (no pressures: the sliding DOFs' curvatures alone)
            st.slide_k = model.slide_curvature(st)
        return
    nc, con = model.n_con, model.con
    st.Jr = _jr(model, st.basis, st.d)
    lam = np.zeros(model.B)
    if nc and model.n_dof:
        Jc = st.Jr[:, con]
        lam[con] = _gram_solve(Jc, Jc.T @ st.gr)
    if model.fills and not model.any_free:
        lam -= lam.mean()  # the gauge of the kernel's exact pressures (mean zero)
    st.lam = lam
    st.area_w = -lam
    st.g = st.gW - model.area_force(st.d, lam, st.basis)
    st.slide_k = model.slide_curvature(st)


def _project(model: _Model, pos: np.ndarray, basis):
    """Exact pressure: move ``pos`` along the DOFs (basis fixed) onto the area constraints by
    min-norm Newton steps. Returns (pos, worst relative area error)."""
    con = model.con
    worst = math.inf
    for _ in range(12):
        A = model.areas(pos)
        err = model.target - A
        new = float(np.max(np.abs(err) / model.rel_target))  # (free bubbles: no error)
        if new < AREA_RTOL or (new >= 0.5 * worst and new < 1e-12):
            return pos, new
        if not np.all(A > 0):
            return pos, math.inf
        worst = new
        d, _ = model.seg(pos)
        Jc = _jr(model, basis, d)[:, con]
        c = _gram_solve(Jc, err[con])
        pos = pos + model.expand(basis, Jc @ c)
        if model.walls is not None:
            model.walls.snap(pos)  # (the sliding points back on their curves)
    A = model.areas(pos)
    return pos, float(np.max(np.abs(model.target - A) / model.rel_target))


def _merit_change(model: _Model, old: _State, new: _State) -> float:
    dW = model.film_energy_change(old.d, old.l, new.d, new.l)
    if model.pot is not None:  # (the constraints' energies)
        dW += model.pot.potential(new.pos) - model.pot.potential(old.pos)
    if model.pressure == "gas":
        dA = new.A - old.A
        dW += float(-np.sum(model.gas_c * np.log1p(dA / old.A)) + model.p_out * np.sum(dA))
    return dW


class _System:
    """The Newton system at one state, assembled once (COO) and solved for several dampings.

    Unknowns: the (n,) DOF step, then (gas) B auxiliaries y = D J^T dx with D = C_b / A_b^2,
    or (exact) minus the new multipliers, then (D_m > 0) one auxiliary per exchange component
    for the rank-one F'' (dL)^2 term — so that every block stays sparse. The DOF block is the
    reduced Hessian plus the normal-rotation correction (the exact Jacobian of the residual)."""

    def __init__(self, model: _Model, st: _State):
        n = model.n_dof
        self.n = n
        r, c, v = model.hessian_r(
            st.basis, st.d, st.l, st.gam, st.f2, st.area_w if model.B else None
        )
        diag = r == c
        self.scale = float(np.sum(np.abs(v[diag])) / max(n, 1)) or 1.0
        rows, cols, vals = [r], [c], [v]
        if len(model.normal):
            r, c, v = model.basis_correction(st.basis, st.nrm, st.d, st.g)
            rows.append(r)
            cols.append(c)
            vals.append(v)
        if len(model.slide):  # the walls' curvature along each sliding DOF
            r = model.dof[model.slide, 0]
            rows.append(r)
            cols.append(r)
            vals.append(st.slide_k)
        # gas: Newton on the merit W + E_gas; exact: the KKT form takes the gradient of W
        self.g = model.reduce(st.basis, st.g) if model.pressure == "gas" else st.gr
        rhs = [-self.g]
        off = n

        def block(rr, cc, vv, dvals):
            nonlocal off
            k = len(dvals)
            rows.extend([rr, cc + off, off + np.arange(k)])
            cols.extend([cc + off, rr, off + np.arange(k)])
            vals.extend([vv, vv, dvals])
            off += k

        if model.pressure == "gas":
            rr, cc, vv = model.area_jacobian_r(st.basis, st.d)
            held = model.gas_c > 0.0  # (a free bubble's C_b = 0 adds no stiffness: no block)
            if np.all(held):
                block(rr, cc, vv, -(st.A**2) / model.gas_c)
            else:
                m = held[cc]
                index = np.cumsum(held) - 1
                block(rr[m], index[cc[m]], vv[m], -(st.A[held] ** 2) / model.gas_c[held])
            rhs.append(np.zeros(int(np.sum(held))))
        elif model.pressure == "exact" and model.n_con:
            rr, cc, vv = model.area_jacobian_r(st.basis, st.d)
            index = np.full(model.B, -1)
            index[model.con] = np.arange(model.n_con)
            m = index[cc] >= 0
            block(rr[m], index[cc[m]], vv[m], np.zeros(model.n_con))
            rhs.append(model.target[model.con] - st.A[model.con])
        if model.case in ("uniform", "ends"):
            rr, cc, vv = model.length_gradients_r(st.basis, st.d, st.l)
            live = model.comp_live  # (wall pieces: tension 0, no stiffness, no unknown)
            # (-1 / laws.film_stiffness, formed as L / (gamma0 E): the component compliance)
            block(rr, cc, vv, -st.L[live] / (model.comp_g0[live] * model.E))
            rhs.append(np.zeros(len(live)))
        self.size = off
        self.rows = np.concatenate(rows)
        self.cols = np.concatenate(cols)
        self.vals = np.concatenate(vals)
        self.rhs = np.concatenate(rhs)
        # the undamped matrix in CSC once, with explicit diagonal entries on the DOF block so
        # that every damping only adds to them (no re-sorting per solve)
        diag = np.arange(n)
        import scipy.sparse as sp

        K = sp.coo_matrix(
            (
                np.concatenate([self.vals, np.zeros(n)]),
                (np.concatenate([self.rows, diag]), np.concatenate([self.cols, diag])),
            ),
            shape=(off, off),
        ).tocsc()
        K.sum_duplicates()
        col = np.repeat(np.arange(off), np.diff(K.indptr))
        self.dpos = np.nonzero((K.indices == col) & (col < n))[0]
        assert len(self.dpos) == n
        self.K = K

    def solve(self, mu: float):
        """(n,) the step for damping mu (x the mean stiffness), or None."""
        n = self.n
        data = self.K.data.copy()
        data[self.dpos] += mu * self.scale
        import scipy.sparse as sp
        from scipy.sparse.linalg import splu

        K = sp.csc_matrix((data, self.K.indices, self.K.indptr), shape=self.K.shape)
        try:
            sol = splu(K, **LU_OPTIONS).solve(self.rhs)
        except RuntimeError:
            return None
        if not np.all(np.isfinite(sol)):
            return None
        return sol[:n]


def _finish(model: _Model, foam: Foam, st: _State, status, it, reason="") -> dict:
    if model.case in ("uniform", "ends") and status != UNSUPPORTED:
        # one concentration per exchange component: m_s = (M_c / L_c) l_s, the total exact
        # (the last segment of each takes the rest; one alone keeps its mass)
        m = model.comp_mass[model.comp] / st.L[model.comp] * st.l
        many = range(model.n_comp)
        if model.case == "ends":
            size = np.bincount(model.comp, minlength=model.n_comp)
            alone = size[model.comp] == 1
            m[alone] = model.mass[alone]
            many = np.flatnonzero(size > 1)
        for c in many:
            idx = np.nonzero(model.comp == c)[0]
            m[idx[-1]] = model.comp_mass[c] - np.sum(m[idx[:-1]])
        foam.seg_mass[:] = m
    force = -st.g
    tangent = st.frame[0] if st.frame is not None else None
    out = {
        "status": status,
        "residual": (
            model.residual(force, st.nrm, tangent) if model.n_dof or len(model.two_d) else 0.0
        ),
        "iterations": it,
        "energy": model.film_energy(st.l)
        + (model.pot.potential(st.pos) if model.pot is not None else 0.0),
        "pressures": st.lam.copy(),
        "reason": reason,
        "case": model.case,
        "pressure": model.pressure,
        "dofs": model.n_dof,
    }
    if model.walls is not None:
        # the constraints' multipliers: the force on each wall ((C, 2), docs/scenes.md)
        # (gas: the outside's pressure is C_w / A_av, in a channel too, where the merit
        # has none; exact: the multipliers are the pressures above the outside's)
        p_out = 0.0
        held = foam.target_area > 0.0
        if model.pressure == "gas" and model.B and np.any(held):
            p_out = float(np.mean(model.gas_c[held] / model.target[held]))
        out["wall_forces"] = model.walls.forces(
            st.pos, model.a, model.b, st.d, st.l, st.gam, model.left, model.right, st.lam, p_out
        )
    return out


def equilibrate(
    foam: Foam,
    settings: Settings,
    tol: float,
    *,
    max_iter: int = 200,
    interrupt=None,
    blocked=(),
    defer_remesh: bool = False,
) -> dict:
    """Move the foam to mechanical equilibrium with its current connectivity.

    Minimises the film free energy W (with E_hat = 0: sum gamma0 l; E_hat > 0, D_m = 0: each
    segment keeps its mass, sum F(l; m); D_m > 0: one tension per exchange component, F(L; M))
    plus, for ``pressure gas``, -sum_b C_b ln A_b (+ p_out sum A_b on an open plane), or, for
    ``pressure exact``, subject to A_b = target_area[b]. Free vertices move in 2D; interior
    points in 2D when each segment keeps its mass or walls bound a foam at E_hat = 0
    (docs/physics.md, "Walls at Ê = 0"), otherwise only along their normal. Damped
    (Levenberg-Marquardt) Newton with a sparse Hessian; see docs/equilibrium.md.

    foam.pos (P, 2) is updated in place to every accepted iterate (and foam.seg_mass (S,) to one
    concentration per component when D_m > 0). ``tol``: the force residual to reach, in units of
    gamma_eq. ``blocked``: films whose T1 was refused (they may stay shorter than l_min).
    ``defer_remesh``: mid-solve, stop only for a T1 (or a segment far outside the bounds),
    leaving splits and merges to the caller after convergence (fewer, larger solves).
    ``interrupt``: a threading.Event; when set, FrothInterrupted is raised with the foam at the
    last accepted iterate.

    Returns {"status": "converged" | "topology" | "stalled" | "unsupported", "residual": max
    force on a free DOF (gamma_eq), "iterations", "energy": W, "pressures": (B,) gas pressures or
    Lagrange multipliers (mean zero on a torus or in a closed box), "reason": str, "case",
    "pressure", "dofs"}, and with walls "wall_forces": (C, 2) the force on each constraint,
    its multipliers (``NewtonWalls.forces``). A point on one wall moves along it (one DOF, put
    back on the curve after each update); corners, wall pieces' interior points and walls
    without slip hold theirs.
    """
    model = _Model(foam, settings, blocked)
    pos = foam.pos.astype(float).copy()
    st = _State(model, pos)
    if model.reason:
        return _finish(model, foam, st, UNSUPPORTED, 0, model.reason)
    if model.case == "plain" and model.walls is not None:
        # (a point's place along its film is a gauge here whose force is second order in the
        # film's turn: the films respaced to the rest state's equal spacing first, so that
        # Newton is not left to find it along its softest modes; newton_gauge)
        films = newton_gauge.films_to_space(model, pos)
        if len(films):
            pos = newton_gauge.equidistribute(model, pos, films)
            foam.pos[:] = pos
            st = _State(model, pos)
    if model.pressure == "exact" and model.n_dof:
        pos, err = _project(model, pos, st.basis)
        if not err < 1e-12:
            return _finish(model, foam, st, STALLED, 0, "could not reach the target areas")
        foam.pos[:] = pos
        st = _State(model, pos)
    _multipliers(model, st)
    if _topology_needed(st.l, model.single, model.l_min, model.l_max, model.l_curve):
        return _finish(model, foam, st, TOPOLOGY, 0)
    if model.n_dof == 0:
        return _finish(model, foam, st, CONVERGED, 0)
    res = model.residual(-st.g, st.nrm, st.frame[0] if st.frame is not None else None)
    mu = MU_FLOOR
    max_move = MAX_MOVE * model.l_min
    it = 0
    while it < max_iter:
        if interrupt is not None and interrupt.is_set():
            _finish(model, foam, st, STALLED, it)
            raise FrothInterrupted(
                f"interrupted after {it} Newton iterations (residual {res:.3g}); the foam is at "
                "the last accepted iterate"
            )
        system = _System(model, st)
        # rounding of the merit change: relative to the film energy's terms (sum gamma0 l, not
        # W, which is ~0 when E_hat = 1) and to the gas terms C_b (dA/A is rounded to ~1e-15)
        noise = NOISE * float(np.sum(model.gamma0 * st.l)) + NOISE_GAS * float(np.sum(model.gas_c))
        rejects = 0
        fits = 0
        while True:
            dx = system.solve(mu)
            ok = dx is not None
            if ok:
                step = model.expand(st.basis, dx)
                big = float(np.max(np.hypot(step[:, 0], step[:, 1])))
                if big > max_move and fits < MAX_FIT:
                    # too long for the trust radius: damp (LM shortens and turns the step
                    # toward steepest descent, away from soft modes) rather than scale
                    fits += 1
                    mu = max(mu * 10.0, MU_REJECT)
                    continue
                if big > max_move:
                    step *= max_move / big
                gm = st.gW if model.pressure == "exact" else st.g
                pred = float(np.sum(gm * step)) + 0.5 * model.quadratic(st, step)
                ok = pred < 0 or abs(pred) <= noise
            if ok:
                trial = pos + step
                if model.walls is not None:
                    model.walls.snap(trial)  # (moved along t: back onto the curves)
                if model.pressure == "exact":
                    trial, err = _project(model, trial, st.basis)
                    ok = err < 1e-12
            if ok:
                new = _State(model, trial)
                ok = bool(np.all(np.sum(new.d * st.d, axis=1) > 0) and np.all(new.l > 0))
                if ok and model.B:
                    ok = bool(np.all(new.A > 0))
            if ok:
                _multipliers(model, new)
                new_res = model.residual(
                    -new.g, new.nrm, new.frame[0] if new.frame is not None else None
                )
                change = _merit_change(model, st, new)
                if abs(pred) > noise:
                    # sufficient decrease against the model (a trust-region ratio test)
                    ratio = change / pred
                    ok = ratio > 1e-4
                else:
                    # below rounding the energy cannot judge: the residual must not grow
                    ratio = 1.0
                    ok = change <= noise and (new_res < res or new_res < tol)
            if ok:
                break
            rejects += 1
            mu = max(mu * 10.0, MU_REJECT)
            if rejects >= MAX_REJECT or mu > MU_CEIL:
                if res < tol:  # already converged: no step can do better than rounding
                    return _finish(model, foam, st, CONVERGED, it)
                return _finish(
                    model,
                    foam,
                    st,
                    STALLED,
                    it,
                    f"no step decreased the energy after {rejects} tries (damping {mu:.3g})",
                )
        it += 1
        pos, st, res = trial, new, new_res
        foam.pos[:] = pos
        if ratio > 0.75 and big <= 0.5 * max_move:
            mu = max(mu * 0.1, MU_FLOOR)  # a good model and a step well inside the radius
        elif ratio < 0.25:
            mu = mu * 4.0
        if defer_remesh:
            stop = _swap_needed(st.l, model.single, model.l_min, model.l_max)
        else:
            stop = _topology_needed(st.l, model.single, model.l_min, model.l_max, model.l_curve)
        if stop:
            return _finish(model, foam, st, TOPOLOGY, it)
        if res < tol:
            return _finish(model, foam, st, CONVERGED, it)
    return _finish(model, foam, st, STALLED, it, f"max_iter = {max_iter} reached")
