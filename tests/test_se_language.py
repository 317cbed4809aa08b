"""Surface Evolver's command language in froth (docs/surface-evolver.md): `:=`, `+=` ..., `if C then
S else S`, `while/foreach ... do S`, printf, list, histogram, g, hessian, r, q, t1_edgeswap,
SE's element names, attributes and edits, aggregates with an attribute and over nothing.
Run through the Session the CLI uses, at default settings."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from froth.errors import FrothError
from froth.interp.session import Session

SE = Path(__file__).resolve().parent / "data" / "se"


def run(tmp_path: Path, text: str) -> tuple[Session, str]:
    path = tmp_path / "se.froth"
    path.write_text(text)
    out = io.StringIO()
    s = Session(out=out, err=io.StringIO())
    s.settings.set("progress", False)
    s.run_file(path)
    return s, out.getvalue()


def error(tmp_path: Path, text: str) -> FrothError:
    with pytest.raises(FrothError) as info:
        run(tmp_path, text)
    err = info.value
    shown = str(err).split("\n")  # file:line:col, the line, the caret under the column
    assert shown[0].startswith(f"{err.loc}: ")
    assert shown[2] == "    " + " " * (err.loc.column - 1) + "^"
    return err


PLANE = f'load "{SE / "plane_froth.fe"}"\n'


def test_assignment_and_updates_are_exact(tmp_path):
    s, _ = run(tmp_path, "a := 3\na += 2\na *= 4\na -= 6\na /= 7\nb = 1\nb := b + 1\n")
    # ((3 + 2) * 4 - 6) / 7 = 2 exactly in binary floating point; b = 2
    assert s.interpreter.globals == {"a": 2.0, "b": 2.0}


def test_an_update_of_a_name_without_a_value_is_an_error_at_the_name(tmp_path):
    err = error(tmp_path, "zz += 1\n")
    assert err.message == "'zz' has no value yet: `zz += ...` updates a variable"
    assert (err.loc.line, err.loc.column) == (1, 1) and "zz := 0" in err.hint


def test_an_update_dividing_by_zero_is_an_error_at_the_operator(tmp_path):
    err = error(tmp_path, "a = 1\na /= 0\n")
    assert err.message == "division by zero" and (err.loc.line, err.loc.column) == (2, 3)


def test_if_then_else_and_do_bodies_run_one_statement_or_a_block(tmp_path):
    text = (
        "n = 0\n"
        "if 1 > 0 then n += 1 else n += 100\n"
        "if 1 < 0 then n += 100 else n += 10\n"
        "if 1 > 0 then if 1 < 0 then n += 1000 else n += 1000000\n"  # else: the inner if
        "while n < 1000020 do n += 5\n"
        "k = 0\n"
        "while k < 3 do { k += 1; n += 1 }\n"
        "if n > 0 { n += 0 } else { n = -1 }\n"  # froth's own spelling, unchanged
    )
    s, _ = run(tmp_path, text)
    # 1 + 10 + 1000000 = 1000011, then +5 until >= 1000020: 1000021, then +3
    assert s.interpreter.globals["n"] == 1000024.0
    assert s.interpreter.globals["k"] == 3.0


def test_foreach_do_one_statement_and_se_names(tmp_path):
    _, out = run(
        tmp_path,
        PLANE + 'foreach edge ee where ee.length > 0.5 do printf "%d ", ee.id\n'
        'printf "\\n%g %g %g\\n", body[1].volume, body[2].target, facet[1].area\n',
    )
    # plane_froth.fe: 7 unit edges, two unit-area bodies (targets 1)
    assert out.splitlines()[-2:] == ["1 2 3 4 5 6 7 ", "1 1 1"]


def test_printf_writes_what_c_writes(tmp_path):
    _, out = run(
        tmp_path,
        'printf "%5d|%-5d|%05.1f|%+.3e|%10.4g|%s|%%\\n", 42, 7, 3.14159, 12345.678, '
        '0.000123456, "text"\nprintf "%d %i\\t%E %G\\n", 5.7, -2.9, 3, 0.000012\n',
    )
    # the first line as SE 2.70 printed it (tests/data/se/cmds_plane.se.out); %d/%i of a
    # number that is not whole: its whole part, as C's conversion to int
    assert out == "   42|7    |003.1|+1.235e+04| 0.0001235|text|%\n5 -2\t3.000000E+00 1.2E-05\n"


@pytest.mark.parametrize(
    "text,message,column",
    [
        ('printf "%d %d\\n", 1\n', "printf: the format has more conversions than the 1 value(s) given", 8),
        ('printf "%d\\n", 1, 2\n', "printf: 2 values given, but the format has 1 conversion(s)", 19),
        ('printf "%s\\n", 3\n', "printf: %s takes a string, not a number", 16),
        ('printf "%d\\n", "a"\n', "printf: %d takes a number, not a string", 16),
        ('printf "%ld\\n", 3\n', "printf: froth has no conversion '%l'", 8),
    ],
)  # fmt: skip
def test_printf_errors_name_the_item_and_write_nothing(tmp_path, text, message, column):
    with pytest.raises(FrothError) as info:
        s, out = run(tmp_path, text)
    err = info.value
    assert err.message == message and (err.loc.line, err.loc.column) == (1, column)


def test_aggregates_take_se_s_attribute_and_give_se_s_values_over_nothing(tmp_path):
    _, out = run(
        tmp_path,
        PLANE + 'printf "%d %d\\n", count(edge where length > 0.5, id), count(vertex, x)\n'
        'printf "%.17g %.17g %g %g %d\\n", max(edge where length > 9, length), '
        "min(edge where length > 9, length), avg(edge where length > 9, length), "
        "sum(edge where length > 9, length), count(edge where length > 9, id)\n",
    )
    # SE 2.70: -9.9999999999999998e+37 (max), 9.9999999999999998e+37 (min), 0, 0, 0
    assert out.splitlines()[-2:] == ["7 6", "-9.9999999999999998e+37 9.9999999999999998e+37 0 0 0"]


def test_element_edits(tmp_path):
    s, out = run(
        tmp_path,
        PLANE + "vertex[1].x := 0.1\nvertex[1].y += 0.05\nset edge[7] tension 2\n"
        "set body[1] target 1.2\nbody[2].target *= 1.5\n"
        'printf "%.15g %.15g %.15g\\n", total_energy, body[1].target, body[2].target\n',
    )
    # as SE printed it for the same edits (cmds_plane.se.out: 7.85663647759314 after the
    # tension and the move); targets 1.2 and 1.5
    assert out.splitlines()[-1] == "7.85663647759314 1.2 1.5"
    assert tuple(s.foam.pos[0]) == (0.1, 0.05)


def test_an_edge_of_a_film_of_several_edges_names_the_film(tmp_path):
    err = error(tmp_path, PLANE + "set edge[1] tension 2\n")
    # plane_froth.fe: edges 1, 2, 3 are film 1 (the corners are points inside it)
    assert err.message == (
        "edge 1 is one of the 3 segments of film 1; froth has one equilibrium tension per film"
    )
    assert "set film[1].rest_tension 2" in err.hint and (err.loc.line, err.loc.column) == (2, 1)


def test_a_read_only_attribute_is_refused_with_what_can_be_set(tmp_path):
    err = error(tmp_path, PLANE + "body[1].volume := 2\n")
    assert err.message == "bubble[1].area cannot be set"
    assert "body[i].target" in err.hint and (err.loc.line, err.loc.column) == (2, 9)


def test_unset_frees_a_bubble_and_set_holds_it_again(tmp_path):
    # SE's `unset body[1] target`: the bubble keeps no target (froth: target_area 0)
    s, out = run(tmp_path, PLANE + "unset body[1] target\nprint body[1].target\n")
    assert s.foam.target_area[0] == 0.0 and s.foam.target_area[1] > 0.0
    assert out.splitlines()[-1] == "0"
    s, _ = run(tmp_path, PLANE + "unset body target\nset body[2] target 0.5\n")
    assert list(s.foam.target_area) == [0.0, 0.5]
    s, _ = run(tmp_path, PLANE + "foreach body bb where bb.id == 2 do unset bb target\n")
    assert s.foam.target_area[1] == 0.0 and s.foam.target_area[0] > 0.0


def test_unset_of_anything_but_a_target_is_refused_at_its_word(tmp_path):
    err = error(tmp_path, PLANE + "unset vertex[1] fixed\n")
    assert err.message == "unset frees a bubble's target area only, not vertex fixed"
    assert "unfix vertex[ID]" in err.hint and (err.loc.line, err.loc.column) == (2, 17)
    err = error(tmp_path, PLANE + "unset body[1] tension\n")
    assert err.message == "unset frees a bubble's target area only, not a bubble's tension"


def test_list_and_histogram_print_se_s_tables(tmp_path):
    _, out = run(tmp_path, PLANE + "list vertex[3]\nlist facet\nhistogram(edge, length)\n")
    # SE 2.70's output for plane_froth.fe (list facet as measured: `list facet` in SE)
    assert out.splitlines()[-6:] == [
        "// Id               X                Y",
        "  3                  2                 0",
        "// Id    edges",
        "  1   7 1 2 3 /*area 1*/",
        "  2   4 5 6 -7 /*area 1*/",
        "         1 -          1     7",
    ]


def test_g_iterates_froth_s_minimiser_to_rest(tmp_path):
    # (the mesh lengths the minimum was measured at, set: by default they follow the foam)
    s, out = run(tmp_path, PLANE + "set l_min 0.021\nset l_max 0.12\ng 40\n")
    lines = out.splitlines()
    # Newton converges well before 40 iterations and says so; the energy falls from 7
    assert lines[-1].startswith("g: converged (force residual")
    energies = [float(ln.split()[-1]) for ln in lines if ". energy:" in ln]
    assert all(b <= a + 1e-12 for a, b in zip(energies, energies[1:], strict=False))
    # froth's minimum of this mesh (interior points move along the normal only): measured
    assert energies[-1] == pytest.approx(6.82266429847244, rel=1e-12)


def test_g_takes_a_whole_count(tmp_path):
    err = error(tmp_path, PLANE + "g 0\n")
    assert err.message == "g takes a whole number of iterations 1..1000000, not 0"


def test_q_quits_and_r_refines(tmp_path):
    s, out = run(tmp_path, PLANE + "r\nprint count(edge)\nq\nprint 99\n")
    assert out.splitlines()[-1] == "14"  # 7 edges halved; nothing after q
    assert s.quit_requested


def test_t1_edgeswap_swaps_the_film_of_the_edge(tmp_path):
    s, out = run(tmp_path, "honeycomb 2 2\nff = edge[1].film\nt1_edgeswap edge[1]\n")
    event = s.results[-1]["events"][-1]
    # the swap of the film edge 1 was part of, reported as `t1 film[F]` reports it
    assert s.results[-1]["count"] == 1 and event["film"] == s.interpreter.globals["ff"]


def test_a_command_defined_with_colon_equals_runs_by_its_name(tmp_path):
    s, out = run(tmp_path, PLANE + 'gogo := { r; printf "%d\\n", count(edge, id) }\ngogo\ngogo\n')
    # SE prints 14 and 28 for the same file (each `r` doubles the 7 edges)
    assert [ln for ln in out.splitlines() if ln.isdigit()] == ["14", "28"]
    assert "gogo" in s.interpreter.procedures


def test_se_repetition_counts_run_a_block_or_a_command_n_times(tmp_path):
    # SE's `{ ... } N` and `gogo N` (its manual, "Command repetition") were parse errors
    # ("unexpected '{'", "unknown command 'gogo'" for a command defined a line before); each
    # `r` doubles plane_froth.fe's 7 edges, as in the test above: SE prints 14, 28, then 56, 112
    s, out = run(
        tmp_path,
        PLANE + 'gogo := { r; printf "%d\\n", count(edge, id) }\ngogo 2\n'
        '{ r; printf "%d\\n", count(edge, id) } 2\nk = 0\n{ k += 1 } 0\n{ k += 1; k *= 3 } 2 * 2\n',
    )
    assert [ln for ln in out.splitlines() if ln.isdigit()] == ["14", "28", "56", "112"]
    assert s.interpreter.globals["k"] == 120.0  # ((((0+1)3+1)3+1)3+1)3: four passes, none for 0
    # SE's `r 2` (a single-letter command with a count) was "unexpected '2' in `refine`"
    s, out = run(tmp_path, PLANE + 'r 2\nprintf "%d\\n", count(edge, id)\nr = 5\nr\nrefine 1\n'
                 'printf "%d %g\\n", count(edge, id), r\n')  # fmt: skip
    assert [ln for ln in out.splitlines() if ln[:1].isdigit()] == ["28", "112 5"]


@pytest.mark.parametrize(
    "text,message,column",
    [
        ("{ print 1 } 2.5\n", "the repeat count must be a whole number, not 2.5", 13),
        ("{ print 1 } -1\n", "the repeat count must be at least 0, not -1", 13),
        ("{ print 1 }\n", "a `{ }` block alone is not a statement", 12),
        ("x = 1; { print 1 }; print 2\n", "a `{ }` block alone is not a statement", 19),
    ],
)
def test_a_repetition_count_s_errors_point_at_it(tmp_path, text, message, column):
    err = error(tmp_path, text)
    assert err.message.startswith(message) and (err.loc.line, err.loc.column) == (1, column)


def test_list_takes_se_s_plurals(tmp_path):
    # `list vertices` was "'vertices' is not an element of a foreach": SE's plural is the list
    # of every element, the same table line for line as the singular's
    for plural, singular in (("vertices", "vertex"), ("edges where length > 0.5", "edge where "
                             "length > 0.5"), ("bodies", "body"), ("Facets", "facet")):  # fmt: skip
        _, many = run(tmp_path, PLANE + f"list {plural}\n")
        _, one = run(tmp_path, PLANE + f"list {singular}\n")
        assert many == one and len(many.splitlines()) >= 2, (plural, many)
    s, out = run(tmp_path, PLANE + "vertices = 2\nprint vertices\n")  # still a variable's name
    assert s.interpreter.globals["vertices"] == 2.0
    err = error(tmp_path, PLANE + "foreach edge ee where id == 1 do list ee where id > 0\n")
    assert "takes no `where`" in err.message and (err.loc.line, err.loc.column) == (2, 48)


def test_a_colon_equals_to_a_value_is_still_an_assignment(tmp_path):
    s, _ = run(tmp_path, "gogo := 2 * 3\n")
    assert s.interpreter.globals["gogo"] == 6.0


def test_foreach_without_a_name_reads_attributes_bare(tmp_path):
    _, out = run(
        tmp_path,
        PLANE + 'foreach edge where length > 0.5 do printf "%d ", id\nprintf "\\n"\n'
        'foreach vertex where x > 1.5 do { printf "%g %g\\n", x, y; break }\n',
    )
    # SE prints the 7 edge ids for the first (all are unit edges); vertex 3 is (2, 0)
    assert out.splitlines()[-2:] == ["1 2 3 4 5 6 7 ", "2 0"]


def test_se_command_words_may_still_name_variables(tmp_path):
    s, _ = run(tmp_path, "printf = 2\nhistogram = 3\nlist = 4\nhessian = 5\nt1_edgeswap = 6\n")
    assert s.interpreter.globals == {
        "printf": 2.0, "histogram": 3.0, "list": 4.0, "hessian": 5.0, "t1_edgeswap": 6.0
    }  # fmt: skip


@pytest.mark.parametrize("word,resumes", [("hessian", True), ("hessian_seek", True), ("g", False)])
def test_a_relax_checkpoint_resumes_into_hessian_only(tmp_path, word, resumes, monkeypatch):
    # a checkpoint taken inside hessian's `relax until` names the protocol "relax"; resuming,
    # the statement it returns to is the hessian (froth.interp.interpreter._finish_protocol)
    from froth.interp.commands import COMMANDS
    from froth.interp.interpreter import parse

    s = Session(out=io.StringIO(), err=io.StringIO())
    finished = []
    monkeypatch.setattr(s, "resume_protocol", lambda state: finished.append(state) or {})
    interp = s.interpreter
    interp.resume_protocol = {"call": {"command": "relax"}}
    tree = parse(word).children[0]
    if resumes:
        interp._finish_protocol(COMMANDS[word], tree)
        assert finished == [{"call": {"command": "relax"}}]
    else:
        with pytest.raises(FrothError) as info:
            interp._finish_protocol(COMMANDS[word], tree)
        assert info.value.message == (
            "cannot resume: the checkpoint was taken in a relax, and this statement is a g"
        )


@pytest.mark.integration
def test_froth_run_of_an_se_command_file(tmp_path):
    import json
    import shutil
    import subprocess

    from conftest import froth_env, froth_exe

    shutil.copy(SE / "plane_froth.fe", tmp_path)
    good = tmp_path / "good.froth"
    good.write_text(
        'load "plane_froth.fe"\nnn := 2\nnn += 1\n'
        'if nn == 3 then printf "%d edges\\n", count(edge, id) else printf "wrong\\n"\nenergy\n'
    )
    bad = tmp_path / "bad.froth"
    bad.write_text('load "plane_froth.fe"\nprintf "%d %d\\n", 1\n')
    run = [*froth_exe(), "run"]
    ok = subprocess.run(
        [*run, str(good), "--json"], capture_output=True, text=True, timeout=300,
        env=froth_env(), cwd=tmp_path,
    )  # fmt: skip
    assert ok.returncode == 0, ok.stderr
    # --json: stdout is JSON only (the energy result), printf's text goes to stderr
    assert [json.loads(ln)["command"] for ln in ok.stdout.splitlines()] == ["energy"]
    assert "7 edges\n" in ok.stderr
    err = subprocess.run(
        [*run, str(bad)], capture_output=True, text=True, timeout=300, env=froth_env(),
        cwd=tmp_path,
    )  # fmt: skip
    assert err.returncode == 1  # a user error (docs/limits.md, exit codes)
    assert f"{bad}:2:8: printf: the format has more conversions than the 1 value(s) given" in (
        err.stderr
    )
    assert '    printf "%d %d\\n", 1\n           ^' in err.stderr
    assert "Traceback" not in err.stderr


@pytest.mark.parametrize(
    "text,message,column",
    [
        ("x +=\n", "`x +=` needs a value after it", 5),
        ("vertex[1].x :=\n", "`vertex[1].x :=` needs a value after it", 15),
        ("stress.sxy := 2\n", "'stress.sxy' cannot take :=", 1),
        ("energy += 1\n", "'energy' cannot take +=", 1),
        ("set body[3] target\n", "`set body[3] target` needs a value", 19),
        ("x += )\n", "unexpected ')'", 6),  # an error in the value: the parser's own
        ("if 1 then\n", "unexpected end of line in `if`", 10),
    ],
)
def test_malformed_se_statements_are_located_with_what_is_missing(tmp_path, text, message, column):
    err = error(tmp_path, text)
    assert err.message == message and (err.loc.line, err.loc.column) == (1, column)


def test_list_and_t1_edgeswap_take_a_foreach_name(tmp_path):
    _, out = run(tmp_path, PLANE + "foreach edge ee where ee.id < 3 do list ee\n")
    # as SE 2.70 prints the same loop on plane_froth.fe: the header before each edge
    assert out.splitlines()[-4:] == [
        "// Id    endpoints",
        "  1       5    6     /*length 1*/  surfactant  1",
        "// Id    endpoints",
        "  2       6    1     /*length 1*/  surfactant  1",
    ]
    s, _ = run(
        tmp_path,
        "honeycomb 2 2\nff = edge[1].film\nforeach edge ee where ee.id == 1 do "
        "{ t1_edgeswap ee; break }\n",
    )
    assert s.results[-1]["count"] == 1
    assert s.results[-1]["events"][-1]["film"] == s.interpreter.globals["ff"]


def test_g_reaches_surface_evolver_s_minimum_of_the_torus(tmp_path):  # about 5 s
    # torus6.fe (every film one edge, l_min 0.001: steps of at most 0.0005) reaches SE's
    # energy at rest (3.47099676426892, tests/data/se/cmds_torus.se.out) after 368
    # iterations (measured); the residual bar 1e-10 leaves the energy at rounding
    s, out = run(tmp_path, f'load "{SE / "torus6.fe"}"\ng 1000\n')
    lines = out.splitlines()
    assert lines[-1].startswith("g: converged")
    count = sum(". energy:" in ln for ln in lines)
    assert 300 < count < 450, count  # about 368: the trust radius sets the pace
    assert float(lines[-2].split()[-1]) == pytest.approx(3.47099676426892, rel=1e-13)


@pytest.mark.parametrize("text,column", [("procedure r { print 1 }\n", 11), ("q := { r }\n", 1)])
def test_a_procedure_may_not_take_the_name_of_se_s_q_or_r(tmp_path, text, column):
    # `r` and `q` run refine and quit now: a procedure of that name could never be called
    err = error(tmp_path, text)
    name = "r" if text.startswith("procedure") else "q"
    assert err.message == f"'{name}' is a command; choose another procedure name"
    assert (err.loc.line, err.loc.column) == (1, column)
