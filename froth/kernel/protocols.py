"""Protocols: relax, shear, oscillate — the Viscous Froth with surfactant transport driven in
time, mutating the Foam they are given in place. So do froth.kernel.topology (remeshing, T1s),
froth.kernel.minimize.equilibrate (positions, segment masses), the numpy oracle
froth.kernel.reference, and the commands that edit a foam (froth.interp: `fix`/`unfix`,
`refine`, `set bubble[i].target_area`).

    relax(foam, settings, time=None, until=None, *, recorder=None, interrupt=None, frames=None)
    shear(foam, settings, strain, rate=None, *, recorder=None, interrupt=None, frames=None)
    oscillate(foam, settings, amp, omega, cycles, *, recorder=None, interrupt=None, frames=None)

``recorder`` is anything with ``row(dict)`` (keys: docs/contract.md's record columns);
``frames`` (``record positions``, froth.trajectory) anything with ``next_time`` (the simulated
time of the next frame: -inf for now, inf for none), ``write(foam)`` (a frame at a due time;
it moves ``next_time`` on) and ``settled(foam)`` (an equilibrium was reached): a run ends its
kernel calls on ``next_time`` so every frame is the foam exactly at its time;
``interrupt`` a ``threading.Event``: when set, the run stops at the next safe point with the foam
intact and raises ``FrothInterrupted``. Each returns a summary dict.

How the paper's equations are read (docs/physics.md has the derivations):
  Eq. 1  interior point: lambda v_n = (F . n)/h + (P_left - P_right), F the net pull of its two
         segments, h half their summed length; pressure enters through the variational area
         gradient, 0.5 * rot(chord) per bubble, which is exactly Delta P * h for a straight pair.
  Eq. 3  mu v_t = (gamma_next - gamma_prev)/h: zero when tension is uniform, so E_hat = 0 gives
         the plain viscous froth exactly.
  Eq. 4  vertex: lambda v = sum_i gamma_i u_i / sum_i l_i with u_i the unit vector from the vertex
         along film i — the vertex moves toward the net pull (the paper's l_i points into the
         vertex). Optionally (vertex_pressure, on by default) the same pressure force as above.
  Eq. 5  pairwise: dm_i/dt = D_m sum_{j != i} (gamma_i - gamma_j) over the films at the vertex
         (conserves mass); `exchange cyclic` is the literal form, films counter-clockwise.
  Eq. 6  gamma = gamma_eq (1 - E_hat ln(m / l)).
  Gas    P_b = C_w (A0_b / A_av) / A_b: every bubble holds the gas that gives pressure C_w/A_av
         at its own target area A0_b (one C_w for all bubbles would make them all equal-sized).
"""

from __future__ import annotations

import math
import sys
import time as _time

import numpy as np

from froth.errors import FrothError, FrothInterrupted, StabilityError
from froth.kernel import minimize, rkc, step, t2, topology, walls
from froth.kernel.limits import (  # noqa: F401 - part of the protocols API
    CURVE_FACTOR,
    Limits,
    d_m,
    diffusion_limit,
    gas_constants,
    gas_rate,
    stability_limits,
)
from froth.kernel.t1_batch import T1Batch
from froth.mesh import order
from froth.mesh.foam import Foam, T1Event
from froth.mesh.geometry import (
    area_errors,
    bubble_areas,
    energy,
    film_lengths,
    free_bubbles,
    mean_area,
    stress,
)
from froth.record import COLUMNS
from froth.settings import Settings, dt_cap, record_unit

CHUNK = 500  # steps per kernel call: interrupts and progress are seen this often
RKC_CHUNK = 100  # RKC steps per kernel call (each of several stages)
RKC_EVENTS = 64  # T1s one RKC kernel call may do (then it hands back)
EQUILIBRIUM_BURST = 0.02  # time the dynamics runs where Newton stalls, before Newton again
EQUILIBRIUM_ROUNDS = 500  # Newton solves (with mesh upkeep between) before giving up
EQUILIBRIUM_CHURN = 40  # rounds without rest before a dynamics burst
RKC_MAX_STEP = 0.05  # the longest RKC step (relaxation without strain)
RKC_STRAIN_STEP = 0.005  # the most strain one RKC step may take (resolution of the record)
RKC_GAS_SAFETY = 1.2  # the gas modes' rate from power iteration, with room
RKC_GAS_RECHECK = 0.05  # simulated time between re-measurements of the gas rate
VERTEX_DRAG = {"paper": step.DRAG_PAPER, "consistent": step.DRAG_CONSISTENT}
# T1s under error control (docs/physics.md, "Local events at step ends"): while one T1 weighs
# in the recorded stress (1 / films) at least the local tolerance, the step lands on it (ends
# just past l_min, slack T1_SLACK x the tolerance, at most T1_SLACK_MAX) and restarts from at
# most RKC_RESTART_STEP after it; in a foam of more films than 1 / the tolerance (3,333 bubbles
# at the default accuracy) T1s are done at the ends of the steps that take their films below
# l_min, the step and the controller's memory go on, and a segment may shrink to
# T1_SHRINK_FLOOR x l_min in a step
RKC_RESTART_STEP = 1e-3
T1_SLACK = 200.0
T1_SLACK_MAX = 0.5
T1_SHRINK_FLOOR = 0.25
RKC_LOCAL_FRACTION = 0.1  # the local error tolerance, as a fraction of the accuracy asked
RESAMPLE_CHECK = 10_000  # rows the RKC resampling writes between looks at the interrupt
RECHECK = 2000  # steps between re-evaluations of the stability limits during a run
# forward Euler with dt auto: a blow-up goes on from the last good state at the step the limits
# give there when that is below this fraction of the step that failed (each retry shortens
# the step by at least this much, so retries end; otherwise the blow-up is reported)
BLOWUP_RETRY = 0.9
# ... and where the step moved a point more than l_min although below the stability limits (a
# state far from the one they linearise about: a target area changed, the gas pressures
# jumped), the retry's step also keeps every point within MOTION_FRACTION l_min of where it
# was, so that no segment (at least l_min long) loses more than half its length in a step
# (RKC's shrink limit); only for a step within the stability limits (above them the blow-up is
# the instability, reported as before)
MOTION_FRACTION = 0.25
T1_LENGTH_FACTOR = 1.2  # a new film is born this many times l_min long
# forward Euler's relative time error in the stress is about FE_ERROR x dt x (1 / T_lambda +
# the strain rate), with room: measured on voronoi 16 seed 1 (T_lambda = 1/16) against RKC at
# accuracy 1e-9, 1.9e-6 at dt 1e-5 and 9.7e-6 at 5e-5 in `relax 0.05` (0.012 of dt /
# T_lambda), 1.0e-5 at dt 1e-5 in `shear 0.05 rate 10` (0.039 of dt (1 / T_lambda + rate));
# 4e-6 at dt 1e-4 on docs/convergence.md's 40 bubbles (0.0036). Under rkc a set or capped
# step is taken by forward Euler only where this is within `accuracy` (``explicit_step``)
FE_ERROR = 0.1
# a timed run that even its cheapest stable steps could not finish in this many evaluations of
# the right-hand side is refused before it starts (``_check_affordable``): ~1 hour at 16
# bubbles, days at 320 (an evaluation costs 3-40 us); where a limit makes a run this long, the
# setting behind it is far outside the physics (mu_hat or lambda 1e-12: 1e12 evaluations)
MAX_EVALUATIONS = 1e9
# the settings behind each limit, for the refusal's hint (limits.Limits.items' order)
_LIMIT_FIX = (
    "raise lambda or l_min (the curvature rate is 4 gamma / lambda l_min^2)",
    "raise mu_hat or lower E_hat (the surfactant diffuses at E_hat gamma_eq / mu)",
    "lower C_w, or set pressure exact (the gas law's area modes are stiff at a large C_w)",
    "lower D_m (Eq. 5 exchanges at up to 8 D_m E_hat gamma_eq / m a segment)",
    "lower diffusion (the gas crosses the films at K dp/dA0 a unit of perimeter)",
)
# the kernels' record row (froth.kernel.step.ROW_WIDTH floats), docs/contract.md's columns
# but the last: T2s happen between kernel calls, so ``_put_row`` appends their count
ROW_KEYS = COLUMNS[:-1]
assert COLUMNS[-1] == "t2" and len(ROW_KEYS) == step.ROW_WIDTH
_COL_T = ROW_KEYS.index("t")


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


def gas_implicit(settings: Settings) -> bool:
    """Whether the run solves its gas pressures once a step (rkc with pressure gas and
    gas_implicit on) instead of taking them from the areas at every stage."""
    return (
        settings.integrator == "rkc" and settings.pressure == "gas" and bool(settings.gas_implicit)
    )


def cycle_step(settings: Settings, period: float | None) -> float:
    """The longest step (and record spacing) an oscillation of ``period`` allows: the period
    / ``steps_per_cycle`` (inf outside an oscillation)."""
    if period is None:
        return math.inf
    return float(period) / float(settings.steps_per_cycle)


def check_cycle_dt(settings: Settings, period: float | None) -> None:
    """Refuse a set dt longer than the oscillation's period / steps_per_cycle."""
    cap = cycle_step(settings, period)
    if settings.dt != "auto" and float(settings.dt) > cap * (1.0 + 1e-9):
        n = int(settings.steps_per_cycle)
        raise FrothError(
            f"dt = {float(settings.dt):.3g} is longer than the oscillation's period "
            f"{period:.3g} / steps_per_cycle = {cap:.3g}: fewer than {n} steps a cycle would "
            "not resolve it",
            hint=f"set dt auto, or set dt {cap:.2g}, or a lower frequency "
            "(`set steps_per_cycle` changes the steps a cycle needs)",
        )


def choose_dt(foam: Foam, settings: Settings, period: float | None = None) -> tuple[float, str]:
    """The step to use and a sentence saying why. A user-set dt above a limit is refused, and
    so is one longer than an oscillation's ``period`` / steps_per_cycle (with dt auto the
    period caps the step)."""
    check_cycle_dt(settings, period)
    limits = stability_limits(foam, settings)
    name, value = limits.binding()
    cycle = cycle_step(settings, period)
    if settings.integrator == "rkc":
        # stable at any step: the stages follow the stiffness, the accuracy picks the step;
        # gas pressures solved implicitly (gas_implicit) leave the gas stiffness out
        if gas_implicit(settings):
            name, value = min(
                (kv for kv in limits.items() if not kv[0].startswith("gas")),
                key=lambda kv: kv[1],
            )
        if settings.dt == "auto":
            caps = ""
            if settings.dt_max != "auto":
                caps += f", at most dt_max = {float(settings.dt_max):.3g}"
            if cycle < math.inf:
                caps += f", at most period / steps_per_cycle = {cycle:.3g}"
            return min(record_unit(settings), settings.safety * value, cycle), (
                f"dt auto: RKC steps chosen for accuracy {float(settings.accuracy):g}{caps}; "
                f"the stiffest explicit limit, {name} = {value:.3g}, sets the stages"
            )
        if float(settings.dt) > limits.diffusion:
            # the gas diffusion is a forward-Euler sub-step after each RKC step: a set step
            # above its limit would blow up whatever the stages
            raise StabilityError(
                f"dt = {float(settings.dt):.3g} is above the diffusion of gas stability limit "
                f"{limits.diffusion:.3g}; the gas diffusion's step would blow up",
                hint=f"set dt auto, or set dt {settings.safety * limits.diffusion:.2g}",
            )
        return float(settings.dt), (
            f"dt = {float(settings.dt):.3g} (set; a fixed RKC step, its error estimated; "
            f"stages follow the {name} limit {value:.3g})"
        )
    if settings.dt == "auto":
        cap = dt_cap(settings)
        dt = min(cap, settings.safety * value)
        if cycle < dt:
            return cycle, (
                f"dt = {cycle:.3g} (period / steps_per_cycle; binding limit {name} = {value:.3g})"
            )
        if dt == cap:
            return dt, f"dt = {dt:.3g} (dt_max; binding limit {name} = {value:.3g})"
        return dt, f"dt = {dt:.3g} = {settings.safety:g} x the {name} limit {value:.3g}"
    dt = float(settings.dt)
    over = [(n, v) for n, v in limits.items() if dt > v]
    if over:
        n, v = min(over, key=lambda kv: kv[1])
        raise StabilityError(
            f"dt = {dt:.3g} is above the {n} stability limit {v:.3g}; the explicit step would "
            "blow up",
            hint=f"set dt auto, or set dt {settings.safety * v:.2g}",
        )
    return dt, f"dt = {dt:.3g} (set; binding limit {name} = {value:.3g})"


def _check_affordable(foam: Foam, settings: Settings, command: str, duration: float) -> None:
    """Refuse up front a timed run of ``duration`` that the stiffest stability limit would
    make longer than MAX_EVALUATIONS even at its cheapest: forward Euler needs duration / dt
    steps; RKC's longest stable step of MAX_STAGES stages is beta(MAX_STAGES) / rho with
    rho = 2 / limit (rkc.stability_length), so it needs at least duration rho MAX_STAGES /
    beta evaluations. (Where the stages follow a looser bound the run costs more, not less.)"""
    limits = stability_limits(foam, settings)
    items = limits.items()
    fixes = dict(zip((name for name, _ in items), _LIMIT_FIX[: len(items)], strict=True))
    if settings.integrator == "rkc" and gas_implicit(settings):
        items = [kv for kv in items if not kv[0].startswith("gas")]
    name, value = min(items, key=lambda kv: kv[1])
    if not (duration > 0 and value > 0 and math.isfinite(value)):
        return
    if settings.integrator == "rkc":
        per_evaluation = rkc.stability_length(rkc.MAX_STAGES) * value / 2.0 / rkc.MAX_STAGES
        scheme = f"RKC's longest stable step ({rkc.MAX_STAGES} stages)"
    else:
        dt = float(settings.dt) if settings.dt != "auto" else settings.safety * value
        per_evaluation = min(dt, dt_cap(settings))
        scheme = "the explicit step"
    need = duration / per_evaluation
    if need > MAX_EVALUATIONS:
        raise StabilityError(
            f"{command} over a time of {duration:.3g} would take at least {need:.2g} "
            f"evaluations (froth stops short of {MAX_EVALUATIONS:.0e}): the {name} limit "
            f"{value:.3g} bounds {scheme} to {per_evaluation:.3g} of time an evaluation",
            hint=fixes[name],
        )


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


PROGRESS_DELAY = 2.0  # s: a run shorter than this shows no bar
PROGRESS_MININTERVAL = 0.1  # s between redraws of the bar


_BAR_CLASS = None


def _progress_bar():
    """A tqdm whose bar_format may name ``{text}`` (the time, strain and T1 text): made on
    first use, since tqdm is imported only when a terminal shows a bar."""
    global _BAR_CLASS
    if _BAR_CLASS is None:
        from tqdm import tqdm  # optional at run time: only a terminal needs it

        class _Bar(tqdm):
            def __init__(self, *args, text: str = "", **kw) -> None:
                self.text = text  # (before tqdm's first drawing)
                super().__init__(*args, **kw)

            @property
            def format_dict(self):
                return {**super().format_dict, "text": self.text}

        _BAR_CLASS = _Bar
    return _BAR_CLASS


def _rounded(x: float, total: float) -> str:
    """``x`` with the decimals that ``total`` reads well with: 209.1 of 1000, 0.42 of 5,
    0.0042 of 0.01 (two significant digits past the total's leading one, at least one)."""
    mag = math.floor(math.log10(abs(total))) if total and math.isfinite(total) else 0
    return f"{x:.{min(max(1, 2 - mag), 9)}f}"


def progress_postfix(
    t: float, t_end: float, strain: float | None, strain_end: float | None, t1: int
) -> str:
    """The progress bar's text after the bar: ``t 209.1/1000  ε 0.42/5  T1 3``."""
    parts = [f"t {_rounded(t, t_end)}/{t_end:g}"]
    if strain is not None:
        if strain_end is not None:
            parts.append(f"ε {_rounded(strain, strain_end)}/{strain_end:g}")
        else:
            parts.append(f"ε {strain:+.3f}")
    parts.append(f"T1 {t1}")
    return "  ".join(parts)


def local_events(n_films: int, accuracy: float) -> bool:
    """Whether an error-controlled RKC run does its T1s at step ends, without landing on them
    (``accuracy``: the local tolerance, inf for a set step): where one T1, a film's share
    1 / n_films of the recorded stress, weighs less than the tolerance."""
    return math.isfinite(accuracy) and n_films * accuracy >= 1.0


class _Run:
    """One protocol's state: derived per-segment arrays, rebuilt after topology changes.

    ``checkpoint``: None, or a callable given the run at every chunk boundary of a
    time-stepped run (``snapshot()`` then captures everything needed to go on exactly;
    ``resume`` rebuilds the run from it)."""

    checkpoint = None
    # attributes that are not state: the objects a run is handed, and the wall clock
    _NOT_STATE = frozenset(
        (
            "foam",
            "s",
            "recorder",
            "frames",
            "interrupt",
            "checkpoint",
            "_bar",
            "started",
            "_loop",
            "_call",
            "cons",  # (derived from the foam: rebuilt on resume)
        )
    )

    def __init__(
        self, foam: Foam, settings: Settings, recorder, interrupt, label: str, frames=None
    ):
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
        self.pressure_mode = 0
        free = free_bubbles(foam)
        self.any_free = bool(np.any(free))
        if foam.n_bubbles:
            self.pressure_mode = 1 if settings.pressure == "gas" else 2
            if np.all(free):  # (no bubble holds gas or an area: every pressure is 0, C_b = 0)
                self.pressure_mode = 1
            elif self.pressure_mode == 2 and self.any_free and foam.constraints is not None:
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
        if self.pressure_mode == 2 and settings.vertex_drag == "consistent":
            raise FrothError(
                "vertex_drag consistent is built for the gas pressures (and foams without "
                "bubbles): the exact projection reads a vertex's mobility as a scalar",
                hint="set pressure gas, or set vertex_drag paper",
            )
        walls.check_scene(foam, settings, label)
        if self.pressure_mode == 1 and gas_implicit(settings):
            self.pressure_mode = rkc.PRESSURE_GAS_IMPLICIT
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
        single = (nseg == 1).astype(np.int8)
        for f in self.blocked:
            if f < len(single) and single[f]:
                single[f] = 2
        # films ending at a fixed vertex never T1; next to a wall, those that cannot make a
        # wall T1 (froth.kernel.wall_t1) never do
        v0, v1 = foam.film_vertices()
        pinned = foam.fixed[v0] | foam.fixed[v1]
        single[(single == 1) & pinned] = 2
        single = topology.wall_t1_codes(foam, single)
        self.seg_single = single[seg_film]
        self.cons = walls.kernel_cons(foam)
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
        n_split, n_merge = topology.remesh(foam, s.l_min, s.l_max, self.l_curve)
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
        shear_mode: int = 0,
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
            self.explicit_steps = getattr(self, "explicit_steps", 0)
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

    def explicit_step(self, shear_mode: int, rate: float, amp: float, omega: float):
        """The forward Euler step RKC's run takes instead, or None. Where the user fixed the
        step (`dt`) or capped it (`dt_max`, where that cap binds RKC's own: below
        RKC_MAX_STEP and RKC_STRAIN_STEP / speed) at or below ``safety`` x the smallest
        explicit stability limit (froth.kernel.limits: the gas stiffness counted, as forward
        Euler takes the pressures from the areas), an RKC step of that size has at least one
        stage, each an evaluation plus RKC's overhead (the stiffness and error estimates,
        the implicit gas pressures): forward Euler's one evaluation a step of the same size
        is stable there and cheaper. The step is the one `integrator explicit` takes at the
        same settings (the set dt; dt auto: dt_max, or the oscillation's period /
        steps_per_cycle if shorter), so the run is forward Euler's bit for bit. Not under
        pressure exact, nor where forward Euler's time error could exceed the accuracy
        (``_explicit_error``)."""
        s = self.s
        # (under pressure exact forward Euler's projection every step costs as much as RKC's
        # five-evaluation steps: 8.9, 13.7, 16.6 s against 7.5, 12.5, 15.9 s in three runs of
        # 2,000 steps of 1e-6 on voronoi 320 seed 1 area 0.09, a loaded machine; no gain
        # there to take, so RKC keeps them)
        if s.integrator != "rkc" or self.pressure_mode == rkc.PRESSURE_EXACT:
            return None
        cycle = cycle_step(s, getattr(self, "osc_period", None))
        speed = abs(rate) if shear_mode == 1 else abs(amp * omega) if shear_mode == 2 else 0.0
        if s.dt != "auto":
            h = float(s.dt)
        elif s.dt_max != "auto":
            h = min(float(s.dt_max), cycle)
            own = min(RKC_MAX_STEP, RKC_STRAIN_STEP / speed if speed > 0 else math.inf)
            if float(s.dt_max) > own:  # RKC's own caps bind first: not a capped step
                return None
        else:
            return None
        # forward Euler is first order: where its time error at h could exceed the accuracy
        # asked, RKC's steps (error-controlled under a cap, estimated and warned of under a
        # set dt) are what the accuracy buys
        self.explicit_error = self._explicit_error(h, speed)
        if self.explicit_error > float(s.accuracy):
            return None
        return h if self._explicit_stable(h) else None

    def _explicit_error(self, h: float, speed: float) -> float:
        """A bound on forward Euler's relative time error in the stress at step ``h``:
        FE_ERROR x h x (1 / T_lambda + the strain rate), T_lambda = lambda A_av / gamma_eq."""
        t_lambda = float(self.s.get("lambda")) * self.a_av
        return FE_ERROR * h * (1.0 / t_lambda + speed)

    def _explicit_stable(self, h: float) -> bool:
        """Whether forward Euler's step ``h`` is within ``safety`` x the smallest explicit
        stability limit of the foam as it is now."""
        return h <= self.s.safety * stability_limits(self.foam, self.s).binding()[1]

    def _run_explicit(
        self,
        duration,
        dt,
        shear_mode=0,
        rate=0.0,
        amp=0.0,
        omega=0.0,
        t0=0.0,
        strain0=0.0,
        tol=0.0,
        resume=None,
        fallback=False,
    ) -> bool:
        """The forward Euler loop of ``run``. ``fallback``: forward Euler steps of ``dt``
        under rkc (``explicit_step``): the step stays ``dt`` while it is within the limits
        (re-checked every RECHECK steps), the record is RKC's (every record_every x dt_max
        of simulated time), and where the step is no longer stable (the limits fell below
        it, or a chunk blew up) the loop hands over (``_handover``) to RKC, which goes on
        from the last good state."""
        foam, s = self.foam, self.s
        every = int(s.record_every) if self.recorder is not None else 0
        t_end = foam.time + duration
        stuck = 0
        settled = False
        since_check = 0
        if resume is not None:  # a checkpoint's loop state (froth.interp.checkpoint)
            t_end, stuck, since_check, dt = (
                resume["t_end"],
                resume["stuck"],
                resume["since_check"],
                resume["dt"],
            )
        self._handover = False
        resampled = False
        if fallback and every:
            every, resampled = self._fallback_record(dt, resume is None)
        self.dt_min = min(getattr(self, "dt_min", dt), dt)
        self._progress_open(
            t_end, shear_mode, rate, short=int(math.ceil(duration / dt - 1e-9)) < 2 * CHUNK
        )
        # forward Euler takes the gas pressures from the areas (rkc's mode solves them)
        mode = (
            rkc.PRESSURE_GAS
            if fallback and self.pressure_mode == rkc.PRESSURE_GAS_IMPLICIT
            else None
        )
        prm = self._params(shear_mode, rate, amp, omega, t0, strain0, mode)
        loop = {"kernel": "explicit"} if fallback else {}
        try:
            while True:
                remaining = t_end - foam.time
                left = int(math.ceil(remaining / dt - 1e-6)) if remaining > 0 else 0
                if left <= 0:
                    break
                self._boundary(
                    {"t_end": t_end, "stuck": stuck, "since_check": since_check, "dt": dt, **loop}
                )
                if since_check >= RECHECK:
                    since_check = 0
                    if fallback:
                        if not self._explicit_stable(dt):
                            self._handover, self._handover_end = True, t_end
                            break
                    else:
                        dt = self._recheck(dt)
                    left = max(1, int(math.ceil(remaining / dt - 1e-6)))
                t_stop = self._stop(t_end)
                if t_stop < t_end:  # a frame is due first: this chunk lands on its time
                    remaining = t_stop - foam.time
                    left = max(1, int(math.ceil(remaining / dt - 1e-6)))
                self.dt_last = dt
                if every and not fallback:
                    every = self._row_every(dt)
                n = min(CHUNK, left)
                # land exactly on t_end: the last steps share what is left
                step_dt = remaining / left if left <= CHUNK else dt
                rows = np.zeros((n // max(every, 1) + 2 if every else 1, step.ROW_WIDTH))
                mass = foam.seg_mass
                pos = foam.pos
                periods = self.periods.copy()
                steps, status, nrows, t_new, strain_new, vmax, worst = step.run_chunk(
                    self._mesh(),
                    prm,
                    pos,
                    mass,
                    periods,
                    self.pressure,
                    float(step_dt),
                    float(foam.time),
                    float(foam.strain),
                    n,
                    float(tol),
                    every,
                    self.steps,
                    rows,
                    float(len(foam.t1_log)),
                )
                if foam.periods is not None:
                    foam.periods = periods
                    self.periods = periods
                foam.time, foam.strain = t_new, strain_new
                self.worst_area = max(self.worst_area, worst)
                self.steps += steps
                since_check += steps
                if fallback:
                    self.explicit_steps += steps
                    if steps:
                        self.stages_max = max(getattr(self, "stages_max", 0), 1)
                    self.evaluations = getattr(self, "evaluations", 0) + steps
                    if resampled:
                        self._resample(rows[:nrows])
                    else:
                        for r in rows[:nrows]:
                            self._put_row(r.tolist())
                        if nrows:  # (where RKC's resampling goes on after a handover)
                            self._last_row = rows[nrows - 1].copy()
                            self._next_record = self._last_row[_COL_T] + self._record_dt
                else:
                    for r in rows[:nrows]:
                        self._put_row(r.tolist())
                self._progress()
                if fallback and status == step.BLOWUP:
                    # (the kernel stopped before the step that failed): RKC goes on from here
                    self._handover, self._handover_end = True, t_end
                    break
                if status == step.BLOWUP and s.dt == "auto":
                    # the limits fell within the chunk (an unrelaxed foam's gas stiffness can
                    # in tens of steps): the kernel stopped before the step that failed, so go
                    # on from there at the step the limits give now, if it is shorter
                    new_dt = self._recheck(dt)
                    if (
                        math.isfinite(vmax)
                        and vmax * step_dt > s.l_min
                        and step_dt <= stability_limits(foam, s).binding()[1]
                    ):  # a stable step that moves too far: the motion, not an instability
                        new_dt = min(new_dt, MOTION_FRACTION * s.l_min / vmax)
                        self.dt_min = min(self.dt_min, new_dt)
                    if new_dt < BLOWUP_RETRY * step_dt:
                        dt = new_dt
                        since_check = 0
                        continue
                settled, stuck, _ = self._after_chunk(status, vmax, step_dt, steps, stuck)
                if settled:
                    break
        finally:
            self._progress_close()
        if self._handover:
            return False
        self._end_run()
        return settled

    def _fallback_record(self, dt: float, start: bool) -> tuple[int, bool]:
        """The record of forward Euler's steps under rkc: RKC's series, every record_every x
        dt_max (auto: 1e-4) of simulated time and at most an oscillation's period /
        steps_per_cycle (``_record_dt``). Returns (the kernel's steps between rows, whether
        its rows are resampled): where the spacing is a whole number k of steps the kernel
        writes every k-th step's row as it is (a capped step, dt_max: k = record_every, the
        rows of `integrator explicit`), else it writes rows about the spacing apart and
        RKC's linear resampling puts them on the spacing. ``start``: a new run (a resumed
        one has the resampling's state from its checkpoint)."""
        s = self.s
        cycle = cycle_step(s, getattr(self, "osc_period", None))
        if s.dt == "auto":  # a capped step: forward Euler's own spacing
            every = self._row_every(dt)
            if start:
                self._record_dt = every * dt
                self._next_record, self._last_row = self.foam.time, None
            return every, False
        spacing = min(float(s.record_every) * record_unit(s), cycle)
        if start:
            self._record_dt = spacing
            self._next_record, self._last_row = self.foam.time, None
        k = spacing / dt
        whole = round(k)
        if whole >= 1 and abs(k - whole) <= 1e-9 * k:
            return int(whole), False
        return max(1, int(math.floor(k))), True

    def _run_rkc(
        self, duration, shear_mode, rate, amp, omega, t0, strain0, tol, resume=None,
        go_on=False,
    ) -> bool:  # fmt: skip
        """The loop of ``run`` with RKC steps: the step adapts to ``accuracy`` (dt auto) or is
        the set dt; the stages follow the stiffness; topology is kept up between steps."""
        foam, s = self.foam, self.s
        record = self.recorder is not None
        t_end = foam.time + duration
        # the protocol's strain is strain0 + (rate (t - t0) or amp sin(omega (t - t0)))
        t_ref, strain_ref = (t0, strain0) if shear_mode == 2 else (foam.time, 0.0)
        if resume is not None:  # a checkpoint's loop state (froth.interp.checkpoint)
            t_end, t_ref, strain_ref = resume["t_end"], resume["t_ref"], resume["strain_ref"]
        prm = self._params(shear_mode, rate, amp, omega, t_ref, strain_ref)
        fixed_dt = s.dt != "auto"
        if not hasattr(self, "rkc_stats"):
            self.rkc_stats = np.zeros(7, np.int64)
        if not hasattr(self, "rho_state"):  # the measured stiffness ratio (rkc.RHO_EVERY)
            self.rho_state = np.zeros(3)
        # the controller's local tolerance: a tenth of the accuracy asked, measured so that
        # the quantities users fit (G, sigma_M, G', G'') land within it (docs/performance.md)
        accuracy = math.inf if fixed_dt else RKC_LOCAL_FRACTION * float(s.accuracy)
        h = float(s.dt) if fixed_dt else getattr(self, "h_next", 1e-4)
        if resume is not None:
            h = resume["h"]
        # the largest strain one step may take: the recorded series resolves the stress-strain
        # curve at least this finely
        speed = abs(rate) if shear_mode == 1 else abs(amp * omega) if shear_mode == 2 else 0.0
        # with dt auto: a dt_max that is set caps the step (dt_cap), as an oscillation's
        # period / steps_per_cycle does (a set dt longer than that was refused)
        cycle = cycle_step(s, getattr(self, "osc_period", None))
        h_max = float(s.dt) if fixed_dt else min(RKC_MAX_STEP, dt_cap(s), cycle)
        if speed > 0 and not fixed_dt:
            h_max = min(h_max, RKC_STRAIN_STEP / speed)
        len_scale = float(s.l_min)
        stuck = 0 if resume is None else resume["stuck"]
        settled = False
        # the kernel records every step; the series the user gets is sampled evenly in time,
        # every record_every x dt_max (the explicit scheme's default spacing; dt_max auto:
        # 1e-4), and at most period / steps_per_cycle in an oscillation, by linear
        # interpolation between steps: an evenly sampled series is what modulus, yield and
        # moduli fit (rows bunched around T1s, where the steps are short, would bias them)
        # (a resumed run has these from its checkpoint; one forward Euler handed over, from it)
        if resume is None and not (go_on and self.recorder is not None):
            self._record_dt = min(float(s.record_every) * record_unit(s), cycle)
            self._next_record = foam.time
            self._last_row = None
        self._progress_open(t_end, shear_mode, rate)
        try:
            while t_end - foam.time > 1e-12 * max(1.0, abs(t_end)):
                self._boundary(
                    {
                        "t_end": t_end,
                        "h": h,
                        "stuck": stuck,
                        "t_ref": t_ref,
                        "strain_ref": strain_ref,
                    }
                )
                rho_gas = self._gas_rho() if self.pressure_mode == 1 else 0.0
                h_step = h_max
                if s.diffusion > 0.0:
                    # the gas diffusion is a forward-Euler sub-step after each RKC step: its
                    # limit caps the step (the areas shrink as the foam coarsens: per chunk)
                    d_lim = diffusion_limit(foam, s, laplace=gas_implicit(s))
                    if fixed_dt and h_max > d_lim:
                        raise StabilityError(
                            f"dt = {h_max:.3g} is above the diffusion of gas stability limit "
                            f"{d_lim:.3g}; the gas diffusion's step would blow up",
                            hint=f"set dt auto, or set dt {s.safety * d_lim:.2g}",
                        )
                    h_step = min(h_max, s.safety * d_lim)
                mesh = self._mesh()
                local = local_events(foam.n_films, accuracy)
                rows = np.zeros((RKC_CHUNK + 1 if record else 1, step.ROW_WIDTH))
                events = np.empty((RKC_EVENTS, 9))
                periods = self.periods.copy()
                out = rkc.run_rkc(
                    mesh,
                    prm,
                    foam.pos,
                    foam.seg_mass,
                    periods,
                    self.pressure,
                    float(foam.time),
                    float(foam.strain),
                    float(self._stop(t_end, t2_in_kernel=True)),
                    float(h),
                    float(h_step),
                    accuracy,
                    len_scale,
                    float(rho_gas),
                    RKC_CHUNK,
                    float(tol),
                    rows,
                    float(len(foam.t1_log)),
                    record,
                    self.rkc_stats,
                    self.rho_state,
                    # the T1s in the kernel, but not in an equilibrium's dynamics (Python's
                    # swap_short_films refuses the T1s that would undo one made during it)
                    T1_LENGTH_FACTOR * float(s.l_min) if self.gained is None else 0.0,
                    math.inf if local else RKC_RESTART_STEP,
                    events,
                    rkc.GAS_CG_TOL,
                    -1.0 if local else min(T1_SLACK * accuracy, T1_SLACK_MAX),
                    T1_SHRINK_FLOOR if local else 0.0,
                )
                steps, evals, status, nrows, t_new, strain_new, h, vmax, worst, err, stages = out[
                    :11
                ]
                new_mesh, foam.pos, foam.seg_mass, n_split, n_merge, n_t1 = out[11:]
                if n_split or n_merge or n_t1:
                    self._adopt(new_mesh)
                    self.splits += n_split
                    self.merges += n_merge
                for row in events[:n_t1]:
                    event = T1Event(
                        time=float(row[0]),
                        strain=float(row[1]),
                        film=int(row[2]),
                        lost=(int(row[3]), int(row[4])),
                        gained=(int(row[5]), int(row[6])),
                        x=float(row[7]),
                        y=float(row[8]),
                    )
                    foam.t1_log.append(event)
                    self.t1_new.append(event)
                if fixed_dt:
                    h = float(s.dt)
                self.h_next = h
                if foam.periods is not None:
                    foam.periods = periods
                    self.periods = periods
                foam.time, foam.strain = t_new, strain_new
                self.worst_area = max(self.worst_area, worst)
                self.steps += steps
                self.evaluations = getattr(self, "evaluations", 0) + evals
                self.err_max = max(getattr(self, "err_max", 0.0), err)
                if steps:  # (h is the controller's next proposal; a step takes at most h_max)
                    self.dt_last = min(h, h_max)
                    self.dt_min = min(getattr(self, "dt_min", h), self.dt_last)
                    self.stages_max = max(getattr(self, "stages_max", 0), stages)
                self._resample(rows[:nrows])
                self._progress()
                settled, stuck, swapped = self._after_chunk(status, vmax, h, steps, stuck)
                if settled:
                    break
                if swapped and not fixed_dt and not local:
                    # a T1 is a discontinuity: start again from a small step (the controller
                    # grows it by up to 10x a step once the transient is resolved)
                    h = min(h, RKC_RESTART_STEP)
        finally:
            self._progress_close()
        self._end_run()
        return settled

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
        attrs = {k: v for k, v in self.__dict__.items() if k not in self._NOT_STATE}
        return {"attrs": attrs, "loop": dict(self._loop), "call": dict(self._call)}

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
        return False, stuck, swapped

    def _vanish(self) -> bool:
        """T2s (froth.kernel.t2): with gas diffusion on, every three-sided bubble whose
        area is below t2.area_threshold(l_min) is removed. Checked after each kernel call;
        ``_t2_due`` ends the calls before a bubble can vanish within one. True if one
        went."""
        foam, s = self.foam, self.s
        if (s.diffusion <= 0.0 and not self.any_free) or foam.n_bubbles == 0:
            return False
        limit = t2.area_threshold(s.l_min)
        done = 0
        while True:
            bubbles = [b for b in t2.t2_candidates(foam, limit) if t2.t2_reason(foam, b) is None]
            if s.diffusion <= 0.0:  # (free bubbles shrink by curvature; held ones cannot)
                bubbles = [b for b in bubbles if foam.target_area[b] == 0.0]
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
        the kernel's per-step rows (the T1 count is taken from the earlier row: it is a count)."""
        if self.recorder is None:
            return
        col_t, col_t1 = ROW_KEYS.index("t"), ROW_KEYS.index("t1")
        written = 0
        for r in raw:
            prev = self._last_row
            while self._next_record <= r[col_t] + 1e-12 * max(1.0, abs(r[col_t])):
                t = self._next_record
                if prev is None or r[col_t] - prev[col_t] <= 0.0 or t >= r[col_t]:
                    out = r.copy()
                else:
                    a = (t - prev[col_t]) / (r[col_t] - prev[col_t])
                    out = prev + a * (r - prev)
                    out[col_t1] = prev[col_t1]
                out[col_t] = t
                self._put_row(out.tolist())
                self._next_record += self._record_dt
                written += 1
                if written % RESAMPLE_CHECK == 0:  # (a long step between fine rows)
                    self._check_interrupt()
            self._last_row = r.copy()

    def _put_row(self, values: list) -> None:
        """A kernel row (floats in ROW_KEYS order), the T2 count appended (COLUMNS), to the
        recorder: as they are if it takes them (froth.record.Recorder.row_values), else as
        the {column: value} of any recorder."""
        rec = self.recorder
        values = [*values, float(len(self.foam.t2_log))]
        if hasattr(rec, "row_values"):
            rec.row_values(values)
        else:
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

    def _gas_rho(self) -> float:
        """The gas modes' rate for RKC's stage count, re-measured on the mesh when the time or
        the number of points has moved on (it changes slowly: areas are nearly fixed)."""
        foam = self.foam
        last = getattr(self, "_gas_at", None)
        if (
            last is None
            or foam.time - last[0] > RKC_GAS_RECHECK
            or abs(foam.n_points - last[1]) > 0.05 * last[1]
        ):
            self._gas_at = (foam.time, foam.n_points, RKC_GAS_SAFETY * gas_rate(foam, self.s))
        return self._gas_at[2]

    def _state_row(self) -> dict:
        """A record row of the current state (the kernel records at the start of steps)."""
        return state_row(self.foam, float(self.s.E_hat))

    def _recheck(self, dt: float) -> float:
        """The step to go on with, given the limits of the foam as it is now."""
        period = getattr(self, "osc_period", None)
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
        cycle = cycle_step(self.s, getattr(self, "osc_period", None))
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
                    foam=self.foam.copy(),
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
            hint=_blowup_hint(self.s, bool(short)),
            foam=self.foam.copy(),
        )

    # progress --------------------------------------------------------------------
    def _progress_open(
        self, t_end: float, shear_mode: int = 0, rate: float = 0.0, short: bool = False
    ) -> None:
        """A progress bar on a terminal (stderr) for a run to ``t_end`` in simulated time:
        ``t 209.1/1000``, the strain (``ε 0.42/5`` in a shear at a rate, the strain now in
        an oscillation), the T1s of this run, the elapsed and remaining wall time.
        ``short``: an explicit run of fewer than two chunks of steps shows none."""
        if not self.s.progress or short or not sys.stderr.isatty():
            return
        foam = self.foam
        t0 = float(foam.time)
        span = float(t_end) - t0
        if not span > 0:
            return
        strain_end = float(foam.strain) + rate * span if shear_mode == 1 else None
        self._bar_state = (t0, float(t_end), shear_mode, strain_end, len(foam.t1_log))
        self._bar = _progress_bar()(
            text=self._progress_text(),
            total=span,
            desc=self.label,
            delay=PROGRESS_DELAY,
            mininterval=PROGRESS_MININTERVAL,
            miniters=0,  # (the updates are fractions of the total time, not counts)
            file=sys.stderr,
            leave=False,
            bar_format="{desc} {percentage:3.0f}%|{bar:12}| {text} [{elapsed}<{remaining}]",
        )

    def _progress_text(self) -> str:
        _, t_end, shear_mode, strain_end, t1_start = self._bar_state
        foam = self.foam
        return progress_postfix(
            float(foam.time),
            t_end,
            float(foam.strain) if shear_mode else None,
            strain_end,
            len(foam.t1_log) - t1_start,
        )

    def _progress(self) -> None:
        if self._bar is None:
            return
        t0 = self._bar_state[0]
        now = float(self.foam.time)
        self._bar.text = self._progress_text()
        self._bar.update(min(max(now - t0, 0.0), self._bar.total) - self._bar.n)

    def _progress_close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def summary(self, command: str, dt: float, why: str, **extra) -> dict:
        out = {
            "command": command,
            "steps": self.steps,
            "dt": float(getattr(self, "dt_last", dt)),  # the step in use at the end
            "dt_min": float(getattr(self, "dt_min", dt)),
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
            out["t2"] = len(self.foam.t2_log) - getattr(self, "t2_start", 0)
            out["t2_total"] = len(self.foam.t2_log)
        if self.s.integrator == "rkc":
            out["evaluations"] = int(getattr(self, "evaluations", 0))
            out["stages_max"] = int(getattr(self, "stages_max", 0))
            st = getattr(self, "rkc_stats", np.zeros(7, np.int64))
            out["step_set_by"] = {
                "error": int(st[0]),
                "shrink": int(st[1]),
                "dt_max": int(st[2]),
                "rejected": int(st[3]),
                "accepted_by_positions": int(st[4]),
                "accepted_by_stress": int(st[5]),
                "cyclic_exchange": int(st[6]),  # capped by the cyclic Eq. 5's rotation
            }
            out["accuracy"] = float(self.s.accuracy)
            # the largest accepted local error estimate (the kernel's is a fraction of the
            # local tolerance under error control, the error itself under a set dt)
            local = RKC_LOCAL_FRACTION * float(self.s.accuracy)
            err = float(getattr(self, "err_max", 0.0))
            explicit = int(getattr(self, "explicit_steps", 0))
            if explicit < self.steps:  # (forward Euler's steps estimate none)
                out["error_estimate"] = err if self.s.dt != "auto" else err * local
            if self.s.dt != "auto" and err > local:
                out["warning"] = _fixed_dt_warning(float(self.s.dt), err, local, self.s)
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
            f"their time error, about {getattr(self, 'explicit_error', 0.0):.2g} of the stress "
            f"at most, is within accuracy {float(s.accuracy):g}"
        )
        kernel = "explicit"
        name, value = stability_limits(self.foam, s).binding()
        out = {
            "dt_reason": f"{what}: forward Euler steps under rkc (binding limit {name} = {value:.3g})"
        }
        if getattr(self, "handed_over", False):
            kernel = "explicit, then rkc"
            reason += (
                f"; after {explicit} of them the limits fell below the step (or a step blew "
                "up) and RKC took the rest"
            )
        if kernel != "explicit":
            out = {}
        return {**out, "kernel": kernel, "explicit_steps": explicit, "kernel_reason": reason}


def _fixed_dt_warning(dt: float, err: float, local: float, settings: Settings) -> str:
    """What a set dt under RKC that missed the accuracy says: its largest local error estimate
    against the local tolerance dt auto keeps, and a step that would meet it (the local error
    of RKC's embedded estimate grows as h^3, rkc.f, while it is small: an estimate of order 1
    or more says only that the step is far too long)."""
    fix = "set dt auto"
    if err < 1.0:
        fix += f" (or a dt below about {0.8 * dt * (local / err) ** (1.0 / 3.0):.2g})"
    return (
        f"dt = {dt:g} is set under rkc: a fixed step, and its local error estimate reached "
        f"{err:.3g}, above the {local:.3g} that dt auto keeps for accuracy "
        f"{float(settings.accuracy):g}: the results are less accurate than asked; {fix}"
    )


def _blowup_hint(settings: Settings, blocked: bool) -> str:
    """What to try after a blow-up: a smaller or an automatic step, or, where the step was
    chosen already and a film that could not T1 shrank away, what would let it swap."""
    if settings.dt != "auto":
        return "set dt auto, or a smaller dt"
    if blocked:
        return (
            "the step was chosen already (dt auto): the film's T1 is what is missing; a foam "
            "with more bubbles gives every film four distinct neighbours"
        )
    if settings.integrator == "rkc":
        return "set a smaller accuracy, or a set dt"
    return "set a smaller dt"


def _check_mesh(foam: Foam, settings: Settings) -> None:
    """A foam to evolve, and one l_min can resolve: l_min is the T1 length, and where it is
    longer than the mean bubble's size sqrt(A_av) every film is shorter than it, so the
    remesh and the T1s cannot bring the mesh back (l_min = 5e5 on a unit box: areas off the
    box by 3.7e-4, the mesh tangled, docs/extremes-matrix.md). A foam merely finer than l_min
    in places is noted by its generator (froth.mesh.generate.resolution_note) and runs."""
    if foam.n_segments == 0:
        raise FrothError("there is no foam to evolve: load or generate one first")
    if foam.n_bubbles:
        size = math.sqrt(mean_area(foam))
        if settings.l_min > size:
            raise FrothError(
                f"l_min = {settings.l_min:g} is longer than the bubbles' size sqrt(A_av) = "
                f"{size:.3g}: every film would be shorter than the T1 length",
                hint=f"set l_min {0.07 * size:.2g} and l_max {0.4 * size:.2g} (the paper's "
                "0.021 and 0.12 at A_av = 0.09), or make the bubbles larger",
            )


def _dynamics_burst(run: _Run, dt: float) -> None:
    """Run the dynamics for EQUILIBRIUM_BURST with the equilibrium's own T1 guard lifted (its
    blocked films must be free to swap in time), then start the guard afresh."""
    run.blocked -= run.undo
    run.gained = None
    if run.any_free:
        run._vanish()  # (a free grain whose film a T1 could not take goes first: by a T2)
    run._prepare()
    run.run(EQUILIBRIUM_BURST, dt)
    run.gained, run.undo = set(), set()


def _equilibrium(run: _Run, tol: float, dt: float) -> dict:
    """Bring the foam to rest by minimisation (froth.kernel.minimize: Newton on the
    constrained energy), keeping the mesh up between Newton solves (splits, merges, T1s) until
    the force residual is below ``tol`` (units of gamma_eq) on a mesh that needs no change.

    Where Newton stalls (far from any minimum: a raw Voronoi foam) the dynamics runs for a
    short burst and Newton starts again; where no energy describes the rest state
    (vertex_pressure off, or per-film tensions with exchange), the dynamics runs until the
    fastest point is slower than tol (at most max_time), as the paper's scheme would."""
    foam, s = run.foam, run.s
    rounds = iterations = bursts = 0
    residual = math.inf
    note = None
    run.gained, run.undo = set(), set()
    while True:
        if run.interrupt is not None and run.interrupt.is_set():
            raise FrothInterrupted(
                f"interrupted while equilibrating (residual {residual:.3g}); the foam is intact"
            )
        rounds += 1
        out = minimize.equilibrate(
            foam, s, tol, interrupt=run.interrupt, blocked=run.blocked, defer_remesh=True
        )
        iterations += int(out["iterations"])
        residual = float(out["residual"])
        status = out["status"]
        if run.any_free and run._vanish():
            continue  # (free grains Newton shrank away, by curvature: T2s, then Newton again)
        if status == minimize.CONVERGED:
            if len(out["pressures"]) == len(run.pressure):
                run.pressure = np.asarray(out["pressures"], dtype=float)
            if not run._topology():
                break  # at rest on a mesh that needs nothing: done
        elif status == minimize.TOPOLOGY:
            run._topology()
        elif status == minimize.UNSUPPORTED:
            note = f"Newton cannot solve for this rest state ({out['reason']}): relaxed in time"
            settled = run.run(float(s.max_time), dt, tol=tol)
            if not settled:
                note += f"; stopped at max_time = {s.max_time:g} before settling"
            return {"settled": settled, "method": "dynamics", "note": note}
        else:  # stalled: let the dynamics carry the foam nearer a minimum, then Newton again
            bursts += 1
            _dynamics_burst(run, dt)
        if rounds % EQUILIBRIUM_CHURN == 0 and status != minimize.CONVERGED:
            # many rounds and no rest: a sequence of T1s that Newton keeps undoing; let the
            # dynamics take the foam through it, then Newton again with a fresh T1 history
            bursts += 1
            _dynamics_burst(run, dt)
        if rounds >= EQUILIBRIUM_ROUNDS:
            note = (
                f"stopped after {rounds} rounds of Newton and mesh upkeep (residual "
                f"{residual:.3g}, asked {tol:g}): the mesh keeps changing"
            )
            break
    if run.recorder is not None:
        run.recorder.row(run._state_row())
    if run.frames is not None:
        run.frames.settled(foam)
    found = {
        "settled": residual < tol and note is None,
        "method": "newton",
        "residual": residual,
        "newton_iterations": iterations,
        "rounds": rounds,
        "dynamics_bursts": bursts,
    }
    if note:
        found["note"] = note
    return found


def swap_short_films(
    foam: Foam, l_min: float, blocked: set, gained: set | None, undo: set
) -> tuple[list, bool]:
    """The T1s the mesh asks for: every one-segment film shorter than l_min is swapped
    (``topology.t1``, logged in foam.t1_log) unless a T1 there is impossible (then it joins
    ``blocked``) or it is in ``blocked``. With ``gained`` (the bubble pairs the T1s of one
    equilibrium have joined; None outside one) a T1 that would undo one made during it is
    refused: near a T1 both topologies may want the film shorter than l_min, and the swaps
    would never end; the film is kept short, in ``blocked`` and ``undo``, until it collapses
    below minimize.COLLAPSE x l_min (then the undo is real and is made). Returns (the events,
    whether a film was newly blocked or refused). The one T1 guard of the dynamics' upkeep
    (``_Run._topology``) and of ``settle``."""
    events = []
    refused = False
    batch = T1Batch(foam)  # each T1 at the cost of its films (froth.kernel.t1_batch)
    try:
        for f in topology.t1_candidates(foam, l_min):
            f = int(f)
            length = topology.segment_lengths(foam, [foam.film_start[f]])[0]
            if length >= l_min:  # an earlier swap of this pass moved it
                continue
            collapsed = f in undo and length < minimize.COLLAPSE * l_min
            if f in blocked and not collapsed:
                continue
            if batch.reason(f) is not None:
                blocked.add(f)
                refused = True
                continue
            if gained is not None:
                pair = frozenset((int(foam.film_left[f]), int(foam.film_right[f])))
                if pair in gained and not collapsed:
                    blocked.add(f)  # would undo a T1 of this equilibrium: keep it (short)
                    undo.add(f)
                    refused = True
                    continue
            blocked.discard(f)
            undo.discard(f)
            event = batch.swap(f, T1_LENGTH_FACTOR * l_min)
            foam.t1_log.append(event)
            events.append(event)
            if gained is not None:
                gained.add(frozenset(event.gained))
    finally:
        batch.close()
    return events, refused


def settle(
    foam: Foam, settings: Settings, tol: float = 1e-10, counts=None, max_rounds: int = 1000
) -> dict:
    """Newton to rest with the simplest mesh upkeep, no recorder: ``minimize.equilibrate``
    until converged, remeshing and swapping between calls when it asks (status topology);
    within one call a T1 that would undo one made earlier is blocked instead, as a
    quasi-static caller must, unless the film then collapses below COLLAPSE x l_min (which
    equilibrate hands back). ``counts``, if given, gains ``iterations``, ``rounds``, ``t1``.
    Returns the last equilibrate result. (``relax(until=)`` is the full protocol: dynamics
    bursts, records, notes; this loop is what bench/equilibrium.py and the tests time.)"""
    blocked: set[int] = set()
    gained: set[frozenset] = set()
    undo: set[int] = set()
    l_curve = CURVE_FACTOR * settings.l_min if settings.curved_films else math.inf
    counts = counts if counts is not None else {}
    for key in ("iterations", "rounds", "t1"):
        counts.setdefault(key, 0)
    for _ in range(max_rounds):
        r = minimize.equilibrate(foam, settings, tol, blocked=blocked)
        counts["iterations"] += r["iterations"]
        counts["rounds"] += 1
        if r["status"] != "topology":
            return r
        topology.remesh(foam, settings.l_min, settings.l_max, l_curve)
        events, _ = swap_short_films(foam, settings.l_min, blocked, gained, undo)
        counts["t1"] += len(events)
        topology.reduce_box(foam)
        topology.rewrap(foam)
    raise FrothError(f"the mesh kept changing ({max_rounds} rounds of Newton and upkeep)")


def relax(
    foam: Foam,
    settings: Settings,
    time=None,
    until=None,
    *,
    recorder=None,
    interrupt=None,
    method: str = "newton",
    frames=None,
    checkpoint=None,
) -> dict:
    """Evolve without strain for a time ``time``, or to rest: with ``until`` the equilibrium
    is solved for (method "newton": force residual below ``until``, in gamma_eq) or, with
    method "speed", the dynamics runs until the fastest point is slower than ``until`` (at most
    settings.max_time) — the rule of froth before the minimiser, which the paper scripts'
    starting-foam recipe keeps."""
    _check_mesh(foam, settings)
    before = energy(foam, float(settings.E_hat))  # `relax until` reports the change
    if (time is None) == (until is None):
        raise FrothError("relax needs a time T or `until TOL`")
    if time is not None:
        if not time >= 0:
            raise FrothError(f"relax time must be non-negative, not {time}")
        _check_affordable(foam, settings, "relax", float(time))
    run = _Run(foam, settings, recorder, interrupt, "relax", frames)
    run._topology()
    dt, why = choose_dt(foam, settings)
    if time is not None:
        _timed(run, checkpoint, "relax", dt, why, {}, duration=float(time), dt=dt)
        return run.summary("relax", dt, why)
    if not until > 0:
        raise FrothError(f"relax until needs a positive tolerance, not {until}")
    if method == "speed":
        settled = run.run(float(settings.max_time), dt, tol=float(until))
        found = {"settled": settled, "method": "dynamics"}
        if not settled:
            found["note"] = f"stopped at max_time = {settings.max_time:g} before settling"
        return run.summary("relax", dt, why, **found)
    if method != "newton":
        raise FrothError(f"relax method is newton or speed, not {method!r}")
    found = _equilibrium(run, float(until), dt)
    return newton_report(run.summary("relax", dt, why, **found), before, foam, settings)


# what only a time-stepped run has: a Newton equilibrium that took no dynamics burst reports
# none of it (its steps, step sizes, clock and error estimate would all be zeros)
DYNAMICS_KEYS = (
    "steps", "dt", "dt_min", "dt_reason", "time", "integrator", "evaluations", "stages_max",
    "step_set_by", "accuracy", "error_estimate",
)  # fmt: skip


def newton_report(out: dict, before: float, foam: Foam, settings: Settings) -> dict:
    """`relax until`'s report: what the minimiser did (newton_iterations, rounds of Newton and
    mesh upkeep, the force residual reached, the energy before, after and its change) and,
    only when the dynamics ran (dynamics_bursts > 0, or the rest state was relaxed in time),
    the time-stepping fields."""
    if out.get("method") != "newton":
        return out
    after = energy(foam, float(settings.E_hat))
    out["energy_before"] = float(before)
    out["energy"] = float(after)
    out["energy_change"] = float(after - before)
    if int(out.get("dynamics_bursts", 0)) == 0:
        for key in DYNAMICS_KEYS:
            out.pop(key, None)
    return out


def shear(
    foam: Foam,
    settings: Settings,
    strain,
    rate=None,
    *,
    recorder=None,
    interrupt=None,
    frames=None,
    checkpoint=None,
) -> dict:
    """Simple shear x += strain * y. With a rate: the paper's protocol (an affine increment
    rate*dt every step, relaxation every step). Without: one quasi-static step, the affine
    strain at once and then relaxation until settings.relax_tol."""
    walls.check_scene(foam, settings, "shear")
    _check_mesh(foam, settings)
    if foam.periods is None:
        raise FrothError("shear needs a torus (the box is sheared with the foam)")
    strain = float(strain)
    if rate is None:
        F = np.array([[1.0, strain], [0.0, 1.0]])
        foam.pos = foam.pos @ F.T
        foam.periods = foam.periods @ F.T
        foam.strain += strain
        run = _Run(foam, settings, recorder, interrupt, "shear", frames)
        run._topology()
        dt, why = choose_dt(foam, settings)
        found = _equilibrium(run, float(settings.relax_tol), dt)
        return run.summary("shear", dt, why, quasi_static=True, **found)
    rate = float(rate)
    if not rate > 0:
        raise FrothError(f"shear rate must be positive, not {rate}")
    _check_affordable(foam, settings, "shear", abs(strain) / rate)
    run = _Run(foam, settings, recorder, interrupt, "shear", frames)
    run._topology()
    dt, why = choose_dt(foam, settings)
    _timed(
        run,
        checkpoint,
        "shear",
        dt,
        why,
        {"rate": rate},
        duration=abs(strain) / rate,
        dt=dt,
        shear_mode=1,
        rate=math.copysign(rate, strain),
    )
    return run.summary("shear", dt, why, rate=rate)


def oscillate(
    foam: Foam,
    settings: Settings,
    amp,
    omega,
    cycles,
    *,
    recorder=None,
    interrupt=None,
    frames=None,
    checkpoint=None,
) -> dict:
    """Oscillatory shear strain = strain0 + amp sin(omega (t - t0)) for ``cycles`` periods,
    omega the angular frequency."""
    walls.check_scene(foam, settings, "oscillate")
    _check_mesh(foam, settings)
    if foam.periods is None:
        raise FrothError("oscillate needs a torus")
    amp, omega = float(amp), float(omega)
    if not omega > 0:
        raise FrothError(f"oscillate needs a positive angular frequency, not {omega}")
    if not cycles > 0:
        raise FrothError(f"oscillate needs a positive number of cycles, not {cycles}")
    check_cycle_dt(settings, 2 * math.pi / omega)  # (before anything changes)
    duration = float(cycles) * 2 * math.pi / omega
    _check_affordable(foam, settings, "oscillate", duration)
    run = _Run(foam, settings, recorder, interrupt, "oscillate", frames)
    run.osc_period = 2 * math.pi / omega
    run._topology()
    dt, why = choose_dt(foam, settings, run.osc_period)
    extra = {"amp": amp, "omega": omega, "cycles": cycles}
    _timed(
        run,
        checkpoint,
        "oscillate",
        dt,
        why,
        extra,
        duration=duration,
        dt=dt,
        shear_mode=2,
        amp=amp,
        omega=omega,
        t0=foam.time,
        strain0=foam.strain,
    )
    return run.summary("oscillate", dt, why, **extra)


def _timed(
    run: _Run,
    checkpoint,
    command: str,
    step_dt: float,
    why: str,
    extra: dict,
    resume: dict | None = None,
    **args,
):
    """The time-stepped run of a protocol, with the checkpoint hook at its chunk boundaries
    (and what ``resume`` needs to finish it: the arguments and the summary's); ``resume``, a
    snapshot's loop state to go on from."""
    run.checkpoint = checkpoint
    run._call = {"command": command, "dt": step_dt, "why": why, "extra": extra, "args": args}
    try:
        run.run(**args, resume=resume)
    finally:
        run.checkpoint = None


def resume(
    foam: Foam,
    settings: Settings,
    state: dict,
    *,
    recorder=None,
    interrupt=None,
    frames=None,
    checkpoint=None,
) -> dict:
    """Finish a protocol from ``_Run.snapshot()`` taken at a chunk boundary (the foam as it
    was then): the same steps, rows, frames and summary as the run that was checkpointed
    (``frames``: the trajectory writer as it was then, froth.trajectory)."""
    run = _Run.__new__(_Run)
    run.__dict__.update(state["attrs"])
    run.cons = walls.kernel_cons(foam)
    run.foam, run.s, run.recorder, run.interrupt = foam, settings, recorder, interrupt
    run.frames = frames
    run.started, run._bar = _time.perf_counter(), None
    if foam.periods is not None:
        run.periods = foam.periods  # the run shares the foam's box (see _prepare)
    call = state["call"]
    _timed(
        run,
        checkpoint,
        call["command"],
        call["dt"],
        call["why"],
        call["extra"],
        resume=state["loop"],
        **call["args"],
    )
    return run.summary(call["command"], call["dt"], call["why"], **call["extra"])
