"""``run_sweep``: plan the runs, skip those already ok, run the rest, write the CSV as they end."""

from __future__ import annotations

import collections
import concurrent.futures as cf
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from froth import fileio
from froth.errors import FrothError
from froth.sweep import backends
from froth.sweep.backends import POLL, _Backend, _broken, _failed, _Flight, _hung, _kill_pool
from froth.sweep.plan import Run, legacy_placeholders, load_template, plan
from froth.sweep.table import _Table
from froth.sweep.worker import _pool_execute, execute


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
    runs = plan(text, grid, seeds, name)
    legacy = legacy_placeholders(text, [str(n) for n in grid])
    if legacy and progress:
        shown = ", ".join(f"{{{n}}}" for n in legacy)
        print(
            f"note: {name}: the placeholders {shown} are deprecated and still filled in; grid "
            "values are now the run's settings and variables: drop `set NAME {NAME}` lines "
            "and write the name itself (`voronoi 64 seed seed`, `shear 1 rate rate`); "
            "see docs/sweep.md",
            file=sys.stderr,
            flush=True,
        )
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
        args = (run.script, name, directory, timeout, pre_run, run.settings, run.seed, run.inputs)
        return (_pool_execute, run.key, *args) if backend.local else (execute, *args)

    queue: collections.deque[tuple[Run, bool]] = collections.deque((r, False) for r in todo)
    flights: dict[cf.Future, _Flight] = {}
    hard = None if timeout is None else 2 * float(timeout) + backends.HARD_GRACE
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
        from tqdm import tqdm  # only a sweep with a progress bar needs it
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
