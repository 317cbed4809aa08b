"""Golden scenarios: tests/golden/NAME.froth and NAME.json (the expected results and the
file's own tolerance). `pytest --regen-golden` rewrites the .json files from the current code
(keeping each file's tolerance and ignored keys); review the diff before committing.

NAME.json: {"tolerance": {"rtol": R, "atol": A}, "ignore": [keys not compared, e.g.
wall_time], "results": [one dict per result, as `froth run --json` prints them]}.
A scenario whose first line is `// needs: kernel` is skipped until the kernel has landed.
"""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import pytest
from conftest import kernel_available

from froth.interp.session import Session, _plain

GOLDEN = Path(__file__).resolve().parent / "golden"
SCENARIOS = sorted(GOLDEN.glob("*.froth"))
DEFAULT = {"tolerance": {"rtol": 1e-9, "atol": 1e-12}, "ignore": ["wall_time"]}


def run_scenario(path: Path) -> list[dict]:
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run(path.read_text(), filename=path.name)
    return [_plain(r) for r in s.results]


def compare(got, want, rtol: float, atol: float, ignore: set[str], where: str) -> list[str]:
    """Differences between a result and its expectation, as readable lines."""
    if isinstance(want, dict):
        if not isinstance(got, dict):
            return [f"{where}: expected a dict, got {got!r}"]
        out = []
        keys = (set(want) | set(got)) - ignore
        for k in sorted(keys):
            if k not in got:
                out.append(f"{where}.{k}: missing")
            elif k not in want:
                out.append(f"{where}.{k}: unexpected (regenerate if it is new)")
            else:
                out += compare(got[k], want[k], rtol, atol, ignore, f"{where}.{k}")
        return out
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            return [f"{where}: expected {len(want)} items, got {got!r:.80}"]
        out = []
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            out += compare(g, w, rtol, atol, ignore, f"{where}[{i}]")
        return out
    if isinstance(want, bool) or isinstance(got, bool) or want is None or isinstance(want, str):
        return [] if got == want else [f"{where}: expected {want!r}, got {got!r}"]
    if isinstance(want, (int, float)) and isinstance(got, (int, float)):
        if math.isclose(got, want, rel_tol=rtol, abs_tol=atol):
            return []
        return [f"{where}: expected {want!r}, got {got!r} (rtol {rtol:g}, atol {atol:g})"]
    return [f"{where}: expected {want!r}, got {got!r}"]


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_golden(path: Path, regen_golden: bool):
    if path.read_text().startswith("// needs: kernel") and not kernel_available():
        pytest.skip("needs the dynamics kernel")
    expected_path = path.with_suffix(".json")
    meta = json.loads(expected_path.read_text()) if expected_path.exists() else dict(DEFAULT)
    results = run_scenario(path)
    if regen_golden:
        ignore = set(meta.get("ignore", []))
        kept = [{k: v for k, v in r.items() if k not in ignore} for r in results]
        meta = {
            "tolerance": meta.get("tolerance", DEFAULT["tolerance"]),
            "ignore": sorted(ignore),
            "results": kept,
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
        set(meta.get("ignore", [])),
        path.stem,
    )
    assert not problems, "\n".join(problems[:20])


def test_compare_catches_differences():
    want = {"command": "x", "a": 1.0, "b": [1, 2], "s": "q"}
    assert compare(dict(want), want, 1e-9, 0, set(), "w") == []
    assert compare({**want, "a": 1.1}, want, 1e-9, 0, set(), "w")
    assert compare({**want, "a": 1.0 + 1e-12}, want, 1e-9, 0, set(), "w") == []
    assert compare({**want, "b": [1]}, want, 1e-9, 0, set(), "w")
    assert compare({**want, "s": "r"}, want, 1e-9, 0, set(), "w")
    assert compare({k: v for k, v in want.items() if k != "a"}, want, 1e-9, 0, set(), "w")
    assert compare({**want, "new": 1}, want, 1e-9, 0, set(), "w")
    assert compare({**want, "a": 5.0}, want, 1e-9, 0, {"a"}, "w") == []
