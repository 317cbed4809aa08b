"""`froth golden record|check` and the pytest plugin (docs/golden.md).

The scenarios are a 2x2 honeycomb (4 bubbles): cheap, and sheared at rate 1 it runs the
default rkc dynamics, so every kind of the tolerance rule is exercised in a second or two.
The CLI is driven in-process through froth.cli_main.main (what the console script calls);
one subprocess test runs the installed `froth`.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from froth import golden
from froth.cli_main import main
from tests.conftest import REPO, froth_run

pytest_plugins = ["pytester"]

SHEAR = """\
// a honeycomb sheared at rate 1 (rkc, dt auto), then measured
honeycomb 2 2 area 0.09
shear 0.05 rate 1
stress
t1
info
"""


def write(folder: Path, name: str, text: str) -> Path:
    p = folder / name
    p.write_text(text)
    return p


def cli(*args: str) -> int:
    return main(["golden", *args])


@pytest.fixture
def recorded(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    script = write(tmp_path, "s.froth", SHEAR)
    assert cli("record", str(script)) == 0
    capsys.readouterr()
    return script


def load(script: Path) -> dict:
    return json.loads(golden.golden_path(script).read_text())


def result(data: dict, command: str) -> dict:
    return next(r for r in data["results"] if r["command"] == command)


# ---------------------------------------------------------------- record, then check
def test_record_then_check_passes(recorded, capsys):
    data = load(recorded)
    assert data["format"] == golden.FORMAT
    # the script's four results, in order, with the lines of their commands
    assert [(r["command"], r["line"]) for r in data["results"]] == [
        ("honeycomb", 2),
        ("shear", 3),
        ("stress", 4),
        ("t1", 5),
        ("info", 6),
    ]
    # excluded keys (numerics, the machine) are never recorded
    for r in data["results"]:
        assert not set(r["expected"]) & golden.EXCLUDED
    assert cli("check", str(recorded)) == 0
    err = capsys.readouterr().err
    n = sum(len(r["tolerance"]) for r in data["results"])  # every key but `command`
    assert f"s.froth: {n} values match" in err


def test_a_moved_value_fails_with_the_per_key_report(recorded, capsys):
    data = load(recorded)
    stress = result(data, "stress")
    sxy = stress["expected"]["sxy"]
    # 1.01 x sxy: 1e-2 relative, ten times the derived rtol (accuracy 1e-3) -> must move
    stress["expected"]["sxy"] = sxy * 1.01 + 0.01
    golden.golden_path(recorded).write_text(json.dumps(data))
    assert cli("check", str(recorded)) == 1
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert lines[0] == f"{recorded}:4:1: result 2 (`stress`): 1 value moved"
    assert lines[1] == "    stress" and lines[2] == "    ^"  # the caret under the command
    assert lines[3].startswith(f"  sxy: expected {sxy * 1.01 + 0.01!r}, got {sxy!r}")
    assert lines[3].endswith("(tolerance rtol 0.001, atol 0.001)")
    assert f"{recorded}: 1 of " in err and "values moved" in err
    assert "froth golden record --force" in err


def test_check_json_report(recorded, capsys):
    data = load(recorded)
    result(data, "info")["expected"]["bubbles"] = 5  # an exact count: any change moves
    golden.golden_path(recorded).write_text(json.dumps(data))
    assert cli("check", "--json", str(recorded)) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["ok"] is False
    assert report["moved"] == [
        {
            "index": 4,
            "command": "info",
            "key": "bubbles",
            "expected": 5,
            "got": 4,
            "tolerance": "exact",
            "line": 6,
            "column": 1,
        }
    ]


def test_results_missing_or_new_fail(recorded, capsys):
    recorded.write_text(SHEAR + "energy\n")
    assert cli("check", str(recorded)) == 1
    assert "result 5 (`energy`, line 7) is new: the golden file has 5 results" in (
        capsys.readouterr().err
    )
    recorded.write_text(SHEAR.replace("t1\n", ""))
    assert cli("check", str(recorded)) == 1
    assert "result 3: expected a `t1` result (line 5), got `info` (line 5)" in (
        capsys.readouterr().err
    )


def test_given_tolerance_wins_and_ignore(recorded, capsys):
    data = load(recorded)
    stress = result(data, "stress")
    stress["expected"]["sxx"] *= 1.05  # 5% off: outside the derived 1e-3
    golden.golden_path(recorded).write_text(json.dumps(data))
    assert cli("check", str(recorded)) == 1
    capsys.readouterr()
    data["given"] = {"stress.sxx": {"rtol": 0.06}}  # 6% > 5%: passes
    golden.golden_path(recorded).write_text(json.dumps(data))
    assert cli("check", str(recorded)) == 0
    data["given"] = {"sxx": {"rtol": 0.04}}  # 4% < 5%: moves again, by the given tolerance
    golden.golden_path(recorded).write_text(json.dumps(data))
    assert cli("check", str(recorded)) == 1
    assert "(tolerance rtol 0.04)" in capsys.readouterr().err
    data["given"] = {"sxx": "ignore", "stres.sxy": {"rtol": 1}}  # the second a typo
    golden.golden_path(recorded).write_text(json.dumps(data))
    assert cli("check", str(recorded)) == 0
    assert f'note: {recorded}: given "stres.sxy" matches no key of any result' in (
        capsys.readouterr().err
    )


# ---------------------------------------------------------------- overwrite, errors
def test_record_refuses_to_overwrite_without_force_and_keeps_given(recorded, capsys):
    path = golden.golden_path(recorded)
    data = load(recorded)
    data["given"] = {"sxy": {"rtol": 1e-5, "atol": 1e-9}}
    data["about"] = "mine"
    path.write_text(json.dumps(data))
    before = path.read_text()
    assert cli("record", str(recorded)) == 1
    err = capsys.readouterr().err
    assert f"{path} exists: not replaced" in err and "--force" in err
    assert path.read_text() == before  # untouched
    assert cli("record", "--force", str(recorded)) == 0
    again = load(recorded)
    assert again["given"] == {"sxy": {"rtol": 1e-5, "atol": 1e-9}} and again["about"] == "mine"
    assert again["results"] == load_results_fresh(recorded)


def load_results_fresh(script: Path) -> list:
    return golden.build(golden.run_script(script))["results"]


def test_a_failing_script_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    script = write(tmp_path, "bad.froth", "honeycomb 2 2 area 0.09\nshear 0.1 rat 1\n")
    assert cli("record", str(script)) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{script}:2:")  # the usual message with its place
    assert "^" in err and "Traceback" not in err
    assert not golden.golden_path(script).exists()


def test_check_without_golden_file_and_malformed_ones(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    script = write(tmp_path, "a.froth", "honeycomb 2 2 area 0.09\n")
    assert cli("check", str(script)) == 1
    err = capsys.readouterr().err
    assert f"no golden file {tmp_path / 'a.golden.json'}" in err
    assert f"hint: record it with `froth golden record {script}`" in err
    assert cli("check", str(tmp_path / "none.froth")) == 1  # no script: as froth run says
    assert capsys.readouterr().err == f"no such file: {tmp_path / 'none.froth'}\n"
    g = golden.golden_path(script)
    g.write_text('{"format": "froth-golden 1", "results": [,]}')
    assert cli("check", str(script)) == 1
    assert capsys.readouterr().err.startswith(f"{g}:1:")  # the JSON error's place
    assert cli("record", str(script)) == 1  # exists (even broken): not replaced
    capsys.readouterr()
    assert cli("record", "--force", str(script)) == 1  # --force reads it for its given
    capsys.readouterr()
    g.unlink()
    assert cli("record", str(script)) == 0
    data = load(script)
    data["given"] = {"area": {"rtol": -1}}
    g.write_text(json.dumps(data))
    assert cli("check", str(script)) == 1
    assert 'given "area": a tolerance is' in capsys.readouterr().err


# ---------------------------------------------------------------- the tolerance rule
def rules(tmp_path, text: str) -> dict:
    """{command: (rule, tolerance)} of the last result of each command of a script."""
    script = write(tmp_path, "r.froth", text)
    data = golden.build(golden.run_script(script))
    return {r["command"]: (r["rule"], r["tolerance"]) for r in data["results"]}


def test_tolerance_without_dynamics_is_round_off(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    got = rules(tmp_path, "voronoi 9 seed 3 area 0.09\nstress\ninfo\nt1\n")
    rule, tol = got["stress"]
    assert rule.startswith("no dynamics")
    # seeded generators and measurements: round-off, 1e-9 relative and 1e-12 absolute
    assert tol["sxy"] == {"rtol": 1e-9, "atol": 1e-12}
    assert got["info"][1]["vertices"] == "exact" and got["info"][1]["bubbles"] == "exact"
    assert got["t1"][1]["count"] == "exact"  # no dynamics: no T1 can flip
    assert got["voronoi"][1]["seed"] == "exact" and got["voronoi"][1]["n"] == "exact"


def test_tolerance_from_relax_until_and_quasi_static_shear(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    got = rules(
        tmp_path,
        "honeycomb 2 2 area 0.09\nrelax until 1e-4\nstress\n"
        "honeycomb 2 2 area 0.09\nset relax_tol 1e-8\nshear 0.02\nenergy\n",
    )
    rule, tol = got["stress"]
    assert tol["sxx"] == {"rtol": 1e-4, "atol": 1e-4}  # relax until TOL: rtol = TOL
    assert "relax until 0.0001" in rule
    rule, tol = got["energy"]  # a new foam forgets the relax; the shear's relax_tol counts
    assert tol["energy"] == {"rtol": 1e-8, "atol": 1e-12}  # not a stress key: no floor
    assert "quasi-static shear (relax_tol 1e-08)" in rule and "relax until" not in rule


def test_tolerance_from_dynamics_accuracy_and_t1_allowance(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    got = rules(
        tmp_path,
        "honeycomb 2 2 area 0.09\nrelax until 1e-4\nset accuracy 1e-2\n"
        'record "r.csv"\nshear 0.4 rate 1\nrecord off\nstress\nt1\nmodulus\n'
        "honeycomb 2 2 area 0.09\nset integrator explicit\nrelax 0.01\ninfo\n",
    )
    rule, tol = got["stress"]
    # the loosest so far: accuracy 1e-2 beats relax until 1e-4; stress floor = rtol x 1
    assert tol["sxy"] == {"rtol": 1e-2, "atol": 1e-2}
    assert "accuracy 0.01" in rule and "relax until" in rule
    # what is fitted to the stress (G and its standard error) carries the stress's floor
    assert got["modulus"][1]["G"] == {"rtol": 1e-2, "atol": 1e-2}
    assert got["modulus"][1]["stderr"] == {"rtol": 1e-2, "atol": 1e-2}
    assert got["t1"][1]["count"] == {"abs": 1}  # after dynamics a marginal T1 may flip
    assert got["shear"][1]["t1_total"] == {"abs": 1}
    rule, tol = got["info"]
    assert "explicit" in rule and "stands in" in rule
    assert tol["mean_area"] == {"rtol": 1e-2, "atol": 1e-12}
    assert tol["films"] == "exact" and tol["integrator"] == "exact"


def test_compare_value_kinds():
    assert golden.compare_value(1.0 + 1e-12, 1.0, {"rtol": 1e-9, "atol": 0})
    assert not golden.compare_value(1.0 + 1e-8, 1.0, {"rtol": 1e-9, "atol": 0})
    assert golden.compare_value(1e-10, 0.0, {"rtol": 1e-3, "atol": 1e-9})  # the floor
    assert golden.compare_value(4, 3, {"abs": 1}) and not golden.compare_value(5, 3, {"abs": 1})
    assert not golden.compare_value(4, 3, "exact")
    assert golden.compare_value([1.0, 2.0], [1.0, 2.0 + 1e-12], {"rtol": 1e-9, "atol": 0})
    assert not golden.compare_value([1.0], [1.0, 2.0], {"rtol": 1, "atol": 1})
    assert not golden.compare_value(None, 1.0, {"rtol": 1, "atol": 1})  # NaN became null
    assert not golden.compare_value("rkc", "explicit", {"rtol": 1, "atol": 1})
    assert not golden.compare_value(True, 1, {"rtol": 1, "atol": 1})


# ---------------------------------------------------------------- the pytest plugin
def test_plugin_collects_a_scenario_and_reports(pytester):
    # pytester runs pytest in-process in its own folder (its cwd for this test); the
    # scenario has no dynamics (the plugin is under test here, not the rule): fast
    script = write(pytester.path, "scen.froth", "honeycomb 2 2 area 0.09\nstress\ninfo\n")
    write(pytester.path, "other.froth", "honeycomb 2 2 area 0.09\n")  # no golden: not a test
    golden.record(script)
    res = pytester.runpytest("-p", "froth.golden.plugin", "-v")
    res.assert_outcomes(passed=1)  # scen.froth only: other.froth has no golden file
    res.stdout.fnmatch_lines(["*scen.froth::golden PASSED*"])
    data = load(script)
    result(data, "stress")["expected"]["syy"] += 0.5  # far outside any tolerance
    golden.golden_path(script).write_text(json.dumps(data))
    res = pytester.runpytest("-p", "froth.golden.plugin", "-q")
    res.assert_outcomes(failed=1)
    res.stdout.fnmatch_lines(["*scen.froth:2:1: result 1 (`stress`): 1 value moved*", "*syy:*"])
    res = pytester.runpytest("-p", "froth.golden.plugin", "-q", "--froth-golden-record")
    res.assert_outcomes(passed=1)
    assert golden.check(script).ok  # re-recorded: the file holds this run's values again
    res = pytester.runpytest("-p", "no:froth.golden.plugin", "-q")
    assert res.ret == pytest.ExitCode.NO_TESTS_COLLECTED  # off: nothing collected


@pytest.mark.integration
def test_froths_own_golden_scenarios_are_collected_once():
    res = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "tests/golden"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
    )
    ids = [line for line in res.stdout.splitlines() if "::" in line]
    want = sorted(f"tests/golden/{p.name}::golden" for p in (REPO / "tests/golden").glob("*.froth"))
    assert sorted(ids) == want, res.stdout + res.stderr  # each once, every one of them


# slow: kept out of the default run so the suite stays under 10 minutes on 2 cores (-m slow runs it)
@pytest.mark.slow
@pytest.mark.integration
def test_the_installed_command(tmp_path):
    script = write(tmp_path, "c.froth", "honeycomb 2 2 area 0.09\nenergy\n")
    done = froth_run("golden", "record", "c.froth", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "c.froth: wrote c.golden.json (2 results," in done.stderr
    done = froth_run("golden", "check", "c.froth", cwd=tmp_path)
    assert (done.returncode, done.stdout) == (0, ""), done.stderr
    data = load(script)
    result(data, "energy")["expected"]["energy"] += 1.0
    golden.golden_path(script).write_text(json.dumps(data))
    done = froth_run("golden", "check", "c.froth", cwd=tmp_path)
    assert done.returncode == 1 and "c.froth:2:1: result 1 (`energy`)" in done.stderr
    assert "Traceback" not in done.stderr
    help_ = froth_run("--help")
    assert "froth golden record S.froth" in help_.stdout


@pytest.mark.integration
def test_sigterm_stops_a_recording_and_writes_nothing(tmp_path):
    import signal
    import time

    from tests.conftest import froth_env, froth_exe

    script = write(
        tmp_path,
        "long.froth",
        'voronoi 64 seed 1 area 0.09\nrecord "r.csv"\nrelax 1000\nstress\n',
    )
    proc = subprocess.Popen(
        [*froth_exe(), "golden", "record", "long.froth"],
        cwd=tmp_path,
        env=froth_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while not (tmp_path / "r.csv").exists() and time.monotonic() < deadline:
        time.sleep(0.1)  # the first row: the run (and its signal handler) has started
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    # as froth run: stopped at the next safe point, exit 143, the message with its caret
    assert proc.returncode == 143, err
    assert "long.froth:3:1: terminated (SIGTERM): interrupted" in err
    assert not golden.golden_path(script).exists()  # nothing recorded
