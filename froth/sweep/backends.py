"""Where runs go: a local process pool (dead workers found, hung ones killed) or dask."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import time
from dataclasses import dataclass

from froth.errors import FrothError
from froth.sweep.plan import Run
from froth.sweep.worker import _worker_init

HARD_GRACE = 10.0  # seconds past 2 x timeout before a silent run's worker is killed
POLL = 0.5  # seconds between checks for hung runs


def _mp_context():
    methods = multiprocessing.get_all_start_methods()
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["froth.sweep.worker"])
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
                from distributed import Client  # optional (dask): only a cluster needs it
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
