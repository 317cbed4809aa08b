"""`froth check` (Session.open(path, commands="check")): the literal values of a script
against the limits of run time, in included and loaded files too (docs/limits.md)."""

from __future__ import annotations

import io

import pytest

from froth.errors import FrothError
from froth.interp.session import Session

# (script, the words of the message, line, column): the error `froth run` gives when it gets there
REFUSED = [
    ("set safety 5\n", "safety must be at most 1", 1, 12),
    ("voronoi 16 seed 1\nshear 0.1 rate -1\n", "the shear rate must be positive", 2, 16),
    ("voronoi 0\n", "the number of bubbles must be at least 2", 1, 9),
    ("x = 1\n  relax -1\n", "the relax time must be >= 0", 2, 9),
    ('record positions "a.traj" every -1\n', "the frame interval DT must be positive", 1, 33),
    ('checkpoint "c.froth" every -0.5\n', "the checkpoint interval must be positive", 1, 28),
    ("repeat 1e10 { relax 1 }\n", "at most 1e9 times", 1, 8),
    ("if 0 { honeycomb 0 2 }\n", "NX must be at least 1", 1, 18),
    ("set pressure bogus\n", "must be one of gas, exact", 1, 14),
    ("voronoi 10 lloyd 100000\n", "at most 10000 Lloyd steps", 1, 1),
    ("relax 2e4\n", "more than max_time = 10000", 1, 1),
    ("set max_time 10\nrelax 20\n", "more than max_time = 10", 2, 1),
    ("shear 5000\n", "at most 1000", 1, 1),
    ("shear 1 rate 1e-5\n", "100000 of simulated time", 1, 1),
    ("oscillate 1 1 cycles 1e5\n", "at most 10000 cycles", 1, 1),
    ("oscillate 2000 1 cycles 1\n", "amplitude is at most 1000", 1, 1),
    ("procedure p(a) {\n  relax a\n  set dt_max 1e9\n}\n", "dt_max must be at most 1000", 3, 14),
    ("voronoi 4 area 2*pi*1e-14\n", "at least 1e-12", 1, 1),
]

PASSED = [
    "voronoi 16 seed 1 area 0.09\nrelax 0.01\nshear 1 rate 1\nstress\nprint 2*pi\n",
    "set max_time 1e6\nrelax 1e5\n",
    "x = 3\nset safety x\nrelax x\nshear x rate x\n",
    "t = 1e9\nset max_time t\nrelax 1e8\n",  # a computed max_time: the most lenient
    "set max_time 1e5\nshear 10 rate 1e-4\noscillate 0.5 1 cycles 100\n",
    "repeat 3 { relax 0.001 }\n",
]


def check(tmp_path, text: str, name: str = "s.froth"):
    path = tmp_path / name
    path.write_text(text)
    session = Session(out=io.StringIO(), err=io.StringIO())
    return session.open(str(path), commands="check")


@pytest.mark.parametrize("text, words, line, column", REFUSED)
def test_check_refuses_literal_values_as_run_time_would(tmp_path, text, words, line, column):
    with pytest.raises(FrothError) as info:
        check(tmp_path, text)
    err = info.value
    assert words in err.message, err.message
    assert (err.loc.line, err.loc.column) == (line, column), str(err)
    assert err.loc.file.endswith("s.froth")
    assert "^" in str(err)


@pytest.mark.parametrize("text", PASSED)
def test_check_leaves_computed_values_to_run_time(tmp_path, text):
    assert check(tmp_path, text).kind == "script"


def test_check_follows_include_into_the_included_file(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "inc.froth").write_text("voronoi 16 seed 1\n\n  shear 1 rate -2\n")
    with pytest.raises(FrothError) as info:
        check(tmp_path, 'print "start"\ninclude "lib/inc.froth"\n')
    loc = info.value.loc
    assert loc.file.endswith("inc.froth") and (loc.line, loc.column) == (3, 16), str(info.value)
    (tmp_path / "lib" / "inc.froth").write_text("procedure p() { relax 0.1 }\n  bogus 3\n")
    with pytest.raises(FrothError, match="unknown command 'bogus'") as info:
        check(tmp_path, 'include "lib/inc.froth"\n')
    assert info.value.loc.file.endswith("inc.froth") and info.value.loc.line == 2
    (tmp_path / "lib" / "inc.froth").write_text("procedure p() { relax 0.1 }\n")
    check(tmp_path, 'include "lib/inc.froth"\np()\n')  # its procedures are known
    check(tmp_path, 'include "not_yet.froth"\n')  # a file the script may write first


def test_check_follows_load_of_a_datafile_and_of_a_script(tmp_path):
    session = Session(out=io.StringIO(), err=io.StringIO())
    session.run("voronoi 16 seed 1")
    session.dump(str(tmp_path / "d.froth"))
    text = (tmp_path / "d.froth").read_text()
    check(tmp_path, 'load "d.froth"\nrelax 0.1\n')
    lines = text.splitlines()
    at = next(i for i, x in enumerate(lines) if x.startswith("5 "))
    lines[at] = "5 0.4 oops"
    (tmp_path / "bad.froth").write_text("\n".join(lines) + "\n")
    with pytest.raises(FrothError, match="oops") as info:
        check(tmp_path, 'load "bad.froth"\n')
    assert info.value.loc.file.endswith("bad.froth") and info.value.loc.line == at + 1
    (tmp_path / "slow.froth").write_text(text.rstrip("\n") + "\nset max_time 10\n")
    with pytest.raises(FrothError, match="max_time = 10"):  # the datafile's settings apply
        check(tmp_path, 'load "slow.froth"\nrelax 100\n')
    (tmp_path / "d2.froth").write_text(text.rstrip("\n") + "\nset safety 3\n")
    with pytest.raises(FrothError, match="safety") as info:  # its commands are checked
        check(tmp_path, 'load "d2.froth"\n')
    assert info.value.loc.file.endswith("d2.froth")
    (tmp_path / "script.froth").write_text("relax -3\n")
    with pytest.raises(FrothError, match="relax time") as info:
        check(tmp_path, 'load "script.froth"\n')
    assert info.value.loc.file.endswith("script.froth")


def test_runs_beyond_the_caps_are_refused_before_they_start(quiet):
    q = quiet()
    q.run("voronoi 8 seed 1 area 0.09")
    for text, words in (
        ("relax 1e5", "max_time = 10000"),
        ("shear 0.5 rate 1e-6", "500000 of simulated time"),
        ("shear 2000 rate 10", "at most 1000"),
        ("oscillate 0.1 1e-3 cycles 2", "max_time"),
        ("oscillate 0.1 100 cycles 20000", "at most 10000 cycles"),
    ):
        with pytest.raises(FrothError, match=words):
            q.run(text)
    assert q.session.foam.time == 0.0, "nothing ran"
