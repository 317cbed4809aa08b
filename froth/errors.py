"""One root exception for everything a user can get wrong, with a caret under the place."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SourceLoc:
    """Where something came from: file name, 1-based line and column, and the line's text."""

    file: str = "<input>"
    line: int = 0
    column: int = 0
    text: str | None = None

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class FrothError(Exception):
    """A user-facing error. ``str(err)`` is the full message: ``file:line:col: message``,
    then the offending line and a caret under the column when known."""

    def __init__(self, message: str, loc: SourceLoc | None = None, hint: str | None = None):
        super().__init__(message)
        self.message = message
        self.loc = loc
        self.hint = hint

    def with_loc(self, loc: SourceLoc | None) -> FrothError:
        """Attach a location if the error has none yet (returns self)."""
        if self.loc is None and loc is not None:
            self.loc = loc
        return self

    def __str__(self) -> str:
        head = f"{self.loc}: {self.message}" if self.loc is not None else self.message
        lines = [head]
        if self.loc is not None and self.loc.text is not None:
            text = self.loc.text.rstrip("\n")
            lines.append("    " + text)
            lines.append("    " + " " * max(self.loc.column - 1, 0) + "^")
        if self.hint:
            lines.append(f"hint: {self.hint}")
        return "\n".join(lines)


class FrothInterrupted(FrothError):
    """Ctrl-C at a safe point: the foam is intact (the last step completed)."""


class StabilityError(FrothError):
    """A run stopped because the step would be (or became) unstable. ``foam`` is the last good
    state when the run had started (the Session writes it to a rescue dump), else None."""

    def __init__(self, message: str, loc=None, hint: str | None = None, foam=None):
        super().__init__(message, loc, hint)
        self.foam = foam
