"""Every example script runs (in a scratch directory). Scripts whose first line is
`// slow` (more than ~30 s) run only with `-m slow`."""

from __future__ import annotations

import io
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, froth_env

from froth import sweep
from froth.interp.session import Session

SCRIPTS = sorted((REPO / "scripts").glob("*.froth"))


PLACEHOLDER = re.compile(r"\{([A-Za-z_]\w*)\}")
SWEEP_GRID = re.compile(r"--grid (\w+)=(\S+)")  # in the `froth sweep` line of a template


def is_template(text: str) -> bool:
    """A `froth sweep` template: {NAME} placeholders filled in per run."""
    return bool(PLACEHOLDER.search(text))


def params():
    out = []
    for p in SCRIPTS:
        text = p.read_text()
        slow = text.startswith("// slow")
        out.append(pytest.param(p, id=p.stem, marks=[pytest.mark.slow] if slow else []))
    return out


@pytest.mark.integration  # every shipped script end to end: language, kernel, files
@pytest.mark.parametrize("path", params())
def test_script_runs(path: Path, tmp_path, monkeypatch):
    text = path.read_text()
    monkeypatch.chdir(tmp_path)
    s = Session(out=io.StringIO(), err=io.StringIO())
    grid = SWEEP_GRID.findall(text)
    if grid:  # a sweep template: its first grid point, as `froth sweep` would run it
        (run,) = sweep.plan(text, {n: [v.split(",")[0]] for n, v in grid}, [1])
        for kind, name, value in run.inputs:
            if kind == "var":
                s.interpreter.globals[name] = value
            else:
                s.set(name, value)
        path = tmp_path / path.name
        path.write_text(run.script)
    elif is_template(text):  # {NAME} placeholders (deprecated): run it once with each = 1
        path = tmp_path / path.name
        path.write_text(PLACEHOLDER.sub("1", text))
    s.run_file(path)
    assert s.results, "a script should produce results"
    assert not s.recorder.active  # run_file closes the CSV at the end


@pytest.mark.integration
def test_quickstart_py_writes_a_csv_and_a_png(tmp_path):
    r = subprocess.run(
        [sys.executable, str(REPO / "scripts" / "quickstart.py"), str(tmp_path)],
        env=froth_env(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "quickstart.csv").stat().st_size > 100
    assert (tmp_path / "quickstart_foam.png").stat().st_size > 1000
    assert "wrote" in r.stdout and "G =" in r.stdout


@pytest.mark.integration
def test_quickstart_froth_writes_its_files(tmp_path):
    shutil.copy(REPO / "scripts" / "quickstart.froth", tmp_path)
    s = Session(out=io.StringIO(), err=io.StringIO())
    import os

    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        s.run_file("quickstart.froth")
    finally:
        os.chdir(cwd)
    for name in ("quickstart.csv", "quickstart_foam.png", "quickstart_stress.png"):
        assert (tmp_path / name).exists(), name
