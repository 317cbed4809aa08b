"""`froth run/check/help` as a user runs them: subprocesses, exit codes, clean stdout."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, froth_env, froth_exe, froth_run

# The external checker of docs/contract.md (not part of this repository; .ci/run runs it too).
CONTRACT = (
    Path(os.environ["FROTH_CONTRACT_CHECK"]) if "FROTH_CONTRACT_CHECK" in os.environ else None
)


def froth(*args, cwd=None, timeout=120, input=None):
    return froth_run(*args, cwd=cwd, timeout=timeout, input=input)


def write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def json_lines(stdout: str) -> list[dict]:
    rows = []
    for line in stdout.splitlines():
        assert line.strip(), "an empty line on stdout"
        rows.append(json.loads(line))  # every stdout line is JSON
    return rows


@pytest.mark.integration
def test_run_json_prints_only_json_with_the_contract_keys(tmp_path):
    write(
        tmp_path,
        "s.froth",
        'honeycomb 2 2 area 0.09 angle 90\nprint "hello"\ninfo\nstress\nenergy\nt1\nhelp info\n',
    )
    r = froth("run", "s.froth", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    rows = json_lines(r.stdout)
    assert [row["command"] for row in rows] == ["honeycomb", "info", "stress", "energy", "t1"]
    info, stress, energy, t1 = rows[1:]
    for key in "vertices films bubbles points euler box_area total_area mu2 surfactant_mass time strain".split():
        assert key in info
    for key in "sxx syy sxy sxy_uniform gamma_av strain time".split():
        assert key in stress
    assert "energy" in energy and t1["count"] == 0
    assert "hello" in r.stderr and "# info" in r.stderr


@pytest.mark.integration
def test_run_human_output(tmp_path):
    write(tmp_path, "s.froth", "honeycomb 2 2\ninfo\nprint 1 + 1\n")
    r = froth("run", "s.froth", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "info:" in r.stdout and "bubbles" in r.stdout and "2\n" in r.stdout


@pytest.mark.integration
def test_bad_script_exits_1_with_location_caret_and_no_traceback(tmp_path):
    write(tmp_path, "bad.froth", "honeycomb 2 2\nfrobnicate 2\n")
    r = froth("run", "bad.froth", "--json", cwd=tmp_path)
    assert r.returncode == 1
    assert r.stdout == ""  # the error is found before anything runs
    assert "bad.froth:2:1: unknown command 'frobnicate'" in r.stderr
    assert "    frobnicate 2\n    ^" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.integration
def test_runtime_error_after_some_results(tmp_path):
    write(tmp_path, "bad.froth", "honeycomb 2 2\ninfo\nset E_hat 2 - 3\n")
    r = froth("run", "bad.froth", "--json", cwd=tmp_path)
    assert r.returncode == 1 and "bad.froth:3:11:" in r.stderr
    assert [row["command"] for row in json_lines(r.stdout)] == ["honeycomb", "info"]
    assert "Traceback" not in r.stderr


@pytest.mark.integration
def test_missing_file_and_bad_arguments(tmp_path):
    r = froth("run", "nope.froth", cwd=tmp_path)
    assert r.returncode == 1 and "no such file: nope.froth" in r.stderr
    assert "Traceback" not in r.stderr
    r = froth("run", cwd=tmp_path)  # a usage error is a user error: 1 (2 is an internal error)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    r = froth("frob", cwd=tmp_path)
    assert r.returncode == 1 and "Traceback" not in r.stderr


@pytest.mark.integration
def test_set_and_var_options(tmp_path):
    write(tmp_path, "s.froth", "print e, n\nset\n")
    r = froth(
        "run",
        "s.froth",
        "--json",
        "--set",
        "E_hat=2.5",
        "--var",
        "e=3",
        "--var",
        "n=2*4",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    (row,) = json_lines(r.stdout)
    assert row["settings"]["E_hat"] == 2.5 and "3 8" in r.stderr
    r = froth("run", "s.froth", "--set", "E_hta=1", cwd=tmp_path)
    assert r.returncode == 1 and "unknown setting" in r.stderr


@pytest.mark.integration
def test_help(tmp_path):
    r = froth("help")
    assert r.returncode == 0 and "voronoi" in r.stdout
    r = froth("help", "relax")
    assert r.returncode == 0 and r.stdout.startswith("# relax") and "## Default" in r.stdout
    r = froth("help", "relx")
    assert r.returncode == 1 and "relax" in r.stderr


@pytest.mark.integration
def test_check_a_datafile_and_a_script(tmp_path):
    write(tmp_path, "mk.froth", 'honeycomb 2 2\ndump "h.froth"\n')
    assert froth("run", "mk.froth", cwd=tmp_path).returncode == 0
    r = froth("check", "h.froth", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    (row,) = json_lines(r.stdout)
    assert row["bubbles"] == 4 and row["euler"] == 0
    write(tmp_path, "s.froth", "repeat 3 { relax 1 }\n")
    r = froth("check", "s.froth", cwd=tmp_path)
    assert r.returncode == 0 and "ok" in r.stderr
    write(tmp_path, "b.froth", "repeat 3 { relax 1 \n")
    r = froth("check", "b.froth", cwd=tmp_path)
    assert r.returncode == 1 and "b.froth:" in r.stderr and "not closed" in r.stderr


@pytest.mark.integration
def test_run_a_datafile_runs_its_commands(tmp_path):
    write(tmp_path, "mk.froth", 'honeycomb 2 2\ndump "h.froth"\n')
    froth("run", "mk.froth", cwd=tmp_path)
    text = (tmp_path / "h.froth").read_text().rstrip()
    if not text.endswith("read"):
        text += "\nread"
    write(tmp_path, "h2.froth", text + "\ninfo\n")
    r = froth("run", "h2.froth", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert json_lines(r.stdout)[-1]["bubbles"] == 4


@pytest.mark.integration
def test_piped_repl_runs_lines_and_reports_errors():
    r = froth("repl", input='x = 2\nrepeat 2 {\nprint x\n}\nnope\nprint "after"\n')
    assert r.returncode == 1  # an input failed
    assert r.stdout.split() == ["2", "2", "after"]
    assert "unknown command 'nope'" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.integration
def test_python_dash_m_froth():
    r = subprocess.run(
        [sys.executable, "-m", "froth", "help", "info"],
        env=froth_env(),
        capture_output=True,
        text=True,
        timeout=60,
        cwd=REPO,
    )
    assert r.returncode == 0 and r.stdout.startswith("# info")


@pytest.mark.integration
def test_dynamics_through_the_cli_with_record(tmp_path):
    write(
        tmp_path,
        "dyn.froth",
        'voronoi 10 seed 3 area 0.09\nset progress off\nrecord "r.csv"\nrelax 0.01\n'
        "shear 0.02 rate 1\nrecord off\nstress\n",
    )
    r = froth("run", "dyn.froth", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    rows = json_lines(r.stdout)
    assert rows[-1]["command"] == "stress" and rows[-1]["strain"] == pytest.approx(0.02)
    lines = (tmp_path / "r.csv").read_text().splitlines()
    assert lines[0].startswith("t,strain,sxy,sxy_uniform") and len(lines) > 1


@pytest.mark.skipif(
    CONTRACT is None or not CONTRACT.is_file(),
    reason="set FROTH_CONTRACT_CHECK=PATH/contract/check (the external names checker)",
)
@pytest.mark.integration
def test_the_external_contract_check():
    exe = froth_exe()
    if len(exe) != 1:
        pytest.skip("no froth console script installed")
    env = froth_env(FROTH=exe[0])
    env["PATH"] = str(Path(exe[0]).parent) + os.pathsep + env.get("PATH", "")
    if not shutil.which("bash"):
        pytest.skip("no bash")
    r = subprocess.run(
        ["bash", str(CONTRACT)], env=env, capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "every name in the contract is honoured" in r.stdout


@pytest.mark.integration
def test_ctrl_c_during_froth_run_exits_130_without_a_traceback(tmp_path):
    import signal
    import time

    write(tmp_path, "long.froth", 'x = 0\nprint "counting"\nrepeat 100000000 { x = x + 1 }\n')
    proc = subprocess.Popen(
        [*froth_exe(), "run", "long.froth"],
        cwd=tmp_path,
        env=froth_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # the signal is sent once the script runs (a fixed sleep raced the start under load:
    # a SIGINT during Python's imports is Python's traceback, not froth's)
    for line in proc.stdout:  # ends if the process dies first (the asserts below say so)
        if "counting" in line:
            break
    time.sleep(0.3)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err


@pytest.mark.integration
def test_froth_sweep_is_dispatched_to_froth_sweep():
    r = froth("sweep", "--help")
    assert r.returncode == 0 and "--grid" in r.stdout
    r = froth("sweep", "no-such-template.froth", "--out", "x.csv")
    assert r.returncode != 0 and "Traceback" not in r.stderr


def test_an_internal_error_is_one_message_and_exit_2(monkeypatch, capsys, tmp_path):
    from froth.interp import cli

    def boom(args):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(cli, "_run", boom)
    assert cli.main(["run", str(tmp_path / "x.froth")]) == 2
    err = capsys.readouterr().err
    assert "internal error: RuntimeError: kaboom" in err and "report" in err
    assert "Traceback" not in err
    assert cli.main(["run", str(tmp_path / "x.froth"), "--debug"]) == 2
    assert "Traceback" in capsys.readouterr().err  # only with --debug


def test_froth_help_and_a_mistyped_subcommand_list_sweep_and_golden(capsys):
    # `froth --help` listed run, check, help, repl only, and `froth swep` answered "choose
    # from 'run', 'check', 'help', 'repl'": the two subcommands of the layers above were
    # missing from both (froth.cli_main dispatches them before argparse sees them)
    from froth import cli_main

    assert cli_main.main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "{run,check,help,repl,sweep,golden}" in out
    assert "docs/sweep.md" in out and "docs/golden.md" in out  # each with its help line
    assert cli_main.main(["swep"]) == 1  # a bad command line: a user error (README)
    err = capsys.readouterr().err
    assert "invalid choice: 'swep'" in err and "'sweep', 'golden')" in err
    # a leading --debug still reaches the subcommand, as `froth sweep --help` does
    assert cli_main.main(["--debug", "golden", "--help"]) == 0
    assert capsys.readouterr().out.startswith("usage: froth golden")


def test_a_bad_set_option_names_the_option(capsys, tmp_path):
    # "setting E_hat needs a number, not 'abc'" did not say which of the command line's
    # options it was about (--var's errors did: `--var 1x=2: ...`)
    from froth.interp import cli

    script = write(tmp_path, "s.froth", "print E_hat\n")
    assert cli.main(["run", str(script), "--set", "mu_hat=2", "--set", "E_hat=abc"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("--set E_hat=abc: setting E_hat needs a number, not 'abc'"), err
    assert cli.main(["run", str(script), "--set", "E_hat=-1"]) == 1
    assert capsys.readouterr().err.startswith("--set E_hat=-1: setting E_hat must be at least 0")
    assert cli.main(["run", str(script), "--set", "E_hat=0.5"]) == 0  # and a good one runs
    assert capsys.readouterr().out.strip() == "0.5"
