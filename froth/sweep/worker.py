"""One run in a worker process: a fresh Session runs the script; its results flattened to a row."""

from __future__ import annotations

import io
import os
import threading
import time
import warnings
from collections.abc import Callable, Sequence

from froth import jsonio
from froth.errors import FrothError, FrothInterrupted
from froth.interp.session import Session

WATCH = 0.5  # seconds between a worker's checks that its sweep is still there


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
    inputs: Sequence[tuple[str, str, object]] = (),
) -> dict:
    """Run one script in a fresh Session (in whichever process calls it).

    Returns ``{"measured": flat results, "wall_time", "status", "message"}``; never raises
    for a failing script (a FrothError's text, or ``Type: message``, is the message). The
    results produced before a failure are kept. ``timeout`` stops the script at the next
    safe point after that many seconds. ``pre_run(settings, seed)``, if given, is called
    first (per-run setup; the tests use it to kill the worker). ``inputs`` are the run's
    grid values, ``(kind, name, value)``, given to the Session before the script runs as
    ``froth run`` gives ``--set`` (kind ``set``) and ``--var`` (kind ``var``).
    """
    t0 = time.perf_counter()
    session = Session(out=io.StringIO(), err=io.StringIO())
    session.settings.set("progress", False)  # the kernel's bars would garble the sweep's
    session.settings.set("threads", 1)  # (the pool's processes share the cores: one each)
    timer = None
    status, message = "ok", ""
    try:
        if pre_run is not None:
            pre_run(dict(settings or {}), int(seed))
        for kind, key, value in inputs:
            _give(session, kind, key, value)
        if timeout is not None:
            timer = threading.Timer(float(timeout), session.interrupt.set)
            timer.daemon = True
            timer.start()
        if name != "<template>":
            session.protect(name)  # the template is an input: no run may overwrite it
        session.run(script, name, directory=directory)  # (clears the interrupt first)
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


def _give(session: Session, kind: str, name: str, value: object) -> None:
    """One grid value to the Session: a setting, or a script variable."""
    if kind == "var":
        session.variables[name] = float(value)  # type: ignore[arg-type]
        return
    try:
        session.settings.set(name, value)
    except FrothError as err:
        raise FrothError(f"--grid {name}={value}: {err.message}", hint=err.hint) from None


_STARTED = None  # in a local worker: the queue on which it says which run it starts


def _worker_init(started=None, owner: int | None = None) -> None:
    """Warm a fresh worker (imports, grammar, compiled kernels), so that the first run's
    wall time is like the others'. Failures here are not fatal: runs report them.
    ``started`` is a queue for ``_pool_execute`` to report the start of each run; the
    worker ends itself when the sweep process ``owner`` is gone."""
    global _STARTED
    _STARTED = started
    _die_with(owner)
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
