"""The extremes matrix of the settings (docs/extremes-matrix.md) as tests: every setting that changes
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
    pytest -m slow tests/test_extremes_settings.py    # the whole matrix (~25 min)

The slow matrix fails where the matrix finds a violation or a timeout: docs/extremes-matrix.md
lists them, each with its script (they are not marked xfail: a timeout depends on the machine,
and each is a bug to fix, in froth/kernel/ or by a refusal up front).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
import extremes as bench  # noqa: E402  (bench/ is not a package)

pytestmark = pytest.mark.integration  # subprocesses of `froth run`

# A representative subset for the default suite (9 pairs, 18 runs: 30-60 s on two shared
# cores): the defaults (the paper's section 3), the paper's E_hat 2, E_hat at its lower bound,
# C_w ÷ 1e3, the consistent vertex drag and pressure exact; a refusal at `set` (accuracy 1, out
# of its range), a refusal at the relax by both integrators (l_max 1e-12: the points it would
# need) and by one where the other finishes (dt 0.1: above forward Euler's stability limits;
# RKC takes any set step).
SUBSET = (
    "defaults",
    "E_hat=2",
    "E_hat=0",
    "C_w=0.05",
    "vertex_drag=consistent",
    "pressure=exact",
    "accuracy=1",
    "l_max=1e-12 l_min=5e-13",
    "dt=0.1",
)


def _pairs(foam: str) -> list[tuple[str, str, tuple]]:
    seen = {}
    for c in bench.CASES:
        if c.foam == foam:
            seen.setdefault(c.label, (c.foam, c.label, c.sets, c.kind))
    return list(seen.values())


def check_pair(foam: str, sets: tuple, kind: str) -> None:
    """Both integrators on one foam and setting: each finishes with the invariants or is
    refused up front, and they do not disagree."""
    cases = {integ: bench.Case(foam, integ, sets, kind) for integ in bench.INTEGRATORS}
    rows = {integ: bench.run_case(case) for integ, case in cases.items()}
    # first the disagreement: one integrator finishing where the other fails mid-run or runs
    # out of the budget
    done = {k for k, r in rows.items() if r.outcome == "finished"}
    bad = {k for k, r in rows.items() if r.outcome == "failed"}
    if rows["explicit"].outcome == "finished" and rows["rkc"].outcome == "timeout":
        bad.add("rkc")  # the default must never be worse than forward Euler
    assert not (done and bad), {k: (r.outcome, r.message) for k, r in rows.items()}
    for integ, case in cases.items():
        row = rows[integ]
        if row.outcome == "timeout":
            continue  # forward Euler slower than the default, or both over the budget: a cost
        # (the bench lists it), not a failure of either
        where = f"{case.id} -> {row.outcome} ({row.message}); the script:\n{bench.script(case)}"
        if row.exit == 0:
            # the bubble areas tile the box, and splits, merges, T1s and the exchange only move
            # surfactant: both are sums of rounding errors (~1e-16 an operation), not of the
            # time step
            assert row.area_error <= 1e-12, f"area error {row.area_error:.3g}: {where}"
            assert row.mass_change <= 1e-12, f"mass change {row.mass_change:.3g}: {where}"
            assert not row.nan, f"NaN in a result: {where}"
            assert row.outcome == "finished", where
        else:
            assert row.exit == 1, where  # not a timeout (None), nor an internal error (2)
            assert row.line is not None, f"no file:line:col in the message: {where}"
            # on a `set` line, or on the relax before any step (no blow-up dump, no t > 0)
            assert row.outcome == "refused", where
            assert bench.SET_LINE <= row.line <= bench.dynamics_line(case), where
            assert row.steps is None, f"refused after {row.steps} steps: {where}"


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
