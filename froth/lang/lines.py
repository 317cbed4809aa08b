"""The size of input text, measured before anything is built from it (docs/limits.md).

``long_line`` finds a line longer than a limit in one pass of the regular-expression engine,
without splitting the text (a 150 MB comment line is found after reading 10,001 of its
characters, not after copying it); ``count_tokens`` counts the words, numbers, strings and
symbols a script's parser would see, as ``re.subn`` does, without building a token; both are
C loops over the text, about 10 ms per megabyte.
"""

from __future__ import annotations

import re
from functools import cache

# what a script's lexer takes one step for: a comment (one, however long), a string, a word
# or a number (with an exponent), an end of line, any other single symbol. An
# approximation from above of the parser's tokens (`1.5e-3` is one either way; `..` is two
# here), which is what a limit needs.
_TOKEN = re.compile(
    r"//[^\n]*|/\*.*?\*/|\"[^\"\n]*\"|'[^'\n]*'|(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
    r"|[A-Za-z_0-9.]+|\n|[^\s]",
    re.S,
)
_CHUNK = 1 << 16  # characters counted at once, cut at an end of line


@cache
def _longer_than(limit: int) -> re.Pattern:
    return re.compile(r"(?m)^[^\n]{" + str(limit + 1) + "}")


def long_line(text: str, limit: int) -> int | None:
    """The 1-based number of the first line of ``text`` longer than ``limit`` characters (its
    end of line not counted), or None."""
    if len(text) <= limit:
        return None
    m = _longer_than(limit).search(text)
    if m is None:
        return None
    return text.count("\n", 0, m.start()) + 1


def preview(line: str, width: int = 60) -> str:
    """The start of a line for a message: a long line is cut, with `...`."""
    return line if len(line) <= width else line[:width] + " ..."


def line_text(text: str, number: int, width: int = 60) -> str:
    """The start of line ``number`` (1-based) of ``text`` for a message, without copying the
    whole line."""
    start = 0
    for _ in range(number - 1):
        start = text.find("\n", start) + 1
        if start == 0:
            return ""
    end = text.find("\n", start, start + width + 1)
    cut = text[start : start + width + 1] if end < 0 else text[start:end]
    return preview(cut.rstrip("\r"), width)


def count_tokens(text: str, limit: int | None = None) -> tuple[int, int | None]:
    """(tokens of ``text``, the 1-based line on which the count first passes ``limit``, or None
    if it never does). Counted a chunk of lines at a time (a block comment across a chunk's
    end counts as two or more tokens: an approximation from above)."""
    total, start, n = 0, 0, len(text)
    line = 1
    while start < n:
        end = text.find("\n", min(start + _CHUNK, n))
        end = n if end < 0 else end + 1
        chunk = text[start:end]
        k = _TOKEN.subn("", chunk)[1]
        if limit is not None and total + k > limit:
            for piece in chunk.splitlines(keepends=True):  # the line that passes it
                total += _TOKEN.subn("", piece)[1]
                if total > limit:
                    return total, line
                line += 1
            return total, line  # (a block comment across lines: over by the chunk's count)
        total += k
        line += chunk.count("\n")
        start = end
    return total, None
