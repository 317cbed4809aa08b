"""The sweep's CSV: read back, written atomically after every run, rows already ok skipped."""

from __future__ import annotations

import csv
import os
import re
from pathlib import Path

from froth import fileio
from froth.errors import FrothError
from froth.sweep.plan import Run

TAIL = ("wall_time", "status", "message", "run_key")  # the last columns of every row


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
