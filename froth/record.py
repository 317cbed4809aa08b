"""Time series of a run: kept in memory for analysis, and optionally streamed to a CSV file.

The kernel calls ``recorder.row(values)`` every ``record_every`` steps of relax, shear and
oscillate with the keys of ``COLUMNS`` (missing keys are recorded as NaN). Rows always go to
an in-memory series (88 bytes a row, at most ``MAX_MEMORY_ROWS``: past that it is thinned to
every second row, so memory stays bounded however long a run is; the CSV keeps every row) (``series()`` gives numpy arrays); while a CSV is open (``record
"file.csv"``) each row is also written as one complete line with one system call, so a crash
never leaves a half-written row (``froth.fileio.LineStream``: an existing file is replaced only
when the first new row is complete; ``append=True`` continues a file with the same columns; a
failed write truncates back to the last whole row and raises a FrothError naming the file).
"""

from __future__ import annotations

import hashlib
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
    "t2",  # T2s since the foam was made or loaded (after the kernel's columns: it is Python's)
)


CHUNK = 4096  # rows per block of the in-memory series (88 bytes a row)
MAX_MEMORY_ROWS = 2_000_000  # rows kept in memory (160 MB); past this every second is dropped


def _number(v: object) -> float:
    try:
        return float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return math.nan


class Recorder:
    """Collects rows of ``COLUMNS``; ``open(path)`` also streams them to a CSV."""

    def __init__(self) -> None:
        self._blocks: list[np.ndarray] = []  # full (CHUNK, ncols) blocks
        self._block = np.empty((CHUNK, len(COLUMNS)))
        self._fill = 0  # rows used in ``_block``
        self._stride = 1  # keep every ``_stride``-th row in memory (1 until thinned)
        self._seen = 0  # rows offered since the series started
        self.thinned = False  # the in-memory series was thinned to stay under MAX_MEMORY_ROWS
        self._file: LineStream | None = None
        self.path: str | None = None
        self.rows_written = 0
        self.notes: list[str] = []  # what opening the last CSV did (a partial row dropped)
        self._sha = hashlib.sha256()  # of the CSV's bytes so far (a checkpoint keeps it)
        # columns the CSV has after COLUMNS (``record ... columns``): their names, and what
        # gives their values at a row's time (``extra_at(t)`` -> floats; CSV only)
        self.extra: tuple[str, ...] = ()
        self.extra_at = None

    # ---------------------------------------------------------------- memory
    def new_series(self) -> None:
        """Start a fresh in-memory series (the CSV, if open, carries on)."""
        self._blocks = []
        self._fill = 0
        self._stride = 1
        self._seen = 0
        self.thinned = False

    def _keep_block(self, rows: np.ndarray) -> None:
        """Add rows to the in-memory series, in blocks of CHUNK rows: of the rows offered, every
        ``_stride``-th is kept; when a kept row takes the series past MAX_MEMORY_ROWS every
        second row is dropped (and from then on only every second one kept), so a run of any
        length holds at most MAX_MEMORY_ROWS rows, over its whole span."""
        n, i = len(rows), 0
        while i < n:
            first = i + (-self._seen) % self._stride  # (the next row whose offer is kept)
            if first >= n:
                break
            room = MAX_MEMORY_ROWS + 1 - len(self)  # (the room-th kept row thins the series)
            kept = rows[first : n : self._stride][:room]
            self._append(kept)
            if len(kept) < room:
                break
            last = first + (len(kept) - 1) * self._stride
            self._seen += last + 1 - i
            i = last + 1
            self._thin()
        self._seen += n - i

    def _append(self, rows: np.ndarray) -> None:
        """Copy rows into the blocks of the in-memory series."""
        k = 0
        while k < len(rows):
            take = min(CHUNK - self._fill, len(rows) - k)
            self._block[self._fill : self._fill + take] = rows[k : k + take]
            self._fill += take
            k += take
            if self._fill == CHUNK:
                self._blocks.append(self._block)
                self._block = np.empty((CHUNK, len(COLUMNS)))
                self._fill = 0

    def _thin(self) -> None:
        """Every second row dropped, and from then on only every second one kept."""
        self._set_data(self._data()[::2])
        self._stride *= 2
        self.thinned = True

    def _set_data(self, data: np.ndarray) -> None:
        """The in-memory series made ``data`` (rows of COLUMNS), in fresh blocks."""
        self._blocks = []
        self._block = np.empty((CHUNK, len(COLUMNS)))
        self._fill = 0
        self._append(data)

    def _data(self) -> np.ndarray:
        return np.concatenate([*self._blocks, self._block[: self._fill]], axis=0)

    def row(self, values: dict) -> None:
        """Record one sample; ``values`` maps column names to numbers."""
        self.row_values([_number(values.get(k, math.nan)) for k in COLUMNS])

    def row_values(self, values) -> None:
        """Record one sample given as floats in ``COLUMNS`` order (the kernels' rows)."""
        self.row_block(np.asarray(values, dtype=float).reshape(1, -1))

    def row_block(self, rows: np.ndarray) -> None:
        """Record rows ((n, len(COLUMNS)) floats) in turn: into the in-memory series
        (``_keep_block``) and, while a CSV is open, each a line of it (where a write fails, the
        series holds the rows up to the one that failed)."""
        if rows.ndim != 2 or rows.shape[1] != len(COLUMNS):  # (before anything is written)
            raise ValueError(f"record rows need {len(COLUMNS)} columns, not shape {rows.shape}")
        if self._file is None:
            self._keep_block(rows)
            return
        for k, row in enumerate(rows.tolist()):
            try:
                self._write(tuple(row))
            except BaseException:
                self._keep_block(rows[: k + 1])
                raise
        self._keep_block(rows)

    def _write(self, row: tuple) -> None:
        """One row to the CSV, a line."""
        if self.extra:
            row = (*row, *(_number(v) for v in self.extra_at(row[0])))
        line = ",".join(repr(v) if not math.isnan(v) else "nan" for v in row) + "\n"
        try:
            self._file.write_line(line)
        finally:
            if self._file.closed:  # the write failed: the stream gave up the file
                self._file = None
        self._sha.update(line.encode("utf-8"))
        self.rows_written += 1

    def __len__(self) -> int:
        return len(self._blocks) * CHUNK + self._fill

    def series(self) -> dict[str, np.ndarray]:
        """The current series as ``{column: (N,) float array}``."""
        data = self._data()
        return {k: data[:, i].copy() for i, k in enumerate(COLUMNS)}

    # ---------------------------------------------------------------- CSV
    @property
    def active(self) -> bool:
        return self._file is not None

    def open(self, path: str | os.PathLike, append: bool = False, extra=(), extra_at=None) -> None:
        """Start writing rows to a CSV at ``path`` (header first); closes any previous one.

        A new CSV replaces an existing file only when its first row is written. ``append``
        continues an existing file whose header is ``COLUMNS`` (FrothError if it differs).
        ``extra`` names columns after COLUMNS, ``extra_at(t)`` their values at time t."""
        self.close()
        stream = LineStream(path, ",".join((*COLUMNS, *extra)), append=append)
        self.extra, self.extra_at = tuple(extra), extra_at
        self._file = stream
        self.notes = list(stream.notes)
        self.path = os.fspath(path)
        self.rows_written = 0
        self._sha = hashlib.sha256()
        if stream._tmp is None and stream._regular and append:  # continuing a file
            with open(stream.target, "rb") as f:
                self._sha.update(f.read(stream._good))
        else:
            self._sha.update((stream.header + "\n").encode("utf-8"))

    # ---------------------------------------------------------------- checkpoints
    def memory_state(self) -> dict:
        """The in-memory series and its thinning (froth.interp.checkpoint)."""
        return {
            "data": self._data(),
            "stride": self._stride,
            "seen": self._seen,
            "thinned": self.thinned,
        }

    def restore_memory(self, state: dict) -> None:
        self._set_data(np.asarray(state["data"], dtype=float).reshape(-1, len(COLUMNS)))
        self._stride, self._seen = int(state["stride"]), int(state["seen"])
        self.thinned = bool(state["thinned"])

    def csv_state(self) -> dict | None:
        """Where the CSV being recorded is: its path, bytes and rows so far, their SHA-256,
        and whether it is in place yet (a new CSV replaces the old at its first row)."""
        stream = self._file
        if stream is None:
            return None
        return {
            "path": self.path,
            "target": stream.target,
            "size": stream._good,
            "rows": self.rows_written,
            "sha256": self._sha.hexdigest(),
            "placed": stream._tmp is None,
            "regular": stream._regular,
            "extra": list(self.extra),  # (the wall columns: froth.interp.wall_columns)
        }

    def close(self) -> None:
        """Stop writing the CSV (the in-memory series is kept)."""
        if self._file is not None:
            stream, self._file = self._file, None
            stream.close()
        self.extra, self.extra_at = (), None

    def __del__(self) -> None:  # pragma: no cover - best effort at interpreter exit
        try:
            self.close()
        except Exception:
            pass
