"""Constraint formulas (``formula: LHS = RHS``) compiled to the postfix programs of
``froth.mesh.constraints``: x and y are the point's coordinates, any other name a parameter
(read at run time from the constraints' parameter array, so that ``NAME := value`` moves the
constraint), pi and e constants unless defined."""

from __future__ import annotations

import math

import numpy as np
from lark import Token, Tree

from froth.errors import FrothError, SourceLoc
from froth.lang.expr import _kind, _loc
from froth.mesh import constraints as C

_CONSTANTS = {"pi": math.pi, "e": math.e}
_BINARY = {"add": C.OP_ADD, "sub": C.OP_SUB, "mul": C.OP_MUL, "div": C.OP_DIV, "pow": C.OP_POW}


def compile_formula(
    lhs: Tree | Token,
    rhs: Tree | Token,
    par_names: list[str],
    known: set[str] | dict,
    file: str = "<input>",
    source: str | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(code, val) of ``lhs - rhs``. A name other than x, y and the constants must be in
    ``known`` (the file's parameters); it is appended to ``par_names`` when new."""
    code, val = _program((lhs, rhs), par_names, known, file, source)
    code.append(C.OP_SUB)
    val.append(0.0)
    return _checked(code, val, "formula", lhs, file, source)


def compile_expr(
    node: Tree | Token,
    par_names: list[str],
    known: set[str] | dict,
    file: str = "<input>",
    source: str | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(code, val) of one expression in x, y and the parameters (a constraint's energy
    integrand E1, evaluated with its gradient by ``froth.mesh.constraints.con_eval``)."""
    code, val = _program((node,), par_names, known, file, source)
    return _checked(code, val, "expression", node, file, source)


def _checked(code: list, val: list, what: str, node, file: str, source: str | None):
    """(code, val) as arrays, refused (at ``node``) if deeper than the evaluator's stack."""
    if _depth(code) > C.MAX_STACK:
        raise FrothError(
            f"the {what} is too deep (more than {C.MAX_STACK} nested terms)",
            _loc(node, file, source) or SourceLoc(file),
        )
    return np.array(code, np.int64), np.array(val, float)


def compile_curve(
    x1: Tree | Token,
    x2: Tree | Token,
    par_names: list[str],
    known: set[str] | dict,
    span: tuple[float, float],
    file: str = "<input>",
    source: str | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(code, val) of the curve (x1(p1), x2(p1)) (a boundary, ``froth.mesh.constraints``'
    OP_CURVE row without its table): p1 and the parameters in ``known`` are its names; its
    sampling table covers ``span`` in p1."""
    progs = []
    for node in (x1, x2):
        code, val = _program((node,), par_names, known, file, source, curve=True)
        if _depth(code) > C.MAX_STACK:
            raise FrothError(
                f"the expression is too deep (more than {C.MAX_STACK} nested terms)",
                _loc(node, file, source) or SourceLoc(file),
            )
        progs.append((code + [C.OP_SEP], val + [0.0]))
    head = C.CURVE_HEAD
    ky = head + len(progs[0][0])
    code = [C.OP_CURVE, C.OP_X, C.OP_Y] + [C.OP_DATA] * (head - 3) + progs[0][0] + progs[1][0]
    val = [0.0, 0.0, 0.0, float(ky), 0.0, float(span[0]), float(span[1])]
    val += progs[0][1] + progs[1][1]
    return np.array(code, np.int64), np.array(val, float)


def _program(nodes, par_names, known, file, source, curve: bool = False):
    """The postfix program of ``nodes`` one after the other: x and y the point's coordinates
    (``curve``: p1 the curve's parameter, and no x or y)."""
    code: list[int] = []
    val: list[float] = []

    def emit(op: int, v: float = 0.0) -> None:
        code.append(op)
        val.append(v)

    def fail(msg: str, node) -> FrothError:
        return FrothError(msg, _loc(node, file, source) or SourceLoc(file))

    def name(tok: Token) -> None:
        n = str(tok)
        low = n.lower()
        if curve and low == "p1":
            emit(C.OP_P)
        elif not curve and (low == "x" or low == "x1"):
            emit(C.OP_X)
        elif not curve and (low == "y" or low == "x2"):
            emit(C.OP_Y)
        elif n in known:
            if n not in par_names:
                par_names.append(n)
            emit(C.OP_PAR, float(par_names.index(n)))
        elif low in _CONSTANTS:
            emit(C.OP_CONST, _CONSTANTS[low])
        else:
            what = (
                "a boundary's coordinate (p1, pi, e"
                if curve
                else "a constraint formula (x, y, pi, e"
            )
            raise fail(f"unknown name '{n}' in {what} and the parameters defined above it)", tok)

    def ev(node) -> None:
        if isinstance(node, Token):
            if node.type.endswith("NUMBER"):
                emit(C.OP_CONST, float(node))
            else:
                name(node)
            return
        kind = _kind(node)
        c = node.children
        if kind == "number":
            emit(C.OP_CONST, float(c[0]))
        elif kind == "name":
            name(c[0])
        elif kind == "neg":
            ev(c[0])
            emit(C.OP_NEG)
        elif kind == "pos":
            ev(c[0])
        elif kind in _BINARY:
            ev(c[0])
            ev(c[1])
            emit(_BINARY[kind])
        elif kind == "call":
            fname = str(c[0]).lower()
            args = [a for a in c[1:] if a is not None]
            if fname in C.UNARY and len(args) == 1:
                ev(args[0])
                emit(C.UNARY[fname])
            elif fname == "atan2" and len(args) == 2:
                ev(args[0])
                ev(args[1])
                emit(C.OP_ATAN2)
            else:
                raise fail(
                    f"'{c[0]}' with {len(args)} argument(s) cannot be used in a constraint "
                    f"formula (functions: {', '.join(sorted(C.UNARY))}, atan2)",
                    node,
                )
        else:
            raise fail("this cannot be used in a constraint formula", node)

    for node in nodes:
        ev(node)
    return code, val


def _depth(code: list[int]) -> int:
    n = deepest = 0
    for op in code:
        if op in (C.OP_CONST, C.OP_X, C.OP_Y, C.OP_PAR, C.OP_P):
            n += 1
        elif C.OP_ADD <= op <= C.OP_POW or op == C.OP_ATAN2:
            n -= 1
        deepest = max(deepest, n)
    return deepest
