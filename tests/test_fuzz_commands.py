"""Random command text either runs or raises FrothError: never another exception."""

from __future__ import annotations

import io
import os

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from froth.errors import FrothError
from froth.interp.session import Session

# Cheap commands and fragments: no dynamics (too slow to fuzz), small foams only.
WORDS = [
    "honeycomb 2 2",
    "honeycomb 2 4 angle 90",
    "voronoi 4 seed 1",
    "info",
    "stress",
    "energy",
    "areas",
    "t1",
    "set E_hat",
    "set pressure",
    "set dt",
    "set",
    "print",
    "help",
    "help relax",
    "modulus",
    "yield",
    "moduli",
    "record off",
    "repeat 2",
    "for i = 1 to 2",
    "for x in 1, 2",
    "if",
    "else",
    "procedure p(a)",
    "p(1)",
    "p",
    "x =",
    "x",
    "y",
    "1",
    "-2.5",
    "1e3",
    "0",
    "/",
    "*",
    "+",
    "^",
    "(",
    ")",
    "{",
    "}",
    ",",
    ";",
    "\n",
    "==",
    "<",
    "and",
    "or",
    "not",
    "auto",
    "exact",
    "off",
    '"s"',
    '"',
    "//",
    "/*",
    "*/",
    "sqrt(",
    "pi",
    "seed",
    "area",
    "rate",
    "quit",
    "\\",
    "@",
    "é",
]

fragments = st.lists(st.sampled_from(WORDS), min_size=0, max_size=14).map(" ".join)
anything = st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=60)


def run_guarded(text: str) -> None:
    s = Session(out=io.StringIO(), err=io.StringIO())
    try:
        s.run(text)
    except FrothError as err:
        assert str(err)  # the message renders (with a caret when located)
    finally:
        s.close()


@settings(
    max_examples=250,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(fragments)
def test_command_fragments_never_crash(tmp_path_factory, text):
    cwd = os.getcwd()
    os.chdir(tmp_path_factory.getbasetemp())  # anything a fragment writes lands here
    try:
        run_guarded(text)
    finally:
        os.chdir(cwd)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(anything)
def test_arbitrary_text_never_crashes(text):
    run_guarded(text)
