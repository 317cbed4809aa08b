"""One protocol run: ``Run`` holds a relax's, shear's or oscillation's state (``RunState``), the
per-segment arrays derived from the foam (rebuilt after topology changes), the mesh upkeep
between kernel calls (remeshes, T1s, T2s), the record rows, the summary, and drives the
kernels through its two integrators' parts (froth.kernel.run_rkc, froth.kernel.run_explicit).
``state_row`` is the record row of a foam outside the kernels.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from froth.errors import FrothError, FrothInterrupted, StabilityError
from froth.kernel import (
    arc_ends,
    mobility,
    modes,
    rkc,
    step,
    t2,
    topology,
    walls,
)
from froth.kernel.limits import (
    CURVE_FACTOR,
    d_m,
    gas_constants,
    stability_limits,
)
from froth.kernel.progress import Progress
from froth.kernel.run_explicit import ExplicitDriver
from froth.kernel.run_rkc import RKC_LOCAL_FRACTION, RkcDriver
from froth.kernel.run_state import ROW_KEYS, RunState, state_of
from froth.kernel.settle import swap_short_films
from froth.kernel.step_choice import (
    blowup_hint,
    choose_dt,
    cycle_step,
    fixed_dt_warning,
    gas_implicit,
)
from froth.mesh import order
from froth.mesh.foam import Foam
from froth.mesh.geometry import (
    area_errors,
    bubble_areas,
    energy,
    film_lengths,
    free_bubbles,
    mean_area,
    seg_tensions,
    stress,
)
from froth.record import COLUMNS
from froth.settings import Settings

VERTEX_DRAG = {"paper": mobility.DRAG_PAPER, "consistent": mobility.DRAG_CONSISTENT}
RESAMPLE_CHECK = 10_000  # rows the RKC resampling writes between looks at the interrupt


def vertex_rings(foam: Foam) -> np.ndarray:
    """(V, 3) the end segments of every vertex with three films, counter-clockwise."""
    starts, ends = foam.film_start[:-1], foam.film_start[1:] - 1
    seg = np.concatenate([starts, ends])
    vert = np.concatenate([foam.seg_a[starts], foam.seg_b[ends]])
    d = foam.seg_vectors()[seg]
    d[len(starts) :] *= -1.0  # pointing away from the vertex
    angle = np.arctan2(d[:, 1], d[:, 0])
    order = np.lexsort((angle, vert))
    vert, seg = vert[order], seg[order]
    uniq, first, count = np.unique(vert, return_index=True, return_counts=True)
    keep = (count == 3) & ~foam.fixed[uniq]
    rows = first[keep][:, None] + np.arange(3)[None, :]
    return seg[rows].astype(np.int64) if len(rows) else np.zeros((0, 3), np.int64)


def state_row(foam: Foam, E_hat: float) -> dict:
    """The record row (COLUMNS, docs/contract.md's columns) of ``foam`` as it is now: the one
    builder of a row outside the kernel's loop (the Session, the paper scripts)."""
    st = stress(foam, E_hat)
    areas = bubble_areas(foam) if foam.n_bubbles else np.zeros(0)
    err = area_errors(foam, areas) if foam.n_bubbles else [0.0]
    values = {k: st[k] for k in ("sxy", "sxy_uniform", "sxx", "syy", "gamma_av")}
    values.update(
        t=float(foam.time),
        strain=float(foam.strain),
        t1=float(len(foam.t1_log)),
        energy=energy(foam, E_hat),
        area_error=float(np.max(err)),
        t2=float(len(foam.t2_log)),
    )
    return {k: float(values[k]) for k in COLUMNS}


class Run(RunState, Progress, ExplicitDriver, RkcDriver):
    """One protocol's run: its state (``RunState``, the checkpoint's schema), the per-segment
    arrays derived from the foam, rebuilt after topology changes, and the objects it is handed.

    ``checkpoint``: None, or a callable given the run at every chunk boundary of a
    time-stepped run (``snapshot()`` then captures everything needed to go on exactly;
    ``resume`` rebuilds the run from it)."""

    checkpoint = None

    def __init__(
        self, foam: Foam, settings: Settings, recorder, interrupt, label: str, frames=None
    ):
        RunState.__init__(self)
        self.foam = foam
        self.s = settings
        self.recorder = recorder
        self.frames = frames
        self.interrupt = interrupt
        if settings.l_max < 2.0 * settings.l_min:
            raise FrothError(
                f"l_max = {settings.l_max} must be at least twice l_min = {settings.l_min} "
                "(a split segment must not be too short)"
            )
        self._start: Foam | None = None  # (a kernel call's start: _check_inside_out)
        self.pressure_mode = modes.PRESSURE_NONE
        free = free_bubbles(foam)
        self.any_free = bool(np.any(free))
        if foam.n_bubbles:
            self.pressure_mode = (
                modes.PRESSURE_GAS if settings.pressure == "gas" else modes.PRESSURE_EXACT
            )
            if np.all(free):  # (no bubble holds gas or an area: every pressure is 0, C_b = 0)
                self.pressure_mode = modes.PRESSURE_GAS
            elif (
                self.pressure_mode == modes.PRESSURE_EXACT
                and self.any_free
                and foam.constraints is not None
            ):
                b = int(np.flatnonzero(free)[0])
                raise FrothError(
                    f"pressure exact with walls and free bubbles (bubble {b + 1} has no target "
                    "area) beside held ones is not built",
                    hint=f"set body[{b + 1}] target V for each free bubble, or set pressure "
                    "gas (a free bubble then holds no gas: pressure 0)",
                )
            if self.any_free and settings.diffusion > 0.0:
                b = int(np.flatnonzero(free)[0])
                raise FrothError(
                    f"diffusion {settings.diffusion:g} with free bubbles (bubble {b + 1} has "
                    "no target area): a free bubble holds no gas to exchange",
                    hint=f"set diffusion 0 (free bubbles coarsen by curvature alone), or set "
                    f"body[{b + 1}] target V for each free bubble",
                )
        if self.pressure_mode == modes.PRESSURE_EXACT and settings.vertex_drag == "consistent":
            raise FrothError(
                "vertex_drag consistent is built for the gas pressures (and foams without "
                "bubbles): the exact projection reads a vertex's mobility as a scalar",
                hint="set pressure gas, or set vertex_drag paper",
            )
        walls.check_scene(foam, settings, label)
        if self.pressure_mode == modes.PRESSURE_GAS and gas_implicit(settings):
            self.pressure_mode = modes.PRESSURE_GAS_IMPLICIT
        self.gas_c = gas_constants(foam, settings)
        # outside an open foam: the ambient pressure at which a bubble at its target area and
        # with straight films is at rest (P_b = C_w / A_av)
        self.p_out = settings.C_w / mean_area(foam) if foam.n_bubbles else 0.0
        if foam.n_bubbles and np.all(free):
            self.p_out = 0.0  # (no gas anywhere: the outside's pressure is the bubbles', 0)
        self.pressure = np.zeros(foam.n_bubbles)
        self.a_av = mean_area(foam) if foam.n_bubbles else 1.0
        self.box_area = (  # (a channel's box is not its foam: as the plane, the bubbles' area)
            foam.box_area
            if foam.periods is not None and foam.constraints is None
            else self.a_av * max(foam.n_bubbles, 1)
        )
        self.dm = d_m(foam, settings)
        # films longer than this always have an interior point (can curve)
        self.l_curve = CURVE_FACTOR * settings.l_min if settings.curved_films else math.inf
        self.blocked: set[int] = set()
        self.gained: set | None = None  # during an equilibrium: bubble pairs its T1s joined
        self.undo: set[int] = set()
        self.t1_new: list = []
        self.t2_start = len(foam.t2_log)
        self.splits = 0
        self.merges = 0
        self.steps = 0
        self.worst_area = 0.0
        self.osc_period = None  # an oscillation's period: it caps the step and the spacing
        self.label = label
        self.started = _time.perf_counter()
        self._bar = None
        self._prepare()

    # derived arrays ----------------------------------------------------------
    def _prepare(self) -> None:
        foam = self.foam
        order.keep_order(foam)  # the points back in film order after a remesh
        nseg = np.diff(foam.film_start)
        seg_film = np.repeat(np.arange(foam.n_films), nseg)
        self.seg_gamma0 = foam.film_tension[seg_film]
        self.seg_left = foam.film_left[seg_film]
        self.seg_right = foam.film_right[seg_film]
        single = (nseg == 1).astype(np.int8)  # (modes.SINGLE_NO or SINGLE_T1)
        for f in self.blocked:
            if f < len(single) and single[f]:
                single[f] = modes.SINGLE_BLOCKED
        # films ending at a fixed vertex never T1; next to a wall, those that cannot make a
        # wall T1 (froth.kernel.wall_t1) never do
        v0, v1 = foam.film_vertices()
        pinned = foam.fixed[v0] | foam.fixed[v1]
        single[(single == modes.SINGLE_T1) & pinned] = modes.SINGLE_BLOCKED
        single = topology.wall_t1_codes(foam, single)
        self.seg_single = single[seg_film]
        self.cons = walls.kernel_cons(foam, float(self.s.wall_drag))
        self.ring = (
            vertex_rings(foam) if self.s.exchange == "cyclic" else np.zeros((0, 3), np.int64)
        )
        if foam.periods is None:
            self.periods = np.zeros((2, 2))
        else:
            self.periods = foam.periods

    def _topology(self) -> bool:
        """Remesh and swap; True if anything changed."""
        foam, s = self.foam, self.s
        try:
            n_split, n_merge = topology.remesh(foam, s.l_min, s.l_max, self.l_curve)
        except StabilityError as err:  # (the foam blew up: the kernel call's start is dumped)
            err.foam = self._last_good() if err.foam is None else err.foam
            raise
        self.splits += n_split
        self.merges += n_merge
        changed = bool(n_split or n_merge)
        events, refused = swap_short_films(foam, s.l_min, self.blocked, self.gained, self.undo)
        self.t1_new.extend(events)
        changed = changed or bool(events) or refused
        # a film that grew past l_min is no longer blocked
        if self.blocked:
            keep = set()
            for f in self.blocked:
                if f < foam.n_films and foam.film_start[f + 1] - foam.film_start[f] == 1:
                    if topology.segment_lengths(foam, [foam.film_start[f]])[0] < s.l_min:
                        keep.add(f)
            self.blocked = keep
        self._prepare()
        return changed

    def _wrap(self) -> None:
        topology.reduce_box(self.foam)
        topology.rewrap(self.foam)
        self._prepare()

    # the loop ------------------------------------------------------------------
    def run(
        self,
        duration: float,
        dt: float,
        shear_mode: int = modes.SHEAR_NONE,
        rate: float = 0.0,
        amp: float = 0.0,
        omega: float = 0.0,
        t0: float = 0.0,
        strain0: float = 0.0,
        tol: float = 0.0,
        resume: dict | None = None,
    ) -> bool:
        """Evolve for ``duration`` (or stop early when settled, tol > 0). True if settled.

        The stability limits are re-evaluated every RECHECK steps: tensions grow in a long
        shear and the curvature limit with them. With dt auto the step follows the limits;
        a user-set step that a limit has overtaken stops the run with the limit named. Under
        rkc, a set or capped step within the explicit limits is taken by forward Euler's
        loop (``explicit_step``), RKC taking over where the limits overtake it.
        """
        args = (shear_mode, rate, amp, omega, t0, strain0, tol)
        if self.s.diffusion > 0.0 and self.foam.n_bubbles == 0:
            raise FrothError(
                f"diffusion {self.s.diffusion:g} needs bubbles: the gas crosses films between "
                "two bubbles, and this foam has none",
                hint="set diffusion 0, or load or make a foam with bubbles",
            )
        if resume is None:
            # a foam made or loaded with a bubble already below the T2 threshold (a dump of
            # the last good state, say): it goes first, as it would have after a kernel call
            self._vanish()
            self._refine_ends()
        self._keep_start()  # (the first kernel call's start: see _check_inside_out)
        if self.s.integrator == "explicit":
            return self._run_explicit(duration, dt, *args, resume=resume)
        # under rkc, a set or capped step at which forward Euler is stable is taken by forward
        # Euler (explicit_step); a checkpoint's loop state says which kernel it was taken in
        # (one without "kernel" predates the choice: RKC's)
        kernel = "rkc" if resume is not None else None
        if resume is not None and resume.get("kernel") == "explicit":
            kernel, h = "explicit", float(resume["dt"])
        elif resume is None:
            h = self.explicit_step(shear_mode, rate, amp, omega)
            kernel = "explicit" if h is not None else "rkc"
        if kernel == "explicit":
            settled = self._run_explicit(duration, h, *args, resume=resume, fallback=True)
            if not self._handover:
                return settled
            # forward Euler is no longer stable at this step (the limits fell, or it blew
            # up): RKC goes on from the last good state to the same end, the record with it
            duration, resume = self._handover_end - self.foam.time, None
            self.handed_over = True
        return self._run_rkc(
            duration, shear_mode, rate, amp, omega, t0, strain0, tol, resume,
            go_on=kernel == "explicit",
        )  # fmt: skip

    def _mesh(self) -> step.Mesh:
        """The kernels' view of the mesh as it is now (rebuilt after each topology change)."""
        foam = self.foam
        return step.Mesh(
            foam.seg_a,
            foam.seg_b,
            foam.seg_wrap,
            self.seg_gamma0,
            self.seg_left,
            self.seg_right,
            self.seg_single,
            foam.is_vertex,
            foam.fixed,
            foam.film_start,
            foam.bubble_start,
            foam.bubble_film,
            foam.bubble_sign,
            self.gas_c,
            foam.target_area,
            self.ring,
            self.cons,
        )

    def _params(self, shear_mode, rate, amp, omega, t0, strain0, mode=None) -> step.Params:
        """The kernels' physics and protocol (strain0 + rate (t - t0) or + amp sin(omega (t -
        t0)); the explicit loop passes the oscillation's origin, RKC its chunk's reference);
        ``mode``: the pressure mode, if not the run's."""
        s = self.s
        lam = float(s.get("lambda"))
        return step.Params(
            float(s.E_hat),
            float(s.mu_hat * lam),
            lam,
            float(self.dm),
            float(self.p_out),
            float(s.l_min),
            float(s.l_max),
            float(self.l_curve),
            bool(s.vertex_pressure),
            self.pressure_mode if mode is None else mode,
            shear_mode,
            float(rate),
            float(amp),
            float(omega),
            float(t0),
            float(strain0),
            float(self.a_av),
            float(self.box_area),
            VERTEX_DRAG[s.vertex_drag],
            float(s.diffusion),
            float(s.C_w),
            *self._t2_watch_params(),
        )

    def _t2_watch_params(self) -> tuple[float, float]:
        """(t2_area, t2_rate) of rkc's T2 watch (froth.kernel.gas_flow.t2_watch): the T2
        threshold and ``_t2_due``'s rate, with diffusion; (0, 0) without."""
        K = float(self.s.diffusion)
        if K <= 0.0:
            return 0.0, 0.0
        gamma = 2.0 * max(float(np.max(self.foam.film_tension, initial=1.0)), 1.0)
        return t2.area_threshold(self.s.l_min), math.pi * K * gamma

    def snapshot(self) -> dict:
        """The run's whole state at the chunk boundary the checkpoint hook is called at:
        its attributes (the foam excepted: it is saved on its own), the loop's locals and
        the protocol call it belongs to. Values are numpy arrays, numbers, sets and lists."""
        return {"attrs": state_of(self), "loop": dict(self._loop), "call": dict(self._call)}

    def _boundary(self, loop: dict) -> None:
        """A chunk boundary of a time-stepped loop: a frame if one is due, an interrupt, and
        the checkpoint hook (``loop``: the loop's locals, all ``resume`` needs besides the
        run's attributes)."""
        self._frame()
        self._check_interrupt()
        if self.checkpoint is not None:
            self._loop = loop
            self.checkpoint(self)

    def _check_interrupt(self) -> None:
        if self.interrupt is not None and self.interrupt.is_set():
            raise FrothInterrupted(
                f"interrupted at t = {self.foam.time:.6g}, strain = {self.foam.strain:.6g}; the "
                "foam is intact (last completed step)"
            )

    def _after_chunk(self, status, vmax, dt, steps, stuck) -> tuple[bool, int, bool]:
        """What a kernel call's status asks for: (settled, calls in a row that made no step,
        whether a T1 happened). A blow-up raises; a topology stop is kept up (``_upkeep``);
        otherwise the points are brought back into the box."""
        if status == step.SETTLED:
            self._check_inside_out()
            return True, stuck, False
        if status == step.BLOWUP:
            self._blowup(vmax, dt)
        swapped = False
        if status == step.TOPOLOGY:
            stuck, swapped = self._upkeep(steps, stuck)
        elif self.foam.periods is not None:
            self._wrap()
        if self._vanish():
            swapped = True
        self._check_inside_out()
        return False, stuck, swapped

    def _keep_start(self) -> None:
        """Keep a copy of the foam as the next kernel call starts from it: the state dumped
        if that call turns a bubble inside out (``_check_inside_out``). Only when the check
        can fire: some bubble holds a target area."""
        foam = self.foam
        held = foam.n_bubbles > 0 and bool(np.any(foam.target_area > 0.0))
        self._start = foam.copy() if held else None

    def _inside_out(self) -> tuple[np.ndarray, np.ndarray]:
        """(the bubbles' signed areas, the bubbles with a target area at area 0 or less)."""
        foam = self.foam
        areas = bubble_areas(foam)
        return areas, np.flatnonzero((foam.target_area > 0.0) & (areas <= 0.0))

    def _last_good(self) -> Foam:
        """The state a blow-up dumps: the foam as it is, unless a bubble is inside out in it
        (the loader would refuse it), then the kernel call's start."""
        if self._start is not None and self.foam.n_bubbles and len(self._inside_out()[1]):
            return self._start
        return self.foam.copy()

    def _check_inside_out(self) -> None:
        """At a kernel call's end, after its T2s: a bubble with a target area whose signed
        area is 0 or less was turned inside out within the call (its films crossed). The run
        stops, naming it, and dumps the state at the call's start (a foam that loads back:
        the loader refuses a negative area); otherwise that state is kept for the next call."""
        start = self._start
        foam = self.foam
        if start is None or foam.n_bubbles == 0:
            self._keep_start()
            return
        areas, bad = self._inside_out()
        if len(bad) == 0:
            self._keep_start()
            return
        b = int(bad[np.argmin(areas[bad])])
        sides = int(foam.bubble_start[b + 1] - foam.bubble_start[b])
        raise StabilityError(
            f"bubble {b + 1} ({sides} sides, area {areas[b]:.3g}, target "
            f"{foam.target_area[b]:.3g}) turned inside out within one kernel call, between "
            f"t = {start.time:.6g} and t = {foam.time:.6g}"
            + (f" ({len(bad)} bubbles in all)" if len(bad) > 1 else "")
            + ": its films crossed, most likely a step too long for its short films (a "
            "small bubble, a T1 flipping at its vertex, or a target far from its area)",
            hint="a smaller `set accuracy` or dt, or a smaller l_min; the state at that "
            "call's start is dumped",
            foam=start,
        )

    def _refine_ends(self) -> bool:
        """At a timed run's start, with gas diffusion on under the gas law: split the films'
        end segments that subtend more than arc_ends.ARC_END_TURN at the gas law's pressures
        (froth.kernel.arc_ends: the vertex angles, which set von Neumann's rates). Only at
        the start: a split inside a run is a transient that the default accuracy leaves a
        time-step error on (docs/coarsening.md). True if one was split."""
        s, foam = self.s, self.foam
        if s.diffusion <= 0.0 or foam.n_bubbles == 0:
            return False
        if self.pressure_mode not in (modes.PRESSURE_GAS, modes.PRESSURE_GAS_IMPLICIT):
            return False  # (the exact pressures are the constraints' multipliers: not yet known)
        pressure = self.gas_c / bubble_areas(foam)
        gamma = seg_tensions(foam, float(s.E_hat))
        if not arc_ends.refine(foam, pressure, gamma, s.l_min, arc_ends.ARC_END_TURN):
            return False
        self._prepare()
        return True

    def _vanish(self) -> bool:
        """T2s (froth.kernel.t2): with gas diffusion on, every three-sided bubble whose
        area is below t2.area_threshold(l_min) is removed, and those a T1 squeezed
        (t2.squeezed) or whose film shrank below l_min (t2.collapsed). Checked after each
        kernel call;
        ``_t2_due`` ends the calls before a bubble can vanish within one. True if one
        went."""
        foam, s = self.foam, self.s
        if (s.diffusion <= 0.0 and not self.any_free) or foam.n_bubbles == 0:
            return False
        limit = t2.area_threshold(s.l_min)
        done = 0
        # the T2s the kernel brought forward (froth.kernel.events.t2_early), the highest index
        # first (a T2 renumbers the bubbles after it), each checked when its turn comes
        pick, self.t2_pick = self.t2_pick, self.t2_pick[:0]
        for b in sorted((int(b) for b in pick), reverse=True):
            if s.diffusion > 0.0 and b < foam.n_bubbles and t2.t2_reason(foam, b) is None:
                foam.t2_log.append(t2.t2(foam, b))
                self.pressure = np.delete(self.pressure, b)
                done += 1
        while True:
            bubbles = [b for b in t2.t2_candidates(foam, limit) if t2.t2_reason(foam, b) is None]
            if s.diffusion <= 0.0:  # (free bubbles shrink by curvature; held ones cannot)
                bubbles = [b for b in bubbles if foam.target_area[b] == 0.0]
            elif not bubbles:  # (the triangles a T1 squeezed, or whose film shrank away)
                held = t2.squeezed(foam, s.l_min) + t2.collapsed(foam, s.l_min)
                bubbles = [b for b in held if t2.t2_reason(foam, b) is None]
            if not bubbles and self.any_free:
                bubbles = self._collapsing(s.l_min)
            if not bubbles:
                break
            b = bubbles[0]
            event = t2.t2(foam, b)
            foam.t2_log.append(event)
            self.pressure = np.delete(self.pressure, b)
            done += 1
        if done:
            # the gas law's constants from the targets, as the kernel's diffusion sets them
            # (froth.kernel.step.diffuse; the neighbours took the vanished bubble's gas)
            self.gas_c = s.C_w * foam.target_area / self.a_av
        if done:
            # film ids moved: the blocked films are found again at the next upkeep
            self.blocked, self.undo = set(), set()
            self._gas_at = None
            self._prepare()
        return done > 0

    def _collapsing(self, l_min: float) -> list[int]:
        """Free bubbles of three sides (or two, lenses) with a film shorter than l_min,
        smallest first, that a T2 can remove: the film's T1 would leave the bubble fewer sides
        (refused), and under curvature alone it goes on shrinking (Surface Evolver's autopop
        makes a three-sided one a two-sided lens there; froth removes it), so it goes now."""
        foam = self.foam
        sides = np.diff(foam.bubble_start)
        three = np.flatnonzero((sides <= 3) & (foam.target_area == 0.0))
        if len(three) == 0:
            return []
        length = film_lengths(foam)
        out = []
        for b in three:
            films = foam.bubble_film[foam.bubble_start[b] : foam.bubble_start[b + 1]]
            if np.min(length[films]) < l_min and t2.t2_reason(foam, int(b)) is None:
                out.append(int(b))
        areas = bubble_areas(foam)
        return sorted(out, key=lambda b: areas[b])

    def _upkeep(self, steps: int, stuck: int) -> tuple[int, bool]:
        """Remesh and swap after a kernel call stopped for topology; returns (calls in a row
        that made no step, whether a T1 happened). A mesh that cannot be fixed is an error."""
        t1_before = len(self.foam.t1_log)
        changed = self._topology()
        stuck = stuck + 1 if steps == 0 else 0
        if stuck > 20 or (steps == 0 and not changed and stuck > 2):
            raise StabilityError(
                "the mesh could not be brought back within [l_min, l_max] "
                f"(t = {self.foam.time:.6g}); try a smaller dt or a larger l_max"
            )
        return stuck, len(self.foam.t1_log) > t1_before

    def _end_run(self) -> None:
        """Points back in the box, and the series ends where the run ends."""
        if self.foam.periods is not None:
            self._wrap()
        if self.recorder is not None:
            self.recorder.row(self._state_row())
        self._frame()

    def _frame(self) -> None:
        """Write a trajectory frame if one is due at the foam's time."""
        fr = self.frames
        if fr is not None:
            nxt = fr.next_time
            if self.foam.time >= nxt - 1e-9 * max(1.0, abs(nxt)):
                fr.write(self.foam)

    def _stop(self, t_end: float, t2_in_kernel: bool = False) -> float:
        """Where the next kernel call must stop: t_end, the next frame's time before it, or
        (with gas diffusion) when a small bubble may reach the T2 threshold (``_t2_due``),
        unless the kernel watches for that itself (``t2_in_kernel``: rkc's t2_watch, which
        caps its steps by the same rule and hands back when a T2 is due)."""
        fr = self.frames
        stop = t_end
        if fr is not None:
            nxt = fr.next_time
            stop = nxt if self.foam.time < nxt < t_end else t_end
        # Python's stop before a T2 is due: with diffusion unless rkc's kernel watches for it
        # (gas_flow.t2_watch), and for free grains, which shrink without diffusion
        if (self.s.diffusion > 0.0 and not t2_in_kernel) or (
            self.any_free and self.s.diffusion <= 0.0
        ):
            stop = min(stop, self._t2_due())
        return stop

    def _t2_due(self) -> float:
        """The earliest time a bubble of five sides or fewer could be half-way below the T2
        threshold: von Neumann's law gives a three-sided bubble dA/dt = -pi K gamma (four and
        five sides shrink slower, and their T1s make them three-sided), taken at twice the
        largest tension; a kernel call that stops there meets the bubble below the threshold
        (one or a few calls later) instead of vanishing inside a step."""
        foam = self.foam
        if foam.n_bubbles == 0:
            return math.inf
        sides = np.diff(foam.bubble_start)
        small = sides <= 5
        if self.s.diffusion <= 0.0:  # (only free bubbles shrink: by curvature)
            small &= foam.target_area == 0.0
        # the T2 thresholds: a lens's is t2.lens_threshold
        threshold = t2.area_threshold(self.s.l_min) * np.where(sides == 2, t2.LENS_RATIO, 1.0)
        areas, threshold = bubble_areas(foam)[small], threshold[small]
        above = areas >= threshold  # (those below are blocked: t2.t2_reason)
        if not above.any():
            return math.inf
        margin = float(np.min(areas[above] - 0.5 * threshold[above]))
        gamma = 2.0 * max(float(np.max(foam.film_tension)), 1.0)
        # a free bubble (grain growth, von Neumann-Mullins) of three sides: lambda dA/dt =
        # -gamma (2 pi - 3 pi / 3) = -pi gamma (its films' turning, lambda v_n = gamma kappa)
        mobility = 1.0 / float(self.s.get("lambda")) if self.any_free else 0.0
        rate = math.pi * (float(self.s.diffusion) + mobility) * gamma
        return foam.time + margin / rate

    def _resample(self, raw: np.ndarray) -> None:
        """Feed the recorder rows at t = t0 + k record_dt, interpolated linearly in time between
        the kernel's per-step rows (the T1 count is taken from the earlier row: it is a count).

        A target time goes to the first row at or past it (its time, with a 1e-12 relative
        slack), interpolated from the row before it (the last call's last row for the first);
        the targets are t0 + record_dt + record_dt + ..., summed one at a time. In batches of
        RESAMPLE_CHECK rows, with a look at the interrupt between them (a long step between
        fine rows), each batch's rows formed and handed over at once (``_put_rows``)."""
        if self.recorder is None or len(raw) == 0:
            return
        col_t, col_t1 = ROW_KEYS.index("t"), ROW_KEYS.index("t1")
        times = raw[:, col_t]
        # the targets row i takes are those up to its reach no earlier row took: the first row
        # whose reach (the running largest) is at or past a target takes it
        reach = np.maximum.accumulate(times + 1e-12 * np.maximum(1.0, np.abs(times)))
        last = reach[-1]
        before = self._last_row
        while self._next_record <= last:
            targets = []
            t = self._next_record
            while t <= last and len(targets) < RESAMPLE_CHECK:
                targets.append(t)
                t += self._record_dt
            at = np.asarray(targets)
            idx = np.searchsorted(reach, at, side="left")
            rows = raw[idx]
            # the rows before: the previous kernel row of each (NaN where there is none)
            prev = np.empty_like(rows)
            inner = idx > 0
            prev[inner] = raw[idx[inner] - 1]
            if before is None:
                prev[~inner] = np.nan
            else:
                prev[~inner] = before
            t_row, t_prev = rows[:, col_t], prev[:, col_t]
            mix = (t_row - t_prev > 0.0) & (at < t_row)  # (False where prev is NaN)
            a = (at[mix] - t_prev[mix]) / (t_row[mix] - t_prev[mix])
            out = rows.copy()
            out[mix] = prev[mix] + a[:, None] * (rows[mix] - prev[mix])
            out[mix, col_t1] = prev[mix, col_t1]
            out[:, col_t] = at
            self._put_rows(out)
            self._next_record = t
            if self._next_record <= last:
                self._check_interrupt()
        self._last_row = raw[-1].copy()

    def _put_rows(self, rows: np.ndarray) -> None:
        """Kernel rows (one a row, floats in ROW_KEYS order), the T2 count appended
        (COLUMNS), to the recorder: as a block if it takes them (froth.record.Recorder.
        row_block), else one by one as {column: value}: any recorder."""
        if not len(rows):
            return
        rec = self.recorder
        block = np.empty((len(rows), rows.shape[1] + 1))
        block[:, :-1] = rows
        block[:, -1] = float(len(self.foam.t2_log))
        if hasattr(rec, "row_block"):
            rec.row_block(block)
        else:
            for values in block.tolist():
                rec.row(dict(zip(COLUMNS, values, strict=True)))

    def _adopt(self, mesh) -> None:
        """Take the connectivity of a mesh the RKC kernel remeshed or swapped (films and
        bubbles keep their indices; points and segments are new; a T1 changes a film's sides
        and the bubbles' loops)."""
        foam = self.foam
        foam.seg_a, foam.seg_b, foam.seg_wrap = mesh.seg_a, mesh.seg_b, mesh.seg_wrap
        foam.film_start, foam.is_vertex, foam.fixed = mesh.film_start, mesh.is_vertex, mesh.fixed
        first = mesh.film_start[:-1]
        foam.film_left, foam.film_right = mesh.seg_left[first], mesh.seg_right[first]
        foam.bubble_start, foam.bubble_film = mesh.bubble_start, mesh.bubble_film
        foam.bubble_sign = mesh.bubble_sign
        self.seg_gamma0, self.seg_left, self.seg_right = (
            mesh.seg_gamma0,
            mesh.seg_left,
            mesh.seg_right,
        )
        self.seg_single = mesh.seg_single
        if foam.constraints is not None:
            walls.adopt(foam, mesh.cons)
            self.cons = mesh.cons

    def _state_row(self) -> dict:
        """A record row of the current state (the kernel records at the start of steps)."""
        return state_row(self.foam, float(self.s.E_hat))

    def _recheck(self, dt: float) -> float:
        """The step to go on with, given the limits of the foam as it is now."""
        period = self.osc_period
        if self.s.dt == "auto":
            new_dt, _ = choose_dt(self.foam, self.s, period)
            self.dt_min = min(self.dt_min, new_dt)
            return new_dt
        choose_dt(self.foam, self.s, period)  # raises, naming the limit, if dt is above one
        return dt

    def _row_every(self, dt: float) -> int:
        """Forward Euler's steps between record rows: record_every, and in an oscillation at
        most the steps of period / steps_per_cycle (so a cycle has that many rows)."""
        every = int(self.s.record_every)
        cycle = cycle_step(self.s, self.osc_period)
        if cycle < math.inf:
            every = max(1, min(every, int(cycle / dt * (1.0 + 1e-9))))
        return every

    def _vanishing(self, f: int) -> str:
        """With gas diffusion on: the words for a bubble beside film f that is shrinking
        away (three sides or fewer, a T1 of f would leave it fewer), "" if none."""
        foam = self.foam
        if (self.s.diffusion <= 0.0 and not self.any_free) or foam.n_bubbles == 0:
            return ""
        sides = np.diff(foam.bubble_start)
        areas = bubble_areas(foam)  # (signed: a bubble turned inside out shows as one)
        near = [int(b) for b in (foam.film_left[f], foam.film_right[f]) if b >= 0]
        near = [b for b in near if sides[b] <= 3]
        if not near:
            return ""
        if self.s.diffusion <= 0.0:  # (free bubbles: they shrink by curvature)
            near = [b for b in near if foam.target_area[b] == 0.0]
            if not near:
                return ""
        b = min(near, key=lambda i: foam.target_area[i])
        why = t2.t2_reason(foam, b) or "it went within one step"
        if foam.target_area[b] == 0.0 and self.s.diffusion <= 0.0:
            return (
                f"; bubble {b + 1} ({int(sides[b])} sides, area {areas[b]:.3g}, free) is "
                f"vanishing by curvature, and no T2 could remove it ({why})"
            )
        return (
            f"; bubble {b + 1} ({int(sides[b])} sides, area {areas[b]:.3g}, target "
            f"{foam.target_area[b]:.3g}) is vanishing by gas diffusion (diffusion "
            f"{self.s.diffusion:g}), and no T2 could remove it ({why})"
        )

    def _blowup(self, vmax: float, dt: float) -> None:
        name, value = stability_limits(self.foam, self.s).binding()
        cause = ""
        short = [f for f in self.blocked if f < self.foam.n_films]
        if short:
            lengths = topology.segment_lengths(self.foam, self.foam.film_start[short])
            k = int(np.argmin(lengths))
            f = short[k]
            reason = topology.t1_blocked_reason(self.foam, f) or "it is blocked"
            cause = (
                f"; film {f + 1} could not T1 ({reason}) and shrank to {lengths[k]:.2g} "
                f"(l_min = {self.s.l_min:g}), concentrating its surfactant"
            )
            vanishing = self._vanishing(f)
            if vanishing:
                cause += vanishing
                raise StabilityError(
                    f"the run became unstable at t = {self.foam.time:.6g}{cause}",
                    hint="a T2 removes a three-sided bubble below the area threshold "
                    "(docs/coarsening.md); this one could not go: the last good state is "
                    "dumped",
                    foam=self._last_good(),
                )
        if 0.0 < dt < rkc.CLOCK * max(1.0, abs(self.foam.time)):
            # rkc's steps fell below the clock's resolution (a film heading for zero length)
            what = f"the step fell to {dt:.3g}, which the clock at t cannot resolve"
        else:
            what = (
                f"fastest point {vmax:.3g} moves more than l_min per step of {dt:.3g}, or a "
                "mass went non-positive"
            )
        raise StabilityError(
            f"the run became unstable at t = {self.foam.time:.6g}{cause} ({what}); "
            f"binding limit: {name} = {value:.3g}",
            hint=blowup_hint(self.s, bool(short)),
            foam=self._last_good(),
        )

    def summary(self, command: str, dt: float, why: str, **extra) -> dict:
        out = {
            "command": command,
            "steps": self.steps,
            "dt": float(dt if self.dt_last is None else self.dt_last),  # the step in use at the end
            "dt_min": float(dt if self.dt_min == math.inf else self.dt_min),
            "dt_reason": why,
            "time": float(self.foam.time),
            "strain": float(self.foam.strain),
            "t1": len(self.t1_new),
            "t1_total": len(self.foam.t1_log),
            "splits": self.splits,
            "merges": self.merges,
            "worst_area_error": float(self.worst_area),
            "wall_time": _time.perf_counter() - self.started,
            "integrator": self.s.integrator,
        }
        if self.s.diffusion > 0.0 or self.any_free:  # (no diffusion, no free: no T2s, no keys)
            out["t2"] = len(self.foam.t2_log) - self.t2_start
            out["t2_total"] = len(self.foam.t2_log)
        if self.s.integrator == "rkc":
            out["evaluations"] = int(self.evaluations)
            out["stages_max"] = int(self.stages_max)
            st = self.rkc_stats
            if st is None:
                st = np.zeros(rkc.N_STATS, np.int64)
            out["step_set_by"] = {
                "error": int(st[rkc.STAT_ERROR]),
                "shrink": int(st[rkc.STAT_SHRINK]),
                "dt_max": int(st[rkc.STAT_H_MAX]),
                "rejected": int(st[rkc.STAT_REJECTED]),
                "accepted_by_positions": int(st[rkc.STAT_BY_POSITIONS]),
                "accepted_by_stress": int(st[rkc.STAT_BY_STRESS]),
                # capped by the cyclic Eq. 5's rotation
                "cyclic_exchange": int(st[rkc.STAT_CYCLIC]),
                # of the shrink steps: those the T2 watch and the gas drain limit set
                "t2_watch": int(st[rkc.STAT_T2]),
                "drain": int(st[rkc.STAT_DRAIN]),
            }
            out["accuracy"] = float(self.s.accuracy)
            # the largest accepted local error estimate (the kernel's is a fraction of the
            # local tolerance under error control, the error itself under a set dt)
            local = RKC_LOCAL_FRACTION * float(self.s.accuracy)
            err = float(self.err_max)
            explicit = int(self.explicit_steps)
            if explicit < self.steps:  # (forward Euler's steps estimate none)
                out["error_estimate"] = err if self.s.dt != "auto" else err * local
            if self.s.dt != "auto" and err > local:
                out["warning"] = fixed_dt_warning(float(self.s.dt), err, local, self.s)
            if explicit:
                out.update(self._kernel_report(explicit))
        out.update(extra)
        return out

    def _kernel_report(self, explicit: int) -> dict:
        """What a run under rkc that took forward Euler steps (``explicit_step``) reports:
        ``kernel`` ("explicit", or "explicit, then rkc" where the limits fell below the step
        and RKC went on), ``explicit_steps`` and ``kernel_reason``."""
        s = self.s
        what = f"dt = {float(s.dt):.3g} is set" if s.dt != "auto" else (
            f"dt_max = {float(s.dt_max):.3g} caps the step"
        )  # fmt: skip
        reason = (
            f"{what}, within {s.safety:g} x the smallest explicit stability limit: forward "
            "Euler steps of it (one evaluation each, no error estimate) cost less than RKC's; "
            f"their time error, about {self.explicit_error:.2g} of the stress "
            f"at most, is within accuracy {float(s.accuracy):g}"
        )
        kernel = "explicit"
        name, value = stability_limits(self.foam, s).binding()
        out = {
            "dt_reason": f"{what}: forward Euler steps under rkc (binding limit {name} = {value:.3g})"
        }
        if self.handed_over:
            kernel = "explicit, then rkc"
            reason += (
                f"; after {explicit} of them the limits fell below the step (or a step blew "
                "up) and RKC took the rest"
            )
        if kernel != "explicit":
            out = {}
        return {**out, "kernel": kernel, "explicit_steps": explicit, "kernel_reason": reason}
