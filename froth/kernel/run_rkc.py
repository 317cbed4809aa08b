"""The RKC driver of a run (``set integrator rkc``, the default): kernel calls of at most
RKC_CHUNK steps and RKC_EVENTS T1s (froth.kernel.rkc.run_rkc), the step and the stiffness
carried across calls, T1s landed on or done at step ends (docs/physics.md, "Local events at
step ends": T1_SLACK, T1_SHRINK_FLOOR), the gas modes' rate measured (RKC_GAS_SAFETY).
"""

from __future__ import annotations

import math
import os

import numba
import numpy as np

from froth.errors import StabilityError
from froth.kernel import (
    modes,
    parallel,
    pressures,
    rkc,
    step,
    t2,
)
from froth.kernel.limits import (
    diffusion_limit,
    gas_rate,
)
from froth.kernel.settle import T1_LENGTH_FACTOR
from froth.kernel.step_choice import (
    RKC_MAX_STEP,
    RKC_STRAIN_STEP,
    cycle_step,
    gas_implicit,
    local_events,
    strain_speed,
)
from froth.mesh.foam import T1Event
from froth.settings import dt_cap, record_unit


def extras_of(mesh: step.Mesh, prm: step.Params) -> bool | None:
    """``rkc.run_rkc``'s extras: None for a scene with none of walls, pressure exact, the
    cyclic exchange and gas diffusion (their code then stays out of the compiled kernel: one
    compile of the plain kernel, a second, of the whole one, for a scene that has any)."""
    plain = (
        mesh.cons.point.shape[0] == 0
        and mesh.ring.shape[0] == 0
        and prm.pressure_mode != modes.PRESSURE_EXACT
        and prm.diffusion == 0.0
    )
    return None if plain else True


def par_of(mesh: step.Mesh, extras: bool | None, threads: int) -> bool | None:
    """``rkc.run_rkc``'s par: True (the stages and the evaluations on ``threads`` cores,
    froth.kernel.parallel, numba set to that many) for a plain scene (extras None) of at least
    parallel.PAR_POINTS points given 2 threads or more, None otherwise (the serial kernel; the
    parallel one is then not compiled). The parallel kernel gives the serial one's bits, so
    the choice does not move a result. threads: at most the cores numba has (1, the
    default: the serial kernel); 0: the cores the load leaves free (``free_cores``)."""
    if extras is not None or len(mesh.is_vertex) < parallel.PAR_POINTS:
        return None
    cores = numba.config.NUMBA_NUM_THREADS
    n = free_cores(cores) if threads <= 0 else min(int(threads), cores)
    if n < 2:
        return None
    # GNU OpenMP's threads spin after each parallel region, taking the core the serial code
    # between regions needs: the 10,000-bubble shear took 18.1 s on 2 threads spinning and
    # 4.5 s waiting passively (load 3.3; docs/performance.md). Read when numba first starts
    # its threads (below), and a user's own setting kept
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    numba.set_num_threads(n)
    return True


def free_cores(cores: int) -> int:
    """The cores other work leaves free, by the 1-minute load average less this run's own
    core, at least 1: a parallel region waits at its end for its slowest thread, and where
    the cores are taken a thread waits for its time slice (measured at load 7-8 on 2 cores:
    the 10,000-bubble shear 4x slower on 2 threads than on 1, docs/performance.md)."""
    try:
        load = os.getloadavg()[0]
    except OSError:
        return cores
    return max(1, min(cores, int(cores - max(0.0, load - 1.0) + 0.5)))


RKC_CHUNK = 100  # RKC steps per kernel call (each of several stages)
RKC_EVENTS = 64  # T1s one RKC kernel call may do (then it hands back)
RKC_GAS_SAFETY = 1.2  # the gas modes' rate from power iteration, with room
RKC_GAS_RECHECK = 0.05  # simulated time between re-measurements of the gas rate
# T1s under error control (docs/physics.md, "Local events at step ends"): while one T1 weighs
# in the recorded stress (1 / films) at least the local tolerance, the step lands on it (ends
# just past l_min, slack T1_SLACK x the tolerance, at most T1_SLACK_MAX) and restarts from at
# most RKC_RESTART_STEP after it; in a foam of more films than 1 / the tolerance (3,333 bubbles
# at the default accuracy) T1s are done at the ends of the steps that take their films below
# l_min, the step and the controller's memory go on, and a segment may shrink to
# T1_SHRINK_FLOOR x l_min in a step (checked after the step: rkc.shrink_after)
RKC_RESTART_STEP = 1e-3
# where T1s are done at step ends, the step after one is not cut (inf; a finite value caps it
# and resets the controller's memory as after a landing: bench/landing.py's ends_restart)
RKC_LOCAL_RESTART = math.inf
T1_SLACK = 200.0
T1_SLACK_MAX = 0.5
T1_SHRINK_FLOOR = 0.25
RKC_LOCAL_FRACTION = 0.1  # the local error tolerance, as a fraction of the accuracy asked


class RkcDriver:
    """The RKC part of ``froth.kernel.run.Run``: ``_run_rkc`` (the loop of kernel calls) and
    ``_gas_rho`` (the gas modes' stiffness, measured again every RKC_GAS_RECHECK of time).
    """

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
        t_ref, strain_ref = (
            (t0, strain0) if shear_mode == modes.SHEAR_OSCILLATE else (foam.time, 0.0)
        )
        if resume is not None:  # a checkpoint's loop state (froth.interp.checkpoint)
            t_end, t_ref, strain_ref = resume["t_end"], resume["t_ref"], resume["strain_ref"]
        prm = self._params(shear_mode, rate, amp, omega, t_ref, strain_ref)
        fixed_dt = s.dt != "auto"
        if self.rkc_stats is None:
            self.rkc_stats = np.zeros(rkc.N_STATS, np.int64)
        if self.rho_state is None:  # the measured stiffness ratio (stiffness.RHO_EVERY)
            self.rho_state = np.zeros(3)
        # the controller's local tolerance: a tenth of the accuracy asked, measured so that
        # the quantities users fit (G, sigma_M, G', G'') land within it (docs/performance.md)
        accuracy = math.inf if fixed_dt else RKC_LOCAL_FRACTION * float(s.accuracy)
        h = float(s.dt) if fixed_dt else self.h_next
        if resume is not None:
            h = resume["h"]
        # the largest strain one step may take: the recorded series resolves the stress-strain
        # curve at least this finely
        speed = strain_speed(shear_mode, rate, amp, omega)
        # with dt auto: a dt_max that is set caps the step (dt_cap), as an oscillation's
        # period / steps_per_cycle does (a set dt longer than that was refused)
        cycle = cycle_step(s, self.osc_period)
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
                rho_gas = self._gas_rho() if self.pressure_mode == modes.PRESSURE_GAS else 0.0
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
                span = rkc.Span(
                    time=float(foam.time),
                    strain=float(foam.strain),
                    t_end=float(self._stop(t_end, t2_in_kernel=True)),
                    h=float(h),
                    h_max=float(h_step),
                    accuracy=float(accuracy),
                    len_scale=float(len_scale),
                    rho_gas=float(rho_gas),
                    max_steps=int(RKC_CHUNK),
                    tol=float(tol),
                    gas_tol=float(pressures.GAS_CG_TOL),
                )
                rules = rkc.T1Rules(
                    # the T1s in the kernel, but not in an equilibrium's dynamics (Python's
                    # swap_short_films refuses the T1s that would undo one made during it)
                    l_new=T1_LENGTH_FACTOR * float(s.l_min) if self.gained is None else 0.0,
                    h_restart=RKC_LOCAL_RESTART if local else RKC_RESTART_STEP,
                    t1_slack=-1.0 if local else min(T1_SLACK * accuracy, T1_SLACK_MAX),
                    shrink_floor=T1_SHRINK_FLOOR if local else 0.0,
                    # (T2s brought forward where T1s are local events too: docs/physics.md)
                    early_t2=t2.T2_EARLY if local else 0.0,
                )
                logs = rkc.Logs(
                    record=bool(record),
                    rows=rows,
                    t1_count=float(len(foam.t1_log)),
                    events=events,
                    stats=self.rkc_stats,
                    rho_state=self.rho_state,
                )
                extras = extras_of(mesh, prm)  # (None: the features a scene lacks not compiled)
                out = rkc.run_rkc(
                    mesh, prm, foam.pos, foam.seg_mass, periods, self.pressure, span, rules, logs,
                    extras, par_of(mesh, extras, s.threads),
                )  # fmt: skip
                steps, evals, status, nrows = (
                    out.steps,
                    out.evaluations,
                    out.status,
                    out.rows_written,
                )
                t_new, strain_new, h, vmax = out.time, out.strain, out.h_next, out.vmax
                worst, err, stages = out.worst_area, out.err_max, out.stages
                new_mesh, foam.pos, foam.seg_mass = out.mesh, out.pos, out.mass
                n_split, n_merge, n_t1 = out.splits, out.merges, out.t1s
                self.t2_pick = np.flatnonzero(out.t2_pick)  # (Run._vanish: removed now)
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
                self.evaluations = self.evaluations + evals
                self.err_max = max(self.err_max, err)
                if steps:  # (h is the controller's next proposal; a step takes at most h_max)
                    self.dt_last = min(h, h_max)
                    self.dt_min = min(self.dt_min, self.dt_last)
                    self.stages_max = max(self.stages_max, stages)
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

    def _gas_rho(self) -> float:
        """The gas modes' rate for RKC's stage count, re-measured on the mesh when the time or
        the number of points has moved on (it changes slowly: areas are nearly fixed)."""
        foam = self.foam
        last = self._gas_at
        if (
            last is None
            or foam.time - last[0] > RKC_GAS_RECHECK
            or abs(foam.n_points - last[1]) > 0.05 * last[1]
        ):
            self._gas_at = (foam.time, foam.n_points, RKC_GAS_SAFETY * gas_rate(foam, self.s))
        return self._gas_at[2]
