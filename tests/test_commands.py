"""Each command's behaviour, the language (variables, loops, conditions, procedures,
include) and errors with file:line:col and a caret."""

from __future__ import annotations

import copy
import csv
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import froth
from froth.errors import FrothError, FrothInterrupted
from froth.mesh import geometry
from froth.record import COLUMNS, Recorder
from froth.settings import Settings


def error_of(q, text: str, filename: str = "<script>") -> FrothError:
    with pytest.raises(FrothError) as info:
        q.run(text, filename)
    return info.value


def caret_column(err: FrothError) -> int:
    """The 1-based column the caret points at in str(err)."""
    lines = str(err).splitlines()
    caret = next(ln for ln in lines if ln.strip() == "^")
    return len(caret) - len(caret.lstrip()) - 4 + 1


# ---------------------------------------------------------------- the language
def test_print_strings_numbers_and_conditions(quiet):
    q = quiet()
    q.run('x = 2\nprint "x is", x * 3, x > 1, x == 3')
    assert q.text.strip() == "x is 6 true false"


def test_statements_split_on_semicolons_comments_and_continuations(quiet):
    q = quiet()
    q.run("a = 1; b = 2 // a comment\n/* a\nblock comment */ c = a + \\\n  b\nprint c")
    assert q.text.strip() == "3"


def test_keywords_are_case_insensitive(quiet):
    q = quiet()
    q.run('PRINT 1; Repeat 2 { Print "r" }; SET E_HAT 2')
    assert q.text.split() == ["1", "r", "r"]
    assert q.session.settings.E_hat == 2.0


def test_arithmetic_precedence_and_functions(quiet):
    q = quiet()
    q.run("print 1 + 2*3, 2^3^2, -2^2, sqrt(16), max(1, 5, 3), 7/2, pi")
    vals = [float(v) for v in q.text.split()]
    assert vals[:6] == [7, 512, -4, 4, 5, 3.5]
    assert vals[6] == pytest.approx(math.pi)


def test_repeat_runs_n_times_and_zero_times(quiet):
    q = quiet()
    q.run("n = 0\nrepeat 5 { n = n + 1 }\nrepeat 0 { n = 100 }\nprint n")
    assert q.text.strip() == "5"


def test_repeat_count_must_be_whole(quiet):
    err = error_of(quiet(), "repeat 2.5 { print 1 }")
    assert "whole number" in err.message and err.loc.column == 8


def test_for_range_inclusive_with_step_and_downwards(quiet):
    q = quiet()
    q.run(
        "for i = 1 to 3 { print i }\nfor j = 0 to 1 step 0.25 { print j }\nfor k = 3 to 1 step -1 { print k }"
    )
    assert [float(v) for v in q.text.split()] == [1, 2, 3, 0, 0.25, 0.5, 0.75, 1, 3, 2, 1]


def test_for_list_of_values_and_empty_range(quiet):
    q = quiet()
    q.run("for e in 0.5, 1, 2 { print e }\nfor i = 3 to 1 { print 99 }\nprint e")
    assert q.text.split() == ["0.5", "1", "2", "2"]


def test_for_with_dots_explains_the_range_syntax(quiet):
    # `for i in 1..5` is a range; a malformed one still explains the forms
    q = quiet()
    q.run("for i in 1..3 { print i }")
    assert q.text.split() == ["1", "2", "3"]
    err = error_of(quiet(), "for i in 1...5 { print i }")  # 1 .. .5
    assert "whole number" in err.message and (err.loc.line, err.loc.column) == (1, 13)


def test_for_step_zero_is_an_error(quiet):
    err = error_of(quiet(), "for i = 1 to 2 step 0 { print i }")
    assert "step" in err.message and err.loc.line == 1


def test_if_else_chains_and_logic(quiet):
    q = quiet()
    q.run(
        "for x in 1, 5, 10 {\n"
        '  if x < 2 { print "small" } else if x < 8 and not (x == 6 or x > 9) { print "mid" } '
        'else { print "big" }\n'
        "}"
    )
    assert q.text.split() == ["small", "mid", "big"]


def test_if_bare_expression_is_true_when_not_zero(quiet):
    q = quiet()
    q.run('if 0 { print "a" } else { print "b" }; if 2 - 1 { print "c" }')
    assert q.text.split() == ["b", "c"]


def test_procedures_with_parameters_locals_and_recursion(quiet):
    q = quiet()
    q.run(
        "total = 0\n"
        "procedure add(v) { total = total + v; tmp = v }\n"
        "add(2); add(3)\n"
        "procedure fact(n) { if n <= 1 { r = 1 } else { fact(n - 1); r = r * n } }\n"
        "r = 0\nfact(5)\n"
        'procedure hello { print "hello" }\nhello\n'
        "print total, r"
    )
    assert q.text.split() == ["hello", "5", "120"]
    assert "tmp" not in q.session.interpreter.globals  # first assigned inside: local


def test_procedure_arity_and_unknown_procedure(quiet):
    q = quiet()
    err = error_of(q, "procedure f(a) { print a }\nf(1, 2)")
    assert "takes 1 argument" in err.message and err.loc.line == 2
    err = error_of(q, "print 1\nfrobnicat(2)")
    assert err.message == "unknown procedure 'frobnicat'" and err.loc.line == 2
    assert q.text == ""  # nothing ran: caught before the script started


def test_procedure_recursion_depth_is_limited(quiet):
    err = error_of(quiet(), "procedure f(n) { f(n + 1) }\nf(0)")
    assert "nested more than" in err.message


def test_command_names_cannot_be_procedures(quiet):
    err = error_of(quiet(), "procedure info { print 1 }")
    # `info` is a keyword at statement start, so this is a syntax error or a refusal
    assert err.loc is not None and err.loc.line == 1


def test_include_runs_the_file_and_keeps_its_procedures(quiet, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "lib.froth").write_text("procedure twice(v) { print 2 * v }\nk = 7\n")
    q = quiet()
    q.run('include "lib.froth"\ntwice(k)')
    assert q.text.strip() == "14"


def test_errors_in_an_included_file_point_into_it(quiet, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.froth").write_text("print 1\nprint nope\n")
    err = error_of(quiet(), 'include "bad.froth"')
    assert err.loc.file == "bad.froth" and err.loc.line == 2 and err.loc.column == 7


def test_include_of_itself_is_stopped(quiet, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "loop.froth").write_text('include "loop.froth"\n')
    err = error_of(quiet(), 'include "loop.froth"')
    assert "nested more than" in err.message


def test_missing_include_file(quiet, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    err = error_of(quiet(), 'print 1\ninclude "nope.froth"')
    assert "no such file" in err.message and err.loc.line == 2 and err.loc.column == 9


def test_quit_stops_the_script(quiet):
    q = quiet()
    q.run('print "a"\nquit\nprint "b"')
    assert q.text.split() == ["a"] and q.session.quit_requested


# ---------------------------------------------------------------- errors
def test_unknown_command_has_line_column_caret_and_suggestion(quiet):
    err = error_of(quiet(), "print 1\n  voronio 10 seed 1\n", "s.froth")
    assert err.message == "unknown command 'voronio'"
    assert (err.loc.file, err.loc.line, err.loc.column) == ("s.froth", 2, 3)
    text = str(err)
    assert text.startswith("s.froth:2:3: unknown command 'voronio'")
    assert "    voronio 10 seed 1" in text and caret_column(err) == 3
    assert "did you mean voronoi" in text


def test_unknown_setting_is_an_error_before_anything_runs(quiet):
    q = quiet()
    err = error_of(q, 'print "ran"\nset E_hta 2')
    assert err.message == "unknown setting 'E_hta'" and (err.loc.line, err.loc.column) == (2, 5)
    assert "E_hat" in (err.hint or "")
    assert q.text == ""


def test_bad_setting_values(quiet):
    q = quiet()
    assert "at least" in error_of(q, "set E_hat -1").message
    assert "one of gas, exact" in error_of(q, "set pressure wet").message
    assert "positive" in error_of(q, "set dt 0").message
    err = error_of(q, "set l_min 1/0")
    assert err.message == "division by zero" and err.loc.column == 13


def test_syntax_error_inside_a_command_names_its_usage(quiet):
    err = error_of(quiet(), "shear 0.1 rate 1 extra")
    assert "in `shear`" in err.message and "shear STRAIN rate R" in (err.hint or "")
    err = error_of(quiet(), "shear 0.1 rate")
    assert "end of input" in err.message and "shear STRAIN" in (err.hint or "")


def test_unclosed_block_and_stray_brace(quiet):
    assert "not closed" in error_of(quiet(), "repeat 2 {\nprint 1\n").message
    assert "'}'" in error_of(quiet(), "print 1\n}").message


def test_unterminated_string(quiet):
    err = error_of(quiet(), 'print "abc')
    assert "unterminated string" in err.message and err.loc.column == 7


def test_runtime_error_points_at_the_statement_in_a_block(quiet):
    err = error_of(quiet(), "x = 1\nrepeat 2 {\n  x = x / (x - 1)\n}")
    assert err.message == "division by zero" and err.loc.line == 3


def test_unknown_variable(quiet):
    err = error_of(quiet(), "a = 1\nprint a + b")
    assert err.message == "unknown name 'b'" and (err.loc.line, err.loc.column) == (2, 11)


def test_measurements_need_a_foam(quiet):
    for cmd in (
        "info",
        "stress",
        "energy",
        "areas",
        "t1",
        "relax 1",
        "shear 0.1",
        'dump "x.froth"',
    ):
        err = error_of(quiet(), cmd)
        assert "no foam yet" in err.message, cmd
        assert err.loc.column == 1


def test_help_pages_and_unknown_help(quiet):
    q = quiet()
    q.run("help shear")
    assert q.text.startswith("# shear") and "## Syntax" in q.text
    q2 = quiet()
    q2.run("help")
    assert "voronoi" in q2.text and "moduli" in q2.text
    q3 = quiet()
    q3.run("help exit")
    assert q3.text.startswith("# quit")
    err = error_of(quiet(), "help shaer")
    assert "not a command" in err.message and "shear" in (err.hint or "")


# ---------------------------------------------------------------- settings
def test_set_every_registered_setting(quiet):
    from froth.settings import REGISTRY

    values = {"choice": None, "bool": "off", "float_or_auto": "auto"}
    q = quiet()
    for s in REGISTRY.values():
        v = s.choices[-1] if s.kind == "choice" else values.get(s.kind, None)
        if v is None:
            v = 2 if s.kind == "int" else (s.default if s.default else 1.0) * 1.5
            if s.maximum is not None and v >= s.maximum:  # a fraction (safety): inside its range
                v = s.default
        q.run(f"set {s.name} {v}")
    assert q.session.settings.pressure == "exact" and q.session.settings.dt == "auto"


def test_set_word_values_and_expressions(quiet):
    q = quiet()
    q.run(
        "set dt 1e-5; set pressure EXACT; set progress off; c = 25; set C_w 2*c; set accuracy c/1e4"
    )
    s = q.session.settings
    assert (s.dt, s.pressure, s.progress, s.C_w, s.accuracy) == (1e-5, "exact", False, 50.0, 25e-4)
    q.run("set dt auto")
    assert s.dt == "auto"


def test_set_alone_lists_the_settings_as_a_result(quiet):
    q = quiet()
    (r,) = q.run("set")
    assert r["command"] == "set" and r["settings"]["E_hat"] == 1.0


# ---------------------------------------------------------------- foams and measurement
def test_honeycomb_info_stress_energy_areas_t1(quiet):
    q = quiet()
    results = q.run("honeycomb 4 4 area 0.09\ninfo\nstress\nenergy\nareas\nt1")
    names = [r["command"] for r in results]
    assert names == ["honeycomb", "info", "stress", "energy", "areas", "t1"]
    info, stress, energy, areas, t1 = results[1:]
    for key in (
        "vertices",
        "films",
        "bubbles",
        "points",
        "euler",
        "box_area",
        "total_area",
        "mu2",
        "surfactant_mass",
        "time",
        "strain",
    ):
        assert key in info, key
    assert (info["bubbles"], info["films"], info["vertices"], info["euler"]) == (16, 48, 32, 0)
    assert info["total_area"] == pytest.approx(16 * 0.09)
    assert info["box_area"] == pytest.approx(16 * 0.09)
    foam = q.session.foam
    assert stress == {"command": "stress", **geometry.stress(foam, 1.0)}
    assert stress["sxy"] == pytest.approx(0.0, abs=1e-12)
    # a regular honeycomb: 3 films per bubble of length l, area (3 sqrt3/2) l^2
    side = math.sqrt(0.09 / (1.5 * math.sqrt(3)))
    assert energy["energy"] == pytest.approx(48 * side)
    assert areas["areas"] == pytest.approx([0.09] * 16)
    assert t1["count"] == 0 and t1["events"] == []


def test_voronoi_options_and_reproducibility(quiet):
    q = quiet()
    a = q.run("voronoi 12 seed 3 area 0.05\ninfo")
    b = q.run("voronoi 12 seed 3 area 0.05\ninfo")
    assert a[1] == b[1]
    assert a[1]["bubbles"] == 12 and a[1]["box_area"] == pytest.approx(0.6)
    c = q.run("voronoi 12 seed 4 area 0.05\ninfo")
    assert c[1]["mu2"] != a[1]["mu2"]
    (r,) = q.run("voronoi 12 seed 3 lloyd 3")
    assert r["command"] == "voronoi" and "mu2" in r


def test_generator_argument_errors(quiet):
    q = quiet()
    err = error_of(q, "voronoi 1 seed 1")
    assert "at least 2" in err.message and err.loc.column == 9
    assert "whole number" in error_of(q, "voronoi 10 seed 1.5").message
    assert "positive" in error_of(q, "voronoi 10 area -1").message
    assert "not both" in error_of(q, "voronoi 10 lloyd 2 mu2 0.1").message
    assert "twice" in error_of(q, "voronoi 10 seed 1 seed 2").message
    assert "at least 1" in error_of(q, "honeycomb 0 2").message
    assert "at most" in error_of(q, "voronoi 1e9 seed 1").message
    assert "at most" in error_of(q, "honeycomb 1e4 1e4").message


def test_results_are_json_safe(quiet):
    from froth.interp.session import to_json

    q = quiet()
    for r in q.run("honeycomb 2 2\ninfo\nstress\nareas\nset"):
        import json

        json.loads(to_json(r))


def test_errors_leave_the_foam_intact(quiet):
    q = quiet()
    q.run("honeycomb 2 3")
    before = q.session.foam.copy()
    error_of(q, "voronoi 1 seed 1")
    error_of(q, "set E_hat -2")
    assert q.session.foam.same_as(before)


def test_interrupt_stops_a_long_loop_between_commands(quiet):
    import threading

    q = quiet()
    q.run("honeycomb 2 2\nx = 0")
    before = q.session.foam.copy()
    timer = threading.Timer(0.3, q.session.interrupt.set)
    timer.start()
    with pytest.raises(FrothInterrupted):
        q.session.interpreter.run_text("repeat 100000000 { x = x + 1 }")
    assert 0 < q.session.interpreter.globals["x"] < 100000000
    assert q.session.foam.same_as(before)


# ---------------------------------------------------------------- files
def test_dump_and_load_round_trip(quiet, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    q = quiet()
    q.run('voronoi 10 seed 2\nset E_hat 0.5\ndump "a.froth"\ndump "a.fe"')
    original = q.session.foam.copy()
    q2 = quiet()
    q2.run('load "a.froth"')
    assert q2.session.foam.same_as(original)
    assert q2.session.settings.E_hat == 0.5
    q2.run('load "a.fe"\ninfo')
    assert q2.session.results[-1]["bubbles"] == 10
    assert "wrote a.froth" in q.text


def test_dump_refuses_other_extensions(quiet):
    err = error_of(quiet(), 'honeycomb 2 2\ndump "a.txt"')
    assert ".froth or .fe" in err.message and err.loc.line == 2


def test_load_a_surface_evolver_file_notes_what_it_ignored(quiet, tmp_path):
    import shutil

    shutil.copy(Path(__file__).parent / "data" / "se" / "100grain.fe", tmp_path / "g.fe")
    q = quiet()
    q.run(f'load "{tmp_path / "g.fe"}"\ninfo')
    assert q.session.results[-1]["bubbles"] == 100
    assert "ignored" in q.err.getvalue()


def test_load_a_script_runs_it(quiet, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.froth").write_text("honeycomb 2 2\nprint 42\n")
    q = quiet()
    q.run('load "s.froth"')
    assert "42" in q.text and q.session.foam.n_bubbles == 4


def test_run_file_runs_a_datafiles_commands_after_read(quiet, tmp_path):
    q = quiet()
    q.run(f'honeycomb 2 2\ndump "{tmp_path / "h.froth"}"')
    text = (tmp_path / "h.froth").read_text().rstrip()
    if not text.endswith("read"):
        text += "\nread"
    (tmp_path / "h2.froth").write_text(text + "\ninfo\nprint 7\nprint nope\n")
    q2 = quiet()
    with pytest.raises(FrothError) as info:
        q2.session.run_file(tmp_path / "h2.froth")
    assert q2.session.results[-1]["bubbles"] == 4 and "7" in q2.text
    lines = (tmp_path / "h2.froth").read_text().splitlines()
    assert info.value.loc.line == lines.index("print nope") + 1


# ---------------------------------------------------------------- recorder
def test_recorder_memory_and_csv(tmp_path):
    r = Recorder()
    r.row({"t": 0.0, "strain": 0.0, "sxy": 1.0})
    r.open(tmp_path / "r.csv")
    r.row({"t": 0.1, "strain": 0.2, "sxy": 2.0, "energy": 5.0, "bogus": 9})
    r.close()
    r.row({"t": 0.2})
    s = r.series()
    assert list(s) == list(COLUMNS) and len(s["t"]) == 3
    assert s["sxy"][:2].tolist() == [1.0, 2.0] and math.isnan(s["sxy"][2])
    rows = list(csv.reader(open(tmp_path / "r.csv")))
    assert rows[0] == list(COLUMNS) and len(rows) == 2
    assert float(rows[1][0]) == 0.1 and float(rows[1][8]) == 5.0 and rows[1][9] == "nan"
    r.new_series()
    assert len(r) == 0


def test_record_command_writes_header_and_closes(quiet, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    q = quiet()
    q.run('record "x.csv"')
    assert q.session.recorder.active
    q.session.recorder.row({"t": 1.0})
    q.run("record off")
    assert not q.session.recorder.active
    lines = (tmp_path / "x.csv").read_text().splitlines()
    assert lines[0].split(",") == list(COLUMNS) and lines[1].startswith("1.0,")


def test_record_into_a_missing_directory_is_an_error(quiet, tmp_path):
    err = error_of(quiet(), f'record "{tmp_path}/no/such/dir/x.csv"')
    assert "cannot write" in err.message and err.loc.column == 8


def test_analysis_needs_recorded_series(quiet):
    q = quiet()
    q.run("honeycomb 2 2")
    assert "recorded shear" in error_of(q, "modulus").message
    assert "recorded shear" in error_of(q, "yield").message
    assert "recorded oscillation" in error_of(q, "moduli").message
    assert "recorded" in error_of(q, 'plot stress "s.png"').message


def test_plot_the_foam(quiet, tmp_path):
    q = quiet()
    q.run(f'honeycomb 2 2\nplot "{tmp_path / "f.png"}"\nplot foam "{tmp_path / "g.png"}"')
    assert (tmp_path / "f.png").stat().st_size > 0 and (tmp_path / "g.png").exists()


# ---------------------------------------------------------------- the Python API
def test_python_api_helpers():
    foam = froth.honeycomb(2, 2, area=0.09)
    assert isinstance(foam, froth.Foam) and foam.n_bubbles == 4
    assert froth.voronoi(8, seed=1).n_bubbles == 8
    import io

    s = froth.run("honeycomb 2 3\ninfo", out=io.StringIO())
    assert isinstance(s, froth.Session) and s.results[-1]["bubbles"] == 6
    assert s.foam.pos.shape == (s.foam.n_points, 2)
    d = s.info()
    assert d["bubbles"] == 6  # methods return the same dicts the commands print


def test_json_session_emits_one_object_per_result():
    import io
    import json

    out, err = io.StringIO(), io.StringIO()
    s = froth.Session(json=True, out=out, err=err)
    s.run('honeycomb 2 2\nprint "hi"\ninfo\nhelp')
    rows = [json.loads(line) for line in out.getvalue().splitlines()]
    assert [r["command"] for r in rows] == ["honeycomb", "info"]
    assert "hi" in err.getvalue() and "Commands" in err.getvalue()


# ---------------------------------------------------------------- dynamics (kernel)
def test_relax_shear_record_modulus_yield(quiet, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    q = quiet()
    q.run("voronoi 16 seed 1 area 0.09\nset progress off\nrelax until 1e-2")
    q.run('record "s.csv"\nshear 0.4 rate 1\nrecord off\nstress\nt1\nmodulus window 0.05 0.3')
    rows = list(csv.reader(open(tmp_path / "s.csv")))
    assert rows[0] == list(COLUMNS) and len(rows) > 10
    series = q.session.series
    assert series["strain"][-1] == pytest.approx(0.4, abs=0.01)
    stress = [r for r in q.session.results if r["command"] == "stress"][-1]
    assert stress["strain"] == pytest.approx(0.4)
    mod = q.session.results[-1]
    assert mod["command"] == "modulus" and mod["G"] > 0
    (y,) = q.run("yield after 0.2")
    assert y["sigma_M"] >= y["sigma_Y"] - 3 * y["std"]


def test_consecutive_shears_make_one_series(quiet):
    q = quiet()
    q.run("voronoi 12 seed 2 area 0.09\nset progress off\nshear 0.1 rate 1")
    n1 = len(q.session.series["t"])
    q.run("shear 0.1 rate 1")
    s = q.session.series
    assert len(s["t"]) > n1 and s["strain"][-1] == pytest.approx(0.2, abs=0.01)
    q.run("relax 0.01")
    assert q.session.series_kind == "relax"
    assert len(q.session.series_by_kind["shear"]["t"]) == len(s["t"])


def test_oscillate_then_moduli(quiet):
    q = quiet()
    q.run("voronoi 12 seed 2 area 0.09\nset progress off\noscillate 0.05 10 cycles 3\nmoduli")
    m = q.session.results[-1]
    assert m["command"] == "moduli" and np.isfinite(m["G1"]) and np.isfinite(m["G2"])
    assert m["amp"] == 0.05 and m["omega"] == 10


def test_interrupting_the_kernel_raises_and_keeps_a_valid_foam(quiet):
    import threading

    q = quiet()
    q.run("voronoi 12 seed 2 area 0.09\nset progress off")
    timer = threading.Timer(0.2, q.session.interrupt.set)
    timer.start()
    with pytest.raises(FrothInterrupted):
        q.session.interpreter.run_text("relax 1e4")
    (info,) = q.run("info")
    assert info["euler"] == 0 and info["bubbles"] == 12


def test_settings_survive_pickle_and_copy():
    # a Settings travels to worker processes (scripts/paper --jobs, sweeps): pickling and
    # deep-copying must give equal, independent values (before the fix both recursed forever)
    s = Settings(E_hat=0.5, pressure="exact")
    s.set("dt", 2e-5)
    for t in (pickle.loads(pickle.dumps(s)), copy.deepcopy(s)):
        assert (t.E_hat, t.pressure, t.dt, t.get("lambda")) == (0.5, "exact", 2e-5, 1.0)
        t.E_hat = 2.0
        assert s.E_hat == 0.5


@pytest.mark.parametrize(
    "text,column,words",
    [
        # the lattice's refusals were put at the command (column 1), not at the value refused
        ("honeycomb 4 4 angle 45", 21, "angle 45.0 does not fit a hexagonal lattice"),
        ("honeycomb 3 4", 11, "so nx must be even, not 3"),
        ("honeycomb 4 3 angle 90", 13, "so ny must be even, not 3"),
        ("honeycomb 3 4 angle 60", 11, "so nx must be even, not 3"),
        ("voronoi 20 seed 1 mu2 5", 23, "mu2 5.0 is above this foam's unsmoothed mu2"),
    ],
)
def test_a_generator_s_refusal_points_at_the_value_refused(quiet, text, column, words):
    err = error_of(quiet(), text + "\n", "s.froth")
    assert words in err.message
    assert (err.loc.line, err.loc.column) == (1, column) and caret_column(err) == column
