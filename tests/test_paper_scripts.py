"""The paper-reproduction scripts run end to end (quick sizes) and give sane numbers.

scripts/paper/fig3.py --quick: a 60-bubble foam sheared at rates 0.3 and 1 to strain 2.5
(~15 s on one core). The checks are physical sanity, not the paper's values (docs/fig3.md
compares the full-size run with the paper).
"""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIG3 = os.path.join(REPO, "scripts", "paper", "fig3.py")
G_WINDOW = (0.05, 0.35)  # the paper's G window (section 3.3)
HONEYCOMB_G = 0.5 * math.sqrt(math.sqrt(3) / 2)  # froth's convention, tests/test_physics.py


def read_csv(path: str) -> dict[str, np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    head, body = rows[0], rows[1:]
    return {k: np.array([float(r[i]) for r in body]) for i, k in enumerate(head)}


@pytest.fixture(scope="module")
def fig3_quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("fig3")
    proc = subprocess.run(
        [sys.executable, FIG3, "--quick", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=REPO,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads(proc.stdout)
    return out, summary


@pytest.mark.integration
def test_fig3_quick_writes_its_outputs(fig3_quick):
    out, summary = fig3_quick
    assert summary["quick"] is True
    assert summary["rates"] == [0.3, 1.0]
    for name in ("summary.csv", "summary.json", "t1_events.csv", "fig3.png", "fig3_rates.png"):
        assert (out / name).stat().st_size > 0, name
    assert (out / "fig3_foam.png").stat().st_size > 0
    assert (out / "fig3_uniform.png").stat().st_size > 0
    # the JSON on stdout is the one written to the out directory
    assert json.loads((out / "summary.json").read_text()) == summary
    for rate in summary["rates"]:
        s = read_csv(str(out / f"stress_strain_rate{rate:g}_seed1.csv"))
        # the series starts at the unsheared foam and reaches the final strain
        assert s["strain"][0] == 0.0
        assert s["strain"][-1] == pytest.approx(summary["strain"], abs=2e-3)
        assert np.all(np.diff(s["strain"]) > 0)
        assert np.all(np.isfinite(s["sxy"])) and np.all(np.isfinite(s["sxy_uniform"]))


@pytest.mark.integration
def test_fig3_quick_numbers_are_physically_sane(fig3_quick):
    _, summary = fig3_quick
    assert len(summary["per_rate"]) == 2
    for m in summary["per_rate"]:
        for k in ("G", "G_err", "sigma_M", "strain_M", "sigma_Y", "sigma_Y_std", "gamma_av"):
            assert m[k] is not None and math.isfinite(m[k]), k
        # the foam is elastic at small strain: stress grows with strain
        assert m["G"] > 0
        # and linearly so over the window: the slope is well determined
        assert m["G_err"] < 0.05 * m["G"]
        # disorder softens a foam below the honeycomb (Cox & Whittick 2006); the viscous part of
        # the stress adds a little at these rates, so allow the honeycomb value plus 50%
        assert m["G"] < 1.5 * HONEYCOMB_G
        # the overshoot is the largest stress, so at least the plateau mean
        assert m["sigma_M"] >= m["sigma_Y"] > 0
        assert m["sigma_Y_std"] >= 0
        # the maximum is reached after the elastic window (no yielding inside it) and before
        # the end of the run
        assert 0.35 < m["strain_M"] < summary["strain"]
        # the paper's Fig. 3 inset sees no plastic events in 0.05 < strain < 0.35; froth's foams
        # keep a few films near the T1 length that swap early (docs/paper.md counts them per
        # recipe), but the window is elastic: its T1 rate is well below the flowing plateau's
        # (at n = 60: 7-10 per unit strain against ~43)
        window_rate = m["t1_window"] / (G_WINDOW[1] - G_WINDOW[0])
        assert window_rate < 0.5 * m["t1_per_strain_plateau"]
        # but the foam did flow: T1s happened by strain 2.5
        assert m["t1_total"] > 0
        # tension stays positive and near gamma_eq for E_hat = 1 and strains of order 1
        assert 0.5 < m["gamma_av"] < 1.5
        # the ideal-gas pressure (C_w = 50) keeps the areas near their targets: ~1% typically,
        # the worst bubble at the worst moment ~10% in the full-size run (docs/fig3.md)
        assert m["worst_area_error"] < 0.2
        # surfactant is conserved, so the film network cannot be far longer or shorter than
        # the mass it carries (Gamma ~ 1): tension stays near gamma_eq
        assert 0.8 < m["length_over_mass_plateau"] < 1.25


@pytest.mark.integration
def test_fig3_quick_viscous_stress_grows_with_rate(fig3_quick):
    # Both rates shear the same relaxed foam; at a strain inside the elastic window the faster
    # shear carries more viscous stress on top of the same elastic stress.
    out, summary = fig3_quick
    at = 0.2
    stress = []
    for rate in summary["rates"]:
        d = read_csv(str(out / f"stress_strain_rate{rate:g}_seed1.csv"))
        stress.append(np.interp(at, d["strain"], d["sxy"]))
    assert stress[1] > stress[0]


@pytest.mark.integration
def test_fig3_replot_redraws_the_figures_from_the_tables(fig3_quick):
    # --replot reads only OUT's tables: the figures come back and the summary is unchanged
    out, summary = fig3_quick
    for name in ("fig3.png", "fig3_uniform.png", "fig3_rates.png"):
        (out / name).unlink()
    proc = subprocess.run(
        [sys.executable, FIG3, str(out), "--replot"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=REPO,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert json.loads(proc.stdout) == summary
    for name in ("fig3.png", "fig3_uniform.png", "fig3_rates.png"):
        assert (out / name).stat().st_size > 0, name
