"""Fuzzing the datafile loader: whatever the text, ``loads`` returns a foam or raises
FrothError with a location — never another exception (a traceback for the user)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from froth.errors import FrothError
from froth.lang.datafile import LoadResult, loads
from froth.mesh.foam import Foam

BRICKS = (Path(__file__).parent / "data" / "bricks.froth").read_text()
MESH = BRICKS.split("read")[0]
SE = (
    "STRING\nSPACE_DIMENSION 2\n"
    + MESH.replace("pressure exact\n", "autopop\n")
    + ("bodies\n1 1 volume 0.5\nread\nclipped\n")
)
BASES = [BRICKS, SE]
JUNK = [
    "", "-", "+", "*", "0", "-1", "1e400", "nan", "inf", "1/0", "sqrt(-1)", "(", ")", "=",
    "fixed", "tension", "area", "volume", "mass", "torus", "periods", "vertices", "edges",
    "faces", "bodies", "read", "parameter", "E_hat", "W", "/*", "*/", "//", "@", "\t", "é",
    "99999999999999999999", "0.0", "1 1", "* *", "+ -", "2 0", "STRING", "SOAPFILM",
]  # fmt: skip

FUZZ = settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)


def check(text: str, name: str) -> None:
    try:
        result = loads(text, name)
    except FrothError as err:
        assert err.loc is not None, f"no location: {err}"
        assert err.loc.line >= 1 and err.loc.column >= 1, str(err)
        str(err)  # the message renders
        return
    assert isinstance(result, LoadResult)
    assert isinstance(result.foam, Foam)


@st.composite
def mutated(draw) -> tuple[str, str]:
    base = draw(st.sampled_from(BASES))
    lines = base.split("\n")
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "token", "insert", "chars"]))
        i = draw(st.integers(0, len(lines) - 1))
        if op == "delete" and len(lines) > 1:
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "token":
            words = lines[i].split(" ")
            k = draw(st.integers(0, len(words) - 1))
            words[k] = draw(st.sampled_from(JUNK) | st.text(max_size=4))
            lines[i] = " ".join(words)
        elif op == "insert":
            lines.insert(i, " ".join(draw(st.lists(st.sampled_from(JUNK), max_size=5))))
        else:
            line = lines[i]
            k = draw(st.integers(0, len(line)))
            lines[i] = line[:k] + draw(st.text(max_size=3)) + line[k:]
    name = "fuzz.fe" if base is SE else "fuzz.froth"
    return "\n".join(lines), name


@FUZZ
@given(mutated())
def test_mutated_datafiles_load_or_raise_froth_error(case):
    text, name = case
    check(text, name)


@FUZZ
@given(st.text(max_size=200), st.sampled_from(["x.froth", "x.fe"]))
def test_random_text_loads_or_raises_froth_error(text, name):
    check(text, name)


@FUZZ
@given(
    st.lists(st.sampled_from(JUNK + ["\n", "\n", "1", "2", "0.5"]), max_size=40),
    st.sampled_from(["x.froth", "x.fe"]),
)
def test_keyword_soup_loads_or_raises_froth_error(words, name):
    check("vertices\n" + " ".join(words), name)


@pytest.mark.parametrize(
    "old, new",
    [
        ("4 4 1 + *", "4 4 1 99999999999999999999 0"),  # beyond int64
        ("4 4 1 + *", "4 4 1 9223372036854775807 0"),
        ("1 0 0\n", "1 1e308 1e308\n"),
        ("1 0 0\n", "1 1e-320 0\n"),
        ("vertices\n1 0 0", "vertices\n99999999999999999999999 0 0"),
        ("W 0\n0 H", "1e308 0\n0 1e308"),  # the box area overflows
        ("E_hat 0.5", "E_hat 1e308*10"),
        ("E_hat 0.5", "parameter x = " + "-" * 5000 + "1"),  # deeper than Python's stack
        ("E_hat 0.5", "parameter x = " + "2^" * 3000 + "1"),
        ("E_hat 0.5", "parameter x = " + "(" * 3000 + "1" + ")" * 3000),
    ],
)
def test_extreme_values_raise_froth_error_or_load(old, new):
    assert old in BRICKS
    check(BRICKS.replace(old, new), "extreme.froth")


def test_an_overflowing_box_is_refused():
    with pytest.raises(FrothError, match="periods must be two independent vectors"):
        loads(BRICKS.replace("W 0\n0 H", "1e308 0\n0 1e308"), "x.froth")
