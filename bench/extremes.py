"""The extremes matrix of the settings (docs/extremes-matrix.md), run as a user runs froth.

    python bench/extremes.py                # the whole matrix, a markdown table on stdout
    python bench/extremes.py --json         # one JSON row per case
    python bench/extremes.py --write        # and replace the table in docs/extremes-matrix.md
    python bench/extremes.py --foam 16      # only the 16-bubble foam
    python bench/extremes.py --only E_hat   # only the cases of one setting

Every setting that changes the dynamics (froth/settings.py) is set, alone, to the ends of its
range in docs/limits.md (an open end: a value just inside it, 1e-12 for (0, ...]), to its
default x 1e3 and / 1e3 (a value out of range is kept: it must be refused at its `set`), and
to the paper's values, on `voronoi 16 seed 1` and `voronoi 320 seed 1 area 0.09`, under `set integrator rkc` (the default) and
`set integrator explicit`. The script of a case (script()) generates the foam, sets the one
setting, prints `info`, relaxes for RELAX_T (forward Euler at the paper's settings: ~100-150
steps on the 16 foam), shears by 0.02 at rate 1, then prints `stress` and `info`. Each case is
`froth run --json` in its own folder with a wall-clock budget (BUDGET_S); two run at a time.

Outcomes (classify()):

  finished    exit 0; the area (info's total_area against box_area) and surfactant mass
              (info's surfactant_mass before and after) kept to 1e-12 relative, nothing NaN;
              else `broken` (a violation: finished with an invariant lost)
  refused     exit 1 before any dynamics ran: the message's file:line is the `set` line, or the
              first dynamics command with no step done (no blow-up dump, no t > 0 named)
  failed      exit 1 after steps: the message is kept
  timeout     over the budget (stopped with SIGTERM, then SIGKILL): a finding, not a pass
              (the steps are those done when SIGTERM stopped the command, if it printed them)
  internal    exit 2 (a bug), or any other exit code

A violation: one integrator finishes and the other fails mid-run on the same foam and setting,
or the default (rkc) runs out of the budget where forward Euler finishes; a `broken` finish; an
internal error. Forward Euler over the budget where RKC finishes is listed (slower than the
default), not a violation: the default is the one promised never to be worse. tests/test_extremes_settings.py runs the
same cases (CASES) as tests.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "extremes-matrix.md"

FOAMS = {"16": "voronoi 16 seed 1", "320": "voronoi 320 seed 1 area 0.09"}
INTEGRATORS = ("rkc", "explicit")
RELAX_T = 0.01
SHEAR = "shear 0.02 rate 1"
BUDGET_S = 60.0
TOL = 1e-12  # area and surfactant mass, relative: both only move between bubbles and films

# (setting, value, what the value is). The D_m default is auto = Gamma_eq / (mu sqrt(A_av)):
# 4 on the 16 foam (A_av = 1/16), 3.3 on the 320 foam (0.09); x/÷ 1e3 of it is taken as 4e3 and
# 4e-3. dt and dt_max: dt auto is 1e-4 (dt_max) at the paper's settings, so its x/÷ 1e3 are
# those of 1e-4. The paper's values (Zaccagnino & Cox 2020, section 3): E_hat 0.5, 1, 2 and
# mu_hat 0.5, 1, 1.5 (scripts/paper/variants.py); lambda 1, C_w 50, l_min 0.021, l_max 0.12,
# D_m auto and dt 1e-4 are the defaults (the "defaults" case).
VALUES: tuple[tuple[tuple[tuple[str, str], ...], str], ...] = (
    ((), "defaults (the paper's section 3)"),
    ((("E_hat", "0"),), "lower bound"),
    ((("E_hat", "1e6"),), "upper bound"),
    ((("E_hat", "1e-3"),), "default / 1e3"),
    ((("E_hat", "1e3"),), "default x 1e3"),
    ((("E_hat", "0.5"),), "paper"),
    ((("E_hat", "2"),), "paper"),
    ((("mu_hat", "1e-12"),), "lower bound (open)"),
    ((("mu_hat", "1e6"),), "upper bound"),
    ((("mu_hat", "1e-3"),), "default / 1e3"),
    ((("mu_hat", "1e3"),), "default x 1e3"),
    ((("mu_hat", "0.5"),), "paper"),
    ((("mu_hat", "1.5"),), "paper"),
    ((("lambda", "1e-12"),), "lower bound (open)"),
    ((("lambda", "1e6"),), "upper bound"),
    ((("lambda", "1e-3"),), "default / 1e3"),
    ((("lambda", "1e3"),), "default x 1e3"),
    ((("D_m", "0"),), "lower bound"),
    ((("D_m", "1e6"),), "upper bound"),
    ((("D_m", "4e-3"),), "auto / 1e3"),
    ((("D_m", "4e3"),), "auto x 1e3"),
    ((("C_w", "1e-12"),), "lower bound (open)"),
    ((("C_w", "1e6"),), "upper bound"),
    ((("C_w", "0.05"),), "default / 1e3"),
    ((("C_w", "5e4"),), "default x 1e3"),
    ((("l_min", "1e-12"),), "l_min lower bound (open)"),
    ((("l_max", "1e6"),), "l_max upper bound"),
    ((("l_max", "1e-12"), ("l_min", "5e-13")), "l_max lower bound (open)"),
    ((("l_max", "1e6"), ("l_min", "5e5")), "l_min upper bound"),
    ((("l_min", "2.1e-5"),), "l_min / 1e3"),
    ((("l_max", "120"),), "l_max x 1e3"),
    ((("l_max", "1.2e-4"), ("l_min", "2.1e-5")), "both / 1e3"),
    ((("l_max", "120"), ("l_min", "21")), "both x 1e3"),
    ((("dt", "1e-12"),), "lower bound (open)"),
    ((("dt", "1000"),), "upper bound"),
    ((("dt", "1e-7"),), "1e-4 / 1e3"),
    ((("dt", "0.1"),), "1e-4 x 1e3"),
    ((("dt", "1e-4"),), "paper"),
    ((("dt_max", "1e-12"),), "lower bound (open)"),
    ((("dt_max", "1000"),), "upper bound"),
    ((("dt_max", "1e-7"),), "default / 1e3"),
    ((("dt_max", "0.1"),), "default x 1e3"),
    ((("accuracy", "1e-12"),), "lower bound (open)"),
    ((("accuracy", "0.1"),), "upper bound"),
    ((("accuracy", "1e-6"),), "default / 1e3"),
    ((("accuracy", "1"),), "default x 1e3 (out of range)"),
    ((("safety", "1e-12"),), "lower bound (open)"),
    ((("safety", "1"),), "upper bound"),
    ((("safety", "7e-4"),), "default / 1e3"),
    ((("pressure", "exact"),), "choice"),
    ((("exchange", "cyclic"),), "choice"),
    ((("vertex_drag", "consistent"),), "choice"),
    ((("vertex_pressure", "off"),), "choice"),
    ((("curved_films", "off"),), "choice"),
    ((("gas_implicit", "off"),), "choice"),
)
# Not in the matrix: relax_tol (only `relax until` and quasi-static shear read it), max_time
# (a cap on T, refused up front: tests/test_faults.py), record_every and progress (output only).

# The 320-bubble foam runs every value too (VALUES_320 = None); a set of labels here would
# restrict it to those.
VALUES_320: set[str] | None = None


@dataclass(frozen=True)
class Case:
    foam: str  # "16" or "320"
    integrator: str
    sets: tuple[tuple[str, str], ...]
    kind: str

    @property
    def label(self) -> str:
        return " ".join(f"{k}={v}" for k, v in self.sets) or "defaults"

    @property
    def id(self) -> str:
        return f"{self.foam}-{self.integrator}-{self.label.replace(' ', '-')}"


def cases(foams=("16", "320")) -> list[Case]:
    out = []
    for foam in foams:
        for sets, kind in VALUES:
            c = Case(foam, "rkc", sets, kind)
            if foam == "320" and VALUES_320 is not None and c.label not in VALUES_320:
                continue
            for integ in INTEGRATORS:
                out.append(Case(foam, integ, sets, kind))
    return out


CASES = cases()

# The lines of script(): the generator is line 1, the integrator line 2, the settings from 3.
SET_LINE = 3


def script(case: Case) -> str:
    lines = [FOAMS[case.foam], f"set integrator {case.integrator}"]
    lines += [f"set {k} {v}" for k, v in case.sets]
    lines += ["info", f"relax {RELAX_T:g}", SHEAR, "stress", "info"]
    return "\n".join(lines) + "\n"


def dynamics_line(case: Case) -> int:
    return SET_LINE + len(case.sets) + 1  # after the sets and the first info


@dataclass
class Row:
    id: str
    foam: str
    integrator: str
    setting: str
    kind: str
    outcome: str
    exit: int | None
    steps: int | None
    evaluations: int | None
    wall: float | None  # the dynamics (relax + shear wall_time), s
    elapsed: float  # the whole process, s
    area_error: float | None
    mass_change: float | None
    nan: bool
    line: int | None  # the script line the error message names (file:line:col), if any
    message: str


def _nonfinite(x) -> bool:
    if isinstance(x, float):
        return not math.isfinite(x)
    if isinstance(x, dict):
        return any(_nonfinite(v) for v in x.values())
    if isinstance(x, list):
        return any(_nonfinite(v) for v in x)
    return False


_WHERE = re.compile(r"^(?P<file>[^\s:]+\.froth):(?P<line>\d+):(?P<col>\d+): (?P<msg>.*)$", re.M)
_T_NAMED = re.compile(r"\bt = ([0-9.eE+-]+)")


def classify(case: Case, rc: int | None, stdout: str, stderr: str, folder: Path) -> dict:
    """The outcome of one run and what it measured (see the module's docstring)."""
    results = []
    for line in stdout.splitlines():
        line = line.strip()
        if line.startswith("{"):
            try:
                results.append(json.loads(line))
            except json.JSONDecodeError:
                pass
    infos = [r for r in results if r.get("command") == "info"]
    dyn = [r for r in results if r.get("command") in ("relax", "shear")]
    steps = sum(int(r.get("steps", 0)) for r in dyn) if dyn else None
    evals = sum(int(r.get("evaluations", r.get("steps", 0))) for r in dyn) if dyn else None
    wall = sum(float(r.get("wall_time", 0.0)) for r in dyn) if dyn else None
    area_err = mass = None
    if len(infos) >= 2:  # the info after the dynamics (a run stopped early has none)
        last = infos[-1]
        area_err = abs(last["total_area"] - last["box_area"]) / last["box_area"]
        m0, m1 = infos[0]["surfactant_mass"], infos[-1]["surfactant_mass"]
        mass = abs(m1 - m0) / abs(m0) if m0 else abs(m1 - m0)
    nan = any(_nonfinite(r) for r in results)
    where = _WHERE.search(stderr)
    message = ""
    if where:
        message = f"{where['line']}:{where['col']}: {where['msg']}".replace(f"{folder}/", "")
    elif stderr.strip():
        message = stderr.strip().splitlines()[-1]
    if rc is None:
        outcome = "timeout"
        message = f"over {BUDGET_S:g} s"
    elif rc == 0:
        ok = (
            area_err is not None
            and mass is not None
            and area_err <= TOL
            and mass <= TOL
            and not nan
        )
        outcome = "finished" if ok else "broken"
    elif rc == 1:
        line = int(where["line"]) if where else -1
        blowup = any(folder.glob("froth-blowup-*"))
        named = _T_NAMED.search(where["msg"]) if where else None
        t_named = float(named.group(1)) if named else 0.0
        at_sets = SET_LINE <= line < SET_LINE + len(case.sets)
        at_start = line == dynamics_line(case) and not blowup and t_named == 0.0 and not dyn
        outcome = "refused" if (at_sets or at_start) else "failed"
    else:
        outcome = "internal"
    # a run under rkc that took forward Euler steps at a set or capped step says so
    # (protocols.Run.explicit_step): the table's message names the kernel
    kernels = sorted({r["kernel"] for r in dyn if "kernel" in r})
    if kernels and not message:
        message = f"kernel: {', '.join(kernels)} (forward Euler steps under rkc)"
    return {
        "outcome": outcome,
        "steps": steps,
        "evaluations": evals,
        "wall": wall,
        "area_error": area_err,
        "mass_change": mass,
        "nan": nan,
        "line": int(where["line"]) if where else None,
        "message": message,
    }


def froth_cmd() -> list[str]:
    exe = Path(sys.executable).parent / "froth"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "froth"]


def run_case(case: Case, budget: float = BUDGET_S) -> Row:
    """Run one case as `froth run --json` in a fresh folder, within ``budget`` seconds."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    with tempfile.TemporaryDirectory(prefix="froth-extremes-") as tmp:
        folder = Path(tmp)
        path = folder / "case.froth"
        path.write_text(script(case))
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            [*froth_cmd(), "run", "--json", str(path)],
            cwd=folder,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        try:
            out, err = proc.communicate(timeout=budget)
            rc = proc.returncode
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGTERM)  # froth stops at its next safe point
            try:
                out, err = proc.communicate(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                out, err = proc.communicate()
            rc = None
        elapsed = time.perf_counter() - t0
        got = classify(case, rc, out, err, folder)
    return Row(
        id=case.id,
        foam=case.foam,
        integrator=case.integrator,
        setting=case.label,
        kind=case.kind,
        exit=rc,
        elapsed=elapsed,
        **got,
    )


def violations(rows: list[Row]) -> list[str]:
    """What breaks the matrix's promise, one line each."""
    out = []
    by = {}
    for r in rows:
        by.setdefault((r.foam, r.setting), {})[r.integrator] = r
    for (foam, setting), pair in by.items():
        for a, b in (("rkc", "explicit"), ("explicit", "rkc")):
            if a in pair and b in pair:
                late = ("failed", "timeout") if b == "rkc" else ("failed",)
                if pair[a].outcome == "finished" and pair[b].outcome in late:
                    out.append(
                        f"{foam} bubbles, {setting}: {a} finished, {b} {pair[b].outcome}"
                        f" ({pair[b].message})"
                    )
    for r in rows:
        if r.outcome == "broken":
            out.append(
                f"{r.foam} bubbles, {r.setting}, {r.integrator}: finished with area error "
                f"{_g(r.area_error)}, mass change {_g(r.mass_change)}, NaN {r.nan}"
            )
        if r.outcome == "internal":
            out.append(
                f"{r.foam} bubbles, {r.setting}, {r.integrator}: internal error ({r.message})"
            )
    return out


def _g(x, fmt=".3g") -> str:
    return "" if x is None else format(x, fmt)


def table(rows: list[Row]) -> str:
    head = (
        "| foam | setting | value is | integrator | outcome | steps | evaluations | "
        "dynamics wall (s) | area error | mass change | NaN | message |\n"
        "| --- | --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: | --- | --- |\n"
    )
    lines = []
    for r in rows:
        msg = r.message.replace("|", "\\|")
        if len(msg) > 160:
            msg = msg[:157] + "..."
        lines.append(
            f"| {r.foam} | `{r.setting}` | {r.kind} | {r.integrator} | {r.outcome} | "
            f"{_g(r.steps, 'd')} | {_g(r.evaluations, 'd')} | {_g(r.wall, '.2f')} | "
            f"{_g(r.area_error, '.1e')} | {_g(r.mass_change, '.1e')} | "
            f"{'yes' if r.nan else ''} | {msg} |"
        )
    return head + "\n".join(lines) + "\n"


def summary(rows: list[Row]) -> str:
    out = []
    for foam in FOAMS:
        for integ in INTEGRATORS:
            sel = [r for r in rows if r.foam == foam and r.integrator == integ]
            if not sel:
                continue
            counts = {}
            for r in sel:
                counts[r.outcome] = counts.get(r.outcome, 0) + 1
            parts = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
            out.append(f"- {foam} bubbles, {integ}: {len(sel)} cases: {parts}")
    return "\n".join(out) + "\n"


BEGIN = "<!-- matrix: begin (bench/extremes.py --write) -->"
END = "<!-- matrix: end -->"


def section(rows: list[Row], total_s: float) -> str:
    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
        capture_output=True,
        text=True,
    ).stdout.strip()
    dirty = subprocess.run(
        ["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
        capture_output=True,
        text=True,
    ).stdout.strip()
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    v = violations(rows)
    parts = [
        BEGIN,
        f"Run {when} on commit {commit}{' (with uncommitted changes)' if dirty else ''}: "
        f"{len(rows)} cases, budget {BUDGET_S:g} s each, two at a time, {total_s / 60:.1f} min "
        "in all (on a machine shared with other work: wall times are indicative).",
        "",
        "### Violations",
        "",
        "\n".join(f"- {x}" for x in v) if v else "None.",
        "",
        "### Outcomes",
        "",
        summary(rows),
        "### The table",
        "",
        table(rows),
        END,
    ]
    return "\n".join(parts) + "\n"


def write_doc(rows: list[Row], total_s: float) -> None:
    text = DOC.read_text() if DOC.exists() else ""
    new = section(rows, total_s)
    if BEGIN in text and END in text:
        a = text.index(BEGIN)
        b = text.index(END) + len(END) + 1
        text = text[:a] + new + text[b:]
    else:
        text = text.rstrip("\n") + "\n\n" + new
    DOC.write_text(text)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="one JSON row per case")
    p.add_argument("--write", action="store_true", help="replace the table in " + str(DOC))
    p.add_argument("--foam", choices=tuple(FOAMS), action="append", help="only this foam")
    p.add_argument("--only", action="append", help="only the cases of this setting")
    p.add_argument("--case", action="append", help="only the cases of this label (dt=1e-7)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--budget", type=float, default=BUDGET_S, help="seconds a case may take")
    a = p.parse_args(argv)
    todo = cases(tuple(a.foam) if a.foam else tuple(FOAMS))
    if a.only:
        todo = [c for c in todo if any(k in a.only for k, _ in c.sets)]
    if a.case:
        todo = [c for c in todo if c.label in a.case]
    t0 = time.perf_counter()
    rows: dict[str, Row] = {}
    with ThreadPoolExecutor(a.workers) as pool:
        futs = {pool.submit(run_case, c, a.budget): c for c in todo}
        for i, f in enumerate(as_completed(futs), 1):
            r = f.result()
            rows[r.id] = r
            print(
                f"[{i}/{len(todo)} {time.perf_counter() - t0:6.0f} s] {r.id}: {r.outcome}"
                f" ({r.elapsed:.1f} s){' ' + r.message[:100] if r.message else ''}",
                file=sys.stderr,
                flush=True,
            )
    total = time.perf_counter() - t0
    ordered = [rows[c.id] for c in todo]
    if a.json:
        for r in ordered:
            print(json.dumps(asdict(r)))
    else:
        v = violations(ordered)
        print("Violations:\n" + ("\n".join(f"- {x}" for x in v) if v else "None.") + "\n")
        print(summary(ordered))
        print(table(ordered))
    print(f"total wall time {total:.0f} s", file=sys.stderr)
    if a.write:
        write_doc(ordered, total)
    return 0


if __name__ == "__main__":
    sys.exit(main())
