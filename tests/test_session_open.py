"""``Session.open(path, commands="run"|"skip"|"check")``: the one way to open a datafile or a
script; ``Session.interruptible``; notes travel in the result, not on a stream."""

from __future__ import annotations

import io
import json
import signal
from pathlib import Path

import pytest

from froth import record
from froth.errors import FrothError
from froth.interp.session import Opened, Session
from froth.record import COLUMNS

DATA = Path(__file__).resolve().parent / "data"


def quiet() -> Session:
    return Session(out=io.StringIO(), err=io.StringIO())


@pytest.fixture
def datafile(tmp_path) -> Path:
    """A .froth datafile of a 2x2 honeycomb with `info` and `print 7` after its `read`."""
    s = quiet()
    s.run(f'honeycomb 2 2\ndump "{tmp_path / "h.froth"}"')
    text = (tmp_path / "h.froth").read_text().rstrip()
    if not text.endswith("read"):
        text += "\nread"
    path = tmp_path / "h2.froth"
    path.write_text(text + "\ninfo\nprint 7\n")
    return path


def test_open_run_runs_a_datafiles_commands(datafile):
    s = quiet()
    opened = s.open(datafile)  # commands="run" is the default
    assert isinstance(opened, Opened)
    assert (opened.kind, opened.format) == ("datafile", "froth")
    assert [r["command"] for r in opened.results] == ["info"]
    assert opened.results[0]["bubbles"] == 4 and opened.foam is s.foam
    assert "7" in s.out.getvalue()
    assert opened.commands.split() == ["info", "print", "7"]


def test_open_skip_loads_the_foam_and_runs_nothing(datafile):
    s = quiet()
    opened = s.open(datafile, commands="skip")
    assert opened.foam is not None and opened.foam.n_bubbles == 4 and not opened.results
    assert any("were not run" in n for n in opened.notes)
    assert s.out.getvalue() == "" and s.err.getvalue() == ""  # open itself writes nothing


def test_open_check_checks_without_running(datafile):
    s = quiet()
    opened = s.open(datafile, commands="check")
    assert opened.foam.n_bubbles == 4 and not opened.results and not s.results
    assert s.out.getvalue() == ""
    bad = datafile.with_name("bad.froth")
    bad.write_text(datafile.read_text() + "nosuchcommand 3\n")
    s.open(bad, commands="skip")  # not looked at
    with pytest.raises(FrothError, match="unknown command 'nosuchcommand'") as info:
        quiet().open(bad, commands="check")
    assert info.value.loc.line == len(bad.read_text().splitlines())


def test_open_a_script_in_each_mode(tmp_path):
    path = tmp_path / "s.froth"
    path.write_text("honeycomb 2 2\ninfo\n")
    s = quiet()
    opened = s.open(path, commands="check")
    assert opened.kind == "script" and s.foam is None and not opened.results
    assert opened.commands == path.read_text()
    assert quiet().open(path, commands="skip").foam is None
    opened = s.open(path, commands="run")
    assert [r["command"] for r in opened.results] == ["honeycomb", "info"]
    assert opened.foam.n_bubbles == 4
    path.write_text("honeycomb 2 2\nshear 1 rat 1\n")
    with pytest.raises(FrothError):
        quiet().open(path, commands="check")


def test_a_datafile_is_read_once_and_a_bom_is_not_part_of_it(datafile, monkeypatch):
    """``open`` parses the text it read (a BOM dropped, as for a script), in every mode and
    in `froth check`'s `load`; ``froth.load`` reads the same text."""
    import froth
    from froth.lang import datafile as reader

    bom = datafile.with_name("bom.froth")
    bom.write_bytes(b"\xef\xbb\xbf" + datafile.read_bytes())
    (datafile.parent / "s.froth").write_text('load "bom.froth"\ninfo\n')
    assert froth.load(bom).n_bubbles == 4

    def second_read(path):
        raise AssertionError(f"{path} read again")

    monkeypatch.setattr(reader, "load", second_read)
    for mode in ("run", "skip", "check"):
        assert quiet().open(bom, commands=mode).foam.n_bubbles == 4
    quiet().open(datafile.parent / "s.froth", commands="check")
    assert quiet().open(datafile.parent / "s.froth").results[-1]["bubbles"] == 4


def test_open_makes_the_file_an_input(datafile):
    s = quiet()
    s.open(datafile, commands="skip")
    with pytest.raises(FrothError, match="refusing to write"):
        s.dump(datafile)


def test_open_refuses_an_unknown_mode(datafile):
    with pytest.raises(ValueError, match="commands must be one of"):
        quiet().open(datafile, commands="maybe")


def test_notes_travel_in_the_result():
    """What a Surface Evolver file's reader ignored is in ``notes`` (and ``ignored``); only
    ``commands="run"`` also shows them on ``err`` as the run goes."""
    s = quiet()
    opened = s.open(DATA / "bricks.fe", commands="skip")
    assert opened.format == "fe" and opened.ignored
    assert all(n.startswith("note: ") for n in opened.notes)
    assert [f"note: {i}" for i in opened.ignored] == opened.notes[: len(opened.ignored)]
    assert s.err.getvalue() == ""
    assert quiet().load(DATA / "bricks.fe").n_bubbles == opened.foam.n_bubbles
    r = quiet()
    ran = r.open(DATA / "bricks.fe", commands="run")
    assert all(n in r.err.getvalue() for n in ran.notes)


def test_interruptible_clears_and_restores():
    s = quiet()
    s.interrupt.set()
    before = signal.getsignal(signal.SIGINT)
    with s.interruptible() as guard:
        assert not s.interrupt.is_set()
        assert signal.getsignal(signal.SIGINT) is not before
        signal.getsignal(signal.SIGINT)(signal.SIGINT, None)  # a first Ctrl-C: a safe stop
        assert s.interrupt.is_set() and guard.signum == signal.SIGINT
    assert signal.getsignal(signal.SIGINT) is before


def test_record_returns_its_notes(tmp_path):
    """Appending to a CSV that ends in a partial row: the note is returned, not printed."""
    path = tmp_path / "r.csv"
    path.write_text(",".join(COLUMNS) + "\n" + ",".join(["0"] * len(COLUMNS)) + "\n0,0.1,")
    s = quiet()
    notes = s.record(path, append=True)
    assert len(notes) == 1 and "partial row" in notes[0] and notes[0].startswith("note: ")
    assert s.err.getvalue() == ""
    s.close()
    assert s.record(None) == []


THINNED = "note: the relax series passed"  # a series longer than record.MAX_MEMORY_ROWS
LONG_RELAX = "voronoi 8 seed 1 area 0.09\nset record_every 1\nset progress off\n"


def test_a_thinned_series_note_travels_in_the_result_of_its_protocol(monkeypatch):
    monkeypatch.setattr(record, "MAX_MEMORY_ROWS", 20)  # a relax of 0.05 records ~40 rows
    s = quiet()
    s.run(LONG_RELAX)
    result = s.relax(time=0.05)
    assert s.recorder.thinned
    assert len(result["notes"]) == 1 and result["notes"][0].startswith(THINNED)
    assert "thinned to every second row" in result["notes"][0]
    assert s.err.getvalue() == ""  # the library printed nothing
    assert "notes" not in s.relax(time=0.05)  # told once a session
    shared = io.StringIO()  # the command's output then the note, in the order they come
    s = Session(out=shared, err=shared)
    s.run(LONG_RELAX + 'relax 0.05\nprint "next"\nrelax 0.05\n')
    text = shared.getvalue()
    assert text.count(THINNED) == 1
    assert text.index("relax:") < text.index(THINNED) < text.index("next")
    assert all("notes" not in r for r in s.results)  # shown, not kept with the result


def test_froth_run_prints_the_thinned_note_once_after_the_command(monkeypatch, capsys, tmp_path):
    from froth.interp import cli

    monkeypatch.setattr(record, "MAX_MEMORY_ROWS", 20)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.froth").write_text(LONG_RELAX + "relax 0.05\nrelax 0.05\n")
    assert cli.main(["run", "s.froth", "--json"]) == 0
    out, err = capsys.readouterr()
    assert err.count(THINNED) == 1 and THINNED not in out, err
    results = [json.loads(line) for line in out.splitlines()]
    assert [r["command"] for r in results] == ["voronoi", "relax", "relax"]
    assert all("notes" not in r for r in results)  # the JSON keys are unchanged
