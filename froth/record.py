"""Time series of a run: kept in memory for analysis, and optionally streamed to a CSV file.

The kernel calls ``recorder.row(values)`` every ``record_every`` steps of relax, shear and
oscillate with the keys of ``COLUMNS`` (missing keys are recorded as NaN). Rows always go to
an in-memory series (``series()`` gives numpy arrays); while a CSV is open (``record
"file.csv"``) each row is also written as one complete line and flushed, so a crash never
leaves a half-written row.
"""

from __future__ import annotations

import math
import os

import numpy as np

from froth.errors import FrothError

# SPEC.md's CSV columns, in order.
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
        self._file = None
        self.path: str | None = None
        self.rows_written = 0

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
            self._file.write(line)
            self._file.flush()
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

    def open(self, path: str | os.PathLike) -> None:
        """Start writing rows to a CSV at ``path`` (header first); closes any previous one."""
        self.close()
        try:
            f = open(path, "w", encoding="utf-8", newline="")  # noqa: SIM115 - kept open
        except OSError as err:
            raise FrothError(f"cannot write {os.fspath(path)}: {err.strerror}") from None
        f.write(",".join(COLUMNS) + "\n")
        f.flush()
        self._file = f
        self.path = os.fspath(path)
        self.rows_written = 0

    def close(self) -> None:
        """Stop writing the CSV (the in-memory series is kept)."""
        if self._file is not None:
            try:
                self._file.close()
            finally:
                self._file = None

    def __del__(self) -> None:  # pragma: no cover - best effort at interpreter exit
        try:
            self.close()
        except Exception:
            pass
