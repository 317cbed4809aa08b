"""Parameter sweeps: one template script, a grid of settings x seeds, one tidy CSV.

A template is an ordinary ``.froth`` script. Every point of the Cartesian product of the
grid values and the seeds is one run in a fresh ``froth.Session`` in a worker process: a
grid name that is a setting (``E_hat``) is set before the script runs, any other name and
``seed`` are script variables (as ``froth run --set``/``--var``); the script text is never
rewritten (the ``{NAME}`` placeholders of earlier versions still work, deprecated). One CSV
row per run collects the settings, the seed, every result of the script (the last result of
each command, keys ``command.key``, e.g. ``stress.sxy``), the run's wall time, its status
(``ok``/``failed``) and message.

    >>> from froth.sweep import run_sweep
    >>> rows = run_sweep("shear.froth", {"E_hat": [0.5, 1, 2]}, seeds=[1, 2], out="g.csv")

The CSV is rewritten atomically after every finished run, and a rerun skips the runs whose
key (sha256 of template text, settings and seed) is already there with status ``ok``. Runs
go to a local process pool (every core by default) or, with ``scheduler=``, to a
dask.distributed cluster through its concurrent.futures interface. See docs/sweep.md.

The command line is ``froth sweep TEMPLATE --grid NAME=v1,v2 --seeds 1,2 --out r.csv``
(``main(argv)``, from ``froth.sweep.cli``).

The modules, each one job: ``plan`` (the template, grid x seeds, run keys, the --grid and
--seeds specs), ``worker`` (one run in a fresh Session, its results flattened), ``table``
(the CSV and resuming), ``backends`` (the process pool or dask, dead and hung workers),
``runner`` (``run_sweep``), ``cli`` (``froth sweep``). This package sits above
``froth.interp`` (it drives Sessions); nothing in ``froth.interp`` imports it.
"""

from __future__ import annotations

from froth.sweep.backends import HARD_GRACE, POLL, local_workers
from froth.sweep.cli import (
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_TERMINATED,
    EXIT_USER,
    main,
)
from froth.sweep.plan import (
    IDENTIFIER,
    PLACEHOLDER,
    Run,
    fill,
    load_template,
    parse_grid,
    parse_seeds,
    placeholders,
    plan,
    run_key,
    value_text,
)
from froth.sweep.runner import run_sweep
from froth.sweep.table import TAIL, parse_cell, read_rows, write_rows
from froth.sweep.worker import WATCH, execute, flatten

__all__ = [
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "EXIT_TERMINATED",
    "EXIT_USER",
    "HARD_GRACE",
    "IDENTIFIER",
    "PLACEHOLDER",
    "POLL",
    "TAIL",
    "WATCH",
    "Run",
    "execute",
    "fill",
    "flatten",
    "load_template",
    "local_workers",
    "main",
    "parse_cell",
    "parse_grid",
    "parse_seeds",
    "placeholders",
    "plan",
    "read_rows",
    "run_key",
    "run_sweep",
    "value_text",
    "write_rows",
]
