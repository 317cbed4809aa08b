"""Surface Evolver's own files: its examples, the dumps it writes, and froth's `.fe` dumps read
back by Evolver and by froth (tests/data/se/README.md says where each file comes from).

The tests marked `integration` run the installed `evolver`; without it they skip and say how
to install it.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from froth.errors import FrothError
from froth.lang.datafile import is_datafile, load, loads
from froth.mesh.geometry import bubble_areas
from froth.mesh.writers import dumps_fe
from froth.settings import Settings

SE = Path(__file__).parent / "data" / "se"
DATA = Path(__file__).parent / "data"
APT = "apt-get update && apt-get install -y evolver-nox evolver-doc"
EVOLVER = shutil.which("evolver")
needs_evolver = pytest.mark.skipif(
    EVOLVER is None, reason=f"Surface Evolver is not installed: {APT}"
)

# file -> (bubbles, films, vertices, points, torus)
LOADS = {
    "100grain.fe": (100, 300, 200, 200, True),
    "100grain.dmp": (100, 300, 200, 200, True),
    "100grain_g5.dmp": (100, 300, 200, 1808, True),
    "bricks_gas.dmp": (4, 12, 8, 56, True),
    "bricks.dmp": (4, 12, 8, 8, True),
    "plane.fe": (2, 3, 2, 6, False),
    "plane.dmp": (2, 3, 2, 13, False),
    "plane_commands.fe": (2, 3, 2, 6, False),
    "plane_empty_bodies.fe": (2, 3, 2, 6, False),  # bodies 3 and 4 without a face: dropped
    "plane_se_dump.dmp": (2, 3, 2, 7, False),
    "plane_froth.fe": (2, 3, 2, 6, False),  # froth's dump of plane.fe (test_se_peer_cmds)
    "torus6.fe": (6, 18, 12, 12, True),  # froth's dump, every film one edge (the same)
    "attrs_quantities.fe": (6, 18, 12, 12, True),  # torus6.fe, attributes and quantities
    "froth_settings.dmp": (6, 18, 12, 36, True),
    "froth_refine_src.fe": (6, 18, 12, 38, True),  # froth's dump at E_hat 2 (README.md)
    "froth_refined.dmp": (
        6,
        18,
        12,
        170,
        True,
    ),  # the same after SE's `r; r`  # SE's dump of a froth dump (settings kept)
    "plane_area.fe": (2, 5, 4, 6, False),  # plane.fe, macros, quantities; edge 3 tension 2
}
# file -> what froth says when it refuses it (the feature, by name)
REFUSED = {
    "metric.fe": "Surface Evolver Riemannian metrics (METRIC) are not supported by froth",
    # (its constraint's content integral is read: the drop's facet is closed along the slide)
    "slidestr.fe": "body 1 has a density: Surface Evolver's gravity",
    # (its boundary is read: the trefoil's third coordinate is what froth cannot have)
    "knotty.fe": "boundary 1 has a third coordinate (x3:): a curve in 3D space",
    "popstr.fe": "a vertex has two coordinates, x and y; froth reads 2D files only",
    "plane_refined_surfactant.dmp": "edge 8 has tension -0.3863 at E_hat 2",
}


def test_the_corpus_is_every_file_in_the_folder():
    files = {p.name for p in SE.iterdir() if p.suffix in (".fe", ".dmp")}
    assert files == set(LOADS) | set(REFUSED)


@pytest.mark.parametrize("name", sorted(LOADS))
def test_surface_evolver_file_loads_with_its_counts(name):
    result = load(SE / name)
    foam = result.foam
    assert result.format == "fe"
    counts = (foam.n_bubbles, foam.n_films, foam.n_vertices, foam.n_points, foam.torus)
    assert counts == LOADS[name]
    areas = bubble_areas(foam)
    assert np.all(areas > 0)
    if foam.torus:
        assert areas.sum() == pytest.approx(foam.box_area, rel=1e-9)
        assert foam.euler == 0
    else:
        assert areas.sum() == pytest.approx(2.0, rel=1e-3)  # SE kept both volumes at 1


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_surface_evolver_file_froth_cannot_honour_is_refused_by_name(name):
    with pytest.raises(FrothError) as info:
        load(SE / name)
    err = info.value
    assert REFUSED[name] in err.message
    assert err.loc.file.endswith(name) and err.loc.line > 0 and err.loc.column > 0


def test_a_dump_is_recognised_as_a_datafile_whatever_its_name():
    text = (SE / "100grain.dmp").read_text()
    assert is_datafile(text)
    assert loads(text, "dump.txt").foam.n_bubbles == 100  # the header says STRING


def notes(name: str) -> dict[int, str]:
    """The ignored-notes of a file by line number (each line has one note at most)."""
    out: dict[int, str] = {}
    for entry in load(SE / name).ignored:
        where, what = entry.split(": ", 1)
        line = int(where.rsplit(":", 1)[1])
        assert line not in out or what.split()[0] == "body", f"two notes for line {line}"
        out.setdefault(line, what)
    return out


def test_every_se_only_header_line_of_a_dump_is_one_notice_with_its_line():
    got = notes("100grain_g5.dmp")
    text = (SE / "100grain_g5.dmp").read_text().split("\n")
    for key in (
        "vertices_predicted",
        "LINEAR",
        "SCALE:",
        "AUTOCHOP",
        "AUTOPOP",
        "TOTAL_TIME",
        "AREA_NORMALIZATION",
        "VIEW_MATRIX",
        "slice_coeff",
    ):
        line = next(i for i, s in enumerate(text, 1) if s.startswith(key))
        assert line in got, key
        assert got[line].split()[0] == key.rstrip(":") or got[line].startswith(key)
        assert "ignored" in got[line]
    view = next(i for i, s in enumerate(text, 1) if s.startswith("VIEW_MATRIX"))
    assert got[view] == "VIEW_MATRIX and the 3 lines after it (Surface Evolver setting, ignored)"
    assert not any(view < k <= view + 3 for k in got)  # its rows: no notes of their own
    assert got[17] == "SCALE: 5e-06 FIXED (Surface Evolver setting, ignored)"
    # the read section: SE commands, listed
    assert any(v == "gravity off (Surface Evolver command, ignored)" for v in got.values())


def test_the_ideal_gas_pressure_header_is_skipped_with_its_meaning():
    got = notes("bricks_gas.dmp")
    assert got[30].startswith("PRESSURE: 1 (Surface Evolver ideal-gas ambient pressure, ignored")
    assert load(SE / "bricks_gas.dmp").settings == {}  # not read as froth's `pressure`


def test_se_header_lines_froth_does_not_know_are_skipped_in_se_files_only():
    mesh = (DATA / "bricks.fe").read_text()
    extra = (
        "VIEW_MATRIX\n1 0 0\n0 1 0\n0 0 1\nclip_coeff = {{0,0,0,0}}\n#define G 2\n"
        "hessian_epsilon 1e-8\ncheck_increase\nfrobnicate 3 4 5\nPRESSURE 2.5\nSCALE: 0.2 FIXED\n"
    )
    text = mesh.replace("TORUS\n", extra + "TORUS\n")
    result = loads(text, "x.fe")
    assert result.foam.n_bubbles == 4
    first = [e.split(": ", 1)[1].split()[0] for e in result.ignored]
    for word in ("VIEW_MATRIX", "clip_coeff", "hessian_epsilon", "frobnicate"):
        assert word in first
    assert "#define" not in first  # a macro is read now (tests/test_se_quantities.py)
    assert "PRESSURE" in first and "SCALE:" in first
    assert result.settings == {}  # PRESSURE 2.5 is not froth's `pressure`
    # the same lines in a .froth file are errors (a typo there must not pass silently)
    froth_text = (DATA / "bricks.froth").read_text().replace("torus\n", "frobnicate 3\ntorus\n")
    with pytest.raises(FrothError, match="unknown keyword or setting 'frobnicate'"):
        loads(froth_text, "x.froth")


# ---------------------------------------------------------------- froth's own .fe dumps


def relaxed_bricks():
    import io

    from froth.interp.session import Session

    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run(f'load "{DATA / "bricks.froth"}"\nset E_hat 0\nset progress off\nrelax 0.01')
    return s


def test_a_froth_fe_dump_resumes_exactly_where_it_stopped(tmp_path):
    import io

    from froth.interp.session import Session

    s = relaxed_bricks()
    path = tmp_path / "x.fe"
    s.run(f'dump "{path}"')
    text = path.read_text().split("\n")
    read = text.index("read")
    assert any(line.startswith("// froth: time ") for line in text[read:])
    assert "// froth: E_hat 0.0" in text[read:]
    assert not any(line.startswith("// froth:") for line in text[:read])

    t = Session(out=io.StringIO(), err=io.StringIO())
    t.run(f'load "{path}"')
    assert t.settings.E_hat == 0.0
    assert t.settings.as_dict() == s.settings.as_dict()
    assert t.foam.same_as(s.foam)  # positions, masses, targets and the clock
    e1 = s.run("energy")[-1]["energy"]
    e2 = t.run("energy")[-1]["energy"]
    assert e2 == e1
    s.run("relax 0.01")
    t.run("relax 0.01")
    assert t.foam.same_as(s.foam)


def test_older_dumps_with_froth_comments_in_the_header_still_load():
    foam = load(DATA / "bricks.froth").foam
    text = dumps_fe(foam, Settings(E_hat=0.25)).replace(
        "TORUS\n", "TORUS\n// froth: time 1.5 strain 0.25\n// froth: E_hat 0.25\n"
    )
    result = loads(text, "old.fe")
    assert result.settings == {"E_hat": 0.25}
    assert (result.foam.time, result.foam.strain) == (1.5, 0.25)


def test_a_bad_froth_comment_is_an_error_with_a_caret():
    foam = load(DATA / "bricks.froth").foam
    text = dumps_fe(foam, None) + "// froth: E_hat -3\n"
    with pytest.raises(FrothError) as info:
        loads(text, "bad.fe")
    err = info.value
    assert "E_hat" in err.message and err.loc.line == len(text.split("\n")) - 1
    assert str(err).split("\n")[2].strip() == "^"


# ---------------------------------------------------------------- with Surface Evolver


def evolver(datafile: Path, commands: str, cwd: Path) -> str:
    """Run Evolver in batch on a datafile (exit at the first error); its output."""
    cmds = cwd / "cmds.txt"
    cmds.write_text(commands + "\nq\n")
    proc = subprocess.run(
        [EVOLVER, "-x", "-f", str(cmds), str(datafile)],
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=120,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert "ERROR" not in out, out
    return out


@pytest.mark.integration
@needs_evolver
def test_evolver_dumps_of_its_own_example_load(tmp_path):
    shutil.copy(SE / "100grain.fe", tmp_path)
    evolver(tmp_path / "100grain.fe", 'g 5\ndump "after.dmp"', tmp_path)
    result = load(tmp_path / "after.dmp")
    foam = result.foam
    assert (foam.n_bubbles, foam.n_films, foam.n_vertices) == (100, 300, 200)
    assert foam.n_points > 200  # autochop refined the films
    assert bubble_areas(foam).sum() == pytest.approx(1.0, rel=1e-9)
    assert any("VIEW_MATRIX" in e for e in result.ignored)


@pytest.mark.integration
@needs_evolver
def test_froth_fe_dumps_load_in_evolver_and_come_back(tmp_path):
    s = relaxed_bricks()
    s.run(f'dump "{tmp_path / "x.fe"}"')
    # on a torus the body volumes add up to the box, so fixing all of them is one constraint
    # too many: Evolver's constraint matrix is singular in exact arithmetic, and whether it
    # notices ("Constraint adjustment matrix singular") depends on rounding. One body is left
    # free; its volume then follows from the others.
    out = evolver(tmp_path / "x.fe", 'unset body[4] target\ng 5\ndump "x.dmp"', tmp_path)
    assert "energy" in out
    back = load(tmp_path / "x.dmp").foam
    assert (back.n_bubbles, back.n_films, back.n_vertices) == (4, 12, 8)
    # SE kept the areas (froth's target areas as body volumes) and the surfactant attribute
    assert bubble_areas(back) == pytest.approx(s.foam.target_area, rel=1e-6)
    assert back.seg_mass.sum() == pytest.approx(s.foam.seg_mass.sum(), rel=1e-12)


@pytest.mark.integration
@needs_evolver
def test_froth_fe_dump_of_an_open_foam_and_a_voronoi_foam_load_in_evolver(tmp_path):
    import io

    from froth.interp.session import Session

    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run(f'load "{SE / "plane.fe"}"\ndump "{tmp_path / "p.fe"}"')
    s.run(f'voronoi 30 seed 2 area 0.09\ndump "{tmp_path / "v.fe"}"')
    evolver(tmp_path / "p.fe", 'g 3\ndump "p.dmp"', tmp_path)
    evolver(tmp_path / "v.fe", 'unset body[30] target\ng 3\ndump "v.dmp"', tmp_path)  # as above
    assert load(tmp_path / "p.dmp").foam.n_bubbles == 2
    assert load(tmp_path / "v.dmp").foam.n_bubbles == 30


# ---------------------------------------------------------------- the fast path (item 6)

FORMS = """parameter W = 2
torus
periods
W 0
0 W/2
vertices
1 0 0 fixed
2   0.5   0 FIXED
3 +1.0 -0.0
4 1.5e0 .0
5 0 0.5 // a comment
6 0.5 5E-1 /* another */
7 1. (W/4)
8 1.5 0.5
edges
1 1 2 * * tension 1 mass 0.5
2 2 3 tension 1 surfactant 0.5
3 3 4 0 0 Density 1
4 4 1 + *
5 5 6 mass 0.25 tension 1
6 6 7 tension 1
7 7 8 mass (0.5)
8 8 5 1 0
9 1 5
10 3 7 +0 -0
11 6 2 * +
12 8 4 0 1
faces
1 1 2 10 -6 -5 -9 area 0.5
2 3 4 9 -8 -7 -10 \\
  area 0.5
3 6 7 12 -3 -2 -11
4 8 5 11 -1 -4 -12 area (0.25*2)
"""


def both_paths(text: str, name: str, monkeypatch):
    from froth.lang import datafile

    fast = loads(text, name)
    monkeypatch.setattr(datafile, "FAST", False)
    slow = loads(text, name)
    monkeypatch.setattr(datafile, "FAST", True)
    return fast, slow


@pytest.mark.parametrize(
    "name, text",
    [("forms.froth", FORMS), ("forms.fe", "STRING\n" + FORMS)]
    + [(p.name, p.read_text()) for p in sorted(SE.glob("*")) if p.name in LOADS]
    + [("bricks.froth", (DATA / "bricks.froth").read_text())],
)
def test_the_fast_path_reads_exactly_what_the_grammar_reads(name, text, monkeypatch):
    fast, slow = both_paths(text, name, monkeypatch)
    assert fast.foam.same_as(slow.foam)
    assert fast.ignored == slow.ignored and fast.settings == slow.settings
    assert np.array_equal(fast.foam.target_area, slow.foam.target_area)


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("2   0.5   0 FIXED", "2 0.5 0 fixed fixed", "fixed is given twice"),
        ("3 +1.0 -0.0", "3 +1.0 1e999", "too large"),
        ("6 6 7 tension 1", "6 6 7 tension 1 tension 2", "tension is given twice"),
        ("9 1 5", "0 1 5", "edge ids start at 1"),
        ("9 1 5", "9 1 99", "undefined vertex 99"),
        ("3 6 7 12 -3 -2 -11", "3 6 7 12 -3 -2 -11 0", "0 is no edge"),
        ("8 8 5 1 0", "8 8 5 2000000 0", "beyond any foam"),
    ],
)
def test_lines_the_fast_path_refuses_get_the_grammar_s_errors(old, new, message, monkeypatch):
    text = FORMS.replace(old, new)
    assert text != FORMS
    errors = []
    for fast in (True, False):
        from froth.lang import datafile

        monkeypatch.setattr(datafile, "FAST", fast)
        with pytest.raises(FrothError) as info:
            loads(text, "e.froth")
        errors.append(str(info.value))
    assert errors[0] == errors[1]
    assert message in errors[0]


def test_a_12000_line_dump_goes_through_the_fast_path(tmp_path):
    """Every element line of a dump is read without lark (the speed of item 6: about
    0.1 s for the parse of 12,000 lines on an idle core, build_foam besides)."""
    import time

    from froth.lang import datafile
    from froth.mesh.generate import voronoi
    from froth.mesh.writers import dumps_froth

    foam, _ = voronoi(2000, seed=1, area=0.01)
    text = dumps_froth(foam, None)
    assert len(text.split("\n")) > 12000
    loader = datafile._Loader(text, "big.froth")
    t0 = time.perf_counter()
    result = loader.run()
    elapsed = time.perf_counter() - t0
    assert result.foam.same_as(foam)
    n = {k: len(v) for k, v in loader.fast.items()}
    assert n == {"vertices": foam.n_points, "edges": foam.n_segments, "faces": 2000, "bodies": 0}
    assert elapsed < 10  # a loaded machine; the figure that matters is in the docstring


def test_a_dump_keeps_parameters_and_body_volumes():
    result = load(SE / "bricks.dmp")
    assert result.parameters == {"half": 0.5}
    assert result.foam.target_area.tolist() == [0.5, 0.5, 0.45, 0.5]
    got = notes("bricks.dmp")
    assert got[20] == "quantity perimeter; (Surface Evolver setting, ignored)"
    assert 43 not in got  # its QUANTITY line is read (tests/test_se_quantities.py)
    assert [q["name"] for q in result.foam.quantities] == ["perimeter"]


def _slow_spec(section: str, line: str, se: bool):
    """The spec the grammar gives for one element line (None if it refuses it)."""
    from froth.lang import datafile

    loader = datafile._Loader(f"{section}\n{line}\n", "x.fe" if se else "x.froth")
    loader.se = se
    try:
        tree = datafile.datafile_parser().parse(f"{section}\n{line}\n")
        node = tree.children[0].children[1]
        return getattr(
            loader,
            {"vertices": "vertex", "edges": "edge", "faces": "face", "bodies": "body"}[section],
        )(node)
    except (FrothError, Exception):  # noqa: BLE001 - any refusal: the fast path must refuse too
        return None


_numbers = st.sampled_from(
    [
        "0",
        "1",
        "-1",
        "+2",
        "0.5",
        "-.5",
        ".25",
        "5.",
        "1e3",
        "-2.5E-2",
        "1e999",
        "(1)",
        "1-2",
        "007",
        "x",
    ]
)
_ints = st.sampled_from(["1", "2", "3", "12", "0", "-1", "+4", "1000001", "9999999"])
_sep = st.sampled_from([" ", "  ", "\t"])


@st.composite
def element_lines(draw):
    section = draw(st.sampled_from(["vertices", "edges", "faces", "bodies"]))
    parts = [draw(_ints)]
    if section == "vertices":
        parts += [draw(_numbers), draw(_numbers)]
        parts += draw(st.lists(st.sampled_from(["fixed", "FIXED", "color", "1"]), max_size=2))
    elif section == "edges":
        parts += [draw(_ints), draw(_ints)]
        parts += draw(st.lists(st.sampled_from(["*", "+", "-", "0", "1", "-1"]), max_size=3))
        for _ in range(draw(st.integers(0, 3))):
            parts += [
                draw(st.sampled_from(["tension", "density", "mass", "surfactant", "color"])),
                draw(_numbers),
            ]
    elif section == "faces":
        parts += draw(st.lists(_ints, min_size=1, max_size=5))
        if draw(st.booleans()):
            parts += ["area", draw(_numbers)]
    else:
        parts += draw(st.lists(_ints, min_size=1, max_size=2))
        if draw(st.booleans()):
            parts += [draw(st.sampled_from(["volume", "VOLUME", "density"])), draw(_numbers)]
    sep = draw(_sep)
    return section, draw(_sep)[:1].strip() + sep.join(parts) + draw(st.sampled_from(["", " "]))


@settings(max_examples=400, deadline=None)
@given(element_lines(), st.booleans())
def test_what_the_fast_path_reads_the_grammar_reads_the_same(item, se):
    from froth.lang import datafile

    section, line = item
    loader = datafile._Loader("", "x.fe" if se else "x.froth")
    loader.raw_lines = [section, line]
    loader.se = se
    fast = loader.fast_spec(section, line, 2)
    if fast is None:
        return  # left to the grammar: nothing to compare
    slow = _slow_spec(section, line, se)
    assert slow is not None, f"the fast path read {line!r}, which the grammar refuses"
    if section == "bodies":
        assert fast[:3] == slow[:3]
    else:
        f, g = vars(fast).copy(), vars(slow).copy()
        f.pop("loc"), g.pop("loc")
        assert f == g, line


# ---------------------------------------------------------------- SE read sections


def test_se_commands_froth_has_are_kept_and_the_rest_listed():
    result = load(SE / "plane_commands.fe")
    text = (SE / "plane_commands.fe").read_text().split("\n")
    kept = result.commands.split("\n")
    start = result.commands_line
    assert text[
        start
        - 1
        + kept.index(
            "print total_energy  // kept: froth has print and "
            "total_energy, and reads them as SE does"
        )
    ]
    shown = [line for line in kept if line.strip()]
    assert shown[0].startswith("print total_energy")
    assert shown[1].startswith("foreach edge ee where ee.length > 0.5 do {")
    assert len(shown) == 4  # print, and the three lines of the foreach
    got = notes("plane_commands.fe")
    assert [v.split(" (")[0] for v in got.values()] == [
        "gogo := { r; g 20 }",
        'printf "%f\\n", total_energy',
        "g 5",
    ]


def run_froth_file(path: Path) -> list[str]:
    import io

    from froth.interp.session import Session

    out = io.StringIO()
    s = Session(out=out, err=io.StringIO())
    s.run_file(path)
    return out.getvalue().split()


def test_froth_runs_the_kept_commands_of_an_se_file():
    assert run_froth_file(SE / "plane_commands.fe") == ["7", "1", "2", "3", "4", "5", "6", "7"]


@pytest.mark.integration
@needs_evolver
def test_evolver_prints_what_froth_prints_for_the_kept_commands(tmp_path):
    shutil.copy(SE / "plane_commands.fe", tmp_path)
    out = evolver(tmp_path / "plane_commands.fe", "", tmp_path)
    before_printf = out.split("printf")[0]  # what the kept print and foreach printed
    printed = [w.strip() for w in before_printf.split("\n") if re.fullmatch(r"\s*\d+", w)]
    assert printed == run_froth_file(SE / "plane_commands.fe")


def test_a_kept_se_command_froth_cannot_run_is_reported_and_skipped(tmp_path):
    import io

    from froth.interp.session import Session

    text = (SE / "plane_commands.fe").read_text().replace("g 5\n", "print scale\nprint 1+1\n")
    path = tmp_path / "k.fe"
    path.write_text(text)
    out, err = io.StringIO(), io.StringIO()
    Session(out=out, err=err).run_file(path)
    assert out.getvalue().split()[-1] == "2"  # the statements after it ran
    line = text.split("\n").index("print scale") + 1
    assert f"{path}:{line}: unknown name 'scale' (Surface Evolver command, not run)" in (
        err.getvalue()
    )


def test_forward_euler_runs_surface_evolvers_100grain_with_dt_auto(tmp_path):
    # `load 100grain.fe`, `set integrator explicit` and a short relax: the unrelaxed grain
    # foam's gas limit falls within the first chunk of 500 steps, and forward Euler at dt auto
    # (2.69e-6 at the start) blew up at t = 1.9e-4 ("the run became unstable ... binding limit:
    # gas stiffness = 1.05e-06"). Now a blow-up under dt auto goes on from the last good state
    # at the step the limits give there. Measured: the relax completes in 2,223 steps, the
    # shortest 7.3e-7, the last 5.4e-6.
    import json

    from conftest import froth_run

    script = tmp_path / "s.froth"
    # (the grains held at their areas, as froth loaded them before free bubbles, and the mesh
    # lengths it had then, 0.021 and 0.12, where now they follow the grains' scale: the gas
    # stiffness is what this test is about)
    script.write_text(
        f'load "{SE / "100grain.fe"}"\nforeach body bb do set body[bb.id] target bb.area\n'
        "set l_min 0.021\nset l_max 0.12\n"
        "set E_hat 0\nset integrator explicit\nrelax 0.002\n"
    )
    r = froth_run("run", str(script), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["command"] == "relax" and out["time"] == pytest.approx(0.002)
    assert out["dt_min"] < 0.9 * 2.69e-6, out  # the retries shortened the step
