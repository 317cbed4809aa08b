"""The forward-Euler driver of a run (``set integrator explicit``, and the steps RKC hands to
forward Euler where a set or capped step is within the accuracy): kernel calls of CHUNK steps
(froth.kernel.step.run_chunk), the stability limits rechecked every RECHECK steps, a blow-up
retried from the last good state at a shorter step (BLOWUP_RETRY, MOTION_FRACTION).
"""

from __future__ import annotations

import math

import numpy as np

from froth.kernel import (
    modes,
    step,
)
from froth.kernel.limits import (
    stability_limits,
)
from froth.kernel.run_state import COL_T
from froth.kernel.step_choice import RKC_MAX_STEP, RKC_STRAIN_STEP, cycle_step, strain_speed
from froth.settings import record_unit

CHUNK = 500  # steps per kernel call: interrupts and progress are seen this often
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
# forward Euler's relative time error in the stress is about FE_ERROR x dt x (1 / T_lambda +
# the strain rate), with room: measured on voronoi 16 seed 1 (T_lambda = 1/16) against RKC at
# accuracy 1e-9, 1.9e-6 at dt 1e-5 and 9.7e-6 at 5e-5 in `relax 0.05` (0.012 of dt /
# T_lambda), 1.0e-5 at dt 1e-5 in `shear 0.05 rate 10` (0.039 of dt (1 / T_lambda + rate));
# 4e-6 at dt 1e-4 on docs/convergence.md's 40 bubbles (0.0036). Under rkc a set or capped
# step is taken by forward Euler only where this is within `accuracy` (``explicit_step``)
FE_ERROR = 0.1


class ExplicitDriver:
    """The forward-Euler part of ``froth.kernel.run.Run``: ``explicit_step`` (whether a set or
    capped step may be taken by forward Euler under rkc), ``_run_explicit`` (the loop) and the
    record rows of a run handed over between the integrators (``_fallback_record``).
    """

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
        if s.integrator != "rkc" or self.pressure_mode == modes.PRESSURE_EXACT:
            return None
        cycle = cycle_step(s, self.osc_period)
        speed = strain_speed(shear_mode, rate, amp, omega)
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
        shear_mode=modes.SHEAR_NONE,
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
        self.dt_min = min(self.dt_min, dt)
        self._progress_open(
            t_end, shear_mode, rate, short=int(math.ceil(duration / dt - 1e-9)) < 2 * CHUNK
        )
        # forward Euler takes the gas pressures from the areas (rkc's mode solves them)
        mode = (
            modes.PRESSURE_GAS
            if fallback and self.pressure_mode == modes.PRESSURE_GAS_IMPLICIT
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
                    step.Chunk(
                        dt=float(step_dt),
                        time=float(foam.time),
                        strain=float(foam.strain),
                        nsteps=int(n),
                        tol=float(tol),
                        record_every=int(every),
                        step_offset=int(self.steps),
                    ),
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
                        self.stages_max = max(self.stages_max, 1)
                    self.evaluations = self.evaluations + steps
                    if resampled:
                        self._resample(rows[:nrows])
                    else:
                        self._put_rows(rows[:nrows])
                        if nrows:  # (where RKC's resampling goes on after a handover)
                            self._last_row = rows[nrows - 1].copy()
                            self._next_record = self._last_row[COL_T] + self._record_dt
                else:
                    self._put_rows(rows[:nrows])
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
        cycle = cycle_step(s, self.osc_period)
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
