"""Golden scenarios: tests/golden/NAME.froth and NAME.golden.json, run as test items by the
golden-output plugin (froth.golden.plugin, loaded by tests/conftest.py: the node ids are
``tests/golden/NAME.froth::golden``) with the checker users have (`froth golden check`,
docs/golden.md). They compare physical outputs only, so that they fail for physics, not for a
compiler, a step-size heuristic or a remeshing change: stress, energy, areas, surfactant mass,
strain, the topology of the foam (vertices, films, bubbles, Euler number) and the T1 count.
Step, split and merge counts, time steps, mesh points and segments, wall and simulated times
and the T1 event list are never compared (``froth.golden.EXCLUDED``).

Each file's ``given`` holds the tolerances measured for the scenario (its ``about`` says how),
which win over the derived ones; ``"strict": true`` makes a key the file lacks fail.
``pytest --froth-golden-record tests/golden`` re-records them (keeping about, given, strict);
review the diff before committing. This module checks the files themselves and the
comparison the plugin makes.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from froth import golden

GOLDEN = Path(__file__).resolve().parent / "golden"
SCENARIOS = sorted(GOLDEN.glob("*.froth"))

# The tolerances the scenarios were measured for (their `about`), as before the migration to
# froth.golden: a golden file may tighten them, never loosen them.
MEASURED = {
    "honeycomb": ({"rtol": 1e-9, "atol": 1e-12}, {}),
    "language": ({"rtol": 1e-9, "atol": 1e-12}, {}),
    "voronoi": ({"rtol": 1e-9, "atol": 1e-12}, {}),
    "relax_shear": ({"rtol": 1e-5, "atol": 1e-9}, {"t1": 1, "t1_total": 1, "count": 1}),
    "trajectory": ({"rtol": 1e-5, "atol": 1e-9}, {}),
}


def test_every_scenario_has_a_golden_file():
    assert [p.stem for p in SCENARIOS] == sorted(MEASURED)
    for p in SCENARIOS:
        assert golden.golden_path(p).exists(), f"record it: froth golden record {p}"


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_golden_files_hold_physics_only_at_the_measured_tolerances(path: Path):
    meta = golden.read_golden(golden.golden_path(path))
    assert meta.get("about"), f"{path.stem}: say why the tolerance is what it is"
    assert meta["strict"] is True  # a new key fails, as it always did here
    star, counts = MEASURED[path.stem]
    given = dict(meta["given"])
    assert given.pop("*") == star  # every number: the measured tolerance
    assert given == {k: {"abs": n} for k, n in counts.items()}  # and the count allowances

    def keys(v):
        if isinstance(v, dict):
            for k, x in v.items():
                yield k
                yield from keys(x)
        elif isinstance(v, list):
            for x in v:
                yield from keys(x)

    assert not set(keys([r["expected"] for r in meta["results"]])) & golden.EXCLUDED


def _run(results: list[dict]) -> golden.Run:
    meta = [{"line": i + 1, "column": 1, "text": None} for i in range(len(results))]
    return golden.Run("w.froth", results, meta)


def _file(results: list[dict], tol: dict, counts: dict, strict=True) -> dict:
    given = {"*": tol, **{k: {"abs": n} for k, n in counts.items()}}
    return {
        "format": golden.FORMAT,
        "given": given,
        "strict": strict,
        "results": [{"index": i, "expected": r, "tolerance": {}} for i, r in enumerate(results)],
    }


def moved(got: dict, want: dict, rtol: float, atol: float, counts: dict) -> bool:
    """Whether the plugin's comparison fails ``got`` against ``want`` (as the old compare)."""
    return not golden.compare(
        _run([got]), _file([want], {"rtol": rtol, "atol": atol}, counts), "w"
    ).ok


def test_compare_catches_differences():
    want = {"command": "x", "a": 1.0, "b": [1, 2], "s": "q", "t1": 3}
    assert not moved(dict(want), want, 1e-9, 0, {})
    assert moved({**want, "a": 1.1}, want, 1e-9, 0, {})
    assert not moved({**want, "a": 1.0 + 1e-12}, want, 1e-9, 0, {})
    assert moved({**want, "b": [1]}, want, 1e-9, 0, {})
    assert moved({**want, "s": "r"}, want, 1e-9, 0, {})
    assert moved({k: v for k, v in want.items() if k != "a"}, want, 1e-9, 0, {})
    assert moved({**want, "new": 1}, want, 1e-9, 0, {})  # strict: a new key fails
    assert not moved({**want, "steps": 5}, want, 1e-9, 0, {})  # numerics: ignored
    assert moved({**want, "t1": 4}, want, 1e-9, 0, {})
    assert not moved({**want, "t1": 4}, want, 1e-9, 0, {"t1": 1})
    assert moved({**want, "t1": 5}, want, 1e-9, 0, {"t1": 1})
    assert moved({**want, "command": "y"}, want, 1e-9, 0, {})  # another command
    # and the result count: one fewer, one more
    two = _file([want, want], {"rtol": 1e-9, "atol": 0}, {})
    assert not golden.compare(_run([want]), two, "w").ok
    assert not golden.compare(_run([want, want, want]), two, "w").ok
