"""froth's settings and clock through a Surface Evolver load-and-dump (docs/surface-evolver.md,
"Round trips"): froth's `.fe` dump writes them as `parameter froth_NAME = V` besides its
`// froth:` comments; SE's dump keeps parameters and drops comments, so the settings come
back (tests/data/se/froth_settings.dmp, recorded; re-made when `evolver` is installed)."""

from __future__ import annotations

import io
import shutil
import subprocess
from pathlib import Path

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
