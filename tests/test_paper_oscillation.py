"""The section-4 paper scripts (scripts/paper/fig8.py ... fig11.py) run end to end at --quick
size and give sane numbers. Slow (each is a few minutes): run with ``pytest -m slow``."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys

import pytest

from froth.kernel.step_choice import RKC_MAX_STEP

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPTS = os.path.join(REPO, "scripts", "paper")

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    # one run cache for the module: fig10 reuses fig11's runs, and all share relaxed foams
    return str(tmp_path_factory.mktemp("oscillation_cache"))


def run_quick(name: str, out, cache: str, *extra: str) -> dict:
    cmd = [sys.executable, os.path.join(SCRIPTS, name), str(out), "--quick", "--cache", cache]
    proc = subprocess.run(cmd + list(extra), capture_output=True, text=True, timeout=1800, cwd=REPO)
    assert proc.returncode == 0, f"{name} --quick failed:\n{proc.stderr[-3000:]}"
    return json.loads(proc.stdout)


def read_csv(path) -> list[dict]:
    with open(path) as fh:
        return list(csv.DictReader(fh))


def finite(x) -> bool:
    return x is not None and math.isfinite(float(x))


def check_common(summary: dict, out, png: str) -> None:
    assert summary["quick"] is True, "the summary says which size ran"
    assert summary["runs"] >= 1 and summary["missing"] == [], "every quick case ran"
    # the scripts run froth's default integrator (RKC): its step is chosen by the accuracy,
    # positive and at most the integrator's cap (the explicit scheme would be <= 1e-4)
    assert summary["dt_used"] and all(0 < dt <= RKC_MAX_STEP for dt in summary["dt_used"]), (
        "the summary reports the step used, positive and within the RKC step cap"
    )
    path = os.path.join(out, png)
    assert os.path.exists(path), f"the figure {png} is written to the out dir with --quick"
    assert os.path.getsize(path) < 300_000, "figures stay under 300 kB"
    assert os.path.exists(os.path.join(out, "runs.csv")), "the per-seed table is written"


def test_fig11_quick(tmp_path, cache):
    s = run_quick("fig11.py", tmp_path, cache)
    check_common(s, tmp_path, "fig11.png")
    rows = read_csv(tmp_path / "moduli.csv")
    assert len(rows) == 3 * 4, "3 (E_hat, mu_hat) conditions x 4 amplitudes in the table"
    for r in rows:
        assert finite(r["G1"]) and finite(r["G2"]), f"moduli are finite: {r}"
        assert abs(float(r["G1"]) - float(r["G1_fit"])) < 1e-3 * max(abs(float(r["G1"])), 1e-3), (
            "the sinusoid fit and the first harmonic agree over whole cycles"
        )
    base = s["by_combo"]["E=1,mu=1"]
    g1, g2, i31 = base["G1"], base["G2"], base["I3_I1"]
    assert g1[0] > 0.1, "a relaxed foam is elastic at eps0 = 0.03 (G' well above zero)"
    assert g1[0] > g2[0], "solid-like at small strain: G' > G''"
    assert i31[0] < 0.05, "the small-strain response is linear (I3/I1 small)"
    assert g1[-1] < 0.5 * g1[0], "G' drops well above yield (eps0 = 3)"
    assert i31[-1] > i31[0], "the response is more nonlinear above yield"
    assert base["t1_per_cycle"][0] == 0 and base["t1_per_cycle"][-1] > 0, (
        "no T1s at eps0 = 0.03, plastic events at eps0 = 3"
    )


def test_fig10_quick(tmp_path, cache):
    s = run_quick("fig10.py", tmp_path, cache)
    check_common(s, tmp_path, "fig10.png")
    amps = sorted(s["by_amp"], key=float)
    lo, hi = s["by_amp"][amps[0]], s["by_amp"][amps[-1]]
    assert finite(lo["I3_I1"]) and finite(hi["I3_I1"]), "I3/I1 is finite"
    assert hi["I3_I1"] > lo["I3_I1"], "the loop departs from an ellipse as eps0 grows"
    assert lo["I3_I1"] < 0.05, "the small-amplitude loop is an ellipse (no third harmonic)"
    assert hi["t1_per_cycle"] > lo["t1_per_cycle"], "above yield the foam rearranges (T1s)"
    series = read_csv(tmp_path / f"stress_eps0{float(amps[0]):g}_seed1.csv")
    assert len(series) > 100 and {"t", "strain", "sxy"} <= set(series[0]), (
        "the recorded series is written with time, strain and stress"
    )


def test_fig9_quick(tmp_path, cache):
    s = run_quick("fig9.py", tmp_path, cache)
    check_common(s, tmp_path, "fig9.png")
    rows = read_csv(tmp_path / "moduli.csv")
    assert len(rows) == 3 * 3, "3 (E_hat, mu_hat) conditions x 3 frequencies in the table"
    for r in rows:
        assert finite(r["G1_fit"]) and finite(r["G2_fit"]), f"moduli are finite: {r}"
        assert float(r["G1_fit"]) > 0 and float(r["G2_fit"]) > 0, (
            "a driven dissipative foam stores and loses energy: G', G'' > 0"
        )
        assert float(r["G1_fit"]) < 2.0, "G' is of the order of the honeycomb's 0.47, not more"


def test_fig8_quick(tmp_path, cache):
    s = run_quick("fig8.py", tmp_path, cache)
    check_common(s, tmp_path, "fig8.png")
    assert sorted(float(w) for w in s["by_omega"]) == [0.3, 1.0, 10.0], "the three frequencies"
    for w, m in s["by_omega"].items():
        assert finite(m["G1_fit"]) and finite(m["G2_fit"]), f"moduli at omega = {w} are finite"
        path = tmp_path / f"loops_omega{float(w):g}_seed1.csv"
        rows = read_csv(path)
        strain = [float(r["strain"]) for r in rows]
        assert max(strain) == pytest.approx(1.0, abs=0.01), (
            "the loop reaches the amplitude eps0 = 1"
        )
        assert all(math.isfinite(float(r["sxy"])) for r in rows), "the stress stays finite"
