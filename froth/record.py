"""Time series of a run: kept in memory for analysis, and optionally streamed to a CSV file.

The kernel calls ``recorder.row(values)`` every ``record_every`` steps of relax, shear and
oscillate with the keys of ``COLUMNS`` (missing keys are recorded as NaN). Rows always go to
an in-memory series (``series()`` gives numpy arrays); while a CSV is open (``record
"file.csv"``) each row is also written as one complete line with one system call, so a crash
never leaves a half-written row (``froth.fileio.LineStream``: an existing file is replaced only
when the first new row is complete; ``append=True`` continues a file with the same columns; a
failed write truncates back to the last whole row and raises a FrothError naming the file).
"""

from __future__ import annotations

import math
import os

import numpy as np

from froth.fileio import LineStream

# The record columns of docs/contract.md, in order.
COLUMNS: tuple[str, ...] = (
    "t",
    "strain",
    "sxy",
    "sxy_uniform",
    "sxx",
    "syy",
    "gamma_av",
    "t1",
    "energy",
    "area_error",
)


def _number(v: object) -> float:
    try:
        return float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return math.nan


class Recorder:
    """Collects rows of ``COLUMNS``; ``open(path)`` also streams them to a CSV."""

    def __init__(self) -> None:
        self._rows: list[tuple[float, ...]] = []
        self._file: LineStream | None = None
        self.path: str | None = None
        self.rows_written = 0
        self.notes: list[str] = []  # what opening the last CSV did (a partial row dropped)

    # ---------------------------------------------------------------- memory
    def new_series(self) -> None:
        """Start a fresh in-memory series (the CSV, if open, carries on)."""
        self._rows = []

    def row(self, values: dict) -> None:
        """Record one sample; ``values`` maps column names to numbers."""
        row = tuple(_number(values.get(k, math.nan)) for k in COLUMNS)
        self._rows.append(row)
        if self._file is not None:
            line = ",".join(repr(v) if not math.isnan(v) else "nan" for v in row) + "\n"
            try:
                self._file.write_line(line)
            finally:
                if self._file.closed:  # the write failed: the stream gave up the file
                    self._file = None
            self.rows_written += 1

    def __len__(self) -> int:
        return len(self._rows)

    def series(self) -> dict[str, np.ndarray]:
        """The current series as ``{column: (N,) float array}``."""
        data = np.array(self._rows, dtype=float).reshape(len(self._rows), len(COLUMNS))
        return {k: data[:, i].copy() for i, k in enumerate(COLUMNS)}

    # ---------------------------------------------------------------- CSV
    @property
    def active(self) -> bool:
        return self._file is not None

    def open(self, path: str | os.PathLike, append: bool = False) -> None:
        """Start writing rows to a CSV at ``path`` (header first); closes any previous one.

        A new CSV replaces an existing file only when its first row is written. ``append``
        continues an existing file whose header is ``COLUMNS`` (FrothError if it differs)."""
        self.close()
        stream = LineStream(path, ",".join(COLUMNS), append=append)
        self._file = stream
        self.notes = list(stream.notes)
        self.path = os.fspath(path)
        self.rows_written = 0

    def close(self) -> None:
        """Stop writing the CSV (the in-memory series is kept)."""
        if self._file is not None:
            stream, self._file = self._file, None
            stream.close()

    def __del__(self) -> None:  # pragma: no cover - best effort at interpreter exit
        try:
            self.close()
        except Exception:
            pass
