"""Shared test helpers: a quiet Session, the froth executable and its environment; and the
golden-output plugin (froth.golden.plugin: tests/golden/NAME.froth with NAME.golden.json are
its test items; `pytest --froth-golden-record` re-records them, review the diff)."""

from __future__ import annotations

import io
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


# By its module name, which is also its entry point's name: an install of froth that has the
# entry point registered it already (then this is a no-op), an older install has not.
pytest_plugins = ["froth.golden.plugin"]


# The kernels nearly every test runs, one script per integrator, compiled side by side (one
# core each) by pytest_sessionstart below on a cold numba cache.
WARM_UP = {
    "rkc.froth": "voronoi 12 seed 1 area 0.09\nrelax 0.01\nshear 0.01 rate 1\n",
    "explicit.froth": (
        "voronoi 12 seed 1 area 0.09\nset integrator explicit\nrelax 0.001\nshear 0.001 rate 1\n"
    ),
}


def pytest_sessionstart(session):
    """Under ``-n``, before the workers start, when numba's cache lacks the RKC kernel (a fresh
    clone, or an edited kernel: froth/_numba_cache.py): compile the kernels of WARM_UP, each
    script in its own `froth run`, the two at once. Else each worker and each `froth run` a
    test starts compiles the same kernels at the same time, each on its own (numba caches a
    kernel once it is compiled): on a fresh clone four processes or more compiled the RKC kernel
    side by side on 2 cores for the suite's first minutes (README, "Set-up"). On
    a cached kernel this is skipped. A warm-up that fails costs time only: the tests compile
    what they need and report any failure themselves."""
    config = session.config
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    from froth._numba_cache import cache_dir

    if any(cache_dir().glob("kernel_*/rkc.run_rkc-*.nbi")):  # (numba's index of the kernel)
        return
    import tempfile

    with tempfile.TemporaryDirectory(prefix="froth-warm-up-") as folder:
        runs = []
        for name, text in WARM_UP.items():
            (Path(folder) / name).write_text(text)
            runs.append(
                subprocess.Popen(
                    [*froth_exe(), "run", name],
                    cwd=folder,
                    env=froth_env(),
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        for run in runs:
            try:
                run.wait(timeout=1800)
            except subprocess.TimeoutExpired:
                run.kill()
                run.wait()


class Quiet:
    """A Session whose human output and notices are captured in ``.out`` / ``.err``."""

    def __init__(self, **kw):
        from froth.interp.session import Session

        self.out = io.StringIO()
        self.err = io.StringIO()
        self.session = Session(out=self.out, err=self.err, **kw)

    def run(self, text: str, filename: str = "<script>") -> list[dict]:
        return self.session.run(text, filename)

    @property
    def text(self) -> str:
        return self.out.getvalue()


@pytest.fixture(autouse=True)
def _timing_tests_run_alone(request, tmp_path_factory):
    """Under pytest-xdist (the README's ``-n``), a test marked ``timing`` (it asserts a
    wall-clock latency, such as "stops within a second of one Ctrl-C") runs while no other
    test does: the other workers finish the test they are in and wait. Two of them on 2
    cores would otherwise measure the machine's load, not froth. A writer-preferring
    readers-writer lock on two files in the run's shared temporary folder: every test passes
    the gate; a timing test keeps the gate shut and takes the room alone."""
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if not run:  # one process: nothing runs beside the test
        yield
        return
    import fcntl

    shared = tmp_path_factory.getbasetemp().parent  # pytest-N/, above each worker's folder
    alone = request.node.get_closest_marker("timing") is not None
    with (
        open(shared / f"timing-{run}.gate", "a") as gate,
        open(shared / f"timing-{run}.room", "a") as room,
    ):
        fcntl.flock(gate, fcntl.LOCK_EX)
        fcntl.flock(room, fcntl.LOCK_EX if alone else fcntl.LOCK_SH)
        if not alone:
            fcntl.flock(gate, fcntl.LOCK_UN)
        try:
            yield
        finally:
            fcntl.flock(room, fcntl.LOCK_UN)
            if alone:
                fcntl.flock(gate, fcntl.LOCK_UN)


@pytest.fixture
def quiet():
    """Factory: ``quiet()`` gives a fresh captured Session wrapper."""
    made = []

    def make(**kw) -> Quiet:
        q = Quiet(**kw)
        made.append(q)
        return q

    yield make
    for q in made:
        q.session.close()


def froth_exe() -> list[str]:
    """The installed `froth` console script next to this Python (else `python -m froth`)."""
    exe = Path(sys.executable).parent / "froth"
    if exe.exists():
        return [str(exe)]
    found = shutil.which("froth")
    return [found] if found else [sys.executable, "-m", "froth"]


def froth_env(**extra) -> dict[str, str]:
    env = dict(os.environ)
    # make sure the checkout's package is the one imported, whatever the install looks like
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    env.setdefault("PROMPT_TOOLKIT_NO_CPR", "1")
    env.update(extra)
    return env


def froth_run(*args, cwd=None, timeout=120, input=None, env=None, preexec_fn=None):
    """Run the installed `froth` with ``args`` (output captured as text): the one subprocess
    helper of the tests that run froth as a user does. ``env``: the environment (default
    ``froth_env()``); ``preexec_fn``: run in the child first (a resource limit, a process
    group)."""
    return subprocess.run(
        [*froth_exe(), *args],
        cwd=cwd,
        env=froth_env() if env is None else env,
        capture_output=True,
        text=True,
        timeout=timeout,
        input=input,
        preexec_fn=preexec_fn,
    )


def start(folder: Path, *args) -> subprocess.Popen:
    """`froth run s.froth ARGS` in ``folder``, started and not waited for (output discarded)."""
    return subprocess.Popen(
        [*froth_exe(), "run", "s.froth", *args],
        cwd=folder,
        env=froth_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def inode(path: Path) -> int | None:
    """The file's inode (a checkpoint is a new file renamed into place), None if absent."""
    try:
        return path.stat().st_ino
    except FileNotFoundError:
        return None


def kill_after_checkpoint(proc: subprocess.Popen, folder: Path, delay: float) -> bool:
    """SIGKILL ``proc`` ``delay`` seconds after it wrote a checkpoint (a new run.froth: each
    is a new file renamed into place); True if it was still running then."""
    before = inode(folder / "run.froth")
    deadline = time.monotonic() + 120
    while inode(folder / "run.froth") in (None, before) and proc.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.005)
    time.sleep(delay)
    alive = proc.poll() is None
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    return alive
