"""Typed command arguments (froth.lang.args): each command's tree as named fields, with the
expressions unevaluated and every position kept."""

from __future__ import annotations

import pytest

from froth.errors import FrothError
from froth.interp.interpreter import parse
from froth.interp.session import Session
from froth.lang import args as A


def built(text: str):
    return A.arguments(parse(text).children[0])


def test_commands_have_named_fields():
    s = built("shear 5 rate 2*r")
    assert isinstance(s, A.Shear) and isinstance(s.strain, A.Expr)
    assert s.rate.node.data == "expr__mul"  # unevaluated: evaluated when the command runs
    assert built("shear 0.1").rate is None
    v = built("voronoi 10 mu2 0.1 seed 3")
    assert (v.seed is not None, v.area, v.lloyd, v.mu2 is not None) == (True, None, None, True)
    assert built("relax until 1e-3").time is None and built("relax 2").until is None
    r = built('record positions "x.traj" every 0.1')
    assert (r.positions, r.append, r.off, str(r.path)) == (True, False, None, '"x.traj"')
    assert built("record off").off is not None and built('record append "a.csv"').append
    f = built("for i = 1 to 9 step 2 { print i }")
    assert isinstance(f, A.ForTo) and str(f.var) == "i" and isinstance(f.body, A.Block)
    assert len(built("for x in 1, 2, 3 { }").values) == 3
    assert isinstance(built("for i in 1..3 { }"), A.ForRange)
    p = built("procedure step(de, n) { shear de }")
    assert [str(t) for t in p.params] == ["de", "n"]
    assert str(built("t1 film[2]").film.kind) == "film"
    assert isinstance(built("set bubble[1].target_area 2"), A.SetElement)
    assert built("set pressure exact").value.bare_name == "exact"
    assert built("modulus window 0 0.2").window is not None and built("modulus").window is None
    assert isinstance(built("stress"), A.NoArguments)


def test_arguments_are_built_once_per_tree():
    tree = parse("shear 1 rate 1").children[0]
    assert A.arguments(tree) is A.arguments(tree)


def test_a_rule_without_a_builder_gets_its_tree():
    tree = parse("x = 1").children[0]
    assert A.arguments(tree) is tree


def test_an_option_given_twice_points_at_the_second():
    s = Session()
    with pytest.raises(FrothError) as info:
        s.run("voronoi 10 seed 1 area 0.1 seed 2")
    err = info.value
    assert "option 'seed' given twice" in err.message
    assert (err.loc.line, err.loc.column) == (1, 28)


def test_an_expression_deep_inside_a_command_is_not_walked_by_the_builder():
    deep = "-" * 3000 + "1"  # deeper than Python's recursion limit
    assert isinstance(built(f"shear {deep}").strain, A.Expr)
