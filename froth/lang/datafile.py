"""Datafiles: load ``.froth`` and Surface Evolver 2D ``.fe`` files (the writers are in
``froth.mesh.writers``: ``dump``/``dumps_froth``/``dumps_fe``, whose output loads back here to
the same foam exactly, ``Foam.same_as``).

``load``/``loads`` parse with ``grammar/datafile.lark``, evaluate expressions with
``froth.lang.expr``, and assemble and check the foam with ``froth.mesh.build.build_foam``; every error is
a FrothError with file:line:col and a caret.

A file is a mesh part, then optionally ``read`` and command text. For ``.froth`` files the
command text is returned unparsed (with the line it starts on) for the interpreter; for
Surface Evolver files it is listed as ignored, with the SE-only settings of the header.
"""

from __future__ import annotations

import difflib
import math
import os
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np
from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from froth.errors import FrothError, SourceLoc
from froth.lang import quantities as Q
from froth.lang.expr import evaluate, grammar_path, grammar_text, tree_position
from froth.lang.expr import parse as parse_expr
from froth.lang.formula import compile_formula
from froth.lang.lines import line_text, long_line
from froth.mesh.build import EdgeSpec, FaceSpec, VertexSpec, build_foam
from froth.mesh.constraints import Constraint, point_con, snap_all
from froth.mesh.foam import Foam
from froth.settings import REGISTRY, coerce

MAX_DATAFILE_LINE_CHARS = 1_000_000  # one line of a datafile (a face of ~100,000 edges)
SNAP_NOTE = 1e-9  # a point off its constraint by this x the foam's size: snapped silently
SNAP_REFUSE = 1e-2  # ... by more than this: refused
MAX_WRAP = 1_000_000  # periods a segment may cross: far beyond any foam, far inside int64
SECTIONS = ("vertices", "edges", "faces", "bodies")
HEADER_KEYWORDS = (
    "torus",
    "periods",
    "parameter",
    "string",
    "space_dimension",
    "soapfilm",
    "constraint",
)
DATAFILE_KEYWORDS = HEADER_KEYWORDS + SECTIONS
CLOCK = ("time", "strain")
SE_COLOR_ATTRS = frozenset(("color", "colour", "frontcolor", "backcolor"))
ATTRIBUTES = frozenset(("fixed", "tension", "density", "mass", "surfactant", "area", "volume"))

MAX_MACRO_DEPTH = 100  # rescans of one line's macros (SE: "no checks for recursiveness")

# Surface Evolver header settings that mean nothing to froth: skipped, and listed as ignored.
SE_IGNORED = frozenset(
    """autopop autochop area_normalization scale quantity method_instance define
    gravity_constant gravity keep_originals conformal_metric symmetric_content effective_area
    approximate_curvature runge_kutta clip_coeff homothety keep_macros linear
    quadratic lagrange hessian_special_normal_vector length_method_name area_method_name
    suppress_warning jiggle temperature total_time zoom_parameter""".split()
)

# Surface Evolver header sections froth cannot honour: refused with a clear message.
SE_UNSUPPORTED = {
    "boundary": "Surface Evolver parametrised boundaries",
    "symmetry_group": "Surface Evolver symmetry groups",
    "klein_bottle": "Klein bottle domains",
    "metric": "Surface Evolver Riemannian metrics (METRIC)",
}

LINE_FORMS = {
    "vertices": "a vertex: id x y [fixed]",
    "edges": "an edge: id v1 v2 [wrap] [tension t] [mass m]",
    "faces": "a face: id e1 -e2 e3 ... [area A]",
    "bodies": "a body: id face [volume V]",
    None: (
        "a header line (torus, periods, parameter NAME = value, a setting NAME VALUE, "
        "time T, strain S) or a section (vertices, edges, faces, bodies)"
    ),
}

# Parse failures mapped to friendlier messages (lark's match_examples, docs/STYLE.md, 4).
SYNTAX_EXAMPLES = {
    "a vertex has two coordinates, x and y; froth reads 2D files only": [
        "vertices\n1 0 0 0\n",
        "vertices\n1 0 0 fixed 0\n",
    ],
    "a wrap is two symbols, one per period (e.g. `+ *`), or two integers (e.g. `1 0`)": [
        "edges\n1 1 2 *\n",
        "edges\n1 1 2 +\n",
        "edges\n1 1 2 1\n",
        "edges\n1 1 2 * 1\n",
    ],
    "expected a vertex id, x and y (`id x y [fixed]`)": ["vertices\n1\n", "vertices\n1 0\n"],
    "expected an edge id and the ids of its two vertices (`id v1 v2 [wrap]`)": [
        "edges\n1\n",
        "edges\n1 1\n",
    ],
    "expected a face id and its signed edges (`id e1 -e2 e3 ...`)": ["faces\n1\n"],
    "expected a body id and its face (`id face [volume V]`)": ["bodies\n1\n"],
    "periods needs two rows of two numbers": ["torus\nperiods\n1 0\n0\n", "periods\n1\n"],
    "expected `parameter NAME = value`": ["parameter x\n", "parameter x 1\n", "parameter = 1\n"],
}


@dataclass
class LoadResult:
    """What a datafile gave: the foam, the settings it sets (registered name -> coerced value,
    ready for ``Settings(**settings)``), what it ignored (human-readable, with line numbers),
    the command text after ``read`` (unparsed; "" if none) and the 1-based line it starts on,
    and the parameters it defined."""

    foam: Foam
    settings: dict[str, object] = field(default_factory=dict)
    ignored: list[str] = field(default_factory=list)
    commands: str = ""
    commands_line: int = 0
    parameters: dict[str, float] = field(default_factory=dict)
    format: str = "froth"  # "froth" or "fe"


# ------------------------------------------------------------------ the parser


@cache
def _parser() -> Lark:
    here = grammar_path("datafile.lark").parent
    return Lark(
        grammar_text("datafile.lark"),
        parser="lalr",
        maybe_placeholders=True,
        import_paths=[str(here)],  # positions come from tokens (see froth.lang.expr.tree_position)
    )


_FIRST_WORD = re.compile(r"[ \t\f]*([A-Za-z_][A-Za-z_0-9]*)")
_NUMERIC_ROW = re.compile(r"[ \t\f]*[-+]?(\d|\.\d)")  # a row of numbers (a matrix in the header)
_FROTH_COMMENT = re.compile(r"[ \t\f]*//[ \t]*froth:(.*)$")
_FROTH_PARAMETER = re.compile(
    r"[ \t\f]*parameter[ \t\f]+froth_(\w+)[ \t\f]*=[ \t\f]*(\S+)[ \t\f\r]*(?://.*)?$", re.I
)
# the settings a froth .fe dump names in its `// froth:` lines when they differ from the
# defaults (the ones a user sets most); said when a Surface Evolver dump has lost them
FROTH_DUMPED = ("E_hat", "mu_hat", "lambda", "D_m", "C_w", "pressure", "l_min", "l_max")
SE_SUFFIXES = (".fe", ".dmp")  # Surface Evolver datafiles and the dumps SE writes
_COMMENT_PART = re.compile(r"//|/\*")


def _blank_comments(
    lines: list[str], stop_at_read: bool
) -> tuple[list[str], int | None, tuple[int, int] | None]:
    """The lines with every comment replaced by spaces (so positions hold), up to and
    including the first line whose first word is ``read`` if ``stop_at_read``; that line's
    index (None if there is none); and (line, column) indices of a block comment still open
    at the end (None if all are closed)."""
    out: list[str] = []
    open_at: tuple[int, int] | None = None  # where the block comment we are in began
    for i, line in enumerate(lines):
        if open_at is None and "/" not in line:  # no comment starts or goes on here
            out.append(line)
            if stop_at_read and _first_word(line) == "read":
                return out, i, None
            continue
        chars = list(line)
        k = 0
        while k < len(chars):
            if open_at is not None:
                close = line.find("*/", k)
                stop = len(chars) if close < 0 else close + 2
                chars[k:stop] = " " * (stop - k)
                k = stop
                if close >= 0:
                    open_at = None
                continue
            m = _COMMENT_PART.search(line, k)
            if m is None:
                break
            if m.group() == "//":
                chars[m.start() :] = " " * (len(chars) - m.start())
                break
            open_at = (i, m.start())
            k = m.start()
        clean = "".join(chars)
        out.append(clean)
        if stop_at_read and open_at is None and _first_word(clean) == "read":
            return out, i, None
    return out, None, open_at


def is_se_name(name: str) -> bool:
    """True if a file name says Surface Evolver (``.fe``, or ``.dmp`` as SE's dumps)."""
    return str(name).lower().endswith(SE_SUFFIXES)


def _first_word(line: str) -> str | None:
    m = _FIRST_WORD.match(line)
    return m.group(1).lower() if m else None


def _sniffed_lines(text: str) -> Iterator[str]:
    """The lines of ``text`` with their comments removed (not blanked: positions do not
    matter here), one at a time, without copying a comment or more than
    MAX_DATAFILE_LINE_CHARS + 1 characters of a line (``is_datafile`` reads the first line
    with something on it; a longer line is refused by whichever reader takes the file)."""
    n, p, in_block = len(text), 0, False
    cap = MAX_DATAFILE_LINE_CHARS + 1
    while p <= n:
        e = text.find("\n", p)
        e = n if e < 0 else e
        parts: list[str] = []
        k = p
        while k < e:
            if in_block:
                close = text.find("*/", k, e)
                if close < 0:
                    break
                k, in_block = close + 2, False
                continue
            m = _COMMENT_PART.search(text, k, e)
            stop = e if m is None else m.start()
            parts.append(text[k : min(stop, k + cap)])
            if m is None or m.group() == "//":
                break
            in_block, k = True, m.start()  # (as _blank_comments: its `*/` may close it)
        yield " ".join(parts)
        p = e + 1


def is_datafile(text: str) -> bool:
    """True if the text is a datafile (its first word is a datafile keyword, a setting name
    followed by a value, or ``time``/``strain`` and a number), False if it is a command
    script. Only the text up to its first line with something besides comments is read."""
    for line in _sniffed_lines(text):
        words = line.split()
        if not words:
            continue
        word = words[0].lower()
        if word in ("define", "quantity", "#define") or re.match(
            r"(scalar_integrand|vector_integrand|q[12])\s*:", line.strip(), re.I
        ):
            continue  # a script may start with these too: the next line decides
        if word in DATAFILE_KEYWORDS or word.endswith("_predicted"):
            return True  # (*_predicted: the first lines of a Surface Evolver dump)
        if word in REGISTRY and len(words) >= 2 and words[1] != "=":
            return True
        if word in CLOCK and len(words) == 2 and re.fullmatch(r"[-+]?[\d.][\w.+-]*", words[1]):
            return True  # the clock line a dump of a sheared open foam starts with
        return False
    return False


def _error_key(err: UnexpectedInput) -> tuple[int, str] | None:
    state = getattr(err, "state", None)
    if state is None:
        return None
    token = err.token.type if isinstance(err, UnexpectedToken) else "<character>"
    return state.position, token


@cache
def _example_keys() -> dict[tuple[int, str], str]:
    """Parser state and unexpected token of each example in SYNTAX_EXAMPLES -> its message.

    Like lark's ``match_examples``, but on the top parser state only: lark compares whole
    stacks, so an error in the third section would not match an example in the first."""
    out: dict[tuple[int, str], str] = {}
    for label, examples in SYNTAX_EXAMPLES.items():
        for example in examples:
            try:
                _parser().parse(example)
            except UnexpectedInput as err:
                key = _error_key(err)
                if key is not None:
                    out.setdefault(key, label)
    return out


def _example_label(err: UnexpectedInput) -> str | None:
    key = _error_key(err)
    return _example_keys().get(key) if key is not None else None


# ------------------------------------------------------------------ the fast path
# Element lines in their plainest form (whitespace-separated literal numbers, wraps and the
# attributes froth knows) are read by these patterns instead of lark: a 12,000-line file
# loads in a fraction of the time. They accept a subset of what datafile.lark accepts and
# give the same values (tests/test_se_files.py compares both, FAST off and on, on every
# form); any other line (an expression, an SE attribute, a continuation, an error) goes to
# the grammar.
FAST = True
_NUM = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_FAST_VERTEX = re.compile(
    rf"[ \t\f]*(\d+)[ \t\f]+({_NUM})[ \t\f]+({_NUM})(?:[ \t\f]+(fixed))?[ \t\f\r]*", re.I
)
_FAST_EDGE = re.compile(
    r"[ \t\f]*(\d+)[ \t\f]+(\d+)[ \t\f]+(\d+)"
    r"(?:[ \t\f]+([*+-])[ \t\f]+([*+-])(?![^ \t\f\r])|[ \t\f]+([-+]?\d+)[ \t\f]+([-+]?\d+))?"
    rf"((?:[ \t\f]+(?:tension|density|mass|surfactant|froth_edge)[ \t\f]+{_NUM})*)[ \t\f\r]*",
    re.I,
)
_FAST_ATTR = re.compile(rf"(tension|density|mass|surfactant|froth_edge)[ \t\f]+({_NUM})", re.I)
_FAST_FACE = re.compile(
    rf"[ \t\f]*(\d+)((?:[ \t\f]+[-+]?\d+)+)(?:[ \t\f]+area[ \t\f]+({_NUM}))?[ \t\f\r]*", re.I
)
_FAST_BODY = re.compile(
    rf"[ \t\f]*(\d+)[ \t\f]+(\+?\d+)(?:[ \t\f]+volume[ \t\f]+({_NUM}))?[ \t\f\r]*", re.I
)
_WRAP_SYMBOL = {"*": 0, "+": 1, "-": -1}
_EDGE_KEYS = {
    "tension": "tension",
    "density": "tension",
    "mass": "mass",
    "surfactant": "mass",
    "froth_edge": "froth_edge",
}


class _Slow(Exception):
    """An element line the fast patterns leave to the grammar, which reads it or says what is
    wrong with it."""


def _fast_match(pattern: re.Pattern, line: str) -> re.Match:
    """The fast pattern's match of a whole element line whose id (group 1) is not 0, else
    _Slow."""
    m = pattern.fullmatch(line)
    if m is None or int(m.group(1)) == 0:
        raise _Slow
    return m


def _fast_number(text: str | None) -> float | None:
    """A number of a fast-read line: None if the (optional) group is absent, the value if it
    is finite, else _Slow."""
    if text is None:
        return None
    v = float(text)
    if not math.isfinite(v):
        raise _Slow
    return v


# Surface Evolver commands froth has with the same meaning: kept from an SE file's read
# section when the statement is also froth syntax (`print total_energy`, `foreach edge e
# where e.length < 0.01 do { print e.id }`, `quit`); `froth run FILE.fe` runs them.
SE_KEPT = frozenset(("print", "foreach", "quit"))


@cache
def _command_parser() -> Lark:
    return Lark.open(
        str(grammar_path("commands.lark")), parser="lalr", maybe_placeholders=True, cache=True
    )


def _parses_as_commands(text: str) -> bool:
    try:
        _command_parser().parse(text + "\n")
    except UnexpectedInput:
        return False
    return True


# ------------------------------------------------------------------ loading


def load(path: str | os.PathLike, E_hat: float | None = None) -> LoadResult:
    """Load a ``.froth`` or Surface Evolver ``.fe`` datafile. Raises FrothError. ``E_hat``
    is the value in force where the file sets none (a Session's): every edge's tension at
    the E_hat the foam will have must be positive (with neither, only a file's own E_hat
    is checked)."""
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")  # a BOM is not part of the text
    except FileNotFoundError:
        raise FrothError(f"no such file: {name}") from None
    except UnicodeDecodeError as err:
        raise FrothError(f"{name} is not a text file ({err.reason} at byte {err.start})") from None
    except OSError as err:
        raise FrothError(f"cannot read {name}: {err.strerror or err}") from None
    return loads(text, name, E_hat)


def loads(text: str, filename: str = "<string>", E_hat: float | None = None) -> LoadResult:
    """Load a datafile from text. Surface Evolver format if the name ends in ``.fe`` or the
    header says ``STRING``; ``.froth`` otherwise. ``E_hat`` as for ``load``."""
    loader = _Loader(text, filename)
    loader.session_E_hat = E_hat
    return loader.run()


class _Loader:
    session_E_hat: float | None = None  # E_hat where the file sets none (loads)

    def __init__(self, text: str, file: str):
        number = long_line(text, MAX_DATAFILE_LINE_CHARS)  # before any copy of the text
        if number is not None:
            raise FrothError(
                f"line {number} is longer than {MAX_DATAFILE_LINE_CHARS} characters (the "
                "limit on one line of a datafile; comments count)",
                SourceLoc(file, number, 1, line_text(text, number)),
                hint="a face's edges may go on on the next line after a backslash",
            )
        self.raw = text.replace("\r\n", "\n")
        self.raw_lines = self.raw.split("\n")
        self.file = file
        self.ignored: list[str] = []
        self.env: dict[str, float] = {}
        self.settings: dict[str, object] = {}
        self.ignored_attrs: set[tuple[str, str]] = set()
        self.constraint_specs: list[tuple[int, str, int, int, int]] = []  # id, text, line, col, end
        self.notes: list[str] = []
        # user attributes: (SE kind, name) -> default; values read: (SE kind, name) -> {id: v}
        self.user_attrs: dict[tuple[str, str], float] = {}
        self.user_values: dict[tuple[str, str], dict[int, float]] = {}
        self.quantity_specs: list[dict] = []
        self.body_face: dict[int, int] = {}
        self.froth_edge_declared = False  # `define edge attribute froth_edge real` (dumps)
        self.froth_edge_of: dict[int, float] = {}  # edge id -> the froth segment it was

    # -- helpers
    def loc(self, node: Tree | Token | None) -> SourceLoc | None:
        if node is None:
            return None
        if isinstance(node, Token):
            line, col = node.line, node.column
        else:
            line, col = tree_position(node)
            if line is None:
                return None
        return self.line_loc(line, col)

    def line_loc(self, line: int, col: int = 1) -> SourceLoc:
        text = self.raw_lines[line - 1] if 0 < line <= len(self.raw_lines) else None
        return SourceLoc(self.file, line, col, text)

    def number(self, node: Tree | Token, what: str) -> float:
        try:
            return evaluate(node, self.env, self.file, source=self.raw)
        except FrothError as err:
            err.message = f"{what}: {err.message}"
            raise

    def ignore(self, line: int, what: str) -> None:
        self.ignored.append(f"{self.file}:{line}: {what}")

    # -- the file as a whole
    def run(self) -> LoadResult:
        lines, read_at, open_at = _blank_comments(self.raw_lines, stop_at_read=True)
        if open_at is not None:
            line, col = open_at
            raise FrothError("this /* comment is never closed", self.line_loc(line + 1, col + 1))
        if not is_se_name(self.file) and not is_datafile(self.raw):
            first = next(
                (i for i, s in enumerate(self.raw.splitlines(), 1) if s.strip()), 1
            )  # first non-blank line
            raise FrothError(
                "this is a command script, not a datafile (a datafile starts with torus, "
                "periods, parameter, a setting, vertices, edges, faces or bodies)",
                self.line_loc(first, 1),
                hint="run it with `froth run FILE`, or `include` it",
            )
        self.expand_macros(lines)
        words = [_first_word(s) for s in lines]
        mesh_lines = lines if read_at is None else lines[:read_at]
        self.se = is_se_name(self.file) or any(
            w in ("string", "space_dimension") for w in words[: len(mesh_lines)]
        )
        self.fmt = "fe" if self.se else "froth"
        self.check_supported(mesh_lines)
        self.read_constraints(mesh_lines, words)
        self.read_user_data(mesh_lines, words)

        # SE-only settings: blank them (positions of the rest stay put) and list them
        self.skip_se_only(mesh_lines, words)
        self.read_froth_comments(lines, read_at)
        self.fast = self.fast_lines(mesh_lines, words)

        commands, commands_line = "", 0
        if read_at is not None:
            raw_lines = self.raw_lines
            m = re.search(r"read", lines[read_at], re.I)
            rest_clean = lines[read_at][m.end() :]
            if rest_clean.strip():
                after = [" " * m.end() + raw_lines[read_at][m.end() :]] + raw_lines[read_at + 1 :]
                commands_line = read_at + 1
            else:
                after = raw_lines[read_at + 1 :]
                commands_line = read_at + 2
            if self.se:
                commands, commands_line = self.se_commands(read_at, rest_clean)
            elif rest_clean.strip() or any(line.strip() for line in raw_lines[read_at + 1 :]):
                commands = "\n".join(after)  # comments and all: the interpreter reads them
            if not commands:
                commands_line = 0

        mesh_text = "\n".join(mesh_lines) + "\n"
        try:
            tree = _parser().parse(mesh_text)
        except UnexpectedInput as err:
            raise self.syntax_error(err, mesh_text) from None
        foam = self.build(tree)
        self.apply_user_data(foam)
        if self.froth_clock:
            foam.time = self.froth_clock.get("time", foam.time)
            foam.strain = self.froth_clock.get("strain", foam.strain)
        by_line = sorted(self.ignored, key=lambda s: int(s[len(self.file) + 1 :].split(":")[0]))
        return LoadResult(
            foam=foam,
            settings=self.settings,
            ignored=by_line,
            commands=commands,
            commands_line=commands_line,
            parameters=dict(self.env),
            format=self.fmt,
        )

    def se_commands(self, read_at: int, rest_clean: str) -> tuple[str, int]:
        """The read section of a Surface Evolver file: the statements froth has with the same
        meaning (SE_KEPT: print, foreach, quit, in froth's syntax, which SE's overlaps) are
        kept as commands at their line numbers; every other line is listed as ignored. A
        `{ ... }` spanning lines is one statement."""
        raw_lines = self.raw_lines
        if rest_clean.strip():
            self.ignore(
                read_at + 1, f"{' '.join(rest_clean.split())} (Surface Evolver command, ignored)"
            )
        clean, _, _ = _blank_comments(raw_lines[read_at + 1 :], stop_at_read=False)
        kept = [""] * len(clean)
        k = 0
        while k < len(clean):
            if not clean[k].strip():
                k += 1
                continue
            first, depth = k, 0
            while True:  # a statement: up to the line where its braces close
                depth += clean[k].count("{") - clean[k].count("}")
                k += 1
                if depth <= 0 or k >= len(clean):
                    break
            unit = clean[first:k]
            if _first_word(unit[0]) in SE_KEPT and _parses_as_commands("\n".join(unit)):
                kept[first:k] = raw_lines[read_at + 1 + first : read_at + 1 + k]
                continue
            for j, line in enumerate(unit):
                if line.strip():
                    what = " ".join(line.split())
                    self.ignore(
                        read_at + 2 + first + j, f"{what} (Surface Evolver command, ignored)"
                    )
        if not any(line.strip() for line in kept):
            return "", 0
        return "\n".join(kept), read_at + 2

    def skip_se_only(self, mesh_lines: list[str], words: list[str | None]) -> None:
        """Blank the lines froth has no use for, each listed once as ignored with its line.

        Anywhere: the settings of SE_IGNORED. In a Surface Evolver file's header, also every
        line froth does not know (VIEW_MATRIX and its rows, slice_coeff, SCALE: ... FIXED,
        vertices_predicted, an ideal-gas PRESSURE p, #define, ...): what SE's `dump` writes
        loads. The rows of a matrix and the lines of a { } block go with their keyword."""
        header_end = next((i for i, w in enumerate(words) if w in SECTIONS), len(mesh_lines))
        header_end = min(header_end, len(mesh_lines))
        known = set(HEADER_KEYWORDS) | set(REGISTRY) | set(CLOCK) | {"torus_filled"}
        i = 0
        rows_of_periods = 0  # the lines after `periods` are its rows, whatever they start with
        while i < len(mesh_lines):
            line = mesh_lines[i]
            w = words[i]
            stripped = " ".join(line.split())
            what = None
            if rows_of_periods and stripped:
                rows_of_periods -= 1
                i += 1
                continue
            if w == "periods":
                rows_of_periods = max(0, 2 - len(stripped.split()[1:]) // 2)
            if w in SE_IGNORED and w not in REGISTRY:  # a froth setting of that name wins
                m_own = re.fullmatch(
                    r"define\s+edge\s+attribute\s+(surfactant|froth_edge)\s+real", stripped, re.I
                )
                if w == "define" and m_own is not None:
                    # the surfactant mass froth writes into .fe files, and the segment id
                    # that tells the halves of an edge SE's refine split apart
                    mesh_lines[i] = ""
                    if m_own.group(1).lower() == "surfactant":
                        self.froth_surfactant = True
                    else:
                        self.froth_edge_declared = True
                    i += 1
                    continue
                what = "Surface Evolver setting, ignored"
            elif self.se and i < header_end and stripped:
                if w == "pressure" and re.match(r"pressure\s*:?\s*[-+.\d]", stripped, re.I):
                    what = (
                        "Surface Evolver ideal-gas ambient pressure, ignored; froth's gas law "
                        "is `pressure gas` with C_w"
                    )
                elif w is None and stripped.startswith("#"):
                    what = "Surface Evolver macro, ignored"
                elif w is not None and w not in known and w not in SE_UNSUPPORTED:
                    what = "Surface Evolver setting, ignored"
            if what is None:
                i += 1
                continue
            first = i
            mesh_lines[i] = ""
            depth = line.count("{") - line.count("}")
            i += 1
            while i < len(mesh_lines) and (
                depth > 0 or (i < header_end and _NUMERIC_ROW.match(mesh_lines[i]))
            ):
                depth += mesh_lines[i].count("{") - mesh_lines[i].count("}")
                mesh_lines[i] = ""
                i += 1
            shown = stripped if len(stripped) <= 70 else stripped[:67] + "..."
            rows = sum(1 for k in range(first + 1, i) if self.raw_lines[k].strip())
            if rows:
                shown += f" and the {rows} line{'s' if rows > 1 else ''} after it"
            self.ignore(first + 1, f"{shown} ({what})")

    def expand_macros(self, lines: list[str]) -> None:
        """Surface Evolver's `#define NAME TEXT` (SE's simple macros): NAME is replaced by
        TEXT wherever it stands as a word in the lines after it, rescanned (a macro may use
        an earlier one), in the header, the elements and the read section alike; the
        `#define` line itself is blanked. A macro that expands without end is an error."""
        macros: dict[str, str] = {}
        pattern = None
        for i in range(len(self.raw_lines)):
            clean = lines[i] if i < len(lines) else None
            text = clean if clean is not None else self.raw_lines[i]
            m = re.match(
                r"[ \t\f]*#define[ \t\f]+([A-Za-z_]\w*)[ \t\f]*(.*?)[ \t\f\r]*$", text, re.I
            )
            if m is not None:
                macros[m.group(1)] = m.group(2)
                pattern = re.compile(r"\b(" + "|".join(map(re.escape, macros)) + r")\b")
                if clean is not None:
                    lines[i] = ""
                self.raw_lines[i] = ""
                continue
            if pattern is None:
                continue
            for k, src in ((0, clean), (1, self.raw_lines[i])):
                if src is None or not pattern.search(src):
                    continue
                out = src
                for _ in range(MAX_MACRO_DEPTH):
                    nxt = pattern.sub(lambda mm: macros[mm.group(1)], out)
                    if nxt == out:
                        break
                    out = nxt
                else:
                    raise FrothError(
                        f"the macros on this line expand more than {MAX_MACRO_DEPTH} times (a "
                        "macro that uses itself?)",
                        self.line_loc(i + 1),
                    )
                if len(out) > MAX_DATAFILE_LINE_CHARS:
                    raise FrothError(
                        f"this line is longer than {MAX_DATAFILE_LINE_CHARS} characters once "
                        "its macros are expanded",
                        self.line_loc(i + 1),
                    )
                if k == 0:
                    lines[i] = out
                else:
                    self.raw_lines[i] = out
        if macros:
            self.raw = "\n".join(self.raw_lines)

    def read_user_data(self, mesh_lines: list[str], words: list[str | None]) -> None:
        """`define KIND attribute NAME real|integer` (a user attribute of vertices, edges,
        facets or bodies: its values are read from the element lines, `NAME value`) and
        `quantity NAME energy|info_only [modulus M] method METHOD global` with the method's
        `scalar_integrand:` or `vector_integrand:` `q1:` `q2:` lines after it; the lines are
        blanked. froth's own `define edge attribute surfactant real` is left to
        ``skip_se_only`` (the surfactant mass)."""
        i = 0
        while i < len(mesh_lines):
            w = words[i]
            line = mesh_lines[i]
            stripped = " ".join(line.split())
            if w == "define":
                m = re.fullmatch(
                    r"define\s+(\w+)\s+attribute\s+([A-Za-z_]\w*)\s+(\w+)(\s*\[.*\])?"
                    r"(?:\s+(\S+))?",
                    stripped,
                    re.I,
                )
                if m is not None and not (
                    m.group(1).lower() == "edge" and m.group(2) in ("surfactant", "froth_edge")
                ):
                    col = line.lower().find("define") + 1
                    loc = self.line_loc(i + 1, col)
                    kind, name, typ = m.group(1).lower(), m.group(2), m.group(3).lower()
                    if kind not in Q.ATTRIBUTE_KINDS:
                        raise FrothError(
                            f"froth has no {kind} attributes (Surface Evolver's kinds: vertex, "
                            "edge, facet, body)",
                            loc,
                        )
                    if typ not in Q.ATTRIBUTE_TYPES or m.group(4):
                        raise FrothError(
                            f"froth's user attributes are one real number; `{typ}"
                            f"{m.group(4) or ''}` is not",
                            loc,
                            hint=f"define {kind} attribute {name} real",
                        )
                    if (kind, name) in self.user_attrs:
                        raise FrothError(f"the {kind} attribute {name} is defined twice", loc)
                    default = 0.0
                    if m.group(5) is not None:
                        try:
                            default = float(m.group(5))
                        except ValueError:
                            raise FrothError(
                                f"the default of {name} must be a number, not '{m.group(5)}'",
                                loc,
                            ) from None
                    self.user_attrs[(kind, name)] = default
                    mesh_lines[i] = ""
                    words[i] = None
            elif w == "quantity" and not re.fullmatch(r"quantity\s+\w+\s*;", stripped, re.I):
                # (`quantity NAME;`: SE's forward declaration in its dumps, skipped)
                col = line.lower().find("quantity") + 1
                loc = self.line_loc(i + 1, col)
                m = re.fullmatch(
                    r"quantity\s+([A-Za-z_]\w*)\s+(\w+)(?:\s*=\s*\S+)?"
                    r"(?:\s+(?:lagrange_multiplier|tolerance)\s+\S+)*"
                    r"(?:\s+modulus\s+(\S+))?\s+(?:global_)?method\s+(\w+)(\s+global)?"
                    r"(?:\s+(scalar_integrand\s*:.*))?",
                    stripped,
                    re.I,
                )
                if m is None:
                    raise FrothError(
                        "froth reads a quantity as `quantity NAME energy|info_only [modulus M] "
                        "method METHOD global` (one method; no `function`)",
                        loc,
                        hint=f"methods: {Q.method_list()}",
                    )
                global_ = bool(m.group(5)) or "global_method" in stripped.lower()
                mesh_lines[i] = ""
                words[i] = None
                integrand: list[str] = []
                iloc = None
                tail = [m.group(6)] if m.group(6) else []
                k = i + 1
                while True:  # the integrand lines after it
                    if tail:
                        text = tail.pop()
                    elif k < len(mesh_lines) and re.match(
                        r"\s*(scalar_integrand|vector_integrand|q[123])\s*:", mesh_lines[k], re.I
                    ):
                        text = mesh_lines[k].strip()
                        iloc = self.line_loc(k + 1, mesh_lines[k].find(text[0]) + 1)
                        mesh_lines[k] = ""
                        words[k] = None
                        k += 1
                    else:
                        break
                    key, _, rest = text.partition(":")
                    key = key.strip().lower()
                    if key != "vector_integrand" and rest.strip():
                        integrand.append(rest.strip())
                    if key == "q3":
                        raise FrothError("froth is 2D: a vector integrand has q1 and q2", iloc)
                if not global_:
                    raise FrothError(
                        f"quantity {m.group(1)} applies to the elements that name it: froth "
                        "applies a quantity to every element only",
                        loc,
                        hint="add `global` after the method",
                    )
                self.quantity_specs.append(
                    {
                        "name": m.group(1),
                        "type": m.group(2),
                        "modulus": m.group(3),
                        "method": m.group(4),
                        "integrand": tuple(integrand),
                        "loc": loc,
                        "iloc": iloc,
                    }
                )
                i = k
                continue
            i += 1

    def apply_user_data(self, foam: Foam) -> None:
        """The user attributes' values and the quantities, onto the built foam (ids of the
        file mapped to froth's indices: vertices in file order, a face's bubble, edges by
        their ends and wrap)."""
        for spec in self.quantity_specs:
            mod = 1.0
            if spec["modulus"] is not None:
                mod = self.number(parse_expr(spec["modulus"], self.file), "modulus")
            locs = {"name": spec["loc"], "type": spec["loc"], "method": spec["loc"]}
            locs["integrand"] = spec["iloc"]
            q = Q.make(
                spec["name"], spec["type"], spec["method"], spec["integrand"], mod, self.env, locs
            )
            if any(o["name"] == q["name"] for o in foam.quantities):
                raise FrothError(f"quantity {q['name']} is defined twice", spec["loc"])
            try:
                Q.value(foam, q)  # refused now, at its line, rather than when printed
            except FrothError as err:
                raise err.with_loc(spec["loc"]) from None
            foam.quantities.append(q)
        if not self.user_attrs:
            return
        counts = {"vertex": foam.n_points, "edge": foam.n_segments}
        for (kind, name), default in self.user_attrs.items():
            n = counts.get(kind, foam.n_bubbles)
            col = np.full(n, default, dtype=float)
            for eid, v in self.user_values.get((kind, name), {}).items():
                index = self.index_of(foam, kind, eid)
                if index is not None:
                    col[index] = v
            foam.attributes[(kind, name)] = col

    def index_of(self, foam: Foam, kind: str, eid: int) -> int | None:
        """froth's index of the element the file calls ``eid`` (None: dropped on load)."""
        if not hasattr(self, "_id_maps"):
            self._id_maps = self.id_maps(foam)
        return self._id_maps[kind].get(eid)

    def id_maps(self, foam: Foam) -> dict[str, dict[int, int]]:
        vid = {v.id: k for k, v in enumerate(self.vertex_specs)}
        faces = {f.id: k for k, f in enumerate(self.face_specs)}
        body = {b: faces[f] for b, f in self.body_face.items() if f in faces}
        ends: dict[tuple[int, int], list[int]] = {}
        for s_ in range(foam.n_segments):
            key = (int(foam.seg_a[s_]), int(foam.seg_b[s_]))
            ends.setdefault(key, []).append(s_)
            ends.setdefault(key[::-1], []).append(s_)
        edge: dict[int, int] = {}
        used: set[int] = set()
        for e in self.edge_specs:
            if e.a not in vid or e.b not in vid:
                continue
            cands = [s_ for s_ in ends.get((vid[e.a], vid[e.b]), []) if s_ not in used]
            same = [
                s_
                for s_ in cands
                if tuple(int(x) for x in foam.seg_wrap[s_])
                in (tuple(e.wrap), tuple(-np.array(e.wrap)))
            ]
            pick = (same or cands or [None])[0]
            if pick is not None:
                used.add(pick)
                edge[e.id] = pick
        return {"vertex": vid, "edge": edge, "facet": faces, "body": body}

    def read_constraints(self, mesh_lines: list[str], words: list[str | None]) -> None:
        """Surface Evolver's ``constraint N`` blocks of the header: the id and the formula
        (``formula: LHS = RHS``, also spelled ``function:``, on the same line or the next),
        kept for ``build`` (which compiles them once the parameters are known); the lines
        blanked. Content and energy integrals and one-sided constraints are refused by name."""
        header_end = next((i for i, w in enumerate(words) if w in SECTIONS), len(mesh_lines))
        i = 0
        while i < min(header_end, len(mesh_lines)):
            if words[i] != "constraint":
                i += 1
                continue
            line = mesh_lines[i]
            m = re.match(r"\s*constraint\s+(\d+)\b(.*)$", line, re.I)
            if m is None:
                raise FrothError(
                    "expected `constraint N` (its id), then `formula: LHS = RHS`",
                    self.line_loc(i + 1, 1),
                )
            cid = int(m.group(1))
            if cid == 0:
                raise FrothError("constraint ids start at 1", self.line_loc(i + 1, m.start(1) + 1))
            if any(c[0] == cid for c in self.constraint_specs):
                raise FrothError(
                    f"constraint {cid} is defined twice", self.line_loc(i + 1, m.start(1) + 1)
                )
            start = i
            rest_col = m.start(2)
            rest = m.group(2)
            for flag in re.finditer(r"[A-Za-z_]+", rest.split(":")[0]):
                word = flag.group(0).lower()
                if word in ("formula", "function"):
                    break
                if word in ("nonnegative", "nonpositive"):
                    raise FrothError(
                        f"one-sided constraints ({word}) are not supported by froth yet",
                        self.line_loc(i + 1, rest_col + flag.start() + 1),
                        hint="a wall the foam stays on: drop the word",
                    )
                if word not in ("global", "convex"):
                    raise FrothError(
                        f"unknown constraint attribute '{flag.group(0)}'",
                        self.line_loc(i + 1, rest_col + flag.start() + 1),
                    )
                if word == "convex":
                    raise FrothError(
                        "convex constraints (a gap energy) are not supported by froth",
                        self.line_loc(i + 1, rest_col + flag.start() + 1),
                    )
            mesh_lines[i] = ""
            fm = re.search(r"(formula|function)\s*:", rest, re.I)
            j = i
            if fm is None:
                j = i + 1
                while j < len(mesh_lines) and not mesh_lines[j].strip():
                    j += 1
                fm = (
                    re.match(r"\s*(formula|function)\s*:", mesh_lines[j])
                    if j < len(mesh_lines)
                    else None
                )
                if fm is None:
                    raise FrothError(
                        f"constraint {cid} needs a formula (`formula: LHS = RHS`)",
                        self.line_loc(j + 1 if j < len(mesh_lines) else i + 1, 1),
                    )
                text, col = mesh_lines[j][fm.end() :], fm.end()
                mesh_lines[j] = ""
            else:
                text, col = rest[fm.end() :], rest_col + fm.end()
            self.constraint_specs.append((cid, text, j + 1, col, start + 1))
            i = j + 1
            while i < len(mesh_lines) and not mesh_lines[i].strip():
                i += 1
            if i < len(mesh_lines) and re.match(r"\s*(content|energy)\s*:", mesh_lines[i], re.I):
                kind = re.match(r"\s*(content|energy)", mesh_lines[i], re.I).group(1).lower()
                raise FrothError(
                    f"constraint {kind} integrals are not supported by froth yet",
                    self.line_loc(i + 1, 1),
                    hint="bound the bubbles with wall pieces instead: edges of `density 0` "
                    "on the constraint (their area counts, exactly for straight walls)",
                )

    def compile_constraints(self) -> tuple[list, list[str], np.ndarray]:
        """The constraints read by ``read_constraints``, compiled (``froth.lang.formula``)."""
        items, par_names = [], []
        for cid, text, line, col, _ in self.constraint_specs:
            loc = self.line_loc(line, col + 1)
            if text.count("=") != 1:
                raise FrothError(f"constraint {cid}: a formula is one equation, LHS = RHS", loc)
            left, right = text.split("=")
            sides = []
            for part, offset in ((left, col), (right, col + len(left) + 1)):
                try:
                    sides.append(parse_expr(part))
                except FrothError:
                    raise FrothError(
                        f"constraint {cid}: not an arithmetic expression: {part.strip()!r}",
                        self.line_loc(line, offset + len(part) - len(part.lstrip()) + 1),
                    ) from None
            try:
                code, val = compile_formula(sides[0], sides[1], par_names, self.env)
            except FrothError as err:
                raise FrothError(f"constraint {cid}: {err.message}", loc) from None
            formula = " ".join(left.split()) + " = " + " ".join(right.split())
            items.append(Constraint(cid, formula, code, val))
        par = np.array([self.env[n] for n in par_names], float)
        return items, par_names, par

    def read_froth_comments(self, lines: list[str], read_at: int | None) -> None:
        """Settings and clock that froth writes into a Surface Evolver file as comments,
        `// froth: E_hat 0` and `// froth: time T strain S` (in the `read` section, which SE
        runs and froth lists; older dumps had them in the header): read back, so that a
        `.fe` dump resumes where it stopped."""
        self.froth_clock: dict[str, float] = {}
        if not self.se:
            return
        found = False
        for i, raw in enumerate(self.raw_lines):
            m = _FROTH_COMMENT.match(raw)
            if m is None:
                continue
            found = True
            items = m.group(1).split()
            col = m.start(1) + 1
            if len(items) % 2:
                self.ignore(i + 1, f"froth comment '{m.group(1).strip()}' (not NAME VALUE pairs)")
                continue
            for name, value in zip(items[::2], items[1::2], strict=True):
                key = name.lower()
                at = self.line_loc(i + 1, raw.find(value, col - 1) + 1)
                if key in CLOCK:
                    try:
                        v = float(value)
                    except ValueError:
                        raise FrothError(f"froth comment: {key} needs a number", at) from None
                    if not np.isfinite(v):
                        raise FrothError(f"froth comment: {key} needs a finite number", at)
                    self.froth_clock[key] = v
                    continue
                setting = REGISTRY.get(key)
                if setting is None:
                    self.ignore(i + 1, f"froth comment setting '{name}' (unknown, ignored)")
                    continue
                try:
                    self.settings[setting.name] = coerce(setting, value)
                except FrothError as err:
                    raise err.with_loc(at) from None
        if not found:
            found = self.read_froth_parameters()
        head = "\n".join(self.raw_lines[:3])
        if not found and getattr(self, "froth_surfactant", False) and "Dump of structure" in head:
            # froth's .fe dump, loaded and dumped by Surface Evolver, which drops comments
            self.ignore(
                1,
                "a Surface Evolver dump of a froth file, without froth's `// froth:` lines "
                f"(SE's dump drops comments): froth's settings ({', '.join(FROTH_DUMPED)}) "
                "and clock (time, strain) were not found; the settings keep the session's "
                "values (the defaults unless set) and the clock starts at 0",
            )

    def read_froth_parameters(self) -> bool:
        """froth's settings and clock from the `parameter froth_NAME = V` lines froth's `.fe`
        dumps write beside the `// froth:` comments (froth.mesh.writers): what is left of them
        once Surface Evolver has loaded and dumped the file (SE keeps parameters, to 15
        digits). True if there were any."""
        found = False
        for i, raw in enumerate(self.raw_lines):
            m = _FROTH_PARAMETER.match(raw)
            if m is None:
                continue
            name, text = m.group(1), m.group(2)
            key = name.lower()
            at = self.line_loc(i + 1, m.start(2) + 1)
            try:
                v = float(text)
            except ValueError:
                continue  # (an expression: a parameter of the user's own)
            if key in CLOCK:
                self.froth_clock[key] = v
                found = True
                continue
            setting = REGISTRY.get(key)
            if setting is None:
                continue
            if v == -1.0 and setting.kind == "float_or_auto":
                word = "auto"
            elif setting.kind == "bool":
                word = "on" if v else "off"
            elif setting.kind == "choice":
                k = int(v)
                if k != v or not 0 <= k < len(setting.choices):
                    raise FrothError(
                        f"froth_{setting.name} = {text}: not the index of one of "
                        f"{', '.join(setting.choices)}",
                        at,
                    )
                word = setting.choices[k]
            else:
                word = repr(int(v)) if setting.kind == "int" else repr(v)
            try:
                self.settings[setting.name] = coerce(setting, word)
            except FrothError as err:
                raise err.with_loc(at) from None
            found = True
        return found

    def fast_lines(self, mesh_lines: list[str], words: list[str | None]) -> dict[str, list]:
        """Read the plain element lines with the fast patterns and blank them (the grammar
        then sees the rest, at the same line numbers). Returns the specs by section."""
        out: dict[str, list] = {name: [] for name in SECTIONS}
        if not FAST:
            return out
        section = None
        continued = False  # the line before ended with a backslash
        for i, line in enumerate(mesh_lines):
            w = words[i] if i < len(words) else None
            ends_continued = line.rstrip().endswith("\\")
            if continued or ends_continued:
                continued = ends_continued
                continue
            if w in SECTIONS:
                section = w
                continue
            if section is None or not line.strip():
                continue
            spec = self.fast_spec(section, line, i + 1)
            if spec is not None:
                out[section].append(spec)
                mesh_lines[i] = ""
        return out

    def fast_spec(self, section: str, line: str, n: int):
        """The spec of element line ``n`` of ``section`` read by its fast pattern, or None
        (left to the grammar)."""
        try:
            return getattr(self, "fast_" + section)(line, n)
        except _Slow:
            return None

    def fast_loc(self, line: int, m: re.Match) -> SourceLoc:
        return self.line_loc(line, m.start(1) + 1)

    # the fast readers of one section's line: its spec, or _Slow
    def fast_vertices(self, line: str, n: int) -> VertexSpec:
        m = _fast_match(_FAST_VERTEX, line)
        x, y = _fast_number(m.group(2)), _fast_number(m.group(3))
        return VertexSpec(
            int(m.group(1)), x, y, fixed=m.group(4) is not None, loc=self.fast_loc(n, m)
        )

    def fast_edges(self, line: str, n: int) -> EdgeSpec:
        m = _fast_match(_FAST_EDGE, line)
        if m.group(4) is not None:
            wrap = (_WRAP_SYMBOL[m.group(4)], _WRAP_SYMBOL[m.group(5)])
        elif m.group(6) is not None:
            wrap = (int(m.group(6)), int(m.group(7)))
            if max(abs(wrap[0]), abs(wrap[1])) > MAX_WRAP:
                raise _Slow
        else:
            wrap = (0, 0)
        values: dict[str, float] = {}
        for a in _FAST_ATTR.finditer(m.group(8)):
            key = _EDGE_KEYS[a.group(1).lower()]
            v = _fast_number(a.group(2))
            if key in values:
                raise _Slow  # given twice: the grammar path says so
            values[key] = v
        if "froth_edge" in values:
            if not self.froth_edge_declared:
                raise _Slow  # the grammar path lists it as an attribute froth does not know
            self.froth_edge_of[int(m.group(1))] = values["froth_edge"]
        return EdgeSpec(
            int(m.group(1)),
            int(m.group(2)),
            int(m.group(3)),
            wrap,
            values.get("tension", 1.0),
            values.get("mass"),
            loc=self.fast_loc(n, m),
        )

    def fast_faces(self, line: str, n: int) -> FaceSpec:
        m = _fast_match(_FAST_FACE, line)
        loop = [int(t) for t in m.group(2).split()]
        if 0 in loop:
            raise _Slow
        return FaceSpec(int(m.group(1)), loop, _fast_number(m.group(3)), loc=self.fast_loc(n, m))

    def fast_bodies(self, line: str, n: int):
        m = _fast_match(_FAST_BODY, line)
        if int(m.group(2)) == 0:
            raise _Slow
        return int(m.group(1)), int(m.group(2)), _fast_number(m.group(3)), self.fast_loc(n, m)

    def check_supported(self, mesh_lines: list[str]) -> None:
        """Refuse 3D files and SE features froth lacks before parsing, so that the message
        names the feature, not a stray token further on."""
        for i, s in enumerate(mesh_lines):
            w = _first_word(s)
            if w in SE_UNSUPPORTED and w not in REGISTRY:
                raise FrothError(
                    f"{SE_UNSUPPORTED[w]} are not supported by froth",
                    self.line_loc(i + 1, _FIRST_WORD.match(s).start(1) + 1),
                    hint="froth foams live on a torus or in the open plane, with fixed vertices",
                )
            if w == "soapfilm":
                raise FrothError(
                    "SOAPFILM is a 3D Surface Evolver model; froth reads only 2D STRING models",
                    self.line_loc(i + 1, _FIRST_WORD.match(s).start(1) + 1),
                )
            if w == "space_dimension":
                m = re.match(r"\s*space_dimension\s+(\S+)\s*$", s, re.I)
                if m and m.group(1) != "2":
                    raise FrothError(
                        f"space_dimension {m.group(1)}: froth reads only 2D files",
                        self.line_loc(i + 1, m.start(1) + 1),
                    )
            if w in SECTIONS:
                break
        if self.se and not any(_first_word(s) == "string" for s in mesh_lines):
            first = next((i for i, s in enumerate(mesh_lines) if s.strip()), 0)
            raise FrothError(
                "a Surface Evolver file without STRING is a 3D soapfilm model; froth reads "
                "only 2D STRING models",
                self.line_loc(first + 1),
                hint="add STRING and SPACE_DIMENSION 2 to the header if the file is 2D",
            )

    # -- syntax errors
    def syntax_error(self, err: UnexpectedInput, mesh_text: str) -> FrothError:
        lines = mesh_text.split("\n")
        line = err.line if err.line and err.line > 0 else len(lines)
        col = err.column if err.column and err.column > 0 else 1
        if isinstance(err, UnexpectedToken) and err.token.type == "$END":
            line = max((i + 1 for i, s in enumerate(lines) if s.strip()), default=1)
            col = 1
        section = None
        for s in lines[: line - 1]:
            w = _first_word(s)
            if w in SECTIONS:
                section = w
        text = lines[line - 1] if 0 < line <= len(lines) else ""
        word = _first_word(text)
        m = _FIRST_WORD.match(text)
        known = set(DATAFILE_KEYWORDS) | set(REGISTRY) | set(CLOCK)
        if word is not None and word not in known and word != "read":
            close = difflib.get_close_matches(word, sorted(known | SE_IGNORED | ATTRIBUTES), n=3)
            hint = f"did you mean {', '.join(close)}?" if close else None
            where = f"in {section}" if section else "in the header"
            return FrothError(
                f"unknown keyword '{m.group(1)}' {where}",
                self.line_loc(line, m.start(1) + 1),
                hint=hint,
            )
        if section is not None and (word in HEADER_KEYWORDS or word in REGISTRY or word in CLOCK):
            return FrothError(
                f"'{m.group(1)}' belongs in the header, before the first section",
                self.line_loc(line, m.start(1) + 1),
            )
        if section is None and re.match(r"\s*[-+]?\d", text):
            first = len(text) - len(text.lstrip()) + 1
            return FrothError(
                "an element line before any section",
                self.line_loc(line, first),
                hint="is the `vertices`, `edges` or `faces` line above it missing?",
            )
        label = _example_label(err)
        if isinstance(err, UnexpectedCharacters):
            found = f"unexpected character {text[col - 1 : col]!r}"
        elif isinstance(err, UnexpectedToken) and err.token.type == "$END":
            found = "the mesh ends here"
        elif isinstance(err, UnexpectedToken) and err.token.type == "_NL":
            found = "the line ends too soon"
        elif isinstance(err, UnexpectedToken):
            found = f"unexpected {str(err.token)!r}"
        else:
            found = "cannot read this"
        message = f"{found}; {label}" if label else f"{found}; expected {LINE_FORMS[section]}"
        return FrothError(message, self.line_loc(line, col))

    # -- the tree
    def build(self, tree: Tree) -> Foam:
        torus = periods = periods_node = torus_node = None
        clock = {"time": 0.0, "strain": 0.0}
        vertices: list[VertexSpec] = []
        edges: list[EdgeSpec] = []
        faces: list[FaceSpec] = []
        bodies: list[tuple[int, int, float | None, SourceLoc]] = []
        faces_loc = None
        first_loc = None
        for node in tree.children:
            kind = str(node.data)
            kw = node.children[0]
            if first_loc is None:
                first_loc = self.loc(kw)
            if kind == "torus":
                torus, torus_node = True, kw
            elif kind == "periods":
                rows = [self.number(v, "periods") for v in node.children[1:]]
                periods, periods_node = np.array(rows, dtype=float).reshape(2, 2), kw
            elif kind == "parameter":
                name = str(node.children[1])
                self.env[name] = self.number(node.children[2], f"parameter {name}")
            elif kind in ("string", "soapfilm"):
                pass  # checked before parsing (check_supported)
            elif kind == "space_dimension":
                dim = self.number(node.children[1], "space_dimension")
                if dim != 2:
                    raise FrothError(
                        f"space_dimension {dim:g}: froth reads only 2D files",
                        self.loc(node.children[1]),
                    )
            elif kind == "setting":
                self.setting(kw, node.children[1], clock)
            elif kind == "vertices":
                vertices += [self.vertex(v) for v in node.children[1:]]
            elif kind == "edges":
                edges += [self.edge(e) for e in node.children[1:]]
            elif kind == "faces":
                faces_loc = faces_loc or self.loc(kw)
                faces += [self.face(f) for f in node.children[1:]]
            elif kind == "bodies":
                bodies += [self.body(b) for b in node.children[1:]]
        fast = getattr(self, "fast", None)
        if fast:  # the lines the fast path read, merged in file order
            by_line = lambda spec: spec.loc.line  # noqa: E731
            vertices = sorted(vertices + fast["vertices"], key=by_line)
            edges = sorted(edges + fast["edges"], key=by_line)
            faces = sorted(faces + fast["faces"], key=by_line)
            bodies = sorted(bodies + fast["bodies"], key=lambda b: b[3].line)
        if torus and periods is None:
            raise FrothError("torus needs periods (two rows of two numbers)", self.loc(torus_node))
        if periods is not None:
            if not torus:
                raise FrothError(
                    "periods given but this is not a torus", self.loc(periods_node), "add `torus`"
                )
            with np.errstate(all="ignore"):
                det = np.linalg.det(periods)
            if not (np.isfinite(det) and abs(det) >= 1e-300):
                raise FrothError(
                    "the torus periods must be two independent vectors", self.loc(periods_node)
                )
        self.apply_bodies(bodies, faces)
        self.vertex_specs, self.edge_specs, self.face_specs = vertices, edges, faces
        self.share_split_masses(vertices, edges, periods)
        items, par_names, par = self.compile_constraints()
        try:
            foam = build_foam(
                vertices,
                edges,
                faces,
                periods,
                E_hat=self.E_hat(),
                constraints=items,
                par_names=par_names,
                par=par,
            )
        except FrothError as err:
            raise err.with_loc(faces_loc or first_loc) from None
        if foam.constraints is not None:
            self.snap_to_constraints(foam, vertices)
        foam.time = clock["time"]
        foam.strain = clock["strain"]
        return foam

    def share_split_masses(self, vertices, edges, periods) -> None:
        """Edges of a froth `.fe` dump that SE's refine split carry the same `froth_edge` (the
        segment they were) and each a copy of its surfactant mass (SE copies an attribute to
        both halves): the mass is shared among them in proportion to their lengths, so the
        total is conserved and the concentration is the segment's. An edge alone with its
        `froth_edge` keeps its mass exactly."""
        if not self.froth_edge_of:
            return
        groups: dict[float, list[EdgeSpec]] = {}
        for e in edges:
            k = self.froth_edge_of.get(e.id)
            if k is not None and e.mass is not None:
                groups.setdefault(k, []).append(e)
        pos = {v.id: (v.x, v.y) for v in vertices}
        split = 0
        for group in groups.values():
            if len(group) < 2:
                continue
            lengths = []
            for e in group:
                if e.a not in pos or e.b not in pos:
                    return  # (an undefined vertex: build_foam says so)
                d = np.subtract(pos[e.b], pos[e.a])
                if periods is not None:
                    d = d + np.asarray(e.wrap, float) @ periods
                lengths.append(float(np.hypot(d[0], d[1])))
            total = sum(lengths)
            mass = group[0].mass
            if total <= 0 or any(e.mass != mass for e in group):
                continue  # not copies of one mass: left as they are (the checks see them)
            for e, ln in zip(group, lengths, strict=True):
                e.mass = mass * ln / total
            split += 1
        if split:
            self.ignore(
                1,
                f"{split} froth segment{'s' if split > 1 else ''} split by Surface Evolver "
                "(edges with the same froth_edge): each one's surfactant mass shared among its "
                "pieces by length (SE copies it to both halves)",
            )

    def snap_to_constraints(self, foam: Foam, vertices: list[VertexSpec]) -> None:
        """Put every point said to be on a constraint on it: within SNAP_NOTE x the foam's
        size silently (rounding in the file), within SNAP_REFUSE with a note, beyond it an
        error naming the vertex."""
        cons = foam.constraints
        pc = point_con(
            cons.vertex_con, cons.film_con, foam.is_vertex, foam.seg_a, foam.seg_b, foam.film_start
        )
        code, val = cons.program()
        new = foam.pos.copy()
        snap_all(pc, code, val, cons.par, new)
        lo, hi = foam.pos.min(axis=0), foam.pos.max(axis=0)
        size = float(np.hypot(*(hi - lo))) or 1.0
        moved = np.hypot(*(new - foam.pos).T)
        bad = ~np.isfinite(moved) | (moved > SNAP_REFUSE * size)
        if bad.any():
            p = int(np.flatnonzero(bad)[0])
            v = vertices[p] if p < len(vertices) else None
            c = cons.items[int(pc[p, 0])]
            raise FrothError(
                f"vertex {v.id if v else p + 1} is {moved[p]:.3g} from constraint {c.id} "
                f"({c.formula}), which it is said to be on",
                v.loc if v else None,
                hint=f"froth puts a point on its constraint if it is within {SNAP_REFUSE:g} of "
                "the foam's size; move the vertex onto the curve",
            )
        far = moved > SNAP_NOTE * size
        if far.any():
            self.ignore(
                vertices[int(np.flatnonzero(far)[0])].loc.line,
                f"{int(far.sum())} point(s) moved onto their constraints (at most "
                f"{moved.max():.3g})",
            )
        foam.pos = new

    def setting(self, name_tok: Token, value: Tree, clock: dict[str, float]) -> None:
        name = str(name_tok)
        key = name.lower()
        if key in CLOCK:
            clock[key] = self.number(value, name)
            return
        s = REGISTRY.get(key)
        if s is None:
            known = [r.name for r in REGISTRY.values()] + list(DATAFILE_KEYWORDS) + list(CLOCK)
            close = difflib.get_close_matches(name, known, n=3)
            hint = f"did you mean {', '.join(close)}?" if close else "`help set` lists the settings"
            raise FrothError(f"unknown keyword or setting '{name}'", self.loc(name_tok), hint=hint)
        word = None
        if isinstance(value, Tree) and str(value.data).endswith("name"):
            word = str(value.children[0])
        if word is not None and (s.kind in ("choice", "bool") or word.lower() == "auto"):
            raw: object = word
        elif word is not None and word not in self.env and s.kind in ("float", "int"):
            raise FrothError(f"setting {s.name} needs a number, not '{word}'", self.loc(value))
        else:
            raw = self.number(value, f"setting {s.name}")
        try:
            self.settings[s.name] = coerce(s, raw)
        except FrothError as err:
            raise err.with_loc(self.loc(value)) from None

    def attrs(
        self, node_attrs: list, element: str, allowed: dict[str, str], eid: int | None = None
    ) -> dict:
        """Element attributes: name -> (value node or True, node). Unknown ones are errors in
        .froth files and listed as ignored in Surface Evolver files. A user attribute (`define
        KIND attribute NAME real` above) is read into ``user_values``."""
        out: dict[str, tuple[object, object]] = {}
        node_attrs = list(node_attrs)
        se_kind = {"face": "facet"}.get(element, element)
        while node_attrs:
            a = node_attrs.pop(0)
            kind = str(a.data)
            name_tok = a.children[0]
            name = str(name_tok).lower()
            user = (se_kind, str(name_tok))
            if kind == "other_attr" and eid is not None and user in self.user_attrs:
                if a.children[1] is None:
                    raise FrothError(
                        f"the {se_kind} attribute {name_tok} needs a value", self.loc(name_tok)
                    )
                values = self.user_values.setdefault(user, {})
                if eid in values:
                    raise FrothError(f"{name_tok} is given twice", self.loc(name_tok))
                values[eid] = self.number(a.children[1], f"{name_tok} of {element} {eid}")
                continue
            if name in SE_COLOR_ATTRS and kind == "other_attr" and a.children[1] is None:
                nxt = node_attrs[0] if node_attrs else None
                if nxt is not None and str(nxt.data) == "other_attr" and nxt.children[1] is None:
                    node_attrs.pop(0)  # `color red`: the colour is a word
            canonical = allowed.get(name)
            if canonical is None:
                if self.se and name not in ("tension", "density", "mass", "area", "volume"):
                    if (element, name) not in self.ignored_attrs:
                        self.ignored_attrs.add((element, name))
                        self.ignore(name_tok.line, f"{element} attribute {name} (ignored)")
                    continue
                ok = ", ".join(sorted(set(allowed))) or "none"
                raise FrothError(
                    f"unknown {element} attribute '{name_tok}' (allowed: {ok})",
                    self.loc(name_tok),
                )
            if canonical in out:
                raise FrothError(f"{canonical} is given twice", self.loc(name_tok))
            if kind == "flag":
                out[canonical] = (True, a)
            else:
                val = a.children[1] if len(a.children) > 1 else None
                if val is None:
                    raise FrothError(f"{name} needs a value", self.loc(name_tok))
                out[canonical] = (val, a)
        return out

    def element_id(self, tok: Token, element: str) -> int:
        v = int(tok)
        if v == 0:
            raise FrothError(f"{element} ids start at 1", self.loc(tok))
        return v

    def vertex(self, node: Tree) -> VertexSpec:
        id_tok, xn, yn, *attr_nodes = node.children
        loc = self.loc(id_tok)
        vid = self.element_id(id_tok, "vertex")
        x = self.number(xn, f"x of vertex {vid}")
        y = self.number(yn, f"y of vertex {vid}")
        attr_nodes, cons = self.constraint_attrs(attr_nodes, "vertex", vid)
        a = self.attrs(attr_nodes, "vertex", {"fixed": "fixed"}, vid)
        return VertexSpec(vid, x, y, fixed="fixed" in a, loc=loc, constraints=cons)

    def constraint_attrs(self, attr_nodes: list, element: str, eid: int) -> tuple[list, tuple]:
        """The attributes other than ``constraint N [M]``, and the constraint ids named."""
        rest, ids = [], []
        for a in attr_nodes:
            if isinstance(a, Tree) and str(a.data) == "constraint_attr":
                for tok in a.children[1:]:
                    c = int(tok)
                    if not any(spec[0] == c for spec in self.constraint_specs):
                        raise FrothError(
                            f"{element} {eid}: there is no constraint {c}", self.loc(tok)
                        )
                    ids.append(c)
            else:
                rest.append(a)
        return rest, tuple(ids)

    def edge(self, node: Tree) -> EdgeSpec:
        id_tok, a_tok, b_tok, wrap_node, *attr_nodes = node.children
        eid = self.element_id(id_tok, "edge")
        wrap = (0, 0)
        if wrap_node is not None:
            wrap = tuple(self.wrap_part(w) for w in wrap_node.children)
        allowed = {"tension": "tension", "density": "tension", "mass": "mass", "surfactant": "mass"}
        if self.froth_edge_declared:
            allowed["froth_edge"] = "froth_edge"
        attr_nodes, cons = self.constraint_attrs(attr_nodes, "edge", eid)
        a = self.attrs(attr_nodes, "edge", allowed, eid)
        if "froth_edge" in a:
            self.froth_edge_of[eid] = self.number(a["froth_edge"][0], f"froth_edge of edge {eid}")
        tension = self.number(a["tension"][0], f"tension of edge {eid}") if "tension" in a else 1.0
        mass = self.number(a["mass"][0], f"surfactant mass of edge {eid}") if "mass" in a else None
        return EdgeSpec(
            eid, int(a_tok), int(b_tok), wrap, tension, mass, loc=self.loc(id_tok), constraints=cons
        )

    def wrap_part(self, w: Tree) -> int:
        kind = str(w.data)
        if kind == "wrap_symbol":
            return {"*": 0, "+": 1, "-": -1}[str(w.children[0])]
        n = int(w.children[0])
        if n > MAX_WRAP:
            raise FrothError(
                f"a wrap of {n} periods is beyond any foam (at most {MAX_WRAP})", self.loc(w)
            )
        return -n if kind == "negative_int" else n

    def signed_ids(self, nodes: list) -> tuple[list[int], list]:
        ids, rest = [], []
        for n in nodes:
            if isinstance(n, Tree) and str(n.data) in ("signed_int", "negative_int"):
                v = int(n.children[0])
                if v == 0:
                    raise FrothError("edge ids start at 1; 0 is no edge", self.loc(n))
                ids.append(-v if str(n.data) == "negative_int" else v)
            else:
                rest.append(n)
        return ids, rest

    def face(self, node: Tree) -> FaceSpec:
        id_tok, *items = node.children
        fid = self.element_id(id_tok, "face")
        loop, attr_nodes = self.signed_ids(items)
        a = self.attrs(attr_nodes, "face", {"area": "area"}, fid)
        area = self.number(a["area"][0], f"area of face {fid}") if "area" in a else None
        return FaceSpec(fid, loop, area, loc=self.loc(id_tok))

    def body(self, node: Tree) -> tuple[int, int, float | None, SourceLoc]:
        id_tok, *items = node.children
        bid = self.element_id(id_tok, "body")
        face_ids, attr_nodes = self.signed_ids(items)
        loc = self.loc(id_tok)
        if not face_ids:  # SE keeps a body whose facets all vanished (a grain that shrank away)
            return bid, None, None, loc
        if len(face_ids) != 1:
            raise FrothError(
                f"body {bid} has {len(face_ids)} faces; a froth bubble is one face", loc
            )
        if face_ids[0] < 0:
            raise FrothError(f"body {bid} uses face {-face_ids[0]} reversed", loc)
        a = self.attrs(attr_nodes, "body", {"volume": "volume"}, bid)
        self.body_face[bid] = face_ids[0]
        volume = self.number(a["volume"][0], f"volume of body {bid}") if "volume" in a else None
        return bid, face_ids[0], volume, loc

    def E_hat(self) -> float | None:
        """The E_hat the foam will have: as this file sets it (a setting or a `// froth:`
        line), else the loader's (the session's value), else None (no check). The tensions
        on load are checked at it."""
        value = self.settings.get(REGISTRY["e_hat"].name, self.session_E_hat)
        return None if value is None else float(value)

    def apply_bodies(self, bodies: list, faces: list[FaceSpec]) -> None:
        by_id = {f.id: f for f in faces}
        seen: dict[int, int] = {}
        used: dict[int, int] = {}
        empty = []
        for bid, fid, volume, loc in bodies:
            if bid in seen:
                raise FrothError(f"duplicate body id {bid}", loc)
            seen[bid] = fid
            if fid is None:
                empty.append((bid, loc))
                continue
            if fid not in by_id:
                raise FrothError(f"body {bid} uses undefined face {fid}", loc)
            if fid in used:
                raise FrothError(f"body {bid} uses face {fid}, already body {used[fid]}", loc)
            used[fid] = bid
            if volume is not None:
                face = by_id[fid]
                if face.area is not None:
                    raise FrothError(
                        f"body {bid} sets the area of face {fid}, which already has `area`", loc
                    )
                face.area = volume
        if empty:
            ids = ", ".join(str(b) for b, _ in empty)
            self.ignore(
                empty[0][1].line,
                f"{'bodies' if len(empty) > 1 else 'body'} {ids} "
                f"{'have' if len(empty) > 1 else 'has'} no face (grains that vanished in "
                "Surface Evolver): dropped",
            )
