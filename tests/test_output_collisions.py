"""No output destroys another (docs/limits.md, the file guarantees).

Two outputs of different kinds (a record CSV, a trajectory, a checkpoint, a dump, a picture,
a movie) aimed at one file in one run are refused at the second command, with its
file:line:col, naming the first; the file stays what the first wrote. The same kind again is
an ordinary overwrite (a dump in a loop). docs/limits.md, "One file, one output".
"""

from __future__ import annotations

import io
import itertools
import os
import subprocess

import pytest
from conftest import froth_env, froth_exe, froth_run

from froth.errors import FrothError
from froth.interp import checkpoint as ck
from froth.interp.session import Session

FOAM = "honeycomb 2 2\n"
SRC = 'record positions "src.traj" every 0.005\nrelax 0.01\nrecord positions off\n'

KINDS = ("record", "trajectory", "checkpoint", "dump", "plot", "movie")
LINE = {
    "record": 'record "{f}"',
    "trajectory": 'record positions "{f}" every 0.005',
    "checkpoint": 'checkpoint "{f}" every 0.005',
    "dump": 'dump "{f}"',
    "plot": 'plot "{f}"',
    "movie": 'movie "{f}" from "src.traj"',
}
BY = {"trajectory": "record positions"}  # the command a message names, if not the kind
EXT = {"dump": ".froth", "plot": ".png", "movie": ".gif"}  # kinds whose extension is fixed
# where the run puts the caret: under the file name, or at the command (dump, plot)
CARET_AT_NAME = frozenset(("record", "trajectory", "checkpoint", "movie"))


def _pairs():
    for a, b in itertools.permutations(KINDS, 2):
        fixed = {EXT[k] for k in (a, b) if k in EXT}
        if len(fixed) <= 1:  # two fixed extensions that differ cannot name one file
            yield a, b, "x" + (fixed.pop() if fixed else ".dat")


PAIRS = list(_pairs())


def _is(kind: str, path) -> bool:
    """Whether the file at ``path`` is a whole output of ``kind``."""
    data = open(path, "rb").read()
    if kind == "record":
        return data.startswith(b"t,strain,") and data.endswith(b"\n") and data.count(b"\n") > 2
    if kind == "trajectory":
        import froth

        return len(froth.load_trajectory(path)) >= 2
    if kind == "checkpoint":
        return ck.read(str(path))["version"] == ck.VERSION
    if kind == "dump":
        Session(out=io.StringIO(), err=io.StringIO()).load(path)
        return b"//@" not in data  # a dump, not a checkpoint (which is a dump and a state)
    if kind == "plot":
        return data.startswith(b"\x89PNG")
    return data.startswith(b"GIF8")  # movie


def _run(tmp_path, text: str, name: str = "s.froth"):
    """Run a script as `froth run` does (Session.open), in tmp_path; the FrothError or None."""
    script = tmp_path / name
    script.write_text(text)
    s = Session(out=io.StringIO(), err=io.StringIO())
    try:
        s.run_file(str(script))
    except FrothError as err:
        return err
    finally:
        s.close()
    return None


def _check(path) -> FrothError | None:
    s = Session(out=io.StringIO(), err=io.StringIO())
    try:
        s.open(str(path), commands="check")
    except FrothError as err:
        return err
    return None


@pytest.mark.parametrize(("first", "second", "name"), PAIRS, ids=[f"{a}-{b}" for a, b, _ in PAIRS])
def test_a_second_kind_of_output_to_one_file_is_refused_and_the_first_stays(
    tmp_path, monkeypatch, first, second, name
):
    monkeypatch.chdir(tmp_path)
    prefix = FOAM + (SRC if "movie" in (first, second) else "")
    a_line = prefix.count("\n") + 1
    text = (
        prefix
        + LINE[first].format(f=name)
        + "\nrelax 0.02\n"
        + LINE[second].format(f=name)
        + "\nrelax 0.01\n"
    )
    b_line = a_line + 2
    err = _run(tmp_path, text)
    assert err is not None, "the second output was not refused"
    # the refusal is at the second command, names the first and where it is
    by = BY.get(first, first)
    assert err.message == (
        f"refusing to write a {_what(second)} to {name}: this run already writes the {_what(first)} there, by "
        f"`{by}` at {tmp_path / 's.froth'}:{a_line}:1; two outputs cannot share one file"
    ), err.message
    assert err.loc.line == b_line
    col = len(LINE[second].split('"')[0]) + 1 if second in CARET_AT_NAME else 1
    assert err.loc.column == col, str(err)
    assert "hint: give each output its own file name" in str(err)
    # the file is still the first output, whole (the second wrote nothing to it)
    assert _is(first, tmp_path / name)
    # and `froth check` says the same, at the same place, with none of the files there
    for f in os.listdir(tmp_path):
        if f != "s.froth":
            os.unlink(tmp_path / f)
    found = _check(tmp_path / "s.froth")
    assert found is not None and found.message == err.message
    assert (found.loc.line, found.loc.column) == (err.loc.line, err.loc.column)


def _what(kind: str) -> str:
    return {
        "record": "record CSV",
        "trajectory": "trajectory",
        "checkpoint": "checkpoint",
        "dump": "dump",
        "plot": "picture",
        "movie": "movie",
    }[kind]


@pytest.mark.integration
def test_the_issues_record_then_checkpoint_exits_1_with_a_caret_and_keeps_the_csv(tmp_path):
    """The issue's first case through the froth command: it used to exit 0 with the
    checkpoint gone (`--resume r.csv`: "not a froth checkpoint")."""
    (tmp_path / "r.csv").write_text("precious\n")
    (tmp_path / "s.froth").write_text(
        FOAM + 'record "r.csv"\nrelax 0.02\ncheckpoint "r.csv" every 0.01\nrelax 0.02\n'
    )
    r = froth_run("run", "s.froth", cwd=tmp_path, timeout=300)
    assert r.returncode == 1, r.stderr
    assert r.stderr.startswith(
        "s.froth:4:12: refusing to write a checkpoint to r.csv: this run already writes the "
        "record CSV there, by `record` at s.froth:2:1; two outputs cannot share one file\n"
        '    checkpoint "r.csv" every 0.01\n'
        "               ^\n"
    ), r.stderr
    assert "Traceback" not in r.stderr
    rows = (tmp_path / "r.csv").read_text().splitlines()
    assert rows[0].startswith("t,strain,") and len(rows) > 2  # the CSV of the first relax
    assert not [f for f in os.listdir(tmp_path) if f.startswith(".tmp-")]


def test_one_file_under_other_names_is_the_same_file(tmp_path, monkeypatch):
    """`./a`, `sub/../a`, an absolute path and a symlink name one file: refused the same."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    os.symlink("r.dat", tmp_path / "link.dat")
    for other in ("./r.dat", "sub/../r.dat", str(tmp_path / "r.dat"), "link.dat"):
        err = _run(tmp_path, FOAM + f'record "r.dat"\nrelax 0.01\ndump "{other}.froth"\n')
        assert err is None  # another file (r.dat.froth): no conflict
        err = _run(tmp_path, FOAM + f'record "r.dat"\nrelax 0.01\ncheckpoint "{other}"\n')
        assert err is not None and err.loc.line == 4, other
        also = "" if other == "r.dat" else " (as r.dat)"
        assert f"already writes the record CSV there{also}, by `record`" in err.message
        assert _is("record", tmp_path / "r.dat")


def test_the_same_kind_again_overwrites_as_before(tmp_path, monkeypatch):
    """A dump or a picture in a loop, a record restarted, a trajectory started again, a
    checkpoint taken now onto the scheduled one's file, a movie made twice: each writes its
    file again (the user asked for the newest), with no refusal."""
    monkeypatch.chdir(tmp_path)
    text = (
        FOAM
        + SRC
        + 'checkpoint "c.froth" every 0.005\n'
        + 'repeat 3 { relax 0.005; dump "a.froth"; plot "a.png"; checkpoint "c.froth" }\n'
        + 'record "r.csv"\nrelax 0.01\nrecord off\nrecord "./r.csv"\nrelax 0.01\n'
        + 'record positions "t.traj"\nrelax 0.01\nrecord positions "t.traj" every 0.005\n'
        + "relax 0.01\n"
        + 'movie "m.gif" from "src.traj"\nmovie "m.gif" from "t.traj"\n'
    )
    assert _run(tmp_path, text) is None
    for kind, name in [
        ("dump", "a.froth"),
        ("plot", "a.png"),
        ("checkpoint", "c.froth"),
        ("record", "r.csv"),
        ("trajectory", "t.traj"),
        ("movie", "m.gif"),
    ]:
        assert _is(kind, tmp_path / name), name
    assert _check(tmp_path / "s.froth") is None


def test_check_knows_two_branches_of_an_if_never_both_run(tmp_path, monkeypatch):
    """`froth check` refuses what run refuses, in the text, included files too; outputs in
    two branches of one `if` never both run, so they are not a conflict (run agrees)."""
    monkeypatch.chdir(tmp_path)
    text = FOAM + 'x = 1\nif x > 0 { dump "a.froth" } else { checkpoint "a.froth" }\n'
    (tmp_path / "s.froth").write_text(text)
    assert _check(tmp_path / "s.froth") is None
    assert _run(tmp_path, text) is None
    (tmp_path / "inc.froth").write_text('relax 0.01\nrecord positions "a.froth"\n')
    (tmp_path / "t.froth").write_text(text + 'include "inc.froth"\n')
    err = _check(tmp_path / "t.froth")
    assert err is not None and (os.path.basename(err.loc.file), err.loc.line) == ("inc.froth", 2)
    assert err.message.startswith("refusing to write a trajectory to a.froth: this run already")
    assert "by `dump` at " in err.message  # the first in the text (then-branch)
    ran = _run(tmp_path, text + 'include "inc.froth"\n', name="t.froth")
    assert ran is not None and ran.message == err.message


def test_the_repl_refuses_a_dump_onto_the_open_record(tmp_path, monkeypatch):
    """The REPL runs each line in one Session (session.run, as froth/interp/repl.py does):
    a later line's output to the file an open record writes is refused, naming that line."""
    monkeypatch.chdir(tmp_path)
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run(FOAM, filename="<stdin>")
    s.run('record "r.froth"', filename="<stdin>")
    s.run("relax 0.01", filename="<stdin>")
    with pytest.raises(FrothError) as info:
        s.run('dump "r.froth"', filename="<stdin>")
    assert info.value.message.endswith(
        "the record CSV there, by `record` at <stdin>:1:1; two outputs cannot share one file"
    )
    s.run("relax 0.01", filename="<stdin>")  # the session goes on; the CSV keeps growing
    s.close()
    assert _is("record", tmp_path / "r.froth")
    # the Python API is one run too; without a script the message names the method
    api = Session(out=io.StringIO(), err=io.StringIO())
    api.run(FOAM)
    api.dump("d.froth")
    with pytest.raises(FrothError, match=r"the dump there, by `Session\.dump\(\)`;"):
        api.record_positions("d.froth")
    api.close()


def test_a_resumed_run_refuses_what_the_uninterrupted_run_refused(tmp_path, monkeypatch):
    """The outputs of the run so far are in the checkpoint: a resume (which skips the record
    command) still refuses the dump onto the record's file, naming the same line."""
    monkeypatch.chdir(tmp_path)
    text = FOAM + 'record "r.froth"\nrelax 0.01\ncheckpoint "c.froth"\ndump "r.froth"\n'
    err = _run(tmp_path, text)
    assert err is not None and err.loc.line == 5
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.resume("c.froth", str(tmp_path / "s.froth"))
    with pytest.raises(FrothError) as info:
        s.run_file(str(tmp_path / "s.froth"))
    s.close()
    assert info.value.message == err.message and info.value.loc.line == 5
    assert _is("record", tmp_path / "r.froth")


@pytest.mark.integration
def test_the_piped_repl_refuses_and_goes_on(tmp_path):
    """`froth` with its input piped (the REPL without a terminal): the refused dump is an
    error with its caret, the inputs after it run, the exit status says one failed."""
    lines = FOAM + 'record "r.froth"\nrelax 0.01\ndump "r.froth"\nrelax 0.01\nprint "went on"\n'
    r = subprocess.run(
        froth_exe(),
        input=lines,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=froth_env(),
        timeout=300,
    )
    assert r.returncode == 1, r.stderr
    # piped lines keep their numbers (FOAM is line 1): the record is line 2, the dump line 4
    assert r.stderr == (
        "<stdin>:4:1: refusing to write a dump to r.froth: this run already writes the record "
        "CSV there, by `record` at <stdin>:2:1; two outputs cannot share one file\n"
        '    dump "r.froth"\n'
        "    ^\n"
        "hint: give each output its own file name\n"
    ), r.stderr
    assert "went on" in r.stdout
    rows = (tmp_path / "r.froth").read_text().splitlines()
    assert rows[0].startswith("t,strain,")
    # the record went on through the second relax: its last row is at t = 0.02 (the end of
    # a run is recorded; 1e-12 allows the sum of the steps' rounding)
    assert abs(float(rows[-1].split(",")[0]) - 0.02) < 1e-12, rows[-1]


def test_a_record_started_again_on_its_file_says_its_rows_go(tmp_path):
    """A second `record "r.csv"` to the file this run already recorded to starts it again (as
    documented) and says so, naming both records, so rows are never lost unannounced; with
    `record append` the first rows are kept and nothing is said. Through `froth run`, and
    `froth check` says it before the run."""
    base = FOAM + 'record "r.csv"\nrelax 0.01\n'
    (tmp_path / "s.froth").write_text(base + 'record "r.csv"\nrelax 0.01\n')
    appended = base.replace("r.csv", "q.csv") + 'record append "q.csv"\nrelax 0.01\n'
    (tmp_path / "a.froth").write_text(appended)
    said = froth_run("run", "s.froth", cwd=tmp_path)
    assert said.returncode == 0, said.stderr
    note = (
        'note: s.froth:4:1: `record "r.csv"` starts r.csv again: the rows recorded there by '
        "the record at s.froth:2:1 are replaced"
    )
    assert note in said.stderr
    checked = froth_run("check", "s.froth", cwd=tmp_path)
    assert 'note: s.froth:4:8: `record "r.csv"` starts r.csv again' in checked.stderr
    kept = froth_run("run", "a.froth", cwd=tmp_path)
    assert kept.returncode == 0, kept.stderr
    assert "starts q.csv again" not in kept.stderr
    rows = (tmp_path / "q.csv").read_text().splitlines()
    restarted = (tmp_path / "r.csv").read_text().splitlines()
    # one header; the appended file holds both relaxes' rows, the restarted one the second's
    assert len(rows) - 1 == 2 * (len(restarted) - 1) > 0
