"""The datafile layer: the shared expression grammar, .froth and Surface Evolver .fe loading,
and the load-time checks (each asserts the message, file:line:col and the caret line)."""

from __future__ import annotations

import math

import pytest
from lark import Lark

from froth.errors import FrothError
from froth.lang.expr import evaluate, evaluate_text, parse

# ---------------------------------------------------------------- expressions


@pytest.mark.parametrize(
    "text, value",
    [
        ("1 + 2*3", 7.0),
        ("2^3^2", 512.0),  # right associative
        ("2**3", 8.0),
        ("-2^2", -4.0),  # power binds tighter than unary minus
        ("2^-1", 0.5),
        ("1e-4 * 2", 2e-4),
        (".5", 0.5),
        ("2.5E+3", 2500.0),
        ("(1 + 2) * 3", 9.0),
        ("10 / 4", 2.5),
        ("7 - 2 - 1", 4.0),  # left associative
        ("sqrt(16) + abs(-2)", 6.0),
        ("max(1, 5, 3) - min(4, 2)", 3.0),
        ("atan2(1, 1) * 4", math.pi),
        ("exp(log(3))", 3.0),
        ("sin(pi/2) + cos(0) + tan(0)", 2.0),
        ("e", math.e),
    ],
)
def test_expression_values(text, value):
    # exact except for transcendental round-off, which stays within 4 ulp of the value
    assert evaluate_text(text) == pytest.approx(value, rel=1e-15, abs=0)


def test_expression_names_come_from_env_and_shadow_constants():
    assert evaluate_text("L/2 + e", {"L": 3.0, "e": 1.0}) == 2.5


@pytest.mark.parametrize(
    "text, message, column",
    [
        ("1 + foo", "unknown name 'foo'", 5),
        ("2 * bar(1)", "unknown function 'bar'", 5),
        ("sqrt(1, 2)", "sqrt takes 1 argument, not 2", 1),
        ("1 / (2 - 2)", "division by zero", 6),
        ("sqrt(-1)", "sqrt(-1) is not defined", 1),
        ("exp(1000)", "exp(1000) is not defined", 1),
        ("10^400", "the power is too large", 1),
        ("10^300 * 10^300", "not a finite number", 1),
        ("1 +", "not an arithmetic expression", 3),
    ],
)
def test_expression_errors_have_location_and_caret(text, message, column):
    with pytest.raises(FrothError) as info:
        evaluate_text(text, file="x.froth")
    err = info.value
    assert message in err.message
    assert (err.loc.file, err.loc.line, err.loc.column) == ("x.froth", 1, column)
    lines = str(err).splitlines()
    assert lines[0].startswith(f"x.froth:1:{column}: ")
    assert lines[2] == "    " + " " * (column - 1) + "^"


def test_expression_rules_import_into_another_grammar():
    """The command grammar imports `expr`; the prefixed trees it gets must still evaluate."""
    from froth.lang.expr import grammar_path

    grammar = """
        start: "print"i expr ("," value)*
        %import .expr (expr, value, NAME, NUMBER)
        %import common.WS
        %ignore WS
    """
    here = grammar_path("expr.lark").parent
    parser = Lark(grammar, parser="lalr", import_paths=[str(here)], propagate_positions=True)
    tree = parser.parse("print 1 + x*2, -3^2")
    assert str(tree.children[0].data) == "expr__add"
    assert [evaluate(c, {"x": 2.0}) for c in tree.children] == [5.0, -9.0]


def test_value_rule_reads_two_values_where_expr_reads_a_difference():
    assert parse("0.5 -0.25").data == "sub"
    assert evaluate(parse("-L/2", start="value"), {"L": 3.0}) == -1.5
    with pytest.raises(FrothError):
        parse("0.5 -0.25", start="value")


# ---------------------------------------------------------------- datafiles

from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from froth.lang.datafile import is_datafile, load, loads  # noqa: E402
from froth.mesh.geometry import bubble_areas  # noqa: E402
from froth.settings import Settings  # noqa: E402

DATA = Path(__file__).parent / "data"
# Surface Evolver's own examples, copied from the Debian package evolver-doc (tests/data/se/).
SE_DOC = Path("/usr/share/doc/evolver/examples")
SE_FILES = sorted(DATA.glob("*.fe"))  # our own hand-written ones (tests/data/se: test_se_files)
GRAIN = DATA / "se" / "100grain.fe"
BRICKS = (DATA / "bricks.froth").read_text()


@pytest.mark.skipif(
    not (SE_DOC / "100grain.fe").is_file(),
    reason="apt-get update && apt-get install -y evolver-doc (to check tests/data/se against it)",
)
def test_the_surface_evolver_examples_are_the_packaged_ones():
    copies = [p for p in sorted((DATA / "se").glob("*.fe")) if (SE_DOC / p.name).is_file()]
    assert GRAIN in copies
    for p in copies:
        assert p.read_bytes() == (SE_DOC / p.name).read_bytes(), p.name


@pytest.mark.parametrize("path", SE_FILES, ids=lambda p: p.name)
def test_every_surface_evolver_example_loads(path):
    """Every .fe of our own in tests/data loads."""
    result = load(path)
    foam = result.foam
    assert result.format == "fe"
    assert foam.n_bubbles > 0
    if foam.torus:
        # the areas tile the box: build_foam checks this to 1e-8, here it is round-off only
        assert bubble_areas(foam).sum() == pytest.approx(foam.box_area, rel=1e-12)
        assert foam.euler == 0


def test_100grain_is_100_bubbles_on_the_unit_torus():
    result = load(GRAIN)
    foam = result.foam
    assert (foam.n_vertices, foam.n_films, foam.n_bubbles) == (200, 300, 100)
    assert foam.n_points == 200 and foam.n_segments == 300  # one segment per film
    assert foam.euler == 0
    np.testing.assert_array_equal(foam.periods, np.eye(2))
    areas = bubble_areas(foam)
    # SE's wrap convention (+ moves the head by +1 period) makes the areas tile the box;
    # the file's coordinates have 6 decimals, so the sum is 1 up to round-off
    assert areas.sum() == pytest.approx(1.0, abs=1e-12)
    assert areas.min() > 0
    # no body has a volume: as in Surface Evolver every grain is free (no target area: 0)
    np.testing.assert_array_equal(foam.target_area, np.zeros(100))
    assert np.all(foam.film_left >= 0) and np.all(foam.film_right >= 0)
    assert result.commands == "" and result.settings == {}


def test_100grain_lists_what_it_ignored_with_line_numbers():
    ignored = load(GRAIN).ignored
    words = [entry.split(": ", 1)[1].split()[0] for entry in ignored]
    assert words == ["autopop", "autochop", "area_normalization", "scale", "clipped"]
    lines = [int(entry.split(": ", 1)[0].rsplit(":", 1)[1]) for entry in ignored]
    assert lines == [15, 16, 17, 18, 730]
    assert ignored[0] == f"{GRAIN}:15: autopop (Surface Evolver setting, ignored)"
    assert ignored[-1].endswith("clipped (Surface Evolver command, ignored)")


def test_the_opposite_wrap_convention_would_not_tile_the_box():
    """Guards the sign convention: with + and - swapped the 100grain areas no longer add up."""
    lines = GRAIN.read_text().split("\n")
    start = lines.index("EDGES")
    end = lines.index("FACES")
    swap = str.maketrans("+-", "-+")
    lines[start:end] = [s.translate(swap) for s in lines[start:end]]
    with pytest.raises(FrothError) as info:
        loads("\n".join(lines), "flipped.fe")
    assert "area" in info.value.message


def test_bricks_loads_with_parameters_settings_and_commands():
    result = load(DATA / "bricks.froth")
    foam = result.foam
    assert result.format == "froth"
    assert (foam.n_vertices, foam.n_films, foam.n_bubbles, foam.euler) == (8, 12, 4, 0)
    np.testing.assert_array_equal(foam.periods, [[2.0, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(bubble_areas(foam), 0.5, rtol=0, atol=1e-15)  # exact bricks
    assert result.parameters == {"W": 2.0, "H": 1.0}
    assert result.settings == {"E_hat": 0.5, "pressure": "exact"}
    assert Settings(**result.settings).changed() == {"E_hat": 0.5, "pressure": "exact"}
    assert result.commands == 'print "loaded"\n'
    assert result.commands_line == 43
    assert BRICKS.split("\n")[result.commands_line - 1] == 'print "loaded"'
    # positions from expressions: vertex 4 is at 0.75*W
    assert foam.pos[3].tolist() == [1.5, 0.0]
    # the two spellings of a wrap give the same segment vectors: edges 4 (+ *) and 8 (1 0)
    np.testing.assert_array_equal(foam.seg_wrap[[3, 7]], [[1, 0], [1, 0]])


def test_keywords_are_case_insensitive_and_comments_keep_line_numbers():
    text = BRICKS.replace("vertices", "VERTICES").replace("torus", "Torus")
    text = text.replace("faces\n", "/* two\nlines */ FACES // here\n")
    result = loads(text, "mixed.froth")
    assert result.foam.n_bubbles == 4
    assert result.commands_line == 44  # one more line than bricks.froth


def test_commands_on_the_read_line_keep_their_columns():
    text = BRICKS.replace('read\nprint "loaded"\n', "read print 1\n")
    result = loads(text, "x.froth")
    assert result.commands_line == 42
    assert result.commands.strip() == "print 1"
    assert result.commands.index("print") == 5  # column 6, where it is in the file


def test_a_datafile_without_read_has_no_commands():
    text = BRICKS.split("read")[0]
    result = loads(text)
    assert (result.commands, result.commands_line) == ("", 0)


@pytest.mark.parametrize(
    "text, verdict",
    [
        (BRICKS, True),
        ("// a comment\n\nvertices\n1 0 0\n", True),
        ("STRING\nSPACE_DIMENSION 2\n", True),
        ("E_hat 0.5\nread\nvoronoi 10 seed 1\n", True),
        ("/* c */ parameter L = 1\n", True),
        ("voronoi 10 seed 1\nrelax 1\n", False),
        ("set E_hat 0.5\n", False),
        ("E_hat = 0.5\n", False),  # an assignment, a command
        ("time 1.5\nvertices\n", True),
        ("time\n", False),
        ("strain = 2\n", False),
        ("", False),
        ("// only a comment\n", False),
    ],
)
def test_is_datafile(text, verdict):
    assert is_datafile(text) is verdict


def test_a_command_script_is_not_loaded_as_a_datafile():
    with pytest.raises(FrothError) as info:
        loads("\nvoronoi 10 seed 1\n", "s.froth")
    assert "command script" in info.value.message
    assert (info.value.loc.line, info.value.loc.column) == (2, 1)


def test_se_density_and_surfactant_attributes_and_ignored_attributes():
    text = """STRING
SPACE_DIMENSION 2
define edge attribute surfactant real
define vertex attribute weight real
vertices
1 0 0 fixed
2 1 0 fixed weight 3
edges
1 1 2 density 2 surfactant 0.25 color 5
2 2 1 color 3
read
"""
    result = loads(text, "a.fe")
    foam = result.foam
    assert foam.film_tension.tolist() == [2.0, 1.0]  # density is SE's name for tension
    assert foam.seg_mass[0] == 0.25
    assert [e.split(": ", 1)[1] for e in result.ignored] == ["edge attribute color (ignored)"]
    # a user attribute: read (tests/test_se_attributes.py), 0 where not given
    assert foam.attributes[("vertex", "weight")].tolist() == [0.0, 3.0]


def test_se_body_volume_sets_the_target_area():
    text = BRICKS.split("read")[0].replace(" area 0.5", "")
    text = "STRING\nSPACE_DIMENSION 2\n" + text + "bodies\n1 1 volume 0.4\n2 2\n"
    foam = loads(text, "b.fe").foam
    assert foam.target_area.tolist() == [0.4, 0.5, 0.5, 0.5]


# ---------------------------------------------------------------- load checks

MESH = BRICKS.split("read")[0]


def line_of(text: str, fragment: str) -> int:
    """1-based number of the first line that starts with ``fragment``."""
    return next(i for i, s in enumerate(text.split("\n"), 1) if s.startswith(fragment))


def load_error(text: str, file: str = "bad.froth") -> FrothError:
    with pytest.raises(FrothError) as info:
        loads(text, file)
    return info.value


def assert_located(err: FrothError, text: str, line: int, column: int, file: str = "bad.froth"):
    assert (err.loc.file, err.loc.line, err.loc.column) == (file, line, column)
    shown = str(err).split("\n")
    assert shown[0].startswith(f"{file}:{line}:{column}: ")
    assert shown[1] == "    " + text.split("\n")[line - 1]
    assert shown[2] == "    " + " " * (column - 1) + "^"


def replace_line(text: str, start: str, new: str) -> str:
    lines = text.split("\n")
    k = line_of(text, start) - 1
    lines[k] = new
    return "\n".join(lines)


def test_check_unknown_keyword_in_the_header():
    text = MESH.replace("torus\n", "torus\nfrobnicate 3\n")
    err = load_error(text)
    assert "unknown keyword or setting 'frobnicate'" in err.message
    assert_located(err, text, line_of(text, "frobnicate"), 1)


def test_check_unknown_keyword_in_a_section():
    text = MESH.replace("edges\n", "edges\n  tensions 3\n")
    err = load_error(text)
    assert err.message == "unknown keyword 'tensions' in edges"
    assert err.hint == "did you mean tension?"
    assert_located(err, text, line_of(text, "  tensions"), 3)


def test_check_misspelt_setting_suggests_the_name():
    text = MESH.replace("E_hat 0.5", "E_hta 0.5")
    err = load_error(text)
    assert "unknown keyword or setting 'E_hta'" in err.message
    assert "E_hat" in err.hint
    assert_located(err, text, line_of(text, "E_hta"), 1)


def test_check_unknown_element_attribute():
    text = replace_line(MESH, "6 6 7", "6 6 7 tension 1 colour 2")
    err = load_error(text)
    assert "unknown edge attribute 'colour'" in err.message
    assert_located(err, text, line_of(text, "6 6 7"), 17)


def test_check_undefined_vertex_id():
    text = replace_line(MESH, "10 3 7", "10 3 77")
    err = load_error(text)
    assert err.message == "edge 10 uses undefined vertex 77"
    assert_located(err, text, line_of(text, "10 3 77"), 1)


def test_check_undefined_edge_id():
    text = replace_line(MESH, "3 6 7 12", "3 6 7 13 -3 -2 -11")
    err = load_error(text)
    assert err.message == "face 3 uses undefined edge 13"
    assert_located(err, text, line_of(text, "3 6 7 13"), 1)


@pytest.mark.parametrize(
    "section, line, message",
    [
        ("vertices", "5 0 0", "duplicate vertex id 5"),
        ("edges", "5 1 5", "duplicate edge id 5"),
        ("faces", "2 3 4 9 -8 -7 -10", "duplicate face id 2"),
    ],
)
def test_check_duplicate_id(section, line, message):
    # the duplicate goes last in its section, so the error is at the second definition
    lines = MESH.split("\n")
    end = next(i for i in range(line_of(MESH, section), len(lines)) if lines[i] == "")
    lines.insert(end, line)
    text = "\n".join(lines)
    err = load_error(text)
    assert err.message == message
    assert_located(err, text, end + 1, 1)


def test_check_face_loop_does_not_close():
    text = replace_line(MESH, "1 1 2 10", "1 1 2 10 -6 -9 -5")
    err = load_error(text)
    assert err.message.startswith("face 1 does not close: edge -6 ends at vertex 6")
    assert_located(err, text, line_of(text, "1 1 2 10"), 1)


def test_check_face_loop_does_not_close_through_its_wraps():
    text = replace_line(MESH, "4 4 1", "4 4 1 * *")  # edge 4 loses its wrap
    err = load_error(text)
    assert err.message == (
        "face 2 does not close through its wraps (they add up to (-1, 0), not (0, 0))"
    )
    assert_located(err, text, line_of(text, "2 3 4 9"), 1)


def test_check_film_used_twice_in_the_same_direction():
    text = replace_line(MESH, "4 8 5 11", "4 6 7 12 -3 -2 -11")  # face 4 copies face 3
    err = load_error(text)
    assert err.message == "face 4 uses the film of edge 6 in the same direction as face 3"
    assert_located(err, text, line_of(text, "4 6 7 12"), 1)


def test_check_film_on_only_one_face_on_a_torus():
    text = replace_line(MESH, "4 8 5 11", "")  # drop face 4
    err = load_error(text)
    assert err.message.startswith("the film of edge 1 is on 1 face(s)")
    assert_located(err, text, line_of(text, "1 1 2"), 1)


def test_check_euler_characteristic_on_a_torus():
    # bricks 1 and 4 merged into one face through their shared vertex 1: every film still
    # borders faces once each way and the areas still add up, but V - E + F = 8 - 12 + 3
    merged = "1 1 2 10 -6 -5 -9 -4 -12 8 5 11 -1"
    text = replace_line(replace_line(MESH, "4 8 5 11", ""), "1 1 2 10", merged)
    err = load_error(text)
    assert err.message == "V - E + F = 8 - 12 + 3 = -1; on a torus it must be 0"
    assert_located(err, text, line_of(text, "faces"), 1)  # the faces keyword


def test_check_areas_add_up_to_the_box_area():
    # the same bricks in a box half as wide, with wraps of 2 so the films keep their shape:
    # a double cover, Euler 0, but the areas add up to twice the box
    text = MESH.replace("W 0\n", "W/2 0\n")
    text = replace_line(text, "4 4 1", "4 4 1 2 0")
    text = replace_line(text, "8 8 5", "8 8 5 2 0")
    err = load_error(text)
    assert err.message == "the bubble areas add up to 2 but the box area is 1"
    assert_located(err, text, line_of(text, "faces"), 1)


def test_check_negative_area():
    text = "vertices\n1 0 0\n2 1 0\n3 0 1\nedges\n1 1 2\n2 2 3\n3 3 1\nfaces\n1 -3 -2 -1\n"
    err = load_error(text)
    assert err.message == "face 1 has area -0.5; a bubble's area must be positive"
    assert "counter-clockwise" in err.hint
    assert_located(err, text, 10, 1)


def test_check_zero_area():
    text = "vertices\n1 0 0\n2 1 0\nedges\n1 1 2\n2 2 1\nfaces\n 7 1 2\n"
    err = load_error(text)
    assert err.message == "face 7 has area 0; a bubble's area must be positive"
    assert_located(err, text, 8, 2)


def test_check_zero_target_area():
    text = replace_line(MESH, "4 8 5 11", "4 8 5 11 -1 -4 -12 area 0")
    err = load_error(text)
    assert err.message == "face 4 has target area 0.0; it must be positive"
    assert_located(err, text, line_of(text, "4 8 5 11"), 1)


def test_check_non_numeric_value():
    text = replace_line(MESH, "7 1 H/2", "7 1 HH/2")
    err = load_error(text)
    assert err.message.startswith("y of vertex 7: unknown name 'HH'")
    assert "W, H" in err.hint or "H, W" in err.hint
    assert_located(err, text, line_of(text, "7 1 HH"), 5)


def test_check_non_numeric_setting():
    text = MESH.replace("E_hat 0.5", "E_hat lots")
    err = load_error(text)
    assert err.message == "setting E_hat needs a number, not 'lots'"
    assert_located(err, text, line_of(text, "E_hat"), 7)


def test_check_bad_setting_value():
    text = MESH.replace("pressure exact", "pressure vacuum")
    err = load_error(text)
    assert err.message == "setting pressure must be one of gas, exact, not 'vacuum'"
    assert_located(err, text, line_of(text, "pressure"), 10)


def test_check_garbage_character():
    text = replace_line(MESH, "3 W/2 0", "3 W/2 0 @")
    err = load_error(text)
    assert err.message.startswith("unexpected character '@'; expected a vertex")
    assert_located(err, text, line_of(text, "3 W/2 0"), 9)


def test_check_three_coordinates():
    text = replace_line(MESH, "3 W/2 0", "3 W/2 0 0")
    err = load_error(text)
    assert err.message == (
        "unexpected '0'; a vertex has two coordinates, x and y; froth reads 2D files only"
    )
    assert_located(err, text, line_of(text, "3 W/2 0"), 9)


def test_check_a_wrap_needs_two_parts():
    text = replace_line(MESH, "4 4 1", "4 4 1 +")
    err = load_error(text)
    assert "a wrap is two symbols" in err.message
    assert_located(err, text, line_of(text, "4 4 1"), 8)


def test_check_missing_coordinate():
    text = replace_line(MESH, "3 W/2 0", "3 W/2")
    err = load_error(text)
    assert err.message == "the line ends too soon; expected a vertex id, x and y (`id x y [fixed]`)"
    assert_located(err, text, line_of(text, "3 W/2"), 6)


def test_check_unclosed_comment():
    text = MESH.replace("vertices", "/* vertices")
    err = load_error(text)
    assert err.message == "this /* comment is never closed"
    assert_located(err, text, line_of(text, "/* vertices"), 1)


def test_check_3d_surface_evolver_files_are_refused():
    err = load_error("SPACE_DIMENSION 3\nvertices\n1 0 0 0\n", "cube.fe")
    assert err.message == "space_dimension 3: froth reads only 2D files"
    assert_located(err, "SPACE_DIMENSION 3", 1, 17, file="cube.fe")
    err = load_error("vertices\n1 0 0 0\n", "cube.fe")
    assert "3D soapfilm" in err.message
    assert_located(err, "vertices", 1, 1, file="cube.fe")
    err = load_error("STRING\nSOAPFILM\nvertices\n", "x.fe")
    assert "SOAPFILM is a 3D" in err.message


def test_check_body_with_several_faces():
    text = "STRING\n" + MESH + "bodies\n1 1 2\n"
    err = load_error(text, "b.fe")
    assert err.message == "body 1 has 2 faces; a froth bubble is one face"
    assert_located(err, text, len(text.split("\n")) - 1, 1, file="b.fe")  # the last line


def test_check_torus_needs_periods():
    text = "torus\nvertices\n"
    err = load_error(text)
    assert err.message.startswith("torus needs periods")
    assert_located(err, text, 1, 1)


def test_check_degenerate_periods():
    text = MESH.replace("0 H\n", "W 0\n")
    err = load_error(text)
    assert err.message == "the torus periods must be two independent vectors"
    assert_located(err, text, line_of(text, "periods"), 1)


def test_load_of_a_missing_file_is_a_froth_error(tmp_path):
    with pytest.raises(FrothError, match="no such file"):
        load(tmp_path / "nothing.froth")
    (tmp_path / "bin.froth").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(FrothError, match="not a text file"):
        load(tmp_path / "bin.froth")


def test_check_header_line_inside_a_section():
    text = MESH.replace("edges\n", "edges\nparameter Z = 1\n")
    err = load_error(text)
    assert err.message == "'parameter' belongs in the header, before the first section"
    assert_located(err, text, line_of(text, "parameter Z"), 1)


def test_check_element_line_before_any_section():
    text = MESH.replace("\nvertices\n", "\n")
    err = load_error(text)
    assert err.message == "an element line before any section"
    assert "vertices" in err.hint
    assert_located(err, text, line_of(text, "1 0 0"), 1)


def test_a_backslash_continues_a_long_line():
    text = replace_line(MESH, "1 1 2 10", "1 1 2 10 \\\n   -6 -5 -9")
    result = loads(text + "read\nprint 1\n")
    assert result.foam.n_bubbles == 4
    assert result.commands_line == len(text.split("\n")) + 1  # line numbers still right
    err = load_error(replace_line(text, "4 8 5 11", "4 8 5 11 -1 -4 -12 area -1"))
    assert err.loc.line == line_of(text, "4 8 5 11")


def test_an_fe_file_may_start_with_any_se_keyword():
    text = "symmetric_content\nSTRING\nSPACE_DIMENSION 2\nvertices\n1 0 0 fixed\n2 1 0 fixed\n"
    result = loads(text + "edges\n1 1 2\n", "sym.fe")
    assert result.foam.n_films == 1
    assert result.ignored == ["sym.fe:1: symmetric_content (Surface Evolver setting, ignored)"]


# ---------------------------------------------------------------- files in tests/data

BAD = sorted((DATA / "bad").iterdir())


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.name)
def test_bad_datafiles_fail_where_their_first_line_says(path):
    """Each bad file's first line is `// expect LINE:COL: MESSAGE`."""
    text = path.read_text()
    where, message = text.split("\n")[0].removeprefix("// expect ").split(": ", 1)
    line, column = (int(x) for x in where.split(":"))
    with pytest.raises(FrothError) as info:
        load(path)
    err = info.value
    assert err.message == message
    assert_located(err, text, line, column, file=str(path))


def test_hand_written_se_file_is_the_brick_wall():
    result = load(DATA / "bricks.fe")
    foam, bricks = result.foam, load(DATA / "bricks.froth").foam
    assert result.format == "fe"
    np.testing.assert_array_equal(foam.pos, bricks.pos)
    np.testing.assert_array_equal(foam.seg_wrap, bricks.seg_wrap)
    np.testing.assert_array_equal(foam.bubble_film, bricks.bubble_film)
    assert foam.target_area.tolist() == [0.5, 0.5, 0.45, 0.5]  # body volumes; body 4 has none
    assert foam.film_tension[1] == 1.2 and np.all(np.delete(foam.film_tension, 1) == 1.0)
    assert result.parameters == {"half": 0.5}
    assert [entry.split(": ", 1)[1] for entry in result.ignored] == [
        "autopop (Surface Evolver setting, ignored)",
        "autochop 0.015 (Surface Evolver setting, ignored)",
        "edge attribute color (ignored)",
        "g 10 (Surface Evolver command, ignored)",
        "hessian (Surface Evolver command, ignored)",
    ]
    assert result.commands == ""
    # its quantity is read now (tests/test_se_quantities.py): the total length of the edges
    (q,) = foam.quantities
    assert (q["name"], q["type"], q["method"]) == ("perimeter", "info_only", "edge_length")


def test_command_text_after_read_is_returned_untouched():
    commands = 'print "a /* not a comment"  // but this is\nprint "http://x"\n'
    result = loads(MESH + "read\n" + commands, "c.froth")
    assert result.commands == commands
    assert result.commands_line == len(MESH.split("\n")) + 1


def test_an_unclosed_comment_at_the_top_is_reported_as_such():
    err = load_error("/* vertices\n1 0 0\n")
    assert err.message == "this /* comment is never closed"
    assert_located(err, "/* vertices", 1, 1)


def test_a_header_only_datafile_gives_an_empty_foam_and_its_commands():
    result = loads("E_hat 0.5\nread\nvoronoi 10 seed 1\n", "h.froth")
    assert (result.foam.n_points, result.foam.n_films, result.foam.n_bubbles) == (0, 0, 0)
    assert result.settings == {"E_hat": 0.5}
    assert (result.commands, result.commands_line) == ("voronoi 10 seed 1\n", 3)


def test_se_torus_filled_is_a_torus():
    text = "STRING\n" + MESH.replace("torus\n", "TORUS_FILLED\n")
    foam = loads(text, "filled.fe").foam
    np.testing.assert_array_equal(foam.periods, [[2.0, 0.0], [0.0, 1.0]])


def test_se_boundaries_load_their_vertices_at_their_parameters():
    # a boundary is a constraint curve (tests/test_boundary.py); a vertex on it gives p1
    text = (
        "STRING\nSPACE_DIMENSION 2\nboundary 1 parameters 1\nx1: p1\nx2: 2*p1 + 1\n"
        "vertices\n1 0.25 boundary 1\n2 0 0 fixed\nedges\n1 1 2\n"
    )
    foam = loads(text, "walls.fe").foam
    assert foam.pos.tolist() == [[0.25, 1.5], [0.0, 0.0]]  # (exact in binary)
    assert foam.constraints.items[0].is_curve()
