"""Parse and run command text (grammar/commands.lark) against a Session.

One grammar rule per command; ``Interpreter.visit`` finds the command's registered function
by the rule's name (``froth.interp.commands.COMMANDS``), so adding a command is one rule, one
decorated function and one help page. Control flow (blocks, repeat, for, if, procedures)
runs here; errors carry file:line:col and a caret.
"""

from __future__ import annotations

import gc
import hashlib
import math
import os
import re
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.tree import Meta

from froth.errors import FrothError, FrothInterrupted, SourceLoc
from froth.interp.commands import COMMANDS, canonical, command_names, usage
from froth.interp.context import (
    MAX_READ_CHARS,  # noqa: F401 - froth.interp.interpreter.MAX_READ_CHARS, as before
    BreakLoop,
    ContinueLoop,
    QuitScript,
    read_text,
    suggest,
)
from froth.interp.elements import (
    PLURALS,
    ElementTable,
    attribute_names,
    element_kind,
    has_attribute,
    scalar,
)
from froth.interp.se import EMPTY_AGGREGATE, SE_OPERATORS, se_answer
from froth.interp.se_lang import SETTABLE_TEXT, SEStatements
from froth.lang import expr as exprmod
from froth.lang import lines
from froth.lang import quantities as quantmod
from froth.lang.args import ArgumentError, Block, Element, Expr, arguments
from froth.lang.expr import grammar_path
from froth.mesh import geometry
from froth.settings import REGISTRY

MAX_CALL_DEPTH = 100  # procedure calls nested at once, wherever the call sits
MAX_BLOCK_DEPTH = 50  # blocks `{ }` (and `else if`s) nested in one file, checked before it runs
# Python frames the interpreter takes for one procedure call and for one block around it
# (measured: a call 6, an `if` block 6, a loop's 8), so that the recursion limit needed for
# the deepest nesting the limits allow is known: a froth call never meets Python's limit
# before MAX_CALL_DEPTH. (Python >= 3.11 keeps these frames off the C stack.)
_FRAMES_CALL, _FRAMES_BLOCK = 12, 10
_FRAMES_EXPR = 20_000  # an expression of one 10,000-character line, at the innermost call
PYTHON_DEPTH = (MAX_CALL_DEPTH + 20 + 2) * (
    _FRAMES_CALL + MAX_BLOCK_DEPTH * _FRAMES_BLOCK
) + _FRAMES_EXPR
if sys.version_info < (3, 11):  # pragma: no cover - frames on the C stack: stay well inside it
    PYTHON_DEPTH = 10_000  # (100 calls in 5 blocks each; deeper gets "nested too deeply")
MAX_INCLUDE_DEPTH = 20
MAX_INCLUDE_CHARS = 10_000_000  # an included script (10 MB of text); docs/limits.md
MAX_LINE_CHARS = 10_000  # one line of a script with its continuations: expression size
MAX_SCRIPT_CHARS = MAX_INCLUDE_CHARS  # a script's text (a datafile may be larger)
MAX_SCRIPT_TOKENS = 300_000  # a script's words, numbers, symbols: under 10 s of CPU to run


# ------------------------------------------------------------------ quantities and elements
LOOP_RULES = frozenset(("repeat", "for", "for_range", "while", "foreach"))
# the statements with a `{ }` (define_command: Surface Evolver's `NAME := { ... }`)
_HOLDS_BLOCKS = LOOP_RULES | {"block", "if", "procedure", "define_command"}
_DEFINES = ("procedure", "define_command")
_RELAXES = (
    "hessian",
    "hessian_seek",
)  # commands that run `relax until` (a checkpoint's)  # the statements that define a procedure

# bare names with a value of their own (besides every setting by name)
BARE_QUANTITIES = ("energy", "time", "strain")
# Surface Evolver's names of the same things (read-only, as in SE)
SE_QUANTITIES = {
    "total_energy": "energy",
    "vertex_count": "points",
    "edge_count": "segments",
    "facet_count": "bubbles",
    "body_count": "bubbles",
}
# NAME.KEY quantities computed when read (the rest are the last result of the command)
LIVE_RESULTS = ("stress", "info", "areas", "t1", "energy")
RESULT_COMMANDS = ("modulus", "yield", "moduli", "relax", "shear", "oscillate", "voronoi")
RESULT_EXAMPLES = {
    "stress": "stress.sxy",
    "info": "info.bubbles",
    "areas": "areas.mean",
    "t1": "t1.count",
    "energy": "energy.energy, or energy alone",
    "modulus": "modulus.G",
    "yield": "yield.sigma_Y",
    "moduli": "moduli.G1",
    "relax": "relax.steps",
    "shear": "shear.steps",
    "oscillate": "oscillate.steps",
    "voronoi": "voronoi.mu2",
}


@cache
def parser() -> Lark:
    """The command-language parser (LALR, positions on every node)."""
    return Lark.open(
        str(grammar_path("commands.lark")),
        parser="lalr",
        propagate_positions=True,
        maybe_placeholders=True,
        cache=True,
    )


@dataclass
class Source:
    """A text being run: its name (for messages), its text and its lines."""

    name: str
    text: str
    directory: str | None = None
    first_line: int = 1  # the line of its input ``text`` starts on (the REPL's later inputs)
    _lines: list[str] | None = field(default=None, repr=False, compare=False)

    @property
    def lines(self) -> list[str]:
        """The text's lines, split when a message first needs one (a million-line script
        that runs without an error never splits them)."""
        if self._lines is None:
            self._lines = self.text.splitlines()
        return self._lines

    @classmethod
    def of_file(cls, path: str, text: str) -> Source:
        """The text of the file ``path``: relative names in it are looked for beside it."""
        return cls(path, text, directory=str(Path(path).resolve().parent))

    def loc(self, line: int | None, column: int | None) -> SourceLoc:
        if line is None:
            return SourceLoc(self.name)
        return SourceLoc(self.name, line, column or 0, self.line_text(line))

    def line_text(self, line: int) -> str | None:
        """The text of line ``line`` (counted as in its input), or None."""
        k = line - self.first_line
        return self.lines[k] if 0 <= k < len(self.lines) else None


def node_loc(node: Tree | Token | Meta | Expr | Block | Element, source: Source) -> SourceLoc:
    """Where a node starts: a token, a tree, a tree's meta, or a piece of a command's typed
    arguments (froth.lang.args: an Expr or Block at its tree, an Element at its meta)."""
    if isinstance(node, (Expr, Block)):
        node = node.node
    elif isinstance(node, Element):
        node = node.meta
    if isinstance(node, Token):
        return source.loc(node.line, node.column)
    meta = node if isinstance(node, Meta) else node.meta
    if meta.empty:
        return SourceLoc(source.name)
    return source.loc(meta.line, meta.column)


# ------------------------------------------------------------------ parse errors
_WORD = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")

_TOKEN_NAMES = {
    "_NL": "end of line",
    "$END": "end of input",
    "LBRACE": "'{'",
    "RBRACE": "'}'",
    "LPAR": "'('",
    "RPAR": "')'",
    "STRING": 'a "quoted string"',
    "NAME": "a name",
    "NUMBER": "a number",
    "COMMA": "','",
    "EQUAL": "'='",
}


def _statement_prefix(line: str, column: int) -> str:
    """The text of the current statement before ``column`` (1-based) on ``line``."""
    before = line[: max(column - 1, 0)]
    for sep in (";", "{", "}"):
        before = before.rsplit(sep, 1)[-1]
    return before.strip()


def _parse(text: str) -> Tree:
    """``parser().parse(text)`` with the cyclic garbage collector paused: lark allocates
    several objects a token, none of them cyclic garbage, and the collector's passes over
    them took 15% of the parse of a 50,000-line script."""
    was = gc.isenabled()
    gc.disable()
    try:
        return parser().parse(text)
    finally:
        if was:
            gc.enable()


def is_incomplete(text: str) -> bool:
    """True if ``text`` ends inside an open ``{`` block (the REPL then asks for more)."""
    try:
        parser().parse(text)
    except UnexpectedToken as err:
        return err.token.type == "$END" and "RBRACE" in err.expected
    except UnexpectedEOF:
        return True
    except UnexpectedInput:
        return False
    return False


def translate_parse_error(err: UnexpectedInput, source: Source) -> FrothError:
    """A friendly FrothError (with caret) for a lark parse failure."""
    line = getattr(err, "line", None)
    column = getattr(err, "column", None)
    if line is None or line < 1:
        line = source.first_line + max(len(source.lines), 1) - 1
        column = len(source.lines[-1]) + 1 if source.lines else 1
    loc = source.loc(line, column)
    line_text = source.line_text(line) or ""

    se_error = _se_parse_error(line_text, column, source, line)
    if se_error is not None:
        return se_error
    if isinstance(err, UnexpectedCharacters):
        ch = line_text[column - 1] if 0 < column <= len(line_text) else "?"
        if ch in "\"'":
            return FrothError("unterminated string (strings end on the same line)", loc)
        return FrothError(f"unexpected character {ch!r}", loc)

    token = getattr(err, "token", None)
    expected = set(getattr(err, "expected", ()) or ())
    if re.match(r"\s*for\b", line_text, flags=re.I) and ".." in line_text:
        return FrothError(
            "a range is written `for VAR = A to B [step C]` or `for VAR in A..B`",
            loc,
            hint="or `for VAR in V1, V2, ...`",
        )
    prefix = _statement_prefix(line_text, column)
    words = prefix.split()
    at_end = token is not None and (token.type in ("$END", "_NL") or not str(token).strip())
    whole = _statement_prefix(line_text, len(line_text) + 1).split() if at_end else []
    if token is not None and str(token) in (";", "}"):
        whole = words  # `set E_hat; relax 1`
    if len(whole) == 2 and whole[0].lower() == "set":
        if whole[1].lower() in REGISTRY:  # `set E_hat`: the caret at the end of the line
            end = len(line_text.rstrip()) + 1 if at_end else column
            return FrothError(
                f"set {whole[1]} needs a value",
                source.loc(line, end),
                hint=f"usage: set {whole[1]} VALUE (`help set` lists the values it takes)",
            )
    if token is not None and token.type == "$END":
        if "RBRACE" in expected:
            return FrothError("unexpected end of input: a '{' block is not closed", loc)
        cname = canonical(words[0]) if words else None
        hint = "usage: " + "  |  ".join(usage(cname)) if cname else None
        return FrothError("unexpected end of input", loc, hint=hint)
    if not words and token is not None and token.type not in ("RBRACE",):
        return FrothError(
            f"unexpected {str(token)!r}: a statement starts with a command, `NAME = value` "
            "or a procedure call",
            loc,
            hint="`help` lists the commands",
        )
    shown = repr(str(token)) if token is not None and str(token).strip() else "end of line"
    if token is not None and token.type == "_NL":
        shown = "end of line"
    if len(words) >= 1 and _WORD.fullmatch(words[0]):
        first = words[0].lower()
        if first not in COMMANDS and first not in command_names():
            if len(words) == 1 and token is not None and token.type not in ("EQUAL", "LPAR"):
                message, hint = unknown_command(words[0], command_names())
                start_col = line_text.find(words[0], 0) + 1 if words[0] in line_text else column
                # point at the unknown word itself
                idx = _find_word(line_text, words[0], column)
                if idx is not None:
                    start_col = idx + 1
                return FrothError(message, source.loc(line, start_col), hint=hint)
        else:
            name = first
            cname = canonical(name)
            if token is not None and token.type == "EQUAL" and len(words) == 1:
                also = " (and the quantity energy)" if cname == "energy" else ""
                idx = _find_word(line_text, words[0], column)
                return FrothError(
                    f"'{words[0]}' is the command {cname}{also}; a variable cannot take its name",
                    source.loc(line, idx + 1 if idx is not None else column),
                )
            hint = "usage: " + "  |  ".join(usage(cname)) if cname else None
            return FrothError(f"unexpected {shown} in `{cname or name}`", loc, hint=hint)
    if token is not None and token.type == "RBRACE":
        return FrothError("unexpected '}' (no block is open)", loc)
    want = sorted({_TOKEN_NAMES.get(t, t.strip("_").lower()) for t in expected})[:6]
    hint = "expected " + ", ".join(want) if want else None
    return FrothError(f"unexpected {shown}", loc, hint=hint)


def unknown_command(word: str, choices, kind: str = "unknown command") -> tuple[str, str]:
    """(message, hint) for a command froth does not know: Surface Evolver's answer for an SE
    word (froth.interp.se), else "did you mean" for a near miss, else where to look."""
    answer = se_answer(word)
    if answer is not None:
        return answer
    return f"{kind} '{word}'", suggest(word, choices) or "`help` lists the commands"


def _se_parse_error(line_text: str, column: int, source: Source, line: int) -> FrothError | None:
    """A parse error in a statement written in Surface Evolver's spellings: `x +=` or
    `x :=` without a value, an assignment to what cannot take one (`stress.sxy := 2`),
    `set body[3] target` without a value, `#define`, an SE word froth lacks. None if the
    statement is not one of these."""
    start = max(
        line_text.rfind(sep, 0, max(column - 1, 0)) for sep in (";", "{", "}")
    )  # the statement begins after the last separator before the error
    start = start + 1 if start >= 0 else 0
    stmt = line_text[start:]
    lead = len(stmt) - len(stmt.lstrip())
    m = re.match(r"([A-Za-z_][A-Za-z_0-9.\[\]]*)\s*(:=|\+=|-=|\*=|/=)(.*)", stmt.lstrip())
    if m and m.group(2) in SE_OPERATORS:
        name, op, rest = m.group(1), m.group(2), m.group(3).split(";")[0]
        col = start + lead + 1 + m.start(2)
        if not rest.strip():
            return FrothError(
                f"`{name} {op}` needs a value after it",
                source.loc(line, col + len(op)),
                hint=f"write {name} {op} EXPR",
            )
        if column <= col:  # the name cannot be assigned (an error in the value: the parser's)
            return FrothError(
                f"'{name}' cannot take {op}",
                source.loc(line, start + lead + 1),
                hint=f"{op} assigns to a variable or to a settable element attribute: "
                f"{SETTABLE_TEXT}",
            )
    m = re.match(r"#\s*([A-Za-z_]+)", stmt.lstrip())
    if m:
        return FrothError(
            f"froth has no #{m.group(1)} in a script (Surface Evolver's macros)",
            source.loc(line, start + lead + 1),
            hint="a script variable is `NAME = EXPR`",
        )
    m = re.match(r"set\s+([A-Za-z]+)\s*\[([^\]]*)\]\s*\.?\s*([A-Za-z_]+)\s*$", stmt.lstrip(), re.I)
    if m:  # SE's `set body[3] target` (froth's `set bubble[3].target_area`) without a value
        kind, index, attr = m.groups()
        return FrothError(
            f"`{stmt.strip()}` needs a value",
            source.loc(line, len(line_text.rstrip()) + 1),
            hint=f"usage: set {kind}[ID] {attr} VALUE",
        )
    m = _WORD.match(stmt.lstrip())
    follows = stmt.lstrip()[m.end() :].lstrip()[:1] if m else ""
    if m and m.group(0).lower() not in command_names() and follows != "=":
        answer = se_answer(m.group(0))
        if answer is not None:
            return FrothError(answer[0], source.loc(line, start + lead + 1), hint=answer[1])
    return None


def _find_word(line: str, word: str, before_col: int) -> int | None:
    """Index of the last whole occurrence of ``word`` before ``before_col``."""
    best = None
    for m in re.finditer(r"\b" + re.escape(word) + r"\b", line):
        if m.start() < before_col - 1:
            best = m.start()
    return best


def parse(text: str, source: Source | None = None, first_line: int = 1) -> Tree:
    """Parse command text into a tree, or raise FrothError with a caret. An `else` on the
    line after an `if`'s `}` is joined to that `if` (``attach_else``). ``first_line``: the
    line of ``source`` the text starts on (the commands after a datafile's `read`), so that
    positions are the file's."""
    source = source or Source("<script>", text)
    check_line_lengths(text, source, first_line)
    check_script_size(text, source, first_line)
    if first_line > 1:  # one comment over the lines before: the parser takes one step
        pad = "\n" if first_line == 2 else "/*" + "\n" * (first_line - 2) + "*/\n"
        text = pad + text
    try:
        tree = _parse(text)
    except UnexpectedInput as err:
        raise translate_parse_error(err, source) from None
    attach_else(tree, source)
    return tree


def attach_else(tree: Tree, source: Source) -> None:
    """Join every `else` statement to the `if` just before it in the same block (blank lines
    and comments between are allowed: the grammar keeps only statements)."""
    for node in list(tree.iter_subtrees()):
        if node.data not in ("start", "block"):
            continue
        kept: list = []
        for child in node.children:
            if isinstance(child, Tree) and child.data == "else_clause":
                prev = kept[-1] if kept else None
                if not (isinstance(prev, Tree) and prev.data == "if"):
                    raise FrothError(
                        "`else` without an `if` just before it", node_loc(child, source)
                    )
                last = prev
                while isinstance(last.children[2], Tree) and last.children[2].data == "if":
                    last = last.children[2]
                if last.children[2] is not None:
                    raise FrothError("this `if` already has an `else`", node_loc(child, source))
                last.children[2] = child.children[0]
                continue
            kept.append(child)
        node.children = kept


# ------------------------------------------------------------------ the interpreter
@dataclass
class Procedure:
    name: str
    params: list[str]
    body: Tree
    source: Source


class Interpreter(SEStatements):
    """Runs parsed command trees. ``visit(tree)`` dispatches by rule name: registered
    commands go to their function in ``froth.interp.commands``, the rest to methods here."""

    def __init__(self, session) -> None:
        self.session = session
        self.globals: dict[str, float] = {}
        self.frames: list[dict[str, float]] = []
        self.procedures: dict[str, Procedure] = {}
        self.sources: list[Source] = []
        self.include_depth = 0
        self.bound: dict[str, tuple[str, int]] = {}  # foreach names -> (kind, index)
        self.current: list[tuple[str, int]] = []  # the element an aggregate is looking at
        self._table: ElementTable | None = None
        self._eval_depth = 0
        # where the script is, for a checkpoint: one frame per block ({"k": "block", "i":
        # the statement running}) and per loop, if or procedure call (froth.interp.checkpoint)
        self.position: list[dict] = []
        self.resume: list[dict] = []  # frames of a checkpoint still to walk back into
        self.resume_protocol: dict | None = None  # a relax/shear/oscillate to finish
        self.opaque = 0  # > 0 inside a construct a checkpoint cannot return into (foreach)
        # the commands running (innermost last), for the outputs they claim: (name, tree,
        # source); command_loc() makes the SourceLoc when it is asked for
        self.commands: list[tuple[str, Tree, Source]] = []

    # ------------------------------------------------------------ entry points
    @property
    def source(self) -> Source:
        return self.sources[-1] if self.sources else Source("<script>", "")

    def run_text(
        self, text: str, name: str = "<script>", directory: str | None = None, first_line: int = 1
    ) -> None:
        """Parse, check and run ``text``; ``first_line``: the line of the input it starts on
        (the REPL numbers the lines of a session, piped or typed, from 1 on)."""
        source = Source(name, text, directory=directory, first_line=first_line)
        with self.session.at_once():  # parsing a huge script: one Ctrl-C stops it
            tree = parse(text, source, first_line)
            self.check_tree(tree, source)
        self.run_tree(tree, source)

    def check_text(self, text: str, name: str = "<script>", directory: str | None = None) -> Tree:
        source = Source(name, text, directory=directory)
        tree = parse(text, source)
        self.check_tree(tree, source)
        return tree

    def run_tree(self, tree: Tree, source: Source) -> None:
        self.sources.append(source)
        try:
            with python_depth():
                self.visit(tree)
        except QuitScript:
            if len(self.sources) > 1:
                raise
            self.session.quit_requested = True
        except RecursionError:  # pragma: no cover - the limits above keep below it
            raise FrothError("the script is nested too deeply", node_loc(tree, source)) from None
        finally:
            self.sources.pop()

    def run_file(self, path: str) -> None:
        """Run a script, or load a datafile and run its commands after `read` (the same as
        ``Session.open(path, commands="run")``, which is the one way in)."""
        self.session.open(path, commands="run")

    def datafile_commands(self, path: str, text: str, loaded, run: bool = True, note=None):
        """Check, and with ``run`` run, the commands after a datafile's `read` (``loaded``:
        its froth.lang.datafile.LoadResult, ``text`` the file's text); without ``run``,
        return their tree (None if there are none). A Surface Evolver
        file's kept statements run one by one: one froth cannot run (a name only SE knows)
        is passed to ``note`` and skipped, as the lines froth did not keep are."""
        commands = (getattr(loaded, "commands", "") or "").strip()
        if not commands:
            return None  # (a Surface Evolver file's other commands are listed by the loader)
        first = int(getattr(loaded, "commands_line", 1) or 1)
        source = Source.of_file(path, text)
        tree = parse(loaded.commands, source, first_line=first)
        self.check_tree(tree, source)
        if not run:
            return tree
        if getattr(loaded, "format", "froth") != "fe":
            self.run_tree(tree, source)
            return None
        # one tree per statement, so a checkpoint could not find its place again
        self.opaque += 1
        try:
            for stmt in tree.children:
                try:
                    self.run_tree(Tree("start", [stmt]), source)
                except FrothInterrupted:
                    raise
                except FrothError as err:
                    where = f"{path}:{err.loc.line}" if err.loc and err.loc.line else path
                    if note is not None:
                        note(f"note: {where}: {err.message} (Surface Evolver command, not run)")
        finally:
            self.opaque -= 1

    def script_id(self, path: str, text: str) -> None:
        """The top-level script a checkpoint belongs to: (path, sha256 of its text) as
        ``session.script`` (froth.interp.checkpoint); an included file does not count."""
        if not self.sources:
            self.session.script = (path, hashlib.sha256(text.encode("utf-8")).hexdigest())

    # ------------------------------------------------------------ static checks
    def check_tree(self, tree: Tree, source: Source) -> None:
        """Errors that need no running: unknown settings, unknown commands/procedures."""
        defined = set(self.procedures)
        self._collect_procedures(tree, source, defined, depth=0)
        self._check(tree, source, defined)

    def _collect_procedures(self, tree: Tree, source: Source, out: set[str], depth: int) -> None:
        """Procedure names defined in ``tree`` and in the scripts it includes or loads."""
        for node in tree.iter_subtrees():
            if node.data == "procedure":
                out.add(str(arguments(node).name))
            elif node.data == "define_command":
                out.add(str(node.children[0]))
            elif node.data in ("include", "load") and depth < MAX_INCLUDE_DEPTH:
                path = self._resolve(self.string(arguments(node).path), source)
                try:  # bounded as `include` is: a huge or endless file is refused when run
                    text = read_text(path, limit=MAX_INCLUDE_CHARS, regular=True)
                    sub = Source.of_file(path, text)
                    check_line_lengths(text, sub)
                    check_script_size(text, sub)
                    subtree = _parse(text)
                except FrothInterrupted:
                    raise  # (a FrothError too: one Ctrl-C stops the check at once)
                except (FrothError, UnexpectedInput):
                    continue  # reported when it runs
                self._collect_procedures(subtree, sub, out, depth + 1)

    def _check_loops(self, tree: Tree, source: Source) -> None:
        """`break` and `continue` only inside a loop (a procedure body starts afresh)."""
        stack = [(tree, False)]
        while stack:
            node, in_loop = stack.pop()
            for child in node.children:
                if not isinstance(child, Tree):
                    continue
                if child.data in ("break", "continue") and not in_loop:
                    raise FrothError(
                        f"`{child.data}` outside a loop",
                        node_loc(child, source),
                        hint="it leaves (break) or restarts (continue) the innermost repeat, "
                        "for, while or foreach",
                    )
                if child.data in LOOP_RULES:
                    stack.append((child, True))
                elif child.data in _DEFINES:
                    stack.append((child, False))
                elif child.data in ("block", "if"):
                    stack.append((child, in_loop))

    def _check_nesting(self, tree: Tree, source: Source) -> None:
        """Blocks nested at most MAX_BLOCK_DEPTH deep (an `else if` is a block in the
        `else`; a procedure's body counts from its own braces): the interpreter recurses
        through them, and this bounds the Python frames of one procedure call."""
        stack = [(tree, 0)]
        while stack:
            node, depth = stack.pop()
            for k, child in enumerate(node.children):
                if not isinstance(child, Tree) or child.data not in _HOLDS_BLOCKS:
                    continue  # (an expression holds no block: not walked)
                inner = 0 if child.data in _DEFINES else depth  # a body starts afresh
                if child.data == "block" or (node.data == "if" and k == 2 and child.data == "if"):
                    inner += 1
                    if inner > MAX_BLOCK_DEPTH:
                        raise FrothError(
                            f"blocks nested more than {MAX_BLOCK_DEPTH} deep (an `else if` "
                            "counts as a block inside the `else`)",
                            node_loc(child, source),
                            hint="a procedure can hold the inner blocks: its body starts "
                            "at depth 1 again",
                        )
                stack.append((child, inner))

    def _check(self, tree: Tree, source: Source, defined: set[str]) -> None:
        self._check_loops(tree, source)
        self._check_nesting(tree, source)
        for node in tree.iter_subtrees():
            if node.data == "set" and (name_tok := arguments(node).name) is not None:
                if str(name_tok).lower() not in REGISTRY:
                    hint = suggest(str(name_tok), [s.name for s in REGISTRY.values()])
                    raise FrothError(
                        f"unknown setting '{name_tok}'",
                        node_loc(name_tok, source),
                        hint=hint or "`help set` lists the settings",
                    )
            elif node.data == "call":
                name = str(node.children[0])
                if name not in defined:
                    choices = sorted(defined) + sorted(COMMANDS)
                    kind = "unknown procedure" if len(node.children) > 1 else "unknown command"
                    message, hint = unknown_command(name, choices, kind)
                    raise FrothError(message, node_loc(node.children[0], source), hint=hint)

    # ------------------------------------------------------------ dispatch
    def visit(self, tree: Tree):
        cmd = COMMANDS.get(tree.data)
        if cmd is not None:
            return self.run_command(cmd, tree)
        method = getattr(self, "rule_" + str(tree.data), None)
        if method is None:  # pragma: no cover - a grammar rule without a handler
            raise FrothError(f"internal: no handler for rule '{tree.data}'")
        return method(tree)

    def command_loc(self) -> tuple[str, SourceLoc] | None:
        """The command running now (the innermost): its name and where it is; None
        outside a script (the Python API calling the Session)."""
        if not self.commands:
            return None
        name, tree, source = self.commands[-1]
        return name, node_loc(tree, source)

    def run_command(self, cmd, tree: Tree):
        self.check_interrupt()
        self.commands.append((cmd.name, tree, self.source))
        try:
            if self.resume_protocol is not None and not self.resume:
                result = self._finish_protocol(cmd, tree)
            else:
                result = cmd.func(self, arguments(tree))  # typed (froth.lang.args), or the tree
        except ArgumentError as err:
            raise err.with_loc(node_loc(err.node, self.source)) from None
        except FrothError as err:
            raise err.with_loc(node_loc(tree, self.source)) from None
        except (ArithmeticError, ValueError) as err:
            raise FrothError(f"{cmd.name}: {err}", node_loc(tree, self.source)) from None
        finally:
            self.commands.pop()
        if isinstance(result, dict):
            result = {"command": cmd.name, **{k: v for k, v in result.items() if k != "command"}}
            self.session.emit(result)
        self.session.redraw()  # the live view (`show`), when one is open and a redraw is due
        return result

    def check_interrupt(self) -> None:
        if self.session.interrupt.is_set():
            self.session.interrupt.clear()
            raise FrothInterrupted("interrupted")

    def statements(self, children) -> None:
        start = 0
        back = self.resume_frame("block")
        if back is not None:  # resuming: the statements before are done (their effects are
            start = int(back["i"])  # in the checkpoint); procedures are defined again
            pending, self.resume_protocol = self.resume_protocol, None
            try:
                for stmt in children[:start]:
                    if isinstance(stmt, Tree) and stmt.data in _DEFINES:
                        self.visit(stmt)
            finally:
                self.resume_protocol = pending
        frame = {"k": "block", "i": start}
        self.position.append(frame)
        try:
            for i in range(start, len(children)):
                stmt = children[i]
                if stmt is None:
                    continue
                frame["i"] = i
                try:  # a signal between statements: located at the one it kept from running
                    self.check_interrupt()
                    self.session.checkpoint_boundary()  # (its errors: at `checkpoint`)
                    self.visit(stmt)
                except FrothError as err:
                    raise err.with_loc(node_loc(stmt, self.source)) from None
        finally:
            self.position.pop()

    # ------------------------------------------------------------ checkpoint and resume
    def resume_frame(self, kind: str) -> dict | None:
        """The next frame of a checkpoint being resumed into, if any (it must be a ``kind``)."""
        if not self.resume:
            return None
        frame = self.resume.pop(0)
        if frame.get("k") != kind:
            raise FrothError(
                f"cannot resume: the checkpoint was inside a {frame.get('k')} where this "
                f"script has a {kind}"
            )
        return frame

    def resumable(self) -> bool:
        """Whether a checkpoint taken now could be resumed into (not inside a foreach, not
        while a resume is still walking back in)."""
        return self.opaque == 0 and not self.resume and self.resume_protocol is None

    def _finish_protocol(self, cmd, tree: Tree):
        state, self.resume_protocol = self.resume_protocol, None
        kind = state["call"]["command"]
        # Surface Evolver's hessian and hessian_seek run `relax until` (se_commands)
        same = COMMANDS[kind] is cmd or (kind == "relax" and cmd.name in _RELAXES)
        if cmd.name not in ("relax", "shear", "oscillate", *_RELAXES) or not same:
            raise FrothError(
                f"cannot resume: the checkpoint was taken in a {kind}, and this statement is "
                f"a {cmd.name}",
                node_loc(tree, self.source),
            )
        return self.session.resume_protocol(state)

    def rule_start(self, tree: Tree) -> None:
        self.statements(tree.children)

    def rule_block(self, tree: Tree) -> None:
        self.statements(tree.children)

    # ------------------------------------------------------------ variables
    def env(self) -> dict[str, float]:
        if self.frames:
            return {**self.globals, **self.frames[-1]}
        return self.globals

    def builtin(self, name: str) -> str | None:
        """What a name means before any variable: "the setting E_hat", "the quantity
        energy", or None."""
        low = name.lower()
        if low in BARE_QUANTITIES:
            return f"the quantity {low}"
        if low in SE_QUANTITIES:
            return f"the Surface Evolver quantity {low}"
        if low in REGISTRY:
            return f"the setting {REGISTRY[low].name}"
        return None

    def check_variable_name(self, name: str, loc: SourceLoc | None = None) -> None:
        """A script's names shadow no setting, quantity or element name: an error naming both."""
        what = self.builtin(name)
        if what is not None:
            hint = (
                f"`set {REGISTRY[name.lower()].name} VALUE` changes the setting"
                if what.startswith("the setting")
                else None
            )
            raise FrothError(
                f"the variable '{name}' would hide {what}; choose another name", loc, hint=hint
            )
        if name in self.bound:
            kind = self.bound[name][0]
            raise FrothError(f"'{name}' is the {kind} of a foreach loop; choose another name", loc)

    def assign_name(self, name: str, value: float) -> None:
        self.check_variable_name(name)
        if self.frames and name in self.frames[-1]:
            self.frames[-1][name] = value
        elif self.frames and name not in self.globals:
            self.frames[-1][name] = value
        else:
            self.session.move_walls(name, value)  # (first: a move it refuses leaves both)
            self.globals[name] = value
            self.move_quantities(name, value)

    def move_quantities(self, name: str, value: float) -> None:
        """A parameter a quantity's integrand reads takes its new value there too (SE
        evaluates the integrand's formula at each use)."""
        foam = self.session.foam
        if foam is None:
            return
        for i, q in enumerate(foam.quantities):
            if name in q.get("params", {}):  # a new dict: a copy of the foam keeps its own
                foam.quantities[i] = {**q, "params": {**q["params"], name: float(value)}}

    def rule_assign(self, tree: Tree) -> None:
        name, node = tree.children
        self.check_variable_name(str(name), self.loc(name))
        self.assign_name(str(name), self.number(node))

    # ------------------------------------------------------------ evaluation
    def value(self, node):
        """Evaluate a condition or an arithmetic expression: a float or a bool. Quantities,
        elements and aggregates are read from the foam now (one ElementTable per evaluation).
        ``node`` is a tree, or an Expr of a command's typed arguments."""
        if isinstance(node, Expr):
            node = node.node
        if self._eval_depth == 0:
            self._table = None  # the foam may have changed since (relax, shear, set, fix)
        self._eval_depth += 1
        try:
            return self._value(node)
        finally:
            self._eval_depth -= 1
            if self._eval_depth == 0:
                self._table = None

    def _value(self, node):
        if isinstance(node, Tree):
            kind = node.data
            if kind == "or_":
                return bool(self.value(node.children[0])) or bool(self.value(node.children[1]))
            if kind == "and_":
                return bool(self.value(node.children[0])) and bool(self.value(node.children[1]))
            if kind == "not_":
                return not bool(self.value(node.children[0]))
            if kind == "compare":
                a, op, b = node.children
                x, y = self.number(a), self.number(b)
                return {
                    "==": x == y,
                    "!=": x != y,
                    "<": x < y,
                    "<=": x <= y,
                    ">": x > y,
                    ">=": x >= y,
                }[str(op)]
        src = self.source
        shifted = src.first_line != 1  # (expr finds a line's text by its number in src.text)
        try:
            return exprmod.evaluate(
                node, self.env(), src.name, source=None if shifted else src.text, resolver=self
            )
        except FrothError as err:
            loc = err.loc
            if shifted and loc is not None and loc.text is None and loc.file == src.name:
                err.loc = src.loc(loc.line or None, loc.column)
            raise
        except (ArithmeticError, ValueError) as err:
            raise FrothError(str(err), node_loc(node, src)) from None

    def number(self, node) -> float:
        v = self.value(node)
        return float(v)

    # ------------------------------------------------------------ the resolver (froth.lang.expr)
    def table(self) -> ElementTable:
        if self._table is None or self._table.foam is not self.session.foam:
            self._table = ElementTable(self.session)
        return self._table

    def name(self, tok: Token) -> float | None:
        """A name's value when it is not a plain variable: an attribute of the element an
        aggregate is looking at, a quantity (energy, time, strain) or a setting; else None."""
        key = str(tok)
        if self.current:
            kind, index = self.current[-1]
            if has_attribute(self.session.foam, kind, key):
                if key in self.env():
                    raise FrothError(
                        f"'{key}' is both a variable and the {kind} attribute {key}; rename "
                        "the variable",
                        self.loc(tok),
                    )
                return self.attribute(kind, index, key, tok)
        what = self.builtin(key)
        named = self.named_quantity(key)
        if what is None and named is not None:
            if key in self.env():
                raise FrothError(
                    f"'{key}' is both a variable of this script and the quantity {key}; "
                    "rename the variable",
                    self.loc(tok),
                )
            try:
                return quantmod.value(self.session.foam, named)
            except FrothError as err:
                raise err.with_loc(self.loc(tok)) from None
        if what is None:
            if key in self.bound:
                kind = self.bound[key][0]
                raise FrothError(
                    f"'{key}' is a {kind}, not a number",
                    self.loc(tok),
                    hint="its attributes: "
                    + ", ".join(f"{key}.{a}" for a in attribute_names(self.session.foam, kind)),
                )
            if key not in self.env():
                cname = canonical(key)
                if cname is not None and (cname in LIVE_RESULTS or cname in RESULT_COMMANDS):
                    raise FrothError(
                        f"'{key}' is a command, not a number",
                        self.loc(tok),
                        hint=f"its results read as {cname}.KEY (e.g. {RESULT_EXAMPLES[cname]})",
                    )
            return None
        if key in self.env():
            raise FrothError(
                f"'{key}' is both a variable of this script and {what}; rename the variable",
                self.loc(tok),
            )
        low = key.lower()
        try:
            if low in SE_QUANTITIES:
                low = SE_QUANTITIES[low]
                if low != "energy":
                    return float(self.session.info()[low])
            if low in BARE_QUANTITIES:
                foam = self.session.need_foam()
                if low == "energy":  # the films' and the energy quantities' (SE's total_energy)
                    film = geometry.energy(foam, float(self.session.settings.E_hat))
                    return film + quantmod.energy(foam) if foam.quantities else film
                return float(foam.time if low == "time" else foam.strain)
            setting = REGISTRY[low]
            v = self.session.settings.get(setting.name)
        except FrothError as err:
            raise err.with_loc(self.loc(tok)) from None
        if isinstance(v, bool):
            return 1.0 if v else 0.0
        if v == "auto" and setting.auto_reads_as is not None:  # dt_max: 1e-4 (its spacing)
            return float(setting.auto_reads_as)
        if isinstance(v, str):
            raise FrothError(
                f"the setting {setting.name} is '{v}', a word, not a number", self.loc(tok)
            )
        return float(v)

    def named_quantity_key(self, named: dict, obj_tok, key_tok) -> float:
        """NAME.value (also bare NAME) and NAME.modulus of a quantity."""
        key = str(key_tok).lower()
        if key == "value":
            try:
                return quantmod.value(self.session.foam, named)
            except FrothError as err:
                raise err.with_loc(self.loc(obj_tok)) from None
        if key == "modulus":
            return float(named["modulus"])
        raise FrothError(
            f"the quantity {obj_tok} has no '{key_tok}'",
            self.loc(key_tok),
            hint=f"{obj_tok}.value (also bare: {obj_tok}), {obj_tok}.modulus",
        )

    def named_quantity(self, name: str) -> dict | None:
        """The foam's quantity (`quantity NAME ...`) of this name, or None."""
        foam = self.session.foam
        if foam is None or not foam.quantities:
            return None
        return next((q for q in foam.quantities if q["name"] == name), None)

    def node(self, tree: Tree) -> float:
        """The value of a quantity (stress.sxy, modulus.G, f.length), an element attribute
        (film[3].length) or an aggregate (count(film where length < 0.1))."""
        kind = tree.data
        if kind == "quantity":
            return self.quantity(tree)
        if kind == "element_attr":
            elem, attr = tree.children
            ekind, index = self.element(elem)
            return self.attribute(ekind, index, str(attr), attr)
        return self.aggregate(tree)

    def quantity(self, tree: Tree) -> float:
        obj_tok, key_tok = tree.children
        obj, key = str(obj_tok), str(key_tok)
        if obj in self.bound:
            ekind, index = self.bound[obj]
            return self.attribute(ekind, index, key, key_tok)
        what, v = self.result_value(tree)
        if isinstance(v, (list, tuple, dict)) or v is None or isinstance(v, str):
            raise FrothError(f"{what} is not a number ({v!r:.60})", self.loc(key_tok))
        v = scalar(v, what, self.loc(key_tok))
        if not math.isfinite(v):
            raise FrothError(f"{what} is {v} here, not a number", self.loc(key_tok))
        return v

    def result_value(self, tree: Tree) -> tuple[str, object]:
        """("stress.sxy", value) of a NAME.KEY quantity: a live result (stress, info, areas,
        t1, energy) computed now, or the last result of the command NAME."""
        obj_tok, key_tok = tree.children
        obj, key = str(obj_tok), str(key_tok)
        low = obj.lower()
        cname = canonical(low)
        named = self.named_quantity(obj)
        if named is not None and low not in LIVE_RESULTS and cname is None:
            return f"{obj}.{key}", self.named_quantity_key(named, obj_tok, key_tok)
        if low in LIVE_RESULTS:
            try:
                result = getattr(self.session, low)()
            except FrothError as err:
                raise err.with_loc(self.loc(obj_tok)) from None
        elif cname is not None and cname in COMMANDS:
            result = next(
                (r for r in reversed(self.session.results) if r.get("command") == cname), None
            )
            if result is None:
                raise FrothError(
                    f"there is no {cname} result yet",
                    self.loc(obj_tok),
                    hint=f"run `{cname}` first; {cname}.KEY is its last result",
                )
        else:
            names = sorted(set(LIVE_RESULTS) | {"modulus", "yield", "moduli", "relax", "shear"})
            raise FrothError(
                f"unknown quantity '{obj}.{key}'",
                self.loc(obj_tok),
                hint=f"quantities: {', '.join(n + '.KEY' for n in names)}; or a foreach name",
            )
        keys = [k for k in result if k != "command"]
        found = key if key in result else next((k for k in keys if k.lower() == key.lower()), None)
        if found is None:
            raise FrothError(
                f"{cname or low} has no '{key}'", self.loc(key_tok), hint=f"keys: {', '.join(keys)}"
            )
        return f"{cname or low}.{found}", result[found]

    def element(self, tree: Tree | Element) -> tuple[str, int]:
        """(kind, 0-based index) of film[i], bubble[i], vertex[i] (a tree, or the Element of a
        command's typed arguments)."""
        if isinstance(tree, Element):
            kind_tok, index_node = tree.kind, tree.index
        else:
            kind_tok, index_node = tree.children
        kind = element_kind(kind_tok)
        n = self.integer(index_node, f"the {kind} id")
        count = self.table().count(kind)
        if not 1 <= n <= count:
            plural = PLURALS[kind]
            raise FrothError(
                f"there is no {kind} {n}: the {plural} are 1..{count}", self.loc(index_node)
            )
        return kind, n - 1

    def attribute(self, kind: str, index: int, attr: str, tok) -> float:
        if not has_attribute(self.session.foam, kind, attr):
            raise FrothError(
                f"{'an' if kind[0] in 'aeiou' else 'a'} {kind} has no attribute '{attr}'",
                self.loc(tok),
                hint=f"{kind} attributes: {', '.join(attribute_names(self.session.foam, kind))}",
            )
        table = self.table()
        if index >= table.count(kind):
            raise FrothError(
                f"{kind} {index + 1} no longer exists (the topology changed)", self.loc(tok)
            )
        v = table.value(kind, attr, index)
        return scalar(v, f"{kind}[{index + 1}].{attr}", self.loc(tok))

    def element_text(self, kind: str, index: int, attr: str) -> str:
        """An attribute as print shows it (lists of ids too)."""
        v = self.table().value(kind, attr, index)
        if isinstance(v, tuple):
            return " ".join(str(x) for x in v)
        return f"{float(v):.10g}"

    def aggregate(self, tree: Tree) -> float:
        fname_tok, kind_tok, cond, body = tree.children
        fname = str(fname_tok).lower()
        kind = element_kind(kind_tok)
        if fname not in ("count", "sum", "min", "max", "avg"):
            raise FrothError(
                f"'{fname_tok}' of {kind}s is not an aggregate",
                self.loc(fname_tok),
                hint="aggregates: count, sum, min, max, avg, e.g. sum(bubble, area)",
            )
        if fname != "count" and body is None:
            raise FrothError(
                f"{fname}({kind} ...) needs an attribute: {fname}({kind}, ATTR)",
                self.loc(fname_tok),
                hint=f"{kind} attributes: {', '.join(attribute_names(self.session.foam, kind))}",
            )
        n = self.table().count(kind)
        values: list[float] = []
        for index in range(n):
            self.current.append((kind, index))
            try:
                if cond is not None and not self.value(cond):
                    continue
                # count(KIND, ATTR) counts (Surface Evolver's count(edge where ..., id))
                values.append(1.0 if fname == "count" else self.number(body))
            finally:
                self.current.pop()
        if fname in ("count", "sum"):
            return float(sum(values))
        if not values:  # what Surface Evolver gives for none (froth.interp.se.EMPTY)
            return EMPTY_AGGREGATE[fname]
        if fname == "min":
            return min(values)
        if fname == "max":
            return max(values)
        return sum(values) / len(values)

    # ------------------------------------------------------------ loops
    def loop(self, kind: str, setup, passes, block: Tree, begin=None) -> None:
        """Run ``block`` once per pass of a loop, with a position frame for checkpoints.

        ``setup()`` evaluates the loop's bounds once (a dict, kept in the frame so that a
        resumed run does not evaluate them again); ``passes(frame)`` yields the pass numbers
        and does each pass's own work (a loop variable, a condition) before it is yielded.
        Resuming, the interrupted pass is entered without that work (``begin``: its number)."""
        back = self.resume_frame(kind)
        if back is not None:
            frame = back
            frame["resumed"] = True
        else:
            frame = {"k": kind, "pass": 0, **setup()}
        self.position.append(frame)
        try:
            for p in passes(frame):
                frame["pass"] = p
                frame.pop("resumed", None)
                if not self.loop_pass(block):
                    break
        finally:
            self.position.pop()

    def loop_pass(self, block: Tree) -> bool:
        """One pass of a loop's body; False when it ran `break`."""
        self.check_interrupt()
        try:
            self.visit(block)
        except BreakLoop:
            return False
        except ContinueLoop:
            pass
        return True

    def rule_for_range(self, tree: Tree) -> None:
        r = arguments(tree)  # froth.lang.args.ForRange
        var = str(r.var)

        def setup() -> dict:
            a = self.integer(r.start, "the start of the range")
            b = self.integer(r.stop, "the end of the range")
            if b - a > 10**9:
                raise FrothError("the for loop would run more than 1e9 times", self.loc(r.meta))
            self.check_variable_name(var, self.loc(r.var))
            return {"a": a, "b": b}

        def passes(frame):
            for k in range(frame["pass"], frame["b"] - frame["a"] + 1):
                if not frame.get("resumed"):
                    self.assign_name(var, float(frame["a"] + k))
                yield k

        self.loop("for", setup, passes, r.body.node)

    def rule_set_element(self, tree: Tree) -> None:
        """`set bubble[i].target_area V`, and Surface Evolver's `set body[i] target V`,
        `set edge[i] tension T` (froth.interp.se_lang)."""
        s = arguments(tree)  # froth.lang.args.SetElement
        kind, index = self.element(s.element)
        attr = self.settable(kind, index, str(s.attr), s.attr)
        self.set_attribute(kind, index, attr, self.number(s.value), s.value, s.meta)

    def integer(self, node, what: str, minimum: int | None = None) -> int:
        v = self.number(node)
        if not math.isfinite(v) or v != int(v):
            raise FrothError(
                f"{what} must be a whole number, not {v:g}", node_loc(node, self.source)
            )
        n = int(v)
        if minimum is not None and n < minimum:
            raise FrothError(
                f"{what} must be at least {minimum}, not {n}", node_loc(node, self.source)
            )
        return n

    def positive(self, node, what: str) -> float:
        v = self.number(node)
        if not v > 0:
            raise FrothError(f"{what} must be positive, not {v:g}", node_loc(node, self.source))
        return v

    def string(self, tok: Token) -> str:
        return str(tok)[1:-1]

    def input_path(self, tok: Token) -> str:
        """A file to read: as given if it exists, else next to the running script."""
        return self._resolve(self.string(tok), self.source)

    @staticmethod
    def _resolve(name: str, source: Source) -> str:
        name = os.path.expanduser(name)
        if os.path.isabs(name) or os.path.exists(name):
            return name
        d = source.directory
        if d and os.path.exists(os.path.join(d, name)):
            return os.path.join(d, name)
        return name

    def output_path(self, tok: Token) -> str:
        return os.path.expanduser(self.string(tok))

    def loc(self, node) -> SourceLoc:
        return node_loc(node, self.source)

    # ------------------------------------------------------------ control flow

    def include(self, path: str, tok: Token) -> None:
        if self.include_depth >= MAX_INCLUDE_DEPTH:
            raise FrothError(
                f"include nested more than {MAX_INCLUDE_DEPTH} deep (does a file include itself?)",
                self.loc(tok),
            )
        with self.session.at_once():
            text = read_text(path, self.loc(tok), limit=MAX_INCLUDE_CHARS, regular=True)
        self.session.protect(path)  # an included file is an input: never an output
        source = Source.of_file(path, text)
        with self.session.at_once():
            tree = parse(text, source)
            self.check_tree(tree, source)
        self.include_depth += 1
        try:
            self.run_tree(tree, source)
        finally:
            self.include_depth -= 1

    def define(self, name: str, params: list[str], body: Tree, tok: Token) -> None:
        if canonical(name) is not None:  # a command or an alias (SE's q, r: quit, refine)
            raise FrothError(f"'{name}' is a command; choose another procedure name", self.loc(tok))
        if len(set(params)) != len(params):
            raise FrothError(f"procedure {name} repeats a parameter name", self.loc(tok))
        for p in params:
            self.check_variable_name(p, self.loc(tok))
        self.procedures[name] = Procedure(name, params, body, self.source)

    def rule_call(self, tree: Tree) -> None:
        name_tok = tree.children[0]
        name = str(name_tok)
        args = [a for a in tree.children[1:] if a is not None]
        proc = self.procedures.get(name)
        if proc is None:
            message, hint = unknown_command(
                name, list(self.procedures) + command_names(), "unknown command or procedure"
            )
            raise FrothError(message, self.loc(name_tok), hint=hint)
        if len(args) != len(proc.params):
            raise FrothError(
                f"procedure {name} takes {len(proc.params)} argument(s), not {len(args)}",
                self.loc(name_tok),
            )
        resuming = bool(self.resume)  # the arguments were evaluated before the checkpoint
        values = [0.0] * len(args) if resuming else [self.number(a) for a in args]
        if len(self.frames) >= MAX_CALL_DEPTH:
            raise FrothError(
                f"procedure calls nested more than {MAX_CALL_DEPTH} deep", self.loc(name_tok)
            )
        local = dict(zip(proc.params, values, strict=True))
        back = self.resume_frame("call")
        if back is not None:
            local = dict(back["locals"])
        self.frames.append(local)
        self.sources.append(proc.source)
        self.position.append({"k": "call", "name": name, "locals": local})
        try:
            self.visit(proc.body)
        finally:
            self.position.pop()
            self.sources.pop()
            self.frames.pop()


def variable_value(name: str, text: str, what: str = "--var") -> float:
    """The value of ``NAME=VALUE`` given from outside a script (``froth run --var``, a
    ``froth sweep`` grid): NAME an identifier, VALUE an expression with a finite value."""
    if not _WORD.fullmatch(name):
        raise FrothError(
            f"{what} {name}={text}: '{name}' is not a variable name",
            hint="a name is a letter or _ followed by letters, digits or _",
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        value = exprmod.evaluate_text(text, {}, f"{what} {name}")
    try:
        value = float(value)
    except (TypeError, ValueError, OverflowError):
        raise FrothError(f"{what} {name}={text}: not a number") from None
    if not math.isfinite(value):
        raise FrothError(f"{what} {name}={text}: the value is {value}; a variable must be finite")
    return value


# ------------------------------------------------------------------ input limits
@contextmanager
def python_depth() -> Iterator[None]:
    """Python's recursion limit raised, while inside, to PYTHON_DEPTH: room for the deepest
    nesting of calls, includes, blocks and an expression that the limits allow (a run, and
    `froth check`, which evaluates the same expressions)."""
    limit = sys.getrecursionlimit()
    if limit >= PYTHON_DEPTH:
        yield
        return
    sys.setrecursionlimit(PYTHON_DEPTH)
    try:
        yield
    finally:
        sys.setrecursionlimit(limit)


def check_line_lengths(text: str, source: Source, first_line: int = 1) -> None:
    """Refuse, before parsing, a line (joined with its backslash continuations) longer than
    MAX_LINE_CHARS: it bounds the size of one expression and the time and memory to parse it.
    A comment counts as any text. Without continuations the text is not split (one regular
    expression over it: a 150 MB comment line is found at once, without a copy)."""
    if len(text) <= MAX_LINE_CHARS:
        return
    if _CONTINUED.search(text) is None:
        number = lines.long_line(text, MAX_LINE_CHARS)
        if number is not None:
            raise _long_line_error(number, text, source, first_line)
        return
    first, run = None, 0
    for number, line in enumerate(text.split("\n"), 1):
        if first is None:
            first, run = number, -1
        run += len(line) + 1  # the joined line: its pieces and the ends of line between
        if run > MAX_LINE_CHARS:
            raise _long_line_error(first, text, source, first_line)
        if not line.rstrip(" \t\r").endswith("\\"):
            first = None


_CONTINUED = re.compile(r"\\[ \t\r\f]*\n")


def _long_line_error(number: int, text: str, source: Source, first_line: int) -> FrothError:
    shown = number + first_line - 1
    return FrothError(
        f"line {shown} is longer than {MAX_LINE_CHARS} characters (the limit on one "
        "line of a script, with its continuations; comments count)",
        SourceLoc(source.name, shown, 1, lines.line_text(text, number)),
        hint="split the expression or the list over several statements",
    )


def check_script_size(text: str, source: Source, first_line: int = 1) -> None:
    """Refuse, before parsing, a script longer than MAX_SCRIPT_CHARS characters or with more
    than MAX_SCRIPT_TOKENS words, numbers, strings and symbols (the parser's steps: about
    10 s and 500 MB at the limit; docs/limits.md)."""
    if len(text) > MAX_SCRIPT_CHARS:
        raise FrothError(
            f"{source.name} is larger than {MAX_SCRIPT_CHARS} characters, the limit for a script",
            SourceLoc(source.name, first_line, 1, lines.line_text(text, 1)),
            hint=_SHORTER,
        )
    if len(text) <= MAX_SCRIPT_TOKENS:
        return  # every token has a character at least
    count, number = lines.count_tokens(text, MAX_SCRIPT_TOKENS)
    if number is not None:
        raise FrothError(
            f"the script is too long: it passes {MAX_SCRIPT_TOKENS} words, numbers and "
            f"symbols (the limit for one script or included file) on line "
            f"{number + first_line - 1}",
            SourceLoc(source.name, number + first_line - 1, 1, lines.line_text(text, number)),
            hint=_SHORTER,
        )


_SHORTER = (
    "write repeated statements as a loop (`for i = 1 to N { ... }`, `repeat N { ... }`) or "
    "a procedure, or split the work over several scripts (a checkpoint carries the state)"
)
