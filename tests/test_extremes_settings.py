"""The extremes matrix of the settings (issue 26, item 8) as tests: every setting that changes
the dynamics at the ends of its range, x/÷ 1e3 from its default and at the paper's values, on
`voronoi 16 seed 1` (and, slow, `voronoi 320 seed 1 area 0.09`), under both integrators. The
cases, the script of each and how a run is classified are bench/extremes.py's (CASES,
script(), classify()); docs/extremes-matrix.md has the table it prints.

Each case runs as a user runs it, `froth run --json` on the script, with the default settings
but the one under test, and must either

  * finish (exit 0) with the bubble areas summing to the box area to 1e-12 relative and the
    surfactant mass (info's surfactant_mass before and after) kept to 1e-12 relative (both
    only move between bubbles and films: a sum of rounding errors, ~1e-16 each) and no NaN in
    any result, or
  * be refused up front: exit 1 with a `file:line:col` message on the `set` line, or on the
    first dynamics command before any step;

and the two integrators must not disagree (one finishing where the other fails mid-run or
runs out of the budget).

    pytest tests/test_extremes_settings.py            # SUBSET, on the 16 foam (~60 s)
    pytest -m slow tests/test_extremes_settings.py    # the whole matrix
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
import extremes as bench  # noqa: E402  (bench/ is not a package)

pytestmark = pytest.mark.integration  # subprocesses of `froth run`

# A representative subset for the default suite: one refusal at `set` (accuracy 1, out of its
# range), one at the dynamics command (l_max below 2 l_min ... and MAX_POINTS), each choice
# setting's non-default, the paper's E_hat, a far value of a physical constant each
# integrator finishes, and the defaults (the paper's section 3).
SUBSET = (
    "defaults",
    "E_hat=2",
    "E_hat=0",
    "C_w=0.05",
    "accuracy=1",
    "l_max=1e-12 l_min=5e-13",
    "pressure=exact",
    "exchange=cyclic",
)


def _pairs(foam: str) -> list[tuple[str, str, tuple]]:
    seen = {}
    for c in bench.CASES:
        if c.foam == foam:
            seen.setdefault(c.label, (c.foam, c.label, c.sets, c.kind))
    return list(seen.values())


def check_pair(foam: str, sets: tuple, kind: str) -> None:
    rows = {}
    for integ in bench.INTEGRATORS:
        case = bench.Case(foam, integ, sets, kind)
        row = bench.run_case(case)
        rows[integ] = row
        where = f"{case.id}: script\n{bench.script(case)}-> {row.outcome} ({row.message})"
        assert row.outcome in ("finished", "refused"), where
        if row.outcome == "finished":
            assert row.exit == 0, where
            # the areas tile the box and the mass only moves: rounding, ~1e-16 an operation
            assert row.area_error <= 1e-12, where
            assert row.mass_change <= 1e-12, where
            assert not row.nan, where
        else:
            assert row.exit == 1, where
            first = bench.SET_LINE
            assert row.line is not None, f"{where}: no file:line:col in the message"
            assert first <= row.line <= bench.dynamics_line(case), where
            assert row.steps is None, f"{where}: refused after {row.steps} steps"
    done = {k for k, r in rows.items() if r.outcome == "finished"}
    bad = {k for k, r in rows.items() if r.outcome in ("failed", "timeout")}
    assert not (done and bad), {k: (r.outcome, r.message) for k, r in rows.items()}


def _ids(p) -> str:
    return f"{p[0]}-{p[1].replace(' ', '-')}"


FAST = [p for p in _pairs("16") if p[1] in SUBSET]
SLOW = [p for p in _pairs("16") if p[1] not in SUBSET] + _pairs("320")


def test_the_subset_names_cases_of_the_matrix():
    # a renamed case must not silently leave the default suite
    assert {p[1] for p in FAST} == set(SUBSET)


@pytest.mark.parametrize("pair", FAST, ids=_ids)
def test_extreme_setting(pair):
    foam, _, sets, kind = pair
    check_pair(foam, sets, kind)


@pytest.mark.slow
@pytest.mark.parametrize("pair", SLOW, ids=_ids)
def test_extreme_setting_matrix(pair):
    foam, _, sets, kind = pair
    check_pair(foam, sets, kind)
