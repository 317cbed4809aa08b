"""The command text before it runs: the parser (grammar/commands.lark), sources and
positions (``Source``, ``node_loc``), lark's failures made messages with a caret
(``translate_parse_error``, Surface Evolver's spellings named), ``else`` joined to its ``if``,
``--var`` values, and the input limits checked before parsing (line length, script size,
nesting; docs/limits.md).
"""

from __future__ import annotations

import gc
import math
import re
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from lark import Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.tree import Meta

from froth.errors import FrothError, SourceLoc
from froth.interp.commands import COMMANDS, canonical, command_names, usage
from froth.interp.context import suggest
from froth.interp.se import SE_OPERATORS, se_answer
from froth.interp.se_lang import SETTABLE_TEXT
from froth.lang import expr as exprmod
from froth.lang import lines
from froth.lang.args import Block, Element, Expr
from froth.lang.script import parser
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
_COUNT = re.compile(r"[0-9.]+(?:[eE][-+]?[0-9]+)?")  # a number after a name: SE's `gogo 10`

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


def parse_raw(text: str) -> Tree:
    """``parser().parse(text)`` with the cyclic garbage collector paused: lark allocates
    several objects a token, none of them cyclic garbage, and the collector's passes over
    them took 15% of the parse of a 50,000-line script."""
    was = gc.isenabled()
    gc.disable()
    try:
        tree = parser().parse(text)
    finally:
        if was:
            gc.enable()
    return se_repetitions(tree)


def _meta_of(token: Token) -> Meta:
    meta = Meta()
    meta.line, meta.column, meta.start_pos = token.line, token.column, token.start_pos
    meta.end_line, meta.end_column, meta.end_pos = token.end_line, token.end_column, token.end_pos
    meta.empty = False
    return meta


def se_repetitions(tree: Tree) -> Tree:
    """Surface Evolver's repetition counts as froth's `repeat N { ... }`, in place: `{ g 20;
    u } 20` (``block_repeat``: a block, then the count), `gogo 10` (``call_repeat``: a
    procedure without parameters, then the count) and `r 3` (``refine_repeat``). The loop
    keeps the statement's position and the count its own, so its errors point where the
    user wrote them."""
    for node in tree.iter_subtrees():
        if node.data == "block_repeat":
            body, count = node.children
            node.data, node.children = "repeat", [count, body]
        elif node.data == "call_repeat":
            name, number = node.children
            call = Tree("call", [name], meta=_meta_of(name))
            count = Tree("expr__number", [number], meta=_meta_of(number))
            node.data, node.children = "repeat", [count, Tree("block", [call], meta=node.meta)]
        elif node.data == "refine_repeat":
            (number,) = node.children
            refine = Tree("refine", [], meta=node.meta)
            count = Tree("expr__number", [number], meta=_meta_of(number))
            node.data, node.children = "repeat", [count, Tree("block", [refine], meta=node.meta)]
    return tree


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
    ends = token is not None and (token.type in ("$END", "_NL", "SEMICOLON") or at_end)
    before = line_text if token is not None and token.type == "$END" else line_text[: column - 1]
    if ends and _lone_block(before.rstrip()):
        return FrothError(  # SE's compound command `{ ... }` alone: froth needs its count
            "a `{ }` block alone is not a statement: `{ ... } N` runs it N times (Surface "
            "Evolver's repetition count), as `repeat N { ... }` does",
            loc,
            hint="write `{ ... } 1` or the statements without braces to run them once",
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
            counted = len(words) == 2 and _COUNT.fullmatch(words[1])  # `voronio 10 seed 1`
            named = len(words) == 1 or counted
            if named and token is not None and token.type not in ("EQUAL", "LPAR"):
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


def _lone_block(text: str) -> bool:
    """True if ``text`` ends with a `{ ... }` that starts a statement (a line's start, or
    after `;`): Surface Evolver's compound command without its repetition count."""
    if not text.endswith("}"):
        return False
    depth = 0
    for i in range(len(text) - 1, -1, -1):  # (braces in strings are too rare to matter here)
        depth += {"}": 1, "{": -1}.get(text[i], 0)
        if depth == 0:
            head = text[:i].rstrip()
            return not head or head.endswith(";")
    return False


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
        tree = parse_raw(text)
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
