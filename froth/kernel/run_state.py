"""A run's state, named: ``RunState`` lists every attribute of a protocol run
(froth.kernel.run.Run) that a checkpoint keeps, with its default. It is the checkpoint's
schema: ``Run.snapshot()`` writes these fields and no others, and a resumed run is rebuilt
from them (a checkpoint that lacks a field written by a later froth gets its default; one
with a field this froth does not know is refused, naming it). The objects a run is handed
(the foam, the settings, the recorder, the frames, the interrupt, the checkpoint hook) and the
wall clock are not state. ROW_KEYS is the kernels' record row: docs/contract.md's columns but
the last (T2s happen between kernel calls, so ``_put_rows`` appends their count).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from froth.errors import FrothError
from froth.kernel import modes, step
from froth.record import COLUMNS

# the kernels' record row (froth.kernel.step.ROW_WIDTH floats), docs/contract.md's columns
# but the last: T2s happen between kernel calls, so ``_put_rows`` appends their count
ROW_KEYS = COLUMNS[:-1]
assert COLUMNS[-1] == "t2" and len(ROW_KEYS) == step.ROW_WIDTH
COL_T = ROW_KEYS.index("t")


@dataclass(eq=False)
class RunState:
    """Every attribute of a run that a checkpoint keeps, with its default (the value a run
    has before the part that sets it has run). ``Run.__init__`` sets the physics and the
    per-segment arrays; the integrators set the rest as they go."""

    # the physics of the run, fixed at its start
    label: str = ""
    pressure_mode: int = modes.PRESSURE_NONE
    any_free: bool = False  # a bubble without a target area (free: no gas, pressure 0)
    gas_c: np.ndarray | None = None  # each bubble's gas constant C_b
    p_out: float = 0.0  # the pressure outside an open foam
    pressure: np.ndarray | None = None  # the bubbles' pressures (exact pressure's multipliers)
    a_av: float = 1.0
    box_area: float = 0.0  # the area the stress is divided by
    dm: float = 0.0  # Eq. 5's D_m
    l_curve: float = math.inf  # films longer than this always have an interior point
    osc_period: float | None = None  # an oscillation's period: it caps the step and the spacing
    # the per-segment arrays derived from the foam (``Run._prepare``, after topology changes)
    seg_gamma0: np.ndarray | None = None
    seg_left: np.ndarray | None = None
    seg_right: np.ndarray | None = None
    seg_single: np.ndarray | None = None
    ring: np.ndarray | None = None  # the cyclic exchange's vertex rings, or (0, 3)
    periods: np.ndarray | None = None  # the box (the foam's own array, shared)
    # the mesh upkeep between kernel calls
    blocked: set = field(default_factory=set)  # films whose T1 was refused
    gained: set | None = None  # during an equilibrium: bubble pairs its T1s joined
    undo: set = field(default_factory=set)
    t1_new: list = field(default_factory=list)
    t2_start: int = 0  # the T2 log's length at the start
    splits: int = 0
    merges: int = 0
    # the integrators' counts and what they carry from one kernel call to the next
    steps: int = 0
    worst_area: float = 0.0
    evaluations: int = 0  # of the right-hand side
    stages_max: int = 0
    err_max: float = 0.0  # the largest accepted error estimate (a set dt under rkc)
    explicit_steps: int = 0  # forward-Euler steps (under rkc: where a set step allowed them)
    explicit_error: float = 0.0  # forward Euler's estimated relative time error
    handed_over: bool = False  # forward Euler handed the run to RKC
    dt_last: float | None = None  # the step in use at the end (None: no step yet)
    dt_min: float = math.inf
    h_next: float = 1e-4  # RKC's next step
    rkc_stats: np.ndarray | None = None  # run_rkc's counters (its ``stats``)
    # the bubbles the last RKC call asks to be removed now (rkc.Outcome.t2_pick's indices)
    t2_pick: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    rho_state: np.ndarray | None = None  # the measured stiffness ratio (stiffness.RHO_EVERY)
    _gas_at: tuple | None = None  # (time, points, rate) of the last gas-rate measurement
    _handover: bool = False
    _handover_end: float = 0.0
    # the record's cadence
    _record_dt: float = 0.0
    _next_record: float = 0.0
    _last_row: np.ndarray | None = None
    _bar_state: tuple | None = None  # the progress bar's start and totals


STATE = tuple(f.name for f in fields(RunState))


def state_of(run: RunState) -> dict:
    """The checkpoint's record of ``run``: each of RunState's fields, by name."""
    return {name: getattr(run, name) for name in STATE}


def put_state(run: RunState, attrs: dict) -> None:
    """Set ``run``'s state from a checkpoint's record of it: a field the record lacks (written
    by an earlier froth) gets its default; a name RunState does not have is refused."""
    unknown = sorted(set(attrs) - set(STATE))
    if unknown:
        raise FrothError(
            "cannot resume: the checkpoint's run state has fields this froth does not know "
            f"({', '.join(unknown)}): it was written by another version of froth"
        )
    RunState.__init__(run)  # (every field at its default)
    for name, value in attrs.items():
        setattr(run, name, value)
