"""Golden scenarios: tests/golden/NAME.froth and NAME.json. They compare physical outputs
only, so that they fail for physics, not for a compiler, a step-size heuristic or a remeshing
change: stress, energy, areas, surfactant mass, strain, the topology of the foam (vertices,
films, bubbles, Euler number) and the T1 count. Step, split and merge counts, time steps,
mesh points and segments, wall and simulated times and the T1 event list are never compared
(``NUMERICS``).

NAME.json: ``{"about": why the tolerance is what it is, "tolerance": {"rtol": R, "atol": A}``
(for every compared number), ``"counts": {KEY: N}`` (integer counts, such as the T1 count,
that may differ by N), ``"results": [one dict per result, as `froth run --json` prints them,
physical keys only]}``. ``pytest --regen-golden`` rewrites the results from the current code
(keeping "about", the tolerance and the counts); review the diff before committing.
"""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import pytest

from froth.interp.session import Session
from froth.jsonio import plain

GOLDEN = Path(__file__).resolve().parent / "golden"
SCENARIOS = sorted(GOLDEN.glob("*.froth"))
DEFAULT = {
    "about": "no dynamics: round-off only",
    "tolerance": {"rtol": 1e-9, "atol": 1e-12},
    "counts": {},
}

# Numerics, not physics: never compared, not written into the golden files.
NUMERICS = frozenset(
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


def run_scenario(path: Path) -> list[dict]:
    s = Session(out=io.StringIO(), err=io.StringIO())
    try:
        s.run(path.read_text(), filename=path.name)
        return [physical(plain(r)) for r in s.results]
    finally:
        s.close()


def physical(result: dict) -> dict:
    return {k: v for k, v in result.items() if k not in NUMERICS}


def compare(got, want, rtol: float, atol: float, counts: dict, where: str, key=None) -> list[str]:
    """Differences between a result and its expectation, as readable lines."""
    if isinstance(want, dict):
        if not isinstance(got, dict):
            return [f"{where}: expected a dict, got {got!r}"]
        out = []
        for k in sorted((set(want) | set(got)) - NUMERICS):
            if k not in got:
                out.append(f"{where}.{k}: missing")
            elif k not in want:
                out.append(f"{where}.{k}: unexpected (regenerate if it is new)")
            else:
                out += compare(got[k], want[k], rtol, atol, counts, f"{where}.{k}", k)
        return out
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            return [f"{where}: expected {len(want)} items, got {got!r:.80}"]
        out = []
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            out += compare(g, w, rtol, atol, counts, f"{where}[{i}]", key)
        return out
    if isinstance(want, bool) or isinstance(got, bool) or want is None or isinstance(want, str):
        return [] if got == want else [f"{where}: expected {want!r}, got {got!r}"]
    if isinstance(want, int) and isinstance(got, int) and key in counts:
        if abs(got - want) <= counts[key]:
            return []
        return [f"{where}: expected {want} ± {counts[key]}, got {got}"]
    if isinstance(want, (int, float)) and isinstance(got, (int, float)):
        if math.isclose(got, want, rel_tol=rtol, abs_tol=atol):
            return []
        return [f"{where}: expected {want!r}, got {got!r} (rtol {rtol:g}, atol {atol:g})"]
    return [f"{where}: expected {want!r}, got {got!r}"]


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_golden(path: Path, regen_golden: bool, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a scenario's outputs (trajectories, movies) land here
    expected_path = path.with_suffix(".json")
    meta = json.loads(expected_path.read_text()) if expected_path.exists() else dict(DEFAULT)
    results = run_scenario(path)
    if regen_golden:
        meta = {
            "about": meta.get("about", DEFAULT["about"]),
            "tolerance": meta.get("tolerance", DEFAULT["tolerance"]),
            "counts": meta.get("counts", {}),
            "results": results,
        }
        expected_path.write_text(json.dumps(meta, indent=1) + "\n")
        return
    assert expected_path.exists(), f"no {expected_path.name}: run pytest --regen-golden"
    tol = meta["tolerance"]
    problems = compare(
        results,
        meta["results"],
        float(tol.get("rtol", 0.0)),
        float(tol.get("atol", 0.0)),
        {k: int(n) for k, n in meta.get("counts", {}).items()},
        path.stem,
    )
    assert not problems, "\n".join(problems[:20])


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_golden_files_hold_physics_only(path: Path):
    meta = json.loads(path.with_suffix(".json").read_text())
    assert meta.get("about"), f"{path.stem}.json: say why the tolerance is what it is"

    def keys(v):
        if isinstance(v, dict):
            for k, x in v.items():
                yield k
                yield from keys(x)
        elif isinstance(v, list):
            for x in v:
                yield from keys(x)

    assert not set(keys(meta["results"])) & NUMERICS


def test_compare_catches_differences():
    want = {"command": "x", "a": 1.0, "b": [1, 2], "s": "q", "t1": 3}
    assert compare(dict(want), want, 1e-9, 0, {}, "w") == []
    assert compare({**want, "a": 1.1}, want, 1e-9, 0, {}, "w")
    assert compare({**want, "a": 1.0 + 1e-12}, want, 1e-9, 0, {}, "w") == []
    assert compare({**want, "b": [1]}, want, 1e-9, 0, {}, "w")
    assert compare({**want, "s": "r"}, want, 1e-9, 0, {}, "w")
    assert compare({k: v for k, v in want.items() if k != "a"}, want, 1e-9, 0, {}, "w")
    assert compare({**want, "new": 1}, want, 1e-9, 0, {}, "w")
    assert compare({**want, "steps": 5}, want, 1e-9, 0, {}, "w") == []  # numerics: ignored
    assert compare({**want, "t1": 4}, want, 1e-9, 0, {}, "w")
    assert compare({**want, "t1": 4}, want, 1e-9, 0, {"t1": 1}, "w") == []
    assert compare({**want, "t1": 5}, want, 1e-9, 0, {"t1": 1}, "w")
