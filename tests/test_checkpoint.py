"""Checkpoint and resume (docs/limits.md, "Restarts"): a run killed with SIGKILL and resumed from its
checkpoint writes the same files, byte for byte, as a run that was never stopped; a wrong,
missing or damaged checkpoint is a clean user error.

The kill points are random but seeded: after the first checkpoint exists, a delay drawn
from ``random.Random(SEED)`` over the time the reference run went on after its first.
"""

from __future__ import annotations

import random
import shutil
import time
from pathlib import Path

import pytest
from conftest import froth_env, froth_run, inode, kill_after_checkpoint, start
from test_obstacle import SETTLE

pytestmark = pytest.mark.integration

SEED = 8
OUTPUTS = ("a.csv", "a.traj", "mid.froth", "end.froth")

# every kind of position a checkpoint can be taken in: the top level, a for loop, an if, a
# procedure call, a while loop; inside an RKC shear, an oscillation and an explicit shear
SCRIPT = """\
procedure leg(s) {
  shear s rate 1
  x = x + stress.sxy
}
voronoi 16 seed 1
relax 0.05
checkpoint "run.froth" every 0.1
record "a.csv"
record positions "a.traj" every 0.05
x = 0
for i = 1 to 3 {
  leg(0.5)
  if i == 2 { dump "mid.froth" }
}
oscillate 0.1 20 cycles 1
set integrator explicit
n = 0
while n < 2 {
  shear 0.04 rate 1
  n = n + 1
}
record off
record positions off
dump "end.froth"
print x, n
"""


def clean(stderr: str) -> None:
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[Path, float]:
    """The uninterrupted run (checkpointing as it goes) and how long it ran after its first
    checkpoint (the span the kills are drawn from)."""
    folder = tmp_path_factory.mktemp("reference")
    (folder / "s.froth").write_text(SCRIPT)
    proc = start(folder)
    # (a hang guard, not a measurement: on a cold numba cache the child compiles the explicit
    # and oscillate kernels before its first checkpoint, which took over 120 s in a clean
    # clone's CI run beside other jobs, 24 Dec; 600 s still stops a hung child)
    deadline = time.monotonic() + 600
    while inode(folder / "run.froth") is None and proc.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.005)
    first = time.monotonic()
    assert proc.wait(timeout=600) == 0
    return folder, time.monotonic() - first


@pytest.mark.parametrize(
    "rounds",
    [
        pytest.param((0,), id="killed-twice"),
        # (slow: the suite's 10 minutes on 2 cores; -m slow runs these two rounds too)
        pytest.param((1, 2), id="two-more-kills", marks=pytest.mark.slow),
    ],
)
def test_killed_and_resumed_runs_write_the_same_bytes(reference, tmp_path, rounds):
    ref, length = reference
    rng = random.Random(SEED)
    for _ in range(2 * rounds[0]):  # the draws of the rounds before, so each round's kills
        rng.uniform(0.0, 1.0)  # are the ones it had when the three ran in one test
    killed = 0
    for k in rounds:
        folder = tmp_path / f"kill{k}"
        folder.mkdir()
        (folder / "s.froth").write_text(SCRIPT)
        delay = rng.uniform(0.0, 0.9 * length)
        # the span was measured on the reference run; on a machine whose load changes a run
        # may finish before its kill: then start afresh with half the delay (a few times)
        for _attempt in range(6):
            if kill_after_checkpoint(start(folder), folder, delay):
                killed += 1
                break
            for f in folder.iterdir():
                if f.name != "s.froth" and f.is_file():
                    f.unlink()
            delay *= 0.5
        if k == 0:  # the resumed run is killed too, and resumed again
            proc = start(folder, "--resume", "run.froth")
            killed += kill_after_checkpoint(proc, folder, rng.uniform(0.0, 0.5 * length))
        r = froth_run("run", "s.froth", "--resume", "run.froth", cwd=folder)
        assert r.returncode == 0, r.stderr
        clean(r.stderr)
        assert "resuming s.froth from run.froth" in r.stderr
        for name in OUTPUTS:
            assert (folder / name).read_bytes() == (ref / name).read_bytes(), (k, name)
    # each round retries until its run is killed; the second kill of round 0 (of a resumed
    # run) may come after that run has finished, and is then not counted
    assert killed >= len(rounds), "the kills came too late to test a resume"


def test_resuming_from_the_last_checkpoint_of_a_finished_run_is_exact(reference, tmp_path):
    ref, _ = reference
    shutil.copytree(ref, tmp_path / "again")
    folder = tmp_path / "again"
    r = froth_run("run", "s.froth", "--resume", "run.froth", cwd=folder)
    assert r.returncode == 0, r.stderr
    for name in OUTPUTS:
        assert (folder / name).read_bytes() == (ref / name).read_bytes(), name


def test_a_checkpoint_loads_as_a_foam(reference, tmp_path):
    ref, _ = reference
    shutil.copy(ref / "run.froth", tmp_path / "ck.froth")
    (tmp_path / "t.froth").write_text('load "ck.froth"\ninfo\n')
    r = froth_run("run", "t.froth", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert '"bubbles": 16' in r.stdout


def test_another_script_is_refused(reference, tmp_path):
    ref, _ = reference
    shutil.copy(ref / "run.froth", tmp_path / "run.froth")
    (tmp_path / "s.froth").write_text(SCRIPT.replace("cycles 1", "cycles 2"))
    r = froth_run("run", "s.froth", "--resume", "run.froth", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    clean(r.stderr)
    assert "is not that script" in r.stderr


def test_a_missing_damaged_or_foreign_checkpoint_is_a_user_error(reference, tmp_path):
    ref, _ = reference
    (tmp_path / "s.froth").write_text(SCRIPT)
    r = froth_run("run", "s.froth", "--resume", "nothing.froth", cwd=tmp_path)
    assert r.returncode == 1 and "no such file" in r.stderr, r.stderr
    clean(r.stderr)
    text = (ref / "run.froth").read_text()
    (tmp_path / "cut.froth").write_text(text[: len(text) * 2 // 3])
    r = froth_run("run", "s.froth", "--resume", "cut.froth", cwd=tmp_path)
    assert r.returncode == 1 and "damaged" in r.stderr, r.stderr
    clean(r.stderr)
    lines = text.splitlines(keepends=True)
    k = next(i for i, line in enumerate(lines) if line.startswith("//@ "))
    lines[k] = lines[k][:40] + ("7" if lines[k][40] != "7" else "8") + lines[k][41:]
    (tmp_path / "edited.froth").write_text("".join(lines))
    r = froth_run("run", "s.froth", "--resume", "edited.froth", cwd=tmp_path)
    assert r.returncode == 1 and "damaged" in r.stderr, r.stderr
    shutil.copy(ref / "mid.froth", tmp_path / "mid.froth")
    r = froth_run("run", "s.froth", "--resume", "mid.froth", cwd=tmp_path)
    assert r.returncode == 1 and "not a froth checkpoint" in r.stderr, r.stderr
    clean(r.stderr)


def test_a_record_file_changed_since_the_checkpoint_is_refused(reference, tmp_path):
    ref, _ = reference
    shutil.copytree(ref, tmp_path / "changed")
    folder = tmp_path / "changed"
    (folder / "a.csv").write_text("t,strain\n")
    r = froth_run("run", "s.froth", "--resume", "run.froth", cwd=folder)
    assert r.returncode == 1, r.stderr
    clean(r.stderr)
    assert "is not the one the checkpoint was taken with" in r.stderr


@pytest.mark.slow
def test_a_fresh_compile_and_a_cached_kernel_write_the_same_bytes(tmp_path):
    # The kill-and-resume test above compares a run with runs resumed from it; where the
    # reference is the first run after a kernel change (as in CI's clean clone) it compiled
    # the kernels itself and the resumed runs load them from numba's cache, so the two must
    # agree bit for bit (docs/limits.md, "Bits and the numba cache": LLVM's reciprocal
    # estimates in vectorised loops once made them differ). Here directly: the script twice
    # against an empty cache folder, the first compiling, the second loading. Slow: the first
    # run compiles every kernel (~1-2 min).
    env = froth_env(NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    for k in (1, 2):
        folder = tmp_path / f"run{k}"
        folder.mkdir()
        (folder / "s.froth").write_text(SCRIPT)
        r = froth_run("run", "s.froth", cwd=folder, timeout=600, env=env)
        assert r.returncode == 0, r.stderr
    assert any((tmp_path / "cache").rglob("*.nbi"))  # the second run had a cache to load
    for name in OUTPUTS:
        assert (tmp_path / "run1" / name).read_bytes() == (tmp_path / "run2" / name).read_bytes()


WALLED = SETTLE.replace("seed 1 ", "seed 2 ")  # (the obstacle test's settle, seed 2)
PERIODIC_FIRST = "voronoi 30 seed 1 area 0.09\nrelax 0.05\nshear 0.05 rate 1\n"


@pytest.mark.slow
def test_a_scenes_bits_do_not_depend_on_what_compiled_the_cache_before_it(tmp_path):
    # The same walled script (tests/test_obstacle.py's settle on seed 2) against two empty
    # cache folders, one where it is the first thing run and one where a periodic script ran
    # first: the kernels the walled run needs are then partly compiled and partly loaded
    # (numba's cache holds machine code, so a callee loaded from it is not inlined into a
    # caller compiled after it, one compiled with it may be). With fused multiply-adds
    # allowed (fastmath "contract") the two settled foams differed (three cache histories
    # gave three dumps, and the five-seed drag test's RMS 0.044 or 0.065 with them); with no
    # flag that lets LLVM change a result, the dumps are the same bytes (docs/limits.md,
    # "Bits and the numba cache"). Slow: each cache compiles the kernels (~2-4 min).
    dumps = []
    for first in (None, PERIODIC_FIRST):
        env = froth_env(NUMBA_CACHE_DIR=str(tmp_path / f"cache{len(dumps)}"))
        folder = tmp_path / f"run{len(dumps)}"
        folder.mkdir()
        if first is not None:
            (folder / "first.froth").write_text(first)
            r = froth_run("run", "first.froth", cwd=folder, timeout=900, env=env)
            assert r.returncode == 0, r.stderr
        (folder / "settle.froth").write_text(WALLED)
        r = froth_run("run", "settle.froth", cwd=folder, timeout=900, env=env)
        assert r.returncode == 0, r.stderr
        dumps.append((folder / "settled.froth").read_bytes())
    assert dumps[0] == dumps[1]
