"""One file, one output: the kinds of output a run writes and the refusal of a second kind.

A run (one `froth run`, one REPL session, one ``Session``) gives each file it writes to the
first kind of output aimed at it: a record CSV, a trajectory (`record positions`), a
checkpoint, a dump, a picture (`plot`) or a movie. Another output of the same kind may
replace it (a dump in a loop, a record restarted, a checkpoint taken again); an output of
another kind is refused before it writes anything, naming the first and the command that
made it (the streams would otherwise destroy each other: `record "r.csv"` with
`checkpoint "r.csv" every T` left no checkpoint). ``Session._claim`` applies it when a
script runs; ``froth.interp.static`` when `froth check` reads one (docs/limits.md).
"""

from __future__ import annotations

import os

from froth.errors import FrothError

# each kind of output, as the messages name it
OUTPUTS = {
    "record": "a record CSV",
    "trajectory": "a trajectory",
    "checkpoint": "a checkpoint",
    "dump": "a dump",
    "plot": "a picture",
    "movie": "a movie",
}
THE = {kind: "the " + what.split(" ", 1)[1] for kind, what in OUTPUTS.items()}


def owner(kind: str, shown: str, by: str, at: list | None) -> dict:
    """What a run remembers of the first output to a file: its kind, the name it was given,
    the command (``by``) and where that was (``[file, line, column]`` or None)."""
    return {"kind": kind, "shown": shown, "by": by, "at": None if at is None else list(at[:3])}


def refusal(kind: str, path: str | os.PathLike, first: dict) -> FrothError:
    """The error for ``kind`` of output to ``path``, a file ``first`` (an ``owner``) has."""
    shown = os.fspath(path)
    at = f" at {first['at'][0]}:{first['at'][1]}:{first['at'][2]}" if first.get("at") else ""
    also = "" if first["shown"] == shown else f" (as {first['shown']})"
    return FrothError(
        f"refusing to write {OUTPUTS[kind]} to {shown}: this run already writes "
        f"{THE[first['kind']]} there{also}, by `{first['by']}`{at}; two outputs cannot share "
        "one file",
        hint="give each output its own file name",
    )


def restarted(path: str, first: dict, loc=None) -> str:
    """The note for a second ``record "f.csv"`` (not ``append``) to a file this run's record
    (``first``, an ``owner``) wrote: it starts the file again, replacing the rows recorded
    there; ``loc``: where the second record is, when known before the run."""
    since = first.get("at")
    since = f" by the record at {since[0]}:{since[1]}:{since[2]}" if since else ""
    here = f"{loc.file}:{loc.line}:{loc.column}: " if loc is not None else ""
    return (
        f'note: {here}`record "{path}"` starts {path} again: the rows recorded there'
        f'{since} are replaced when its first row is written (`record append "{path}"` '
        "keeps them)"
    )
