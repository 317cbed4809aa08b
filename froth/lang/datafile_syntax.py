"""The datafile as text, before it is read: the limits and keyword tables, the parser
(grammar/datafile.lark), comments blanked out, sniffing (``is_datafile``, ``is_se_name``), lark's
failures matched to ``SYNTAX_EXAMPLES``, and the fast path's patterns for plain element lines.
froth.lang.datafile reads a file with them.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from functools import cache

from lark import Lark
from lark.exceptions import UnexpectedInput, UnexpectedToken

from froth.lang.expr import grammar_path, grammar_text
from froth.lang.script import parser as command_parser
from froth.settings import REGISTRY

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
    "boundary",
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


# ------------------------------------------------------------------ the parser


@cache
def datafile_parser() -> Lark:
    here = grammar_path("datafile.lark").parent
    return Lark(
        grammar_text("datafile.lark"),
        parser="lalr",
        maybe_placeholders=True,
        import_paths=[str(here)],  # positions come from tokens (see froth.lang.expr.tree_position)
    )


FIRST_WORD = re.compile(r"[ \t\f]*([A-Za-z_][A-Za-z_0-9]*)")
NUMERIC_ROW = re.compile(r"[ \t\f]*[-+]?(\d|\.\d)")  # a row of numbers (a matrix in the header)
FROTH_COMMENT = re.compile(r"[ \t\f]*//[ \t]*froth:(.*)$")
FROTH_PARAMETER = re.compile(
    r"[ \t\f]*parameter[ \t\f]+froth_(\w+)[ \t\f]*=[ \t\f]*(\S+)[ \t\f\r]*(?://.*)?$", re.I
)
# the settings a froth .fe dump names in its `// froth:` lines when they differ from the
# defaults (the ones a user sets most); said when a Surface Evolver dump has lost them
FROTH_DUMPED = ("E_hat", "mu_hat", "lambda", "D_m", "C_w", "pressure", "l_min", "l_max")
SE_SUFFIXES = (".fe", ".dmp")  # Surface Evolver datafiles and the dumps SE writes
COMMENT_PART = re.compile(r"//|/\*")


def blank_comments(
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
            if stop_at_read and first_word(line) == "read":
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
            m = COMMENT_PART.search(line, k)
            if m is None:
                break
            if m.group() == "//":
                chars[m.start() :] = " " * (len(chars) - m.start())
                break
            open_at = (i, m.start())
            k = m.start()
        clean = "".join(chars)
        out.append(clean)
        if stop_at_read and open_at is None and first_word(clean) == "read":
            return out, i, None
    return out, None, open_at


def is_se_name(name: str) -> bool:
    """True if a file name says Surface Evolver (``.fe``, or ``.dmp`` as SE's dumps)."""
    return str(name).lower().endswith(SE_SUFFIXES)


def first_word(line: str) -> str | None:
    m = FIRST_WORD.match(line)
    return m.group(1).lower() if m else None


def sniffed_lines(text: str) -> Iterator[str]:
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
            m = COMMENT_PART.search(text, k, e)
            stop = e if m is None else m.start()
            parts.append(text[k : min(stop, k + cap)])
            if m is None or m.group() == "//":
                break
            in_block, k = True, m.start()  # (as blank_comments: its `*/` may close it)
        yield " ".join(parts)
        p = e + 1


def is_datafile(text: str) -> bool:
    """True if the text is a datafile (its first word is a datafile keyword, a setting name
    followed by a value, or ``time``/``strain`` and a number), False if it is a command
    script. Only the text up to its first line with something besides comments is read."""
    for line in sniffed_lines(text):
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


def error_key(err: UnexpectedInput) -> tuple[int, str] | None:
    state = getattr(err, "state", None)
    if state is None:
        return None
    token = err.token.type if isinstance(err, UnexpectedToken) else "<character>"
    return state.position, token


@cache
def example_keys() -> dict[tuple[int, str], str]:
    """Parser state and unexpected token of each example in SYNTAX_EXAMPLES -> its message.

    Like lark's ``match_examples``, but on the top parser state only: lark compares whole
    stacks, so an error in the third section would not match an example in the first."""
    out: dict[tuple[int, str], str] = {}
    for label, examples in SYNTAX_EXAMPLES.items():
        for example in examples:
            try:
                datafile_parser().parse(example)
            except UnexpectedInput as err:
                key = error_key(err)
                if key is not None:
                    out.setdefault(key, label)
    return out


def example_label(err: UnexpectedInput) -> str | None:
    key = error_key(err)
    return example_keys().get(key) if key is not None else None


# ------------------------------------------------------------------ the fast path
# Element lines in their plainest form (whitespace-separated literal numbers, wraps and the
# attributes froth knows) are read by these patterns instead of lark: a 12,000-line file
# loads in a fraction of the time. They accept a subset of what datafile.lark accepts and
# give the same values (tests/test_se_files.py compares both, froth.lang.datafile.FAST off and on, on every
# form); any other line (an expression, an SE attribute, a continuation, an error) goes to
# the grammar.
NUM = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
FAST_VERTEX = re.compile(
    rf"[ \t\f]*(\d+)[ \t\f]+({NUM})[ \t\f]+({NUM})(?:[ \t\f]+(fixed))?[ \t\f\r]*", re.I
)
FAST_EDGE = re.compile(
    r"[ \t\f]*(\d+)[ \t\f]+(\d+)[ \t\f]+(\d+)"
    r"(?:[ \t\f]+([*+-])[ \t\f]+([*+-])(?![^ \t\f\r])|[ \t\f]+([-+]?\d+)[ \t\f]+([-+]?\d+))?"
    rf"((?:[ \t\f]+(?:tension|density|mass|surfactant|froth_edge)[ \t\f]+{NUM})*)[ \t\f\r]*",
    re.I,
)
FAST_ATTR = re.compile(rf"(tension|density|mass|surfactant|froth_edge)[ \t\f]+({NUM})", re.I)
FAST_FACE = re.compile(
    rf"[ \t\f]*(\d+)((?:[ \t\f]+[-+]?\d+)+)(?:[ \t\f]+area[ \t\f]+({NUM}))?[ \t\f\r]*", re.I
)
FAST_BODY = re.compile(
    rf"[ \t\f]*(\d+)[ \t\f]+(\+?\d+)(?:[ \t\f]+volume[ \t\f]+({NUM}))?[ \t\f\r]*", re.I
)
WRAP_SYMBOL = {"*": 0, "+": 1, "-": -1}
EDGE_KEYS = {
    "tension": "tension",
    "density": "tension",
    "mass": "mass",
    "surfactant": "mass",
    "froth_edge": "froth_edge",
}


class SlowLine(Exception):
    """An element line the fast patterns leave to the grammar, which reads it or says what is
    wrong with it."""


def fast_match(pattern: re.Pattern, line: str) -> re.Match:
    """The fast pattern's match of a whole element line whose id (group 1) is not 0, else
    SlowLine."""
    m = pattern.fullmatch(line)
    if m is None or int(m.group(1)) == 0:
        raise SlowLine
    return m


def fast_number(text: str | None) -> float | None:
    """A number of a fast-read line: None if the (optional) group is absent, the value if it
    is finite, else SlowLine."""
    if text is None:
        return None
    v = float(text)
    if not math.isfinite(v):
        raise SlowLine
    return v


# Surface Evolver commands froth has with the same meaning: kept from an SE file's read
# section when the statement is also froth syntax (`print total_energy`, `foreach edge e
# where e.length < 0.01 do { print e.id }`, `quit`); `froth run FILE.fe` runs them.
SE_KEPT = frozenset(("print", "foreach", "quit"))


def parses_as_commands(text: str) -> bool:
    """True if ``text`` is froth's command syntax (froth.lang.script's parser)."""
    try:
        command_parser().parse(text + "\n")
    except UnexpectedInput:
        return False
    return True
