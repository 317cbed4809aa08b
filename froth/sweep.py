"""Parameter sweeps: one template script, a grid of settings x seeds, one tidy CSV.

A template is a ``.froth`` script with ``{NAME}`` placeholders (``NAME`` an identifier, no
spaces inside the braces) and usually ``{seed}``. Every point of the Cartesian product of
the grid values and the seeds is one run: the filled script runs in a fresh
``froth.Session`` in a worker process, and one CSV row per run collects the settings, the
seed, every result of the script (the last result of each command, keys ``command.key``,
e.g. ``stress.sxy``), the run's wall time, its status (``ok``/``failed``) and message.

    >>> from froth.sweep import run_sweep
    >>> rows = run_sweep("shear.froth", {"E_hat": [0.5, 1, 2]}, seeds=[1, 2], out="g.csv")

The CSV is rewritten atomically after every finished run, and a rerun skips the runs whose
key (sha256 of template text, settings and seed) is already there with status ``ok``. Runs
go to a local process pool (every core by default) or, with ``scheduler=``, to a
dask.distributed cluster through its concurrent.futures interface. See docs/sweep.md.

The command line is ``froth sweep TEMPLATE --grid NAME=v1,v2 --seeds 1,2 --out r.csv``
(``main(argv)`` here).
"""

from __future__ import annotations

import argparse
import collections
import concurrent.futures as cf
import csv
import hashlib
import itertools
import json
import multiprocessing
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from froth import fileio, jsonio
from froth.errors import FrothError

PLACEHOLDER = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
TAIL = ("wall_time", "status", "message", "run_key")  # the last columns of every row
HARD_GRACE = 10.0  # seconds past 2 x timeout before a silent run's worker is killed
POLL = 0.5  # seconds between checks for hung runs
WATCH = 0.5  # seconds between a worker's checks that its sweep is still there

EXIT_OK, EXIT_USER, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 130, 143


# ---------------------------------------------------------------- templates and the grid
def load_template(template: str | os.PathLike) -> tuple[str, str, str | None]:
    """(text, name, directory) of a template given as a path or as script text.

    A ``PathLike``, or a one-line string naming an existing file, is read; a one-line
    string ending in ``.froth`` that names no file is an error; anything else is text.
    ``directory`` (for relative ``include``) is the file's directory, or None for text.
    """
    if isinstance(template, os.PathLike) or (
        isinstance(template, str) and "\n" not in template and os.path.isfile(template)
    ):
        path = Path(template)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as err:
            raise FrothError(f"cannot read template '{path}': {err.strerror or err}") from None
        return text, str(path), str(path.resolve().parent)
    if not isinstance(template, str):
        raise FrothError(f"a template is a path or script text, not {type(template).__name__}")
    if "\n" not in template and template.strip().lower().endswith(".froth"):
        raise FrothError(f"template file '{template}' not found")
    return template, "<template>", None


def placeholders(text: str) -> list[str]:
    """The placeholder names of a template, in order of first appearance."""
    return list(dict.fromkeys(m.group(1) for m in PLACEHOLDER.finditer(text)))


def fill(text: str, values: dict[str, str]) -> str:
    """The template with every ``{NAME}`` replaced by ``values[NAME]`` (all must be given)."""

    def repl(m: re.Match) -> str:
        name = m.group(1)
        if name not in values:
            raise FrothError(f"template placeholder {{{name}}} has no value")
        return values[name]

    return PLACEHOLDER.sub(repl, text)


def value_text(value: object) -> str:
    """How a grid value is written into the script (and into the CSV)."""
    if isinstance(value, float):  # numpy floats too: their repr is not a number
        return repr(float(value))
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalars
        value = value.item()
    return str(value).strip()


def run_key(template_text: str, settings: dict[str, str], seed: int) -> str:
    """sha256 of (template text, sorted settings, seed): a run's identity across reruns."""
    blob = json.dumps(
        {"template": template_text, "settings": sorted(settings.items()), "seed": int(seed)},
        sort_keys=True,
        ensure_ascii=True,
    )
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class Run:
    """One point of the grid: settings (name -> text) in grid order, seed, key, script."""

    index: int
    settings: dict[str, str]
    values: dict[str, object]  # the grid values as given (for the returned rows)
    seed: int
    key: str
    script: str


def plan(template_text: str, grid: dict[str, Sequence], seeds: Sequence[int]) -> list[Run]:
    """Every run of the sweep, in grid order (the first grid name varies slowest, seeds
    fastest). Checks that placeholders and grid names match; duplicates are dropped."""
    if not isinstance(grid, dict):
        raise FrothError("the grid is a dict {name: [values]}")
    names = [str(n) for n in grid]
    for name in names:
        if not IDENTIFIER.match(name):
            raise FrothError(f"grid name '{name}' is not an identifier")
        if name == "seed":
            raise FrothError("'seed' is not a grid name: give seeds with --seeds (seeds=)")
    seeds = [_as_seed(s) for s in seeds]
    if not seeds:
        raise FrothError("no seeds: give at least one (e.g. --seeds 1)")
    used = placeholders(template_text)
    unknown = [n for n in used if n not in names and n != "seed"]
    if unknown:
        raise FrothError(
            "template placeholder"
            + ("s " if len(unknown) > 1 else " ")
            + ", ".join(f"{{{n}}}" for n in unknown)
            + " ha"
            + ("ve" if len(unknown) > 1 else "s")
            + " no --grid values",
            hint=(f"the grid has {', '.join(names)}; " if names else "")
            + "give each with --grid NAME=v1,v2 (a literal block needs a space: `{ info }`)",
        )
    unused = [n for n in names if n not in used]
    if unused:
        raise FrothError(
            f"grid name{'s' if len(unused) > 1 else ''} {', '.join(unused)} "
            f"not in the template (no {{{unused[0]}}} placeholder)"
        )
    if "seed" not in used and len(seeds) > 1:
        raise FrothError(
            f"{len(seeds)} seeds but the template has no {{seed}} placeholder: "
            "every seed would run the same script",
            hint="use {seed} in the template (e.g. `voronoi 64 seed {seed}`) or give one seed",
        )
    columns: list[list[tuple[str, object]]] = []
    for name in names:
        vals = list(grid[name]) if not isinstance(grid[name], (str, bytes)) else [grid[name]]
        if not vals:
            raise FrothError(f"grid name {name} has no values")
        texts = []
        for v in vals:
            t = value_text(v)
            if not t or "\n" in t or "\r" in t:
                raise FrothError(f"grid value {v!r} of {name} is empty or has a line break")
            texts.append((t, v))
        columns.append(list(dict((t, (t, v)) for t, v in texts).values()))
    runs: list[Run] = []
    seen: set[str] = set()
    for combo in itertools.product(*columns, dict.fromkeys(seeds)):
        *points, seed = combo
        settings = {n: t for n, (t, _) in zip(names, points, strict=True)}
        values = {n: v for n, (_, v) in zip(names, points, strict=True)}
        key = run_key(template_text, settings, seed)
        if key in seen:
            continue
        seen.add(key)
        script = fill(template_text, {**settings, "seed": str(seed)})
        runs.append(Run(len(runs), settings, values, seed, key, script))
    return runs


def _as_seed(s: object) -> int:
    try:
        seed = int(s)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise FrothError(f"a seed is an integer, not {s!r}") from None
    if seed != s and not isinstance(s, str):
        raise FrothError(f"a seed is an integer, not {s!r}")
    return seed


# ---------------------------------------------------------------- results
def flatten(results: list[dict]) -> dict[str, object]:
    """One flat dict of a script's results: the last result of each command, keys
    ``command.key`` (nested dicts ``command.key.sub``); lists are JSON text."""
    last: dict[str, dict] = {}
    for r in results:
        last[str(r.get("command", "result"))] = r
    flat: dict[str, object] = {}
    for name, r in last.items():
        for k, v in r.items():
            if k != "command":
                _flatten_into(flat, f"{name}.{k}", v)
    return flat


def _flatten_into(flat: dict, prefix: str, v: object) -> None:
    if isinstance(v, dict):
        for k, x in v.items():
            _flatten_into(flat, f"{prefix}.{k}", x)
    else:
        flat[prefix] = _scalar(v)


def _scalar(v: object) -> object:
    if v is None or isinstance(v, (str, bool)):
        return v
    if hasattr(v, "tolist") and not isinstance(v, (int, float)):  # numpy scalars and arrays
        v = v.tolist()
    if isinstance(v, bool):
        return v
    if isinstance(v, int):
        return int(v)
    if isinstance(v, float):
        return float(v)
    if isinstance(v, (list, tuple, set)):
        return jsonio.dumps(list(v))
    return str(v)


# ---------------------------------------------------------------- the worker side
def execute(
    script: str,
    name: str = "<template>",
    directory: str | None = None,
    timeout: float | None = None,
    pre_run: Callable[[dict, int], None] | None = None,
    settings: dict[str, str] | None = None,
    seed: int = 0,
) -> dict:
    """Run one filled script in a fresh Session (in whichever process calls it).

    Returns ``{"measured": flat results, "wall_time", "status", "message"}``; never raises
    for a failing script (a FrothError's text, or ``Type: message``, is the message). The
    results produced before a failure are kept. ``timeout`` stops the script at the next
    safe point after that many seconds. ``pre_run(settings, seed)``, if given, is called
    first (per-run setup; the tests use it to kill the worker).
    """
    import io

    from froth.errors import FrothInterrupted
    from froth.interp.session import Session

    t0 = time.perf_counter()
    session = Session(out=io.StringIO(), err=io.StringIO())
    session.settings.set("progress", False)  # the kernel's bars would garble the sweep's
    timer = None
    status, message = "ok", ""
    try:
        if pre_run is not None:
            pre_run(dict(settings or {}), int(seed))
        if timeout is not None:
            timer = threading.Timer(float(timeout), session.interrupt.set)
            timer.daemon = True
            timer.start()
        session.interrupt.clear()
        if name != "<template>":
            session.protect(name)  # the template is an input: no run may overwrite it
        session.interpreter.run_text(script, name, directory=directory)
    except FrothInterrupted as err:
        status = "failed"
        message = str(err)
        if timeout is not None:
            message = f"timed out after {timeout:g} s (stopped at a safe point): {message}"
    except FrothError as err:
        status, message = "failed", str(err)
    except Exception as err:  # noqa: BLE001 - a run's bug is recorded, not raised
        status, message = "failed", f"{type(err).__name__}: {err}"
    finally:
        if timer is not None:
            timer.cancel()
        try:
            session.close()
        except Exception:  # noqa: BLE001
            pass
    return {
        "measured": flatten(session.results),
        "wall_time": time.perf_counter() - t0,
        "status": status,
        "message": message,
    }


_STARTED = None  # in a local worker: the queue on which it says which run it starts


def _worker_init(started=None, owner: int | None = None) -> None:
    """Warm a fresh worker (imports, grammar, compiled kernels), so that the first run's
    wall time is like the others'. Failures here are not fatal: runs report them.
    ``started`` is a queue for ``_pool_execute`` to report the start of each run; the
    worker ends itself when the sweep process ``owner`` is gone."""
    global _STARTED
    _STARTED = started
    _die_with(owner)
    import warnings

    warnings.simplefilter("ignore")  # as in the CLI: no Python warning reaches the terminal
    try:
        execute("honeycomb 2 2\nrelax 0.0002\nstress")
    except Exception:  # noqa: BLE001
        pass


def _die_with(owner: int | None) -> None:
    """End this worker soon after the sweep process ``owner`` ends, however it ends (a sweep
    killed by SIGKILL would otherwise orphan its workers, ~480 MB each): a daemon thread
    checks every WATCH seconds."""
    if not owner or owner == os.getpid():
        return

    def gone() -> bool:
        try:
            os.kill(owner, 0)
        except ProcessLookupError:
            return True
        except OSError:
            return False
        try:  # a killed sweep its parent has not yet reaped is a zombie: gone too
            with open(f"/proc/{owner}/stat", "rb") as f:
                return f.read().rsplit(b")", 1)[1].split()[0] in (b"Z", b"X")
        except (OSError, IndexError):
            return False

    def watch() -> None:
        while True:
            time.sleep(WATCH)
            if gone():
                os._exit(1)

    threading.Thread(target=watch, name="froth-sweep-watch", daemon=True).start()


def _pool_execute(key: str, *args) -> dict:
    """``execute`` in a local pool worker, first saying on the queue that ``key`` started
    (a run's time limit counts from then, not from a pool's start-up)."""
    if _STARTED is not None:
        try:
            _STARTED.put(key)
        except Exception:  # noqa: BLE001 - the limit then counts from submission
            pass
    return execute(*args)


# ---------------------------------------------------------------- the CSV
def read_rows(path: str | os.PathLike) -> tuple[list[str], list[dict]]:
    """(columns, rows) of an existing sweep CSV (values as text); ([], []) if none."""
    path = Path(path)
    if not path.exists() or path.stat().st_size == 0:
        return [], []
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            columns = list(reader.fieldnames or [])
            rows = [dict(r) for r in reader]
    except (OSError, UnicodeDecodeError, csv.Error) as err:
        raise FrothError(f"cannot read the existing output '{path}': {err}") from None
    if "run_key" not in columns or "status" not in columns:
        raise FrothError(
            f"'{path}' exists and is not a froth sweep file (no run_key/status columns)",
            hint="choose another --out, or move that file away",
        )
    return columns, rows


def write_rows(path: str | os.PathLike, columns: list[str], rows: list[dict]) -> None:
    """Write the CSV atomically (``froth.fileio``: a temporary beside it, renamed over it
    when whole; its mode kept, a symlink written through)."""
    with fileio.atomic_open(path, newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, restval="", extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if v is None else v) for k, v in row.items()})


def parse_cell(text: str) -> object:
    """A CSV cell back to a value: '' -> None, integers, floats, else the text."""
    if text == "" or text is None:
        return None
    if re.fullmatch(r"[+-]?\d+", text):
        return int(text)
    try:
        return float(text)
    except ValueError:
        return text


class _Table:
    """The rows of the output: those already there (kept), and this sweep's."""

    def __init__(self, path: Path, runs: list[Run], names: list[str]):
        self.path = path
        self.runs = runs
        self.old_columns, old_rows = read_rows(path)
        self.by_key: dict[str, dict] = {}
        self.others: list[dict] = []  # rows of runs not in this grid: kept, in file order
        keys = {r.key for r in runs}
        for row in old_rows:
            if row.get("run_key") in keys:
                self.by_key[row["run_key"]] = row
            else:
                self.others.append(row)
        self.names = names
        self.measured: dict[str, None] = {}  # measured columns in first-appearance order

    def done_ok(self, run: Run) -> bool:
        row = self.by_key.get(run.key)
        return row is not None and row.get("status") == "ok"

    def put(self, run: Run, result: dict) -> dict:
        row: dict[str, object] = dict(run.settings)
        row["seed"] = run.seed
        for k, v in result.get("measured", {}).items():
            self.measured.setdefault(k, None)
            row[k] = v
        row["wall_time"] = result.get("wall_time")
        row["status"] = result["status"]
        row["message"] = result.get("message", "")
        row["run_key"] = run.key
        self.by_key[run.key] = row
        return row

    def columns(self) -> list[str]:
        head = [*self.names, "seed"]
        cols = dict.fromkeys(head)
        for c in self.old_columns:
            if c not in TAIL:
                cols.setdefault(c, None)
        for c in self.measured:
            cols.setdefault(c, None)
        for row in self.by_key.values():  # rows read back bring their own columns
            for c in row:
                if c not in TAIL:
                    cols.setdefault(c, None)
        return [*cols, *TAIL]

    def write(self) -> None:
        mine = [self.by_key[r.key] for r in self.runs if r.key in self.by_key]
        write_rows(self.path, self.columns(), [*self.others, *mine])

    def returned(self) -> list[dict]:
        """This grid's rows, in grid order, as values (cells read back are parsed)."""
        out = []
        for run in self.runs:
            row = self.by_key.get(run.key)
            if row is None:
                continue
            value = {
                k: (parse_cell(v) if isinstance(v, str) and k not in ("status", "message") else v)
                for k, v in row.items()
                if not (isinstance(v, str) and v == "" and k not in ("message",))
            }
            value.update(run.values)
            value["seed"] = run.seed
            value["run_key"] = run.key
            value.setdefault("message", "")
            out.append(value)
        return out


# ---------------------------------------------------------------- executors
def _mp_context():
    methods = multiprocessing.get_all_start_methods()
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["froth.sweep", "froth.interp.session"])
        return ctx
    return multiprocessing.get_context("spawn")


def local_workers() -> int:
    """Every core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


class _Backend:
    """Where runs go: a local process pool (recreated if a worker dies, plus one-worker
    pools to find which run killed its worker) or a dask.distributed executor."""

    def __init__(self, workers: int | None, scheduler, runs: int):
        self.client = None
        self.own_client = False
        self.executor = None  # the dask executor, or the shared local pool
        self.ctx = None
        self.started = None  # local: the queue on which workers report starts
        if scheduler is not None:
            try:
                from distributed import Client
            except ImportError:
                raise FrothError(
                    "--scheduler needs dask.distributed",
                    hint="pip install 'froth[sweep]'",
                ) from None
            if isinstance(scheduler, str):
                try:
                    self.client = Client(scheduler, timeout=20)
                except OSError as err:
                    raise FrothError(f"cannot reach the scheduler at {scheduler}: {err}") from None
                self.own_client = True
            else:
                self.client = scheduler
            self.executor = self.client.get_executor(pure=False)
            threads = sum(self.client.nthreads().values()) if self.client.nthreads() else 0
            self.slots = int(workers) if workers else max(1, threads)
            self.where = f"dask scheduler {self.client.scheduler.address} ({threads} threads)"
        else:
            self.ctx = _mp_context()
            # a SimpleQueue writes synchronously: no feeder thread in the worker holding
            # the pipe's lock when a run kills its worker
            self.started = self.ctx.SimpleQueue()
            self.slots = min(int(workers) if workers else local_workers(), max(runs, 1))
            self.where = f"{self.slots} local worker{'s' if self.slots != 1 else ''}"
        if workers is not None and int(workers) < 1:
            raise FrothError(f"--workers must be at least 1, not {workers}")

    @property
    def local(self) -> bool:
        return self.client is None

    def shared(self) -> cf.Executor:
        if self.executor is None:
            self.executor = self._pool(self.slots)
        return self.executor

    def private(self) -> cf.Executor:
        return self._pool(1)

    def _pool(self, n: int) -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(
            max_workers=n,
            mp_context=self.ctx,
            initializer=_worker_init,
            initargs=(self.started, os.getpid()),
        )

    def started_keys(self) -> list[str]:
        """Keys of the runs local workers began since the last call."""
        keys = []
        try:
            while self.started is not None and not self.started.empty():
                keys.append(self.started.get())
        except (OSError, EOFError, ValueError):
            pass
        return keys

    def drop_shared(self, executor) -> None:
        if executor is self.executor:
            self.executor = None
        _kill_pool(executor)

    def close(self) -> None:
        if self.local:
            if self.executor is not None:
                self.executor.shutdown(wait=True, cancel_futures=True)
            if self.started is not None:
                self.started.close()
        else:
            self.executor.shutdown(wait=False)
            if self.own_client:
                self.client.close()


def _kill_pool(executor) -> None:
    """Stop a local pool now: kill its processes (a hung run cannot be asked to stop)."""
    procs = list((getattr(executor, "_processes", None) or {}).values())
    for p in procs:
        try:
            p.kill()
        except Exception:  # noqa: BLE001
            pass
    try:
        executor.shutdown(wait=False, cancel_futures=True)
    except Exception:  # noqa: BLE001
        pass


@dataclass
class _Flight:
    run: Run
    executor: cf.Executor
    isolated: bool
    started: float  # submitted, then (local) when its worker began it
    running: bool = False  # known to have begun (dask: from submission)


# ---------------------------------------------------------------- the sweep
def run_sweep(
    template: str | os.PathLike,
    grid: dict[str, list],
    seeds: Sequence[int],
    out: str | os.PathLike,
    workers: int | None = None,
    scheduler=None,
    timeout: float | None = None,
    progress: bool = True,
    pre_run: Callable[[dict, int], None] | None = None,
) -> list[dict]:
    """Run a template over grid x seeds; write ``out`` (CSV); return this grid's rows.

    template: a path or script text with ``{NAME}`` placeholders (and ``{seed}``).
    grid: ``{NAME: [values]}``; seeds: integers. out: the CSV (rewritten atomically after
    every run; runs already there with status ok are skipped). workers: local processes
    (default every core), or the number of runs in flight on a cluster. scheduler: a
    dask.distributed ``Client`` or scheduler address (runs go there instead). timeout:
    seconds per run (stopped at a safe point; a worker silent for 2x timeout + 10 s is
    killed). progress: a tqdm bar on stderr. pre_run: a picklable ``f(settings, seed)``
    called in the worker before each run.

    Each returned row: the settings (as given), ``seed``, the measured ``command.key``
    values, ``wall_time``, ``status`` (``ok``/``failed``), ``message``, ``run_key``.
    """
    text, name, directory = load_template(template)
    runs = plan(text, grid, seeds)
    if timeout is not None and not float(timeout) > 0:
        raise FrothError(f"a timeout is a positive number of seconds, not {timeout}")
    out = Path(out)
    if not out.parent.exists() and str(out.parent):
        raise FrothError(f"the output directory '{out.parent}' does not exist")
    with fileio.locked(out, "another froth sweep"):  # read, run and write under one lock
        return _run_locked(
            out, runs, text, name, directory, grid, workers, scheduler, timeout, progress, pre_run
        )


def _run_locked(
    out, runs, text, name, directory, grid, workers, scheduler, timeout, progress, pre_run
) -> list[dict]:
    table = _Table(out, runs, [str(n) for n in grid])
    todo = [r for r in runs if not table.done_ok(r)]
    skipped = len(runs) - len(todo)
    note = _notifier(progress)
    if not todo:
        note(f"sweep: all {len(runs)} runs already ok in {out}; nothing to run")
        return table.returned()
    backend = _Backend(workers, scheduler, len(todo))
    note(
        f"sweep: {len(runs)} runs"
        + (f" ({skipped} already ok in {out}, skipped)" if skipped else "")
        + f"; running {len(todo)} on {backend.where}"
    )
    bar = _bar(len(todo), progress)
    counts = {"ok": 0, "failed": 0}

    def finish(run: Run, result: dict) -> None:
        table.put(run, result)
        table.write()
        counts[result["status"]] += 1
        if bar is not None:
            bar.update(1)
            bar.set_postfix(
                done=counts["ok"], failed=counts["failed"], left=bar.total - bar.n, refresh=True
            )
        if result["status"] != "ok" and progress:
            first = (result.get("message") or "").splitlines()[:1]
            _write(bar, f"sweep: run {_label(run)} failed: {first[0] if first else ''}")

    def task(run: Run):
        args = (run.script, name, directory, timeout, pre_run, run.settings, run.seed)
        return (_pool_execute, run.key, *args) if backend.local else (execute, *args)

    queue: collections.deque[tuple[Run, bool]] = collections.deque((r, False) for r in todo)
    flights: dict[cf.Future, _Flight] = {}
    hard = None if timeout is None else 2 * float(timeout) + HARD_GRACE
    try:
        while queue or flights:
            while queue and len(flights) < backend.slots:
                run, isolated = queue.popleft()
                executor = backend.private() if isolated else backend.shared()
                try:
                    fut = executor.submit(*task(run))
                except cf.process.BrokenProcessPool:  # died between checks: a new pool
                    backend.drop_shared(executor)
                    queue.appendleft((run, isolated))
                    continue
                flights[fut] = _Flight(
                    run, executor, isolated, time.monotonic(), running=not backend.local
                )
            done, _ = cf.wait(list(flights), timeout=POLL, return_when=cf.FIRST_COMPLETED)
            began = set(backend.started_keys())
            for flight in flights.values():
                if flight.run.key in began and not flight.running:
                    flight.running, flight.started = True, time.monotonic()
            for fut in done:
                flight = flights.pop(fut, None)
                if flight is None:  # already handled with its broken pool
                    continue
                try:
                    result = fut.result()
                except cf.process.BrokenProcessPool as err:
                    _broken(flight, err, flights, queue, backend, finish)
                    continue
                except cf.CancelledError:
                    result = _failed(flight, "cancelled")
                except Exception as err:  # noqa: BLE001 - e.g. dask's KilledWorker
                    result = _failed(flight, f"{type(err).__name__}: {err}")
                if flight.isolated:
                    flight.executor.shutdown(wait=False)
                finish(flight.run, result)
            if hard is not None:
                now = time.monotonic()
                for fut, flight in list(flights.items()):
                    if fut in flights and flight.running and now - flight.started > hard:
                        _hung(fut, flight, hard, flights, queue, backend, finish)
    except BaseException:
        for fut, flight in flights.items():
            fut.cancel()
            if backend.local:
                _kill_pool(flight.executor)
        raise
    finally:
        if bar is not None:
            bar.close()
        backend.close()
    note(
        f"sweep: {counts['ok']} ok, {counts['failed']} failed"
        + (f", {skipped} skipped" if skipped else "")
        + f"; wrote {out}"
    )
    return table.returned()


def _failed(flight: _Flight, message: str) -> dict:
    return {
        "measured": {},
        "wall_time": time.monotonic() - flight.started,
        "status": "failed",
        "message": message,
    }


def _broken(flight, err, flights, queue, backend, finish) -> None:
    """A local worker died. Alone on its pool, its run is the culprit; otherwise every run
    in flight on that pool is retried, each in its own one-worker pool."""
    died = f"worker process died while running this ({type(err).__name__}: {err})"
    if flight.isolated:
        finish(flight.run, _failed(flight, died))
        return
    victims = [flight]
    for fut, other in list(flights.items()):
        if other.executor is flight.executor:
            del flights[fut]
            if fut.done() and not fut.cancelled() and fut.exception() is None:
                finish(other.run, fut.result())  # finished just before the pool broke
            else:
                victims.append(other)
    backend.drop_shared(flight.executor)
    if len(victims) == 1:
        finish(flight.run, _failed(flight, died))
        return
    for v in reversed(victims):
        queue.appendleft((v.run, True))


def _hung(fut, flight, hard, flights, queue, backend, finish) -> None:
    """A run gave no answer within the hard limit: record it failed and stop its worker
    (local: kill the pool and rerun the other runs in flight there; dask: cancel)."""
    del flights[fut]
    finish(
        flight.run,
        _failed(flight, f"timed out: no answer within {hard:g} s; its worker was stopped"),
    )
    if not backend.local:
        fut.cancel()
        return
    innocent = []
    for f, other in list(flights.items()):
        if other.executor is flight.executor:
            del flights[f]
            innocent.append(other)
    if flight.isolated:
        _kill_pool(flight.executor)
    else:
        backend.drop_shared(flight.executor)
    for v in reversed(innocent):
        queue.appendleft((v.run, v.isolated))


def _label(run: Run) -> str:
    return ", ".join([*(f"{k}={v}" for k, v in run.settings.items()), f"seed={run.seed}"])


def _notifier(progress: bool):
    def note(text: str) -> None:
        if progress:
            print(text, file=sys.stderr, flush=True)

    return note


def _bar(total: int, progress: bool):
    if not progress:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    bar = tqdm(total=total, file=sys.stderr, unit="run", desc="sweep", dynamic_ncols=True)
    bar.set_postfix(done=0, failed=0, left=total)
    return bar


def _write(bar, text: str) -> None:
    if bar is not None:
        bar.write(text, file=sys.stderr)
    else:
        print(text, file=sys.stderr, flush=True)


# ---------------------------------------------------------------- the command line
def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="froth sweep",
        description="Run a .froth template over a grid of settings x seeds; one CSV row per run.",
        epilog="Placeholders are {NAME} (no spaces inside the braces) and {seed}. "
        "See docs/sweep.md.",
    )
    p.add_argument("template", help="the .froth template")
    p.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="NAME=v1,v2,...",
        help="values of the placeholder {NAME} (repeatable; the grid is their product)",
    )
    p.add_argument(
        "--seeds",
        default="0",
        metavar="S1,S2,...",
        help="seeds for {seed}: a comma list, ranges A-B allowed (default 0)",
    )
    p.add_argument("--out", required=True, metavar="FILE.csv", help="the results CSV")
    p.add_argument(
        "--workers", type=int, default=None, metavar="N", help="local processes (default: all)"
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on a dask.distributed cluster at this scheduler address",
    )
    p.add_argument(
        "--timeout", type=float, default=None, metavar="S", help="seconds per run at most"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar or notes")
    p.add_argument("--debug", action="store_true", help="show Python tracebacks")
    return p


def parse_grid(items: list[str]) -> dict[str, list[str]]:
    grid: dict[str, list[str]] = {}
    for item in items:
        name, eq, values = item.partition("=")
        name = name.strip()
        if not eq or not name:
            raise FrothError(f"--grid takes NAME=v1,v2,..., not '{item}'")
        if name in grid:
            raise FrothError(f"--grid {name} given twice")
        vals = [v.strip() for v in values.split(",")]
        if not values.strip() or any(not v for v in vals):
            raise FrothError(f"--grid {name}: empty value in '{values}'")
        grid[name] = vals
    return grid


def parse_seeds(text: str) -> list[int]:
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)\s*-\s*(\d+)", part)
        if m:
            a, b = int(m.group(1)), int(m.group(2))
            if b < a:
                raise FrothError(f"--seeds: empty range '{part}'")
            seeds.extend(range(a, b + 1))
        elif re.fullmatch(r"[+-]?\d+", part):
            seeds.append(int(part))
        else:
            raise FrothError(f"--seeds takes integers and ranges A-B, not '{part}'")
    return seeds


def main(argv: list[str] | None = None) -> int:
    """``froth sweep ...``: 0 when every run is ok, 1 for a user error (a bad command line
    too) or failed runs, 2 for an internal error, 130 when interrupted (SIGINT), 143 when
    terminated (SIGTERM; the workers are ended either way)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exit_:  # argparse: 0 after --help, 2 for a bad command line
        code = exit_.code if isinstance(exit_.code, int) else (0 if exit_.code is None else 1)
        return EXIT_USER if code == 2 else code
    if not args.debug:  # the workers and multiprocessing's helpers too: no Python warnings
        os.environ["PYTHONWARNINGS"] = "ignore"
    caught: list[int] = []

    def on_term(signum, frame):  # SIGTERM stops the sweep as Ctrl-C does: workers ended
        caught.append(signum)
        raise KeyboardInterrupt

    try:
        old_term = signal.signal(signal.SIGTERM, on_term)
    except ValueError:  # not the main thread
        old_term = None
    try:
        return _main(args, caught)
    finally:
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)


def _main(args, caught: list[int]) -> int:
    try:
        rows = run_sweep(
            Path(args.template),
            parse_grid(args.grid),
            parse_seeds(args.seeds),
            args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            timeout=args.timeout,
            progress=not args.no_progress,
        )
    except FrothError as err:
        print(str(err), file=sys.stderr)
        return EXIT_USER
    except KeyboardInterrupt:
        how = "terminated (SIGTERM)" if caught else "interrupted"
        print(f"froth sweep: {how}; finished runs are in {args.out}", file=sys.stderr)
        return EXIT_TERMINATED if caught else EXIT_INTERRUPTED
    except Exception as err:  # noqa: BLE001 - no traceback reaches the user without --debug
        if args.debug:
            import traceback

            traceback.print_exc()
        print(f"froth sweep: internal error: {type(err).__name__}: {err}", file=sys.stderr)
        return EXIT_INTERNAL
    failed = sum(1 for r in rows if r.get("status") != "ok")
    return EXIT_USER if failed else EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
