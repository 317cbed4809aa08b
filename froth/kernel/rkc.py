"""The stabilised integrator's driver: second-order Runge-Kutta-Chebyshev (RKC) steps of the
whole model, with error control, local events and the pressures, for a time or until rest.

The explicit kernel (``froth.kernel.step``) takes forward-Euler steps that the stiffest mode
bounds: the curvature zig-zag (rate 4 gamma / lambda l^2), surfactant diffusion
(4 E_hat gamma_eq / mu l^2) and the gas stiffness, while the dt error they buy is ~1000x below
the spatial error. RKC (Sommeijer, Shampine & Verwer 1998; Verwer's rkc.f) takes s Euler-like
stages per step whose real stability interval grows as 0.59 s^2 (EPS_DAMP = 1), so a step h
costs s ~ sqrt(1.69 h rho) evaluations, not h rho / 2: the step is set by accuracy, estimated
from the embedded second-order error estimate (step control as in rkc.f), not by stability.

``run_rkc`` is the loop; each part it calls has its own module:

- ``froth.kernel.ode``: the right-hand side, the model as an ODE in (positions, segment
  masses) with the box a known function of time;
- ``froth.kernel.chebyshev``: the method (stage coefficients, stage counts, one step);
- ``froth.kernel.stiffness``: the spectral radius the stage count needs (bound and measured);
- ``froth.kernel.pressures``: ``pressure exact``'s multipliers, solved at the start of each
  step, held over the stages, the completed step projected onto the areas; ``pressure gas``'s
  linearly implicit gas pressures (with ``gas_implicit``, the default), held too, so the gas
  stiffness does not set the stages, the error of holding them in the estimate;
- ``froth.kernel.control``: the error estimate and the step limits;
- ``froth.kernel.events``: remeshes and T1s inside the kernel;
- ``froth.kernel.work``: the work arrays, reused across remeshes;
- ``froth.kernel.modes``: the pressure and strain mode codes.

Layout of the arguments: ``Mesh`` (connectivity and per-segment constants, rebuilt after each
topology change) and ``Params`` (the physics and the protocol), the two named tuples of
``froth.kernel.step`` that the explicit ``run_chunk`` takes too, built once per chunk; see
``froth.mesh.foam`` for the arrays.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from froth.kernel.areas import segments
from froth.kernel.chebyshev import MAX_STAGES, rkc_step, stability_length, stages_for
from froth.kernel.control import POS_TOL, T1_LOCATE, shrink_limit, speed, step_error, store
from froth.kernel.events import (
    mesh_areas,
    needs_t1,
    needs_topology,
    remesh_mesh,
    t1_pass,
    t2_early,
)
from froth.kernel.gas_flow import drain_limit, t2_watch
from froth.kernel.mobility import DRAG_CONSISTENT, DRAG_PAPER
from froth.kernel.modes import (
    FAST_RKC,
    PRESSURE_EXACT,
    PRESSURE_GAS,
    PRESSURE_GAS_IMPLICIT,
    PRESSURE_NONE,
)
from froth.kernel.ode import box_at, mobility_kind, rhs, strain_at
from froth.kernel.parallel import par_rhs, par_step
from froth.kernel.pressures import (
    GAS_CG_FLOOR,
    GAS_K_REUSE,
    exact_pressures,
    gas_error,
    gas_pressures,
    gas_start,
    keep_gas,
    project,
)
from froth.kernel.step import (
    BLOWUP,
    DONE,
    ROW_WIDTH,
    SETTLED,
    TOPOLOGY,
    Mesh,
    Params,
    diffuse,
    record_row,
)
from froth.kernel.stiffness import (
    RHO_AGE,
    RHO_EVERY,
    RHO_RATIO,
    RHO_SAFETY,
    cyclic_limit,
    measure_stiffness,
    spectral_radius,
)
from froth.kernel.walls import has_walls, set_time, snap, turn
from froth.kernel.work import arrays_in, fits, sizes, with_room
from froth.laws import gas_pressure
from froth.mesh.primitives import seg_vector

# what a kernel call is asked to do: from (time, strain) to t_end, the first step to try h
# and the longest h_max, the error control (accuracy, len_scale; rho_gas the gas modes' rate),
# at most max_steps steps, settling below tol > 0 (relax until), the gas CG's tolerance
Span = namedtuple(
    "Span", "time strain t_end h h_max accuracy len_scale rho_gas max_steps tol gas_tol"
)
# the T1s done in the kernel: new films l_new long (0: none here, Python's), after one the
# step starts again from at most h_restart; the landing slack and the shrink floor
# (control.shrink_limit; negative slack: T1s at step ends); early_t2 > 0: a three-sided
# bubble up to early_t2 x the T2 threshold that the T2 watch or the drain limit would cut the
# step for is handed to Python for its T2 (events.t2_early), 0: never
T1Rules = namedtuple("T1Rules", "l_new h_restart t1_slack shrink_floor early_t2")
# what the kernel writes besides the state: a record row at the start of every step when
# ``record`` (into ``rows``; ``t1_count`` the T1s so far, for the row), the T1s it did (rows of
# ``events``: time, strain, film, lost left and right, gained two, x, y), the step counters
# (``stats``, indices STAT_*) and the measured stiffness (``rho_state``, stiffness.RHO_*)
Logs = namedtuple("Logs", "record rows t1_count events stats rho_state")
# what a kernel call did: its steps, evaluations of the right-hand side, status (step.DONE,
# TOPOLOGY, BLOWUP, SETTLED), record rows written, the time and strain reached, the next step
# to try, the fastest point's speed, the worst area error, the largest accepted error
# estimate, the last step's stages, the mesh and state (new arrays after a remesh or T1), and
# its splits, merges and T1s, and flags of the bubbles Python is to remove now (events.t2_early)
Outcome = namedtuple(
    "Outcome",
    "steps evaluations status rows_written time strain h_next vmax worst_area err_max stages "
    "mesh pos mass splits merges t1s t2_pick",
)
# the step counters (Logs.stats): steps whose size the error estimate, the shrink limit,
# h_max or the cyclic exchange's limit set; rejected steps; steps accepted on the position
# estimate and on the stress estimate
STAT_ERROR, STAT_SHRINK, STAT_H_MAX, STAT_REJECTED, STAT_BY_POSITIONS, STAT_BY_STRESS = range(6)
STAT_CYCLIC = 6
STAT_T2, STAT_DRAIN = 7, 8  # (shrink steps the T2 watch, the drain limit set)
N_STATS = 9

__all__ = ["Mesh", "Params", "run_rkc", "stages_for", "ROW_WIDTH", "DRAG_PAPER", "DRAG_CONSISTENT"]
# the clock's resolution: a run ends within this x max(1, t) of its end, and a step shorter than
# it (not the run's last) is no step (``run_rkc``)
CLOCK = 1e-12
T1_PASSES = 4  # T1 passes with no step between before Python is asked to look
SHRINK_AFTER_CUT = 0.9  # (shrink_after: the retried step ends this share of the way to the bound)
AREA_AFTER_KEEP = 0.5  # (area_after: no bubble may lose more than half its area in one step)


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def shrink_after(mesh, pos, box0, dx1, dy1, floor):
    """Where T1s are done at step ends (docs/physics.md, "Local events at step ends"): whether a
    step just taken, from ``pos`` (box ``box0``) to the segment vectors (dx1, dy1) of its end,
    took a segment below the shrink limit's bound, the least of half its length and ``floor``
    (an absolute length), or turned it round (its end vector's component along its start's
    direction below that bound, negative if inverted). Returns 1.0 if none did, else the share
    of the step to retry: SHRINK_AFTER_CUT of the way to the bound for the worst segment at
    the step's mean rate (at least 0.1). The shrink limit bounds the same from the rates at
    the step's start, and a film born by a T1 shrinks fast at first (its vertices far from
    120 degrees): measured at the start, its rate cut most steps of a 10,000-bubble shear."""
    worst = 1.0
    for s in range(len(dx1)):
        ex, ey = seg_vector(pos, mesh.seg_a[s], mesh.seg_b[s], mesh.seg_wrap[s, 0],
                            mesh.seg_wrap[s, 1], box0)  # fmt: skip
        l0 = np.sqrt(ex * ex + ey * ey)
        bound = min(0.5 * l0, floor)
        along = (ex * dx1[s] + ey * dy1[s]) / l0
        if along < bound:
            share = SHRINK_AFTER_CUT * (l0 - bound) / (l0 - along)
            if share < worst:
                worst = share
    if worst < 0.1:
        worst = 0.1
    return worst


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def area_after(a0, a1):
    """With the shrink checked after the step (shrink_after), whether a step took any bubble
    from its area ``a0`` at the step's start to below AREA_AFTER_KEEP of it at the end, ``a1``
    (turned inside out: below zero). The segment check alone does not see it: a small bubble
    whose films move across one another without shortening turns inside out with every segment
    above its bound (the 10,000-bubble coarsening, docs/performance-history.md). The rate-based
    shrink limit kept such steps short only because it bounded every film from the step's start.
    Returns 1.0 if none did, else the share of the step to retry: SHRINK_AFTER_CUT of the way
    to the bound for the worst bubble at the step's mean rate of area loss (at least 0.1)."""
    worst = 1.0
    for b in range(len(a0)):
        if a0[b] > 0.0 and a1[b] < AREA_AFTER_KEEP * a0[b]:
            share = SHRINK_AFTER_CUT * (1.0 - AREA_AFTER_KEEP) * a0[b] / (a0[b] - a1[b])
            if share < worst:
                worst = share
    if worst < 0.1:
        worst = 0.1
    return worst


@njit(cache=True, fastmath=FAST_RKC, error_model="numpy")
def run_rkc(mesh, prm, pos, mass, periods, pressure_out, span, rules, logs, extras, par=None):
    """Advance by RKC steps until t_end (or ``max_steps`` steps, a topology event, settling
    below ``tol`` > 0, or a blow-up). Mutates pos, mass, periods, pressure_out, and the
    arrays of ``logs``. ``span`` (a ``Span``: what the call is asked to do), ``rules`` (a
    ``T1Rules``: the T1s done here) and ``logs`` (a ``Logs``: what it writes) are named
    tuples; their fields are read below by name.

    h: the first step to try (adapted from the error estimate, at most h_max). accuracy: the
    target local error, relative for masses and in units of ``len_scale`` for positions
    (weighted max norm). rho_gas: the gas modes' rate (0: none). record: write a row (the
    state at the start of every step) into ``rows``. stats: (7,) int64 counters of steps
    whose size the error estimate, the shrink limit or h_max set, of rejected steps, of
    steps accepted on the position or the stress estimate, and of steps the cyclic
    exchange's limit (``cyclic_limit``) capped. rho_state: (3,) float, the measured ratio
    of the spectral radius to spectral_radius's bound (0: not measured yet), the steps since
    it was measured and the evaluations the measurements took; used and updated under error
    control (finite accuracy: RHO_EVERY).
    Splits and merges are done here (``froth.kernel.topology._remesh``), and with l_new > 0
    the T1s too (``t1_pass``: the new films l_new long, each logged in a row of ``events``,
    (time, strain, film, lost left, lost right, gained T, gained Bo); after them the step
    starts again from at most h_restart under error control), so the mesh, pos and mass may
    be new arrays. gas_tol: the relative residual the gas pressures' CG solves to
    (GAS_CG_TOL). A T1 that Python must see (l_new = 0: during an equilibrium; a blocked
    film; the cyclic exchange's vertex rings; a full ``events``) returns TOPOLOGY.
    extras: None for a scene without walls, pressure exact, the cyclic exchange and gas
    diffusion (``extras_of`` in froth.kernel.run_rkc): numba prunes the branches on a None
    argument (an argument: a field of a named tuple is not pruned), so their code is not
    compiled into this specialisation and a plain scene does not wait for it
    (docs/performance.md, "First run's compile"); True: all of it compiled, the mesh and the
    settings deciding at run time, as before.
    par: None (the default), the serial kernel; True (a large plain scene, extras None, given
    2 threads or more: ``froth.kernel.run_rkc.par_of``), the stages and the evaluations on
    all cores (``froth.kernel.parallel``: the same bits), whose code None prunes from the
    compile.
    Returns an ``Outcome``.
    """
    time, strain, t_end, h, h_max, accuracy, len_scale, rho_gas, max_steps, tol, gas_tol = span
    l_new, h_restart, t1_slack, shrink_floor, early_t2 = rules
    record, rows, t1_count, events, stats, rho_state = logs
    P = len(pos)
    S = len(mass)
    nb = len(mesh.bubble_start) - 1
    torus = periods[0, 0] != 0.0 or periods[1, 1] != 0.0 or periods[0, 1] != 0.0
    degree, k_width = sizes(mesh, P, S, nb, np.empty(P, np.int64))
    room = with_room(P, S, nb, degree, k_width)
    w, stage = arrays_in(room, mesh, P, S, nb, pressure_out, np.bool_(False))
    f0x, f0m, fjx, fjm, y1x, y1m, y2x, y2m, yjx, yjm = stage
    box = np.empty((2, 2))
    box_ref = periods.copy()
    strain_ref = strain_at(prm, time)  # the box is a function of the protocol's strain
    base_strain = strain
    nrows = 0
    steps = 0
    evals = 0
    worst = 0.0
    err_max = 0.0
    last_s = 0
    vmax = 0.0
    h_prev = 0.0
    err_prev = 0.0
    have_f0 = False
    # with walls, a step's end is snapped onto the curves before its FSAL evaluation (the next
    # F0, at the pressures the step held), and the next step's solve takes the area rates'
    # drift from the step (pressures.drift_rates; drift_h its size, 0 where not known):
    # measured, docs/physics.md
    drift_h = 0.0
    n_split = 0
    n_merge = 0
    remeshes = 0
    passes = 0  # T1 passes since the last step
    n_events = np.int64(0)
    need_projection = True
    implicit_gas = prm.pressure_mode == PRESSURE_GAS_IMPLICIT and nb > 0
    # gas diffusion (prm.diffusion > 0): after each accepted step, at its pressures (split)
    diffusing = prm.diffusion > 0.0 and nb > 0 and prm.pressure_mode != PRESSURE_NONE
    gas_law = prm.pressure_mode == PRESSURE_GAS or prm.pressure_mode == PRESSURE_GAS_IMPLICIT
    flow = np.zeros(nb if diffusing else 0)
    # the gas flow implicit in the gas pressures (froth.kernel.gas_flow); 0: none
    kd_implicit = prm.diffusion if diffusing and implicit_gas else 0.0
    watch_t2 = diffusing and prm.t2_area > 0.0 and prm.t2_rate > 0.0
    t2_blocked = np.zeros(nb if watch_t2 else 0, np.bool_)
    t2_pick = np.zeros(nb if watch_t2 else 0, np.bool_)  # (events.t2_early)
    p_ref = prm.C_w / prm.a_av if prm.a_av > 0.0 else 0.0
    k_age = GAS_K_REUSE  # steps since K was assembled: at once on the first
    areas_known = False  # w.bub.a_end holds the areas of pos (the last step's end)
    # w.seg's vectors and lengths are those of pos in this box: the FSAL evaluation of the step
    # just accepted computed them there (``segments`` in ``rhs``), unless a point moved after
    seg_known = False
    measured = np.isfinite(accuracy)  # error control: the stages for the measured stiffness
    # t1_slack < 0 (error control in a foam of many films): a T1 is done at the end of the step
    # that took its film below l_min (no landing) and, with h_restart inf, the step and the
    # controller's memory go on; with set steps the step lands just past l_min (T1_LOCATE)
    slack = t1_slack if measured else T1_LOCATE
    if not measured:
        shrink_floor = 0.0
    keep_memory = measured and not np.isfinite(h_restart)
    # with T1s at step ends (error control and a floor), the shrink is checked after each step
    # (shrink_after) instead of bounded from the start's rates (shrink_limit); the bound the same
    check_after = measured and shrink_floor > 0.0
    box0 = np.empty((2, 2))
    a_start = np.empty(nb if check_after else 0)  # (area_after: the step's start's and end's)
    a_stop = np.empty(nb if check_after else 0)
    # (the position tolerance x the fraction of it the gas pressures' CG may leave)
    cg_pos_tol = GAS_CG_FLOOR * accuracy * POS_TOL * accuracy * len_scale if measured else 0.0
    # a set step (accuracy inf: no error control) still has its error estimated, against 1
    # (the local error itself, which the caller reports and warns of); it is never rejected
    # or resized for it
    err_scale = accuracy if measured else 1.0
    status = DONE
    while steps < max_steps:
        if t_end - time <= CLOCK * max(1.0, abs(t_end)):
            break
        box_at(prm, box_ref, strain_ref, time, box)
        if (
            need_projection
            and extras is not None
            and prm.pressure_mode == PRESSURE_EXACT
            and nb > 0
        ):
            # restore the areas a topology change moved, before anything is recorded
            project(mesh, prm, pos, box, torus, w)
        need_projection = False
        if not seg_known:  # (the same function of the same positions and box: the same bits)
            segments(pos, mesh.seg_a, mesh.seg_b, mesh.seg_wrap, box, w.seg.dx, w.seg.dy, w.seg.ln)
        seg_known = False
        if needs_topology(mesh, prm, w.seg.ln):
            t1_due = needs_t1(mesh, prm, w.seg.ln)
            if mesh.ring.shape[0] == 0 and (not t1_due or (l_new > 0.0 and passes < T1_PASSES)):
                # splits and merges (and T1s): here, without a trip through Python
                pos, mass, mesh, ns, nm = remesh_mesh(mesh, prm, pos, mass, box, w.seg.ln, extras)
                n_split += ns
                n_merge += nm
                handed = False
                swapped = False
                if t1_due:
                    n_before = n_events
                    mesh, n_events, handed = t1_pass(
                        mesh, prm, pos, mass, box, torus, l_new, events, n_events, time, strain
                    )
                    swapped = n_events > n_before
                    t1_count += n_events - n_before
                    passes += 1
                P = len(pos)
                S = len(mass)
                # the work arrays for the new mesh: the same ones while they have room, K and
                # the last pressure change (in bubble space) kept unless the bubbles'
                # neighbours have changed
                keep = implicit_gas and not swapped
                if swapped:  # (splits and merges change neither a vertex's films nor a bubble's)
                    ends = room[2] if P <= len(room[2]) else np.empty(P, np.int64)
                    degree, k_width = sizes(mesh, P, S, nb, ends)
                if not fits(room, P, S, degree, k_width):
                    w_old = w
                    room = with_room(P, S, nb, degree, k_width)
                    w, stage = arrays_in(room, mesh, P, S, nb, pressure_out, np.bool_(False))
                    if keep:
                        keep_gas(w_old.gas, w.gas)
                else:
                    w, stage = arrays_in(room, mesh, P, S, nb, pressure_out, keep)
                f0x, f0m, fjx, fjm, y1x, y1m, y2x, y2m, yjx, yjm = stage
                if swapped:
                    # as a new kernel call starts: K (the bubbles' neighbours have changed)
                    # and, with set steps, the step controller's memory afresh; under error
                    # control the step goes on (h_restart inf: what a T1 far away does to
                    # this step's error is for the error estimate to say)
                    k_age = GAS_K_REUSE
                    if not keep_memory:
                        h_prev = 0.0
                        err_prev = 0.0
                    if measured and h > h_restart:
                        h = h_restart
                    remeshes = 0
                have_f0 = False
                areas_known = False
                need_projection = True
                drift_h = 0.0
                remeshes += 1
                if not handed and remeshes < 2:
                    continue  # (a second remesh with no step between: let Python look)
            status = TOPOLOGY
            break
        if not have_f0:
            if extras is not None and prm.pressure_mode == PRESSURE_EXACT and nb > 0:
                evals += exact_pressures(mesh, prm, time, pos, mass, box, w, f0x, f0m, torus)
            if implicit_gas:
                # F0 at the gas law's pressures (each step then solves its own)
                mesh_areas(
                    mesh, w, pos, w.bub.a_end, extras
                )  # (the step's start takes them from there)
                areas_known = True
                for b in range(nb):
                    w.bub.pres[b] = gas_pressure(mesh.gas_c[b], w.bub.a_end[b])
            if par is None:  # (w.seg: the segments of pos in box, from the loop's top)
                vmax = rhs(mesh, prm, time, pos, mass, box, w, f0x, f0m, extras, np.bool_(True))
            else:  # (all cores: froth.kernel.parallel)
                vmax = par_rhs(mesh, prm, time, pos, mass, box, w, f0x, f0m)
            evals += 1
            have_f0 = True
        else:
            vmax = speed(mesh, f0x, pos, prm, time)
        # area error and the record row (state at the start of the step)
        if areas_known:  # (the same sums of the same segment vectors)
            for b in range(nb):
                w.bub.areas[b] = w.bub.a_end[b]
        elif nb > 0:
            mesh_areas(mesh, w, pos, w.bub.areas, extras)
        areas_known = False
        if check_after:
            for b in range(nb):
                a_start[b] = w.bub.areas[b]
        h_t2 = np.inf
        t2_drain = False
        if extras is not None and watch_t2:
            # a three-sided bubble below the T2 threshold: back to Python for its T2 (not those
            # below it at the call's first step: Python could not remove them)
            h_t2, t2_due = t2_watch(
                mesh.bubble_start, w.bub.areas, prm.t2_area, prm.t2_rate, t2_blocked, steps == 0
            )
            if t2_due:
                break
        if (
            extras is not None and kd_implicit > 0.0
        ):  # (a step moves at most DRAIN_FRACTION of a bubble's gas)
            h_drain = drain_limit(
                mesh.seg_left, mesh.seg_right, w.seg.ln, w.bub.pres, kd_implicit, mesh.target_area,
                w.bub.dpe,
            )  # fmt: skip
            if h_drain < h_t2:
                h_t2 = h_drain
                t2_drain = True
        if extras is not None and watch_t2 and early_t2 > 0.0 and steps > 0:
            # (after the drain limit: w.bub.dpe holds each bubble's gas flux)
            if h_t2 < min(h, h_max) and t2_early(
                mesh.bubble_start, w.bub.areas, prm.t2_area, prm.t2_rate, min(h, h_max), early_t2,
                t2_blocked, (w.bub.dpe, mesh.target_area, kd_implicit > 0.0),
                t2_pick,
            ):  # fmt: skip
                break  # (Python removes them now: Run._vanish)
        worst_now = 0.0
        for b in range(nb):
            if mesh.target_area[b] > 0.0:  # (a free bubble, target 0, has no area error)
                e = abs(w.bub.areas[b] - mesh.target_area[b]) / mesh.target_area[b]
                if e > worst_now:
                    worst_now = e
        if worst_now > worst:
            worst = worst_now
        if record and nrows < rows.shape[0]:
            record_row(
                rows[nrows],
                w.seg.dx,
                w.seg.dy,
                w.seg.ln,
                w.seg.gam,
                time,
                strain,
                t1_count,
                worst_now,
                prm.a_av,
                prm.box_area,
            )
            nrows += 1
        if not np.isfinite(vmax):
            status = BLOWUP
            break
        if tol > 0.0 and vmax < tol:
            status = SETTLED
            break
        if measured:
            bound = spectral_radius(mesh, prm, w.seg.ln, w.seg.gam, mass, 0.0)
            remeasure = rho_state[RHO_RATIO] <= 0.0 or rho_state[RHO_AGE] >= RHO_EVERY
        else:
            rho = spectral_radius(mesh, prm, w.seg.ln, w.seg.gam, mass, rho_gas)
        # no segment may lose more than half its length (or, with shrink_floor > 0, shrink below
        # shrink_floor l_min, if that is more) in one step: topology is checked between steps
        if check_after:
            h_geo = np.inf
        else:
            h_geo = shrink_limit(
                mesh, prm, time, pos, f0x, w.seg.dx, w.seg.dy, w.seg.ln, slack, shrink_floor
            )
        if h_t2 < h_geo:  # (the T2 watch and the drain limit: counted as shrink steps)
            h_geo = h_t2
        # set steps and error-controlled ones alike: the error estimate does not see the
        # rotation's mass error (measured: docs/physics.md)
        h_cyc = cyclic_limit(mesh, prm, mass)
        rejected = 0
        if h <= min(h_max, h_geo, h_cyc):
            set_by = STAT_ERROR
        elif h_cyc < min(h_max, h_geo):
            set_by = STAT_CYCLIC
        elif h_geo < h_max:
            set_by = STAT_SHRINK
            if h_geo == h_t2:  # (of which: the T2 watch's, the drain limit's)
                stats[STAT_DRAIN if t2_drain else STAT_T2] += 1
        else:
            set_by = STAT_H_MAX
        stats[set_by] += 1
        if h_cyc < h_geo:
            h_geo = h_cyc
        if implicit_gas:  # F0 at the pressures held so far, from which each attempt starts
            assemble = k_age >= GAS_K_REUSE
            gas_start(mesh, prm, time, pos, w, f0x, assemble, extras, drift_h)
            if assemble:
                k_age = 0
        if measured:
            # (here: what follows reads only what gas_start kept, and F0 is at the pressures
            # that w.bub.pres holds, the ones the power iteration holds)
            if remeasure:
                evals += measure_stiffness(
                    mesh, prm, time, (pos, mass), box, w, (f0x, f0m), stage[4:10], len_scale,
                    (bound, rho_state), np.bool_(False), extras,
                )  # fmt: skip
            rho = max(RHO_SAFETY * rho_state[RHO_RATIO] * bound, rho_gas)
        while True:
            hh = min(h, h_max, h_geo, t_end - time)
            if hh <= 0.0:
                hh = t_end - time
            if hh < CLOCK * max(1.0, abs(time)) and hh < t_end - time:
                # a step the clock cannot resolve, not the run's last: the shrink limit's
                # Zeno, a film that cannot T1 heading for zero length at a finite time (its
                # steps halve with its length and time stops: handed back as a blow-up,
                # which names the film)
                status = BLOWUP
                h = hh
                break
            s = stages_for(hh, rho)
            if s > MAX_STAGES:
                s = np.int64(MAX_STAGES)
                hh = min(hh, stability_length(s) / rho)
            if implicit_gas:
                gas_pressures(
                    mesh, hh, w, f0x, torus, hh / h_prev if h_prev > 0.0 else 0.0, gas_tol,
                    cg_pos_tol, mobility_kind(mesh, prm), kd_implicit, extras,
                )  # fmt: skip
            ok = rkc_step(
                mesh, prm, pos, mass, (box_ref, strain_ref), time, hh, s, w, stage, box, extras
            ) if par is None else par_step(
                mesh, prm, pos, mass, (box_ref, strain_ref), time, hh, s, w, stage, box
            )  # fmt: skip
            evals += s
            if ok:
                if extras is not None and has_walls(mesh.cons):
                    # the end on the curves before F is evaluated there: a turning wall's
                    # points turned exactly, every wall point snapped (a curved wall's chord
                    # is off it by ~h^3), so that the FSAL evaluation, the areas and the error
                    # estimate are the state's that is kept, and F0 needs no evaluation again
                    set_time(mesh.cons, time + hh)
                    turn(mesh.cons, pos, yjx, hh, time)
                    snap(mesh.cons, yjx)
                # the embedded estimate needs F at the new point (FSAL: the next step's F0)
                box_at(prm, box_ref, strain_ref, time + hh, box)
                if par is None:
                    rhs(mesh, prm, time + hh, yjx, yjm, box, w, fjx, fjm, extras, np.bool_(False))
                else:
                    par_rhs(mesh, prm, time + hh, yjx, yjm, box, w, fjx, fjm)
                evals += 1
                if implicit_gas:
                    gas_error(
                        mesh, hh, yjx, w, mobility_kind(mesh, prm), kd_implicit, p_ref, extras
                    )
                err = step_error(
                    mesh,
                    prm,
                    box,
                    time,
                    (pos, mass),
                    (yjx, yjm),
                    (f0x, f0m),
                    (fjx, fjm),
                    hh,
                    err_scale,
                    len_scale,
                    w,
                )
                ok = np.isfinite(err)
            else:
                err = np.inf
            if ok and (err <= 1.0 or not measured) and check_after:
                # (w.seg holds the step end's vectors: the FSAL evaluation's)
                box_at(prm, box_ref, strain_ref, time, box0)
                cut = shrink_after(mesh, pos, box0, w.seg.dx, w.seg.dy, shrink_floor * prm.l_min)
                if nb > 0:  # (the end's areas from the FSAL evaluation's vectors)
                    mesh_areas(mesh, w, yjx, a_stop, extras)
                    cut = min(cut, area_after(a_start, a_stop))
                if cut < 1.0:  # retried shorter; the proposal h kept (a shrink step)
                    stats[STAT_REJECTED] += 1
                    if set_by != STAT_SHRINK:
                        stats[set_by] -= 1
                        set_by = STAT_SHRINK
                        stats[STAT_SHRINK] += 1
                    h_geo = cut * hh
                    continue
            if ok and (err <= 1.0 or not measured):
                stats[STAT_BY_POSITIONS + w.pt.which[0]] += 1  # (positions 0, stress 1)
                break
            rejected += 1
            stats[STAT_REJECTED] += 1
            if measured and rejected == 2:
                # a step outside the stable interval is rejected again when shortened (one
                # rejected for accuracy rarely is): measure again, and keep the larger (F0
                # and the pressures held are the failed attempt's, a pair)
                box_at(prm, box_ref, strain_ref, time, box)
                evals += measure_stiffness(
                    mesh, prm, time, (pos, mass), box, w, (f0x, f0m), stage[4:10], len_scale,
                    (bound, rho_state), np.bool_(True), extras,
                )  # fmt: skip
                rho = max(RHO_SAFETY * rho_state[RHO_RATIO] * bound, rho_gas)
            if rejected > 30 or hh < 1e-12:
                status = BLOWUP
                h = hh
                last_s = s
                break
            # rkc.f: shrink on rejection
            if np.isfinite(err):
                h = 0.8 * hh / err ** (1.0 / 3.0)
                if h < 0.1 * hh:
                    h = 0.1 * hh
            else:
                h = 0.25 * hh
        if status != DONE:
            break  # no step would do: handed back unchanged, as a blow-up
        # accept; fixed points move only with the affine shear, exactly (no stage rounding)
        de_fixed = strain_at(prm, time + hh) - strain_at(prm, time)
        # the gas-law error took the areas at y_n+1 (w.bub.a_end), the next step's start's unless
        # a fixed point moved from where the stages put it
        areas_known = implicit_gas
        seg_known = True  # (the FSAL evaluation's, at time + hh: the next step's box)
        # (with walls the end is on the curves already, turned and snapped before the FSAL
        # evaluation, and the curves are at the step's end)
        for p in range(P):
            if mesh.fixed[p]:
                yjx[p, 0] = pos[p, 0] + de_fixed * pos[p, 1]
                yjx[p, 1] = pos[p, 1]
                areas_known = False
                seg_known = False
            pos[p, 0] = yjx[p, 0]
            pos[p, 1] = yjx[p, 1]
            f0x[p, 0] = fjx[p, 0]
            f0x[p, 1] = fjx[p, 1]
        # Eq. 5 conserves surfactant exactly, and so does each stage, but the stage weights
        # (mu + nu + 1 - mu - nu) sum to one only to rounding: over hundreds of stages that is
        # 1e-12 of the mass, so the total is restored (a relative change of ~1e-14)
        m_old = 0.0
        m_new = 0.0
        for q in range(S):
            m_old += mass[q]
            m_new += yjm[q]
        fix = m_old / m_new
        for q in range(S):
            mass[q] = yjm[q] * fix
            f0m[q] = fjm[q]
        time += hh
        strain = base_strain + strain_at(prm, time) - strain_ref
        box_at(prm, box_ref, strain_ref, time, box)
        if extras is not None and diffusing:
            # the gas through the films over the step (Lie splitting: at the step's pressures,
            # w.bub.pres, and its end's lengths, w.seg.ln from the FSAL evaluation); F0 is then
            # evaluated again at the new gas contents
            diffuse(
                mesh.seg_left, mesh.seg_right, w.seg.ln, w.bub.pres, prm.diffusion, hh, prm.C_w,
                prm.a_av, gas_law, mesh.gas_c, mesh.target_area, flow,
            )  # fmt: skip
            have_f0 = False
        if extras is not None and prm.pressure_mode == PRESSURE_EXACT and nb > 0:
            for b in range(nb):
                pressure_out[b] = w.bub.pres[b]
            project(mesh, prm, pos, box, torus, w)
            have_f0 = False  # the projection moved the points
            seg_known = False
        if implicit_gas:
            for b in range(nb):
                w.gas.dp_last[b] = w.bub.mult[b]
            k_age += 1
            if extras is not None and has_walls(mesh.cons) and kd_implicit == 0.0:
                drift_h = hh
        steps += 1
        rho_state[RHO_AGE] += 1.0
        remeshes = 0
        passes = 0
        last_s = s
        if err > err_max:
            err_max = err
        # step control (rkc.f): h_new = 0.8 h / err^(1/3), with the predictive correction
        fac = 10.0
        if measured and err > 0.0:
            if h_prev > 0.0 and err_prev > 0.0:
                fac = (hh / h_prev) * (err_prev / err) ** (1.0 / 3.0) * 0.8 / err ** (1.0 / 3.0)
                fac2 = 0.8 / err ** (1.0 / 3.0)
                if fac2 < fac:
                    fac = fac2
            else:
                fac = 0.8 / err ** (1.0 / 3.0)
        if fac > 10.0:
            fac = 10.0
        if fac < 0.1:
            fac = 0.1
        if rejected > 0 and fac > 1.0:
            fac = 1.0
        h_prev = hh
        err_prev = err
        h_asked = h  # (the proposal this step started from: h is changed only on a rejection)
        h = fac * hh
        if hh < h_asked and rejected == 0 and h < h_asked:
            # a step a limit cut short (the T1 landing, the shrink limit, h_max, the call's
            # end) and accepted: the next proposal is the one it started from, not one grown
            # off its small error by at most 10x a step (2-3 steps to get back after each
            # landing). A rejection still shortens a step that is then too long. (Capping it
            # by the short step's own error taken as h^3 kept a third of the gain: a short
            # step's error is not h^3-small, bench/rkc_steps.py; docs/performance.md)
            h = h_asked
    if status == DONE and prm.pressure_mode != PRESSURE_NONE and nb > 0:
        for b in range(nb):
            pressure_out[b] = w.bub.pres[b]
    box_at(prm, box_ref, strain_ref, time, box)  # the box of the state handed back
    store(periods, box)
    return Outcome(
        steps,
        evals,
        status,
        nrows,
        time,
        strain,
        h,
        vmax,
        worst,
        err_max,
        last_s,
        mesh,
        pos,
        mass,
        n_split,
        n_merge,
        n_events,
        t2_pick,
    )
