"""The Figs. 4-7 scripts in their --quick form (slow: a few minutes together)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_script(name, out):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "paper" / name), str(out), "--quick"],
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_fig4_5_quick(tmp_path):
    out = run_script("fig4_5.py", tmp_path)
    assert Path(out["figure"]).exists()
    for row in out["rows"]:
        # gamma_av is a length-weighted mean of positive tensions near gamma_eq = 1
        assert 0.5 < row["gamma_av"] < 1.5
        # a sheared foam resists: positive modulus and overshoot, with either tension
        assert row["G"] > 0 and row["G_uniform"] > 0
        assert row["sigma_M"] >= row["sigma_Y"]
        assert math.isfinite(row["gap_pre_M"])


@pytest.mark.slow
def test_fig6_7_quick(tmp_path):
    out = run_script("fig6_7.py", tmp_path)
    assert all(Path(p).exists() for p in out["figures"])
    assert len(out["rows"]) == 15  # 5 surfactant cases x 3 rates
    for row in out["rows"]:
        assert row["G"] > 0 and row["sigma_Y"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("name,figure", [("fig6.py", "fig6.png"), ("fig7.py", "fig7.png")])
def test_fig6_and_fig7_alone_quick(tmp_path, name, figure):
    out = run_script(name, tmp_path)
    # each writes just its own figure
    assert [Path(p).name for p in out["figures"]] == [figure]
    for row in out["rows"]:
        assert row["G"] > 0  # the small-strain slope of a foam under shear is positive
