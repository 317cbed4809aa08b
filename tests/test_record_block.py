"""The record's rows handed over as blocks (``Run._resample``, ``Run._put_rows``,
``Recorder.row_block``) give exactly what one row at a time gave: the same resampled rows, the
same in-memory series (its thinning too) and the same CSV bytes. The oracles are the one-row
loops and rules the blocks replaced, kept here as they were."""

from __future__ import annotations

import math

import numpy as np
import pytest

from froth import record
from froth.kernel.run import Run
from froth.kernel.run_state import ROW_KEYS
from froth.record import COLUMNS, Recorder

COL_T, COL_T1 = ROW_KEYS.index("t"), ROW_KEYS.index("t1")


def _resample_rows(raw, last_row, next_record, record_dt):
    """The per-row resampling ``Run._resample`` did before the blocks (its loop, verbatim but
    for where the rows go): the rows, the next target and the last row after it."""
    out_rows = []
    for r in raw:
        prev = last_row
        while next_record <= r[COL_T] + 1e-12 * max(1.0, abs(r[COL_T])):
            t = next_record
            if prev is None or r[COL_T] - prev[COL_T] <= 0.0 or t >= r[COL_T]:
                out = r.copy()
            else:
                a = (t - prev[COL_T]) / (r[COL_T] - prev[COL_T])
                out = prev + a * (r - prev)
                out[COL_T1] = prev[COL_T1]
            out[COL_T] = t
            out_rows.append(out.tolist())
            next_record += record_dt
        last_row = r.copy()
    return out_rows, next_record, last_row


class _Rows:
    """A recorder that takes blocks and keeps them as lists (what ``_put_rows`` hands over)."""

    def __init__(self):
        self.rows = []

    def row_block(self, block):
        self.rows.extend(block.tolist())


class _Foam:
    t2_log = ()


def _run_stub(record_dt, next_record, last_row):
    run = Run.__new__(Run)  # (only the recording's fields: _resample reads nothing else)
    run.recorder = _Rows()
    run.foam = _Foam()
    run._record_dt, run._next_record, run._last_row = record_dt, next_record, last_row
    run._check_interrupt = lambda: None
    return run


def _raw(rng, n, t0, steps):
    """n kernel rows from time t0: random values, times rising by the given steps."""
    raw = rng.normal(size=(n, len(ROW_KEYS)))
    raw[:, COL_T] = t0 + np.cumsum(steps)
    raw[:, COL_T1] = np.cumsum(rng.integers(0, 2, n))
    return raw


@pytest.mark.parametrize("case", range(6))
def test_the_resampled_block_is_the_per_row_loops_bit_for_bit(case):
    """Kernel rows at uneven steps (some shorter than the record spacing, some spanning many,
    two rows at one time, a first call with no last row and a later one with it) resampled
    by the block code and by the per-row loop: every row equal to the bit (assert_array_equal
    on the floats; the t column is a sum of record_dt one at a time in both), and the next
    target and last row handed on equal."""
    rng = np.random.default_rng(case)
    record_dt = [1e-3, 1e-4, 3.7e-3, 1e-3, 2e-2, 1e-3][case]
    steps = rng.choice([1e-5, 3e-4, 2e-3, 4e-2, 0.0], size=60)
    steps[0] = max(steps[0], 1e-6)
    raw1 = _raw(rng, 60, 0.0, steps)
    raw2 = _raw(rng, 40, raw1[-1, COL_T], rng.choice([1e-5, 2e-3, 3e-2], size=40))
    want, nxt, last = _resample_rows(raw1, None, 0.0, record_dt)
    want2, nxt2, last2 = _resample_rows(raw2, last, nxt, record_dt)
    run = _run_stub(record_dt, 0.0, None)
    run._resample(raw1)
    assert run._next_record == nxt
    np.testing.assert_array_equal(run._last_row, last)
    run._resample(raw2)
    got = np.asarray(run.recorder.rows)
    assert got.shape == (len(want) + len(want2), len(COLUMNS))
    np.testing.assert_array_equal(got[:, :-1], np.asarray(want + want2))
    assert run._next_record == nxt2
    np.testing.assert_array_equal(run._last_row, last2)


def test_the_resampling_batches_look_at_the_interrupt_between_them(monkeypatch):
    """A kernel row 25 record spacings past the last one, with batches of 10 rows: the rows
    come in three batches and the interrupt is looked at between them (twice), as the
    per-row loop looked every RESAMPLE_CHECK rows."""
    from froth.kernel import run as run_module

    monkeypatch.setattr(run_module, "RESAMPLE_CHECK", 10)
    raw = np.zeros((2, len(ROW_KEYS)))
    raw[:, COL_T] = [0.0, 25e-3]
    run = _run_stub(1e-3, 0.0, None)
    looks = []
    run._check_interrupt = lambda: looks.append(len(run.recorder.rows))
    run._resample(raw)
    assert len(run.recorder.rows) == 26  # t = 0 (the first row) and 1e-3 ... 25e-3
    assert looks == [10, 20]


def _kept_one_by_one(rows, limit):
    """The in-memory series the per-row ``Recorder._keep`` left (its rule, verbatim but for
    the blocks it stored the rows in): (data, stride, rows seen, thinned)."""
    data, stride, seen, thinned = [], 1, 0, False
    for row in rows.tolist():
        seen += 1
        if (seen - 1) % stride:
            continue
        data.append(row)
        if len(data) > limit:
            data = data[::2]
            stride *= 2
            thinned = True
    return np.asarray(data), stride, seen, thinned


def _csv_one_by_one(rows):
    """The CSV's lines the per-row ``Recorder.row_values`` wrote (its format, verbatim)."""
    return [
        ",".join(repr(v) if not math.isnan(v) else "nan" for v in row) + "\n"
        for row in rows.tolist()
    ]


@pytest.mark.parametrize("with_csv", [False, True])
def test_a_block_leaves_the_series_and_the_csv_as_its_rows_one_by_one(
    tmp_path, monkeypatch, with_csv
):
    """700 rows recorded in blocks of 1 to 90 rows (``row_block``; ``row_values`` is a block
    of one), with the series' blocks 16 rows long and its limit 100 rows (so it is thinned
    three times, in the middle of blocks): the same series (data, stride, rows seen, thinned)
    as the per-row rule keeps, and with a CSV the header and the per-row lines, byte for
    byte."""
    monkeypatch.setattr(record, "CHUNK", 16)
    monkeypatch.setattr(record, "MAX_MEMORY_ROWS", 100)
    rng = np.random.default_rng(7)
    rows = rng.normal(size=(700, len(COLUMNS)))
    rows[5, 3] = math.nan
    block = Recorder()
    if with_csv:
        block.open(tmp_path / "block.csv")
    block.row_values(rows[0].tolist())
    i = 1
    while i < len(rows):
        k = int(rng.integers(1, 91))
        block.row_block(rows[i : i + k])
        i += k
    data, stride, seen, thinned = _kept_one_by_one(rows, 100)
    got = block.memory_state()
    assert thinned and stride == 8  # (thinned three times)
    np.testing.assert_array_equal(got["data"], data)
    assert (got["stride"], got["seen"], got["thinned"]) == (stride, seen, thinned)
    if with_csv:
        block.close()
        want = ",".join(COLUMNS) + "\n" + "".join(_csv_one_by_one(rows))
        assert (tmp_path / "block.csv").read_text() == want
        assert block.rows_written == 700


def test_a_row_of_the_wrong_width_is_refused_before_anything_is_written(tmp_path):
    """A row of one column too few: a ValueError, and neither the series nor the CSV has it."""
    rec = Recorder()
    rec.open(tmp_path / "r.csv")
    with pytest.raises(ValueError, match="columns"):
        rec.row_values([1.0] * (len(COLUMNS) - 1))
    assert len(rec) == 0 and rec.rows_written == 0


def test_a_target_at_a_rows_reach_goes_to_that_row():
    """A kernel row just short of a target time, by exactly the 1e-12 slack (found bit by bit):
    the per-row loop gives that row the target (t <= its time + slack), so the block code must
    too, not the row after it (where the target would be interpolated instead of copied)."""
    record_dt = 1e-3
    target = 0.0 + record_dt + record_dt + record_dt  # (the targets' own sum)
    r = target - 1e-12
    for _ in range(200):
        if r + 1e-12 * max(1.0, abs(r)) == target:
            break
        r = np.nextafter(r, np.inf)
    assert r + 1e-12 * max(1.0, abs(r)) == target and r < target
    raw = np.random.default_rng(3).normal(size=(3, len(ROW_KEYS)))
    raw[:, COL_T] = [2.5e-3, r, 4.5e-3]
    want, _, _ = _resample_rows(raw, None, 0.0, record_dt)
    run = _run_stub(record_dt, 0.0, None)
    run._resample(raw)
    np.testing.assert_array_equal(np.asarray(run.recorder.rows)[:, :-1], np.asarray(want))
