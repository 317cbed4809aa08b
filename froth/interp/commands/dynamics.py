"""The runs: ``relax`` (for a time or to equilibrium), ``shear`` (at a rate or quasi-statically)
and ``oscillate``.

Each is registered with ``@command`` (froth.interp.commands.registry); its docstring is its
help page."""

from __future__ import annotations

from froth.errors import FrothError
from froth.interp.commands.registry import command
from froth.kernel.wall_t1 import kept_short
from froth.lang import args as A


@command("relax", "evolve the foam at fixed strain, for a time or to equilibrium")
def relax(ctx, a: A.Relax):
    """
    ## Syntax

        relax T
        relax until TOL
        relax

    ## Examples

        relax 0.5
        relax until 1e-3
        relax

    ## Description

    `relax T` runs the viscous froth dynamics with no imposed strain for a time T: bubble
    pressures, surfactant transport, segment splitting/merging and T1s all act, with the
    integrator of the setting `integrator` (rkc by default, steps chosen for the setting
    `accuracy`; explicit: the paper's forward Euler). Reports the integrator, the steps and
    evaluations taken, the step and what bound it. Rows go to the recorder every step (rkc) or
    every `record_every` steps (explicit).

    `relax until TOL` solves for the equilibrium directly, the Surface Evolver way: damped
    Newton on the film energy (with the gas energy, or the bubble areas as constraints under
    `pressure exact`) with a sparse Hessian, remeshing and T1s between Newton solves, until
    the force residual — the largest net force on any free point (its normal component for
    points that may only move normally), in units of gamma_eq — is below TOL on a mesh that
    needs no change. With surfactant the energy is each segment's free energy at fixed mass
    when `D_m` is 0, and one common tension (exchange across vertices) otherwise; with walls
    (where Eq. 3 takes the whole tangential force) each segment keeps its mass but the end
    segments that exchange at a vertex share one, and points inside films balance in full
    (docs/physics.md, "Eq. 1 and Eq. 3"). At the
    default TOL = 1e-10 equilibrium quantities (stress, energy, areas) are converged far
    below 1e-6 relative. With walls a film's end on a wall slides along it (corners and wall
    pieces' points are held), and the walls' forces are the constraints' multipliers
    (docs/scenes.md, "Rest states"). Where Newton stalls (far from any minimum) the
    dynamics runs briefly and Newton starts again; where no energy describes the rest state
    (`vertex_pressure off`, or a wall that moves) the dynamics runs until the fastest point
    is slower than TOL. Bare `relax` is `relax until relax_tol`. Reports what the minimiser did: `newton_iterations` (Newton
    steps over all solves), `rounds` (Newton solves with the mesh upkeep between them),
    `residual` (the force residual reached), `energy_before`, `energy` and `energy_change`
    (the energy of the command `energy`), `dynamics_bursts`, and the T1s, splits and merges
    of the mesh upkeep; the time-stepping fields (`steps`, `dt`, `time`, `error_estimate`,
    ...) only when the dynamics ran (a burst, or the rest state relaxed in time). With walls,
    a `note` names the films next to a wall that are shorter than l_min but have no T1 (a
    film from a corner to a wall, across a gap between walls: docs/scenes.md, "A film from
    a corner to a wall"); the run keeps them and goes on.

    ## Restrictions

    Needs a foam. T is at most the setting `max_time` (1e4 by default: a longer `relax T`
    is refused before it starts), and at most 1e9 steps of a step the user set (T / dt
    for a set `dt`, T / dt_max for a set `dt_max`: `set dt_max 1e-12` then `relax 0.1` is
    refused); the dynamics fallback of `relax until` gives up after `max_time` of
    simulated time. Ctrl-C stops at the next step (or Newton iteration) with
    the foam intact. Under `pressure exact` on a torus the target areas must sum to the box
    area (to 1e-11 relative): otherwise it is refused at once, naming both sums (as are
    `shear` and `oscillate`).

    ## Related

    shear, oscillate, record, set

    ## Default

    TOL = `relax_tol` (1e-10)
    """
    s = ctx.session
    if a.until is not None:
        tol = ctx.positive(a.until, "the tolerance")
        return _kept_short(s, s.relax(until=tol))
    if a.time is not None:
        t = ctx.number(a.time)
        if not t >= 0:
            raise FrothError(f"the relax time must be >= 0, not {t:g}", ctx.loc(a.time))
        return _kept_short(s, s.relax(time=t))
    return _kept_short(s, s.relax(until=float(s.settings.relax_tol)))


def _kept_short(session, result):
    """The relax report with a note naming the films next to walls shorter than l_min that
    have no T1 (``froth.kernel.wall_t1.kept_short``: a film from a corner to a wall, ...):
    the run keeps them and goes on."""
    foam = session.foam
    if not isinstance(result, dict) or foam is None or foam.constraints is None:
        return result
    kept = kept_short(foam, float(session.settings.l_min))
    if kept:
        text = "; ".join(f"film {f + 1}: {why}" for f, why in kept[:3])
        more = f" (and {len(kept) - 3} more)" if len(kept) > 3 else ""
        note = f"kept shorter than l_min with no T1 at a wall: {text}{more}"
        result["note"] = f"{result['note']}; {note}" if result.get("note") else note
    return result


@command("shear", "simple shear by a strain, at a rate or quasi-statically")
def shear(ctx, a: A.Shear):
    """
    ## Syntax

        shear STRAIN rate R
        shear STRAIN

    ## Examples

        shear 5 rate 0.1
        repeat 100 { shear 0.01; stress }

    ## Description

    With a rate, the paper's protocol: every step moves every point affinely,
    x += dt R y, and shears the periodic box (Lees-Edwards), with the dynamics relaxing the
    foam at the same time, until the total strain has grown by STRAIN (integrated by the
    setting `integrator`: rkc by default, to the setting `accuracy`). Without a rate, one
    quasi-static step: the affine strain STRAIN at once, then the equilibrium solved for
    directly as `relax until relax_tol` does (Newton, force residual below `relax_tol`).
    The strain accumulates (`info` shows it). Rows go to the recorder; consecutive shears
    make one series for `modulus`, `yield` and `plot stress`.

    ## Restrictions

    Needs a periodic foam. R > 0; STRAIN may be negative, |STRAIN| <= 1000; at a rate, the
    time |STRAIN| / R is at most the setting `max_time` (a longer shear is refused before
    it starts), and at most 1e9 steps of a set `dt` or `dt_max`.

    ## Related

    relax, oscillate, modulus, yield, record

    ## Default

    quasi-static when no rate is given
    """
    strain = ctx.number(a.strain)
    rate = ctx.positive(a.rate, "the shear rate") if a.rate is not None else None
    return ctx.session.shear(strain, rate=rate)


@command("oscillate", "oscillatory shear strain AMP sin(FREQ t) for N cycles")
def oscillate(ctx, a: A.Oscillate):
    """
    ## Syntax

        oscillate AMP FREQ cycles N

    ## Examples

        oscillate 1 1 cycles 3
        oscillate 0.01 10 cycles 5

    ## Description

    Imposes the strain AMP sin(FREQ t) (t from the start of the command; FREQ is the angular
    frequency omega) for N cycles, recording the stress. `moduli` then gives G' and G''
    and `plot lissajous` the stress-strain loop. Each `oscillate` starts a new series.

    The period bounds the step: with `dt auto` no step is longer than 2 pi / FREQ /
    `steps_per_cycle` (20 by default), for either integrator, and the recorded series is
    sampled at least as often (rkc: rows every record_every x dt_max or period /
    steps_per_cycle, the shorter; explicit: every record_every steps, or fewer so that a
    cycle has steps_per_cycle rows). So `oscillate 0.01 1e6 cycles 3` takes 60 steps and
    records 61 rows, and `moduli` has the 16 samples a cycle it needs.

    ## Restrictions

    Needs a periodic foam. AMP and FREQ are values without a top-level + or - (write
    `(a + b)` for a sum); FREQ > 0, 0 < N <= 10000, |AMP| <= 1000, and the time
    2 pi N / FREQ is at most the setting `max_time` (else refused before it starts). A set
    `dt` longer than 2 pi / FREQ / steps_per_cycle is refused before it starts, naming that
    step (`set dt auto`, a smaller dt, or a lower `steps_per_cycle`), as is a run of more
    than 1e9 steps (N x steps_per_cycle, or the time over a set `dt` or `dt_max`).

    ## Related

    moduli, plot, shear

    ## Default

    none
    """
    amp = ctx.number(a.amp)
    if amp == 0:
        raise FrothError("the amplitude must not be 0", ctx.loc(a.amp))
    freq = ctx.positive(a.freq, "the angular frequency")
    cycles = ctx.positive(a.cycles, "the number of cycles")
    return ctx.session.oscillate(amp, freq, cycles)
