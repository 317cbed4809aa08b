"""Parse and run command text (froth/lang/commands.lark) against a Session.

One grammar rule per command; ``Interpreter.visit`` finds the command's registered function
by the rule's name (``froth.interp.commands.COMMANDS``), so adding a command is one rule, one
decorated function and one help page. Control flow (blocks, repeat, for, if, procedures)
runs here; errors carry file:line:col and a caret.
"""

from __future__ import annotations

import difflib
import math
import os
import re
import stat
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from froth.errors import FrothError, FrothInterrupted, SourceLoc
from froth.lang import expr as exprmod
from froth.settings import REGISTRY

MAX_CALL_DEPTH = 100
MAX_INCLUDE_DEPTH = 20
MAX_INCLUDE_CHARS = 10_000_000  # an included script (10 MB of text); docs/limits.md
MAX_READ_CHARS = 1_000_000_000  # any file read as text (a script, or a datafile sniffed)
MAX_LINE_CHARS = 10_000  # one line of a script with its continuations: expression size


class QuitScript(Exception):
    """`quit`/`exit`: stop the script (not an error)."""


@cache
def parser() -> Lark:
    """The command-language parser (LALR, positions on every node)."""
    import importlib.resources

    path = importlib.resources.files("froth.lang").joinpath("commands.lark")
    with importlib.resources.as_file(path) as p:
        return Lark.open(
            str(p), parser="lalr", propagate_positions=True, maybe_placeholders=True, cache=True
        )


@dataclass
class Source:
    """A text being run: its name (for messages), its text and its lines."""

    name: str
    text: str
    lines: list[str] = field(default_factory=list)
    directory: str | None = None

    def __post_init__(self) -> None:
        self.lines = self.text.splitlines()

    def loc(self, line: int | None, column: int | None) -> SourceLoc:
        if line is None:
            return SourceLoc(self.name)
        text = self.lines[line - 1] if 0 < line <= len(self.lines) else None
        return SourceLoc(self.name, line, column or 0, text)


def node_loc(node: Tree | Token, source: Source) -> SourceLoc:
    if isinstance(node, Token):
        return source.loc(node.line, node.column)
    if node.meta.empty:
        return SourceLoc(source.name)
    return source.loc(node.meta.line, node.meta.column)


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


def command_names() -> list[str]:
    from froth.interp.commands import COMMANDS, all_aliases

    return sorted(set(COMMANDS) | set(all_aliases()))


def suggest(word: str, choices) -> str | None:
    spelled = {c.lower(): c for c in choices}
    close = difflib.get_close_matches(word.lower(), list(spelled), n=3, cutoff=0.6)
    if not close:
        return None
    return "did you mean " + " or ".join(spelled[c] for c in close) + "?"


def _statement_prefix(line: str, column: int) -> str:
    """The text of the current statement before ``column`` (1-based) on ``line``."""
    before = line[: max(column - 1, 0)]
    for sep in (";", "{", "}"):
        before = before.rsplit(sep, 1)[-1]
    return before.strip()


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
    from froth.interp.commands import COMMANDS, canonical, usage

    line = getattr(err, "line", None)
    column = getattr(err, "column", None)
    if line is None or line < 1:
        line, column = max(len(source.lines), 1), len(source.lines[-1]) + 1 if source.lines else 1
    loc = source.loc(line, column)
    line_text = source.lines[line - 1] if 0 < line <= len(source.lines) else ""

    if isinstance(err, UnexpectedCharacters):
        ch = line_text[column - 1] if 0 < column <= len(line_text) else "?"
        if ch in "\"'":
            return FrothError("unterminated string (strings end on the same line)", loc)
        return FrothError(f"unexpected character {ch!r}", loc)

    token = getattr(err, "token", None)
    expected = set(getattr(err, "expected", ()) or ())
    if re.match(r"\s*for\b", line_text, flags=re.I) and ".." in line_text:
        return FrothError(
            "a range is written `for VAR = A to B [step C]`",
            loc,
            hint="or `for VAR in V1, V2, ...`",
        )
    prefix = _statement_prefix(line_text, column)
    words = prefix.split()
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
                hint = suggest(first, command_names()) or "`help` lists the commands"
                start_col = line_text.find(words[0], 0) + 1 if words[0] in line_text else column
                # point at the unknown word itself
                idx = _find_word(line_text, words[0], column)
                if idx is not None:
                    start_col = idx + 1
                return FrothError(
                    f"unknown command '{words[0]}'", source.loc(line, start_col), hint=hint
                )
        else:
            name = first
            cname = canonical(name)
            hint = "usage: " + "  |  ".join(usage(cname)) if cname else None
            return FrothError(f"unexpected {shown} in `{cname or name}`", loc, hint=hint)
    if token is not None and token.type == "RBRACE":
        return FrothError("unexpected '}' (no block is open)", loc)
    want = sorted({_TOKEN_NAMES.get(t, t.strip("_").lower()) for t in expected})[:6]
    hint = "expected " + ", ".join(want) if want else None
    return FrothError(f"unexpected {shown}", loc, hint=hint)


def _find_word(line: str, word: str, before_col: int) -> int | None:
    """Index of the last whole occurrence of ``word`` before ``before_col``."""
    best = None
    for m in re.finditer(r"\b" + re.escape(word) + r"\b", line):
        if m.start() < before_col - 1:
            best = m.start()
    return best


def parse(text: str, source: Source | None = None) -> Tree:
    """Parse command text into a tree, or raise FrothError with a caret."""
    source = source or Source("<script>", text)
    check_line_lengths(text, source)
    try:
        return parser().parse(text)
    except UnexpectedInput as err:
        raise translate_parse_error(err, source) from None


# ------------------------------------------------------------------ the interpreter
@dataclass
class Procedure:
    name: str
    params: list[str]
    body: Tree
    source: Source


class Interpreter:
    """Runs parsed command trees. ``visit(tree)`` dispatches by rule name: registered
    commands go to their function in ``froth.interp.commands``, the rest to methods here."""

    def __init__(self, session) -> None:
        self.session = session
        self.globals: dict[str, float] = {}
        self.frames: list[dict[str, float]] = []
        self.procedures: dict[str, Procedure] = {}
        self.sources: list[Source] = []
        self.include_depth = 0

    # ------------------------------------------------------------ entry points
    @property
    def source(self) -> Source:
        return self.sources[-1] if self.sources else Source("<script>", "")

    def run_text(self, text: str, name: str = "<script>", directory: str | None = None) -> None:
        source = Source(name, text, directory=directory)
        tree = parse(text, source)
        self.check_tree(tree, source)
        self.run_tree(tree, source)

    def check_text(self, text: str, name: str = "<script>") -> Tree:
        source = Source(name, text)
        tree = parse(text, source)
        self.check_tree(tree, source)
        return tree

    def run_tree(self, tree: Tree, source: Source) -> None:
        self.sources.append(source)
        try:
            self.visit(tree)
        except QuitScript:
            if len(self.sources) > 1:
                raise
            self.session.quit_requested = True
        except RecursionError:
            raise FrothError("the script is nested too deeply", node_loc(tree, source)) from None
        finally:
            self.sources.pop()

    def run_file(self, path: str) -> None:
        """Run a script, or load a datafile and run its commands after `read`."""
        text = read_text(path)
        directory = str(Path(path).resolve().parent)
        from froth.lang import datafile

        if datafile.is_se_name(path) or datafile.is_datafile(text):
            result = self.session._load_datafile(path)
            commands = (getattr(result, "commands", "") or "").strip()
            if not commands:
                return
            if getattr(result, "format", "froth") == "fe":
                n = len(commands.splitlines())
                self.session.notice(
                    f"note: {path}: the {n} line(s) of Surface Evolver commands after `read` "
                    "were not run"
                )
                return
            first = int(getattr(result, "commands_line", 1) or 1)
            padded = "\n" * (first - 1) + result.commands
            source = Source(path, text, directory=directory)
            tree = parse(padded, source)
            self.check_tree(tree, source)
            self.run_tree(tree, source)
        else:
            self.run_text(text, path, directory=directory)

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
                out.add(str(node.children[0]))
            elif node.data in ("include", "load") and depth < MAX_INCLUDE_DEPTH:
                path = self._resolve(self.string(node.children[0]), source)
                try:
                    text = read_text(path)
                    sub = Source(path, text, directory=str(Path(path).resolve().parent))
                    subtree = parser().parse(text)
                except (FrothError, UnexpectedInput):
                    continue  # reported when it runs
                self._collect_procedures(subtree, sub, out, depth + 1)

    def _check(self, tree: Tree, source: Source, defined: set[str]) -> None:
        from froth.interp.commands import COMMANDS

        for node in tree.iter_subtrees():
            if node.data == "set" and node.children and node.children[0] is not None:
                name_tok = node.children[0]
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
                    hint = suggest(name, choices) or "`help` lists the commands"
                    kind = "unknown procedure" if len(node.children) > 1 else "unknown command"
                    raise FrothError(
                        f"{kind} '{name}'", node_loc(node.children[0], source), hint=hint
                    )

    # ------------------------------------------------------------ dispatch
    def visit(self, tree: Tree):
        from froth.interp.commands import COMMANDS

        cmd = COMMANDS.get(tree.data)
        if cmd is not None:
            return self.run_command(cmd, tree)
        method = getattr(self, "rule_" + str(tree.data), None)
        if method is None:  # pragma: no cover - a grammar rule without a handler
            raise FrothError(f"internal: no handler for rule '{tree.data}'")
        return method(tree)

    def run_command(self, cmd, tree: Tree):
        self.check_interrupt()
        try:
            result = cmd.func(self, tree)
        except FrothError as err:
            raise err.with_loc(node_loc(tree, self.source)) from None
        except (ArithmeticError, ValueError) as err:
            raise FrothError(f"{cmd.name}: {err}", node_loc(tree, self.source)) from None
        if isinstance(result, dict):
            result = {"command": cmd.name, **{k: v for k, v in result.items() if k != "command"}}
            self.session.emit(result)
        return result

    def check_interrupt(self) -> None:
        if self.session.interrupt.is_set():
            self.session.interrupt.clear()
            raise FrothInterrupted("interrupted")

    def statements(self, children) -> None:
        for stmt in children:
            if stmt is None:
                continue
            self.check_interrupt()
            try:
                self.visit(stmt)
            except FrothError as err:
                raise err.with_loc(node_loc(stmt, self.source)) from None

    def rule_start(self, tree: Tree) -> None:
        self.statements(tree.children)

    def rule_block(self, tree: Tree) -> None:
        self.statements(tree.children)

    # ------------------------------------------------------------ variables
    def env(self) -> dict[str, float]:
        if self.frames:
            return {**self.globals, **self.frames[-1]}
        return self.globals

    def assign_name(self, name: str, value: float) -> None:
        if self.frames and name in self.frames[-1]:
            self.frames[-1][name] = value
        elif self.frames and name not in self.globals:
            self.frames[-1][name] = value
        else:
            self.globals[name] = value

    def rule_assign(self, tree: Tree) -> None:
        name, node = tree.children
        self.assign_name(str(name), self.number(node))

    # ------------------------------------------------------------ evaluation
    def value(self, node):
        """Evaluate a condition or an arithmetic expression: a float or a bool."""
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
        try:
            return exprmod.evaluate(node, self.env(), src.name, source=src.text)
        except FrothError:
            raise
        except (ArithmeticError, ValueError) as err:
            raise FrothError(str(err), node_loc(node, src)) from None

    def number(self, node) -> float:
        v = self.value(node)
        return float(v)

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
    def run_loop_body(self, block: Tree) -> None:
        self.visit(block)

    def include(self, path: str, tok: Token) -> None:
        if self.include_depth >= MAX_INCLUDE_DEPTH:
            raise FrothError(
                f"include nested more than {MAX_INCLUDE_DEPTH} deep (does a file include itself?)",
                self.loc(tok),
            )
        text = read_text(path, self.loc(tok), limit=MAX_INCLUDE_CHARS, regular=True)
        self.session.protect(path)  # an included file is an input: never an output
        source = Source(path, text, directory=str(Path(path).resolve().parent))
        tree = parse(text, source)
        self.check_tree(tree, source)
        self.include_depth += 1
        try:
            self.run_tree(tree, source)
        finally:
            self.include_depth -= 1

    def define(self, name: str, params: list[str], body: Tree, tok: Token) -> None:
        from froth.interp.commands import COMMANDS

        if name.lower() in COMMANDS:
            raise FrothError(f"'{name}' is a command; choose another procedure name", self.loc(tok))
        if len(set(params)) != len(params):
            raise FrothError(f"procedure {name} repeats a parameter name", self.loc(tok))
        self.procedures[name] = Procedure(name, params, body, self.source)

    def rule_call(self, tree: Tree) -> None:
        name_tok = tree.children[0]
        name = str(name_tok)
        args = [a for a in tree.children[1:] if a is not None]
        proc = self.procedures.get(name)
        if proc is None:
            hint = suggest(name, list(self.procedures) + command_names())
            raise FrothError(
                f"unknown command or procedure '{name}'",
                self.loc(name_tok),
                hint=hint or "`help` lists the commands",
            )
        if len(args) != len(proc.params):
            raise FrothError(
                f"procedure {name} takes {len(proc.params)} argument(s), not {len(args)}",
                self.loc(name_tok),
            )
        values = [self.number(a) for a in args]
        if len(self.frames) >= MAX_CALL_DEPTH:
            raise FrothError(
                f"procedure calls nested more than {MAX_CALL_DEPTH} deep", self.loc(name_tok)
            )
        self.frames.append(dict(zip(proc.params, values, strict=True)))
        self.sources.append(proc.source)
        try:
            self.visit(proc.body)
        finally:
            self.sources.pop()
            self.frames.pop()


def read_text(
    path: str, loc: SourceLoc | None = None, limit: int = MAX_READ_CHARS, regular: bool = False
) -> str:
    """The text of ``path`` (UTF-8): at most ``limit`` characters, else a FrothError naming
    the limit; a device (``/dev/zero``) is refused, and with ``regular`` anything but a
    regular file (a pipe too)."""
    try:
        kind = os.stat(path).st_mode
        if (regular and not stat.S_ISREG(kind) and not stat.S_ISDIR(kind)) or (
            stat.S_ISBLK(kind) or (stat.S_ISCHR(kind) and not _is_tty(path))
        ):
            raise FrothError(f"cannot read {path}: it is not a regular file", loc)
        with open(path, encoding="utf-8") as f:
            text = f.read(limit + 1)
        if len(text) > limit:
            raise FrothError(
                f"{path} is larger than {limit} characters, the limit for "
                + ("an included file" if regular else "a file froth reads"),
                loc,
            )
        return text
    except FileNotFoundError:
        raise FrothError(f"no such file: {path}", loc) from None
    except IsADirectoryError:
        raise FrothError(f"{path} is a directory, not a file", loc) from None
    except UnicodeDecodeError:
        raise FrothError(f"{path} is not a UTF-8 text file", loc) from None
    except OSError as err:
        raise FrothError(f"cannot read {path}: {err.strerror}", loc) from None


# ------------------------------------------------------------------ input limits
def check_line_lengths(text: str, source: Source) -> None:
    """Refuse, before parsing, a line (joined with its backslash continuations) longer than
    MAX_LINE_CHARS: it bounds the size of one expression and the time and memory to parse it."""
    if len(text) <= MAX_LINE_CHARS:
        return
    first, run = None, 0
    for number, line in enumerate(text.split("\n"), 1):
        if first is None:
            first, run = number, 0
        run += len(line) + 1
        if run > MAX_LINE_CHARS:
            raise FrothError(
                f"line {first} is longer than {MAX_LINE_CHARS} characters (the limit on one "
                "line of a script, with its continuations)",
                SourceLoc(source.name, first, 1, None),
                hint="split the expression or the list over several statements",
            )
        if not line.rstrip(" \t\r").endswith("\\"):
            first = None


def _is_tty(path: str) -> bool:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY)
    except OSError:
        return False
    try:
        return os.isatty(fd)
    finally:
        os.close(fd)
