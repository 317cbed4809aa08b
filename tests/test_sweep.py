"""Parameter sweeps (froth.sweep): grid x seeds in worker processes, one tidy CSV row per run,
reruns that skip finished runs, failures and dead workers recorded, dask gives the same."""

from __future__ import annotations

import csv
import functools
import os
import signal
import time
from pathlib import Path

import pytest

from froth import sweep
from froth.errors import FrothError
from froth.sweep import backends

TEMPLATE = """\
// a tiny sweep: 8 bubbles, a short relaxation, then measure
voronoi 8 seed {seed} area 0.09
set E_hat {E_hat}
relax 0.002
stress
info
"""
GRID = {"E_hat": ["0.5", "1"]}
SEEDS = [1, 2]


def _count(path: str, settings: dict, seed: int) -> None:
    """pre_run hook: one line per executed run (in the worker), to count executions."""
    with open(path, "a") as f:
        f.write(f"{settings.get('E_hat')},{seed}\n")


def _kill_if_two(settings: dict, seed: int) -> None:
    """pre_run hook: the worker running E_hat = 2 kills its own process (SIGKILL); the
    others wait a little first, so that they are still in flight on the pool it breaks."""
    if settings.get("E_hat") == "2":
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(0.5)


def _hang_if_three(settings: dict, seed: int) -> None:
    """pre_run hook: the run with E_hat = 3 never answers (before the script's own timer)."""
    if settings.get("E_hat") == "3":
        time.sleep(120)


def _executed(path: Path) -> list[str]:
    return path.read_text().splitlines() if path.exists() else []


def _csv(path: Path) -> tuple[list[str], list[dict]]:
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        return list(r.fieldnames or []), list(r)


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    """One real sweep (2 values x 2 seeds on 2 local workers), shared by several tests."""
    d = tmp_path_factory.mktemp("sweep")
    out, counter = d / "results.csv", d / "count.txt"
    template = d / "tiny.froth"
    template.write_text(TEMPLATE)
    rows = sweep.run_sweep(
        template,
        GRID,
        SEEDS,
        out,
        workers=2,
        progress=False,
        pre_run=functools.partial(_count, str(counter)),
    )
    return {"dir": d, "out": out, "counter": counter, "template": template, "rows": rows}


@pytest.mark.integration
def test_grid_gives_one_ok_row_per_run_with_tidy_columns(first):
    rows = first["rows"]
    assert len(rows) == 4, "2 E_hat values x 2 seeds are 4 runs"
    assert all(r["status"] == "ok" for r in rows), [r["message"] for r in rows]
    assert len(_executed(first["counter"])) == 4, "each run executed exactly once"
    columns, written = _csv(first["out"])
    assert columns[:2] == ["E_hat", "seed"], "settings columns, then the seed, come first"
    assert columns[-4:] == ["wall_time", "status", "message", "run_key"], "fixed tail columns"
    for col in ("stress.sxy", "stress.sxx", "info.bubbles", "relax.steps", "voronoi.mu2"):
        assert col in columns, f"every command's results are columns ({col})"
    assert [(r["E_hat"], r["seed"]) for r in written] == [
        ("0.5", "1"),
        ("0.5", "2"),
        ("1", "1"),
        ("1", "2"),
    ], "one row per run, in grid order"
    assert all(r["info.bubbles"] == "8" for r in written), "the filled script made 8 bubbles"
    assert all(r["status"] == "ok" and r["message"] == "" for r in written)
    assert all(float(r["wall_time"]) > 0 for r in written), "wall time is recorded"
    assert len({r["run_key"] for r in written}) == 4, "each run has its own key"
    by = {(r["E_hat"], r["seed"]): r for r in rows}
    assert by[("0.5", 1)]["stress.sxy"] != by[("0.5", 2)]["stress.sxy"], (
        "{seed} reached the generator: different seeds give different foams"
    )
    assert by[("0.5", 1)]["stress.sxx"] != by[("1", 1)]["stress.sxx"], (
        "{E_hat} reached `set`: Ê changes the tensions, hence the stress"
    )


@pytest.mark.integration
def test_same_run_in_process_gives_the_same_row(first):
    """The worker ran exactly the filled script: running it here gives the same numbers."""
    script = sweep.fill(TEMPLATE, {"E_hat": "1", "seed": "2"})
    here = sweep.execute(script)
    row = next(r for r in first["rows"] if r["E_hat"] == "1" and r["seed"] == 2)
    assert here["status"] == "ok"
    assert here["measured"]["stress.sxy"] == pytest.approx(row["stress.sxy"], rel=1e-12)


@pytest.mark.integration
def test_rerun_executes_nothing_and_keeps_the_rows(first):
    before = first["out"].read_bytes()
    counter = first["counter"]
    n = len(_executed(counter))
    rows = sweep.run_sweep(
        first["template"],
        GRID,
        SEEDS,
        first["out"],
        workers=2,
        progress=False,
        pre_run=functools.partial(_count, str(counter)),
    )
    assert len(_executed(counter)) == n, "every run was already ok: nothing executed"
    assert first["out"].read_bytes() == before, "the CSV is unchanged by a no-op rerun"
    assert [r["run_key"] for r in rows] == [r["run_key"] for r in first["rows"]]
    for old, new in zip(first["rows"], rows, strict=True):
        assert new["stress.sxy"] == old["stress.sxy"], "floats round-trip exactly via the CSV"
        assert new["info.bubbles"] == old["info.bubbles"] == 8, "integers come back as int"


@pytest.mark.integration
def test_changed_template_is_a_new_run(first, tmp_path):
    out = tmp_path / "r.csv"
    out.write_bytes(first["out"].read_bytes())
    counter = tmp_path / "n.txt"
    rows = sweep.run_sweep(
        TEMPLATE + "energy\n",
        {"E_hat": ["1"]},
        [1],
        out,
        workers=1,
        progress=False,
        pre_run=functools.partial(_count, str(counter)),
    )
    assert len(_executed(counter)) == 1, "another template text is another key: it runs"
    assert rows[0]["status"] == "ok" and "energy.energy" in rows[0]
    _, written = _csv(out)
    assert len(written) == 5, "the 4 earlier rows are kept and the new one added"


@pytest.mark.integration
def test_bad_value_is_one_failed_row_and_retried_on_rerun(tmp_path):
    template = tmp_path / "t.froth"
    template.write_text(TEMPLATE)
    out, counter = tmp_path / "r.csv", tmp_path / "n.txt"
    hook = functools.partial(_count, str(counter))
    rows = sweep.run_sweep(
        template, {"E_hat": ["0.5", "-1"]}, [3], out, workers=2, progress=False, pre_run=hook
    )
    status = {r["E_hat"]: r for r in rows}
    assert status["0.5"]["status"] == "ok", "the good grid point is not affected"
    bad = status["-1"]
    assert bad["status"] == "failed", "a negative Ê is refused by `set`"
    assert "E_hat must be at least" in bad["message"], "the FrothError text is the message"
    assert "t.froth:3:" in bad["message"], "with the template's file and line"
    assert bad.get("stress.sxy") is None, "no stress for a run that stopped before `stress`"
    assert len(_executed(counter)) == 2
    sweep.run_sweep(
        template, {"E_hat": ["0.5", "-1"]}, [3], out, workers=2, progress=False, pre_run=hook
    )
    assert _executed(counter)[2:] == ["-1,3"], "a rerun retries only the failed run"
    _, written = _csv(out)
    assert len(written) == 2, "the retried run replaces its row, not a second one"


@pytest.mark.integration
def test_killed_worker_is_recorded_failed_and_the_sweep_completes(tmp_path):
    # E_hat = 2 and 0.5 start together on the 2-worker pool; the first kills its worker,
    # which breaks the pool under both; 1 waits in the queue for a new pool.
    out = tmp_path / "r.csv"
    rows = sweep.run_sweep(
        TEMPLATE,
        {"E_hat": ["2", "0.5", "1"]},
        [1],
        out,
        workers=2,
        progress=False,
        pre_run=_kill_if_two,
    )
    assert len(rows) == 3, "every run has a row although a worker died"
    for r in rows:
        if r["E_hat"] == "2":
            assert r["status"] == "failed", "the run whose worker died is failed"
            assert "worker process died" in r["message"], r["message"]
        else:
            assert r["status"] == "ok", f"innocent runs still succeed: {r['message']}"
    _, written = _csv(out)
    assert sorted(r["status"] for r in written) == ["failed", "ok", "ok"], "all in the CSV"


@pytest.mark.integration
def test_cli_main_writes_the_csv_and_reports_failures(tmp_path, capsys):
    template = tmp_path / "t.froth"
    template.write_text(TEMPLATE)
    out = tmp_path / "cli.csv"
    argv = [str(template), "--grid", "E_hat=1,-2", "--seeds", "4", "--out", str(out)]
    code = sweep.main([*argv, "--workers", "1", "--no-progress"])
    assert code == 1, "a sweep with a failed run exits 1"
    _, written = _csv(out)
    assert [(r["E_hat"], r["status"]) for r in written] == [("1", "ok"), ("-2", "failed")]
    assert sweep.main([str(template), "--grid", "E_hat", "--out", str(out)]) == 1, (
        "a malformed --grid is a user error"
    )
    assert "NAME=v1,v2" in capsys.readouterr().err, "with a message saying the form"


def test_timeout_stops_a_run_at_a_safe_point():
    script = "voronoi 8 seed 1 area 0.09\nrelax 1000\nstress\n"
    result = sweep.execute(script, timeout=0.3)
    # rkc at rest takes steps of 0.05 with ~40 stages: 20,000 steps, minutes, not 0.3 s
    assert result["status"] == "failed", "relax 1000 cannot finish in 0.3 s"
    assert "timed out after 0.3 s" in result["message"]
    assert result["wall_time"] < 30, "it stopped soon after the limit"
    assert "voronoi.n" in result["measured"], "results before the timeout are kept"


@pytest.mark.integration
def test_run_that_never_answers_is_failed_and_its_worker_stopped(tmp_path, monkeypatch):
    monkeypatch.setattr(backends, "HARD_GRACE", 0.5)  # the hard limit: 2 x 1 + 0.5 s
    t0 = time.monotonic()
    rows = sweep.run_sweep(
        TEMPLATE,
        {"E_hat": ["3", "1"]},
        [1],
        tmp_path / "r.csv",
        workers=2,
        timeout=1.0,
        progress=False,
        pre_run=_hang_if_three,
    )
    by = {r["E_hat"]: r for r in rows}
    assert by["3"]["status"] == "failed", "a run stuck past the hard limit is failed"
    assert "no answer within 2.5 s" in by["3"]["message"], by["3"]["message"]
    assert by["1"]["status"] == "ok", f"the other run is unaffected: {by['1']['message']}"
    assert time.monotonic() - t0 < 60, "the stuck worker was killed, not waited for (120 s)"


def test_template_checks_before_anything_runs(tmp_path):
    with pytest.raises(FrothError, match=r"\{Ehat\}"):
        sweep.plan("set E_hat {Ehat}\nvoronoi 8 seed {seed}", {"E_hat": [1]}, [1])
    with pytest.raises(FrothError, match="not in the template"):
        sweep.plan("voronoi 8 seed {seed}", {"rat": [1]}, [1])
    with pytest.raises(FrothError, match="never reads the variable seed"):
        sweep.plan("set E_hat {E_hat}", {"E_hat": [1]}, [1, 2])
    with pytest.raises(FrothError, match="not a froth sweep file"):
        other = tmp_path / "other.csv"
        other.write_text("a,b\n1,2\n")
        sweep.run_sweep(TEMPLATE, GRID, SEEDS, other, progress=False)
    assert other.read_text() == "a,b\n1,2\n", "an unrelated CSV is never overwritten"


def test_plan_is_the_product_and_blocks_with_spaces_are_not_placeholders():
    runs = sweep.plan(
        "set E_hat {E_hat}\nset mu_hat {mu_hat}\nvoronoi 8 seed {seed}\nrepeat 2 { info }",
        {"E_hat": [0.5, 1.0, 0.5], "mu_hat": ["1"]},
        [7, 8],
    )
    assert len(runs) == 4, "duplicate values are dropped: 2 x 1 x 2 runs"
    assert runs[0].script.startswith("set E_hat 0.5\nset mu_hat 1\nvoronoi 8 seed 7")
    assert runs[0].script.endswith("repeat 2 { info }"), "`{ info }` is left as a block"
    key = sweep.run_key("x", {"b": "2", "a": "1"}, 3)
    assert key == sweep.run_key("x", {"a": "1", "b": "2"}, 3), "settings are sorted in the key"
    assert key != sweep.run_key("x", {"a": "1", "b": "2"}, 4), "the seed is in the key"
    assert sweep.parse_seeds("1,3-5") == [1, 3, 4, 5]
    np = pytest.importorskip("numpy")
    (run,) = sweep.plan("set E_hat {E_hat}", {"E_hat": [np.float64(0.25)]}, [0])
    assert run.script == "set E_hat 0.25", "numpy values are written as plain numbers"


def test_flatten_keeps_the_last_result_of_each_command():
    flat = sweep.flatten(
        [
            {"command": "stress", "sxy": 1.0, "sxx": 2.0},
            {"command": "voronoi", "box": (1.0, 2.0), "n": 8},
            {"command": "stress", "sxy": 3.0},
        ]
    )
    assert flat["stress.sxy"] == 3.0, "the last stress wins"
    assert "stress.sxx" not in flat, "keys come from the last result only"
    assert flat["voronoi.box"] == "[1.0, 2.0]", "lists are JSON text in one cell"
    assert flat["voronoi.n"] == 8


def test_failed_write_leaves_the_old_file_whole(tmp_path, monkeypatch):
    out = tmp_path / "r.csv"
    sweep.write_rows(out, ["a", "run_key", "status"], [{"a": 1, "run_key": "k", "status": "ok"}])
    old = out.read_bytes()

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(FrothError, match="cannot write .*r.csv: disk full"):  # names the file
        sweep.write_rows(out, ["a", "run_key", "status"], [{"a": 2, "run_key": "k"}])
    assert out.read_bytes() == old, "the previous CSV is intact"
    assert [p.name for p in tmp_path.iterdir()] == ["r.csv"], "no temp file is left behind"


@pytest.mark.integration
def test_dask_cluster_gives_the_same_results_as_the_pool(first, tmp_path):
    distributed = pytest.importorskip(
        "distributed", reason="dask.distributed is the optional extra froth[sweep]"
    )
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        rows = sweep.run_sweep(
            first["template"], GRID, SEEDS, tmp_path / "dask.csv", scheduler=client, progress=False
        )
    assert [r["status"] for r in rows] == ["ok"] * 4, [r["message"] for r in rows]
    assert [r["run_key"] for r in rows] == [r["run_key"] for r in first["rows"]], (
        "the same runs, in the same order"
    )
    skip = {"wall_time", "relax.wall_time", "run_key"}
    for pool_row, dask_row in zip(first["rows"], rows, strict=True):
        assert set(pool_row) == set(dask_row), "the same columns"
        for k, v in pool_row.items():
            if k in skip:
                continue
            if isinstance(v, float):
                assert dask_row[k] == pytest.approx(v, rel=1e-12, abs=1e-15), k
            else:
                assert dask_row[k] == v, k


# ---------------------------------------------------------------- grid values as settings and variables
BLOCKS = """\
// a sweep over rate and E_hat: {rate} in this comment stays as it is, and so does rate = 1
voronoi 8 seed seed area 0.09
relax 0.002
if rate > 0 { energy }
repeat 1 {info}
stress
"""


def test_grid_values_reach_the_script_as_settings_and_variables():
    runs = sweep.plan(BLOCKS, {"E_hat": ["0.5", "2"], "rate": ["-1", "0.25"]}, [1, 2])
    assert len(runs) == 8
    assert all(r.script == BLOCKS for r in runs), "the script is never rewritten"
    assert runs[0].inputs == (("set", "E_hat", "0.5"), ("var", "rate", -1.0), ("var", "seed", 1.0))
    assert runs[3].inputs == (("set", "E_hat", "0.5"), ("var", "rate", 0.25), ("var", "seed", 2.0))
    neg, pos = (
        sweep.execute(BLOCKS, inputs=runs[0].inputs),
        sweep.execute(BLOCKS, inputs=runs[2].inputs),
    )
    for r in (neg, pos):
        assert r["status"] == "ok", r["message"]
        assert r["measured"]["info.bubbles"] == 8, "`repeat 1 {info}` is a block, not a placeholder"
        assert r["measured"]["voronoi.seed"] == 1, "seed is a variable"
    assert "energy.energy" not in neg["measured"], (
        "rate = -1: the `if rate > 0 { }` block is skipped"
    )
    assert "energy.energy" in pos["measured"], "rate = 0.25: it runs"
    hard = sweep.execute(BLOCKS, inputs=runs[4].inputs)  # E_hat = 2, same foam
    assert hard["measured"]["stress.sxx"] != neg["measured"]["stress.sxx"], "E_hat was set"


def test_a_grid_setting_with_a_bad_value_is_a_failed_run_naming_it():
    (run,) = sweep.plan("voronoi 8 seed 1 area 0.09\ninfo", {"E_hat": ["-1"]}, [0])
    result = sweep.execute(run.script, inputs=run.inputs)
    assert result["status"] == "failed"
    assert result["message"].startswith("--grid E_hat=-1: "), result["message"]


def test_grid_checks_for_settings_and_variables():
    with pytest.raises(FrothError, match="sets E_hat itself"):
        sweep.plan("set E_hat 1\nvoronoi 8 seed 1", {"E_hat": [1]}, [0])
    with pytest.raises(FrothError, match="assigns rate itself"):
        sweep.plan("rate = 1\nprint rate", {"rate": [2]}, [0])
    with pytest.raises(FrothError, match="rate=fast: not a number"):
        sweep.plan("print rate", {"rate": ["fast"]}, [0])
    with pytest.raises(FrothError, match="would hide the quantity energy"):
        sweep.plan("print energy", {"energy": [1]}, [0])
    with pytest.raises(FrothError, match="unknown command 'nosuch'"):
        sweep.plan("print rate\nnosuch", {"rate": [1]}, [0])  # checked before anything runs
    (run,) = sweep.plan("print rate", {"rate": ["2*pi"]}, [0])
    assert run.inputs[0] == ("var", "rate", pytest.approx(6.283185307179586)), "as --var does"


def test_deprecated_placeholders_are_filled_outside_comments(tmp_path, capsys):
    text = '// E_hat is {E_hat}\nset E_hat {E_hat}\nprint seed\nrecord "r_{seed}.csv"'
    assert sweep.placeholders(text) == ["E_hat", "seed"]
    assert sweep.fill(text, {"E_hat": "2", "seed": "3"}) == (
        '// E_hat is {E_hat}\nset E_hat 2\nprint seed\nrecord "r_3.csv"'
    ), "a comment is never rewritten; strings are (file names per run)"
    (run,) = sweep.plan("set E_hat {E_hat}\nvoronoi 8 seed {seed} area 0.09", {"E_hat": [2]}, [4])
    assert run.script == "set E_hat 2\nvoronoi 8 seed 4 area 0.09"
    assert all(kind != "set" for kind, _, _ in run.inputs), "the filled `set` sets it, once"
    with pytest.raises(FrothError, match="not a froth sweep file"):  # the note comes first
        other = tmp_path / "other.csv"
        other.write_text("a,b\n")
        sweep.run_sweep("set E_hat {E_hat}\ninfo", {"E_hat": [2]}, [0], other)
    assert "{E_hat} are deprecated" in capsys.readouterr().err


@pytest.mark.integration
def test_sweep_over_a_script_with_blocks_and_the_grid_name_in_a_comment(tmp_path):
    template = tmp_path / "blocks.froth"
    template.write_text(BLOCKS)
    rows = sweep.run_sweep(
        template, {"rate": ["-1", "0.25"]}, [1], tmp_path / "r.csv", workers=1, progress=False
    )
    assert [r["status"] for r in rows] == ["ok", "ok"], [r["message"] for r in rows]
    assert [r["rate"] for r in rows] == ["-1", "0.25"]
    assert [r.get("energy.energy") is not None for r in rows] == [False, True]
    assert all(r["info.bubbles"] == 8 for r in rows)
    assert template.read_text() == BLOCKS
