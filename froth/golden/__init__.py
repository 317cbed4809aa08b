"""Golden outputs of a user's scenarios: ``froth golden record S.froth`` writes
``S.golden.json`` beside the script (every result it gives, as ``froth run --json`` prints
them, each number with its tolerance), ``froth golden check S.froth`` runs it again and
reports what moved. The pytest plugin (froth.golden.plugin) makes each recorded script a
test. docs/golden.md says how the tolerances are derived and when to re-record.

Above froth.interp (it runs Sessions), beside froth.sweep; froth.cli_main registers the
subcommand.

The file (``FORMAT``)::

    {"format": "froth-golden 1", "script": "S.froth", "about": "...",
     "given": {"KEY" | "COMMAND.KEY" | "*": TOL},   # the user's tolerances; win over derived
     "strict": false,                                # true: a key the record lacks fails
     "results": [{"index": 0, "command": "stress", "line": 7, "rule": "...",
                  "expected": {KEY: value},
                  "tolerance": {KEY: TOL}}]}         # derived at record time

TOL is ``{"rtol": R, "atol": A}`` (numbers: |got - expected| <= max(R |expected|, A), as
math.isclose), ``{"abs": N}`` (an integer count may differ by N), ``"exact"`` or
``"ignore"``. ``froth golden record --force`` re-derives the results and their tolerances and
keeps ``about``, ``given`` and ``strict``.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from froth import fileio
from froth.errors import FrothError, SourceLoc
from froth.interp.interpreter import node_loc
from froth.interp.session import Session
from froth.jsonio import plain

FORMAT = "froth-golden 1"
SUFFIX = ".golden.json"

# Numerics and the machine, not results: never recorded nor compared. Step, split and merge
# counts, time steps, mesh points and segments, wall and simulated times (a relax until
# stops when the solver does), the T1 event list, solver residuals and iteration counts:
# a different step-size heuristic or remeshing that keeps every promise moves them all.
EXCLUDED = frozenset(
    {
        "steps",
        "splits",
        "merges",
        "dt",
        "dt_min",
        "dt_reason",
        "points",
        "segments",
        "time",
        "wall_time",
        "events",
        "worst_area_error",
        "evaluations",
        "stages_max",
        "step_set_by",
        "error_estimate",
        "residual",
        "newton_iterations",
        "rounds",
        "dynamics_bursts",
    }
)

# T1 counts: a T1 fires when a film falls below a length; a correct run that differs by its
# tolerance can flip the one marginal film of a command either way (see docs/golden.md).
T1_KEYS = frozenset({"t1", "t1_total"})
T1_COMMAND_KEYS = {"t1": frozenset({"count"})}
# Keys in units of the stress (normalised: the isotropic part is of order 1); their absolute
# floor is the relative tolerance times that scale, so a stress that crosses zero (sxy of a
# honeycomb) is held to the same promise as its neighbours.
STRESS_KEYS = frozenset(
    {
        "sxx", "syy", "sxy", "sxy_uniform", "gamma_av",  # stress
        "G", "stderr",  # modulus
        "sigma_M", "sigma_Y", "std",  # yield
        "G1", "G2", "G1_fit", "G2_fit",  # moduli
    }
)  # fmt: skip
ROUND_OFF = 1e-9  # relative: another BLAS, numpy or summation order
ROUND_OFF_ABS = 1e-12


def golden_path(script: str | os.PathLike) -> Path:
    """``S.froth`` -> ``S.golden.json`` beside it."""
    p = Path(script)
    return p.with_name(p.stem + SUFFIX) if p.suffix else p.with_name(p.name + SUFFIX)


# ---------------------------------------------------------------------- the tolerance rule
@dataclass
class Bound:
    """What bounds the results from here on: the loosest source since the foam was made."""

    rtol: float = ROUND_OFF
    dynamic: bool = False  # relaxation or dynamics ran: T1 counts get their allowance
    why: list[str] = field(default_factory=list)

    def widen(self, rtol: float, why: str) -> None:
        self.dynamic = True
        if rtol > self.rtol:
            self.rtol = rtol
        if why not in self.why:
            self.why.append(why)

    def rule(self) -> str:
        if not self.why:
            return f"no dynamics since the foam was made: round-off, rtol {ROUND_OFF:g}"
        return f"rtol {self.rtol:g} from " + "; ".join(self.why)


def _dynamics_rtol(settings) -> tuple[float, str]:
    acc = float(settings.accuracy)
    integ = str(settings.integrator)
    if integ == "rkc" and _auto(settings.dt):
        return acc, f"dynamics under rkc with dt auto (accuracy {acc:g})"
    return acc, (
        f"dynamics under {integ} with dt {settings.dt} (no error control: accuracy {acc:g} "
        "stands in; give your own tolerance)"
    )


def _auto(v) -> bool:
    return v is None or (isinstance(v, str) and v.lower() == "auto")


def tolerance_for(command: str, key: str, value, bound: Bound):
    """The derived tolerance of one key of a result (docs/golden.md, "The rule")."""
    if key in T1_KEYS or key in T1_COMMAND_KEYS.get(command, ()):
        return {"abs": 1} if bound.dynamic else "exact"
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return "exact"
    if not _has_float(value):
        return "exact"  # counts and inputs (vertices, films, n, seed): no rounding to allow
    rtol = bound.rtol
    atol = rtol if key in STRESS_KEYS and bound.dynamic else ROUND_OFF_ABS
    return {"rtol": rtol, "atol": max(atol, ROUND_OFF_ABS)}


def _has_float(v) -> bool:
    """A float anywhere in a value: then every number of it (a list, a nested object) gets
    the key's numeric tolerance; strings and booleans in it still compare exactly."""
    if isinstance(v, float):
        return True
    if isinstance(v, list):
        return any(_has_float(x) for x in v)
    if isinstance(v, dict):
        return any(_has_float(x) for x in v.values())
    return False


# ---------------------------------------------------------------------- running a script
class _Remembering(list):
    """The interpreter's stack of running commands, remembering the one that finished last:
    a command's result is emitted just after it leaves the stack."""

    last = None

    def pop(self, *args):
        self.last = super().pop(*args)
        return self.last


class _Recording(Session):
    """A Session that notes, for each result, the command's line and what bounds it."""

    def __init__(self, **kw):
        super().__init__(**kw)
        self.bound = Bound()
        self.meta: list[dict] = []
        self.interpreter.commands = _Remembering()

    def set_foam(self, foam) -> None:  # a generator or a load: a new foam, a new history
        super().set_foam(foam)
        self.bound = Bound()

    def relax(self, time=None, until=None) -> dict:
        if until is not None:
            tol = max(float(until), ROUND_OFF)
            self.bound.widen(tol, f"relax until {until:g} (the force residual, rtol = TOL)")
        else:
            self.bound.widen(*_dynamics_rtol(self.settings))
        return super().relax(time=time, until=until)

    def shear(self, strain, rate=None) -> dict:
        if rate is None:
            tol = max(float(self.settings.relax_tol), ROUND_OFF)
            self.bound.widen(tol, f"quasi-static shear (relax_tol {tol:g})")
        else:
            self.bound.widen(*_dynamics_rtol(self.settings))
        return super().shear(strain, rate=rate)

    def oscillate(self, amp, freq, cycles) -> dict:
        self.bound.widen(*_dynamics_rtol(self.settings))
        return super().oscillate(amp, freq, cycles)

    def emit(self, result: dict) -> dict:
        kept = super().emit(result)
        last = getattr(self.interpreter.commands, "last", None)
        loc = node_loc(last[1], last[2]) if last is not None else None
        self.meta.append(
            {
                "line": loc.line if loc else None,
                "column": loc.column if loc else None,
                "text": loc.text if loc else None,
                "bound": Bound(self.bound.rtol, self.bound.dynamic, list(self.bound.why)),
            }
        )
        return kept


@dataclass
class Run:
    script: str
    results: list[dict]  # plain JSON, excluded keys removed
    meta: list[dict]


def run_script(script: str | os.PathLike, err=None, signalled: list | None = None) -> Run:
    """Run ``script`` as ``froth run SCRIPT --json`` does (default settings), its human output
    swallowed and its notes on ``err``; the results without the excluded keys. SIGINT and
    SIGTERM stop it at its next safe point (FrothInterrupted); the signal that did is appended
    to ``signalled`` (the CLI's exit status: 130 or 143)."""
    session = _Recording(out=io.StringIO(), err=err)
    guard = None
    try:
        try:
            with session.interruptible(sigterm=True) as guard:
                session.run_file(os.fspath(script))
        finally:
            if signalled is not None and guard is not None and guard.signum is not None:
                signalled.append(guard.signum)
        results = [
            {k: v for k, v in plain(r).items() if k not in EXCLUDED} for r in session.results
        ]
        return Run(os.fspath(script), results, session.meta)
    finally:
        session.close()


# ---------------------------------------------------------------------- record
def build(run: Run, old: dict | None = None) -> dict:
    """The golden file's content for a run (``old``: the file it replaces; its ``about``,
    ``given`` and ``strict`` are kept)."""
    old = old or {}
    results = []
    for i, (res, meta) in enumerate(zip(run.results, run.meta, strict=True)):
        command = str(res.get("command", "?"))
        bound = meta["bound"]
        results.append(
            {
                "index": i,
                "command": command,
                "line": meta["line"],
                "rule": bound.rule(),
                "expected": res,
                "tolerance": {
                    k: tolerance_for(command, k, v, bound) for k, v in res.items() if k != "command"
                },
            }
        )
    return {
        "format": FORMAT,
        "script": Path(run.script).name,
        "about": old.get(
            "about",
            "recorded by `froth golden record`; the tolerances are derived (docs/golden.md): "
            "put your own per key in `given`",
        ),
        "given": old.get("given", {}),
        "strict": bool(old.get("strict", False)),
        "results": results,
    }


_SMALL = re.compile(
    r'\{\s*("(?:rtol|atol|abs)": [^,{}\[\]\n]+)(?:,\s*("(?:rtol|atol)": [^,{}\[\]\n]+))?\s*\}'
)
_NUMBERS = re.compile(r"\[\s*((?:-?[0-9.eE+-]+|null),?\s*)+\]")


def dumps(golden: dict) -> str:
    """The file's text: indented, a tolerance and a list of numbers on one line each."""
    text = json.dumps(golden, indent=1, allow_nan=False)
    text = _SMALL.sub(lambda m: "{" + ", ".join(g for g in m.groups() if g) + "}", text)
    text = _NUMBERS.sub(lambda m: "[" + " ".join(m.group(0)[1:-1].split()) + "]", text)
    if json.loads(text) != json.loads(json.dumps(golden)):  # never: the compacting is lossless
        text = json.dumps(golden, indent=1, allow_nan=False)
    return text + "\n"


def read_golden(path: str | os.PathLike) -> dict:
    """A golden file, checked for its shape; FrothError naming it when it is not one."""
    path = os.fspath(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FrothError(f"{path}: no such golden file") from None
    except OSError as err:
        raise FrothError(f"{path}: cannot be read ({err.strerror or err})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise FrothError(
            f"{err.msg}", SourceLoc(path, err.lineno, err.colno, _line(text, err.lineno))
        ) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise FrothError(
            f'{path}: not a golden file (no "format": "{FORMAT}")',
            hint="record one with `froth golden record SCRIPT`",
        )
    if not isinstance(data.get("results"), list) or not isinstance(data.get("given", {}), dict):
        raise FrothError(f'{path}: "results" must be a list and "given" an object')
    for name, tol in data.get("given", {}).items():
        _check_tol(tol, f'{path}: given "{name}"')
    for r in data["results"]:
        if not isinstance(r, dict) or not isinstance(r.get("expected"), dict):
            raise FrothError(f'{path}: each result needs an "expected" object')
        for name, tol in r.get("tolerance", {}).items():
            _check_tol(tol, f'{path}: result {r.get("index")} tolerance "{name}"')
    return data


def _line(text: str, n: int) -> str | None:
    lines = text.splitlines()
    return lines[n - 1] if 0 < n <= len(lines) else None


def _check_tol(tol, where: str) -> None:
    if tol in ("exact", "ignore"):
        return
    if isinstance(tol, dict) and tol and set(tol) <= {"rtol", "atol"}:
        if all(_nonneg(tol[k]) for k in tol):
            return
    elif isinstance(tol, dict) and set(tol) == {"abs"} and _nonneg(tol["abs"]):
        return
    raise FrothError(
        f'{where}: a tolerance is {{"rtol": R, "atol": A}}, {{"abs": N}}, "exact" or '
        f'"ignore", not {json.dumps(tol)}',
        hint="R, A, N are numbers >= 0 (docs/golden.md)",
    )


def _nonneg(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0


def record(
    script: str | os.PathLike, force: bool = False, err=None, signalled: list | None = None
) -> tuple[Path, dict]:
    """Run ``script`` and write its golden file; refuses to replace one without ``force``
    (then ``about``, ``given`` and ``strict`` are kept). Nothing is written when the script
    fails."""
    target = golden_path(script)
    old = None
    if target.exists():
        if not force:
            raise FrothError(
                f"{target} exists: not replaced",
                hint=f"`froth golden record --force {script}` re-records it (keeping its "
                "about, given and strict); review the diff before committing",
            )
        old = read_golden(target)
    run = run_script(script, err=err, signalled=signalled)
    golden = build(run, old)
    fileio.write_text(target, dumps(golden))
    return target, golden


# ---------------------------------------------------------------------- check
@dataclass
class Moved:
    index: int | None
    command: str
    key: str
    expected: object
    got: object
    tolerance: object
    line: int | None = None
    column: int | None = None

    def shown(self) -> str:
        return (
            f"  {self.key}: expected {_short(self.expected)}, got {_short(self.got)} "
            f"({_tol_text(self.tolerance)})"
        )


def _short(v) -> str:
    text = json.dumps(v) if not isinstance(v, float) else repr(v)
    return text if len(text) <= 80 else text[:77] + "..."


def _tol_text(tol) -> str:
    if isinstance(tol, dict) and "abs" in tol:
        return f"tolerance ± {tol['abs']}"
    if isinstance(tol, dict):
        return "tolerance " + ", ".join(f"{k} {tol[k]:g}" for k in ("rtol", "atol") if k in tol)
    return f"tolerance {tol}"


def _given(golden: dict, command: str, key: str, used: set | None = None):
    given = golden.get("given", {})
    for name in (f"{command}.{key}", key, "*"):
        if name in given:
            if used is not None:
                used.add(name)
            return given[name]
    return None


def compare_value(got, want, tol) -> bool:
    """Whether ``got`` is within ``tol`` of ``want`` (lists element by element)."""
    if tol == "ignore":
        return True
    if isinstance(want, list):
        return (
            isinstance(got, list)
            and len(got) == len(want)
            and all(compare_value(g, w, tol) for g, w in zip(got, want, strict=True))
        )
    if isinstance(want, dict):
        return (
            isinstance(got, dict)
            and set(got) == set(want)
            and all(compare_value(got[k], want[k], tol) for k in want)
        )
    if isinstance(want, bool) or isinstance(got, bool):
        return type(got) is type(want) and got == want  # True is not 1 here
    if want is None or got is None or isinstance(want, str) or not isinstance(got, (int, float)):
        return got == want
    if tol == "exact" or not isinstance(tol, dict):
        return got == want
    if "abs" in tol:
        if isinstance(want, int) and isinstance(got, int):
            return abs(got - want) <= tol["abs"]
        return math.isclose(got, want, rel_tol=0.0, abs_tol=float(tol["abs"]))
    return math.isclose(
        got, want, rel_tol=float(tol.get("rtol", 0.0)), abs_tol=float(tol.get("atol", 0.0))
    )


@dataclass
class Report:
    script: str
    golden: str
    checked: int = 0  # values compared
    moved: list[Moved] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)  # results missing, extra, out of order
    notes: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.moved and not self.problems

    def text(self, source: str | None = None) -> str:
        """The per-key report: each moved result as ``file:line:col: ...`` with a caret under
        its command, then one line per key (expected, got, tolerance)."""
        if self.ok:
            return f"{self.script}: {self.checked} values match {self.golden}"
        out = []
        by_result: dict[int | None, list[Moved]] = {}
        for m in self.moved:
            by_result.setdefault(m.index, []).append(m)
        lines = source.splitlines() if source is not None else []
        for index, moved in by_result.items():
            m0 = moved[0]
            head = (
                f"result {index} (`{m0.command}`): {len(moved)} value{'s' * (len(moved) > 1)} moved"
            )
            if m0.line:
                text = lines[m0.line - 1] if 0 < m0.line <= len(lines) else None
                col = m0.column or ((len(text) - len(text.lstrip()) + 1) if text else 1)
                out.append(str(FrothError(head, SourceLoc(self.script, m0.line, col, text))))
            else:
                out.append(f"{self.script}: {head}")
            out += [m.shown() for m in moved]
        out += [f"{self.script}: {p}" for p in self.problems]
        n = len(self.moved)
        out.append(
            f"{self.script}: {n} of {self.checked} values moved from {self.golden}"
            + (f"; {len(self.problems)} other difference(s)" if self.problems else "")
        )
        out.append(
            f"hint: if the change is intended, `froth golden record --force {self.script}` "
            "re-records (review the diff); docs/golden.md says how to choose tolerances"
        )
        return "\n".join(out)

    def as_dict(self) -> dict:
        return {
            "command": "golden check",
            "script": self.script,
            "golden": self.golden,
            "ok": self.ok,
            "checked": self.checked,
            "moved": [vars(m) for m in self.moved],
            "problems": self.problems,
            "notes": self.notes,
        }


def compare(run: Run, golden: dict, golden_name: str = "") -> Report:
    """What moved between a run and its golden file."""
    report = Report(run.script, golden_name or os.fspath(golden_path(run.script)))
    strict = bool(golden.get("strict", False))
    want_all = golden["results"]
    used: set[str] = set()
    for i, want in enumerate(want_all):
        expected = want["expected"]
        command = str(expected.get("command", want.get("command", "?")))
        line = want.get("line")
        if i >= len(run.results):
            report.problems.append(
                f"result {i} (`{command}`, line {line}) is missing: the script gave "
                f"{len(run.results)} results, the golden file has {len(want_all)}"
            )
            continue
        got = run.results[i]
        got_line = run.meta[i]["line"] if i < len(run.meta) else None
        got_col = run.meta[i]["column"] if i < len(run.meta) else None
        if got.get("command") != expected.get("command"):
            report.problems.append(
                f"result {i}: expected a `{command}` result (line {line}), got "
                f"`{got.get('command')}` (line {got_line}): the script's commands changed; "
                "re-record it"
            )
            continue
        derived = want.get("tolerance", {})
        for key in sorted(set(expected) | set(got)):
            if key == "command" or key in EXCLUDED:
                continue
            tol = _given(golden, command, key, used)
            if tol is None:
                tol = derived.get(key, "exact")
            if tol == "ignore":
                continue
            if key not in expected:
                msg = f"result {i} (`{command}`): `{key}` is new (not in the golden file)"
                (report.problems if strict else report.notes).append(msg)
                continue
            report.checked += 1
            if key not in got:
                report.moved.append(
                    Moved(
                        i, command, key, expected[key], "(missing)", tol, got_line or line, got_col
                    )
                )
            elif not compare_value(got[key], expected[key], tol):
                report.moved.append(
                    Moved(i, command, key, expected[key], got[key], tol, got_line or line, got_col)
                )
    for name in sorted(set(golden.get("given", {})) - used):  # a typo would hold nothing
        report.notes.append(f'given "{name}" matches no key of any result')
    for j in range(len(want_all), len(run.results)):
        report.problems.append(
            f"result {j} (`{run.results[j].get('command')}`, line {run.meta[j]['line']}) is "
            f"new: the golden file has {len(want_all)} results"
        )
    return report


def check(script: str | os.PathLike, err=None, signalled: list | None = None) -> Report:
    """Run ``script`` again and compare it with its golden file."""
    target = golden_path(script)
    if not os.path.exists(script):
        raise FrothError(f"no such file: {os.fspath(script)}")  # as froth run says it
    if not target.exists():
        raise FrothError(
            f"{script}: no golden file {target}",
            hint=f"record it with `froth golden record {script}`",
        )
    golden = read_golden(target)
    return compare(run_script(script, err=err, signalled=signalled), golden, os.fspath(target))
