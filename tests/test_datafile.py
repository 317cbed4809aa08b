"""The datafile layer: the shared expression grammar, .froth and Surface Evolver .fe loading,
and the load-time checks (each asserts the message, file:line:col and the caret line)."""

from __future__ import annotations

import math

import pytest
from lark import Lark

from froth.errors import FrothError
from froth.expr import evaluate, evaluate_text, parse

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
    import importlib.resources

    grammar = """
        start: "print"i expr ("," value)*
        %import .expr (expr, value, NAME, NUMBER)
        %import common.WS
        %ignore WS
    """
    here = importlib.resources.files("froth.grammar")
    parser = Lark(grammar, parser="lalr", import_paths=[str(here)], propagate_positions=True)
    tree = parser.parse("print 1 + x*2, -3^2")
    assert str(tree.children[0].data) == "expr__add"
    assert [evaluate(c, {"x": 2.0}) for c in tree.children] == [5.0, -9.0]


def test_value_rule_reads_two_values_where_expr_reads_a_difference():
    assert parse("0.5 -0.25").data == "sub"
    assert evaluate(parse("-L/2", start="value"), {"L": 3.0}) == -1.5
    with pytest.raises(FrothError):
        parse("0.5 -0.25", start="value")
