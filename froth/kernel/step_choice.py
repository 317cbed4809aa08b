"""How a run's step is chosen before it starts: forward Euler's stable dt (``choose_dt``, from
froth.kernel.limits' stability limits), an oscillation's step cap (``cycle_step``,
``check_cycle_dt``), the refusal of a run no affordable step could finish
(``check_affordable``), whether the gas pressures are solved implicitly (``gas_implicit``) and
whether T1s are done at step ends (``local_events``); the mesh a run needs (``check_mesh``)
and what the reports say when a step was set (``fixed_dt_warning``, ``blowup_hint``).
"""

from __future__ import annotations

import math

from froth.errors import FrothError, StabilityError
from froth.kernel import (
    chebyshev,
    modes,
)
from froth.kernel.limits import (
    stability_limits,
)
from froth.mesh.foam import Foam
from froth.mesh.geometry import (
    mean_area,
)
from froth.settings import Settings, dt_cap, record_unit

RKC_MAX_STEP = 0.05  # the longest RKC step (relaxation without strain)
RKC_STRAIN_STEP = 0.005  # the most strain one RKC step may take (resolution of the record)
# a timed run that even its cheapest stable steps could not finish in this many evaluations of
# the right-hand side is refused before it starts (``check_affordable``): ~1 hour at 16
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
        # gas pressures solved implicitly (gas_implicit) leave the gas stiffness out, and the
        # gas diffusion with them (it is implicit in the same solve: froth.kernel.gas_flow)
        if gas_implicit(settings):
            name, value = min(
                (kv for kv in limits.items() if not kv[0].startswith(("gas", "diffusion"))),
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


def check_affordable(foam: Foam, settings: Settings, command: str, duration: float) -> None:
    """Refuse up front a timed run of ``duration`` that the stiffest stability limit would
    make longer than MAX_EVALUATIONS even at its cheapest: forward Euler needs duration / dt
    steps; RKC's longest stable step of MAX_STAGES stages is beta(MAX_STAGES) / rho with
    rho = 2 / limit (chebyshev.stability_length), so it needs at least duration rho MAX_STAGES /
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
        per_evaluation = (
            chebyshev.stability_length(chebyshev.MAX_STAGES) * value / 2.0 / chebyshev.MAX_STAGES
        )
        scheme = f"RKC's longest stable step ({chebyshev.MAX_STAGES} stages)"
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


def local_events(n_films: int, accuracy: float) -> bool:
    """Whether an error-controlled RKC run does its T1s at step ends, without landing on them
    (``accuracy``: the local tolerance, inf for a set step): where one T1, a film's share
    1 / n_films of the recorded stress, weighs less than the tolerance."""
    return math.isfinite(accuracy) and n_films * accuracy >= 1.0


def fixed_dt_warning(dt: float, err: float, local: float, settings: Settings) -> str:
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


def blowup_hint(settings: Settings, blocked: bool) -> str:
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


def check_mesh(foam: Foam, settings: Settings) -> None:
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


def strain_speed(shear_mode: int, rate: float, amp: float, omega: float) -> float:
    """The fastest strain rate of a protocol: |rate| for a steady shear, |amp omega| for an
    oscillation, 0 at rest (it caps the step: at most RKC_STRAIN_STEP of strain a step)."""
    if shear_mode == modes.SHEAR_RATE:
        return abs(rate)
    if shear_mode == modes.SHEAR_OSCILLATE:
        return abs(amp * omega)
    return 0.0
