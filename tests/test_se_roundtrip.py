"""froth's settings and clock through a Surface Evolver load-and-dump (docs/surface-evolver.md,
"Round trips"): froth's `.fe` dump writes them as `parameter froth_NAME = V` besides its
`// froth:` comments; SE's dump keeps parameters and drops comments, so the settings come
back (tests/data/se/froth_settings.dmp, recorded; re-made when `evolver` is installed)."""

from __future__ import annotations

import io
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from froth.interp.session import Session
from froth.lang import datafile

SE = Path(__file__).resolve().parent / "data" / "se"
EVOLVER = shutil.which("evolver")


def test_an_se_dump_of_a_froth_dump_keeps_froths_settings_and_clock():
    result = datafile.load(SE / "froth_settings.dmp")
    # what the froth run set (README.md): E_hat 0.5 came back as 1 before (SE drops the
    # `// froth:` comments); exactly, as SE prints these to 15 digits
    assert result.settings["E_hat"] == 0.5
    assert result.settings["pressure"] == "exact"
    assert result.settings["curved_films"] is False
    assert result.foam.time == 0.01
    assert not any("were not found" in n for n in result.ignored)  # no "settings lost" note


def test_a_froth_dump_without_its_comments_still_carries_the_settings(tmp_path):
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("honeycomb 2 2\nset E_hat 0.25\nset integrator explicit\nset dt 1e-5\n")
    s.foam.time = 0.125
    s.dump(tmp_path / "a.fe")
    text = (tmp_path / "a.fe").read_text()
    stripped = "\n".join(ln for ln in text.splitlines() if not ln.startswith("// froth:"))
    back = datafile.loads(stripped, "a.fe")
    assert back.settings["E_hat"] == 0.25
    assert back.settings["integrator"] == "explicit"  # a word: its index among the choices
    assert back.settings["dt"] == 1e-5
    assert back.foam.time == 0.125


@pytest.mark.integration
@pytest.mark.skipif(EVOLVER is None, reason="Surface Evolver (evolver) is not installed")
def test_surface_evolver_keeps_the_froth_parameters_in_its_dump(tmp_path):
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("honeycomb 2 2\nset E_hat 0.5\nset pressure exact\nset l_min 0.003\n")
    s.foam.time = 0.375
    s.dump(tmp_path / "r.fe")
    (tmp_path / "c.txt").write_text('dump "r.dmp"\nq\n')
    proc = subprocess.run(
        [EVOLVER, "-x", "-f", "c.txt", "r.fe"], cwd=tmp_path, stdin=subprocess.DEVNULL,
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    back = datafile.load(tmp_path / "r.dmp")
    assert (back.settings["E_hat"], back.settings["pressure"]) == (0.5, "exact")
    assert back.settings["l_min"] == 0.003 and back.foam.time == 0.375


def _by_segment(result) -> dict[int, tuple[float, float]]:
    """froth's segments of a froth `.fe` dump: froth_edge id -> (mass, length)."""
    foam = result.foam
    lengths = np.hypot(*foam.seg_vectors().T)
    return {s + 1: (float(foam.seg_mass[s]), float(lengths[s])) for s in range(foam.n_segments)}


def test_se_s_refine_of_a_froth_dump_keeps_the_surfactant_right():
    src = datafile.load(SE / "froth_refine_src.fe")
    refined = datafile.load(SE / "froth_refined.dmp")
    before, after = src.foam, refined.foam
    assert after.n_segments == 4 * before.n_segments  # `r; r`: every edge in four
    # the mass is conserved: SE copied each segment's mass to its four pieces (four times
    # the surfactant, tensions down to -0.73 in the report); froth shares it by length
    # (to 1e-13 relative: the sums' rounding over 176 pieces)
    assert abs(after.seg_mass.sum() - before.seg_mass.sum()) < 1e-13 * before.seg_mass.sum()
    # and each piece has its segment's concentration (SE's refine does not move points:
    # to 1e-9, the 15 digits SE prints coordinates with)
    seg = _by_segment(src)
    lengths = np.hypot(*after.seg_vectors().T)
    conc_after = np.sort(after.seg_mass / lengths)
    conc_before = np.sort(np.repeat([m / ln for m, ln in seg.values()], 4))
    assert np.allclose(conc_after, conc_before, rtol=1e-9, atol=0)
    assert any("44 froth segments split by Surface Evolver" in n for n in refined.ignored)


def test_a_froth_dump_reloads_its_masses_exactly_with_froth_edge():
    foam = datafile.load(SE / "froth_refine_src.fe").foam
    from froth.mesh.writers import dumps_fe

    back = datafile.loads(dumps_fe(foam), "again.fe").foam
    assert back.same_as(foam)  # one edge a segment: every mass kept bit for bit


@pytest.mark.integration
@pytest.mark.skipif(EVOLVER is None, reason="Surface Evolver (evolver) is not installed")
def test_surface_evolver_refines_froths_dump_and_froth_shares_the_masses(tmp_path):
    shutil.copy(SE / "froth_refine_src.fe", tmp_path / "s.fe")
    (tmp_path / "c.txt").write_text('r\nr\ndump "s.dmp"\nq\n')
    proc = subprocess.run(
        [EVOLVER, "-x", "-f", "c.txt", "s.fe"], cwd=tmp_path, stdin=subprocess.DEVNULL,
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    before = datafile.load(tmp_path / "s.fe").foam
    after = datafile.load(tmp_path / "s.dmp").foam
    assert abs(after.seg_mass.sum() - before.seg_mass.sum()) < 1e-13 * before.seg_mass.sum()
