"""Physics and numerics settings: one registry, shared by the language, the kernel and dumps.

Every setting has a name (docs/contract.md lists those that are a contract), a kind, a default and a
one-line meaning. ``Settings`` holds the values; unknown names are errors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from froth.errors import FrothError


@dataclass(frozen=True)
class Setting:
    name: str
    kind: str  # "float", "int", "bool", "choice", "float_or_auto"
    default: object
    doc: str
    choices: tuple[str, ...] = ()
    minimum: float | None = None  # inclusive lower bound for numbers
    positive: bool = False  # strictly > 0
    maximum: float | None = None  # upper bound for numbers (inclusive unless below)
    maximum_open: bool = False  # strictly < maximum
    auto_reads_as: float | None = None  # the number ``auto`` reads as in expressions (None: a word)

    def range_text(self) -> str:
        """The allowed numbers as an interval, e.g. ``(0, 1]`` (empty for non-numbers)."""
        if self.kind not in ("float", "int", "float_or_auto"):
            return ""
        lo = 0.0 if self.positive and self.minimum is None else self.minimum
        left = "(" if self.positive else "["
        right = ")" if self.maximum is None or self.maximum_open else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if self.maximum is None else f"{self.maximum:g}"
        if lo is None:
            left = "("
        if self.kind == "int" and self.positive:
            left, lo_s = "[", "1"
        return f"{left}{lo_s}, {hi_s}{right}"


REGISTRY: dict[str, Setting] = {}


def _reg(*args, **kw) -> None:
    s = Setting(*args, **kw)
    REGISTRY[s.name.lower()] = s


_reg(
    "E_hat",
    "float",
    1.0,
    "Gibbs elasticity E/gamma_eq in gamma = 1 - E_hat ln Gamma (Eq. 6)",
    minimum=0.0,
)
_reg("mu_hat", "float", 1.0, "surfactant drag mu/lambda (Eq. 3)", positive=True)
_reg("lambda", "float", 1.0, "wall drag lambda (Eqs. 1, 4)", positive=True)
_reg(
    "D_m",
    "float_or_auto",
    "auto",
    "vertex surfactant exchange coefficient of Eq. 5; auto = Gamma_eq/(mu*sqrt(A_av))",
    minimum=0.0,
)
_reg(
    "C_w",
    "float",
    50.0,
    "ideal-gas constant: P*A = C_w for a bubble of the average area",
    positive=True,
)
_reg(
    "pressure",
    "choice",
    "gas",
    "bubble pressure: gas (P*A = C_w) or exact (area constraint)",
    choices=("gas", "exact"),
)
_reg(
    "diffusion",
    "float",
    0.0,
    "gas diffusion through the films (coarsening; Surface Evolver's DIFFUSION): a film of "
    "length l between bubbles i and j carries K (p_i - p_j) l of area (at the reference "
    "pressure C_w/A_av under the gas law) a unit of time from i to j; 0 = none",
    minimum=0.0,
)
_reg(
    "l_min",
    "float",
    0.021,
    "shortest segment; a one-segment film shorter than this T1s. Until set: 0.07 sqrt(A_av) "
    "of each new foam (the paper's 0.021 at A_av = 0.09); `set l_min auto` follows again",
    positive=True,
)
_reg(
    "l_max",
    "float",
    0.12,
    "longest segment; longer ones are split. Until set: 0.4 sqrt(A_av) of each new foam (the "
    "paper's 0.12 at A_av = 0.09); `set l_max auto` follows again",
    positive=True,
)
# The mesh lengths follow the foam's scale until they are set: each new foam (a generator or
# `load`) gets l = ratio x sqrt(A_av), the paper's ratios (0.021 and 0.12 at its A_av = 0.09),
# rounded to 12 significant digits so that the paper's foams, whose A_av is 0.09 to rounding,
# get its values to the bit. (froth.interp.session.Session.set_foam; docs/physics.md.)
MESH_SCALE = {"l_min": 0.07, "l_max": 0.4}


def mesh_length(name: str, a_av: float) -> float:
    """The length ``name`` (l_min or l_max) that follows a foam of mean bubble area a_av."""
    return float(f"{MESH_SCALE[name] * math.sqrt(a_av):.12g}")


_reg(
    "dt",
    "float_or_auto",
    "auto",
    "time step; auto = rkc: chosen for accuracy; explicit: safety x the smallest stability "
    "limit, at most dt_max (1e-4 when auto); either, oscillating, at most period / "
    "steps_per_cycle. A set dt is the step: explicit refuses one above a stability limit, rkc "
    "estimates its error (error_estimate) and warns above the accuracy's local tolerance, and "
    "takes it by forward Euler's steps where it is within safety x the explicit stability "
    "limits (pressure gas; kernel: explicit)",
    positive=True,
)
# forward Euler's cap on its automatic step when dt_max is auto (the paper's dt), and the unit of
# the recorded series' spacing (record_every x this)
DT_MAX_EXPLICIT = 1e-4
_reg(
    "dt_max",
    "float_or_auto",
    "auto",
    "cap on the automatic step of either integrator; auto = explicit: 1e-4, rkc: none beyond "
    "its own (0.05, and 0.005 of strain a step); also sets rkc's record spacing and that of "
    "`record positions` without `every`, record_every x dt_max (auto: x 1e-4); a set dt is "
    "used as it is; under rkc a dt_max within safety x the explicit stability limits is taken "
    "by forward Euler's steps (pressure gas; kernel: explicit)",
    positive=True,
    auto_reads_as=DT_MAX_EXPLICIT,
)
_reg(
    "integrator",
    "choice",
    "rkc",
    "time stepping: rkc (stabilised Runge-Kutta-Chebyshev, step chosen by accuracy) or "
    "explicit (the paper's forward Euler, step chosen by stability)",
    choices=("rkc", "explicit"),
)
_reg(
    "accuracy",
    "float",
    1e-3,
    "target relative error of the recorded stress from time stepping (rkc with dt auto; "
    "a set dt under rkc is warned of when its local error estimate is above a tenth of it)",
    positive=True,
)
_reg(
    "exchange",
    "choice",
    "pairwise",
    "Eq. 5 read as pairwise exchange between every two films at a vertex, or cyclic (literal)",
    choices=("pairwise", "cyclic"),
)
_reg(
    "vertex_pressure",
    "bool",
    True,
    "bubble pressures also push vertices (off = the paper's Eq. 4 literally)",
)
_reg(
    "vertex_drag",
    "choice",
    "paper",
    "a vertex's drag: paper (Eq. 4, lambda times its segments' lengths, isotropic) or "
    "consistent (its half-segments' drag, normal lambda and tangential mu: second order in "
    "l_max without surfactant; gas or no pressure)",
    choices=("paper", "consistent"),
)
_reg(
    "wall_drag",
    "float",
    0.0,
    "sliding drag of a film end on a wall, X times its films' Eq. 4 drag, against the "
    "wall's own motion: 0 slides freely, larger holds it nearer the wall (no slip as X -> "
    "inf; `constraint[N].slip = 0` is no slip exactly); docs/physics.md",
    minimum=0.0,
)
_reg(
    "curved_films",
    "bool",
    True,
    "a film longer than 2.2 l_min always has an interior point, so it can curve (off: the "
    "bounds alone, which leave films up to l_max straight)",
)
_reg(
    "gas_implicit",
    "bool",
    True,
    "rkc with pressure gas: the bubble pressures solved linearly implicitly once a step and "
    "held over its stages, so the gas stiffness does not set the stages (off: the gas law at "
    "every stage)",
)
_reg(
    "relax_tol",
    "float",
    1e-10,
    "force residual (units of gamma_eq) at which bare relax and quasi-static shear stop",
    positive=True,
)
_reg(
    "max_time",
    "float",
    1e4,
    "longest simulated time one relax, shear at a rate or oscillate may take",
    positive=True,
)
_reg(
    "safety",
    "float",
    0.7,
    "fraction of the smallest stability limit used by dt auto",
    positive=True,
)
_reg(
    "record_every",
    "int",
    10,
    "record a CSV row every this many steps (explicit; rkc: every record_every x dt_max of "
    "simulated time, dt_max auto counting as 1e-4; in an oscillation at least steps_per_cycle "
    "rows a cycle)",
    positive=True,
)
_reg(
    "steps_per_cycle",
    "int",
    20,
    "oscillate: the step and the record spacing are at most the period / this (a set dt "
    "longer is refused); moduli needs 16 recorded samples a cycle",
    positive=True,
)
_reg(
    "progress",
    "bool",
    True,
    "show a progress bar on a terminal for long runs (time, strain, T1s, time left)",
)
_reg(
    "threads",
    "int",
    1,
    "cores a large run's RKC kernel uses (from 20,000 points, plain scenes: "
    'docs/performance.md, "Two cores"), at most the machine\'s; 0: the cores the load '
    "average leaves free. 1 (the default) runs the serial kernel: the parallel one was "
    "measured slower on 2 cores. The results are the same bits at any count; sweeps run "
    "each worker on 1",
    minimum=0,
)
# settings of the machine, not of the run: not written to dumps (a dump read on another
# machine keeps that machine's), and a run's results do not depend on them
MACHINE = ("threads",)


# The upper end of every numeric setting's range (the lower ends are registered above). The
# physics has no hard ceiling for most of them; these are far beyond any meaningful foam
# (lengths and times in units of the bubble size and the relaxation time) and keep every
# product the kernel forms finite. safety and accuracy are fractions; accuracy stops at 0.1
# (a 10% error of the stress): above it the steps RKC takes are no longer small against the
# mesh (at 0.5 and 0.9 a step's points could move 1.5 and 2.7 l_min off the solution and the
# mesh tangled; with the motion's tolerance capped at l_min / 4 the runs ended, but with areas
# 137% and 1.5e5 % off: the held gas pressures are not in the estimate. docs/extremes.md).
_MAXIMUM: dict[str, tuple[float, bool]] = {
    "E_hat": (1e6, False),
    "mu_hat": (1e6, False),
    "lambda": (1e6, False),
    "D_m": (1e6, False),
    "C_w": (1e6, False),
    "l_min": (1e6, False),
    "l_max": (1e6, False),
    "dt": (1e3, False),
    "dt_max": (1e3, False),
    "accuracy": (0.1, False),
    "relax_tol": (1e6, False),
    "max_time": (1e9, False),
    "safety": (1.0, False),
    "record_every": (1e9, False),
    "steps_per_cycle": (1e6, False),
}
for _name, (_hi, _open) in _MAXIMUM.items():
    if _name.lower() in REGISTRY:
        _s = REGISTRY[_name.lower()]
        REGISTRY[_name.lower()] = replace(_s, maximum=_hi, maximum_open=_open)
for _s in list(REGISTRY.values()):  # every number has an upper end
    if _s.kind in ("float", "int", "float_or_auto") and _s.maximum is None:
        REGISTRY[_s.name.lower()] = replace(_s, maximum=1e6)


def dt_cap(settings) -> float:
    """The cap on the automatic step of the settings' integrator: dt_max when set, else
    DT_MAX_EXPLICIT for forward Euler and none (inf) for RKC, whose own caps are the
    protocols' (froth.kernel.step_choice.RKC_MAX_STEP, RKC_STRAIN_STEP)."""
    if settings.dt_max != "auto":
        return float(settings.dt_max)
    return DT_MAX_EXPLICIT if settings.integrator == "explicit" else math.inf


def record_unit(settings) -> float:
    """The record spacing's unit: dt_max when set, else DT_MAX_EXPLICIT (the series of RKC and
    the default trajectory are sampled every record_every x this of simulated time)."""
    return DT_MAX_EXPLICIT if settings.dt_max == "auto" else float(settings.dt_max)


def lookup(name: str) -> Setting:
    s = REGISTRY.get(name.lower())
    if s is None:
        close = [k.name for k in REGISTRY.values() if k.name.lower().startswith(name.lower()[:2])]
        hint = f"did you mean {', '.join(close)}?" if close else "`help set` lists the settings"
        raise FrothError(f"unknown setting '{name}'", hint=hint)
    return s


def coerce(setting: Setting, value: object) -> object:
    """Check and convert a value for a setting; raise FrothError with what was expected."""
    name = setting.name
    if setting.kind == "choice":
        v = str(value).lower()
        if v not in setting.choices:
            raise FrothError(
                f"setting {name} must be one of {', '.join(setting.choices)}, not '{value}'"
            )
        return v
    if setting.kind == "bool":
        if isinstance(value, str):
            v = value.lower()
            if v in ("on", "true", "yes", "1"):
                return True
            if v in ("off", "false", "no", "0"):
                return False
            raise FrothError(f"setting {name} is on or off, not '{value}'")
        return bool(value)
    if setting.kind == "float_or_auto" and isinstance(value, str) and value.lower() == "auto":
        return "auto"
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise FrothError(f"setting {name} needs a number, not '{value}'") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise FrothError(f"setting {name} needs a number, not {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise FrothError(f"setting {name} needs a finite number, not {value}")
    hi = setting.maximum
    where = f" (its range is {setting.range_text()})"
    if setting.positive and v <= 0:
        raise FrothError(f"setting {name} must be positive{where}, not {value}")
    if setting.minimum is not None and v < setting.minimum:
        raise FrothError(f"setting {name} must be at least {setting.minimum:g}{where}, not {value}")
    if hi is not None and (v >= hi if setting.maximum_open else v > hi):
        bound = f"less than {hi:g}" if setting.maximum_open else f"at most {hi:g}"
        raise FrothError(f"setting {name} must be {bound}{where}, not {value}")
    if setting.kind == "int":
        if v != int(v):
            raise FrothError(f"setting {name} needs a whole number, not {value}")
        return int(v)
    return v


class Settings:
    """The values of every registered setting. Attribute access by exact name (``s.E_hat``)."""

    def __init__(self, **values):
        object.__setattr__(self, "_values", {k: s.default for k, s in REGISTRY.items()})
        # the mesh lengths still following the foam's scale (MESH_SCALE): not set yet; the
        # foam's A_av they follow (None: no foam yet) and the refines of that foam
        self._scale_state(set(MESH_SCALE), None, 0)
        for k, v in values.items():
            self.set(k, v)

    def set(self, name: str, value: object) -> None:
        s = lookup(name)
        key = s.name.lower()
        if key in MESH_SCALE:
            if isinstance(value, str) and value.lower() == "auto":
                self._auto.add(key)  # follows the foam again (Session.follow_scale)
                self._reconcile()
                return
            v = coerce(s, value)
            self._auto.discard(key)
            self._values[key] = v
            self._reconcile()
            return
        self._values[key] = coerce(s, value)

    @property
    def auto_mesh(self) -> frozenset[str]:
        """The mesh lengths that still follow the foam's scale (not set)."""
        return frozenset(self._auto)

    def follow_scale(self, a_av: float) -> None:
        """Give the mesh lengths not set the foam's scale: ratio x sqrt(A_av) (MESH_SCALE)."""
        if not (math.isfinite(a_av) and a_av > 0):
            return
        self._scale_state(self._auto, float(a_av), 0)  # a new foam: no refine yet
        self._reconcile()

    def refined(self) -> None:
        """`refine` halved every segment: the lengths that follow the foam halve with it
        (l = ratio x sqrt(A_av) / 2^k after k refines of this foam), so the remesher keeps
        the finer mesh instead of merging it back; set lengths stay as set."""
        self._scale_state(self._auto, self._a_av, self._refined + 1)
        self._reconcile()

    def _scale_state(self, auto: set, a_av: float | None, refined: int) -> None:
        """Which lengths follow the foam, its A_av and the refines since (attributes set past
        ``__setattr__``, which sets registered settings)."""
        object.__setattr__(self, "_auto", auto)
        object.__setattr__(self, "_a_av", a_av)
        object.__setattr__(self, "_refined", int(refined))

    def scale_state(self) -> dict:
        """The state ``_scale_state`` sets, as checkpoints and pickles keep it."""
        return {"auto": sorted(self._auto), "a_av": self._a_av, "refined": self._refined}

    def set_scale_state(self, state: dict) -> None:
        self._scale_state(set(state["auto"]), state.get("a_av"), state.get("refined", 0))

    def _reconcile(self) -> None:
        """One length set, the other following the foam: the one that follows keeps
        l_max >= 2 l_min (a split must not make a too-short segment), l_min at most half the
        set l_max, l_max at least twice the set l_min; otherwise its scale's value."""
        for key in self._auto:
            base = mesh_length(key, self._a_av) if self._a_av else REGISTRY[key].default
            base = base * 0.5**self._refined
            if key == "l_min" and "l_max" not in self._auto:
                base = min(base, 0.5 * self._values["l_max"])
            if key == "l_max" and "l_min" not in self._auto:
                base = max(base, 2.0 * self._values["l_min"])
            self._values[key] = base

    def get(self, name: str) -> object:
        return self._values[lookup(name).name.lower()]

    def __getattr__(self, name: str) -> object:
        if name.startswith("__"):  # (copy and pickle look for hooks before _values exists)
            raise AttributeError(name)
        try:
            return self._values[name.lower()]
        except KeyError:
            raise AttributeError(name) from None

    def __getstate__(self) -> dict:
        return {"values": dict(self._values), **self.scale_state()}

    def __setstate__(self, state: dict) -> None:
        if "values" in state and "auto" in state:
            object.__setattr__(self, "_values", dict(state["values"]))
            self.set_scale_state(state)
        else:  # pickled before the mesh lengths followed the scale: they were fixed
            object.__setattr__(self, "_values", dict(state))
            self._scale_state(set(), None, 0)

    def __setattr__(self, name: str, value: object) -> None:
        self.set(name, value)

    def copy(self) -> Settings:
        new = Settings()
        new._values.update(self._values)
        new.set_scale_state(self.scale_state())
        return new

    def changed(self) -> dict[str, object]:
        """Settings that differ from their defaults, by their registered spelling."""
        return {REGISTRY[k].name: v for k, v in self._values.items() if v != REGISTRY[k].default}

    def as_dict(self) -> dict[str, object]:
        return {REGISTRY[k].name: v for k, v in self._values.items()}

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Settings)
            and self._values == other._values
            and self._auto == other._auto
        )

    def __repr__(self) -> str:
        return f"Settings({self.changed()})"
