"""The fault suite: froth at the edges, every case through `froth run` in a subprocess.

The user's files (never overwritten by an output, outputs atomic, modes and symlinks kept,
stale temporaries cleaned), failed writes (a full disk through /dev/full and RLIMIT_FSIZE, a
closed pipe through `| head`, a missing folder), signals (SIGTERM/SIGINT to a long relax:
exit 143/130, the CSV whole), sweeps on one CSV, values refused at the door, limits, exit
codes, and no traceback, warning or source path on stderr. docs/limits.md lists each limit.
"""

from __future__ import annotations

import os
import resource
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import froth_env, froth_exe

pytestmark = pytest.mark.integration

COLUMNS = "t,strain,sxy,sxy_uniform,sxx,syy,gamma_av,t1,energy,area_error,t2"
FOAM = "voronoi 16 seed 1\n"


def froth(*args, cwd=None, timeout=180, preexec=None, stdout=subprocess.PIPE):
    return subprocess.run(
        [*froth_exe(), *args],
        cwd=cwd,
        env=froth_env(),
        stdout=stdout,
        stderr=subprocess.PIPE,
        text=True,
        timeout=timeout,
        preexec_fn=preexec,
    )


def run_script(tmp_path: Path, text: str, *args, name="s.froth", **kw):
    (tmp_path / name).write_text(text)
    return froth("run", name, *args, cwd=tmp_path, **kw)


def clean(stderr: str) -> None:
    """No traceback, no Python warning, no source path of froth reaches the user."""
    assert "Traceback" not in stderr, stderr
    assert "Warning" not in stderr, stderr
    assert ".py:" not in stderr and "/froth/" not in stderr, stderr
    assert "internal error" not in stderr, stderr


def user_error(r, *words: str) -> None:
    assert r.returncode == 1, (r.returncode, r.stderr)
    clean(r.stderr)
    for w in words:
        assert w in r.stderr, (w, r.stderr)


def whole_csv(path: Path, min_rows: int = 0) -> list[str]:
    """The CSV has froth's header and only whole rows (ten numbers each, newline-ended)."""
    data = path.read_text()
    assert data.endswith("\n"), "the last row is whole"
    lines = data.splitlines()
    assert lines[0] == COLUMNS
    for line in lines[1:]:
        cells = line.split(",")
        assert len(cells) == 11, line  # (the 11 COLUMNS)
        [float(c) for c in cells]
    assert len(lines) - 1 >= min_rows, len(lines)
    return lines


def dead_pid() -> int:
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


# ====================================================================== the user's files
def test_dump_of_the_running_scripts_own_name_is_refused(tmp_path):
    text = FOAM + 'dump "s.froth"\n'
    r = run_script(tmp_path, text)
    user_error(r, "refusing to write", "s.froth")
    assert (tmp_path / "s.froth").read_text() == text, "the script is untouched"


def test_outputs_onto_an_included_file_or_a_loaded_datafile_are_refused(tmp_path):
    (tmp_path / "lib.froth").write_text("x = 1\n")
    text = FOAM + 'include "lib.froth"\ndump "lib.froth"\n'
    r = run_script(tmp_path, text)
    user_error(r, "refusing to write", "lib.froth")
    assert (tmp_path / "lib.froth").read_text() == "x = 1\n"

    r = run_script(tmp_path, FOAM + 'dump "foam.froth"\n', name="mk.froth")
    assert r.returncode == 0, r.stderr
    before = (tmp_path / "foam.froth").read_bytes()
    r = run_script(tmp_path, 'load "foam.froth"\nrecord "foam.froth"\nrelax 0.001\n')
    user_error(r, "refusing to write a record CSV", "foam.froth")
    # another name for the same file is the same file
    os.symlink("s.froth", tmp_path / "pic.png")
    r = run_script(tmp_path, FOAM + 'plot "pic.png"\n')
    user_error(r, "refusing to write a picture", "same file as")
    assert (tmp_path / "foam.froth").read_bytes() == before


def test_dump_overwrite_keeps_the_mode_and_new_files_follow_the_umask(tmp_path):
    target = tmp_path / "out.froth"
    target.write_text("old\n")
    target.chmod(0o644)
    r = run_script(
        tmp_path,
        FOAM + 'dump "out.froth"\ndump "new.froth"\nplot "p.png"\n',
        preexec=lambda: os.umask(0o027),
    )
    assert r.returncode == 0, r.stderr
    assert stat.S_IMODE(target.stat().st_mode) == 0o644, "a 0644 target stays 0644"
    assert target.read_text().startswith("// froth datafile")
    assert stat.S_IMODE((tmp_path / "new.froth").stat().st_mode) == 0o640, "umask 027"
    assert stat.S_IMODE((tmp_path / "p.png").stat().st_mode) == 0o640
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]


def test_a_symlink_is_written_through_to_its_target(tmp_path):
    (tmp_path / "real").mkdir()
    real = tmp_path / "real" / "target.froth"
    real.write_text("old\n")
    os.symlink(real, tmp_path / "link.froth")
    os.symlink(tmp_path / "real" / "t.csv", tmp_path / "link.csv")
    r = run_script(tmp_path, FOAM + 'dump "link.froth"\nrecord "link.csv"\nrelax 0.002\n')
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "link.froth").is_symlink() and (tmp_path / "link.csv").is_symlink()
    assert real.read_text().startswith("// froth datafile")
    whole_csv(tmp_path / "real" / "t.csv", min_rows=1)


def test_stale_temporaries_of_a_killed_run_are_cleaned_on_the_next_start(tmp_path):
    stale = tmp_path / f".tmp-{dead_pid()}-0123abcd-out.froth"
    stale.write_text("half a dump")
    mine = tmp_path / ".tmp-notfroth"  # not froth's pattern: left alone
    mine.write_text("a user's file")
    r = run_script(tmp_path, FOAM + 'dump "out.froth"\n')
    assert r.returncode == 0, r.stderr
    assert not stale.exists() and mine.exists()


def test_kill_9_during_a_run_leaves_no_temporary_after_the_next_start(tmp_path):
    (tmp_path / "s.froth").write_text('voronoi 64 seed 1 area 0.09\nrecord "r.csv"\nrelax 1000\n')
    proc = subprocess.Popen(
        [*froth_exe(), "run", "s.froth"],
        cwd=tmp_path,
        env=froth_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    wait_for_rows(tmp_path / "r.csv", proc)
    proc.kill()
    proc.wait()
    whole_csv(tmp_path / "r.csv", min_rows=1)
    r = run_script(tmp_path, FOAM + 'dump "out.froth"\n', name="t.froth")
    assert r.returncode == 0, r.stderr
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]


# ====================================================================== record
def test_record_keeps_an_existing_csv_until_the_first_new_row(tmp_path):
    old = COLUMNS + "\n" + ",".join(["1.0"] * 11) + "\n"
    (tmp_path / "r.csv").write_text(old)
    r = run_script(tmp_path, FOAM + 'record "r.csv"\nshear 0.2 rate -1\n')
    user_error(r, "rate must be positive")
    assert (tmp_path / "r.csv").read_text() == old, "a run that failed before a row keeps it"
    r = run_script(tmp_path, FOAM + 'record "r.csv"\nrelax 0.002\n')
    assert r.returncode == 0, r.stderr
    lines = whole_csv(tmp_path / "r.csv", min_rows=1)
    assert lines[1] != ",".join(["1.0"] * 11), "the new run replaced it"


def test_record_append_continues_a_csv_and_checks_its_columns(tmp_path):
    r = run_script(tmp_path, FOAM + 'record "r.csv"\nrelax 0.002\n')
    assert r.returncode == 0, r.stderr
    n1 = len(whole_csv(tmp_path / "r.csv", min_rows=1))
    with open(tmp_path / "r.csv", "a") as f:
        f.write("0.5,0.0,0.1")  # a row cut short by a kill
    r = run_script(tmp_path, FOAM + 'record append "r.csv"\nrelax 0.002\n')
    assert r.returncode == 0, r.stderr
    assert "partial row" in r.stderr
    lines = whole_csv(tmp_path / "r.csv")
    assert len(lines) > n1 and lines.count(COLUMNS) == 1, "one header, rows appended"
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    r = run_script(tmp_path, FOAM + 'record append "other.csv"\n')
    user_error(r, "cannot append to other.csv", "columns")
    assert (tmp_path / "other.csv").read_text() == "a,b\n1,2\n"


# ====================================================================== failed writes
# slow: kept out of the default run so the suite stays under 10 minutes on 2 cores (-m slow runs it)
@pytest.mark.slow
def test_a_full_disk_is_a_clean_error_naming_the_file(tmp_path):
    os.symlink("/dev/full", tmp_path / "full.froth")
    os.symlink("/dev/full", tmp_path / "full.png")
    for cmd, name in (
        ('record "/dev/full"', "/dev/full"),
        ('dump "full.froth"', "full.froth"),
        ('plot "full.png"', "full.png"),
    ):
        r = run_script(tmp_path, FOAM + cmd + "\nrelax 0.002\n")
        user_error(r, f"cannot write {name}", "No space left on device")
    r = froth("run", "s.froth", cwd=tmp_path, stdout=open("/dev/full", "w"))  # noqa: SIM115
    user_error(r, "No space left on device")


def _limit_file_size(limit: int):
    def pre():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # EFBIG instead of death
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return pre


def test_a_disk_filling_mid_run_leaves_only_whole_rows(tmp_path):
    limit = 4000  # bytes: a header and a few dozen rows, then every write fails
    r = run_script(tmp_path, FOAM + 'record "r.csv"\nrelax 1\n', preexec=_limit_file_size(limit))
    user_error(r, "cannot write r.csv", "File too large")
    lines = whole_csv(tmp_path / "r.csv", min_rows=1)
    assert sum(len(x) + 1 for x in lines) <= limit
    r = run_script(tmp_path, FOAM + 'dump "big.froth"\n', preexec=_limit_file_size(1000))
    user_error(r, "cannot write big.froth")
    assert not (tmp_path / "big.froth").exists(), "no half dump"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]


def test_a_missing_folder_is_a_clean_error(tmp_path):
    for cmd in (
        'plot "/nonexistent/x.png"',
        'dump "/nonexistent/x.froth"',
        'record "/nonexistent/x.csv"',
    ):
        r = run_script(tmp_path, FOAM + cmd + "\n")
        user_error(r, "cannot write /nonexistent/x.", "no folder /nonexistent")


def test_a_missing_output_folder_is_refused_before_the_script_runs(tmp_path):
    # the folder was found missing only when `dump` was reached: a long run ended there with
    # nothing saved. Now every output's folder is checked with the script's other checks, at
    # the path; nothing runs and no file is made (the record CSV named first neither)
    for cmd, col in (('dump "nodir/x.froth"', 6), ('plot "nodir/x.png"', 6),
                     ('checkpoint "nodir/c.froth"', 12), ('movie "nodir/m.gif"', 7)):  # fmt: skip
        r = run_script(tmp_path, FOAM + 'record "r.csv"\nrelax 0.05\n' + cmd + "\n")
        user_error(r, f"s.froth:4:{col}: cannot write nodir/", "no folder nodir", "make the folder")
        assert "relax" not in r.stdout and "voronoi" not in r.stdout, r.stdout  # nothing ran
        assert not (tmp_path / "r.csv").exists()
    r = froth("check", "s.froth", cwd=tmp_path)  # `froth check` says the same
    user_error(r, "s.froth:4:7: cannot write nodir/m.gif: no folder nodir")
    (tmp_path / "nodir").mkdir()  # with the folder, the same script runs and writes
    r = run_script(tmp_path, FOAM + 'relax 0.05\ndump "nodir/x.froth"\n')
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "nodir" / "x.froth").stat().st_size > 0


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_no_permission_is_a_clean_error(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        r = run_script(tmp_path, FOAM + 'dump "ro/x.froth"\n')
        user_error(r, "cannot write ro/x.froth", "Permission denied")
    finally:
        ro.chmod(0o755)


def test_a_closed_pipe_ends_the_run_with_exit_1_and_no_traceback(tmp_path):
    (tmp_path / "s.froth").write_text(
        FOAM + 'record "r.csv"\nrelax 0.002\nrepeat 2000 { info }\nprint "not reached"\n'
    )
    for json in ([], ["--json"]):  # with --json only results go to stdout: rows come first
        proc = subprocess.Popen(
            [*froth_exe(), "run", "s.froth", *json],
            cwd=tmp_path,
            env=froth_env(),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        proc.stdout.readline()  # `| head -1`
        proc.stdout.close()
        proc.stdout = None
        err = proc.communicate(timeout=120)[1]
        assert proc.returncode == 1, err
        clean(err)
        assert "broken pipe" in err and "<stdout>" in err
        assert "not reached" not in err
        if json:
            whole_csv(tmp_path / "r.csv", min_rows=1)


# ====================================================================== signals
def wait_for_rows(csv: Path, proc, rows: int = 3, timeout: float = 120) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc.poll() is not None:
            pytest.fail(f"froth ended early: {proc.returncode}")
        if csv.exists() and csv.read_text().count("\n") > rows:
            return
        time.sleep(0.2)
    pytest.fail("no rows recorded in time")


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_stops_a_long_relax_with_its_exit_code_and_a_whole_csv(tmp_path, sig, code):
    (tmp_path / "s.froth").write_text(
        'voronoi 64 seed 1 area 0.09\nrecord "r.csv"\nrelax 1000\ndump "after.froth"\n'
    )
    proc = subprocess.Popen(
        [*froth_exe(), "run", "s.froth"],
        cwd=tmp_path,
        env=froth_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    wait_for_rows(tmp_path / "r.csv", proc)
    started = time.monotonic()
    proc.send_signal(sig)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == code, err
    assert time.monotonic() - started < 10, "stopped promptly"
    clean(err)
    assert "interrupted at t =" in err
    assert ("SIGTERM" in err) == (sig == signal.SIGTERM)
    whole_csv(tmp_path / "r.csv", min_rows=3)
    assert not (tmp_path / "after.froth").exists(), "the script stopped there"


# ====================================================================== sweeps
TEMPLATE = "voronoi 12 seed {seed} area 0.09\nset E_hat {E_hat}\nenergy\n"


def test_a_second_sweep_on_a_locked_csv_refuses_and_drops_no_rows(tmp_path):
    from froth import fileio

    (tmp_path / "t.froth").write_text(TEMPLATE)
    args = ["sweep", "t.froth", "--seeds", "1", "--out", "r.csv", "--workers", "1", "--no-progress"]
    r = froth(*args, "--grid", "E_hat=1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    before = (tmp_path / "r.csv").read_text()
    with fileio.locked(tmp_path / "r.csv", "the test"):
        r = froth(*args, "--grid", "E_hat=2", cwd=tmp_path)
    user_error(r, "another froth sweep", "is writing r.csv")
    assert (tmp_path / "r.csv").read_text() == before
    r = froth(*args, "--grid", "E_hat=2", cwd=tmp_path)  # once free, both grids' rows
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "r.csv").read_text().count("\n") == 3
    assert not list(tmp_path.glob(".*.lock"))


def _descendants(pid: int) -> set[int]:
    parents: dict[int, int] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[0] != "Z":
                parents[int(d.name)] = int(fields[1])
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in parents.items() if pp == p}
        todo.extend(kids - out)
        out |= kids
    return out


def _alive(pid: int) -> bool:
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return False
    return fields[0] != "Z"


# slow: kept out of the default run so the suite stays under 10 minutes on 2 cores (-m slow runs it)
@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGKILL, -9)])
def test_killing_a_sweep_ends_its_workers(tmp_path, sig, code):
    (tmp_path / "t.froth").write_text("voronoi 64 seed {seed} area 0.09\nrelax {T}\n")
    proc = subprocess.Popen(
        [
            *froth_exe(),
            "sweep",
            "t.froth",
            "--grid",
            "T=1000",
            "--seeds",
            "1-2",
            "--out",
            "r.csv",
            "--workers",
            "2",
            "--no-progress",
        ],
        cwd=tmp_path,
        env=froth_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    end = time.monotonic() + 120
    workers: set[int] = set()
    while time.monotonic() < end and len(workers) < 4:  # tracker, forkserver, 2 workers
        time.sleep(0.5)
        workers = _descendants(proc.pid)
    assert len(workers) >= 4, f"the sweep started its workers: {workers}"
    time.sleep(2)
    proc.send_signal(sig)
    status = proc.wait(timeout=60)
    # stderr ends when the last worker holding it has ended (or this times out: orphans)
    err = proc.communicate(timeout=60)[1]
    assert status == code, err
    clean(err)
    end = time.monotonic() + 10
    while time.monotonic() < end and any(_alive(w) for w in workers):
        time.sleep(0.2)
    assert not [w for w in workers if _alive(w)], "no orphaned workers"


# ====================================================================== values at the door
def test_var_names_and_values_are_checked(tmp_path):
    (tmp_path / "s.froth").write_text("print x\n")
    user_error(froth("run", "s.froth", "--var", "1x=3", cwd=tmp_path), "not a variable name")
    user_error(froth("run", "s.froth", "--var", "x=1e309", cwd=tmp_path), "1e309")
    r = froth("run", "s.froth", "--var", "x=3", cwd=tmp_path)
    assert r.returncode == 0 and "3" in r.stdout


# slow: kept out of the default run so the suite stays under 10 minutes on 2 cores (-m slow runs it)
@pytest.mark.slow
def test_settings_outside_their_range_are_refused(tmp_path):
    user_error(run_script(tmp_path, "set safety 5\n"), "safety", "(0, 1]")
    user_error(run_script(tmp_path, "set safety 0\n"), "safety")
    user_error(run_script(tmp_path, "set record_every 0\n"), "record_every")
    user_error(run_script(tmp_path, "info\n", "--set", "E_hat=-1"), "E_hat")
    user_error(run_script(tmp_path, "info\n", "--set", "E_hat=1e309"), "E_hat")
    # accuracy's range ends at 0.1 (docs/limits.md: coarser steps tangle the mesh)
    user_error(run_script(tmp_path, "set accuracy 0.5\n"), "accuracy", "(0, 0.1]")
    r = run_script(tmp_path, "set safety 1\nset accuracy 0.1\n")
    assert r.returncode == 0, r.stderr


# slow: kept out of the default run so the suite stays under 10 minutes on 2 cores (-m slow runs it)
@pytest.mark.slow
def test_plot_refuses_an_extension_matplotlib_cannot_write(tmp_path):
    r = run_script(tmp_path, FOAM + 'plot "x.bogus"\n')
    user_error(r, "x.bogus", "not an image format", ".png")
    assert not (tmp_path / "x.bogus").exists()
    if shutil.which("xelatex") is None:  # matplotlib lists .pgf but needs TeX to write it
        user_error(run_script(tmp_path, FOAM + 'plot "x.pgf"\n'), "needs xelatex")
    r = run_script(tmp_path, FOAM + 'plot "x.svg"\n')
    assert r.returncode == 0 and (tmp_path / "x.svg").read_text().lstrip().startswith("<?xml")


def test_an_empty_torus_is_refused(tmp_path):
    (tmp_path / "empty.froth").write_text(
        "torus\nperiods\n1 0\n0 1\n\nvertices\n\nedges\n\nfaces\n\nread\n"
    )
    r = froth("run", "empty.froth", cwd=tmp_path)
    user_error(r, "no bubbles")
    assert "nan" not in r.stdout + r.stderr


def test_huge_areas_are_clean_errors_without_warnings(tmp_path):
    user_error(run_script(tmp_path, "honeycomb 2 2 area 1e300\nrelax 0.001\n"), "limit")
    user_error(run_script(tmp_path, "voronoi 16 area 1e300\n"), "limit")
    user_error(run_script(tmp_path, "voronoi 16 area 1e-300\n"), "at least")


# ====================================================================== limits
def test_include_of_a_device_or_a_huge_file_is_refused_at_once(tmp_path):
    r = run_script(tmp_path, 'include "/dev/zero"\n', timeout=60)
    user_error(r, "/dev/zero", "not a regular file")
    with open(tmp_path / "big.froth", "w") as f:
        f.write(("x = 1\n" * 1_000_000) * 2)  # 12 MB
    r = run_script(tmp_path, 'include "big.froth"\n', timeout=60)
    user_error(r, "big.froth", "10000000")


def test_repeat_and_expression_size_are_capped(tmp_path):
    user_error(run_script(tmp_path, "repeat 1e12 { print 1 }\n"), "at most 1e9")
    started = time.monotonic()
    r = run_script(tmp_path, "x = " + "+".join(["1"] * 500_000) + "\n", timeout=60)
    user_error(r, "longer than 10000 characters")
    assert time.monotonic() - started < 20


# ====================================================================== exit codes
def test_exit_codes_usage_errors_exit_1_and_help_documents_them(tmp_path):
    user_error(froth("run", cwd=tmp_path))
    user_error(froth("frob", cwd=tmp_path))
    user_error(froth("sweep", cwd=tmp_path))
    r = froth("--help", cwd=tmp_path)
    assert r.returncode == 0
    text = " ".join(r.stdout.split())
    for code in ("0 ok", "1 a user error", "2 an internal error", "130", "143"):
        assert code in text, code


def test_python_m_froth_is_the_same_command(tmp_path):
    (tmp_path / "s.froth").write_text(FOAM + 'dump "s.froth"\n')
    r = subprocess.run(
        [sys.executable, "-m", "froth", "run", "s.froth"],
        cwd=tmp_path,
        env=froth_env(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    user_error(r, "refusing to write")


def test_a_quasi_static_shear_that_would_exhaust_memory_is_refused(tmp_path):
    r = run_script(tmp_path, "voronoi 16 seed 1 area 0.09\nshear 1e6\n", timeout=60)
    user_error(r, "the strain of one shear is at most 1000")  # the strain cap, first
    # bubbles of size 100 at the paper's lengths, set (by default l_max follows them: 40)
    r = run_script(
        tmp_path,
        "set l_min 0.021\nset l_max 0.12\nvoronoi 16 seed 1 area 1e4\nshear 900\n",
        timeout=60,
    )
    user_error(r, "shear: strained by 900 at once", "limit")


def test_the_in_memory_series_stays_bounded_however_long_the_run(monkeypatch):
    from froth import record

    monkeypatch.setattr(record, "MAX_MEMORY_ROWS", 10_000)
    rec = record.Recorder()
    for i in range(100_000):
        rec.row({"t": float(i)})
    t = rec.series()["t"]
    assert len(rec) <= 10_000 and rec.thinned
    assert t[0] == 0.0 and t[-1] > 99_000, "the whole span is kept"
    assert (t[1:] - t[:-1] > 0).all()


def test_a_utf8_bom_is_not_part_of_a_script(tmp_path):
    (tmp_path / "lib.froth").write_bytes(b'\xef\xbb\xbfprint "included"\n')
    (tmp_path / "s.froth").write_bytes(b'\xef\xbb\xbfinclude "lib.froth"\nprint "ok"\n')
    r = froth("run", "s.froth", cwd=tmp_path)
    assert r.returncode == 0 and "included" in r.stdout and "ok" in r.stdout, r.stderr


# ====================================================================== froth check, caps
def test_froth_check_refuses_a_literal_out_of_range_in_an_included_file(tmp_path):
    (tmp_path / "inc.froth").write_text("voronoi 16 seed 1\nshear 0.1 rate -1\n")
    (tmp_path / "s.froth").write_text('set safety 0.5\ninclude "inc.froth"\n')
    r = froth("check", "s.froth", cwd=tmp_path, timeout=60)
    user_error(r, "inc.froth:2:16: the shear rate must be positive", "^")
    (tmp_path / "s.froth").write_text("set safety 5\n")
    user_error(froth("check", "s.froth", cwd=tmp_path, timeout=60), "s.froth:1:12:", "(0, 1]")


def test_a_relax_beyond_max_time_is_refused_before_it_starts(tmp_path):
    started = time.monotonic()
    r = run_script(tmp_path, FOAM + "relax 1e6\n", timeout=60)
    user_error(r, "more than max_time = 10000")
    r = run_script(tmp_path, FOAM + "shear 1 rate 1e-7\n", timeout=60)
    user_error(r, "of simulated time", "max_time")
    assert time.monotonic() - started < 30


# ====================================================================== one Ctrl-C, at once
def _interrupt_after(
    tmp_path: Path, text: str, wait: float, started: bool = True
) -> tuple[int, str, float]:
    """Run ``text`` with `froth run`; ``wait`` s after the script has started (it prints
    "started" first: a fixed sleep from the launch could fall inside Python's imports on a
    loaded machine, where no froth handler is installed yet), send one SIGINT. With
    ``started`` False, ``wait`` s after the launch (the script's parsing is what is timed,
    and nothing runs before it)."""
    (tmp_path / "s.froth").write_text('print "started"\n' * started + text)
    proc = subprocess.Popen(
        [*froth_exe(), "run", "s.froth"],
        cwd=tmp_path,
        env=froth_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    for line in proc.stdout if started else ():  # ends if the process dies first
        if "started" in line:
            break
    time.sleep(wait)
    assert proc.poll() is None, "still working when the signal comes"
    started = time.monotonic()
    proc.send_signal(signal.SIGINT)  # one Ctrl-C
    out, err = proc.communicate(timeout=60)
    assert "after" not in out, "the script stopped there"
    return proc.returncode, err, time.monotonic() - started


@pytest.mark.timing
@pytest.mark.parametrize(
    "text",
    [
        "voronoi 2000 lloyd 10000\n",  # Lloyd iterations (minutes)
        "honeycomb 1000 1000 area 0.09\n",  # a million bubbles
        # parsing: a script is at most MAX_SCRIPT_TOKENS tokens (under 10 s), so a script
        # including one at the limit 20 times (it was a 12 MB script of 2,000,000 lines)
        'include "big.froth"\n' * 20,
    ],
    ids=["lloyd", "honeycomb", "parse"],
)
def test_one_ctrl_c_stops_a_generator_or_the_parser_within_a_second(tmp_path, text):
    from froth.interp.interpreter import MAX_SCRIPT_TOKENS

    (tmp_path / "big.froth").write_text("x = 1\n" * (MAX_SCRIPT_TOKENS // 4 - 1))  # 4 a line
    parse = text.startswith("include")  # the includes are parsed before anything runs
    code, err, took = _interrupt_after(
        tmp_path, text + 'print "after"\n', wait=4.0 if parse else 1.0, started=not parse
    )
    assert code == 130, err
    assert took < 1.5, f"stopped {took:.2f} s after one Ctrl-C"
    clean(err)
    assert "interrupted" in err


# ====================================================================== full disk: trajectories
# slow: kept out of the default run so the suite stays under 10 minutes on 2 cores (-m slow runs it)
@pytest.mark.slow
def test_record_positions_on_a_full_disk_fails_naming_the_file_with_whole_frames(tmp_path):
    """/dev/full is refused at once (a trajectory must be seekable); a disk that fills
    mid-run (RLIMIT_FSIZE: EFBIG on the write that crosses it) leaves whole frames."""
    from froth import load_trajectory

    os.symlink("/dev/full", tmp_path / "full.traj")
    r = run_script(tmp_path, FOAM + 'record positions "full.traj" every 0.001\nrelax 0.01\n')
    user_error(r, "cannot write full.traj", "not a regular file")  # refused before a frame
    limit = 60_000  # bytes: a few frames of 16 bubbles, then every write fails
    r = run_script(
        tmp_path,
        FOAM + 'record positions "t.traj" every 0.001\nrelax 1\n',
        preexec=_limit_file_size(limit),
    )
    user_error(r, "cannot write t.traj", "File too large")
    size = (tmp_path / "t.traj").stat().st_size
    assert size <= limit
    traj = load_trajectory(tmp_path / "t.traj")
    assert len(traj) >= 1
    for i in range(len(traj)):  # every frame kept is whole and reads back
        assert traj[i].n_bubbles == 16
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]
