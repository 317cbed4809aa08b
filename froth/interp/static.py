"""`froth check`: the literal values of a script against the limits of run time.

``check_values(session, tree, source)`` walks a parsed (and already statically checked)
script in text order and gives every command whose values are literals (numbers, or
arithmetic on numbers, pi and e) to that command's own function, against a ``Checker``: an
interpreter that evaluates only literals and a session that only checks. So `set safety 5`,
`shear 0.1 rate -1`, `voronoi 0`, `relax -1`, `record positions "f" every -1` and a relax
beyond `max_time` are refused by `froth check` with the message, the file:line:col and the
caret that `froth run` would give when it got there. A value that depends on a variable or
on the foam is left to run time. The settings follow the script's literal `set`s in text
order (a `set` of a computed value makes that setting its most lenient value).

`include "FILE"` and `load "FILE"` with a file that exists are followed: an included script
(or a loaded one) is parsed and checked in the same way, errors located in that file; a
loaded datafile is read (its errors are the loader's, with its file:line) and its settings
applied. A file that does not exist yet (a script may write it first) is not followed.
"""

from __future__ import annotations

import os

from lark import Token, Tree

from froth import fileio
from froth.errors import FrothError
from froth.interp import limits, outputs
from froth.interp.calls import CallChains
from froth.interp.commands import COMMANDS
from froth.interp.context import read_text
from froth.interp.interpreter import (
    MAX_INCLUDE_CHARS,
    MAX_INCLUDE_DEPTH,
    Interpreter,
    Source,
    node_loc,
    parse,
    python_depth,
)
from froth.lang import datafile
from froth.lang import expr as exprmod
from froth.lang.args import ArgumentError, Expr, arguments
from froth.mesh import walled
from froth.settings import REGISTRY

# the commands whose functions check their values before they touch the foam or a file
CHECKED = frozenset(
    ("set", "voronoi", "honeycomb", "relax", "shear", "oscillate", "repeat", "record")
)
CHECKED |= frozenset(("checkpoint", "modulus", "yield"))


class NotLiteral(Exception):
    """A value that needs the running script (a variable, a quantity): left to run time."""


class Stop(Exception):
    """The command reached the foam or a file: its values have all been checked."""


class _Literals:
    """The resolver of froth.lang.expr.evaluate for literals: pi and e, nothing else."""

    def name(self, tok: Token) -> None:
        if str(tok) not in exprmod.CONSTANTS:
            raise NotLiteral
        return None

    def node(self, tree: Tree) -> float:
        raise NotLiteral


class CheckSession:
    """What a command function sees as its session while checked: the settings so far, the
    limits of the generators and the runs (froth.interp.limits), and nothing else."""

    def __init__(self, settings) -> None:
        self.settings = settings

    def voronoi(self, n, seed=0, area=None, lloyd=0, mu2=None, walls=False, channel=None,
                obstacle=None, annulus=None):  # fmt: skip
        if annulus is not None:  # (an annulus too narrow for its bubbles)
            area = walled.annulus_check(n, *annulus)[2]
        limits.check_generator("voronoi", n, 1.0 / n if area is None else area, self.settings)
        limits.check_lloyd(lloyd)
        if walls and obstacle is not None:  # (an obstacle that does not fit in the box)
            walled.box_check(n, area, obstacle)
        elif channel is not None or obstacle is not None:  # (an obstacle that does not fit)
            walled.channel_check(n, area, channel, obstacle)
        raise Stop

    def honeycomb(self, nx, ny, area=None, angle=0.0, channel=False, walls=False):
        limits.check_generator("honeycomb", nx * ny, 1.0 if area is None else area, self.settings)
        if channel and nx < 2:  # (the generator's own refusal, before the run)
            walled.honeycomb_channel(nx, ny, area)
        if walls and nx < 2:
            walled.honeycomb_box(nx, ny, area)
        raise Stop

    def relax(self, time=None, until=None):
        if time is not None:
            limits.check_relax(time, self.settings)
        raise Stop

    def shear(self, strain, rate=None):
        limits.check_shear(strain, rate, self.settings)
        raise Stop

    def oscillate(self, amp, freq, cycles):
        limits.check_oscillate(amp, freq, cycles, self.settings)
        raise Stop

    def __getattr__(self, name: str):
        raise Stop


class Checker(Interpreter):
    """An interpreter that runs a command's function only as far as its literal values go."""

    def __init__(self, settings) -> None:
        super().__init__(CheckSession(settings))
        self.defined: set[str] = set()  # the procedures of the script and what it includes
        # the files the script's outputs name: resolved path -> (outputs.owner, branches)
        self.outputs: dict[str, tuple[dict, tuple]] = {}
        self.notes: list[str] = []  # what only a run can tell

    def env(self) -> dict[str, float]:
        return {}

    def value(self, node):
        if isinstance(node, Expr):
            node = node.node
        if isinstance(node, Tree) and node.data in ("or_", "and_", "not_", "compare"):
            raise NotLiteral
        src = self.source
        return exprmod.evaluate(node, {}, src.name, source=src.text, resolver=_Literals())

    def loop(self, kind, setup, passes, block, begin=None) -> None:
        setup()  # the loop's bounds (repeat N: N at most 1e9); its body is walked apart
        raise Stop

    def check_variable_name(self, name, loc=None) -> None:
        pass  # checked by run time, with the script's variables


def check_values(session, tree: Tree, source: Source) -> list[str]:
    """Check the literal values of ``tree`` (from ``source``) and of the files it includes
    or loads, against a copy of ``session``'s settings; raise the first FrothError. Returns
    the notes on what only a run can tell (a recursive procedure's depth)."""
    checker = Checker(session.settings.copy())
    checker._collect_procedures(tree, source, checker.defined, depth=0)
    with python_depth():  # the expressions are evaluated as deep as a run evaluates them
        _walk(checker, tree, source, depth=0)
    return checker.notes


def _walk(checker: Checker, tree: Tree, source: Source, depth: int) -> None:
    checker.sources.append(source)
    branches = _branches(tree)
    calls = CallChains(tree)
    try:
        for node in tree.iter_subtrees_topdown():
            name = str(node.data)
            if name in ("include", "load"):
                _follow(checker, node, source, depth)
            elif name in CHECKED:
                _command(checker, node, source)
            elif name == "call":
                note = calls.check(node, source)
                if note is not None and note not in checker.notes:
                    checker.notes.append(note)
            if name in OUTPUT_COMMANDS:
                _output(checker, node, source, branches.get(id(node), ()))
    finally:
        checker.sources.pop()


OUTPUT_COMMANDS = frozenset(("dump", "plot", "movie", "record", "checkpoint"))


def _branches(tree: Tree) -> dict[int, tuple]:
    """For each node under an `if`: the branches it is in, ((id of the if, the child it is
    in), ...), outermost first. Two outputs in different branches of one `if` never both
    run, so they cannot collide."""
    found: dict[int, tuple] = {}
    stack = [(tree, ())]
    while stack:
        node, inside = stack.pop()
        found[id(node)] = inside
        for i, child in enumerate(node.children):
            if isinstance(child, Tree):
                stack.append((child, (*inside, (id(node), i)) if node.data == "if" else inside))
    return found


def _exclusive(a: tuple, b: tuple) -> bool:
    here = dict(a)
    return any(node in here and here[node] != i for node, i in b)


def _output(checker: Checker, node: Tree, source: Source, branches: tuple) -> None:
    """An output command with its file named: refused, as `froth run` refuses it (Session.
    _claim), when an earlier output of another kind names the same file."""
    a = arguments(node)
    if getattr(a, "path", None) is None:
        return  # `record off`, `checkpoint off`
    kind = str(node.data)
    if kind == "record" and a.positions:
        kind = "trajectory"
    path = checker.output_path(a.path)
    try:
        key = fileio.resolve(path)
    except FrothError:
        return  # an empty name: the command's own error, at run time
    first = checker.outputs.get(key)
    loc = node_loc(node, source)
    if first is None:
        by = "record positions" if kind == "trajectory" else kind
        where = [loc.file, loc.line, loc.column]
        checker.outputs[key] = (outputs.owner(kind, path, by, where), branches)
    elif first[0]["kind"] != kind and not _exclusive(first[1], branches):
        at = node if kind in ("dump", "plot") else a.path  # where `froth run` puts the caret
        raise outputs.refusal(kind, path, first[0]).with_loc(node_loc(at, source))
    elif kind == "record" and not a.append and not _exclusive(first[1], branches):
        note = outputs.restarted(path, first[0], node_loc(a.path, source))
        if note not in checker.notes:
            checker.notes.append(note)


def _command(checker: Checker, node: Tree, source: Source) -> None:
    cmd = COMMANDS[str(node.data)]
    try:
        cmd.func(checker, arguments(node))
    except (NotLiteral, Stop):
        if node.data == "set":
            _lenient(checker, node)
    except ArgumentError as err:
        raise err.with_loc(node_loc(err.node, source)) from None
    except FrothError as err:
        raise err.with_loc(node_loc(node, source)) from None


def _lenient(checker: Checker, node: Tree) -> None:
    """A `set` of a value known only at run time: the setting takes the end of its range
    that refuses least (the largest max_time, the largest l_max; dt and dt_max auto and one
    step a cycle, which refuse no run for its steps)."""
    a = arguments(node)
    setting = REGISTRY.get(str(a.name).lower()) if a.name is not None else None
    if setting is not None and setting.name in ("max_time", "l_max"):
        checker.session.settings.set(setting.name, setting.maximum)
    elif setting is not None and setting.name in ("dt", "dt_max", "steps_per_cycle"):
        checker.session.settings.set(
            setting.name, 1 if setting.name == "steps_per_cycle" else "auto"
        )


def _follow(checker: Checker, node: Tree, source: Source, depth: int) -> None:
    """Check an included script, or a loaded datafile or script, if the file exists."""
    if depth >= MAX_INCLUDE_DEPTH:
        return  # run time refuses a deeper nesting; a guarded recursion may never reach it
    tok = arguments(node).path
    path = Interpreter._resolve(checker.string(tok), source)
    if not os.path.exists(path):
        return  # the script may write it before it reads it
    loc = node_loc(tok, source)
    if node.data == "include":
        text = read_text(path, loc, limit=MAX_INCLUDE_CHARS, regular=True)
    else:
        text = read_text(path, loc)
        if datafile.is_se_name(path) or datafile.is_datafile(text):
            _datafile(checker, path, text, loc, depth)
            return
        if len(text) > MAX_INCLUDE_CHARS:  # a loaded script is run as an include
            read_text(path, loc, limit=MAX_INCLUDE_CHARS, regular=True)
    sub = Source.of_file(path, text)
    subtree = parse(text, sub)
    checker._check(subtree, sub, checker.defined)  # unknown commands, settings, procedures
    _walk(checker, subtree, sub, depth + 1)


def _datafile(checker: Checker, path: str, text: str, loc, depth: int) -> None:
    """Check a loaded datafile: its text (read once, by _follow) parsed as ``load`` parses
    it, its settings applied, the commands after its ``read`` checked."""
    try:
        loaded = datafile.loads(text, path)
    except FrothError as err:
        raise err if err.loc is not None else err.with_loc(loc) from None
    for name, value in (loaded.settings or {}).items():
        checker.session.settings.set(name, value)
    commands = (getattr(loaded, "commands", "") or "").strip()
    if commands and getattr(loaded, "format", "froth") != "fe":
        first = int(getattr(loaded, "commands_line", 1) or 1)
        sub = Source.of_file(path, text)
        subtree = parse(loaded.commands, sub, first_line=first)
        _walk(checker, subtree, sub, depth + 1)
