"""Messages a Surface Evolver user meets (docs/surface-evolver.md): SE's commands and
keywords answered "froth has no X" with the nearest froth command, never a "did you mean"
guessed from the letters; ids 1-based wherever a user sees them."""

from __future__ import annotations

import io
import re
from pathlib import Path

import pytest

from froth.errors import FrothError
from froth.interp.context import edit_distance, suggest
from froth.interp.interpreter import command_names
from froth.interp.se import SE_ANSWERS
from froth.interp.session import Session

DOCS = Path(__file__).resolve().parent.parent / "docs"


def run(tmp_path: Path, text: str, name: str = "se.froth") -> Session:
    path = tmp_path / name
    path.write_text(text)
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.settings.set("progress", False)
    s.run_file(path)
    return s


def error(tmp_path: Path, text: str) -> FrothError:
    with pytest.raises(FrothError) as info:
        run(tmp_path, text)
    return info.value


def caret(err: FrothError) -> tuple[int, int]:
    """(line, column) of the error, checked against the caret line it prints."""
    shown = str(err).split("\n")
    assert shown[0].startswith(f"{err.loc}: ")
    assert shown[2] == "    " + " " * (err.loc.column - 1) + "^"
    return err.loc.line, err.loc.column


# (script, the message exactly, a piece of the hint, line, column): each the outcome a
# Surface Evolver user should get; the old ones were "did you mean continue?" (constraint),
# refine (define), quit (quantity), "unexpected end of input" (set E_hat). (g, r, q,
# hessian, histogram, printf, list, :=, +=, `if C then S`, `set body[i] target V` are froth
# commands now: tests/test_se_language.py)
CASES = [
    (
        # (a file that starts with `constraint 1` is a datafile, whose constraint needs its
        # formula: tests/test_walls.py; in a script the word gets this answer)
        "x = 1\nconstraint 1\n",
        "constraints are declared in a datafile, as in Surface Evolver (`constraint N` then "
        "`formula: LHS = RHS`, docs/scenes.md), not in a script",
        "constraint[N].fy",
        2,
        1,
    ),
    # define and quantity are froth commands now (tests/test_se_attributes.py,
    # tests/test_se_quantities.py): without a foam they say so
    ("define vertex attribute foo real\n", "there is no foam yet", "honeycomb NX NY", 1, 1),
    ("quantity q energy method edge_length\n", "there is no foam yet", "load a datafile", 1, 1),
    ("set E_hat\n", "set E_hat needs a value", "set E_hat VALUE", 1, 10),
    ("set E_hat", "set E_hat needs a value", "set E_hat VALUE", 1, 10),  # no newline: $END
    ("#define WW 3\n", None, "NAME = EXPR", 1, 1),
    # unset is a froth command now (tests/test_se_language.py): without a foam it says so
    ("unset body[1] target\n", "there is no foam yet", None, 1, 1),
    # an aggregate over a word that is not an element kind was "unknown function 'count'",
    # its hint listing the functions without count
    (
        "honeycomb 2 2\nprint count(segment, id)\n",
        "count(...) counts or sums over elements, and its first argument is not one",
        "count(edge, id)",
        2,
        7,
    ),
]


@pytest.mark.parametrize("script,message,hint,line,column", CASES)
def test_surface_evolver_words_get_froth_s_answer(tmp_path, script, message, hint, line, column):
    err = error(tmp_path, script)
    if message is not None:
        assert err.message == message
    else:  # the SE words froth lacks: the message says so, by its first word
        word = re.match(r"#?\w+", script.splitlines()[-1].split()[0]).group(0).lstrip("#")
        assert err.message.startswith("froth ") and word in err.message, err.message
    if hint is not None:
        assert hint in (err.hint or ""), err.hint
    assert "did you mean" not in str(err)  # never a guess from the letters
    assert caret(err) == (line, column)


def test_se_diffusion_points_at_froth_s_diffusion_setting(tmp_path):
    # the answer said "froth has no gas diffusion between bubbles" and pointed at the pressure
    # settings, though froth has `set diffusion K` (docs/coarsening.md); its hint must be a
    # command that runs and sets the constant it names
    err = error(tmp_path, "honeycomb 2 2\ndiffusion\n")
    assert "no gas diffusion" not in err.message
    assert "setting `diffusion`" in err.message
    assert "`set diffusion K`" in err.hint
    assert caret(err) == (2, 1)
    s = run(tmp_path, "honeycomb 2 2\nset diffusion 0.25\n", name="d.froth")
    assert s.settings.get("diffusion") == 0.25  # exactly the value given


def test_se_boundary_points_at_constraints_which_froth_has(tmp_path):
    # the answer said constraints were "planned"; froth reads them (docs/scenes.md)
    err = error(tmp_path, "honeycomb 2 2\nboundary\n")
    assert "planned" not in err.message and "constraint/boundary" not in err.message
    assert "`constraint N`" in err.hint and "docs/scenes.md" in err.hint
    assert caret(err) == (2, 1)


def test_se_read_of_a_command_file_points_at_include(tmp_path):
    # SE's `read "f.cmd"` was "unknown command 'read'"; froth's `include` is that command
    (tmp_path / "f.cmd").write_text("zz = 7\n")
    err = error(tmp_path, 'read "f.cmd"\n')
    assert err.message.startswith("froth has no read command") and caret(err) == (1, 1)
    assert '`include "FILE"`' in err.hint
    s = run(tmp_path, f'include "{tmp_path / "f.cmd"}"\n', name="i.froth")  # the hint works
    assert s.interpreter.globals["zz"] == 7.0


@pytest.mark.parametrize(
    "text,message,hint",
    [
        # SE's single-letter commands were "unknown command 't'" with the hint `help`; and `U`
        # (SE's conjugate-gradient toggle) was answered as `u`, equiangulation
        ("t 0.01", "froth has no t (Surface Evolver's: remove tiny edges)", "`l_min`"),
        ("l 0.1", "froth has no l (Surface Evolver's: subdivide long edges)", "`l_max`"),
        ("c", "froth has no c (Surface Evolver's: report the count of elements)", "`info`"),
        (
            "f 0.1",
            "froth has no f (Surface Evolver's: set the diffusion constant)",
            "`set diffusion K`",
        ),  # fmt: skip
        ("U", "unknown command 'U'", "`help` lists the commands"),
    ],
)
def test_se_single_letter_commands_get_froth_s_answer(tmp_path, text, message, hint):
    err = error(tmp_path, "honeycomb 2 2\n" + text + "\n")
    assert err.message == message and hint in err.hint and caret(err) == (2, 1)


def test_single_letters_still_name_variables_and_loop_counters(tmp_path):
    s = run(tmp_path, "t = 2\nc = t + 1\ns = 0\nfor i = 1 to 3 { s += i * c }\n")
    assert (s.interpreter.globals["c"], s.interpreter.globals["s"]) == (3.0, 18.0)


def test_an_edge_takes_an_article_that_fits(tmp_path):
    err = error(tmp_path, "honeycomb 2 2\nprint edge[1].foo\n")
    assert err.message == "an edge has no attribute 'foo'"  # was "a edge"
    err = error(tmp_path, "honeycomb 2 2\nprint film[1].foo\n")
    assert err.message == "a film has no attribute 'foo'"


def test_a_variable_may_still_be_named_like_an_se_command(tmp_path):
    # `q` and `g` are Surface Evolver commands, but `q = 2` is an assignment, not SE's quit
    s = run(tmp_path, "q = 2\ng = q + 1\n")
    assert (s.interpreter.globals["q"], s.interpreter.globals["g"]) == (2.0, 3.0)


@pytest.mark.parametrize(
    "typo,want",
    [
        ("relx", "relax"),
        ("stres", "stress"),
        ("voronio", "voronoi"),
        ("shaer", "shear"),
        ("rlax", "relax"),
        ("erlax", "relax"),
    ],
)
def test_a_typo_still_gets_its_command(typo, want):
    # one edit (a swap of neighbours counts as one) is a typo's likeness
    assert suggest(typo, command_names()) == f"did you mean {want}?"


@pytest.mark.parametrize("word", ["constraint", "volume", "ab", "attribute", "method"])
def test_a_word_without_a_typo_s_likeness_gets_no_guess(word):
    # constraint/continue differ by 5 edits; two letters are too few to guess from (define
    # and quantity, once the examples here, are commands now: `help define`)
    assert suggest(word, command_names()) is None


def test_edit_distance_counts_a_swap_as_one():
    assert edit_distance("shaer", "shear", 3) == 1
    assert edit_distance("define", "refine", 3) == 1
    assert edit_distance("constraint", "continue", 2) == 3  # capped: over 2 is all it says


def test_help_answers_an_se_word(tmp_path):
    err = error(tmp_path, "help V\n")
    assert err.message == "no help for 'V': froth has no V (Surface Evolver's vertex averaging)"
    assert "relax until TOL" in err.hint


def test_the_t1_log_names_films_and_bubbles_from_1(tmp_path):
    # defect 5: `t1 film[16]` reported `film: 15`; the log's ids are those of film[i] and
    # bubble[i]
    s = run(tmp_path, "voronoi 16 seed 1 area 0.09\nt1 film[16]\n")
    event = s.results[-1]["events"][-1]
    assert event["film"] == 16
    kernel = s.foam.t1_log[-1]  # the kernel keeps 0-based indices
    assert event["lost"] == [b + 1 for b in kernel.lost]
    assert event["gained"] == [b + 1 for b in kernel.gained]
    assert min(event["lost"] + event["gained"]) >= 1


def test_docs_surface_evolver_lists_every_word_of_the_table():
    page = (DOCS / "surface-evolver.md").read_text()
    # the first cell of every table row, each of its `...` spellings a row of its own
    rows = {
        w.strip()
        for m in re.finditer(r"^\| (`[^|]+)\|", page, flags=re.M)
        for w in re.findall(r"`([^`]+)`", m.group(1))
    }
    for word in SE_ANSWERS:
        assert any(word.lower() in re.split(r"[\s(\[,]+", r.lower()) for r in rows), word
    for word in ("g", "r", "u", "V", "hessian", "hessian_seek", "t1_edgeswap", "refine",
                 "list", "histogram", "printf", ":=", "+=", "foreach", "while", "if",
                 "set body", "constraint", "boundary", "quantity", "define", "#define",
                 "DIFFUSION", "dump", "load", "q"):  # fmt: skip
        spelled = re.compile(r"(^|\s)" + re.escape(word.lower()) + r"(\s|\[|\(|$)")
        assert any(spelled.search(r.lower()) for r in rows), word


@pytest.mark.integration
def test_froth_run_answers_an_se_command_file_with_exit_1_and_no_traceback(tmp_path):
    from conftest import froth_run

    script = tmp_path / "se.froth"
    script.write_text("honeycomb 2 2\nV\n")
    proc = froth_run("run", str(script), timeout=300)
    assert proc.returncode == 1  # a user error (docs/limits.md, exit codes)
    assert f"{script}:2:1: froth has no V" in proc.stderr
    assert "hint: `relax until TOL`" in proc.stderr and "Traceback" not in proc.stderr
