"""Checkpoints: everything a run needs to go on exactly, in one file (``checkpoint "f"``).

A checkpoint file is a ``.froth`` dump of the foam (so ``load`` reads it as any dump) with
the exact state after it, in comment lines ``//@ ...`` that ``load`` ignores: one JSON
document, cut into lines of at most ``LINE`` characters, then ``//@end`` with its SHA-256.
Floats are written by ``repr`` (JSON's own), which reads back to the same bits; numpy
arrays keep their dtype, shape and order; sets, tuples and T1 events are tagged.

The state: the foam's arrays in their own order, the settings, the script's variables,
the results so far, the in-memory series, the record CSV's path, byte length, row count
and SHA-256, the checkpoint schedule, where in the script the run was (one frame per
block and loop: ``Interpreter.position``) and, for a checkpoint taken inside a relax,
shear or oscillate, the protocol's whole loop state (``froth.kernel.protocols.Run``).
``froth run SCRIPT --resume FILE`` (``Session.resume``) puts it all back.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import stat

import numpy as np

from froth import fileio
from froth.errors import FrothError
from froth.mesh import writers
from froth.mesh.constraints import Constraint, Constraints
from froth.mesh.foam import Foam, T1Event, T2Event

VERSION = 1
MARK = "//@"
LINE = 4000  # characters of JSON per comment line (a script line may have 10,000)
MAX_CHARS = 1_000_000_000  # a checkpoint is read whole (the limit on any file read as text)
HEADER = (
    "// froth checkpoint: resume with `froth run SCRIPT --resume FILE`; the lines below "
    "hold the exact state (do not edit)"
)


# ------------------------------------------------------------------ values to JSON and back
def encode(v: object) -> object:
    """A JSON-able form of ``v`` that ``decode`` turns back into an equal value, bit for bit."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, (int, float)) and not isinstance(v, np.generic):
        return v
    if isinstance(v, np.ndarray):
        return {"__t": "nd", "dtype": v.dtype.str, "shape": list(v.shape), "v": v.ravel().tolist()}
    if isinstance(v, np.generic):
        return {"__t": "np", "dtype": v.dtype.str, "v": v.item()}
    if isinstance(v, T1Event):
        return {
            "__t": "t1",
            "v": [
                encode(v.time),
                encode(v.strain),
                encode(v.film),
                encode(v.lost),
                encode(v.gained),
                encode(v.x),
                encode(v.y),
            ],
        }
    if isinstance(v, T2Event):
        fields = (v.time, v.strain, v.bubble, v.area, v.neighbours)
        return {"__t": "t2", "v": [encode(x) for x in fields]}
    if isinstance(v, Constraints):
        items = [
            [
                c.id,
                c.formula,
                encode(c.code),
                encode(c.val),
                c.vx,
                c.vy,
                c.slip,
                c.omega,
                c.sx,
                c.sy,
                c.t0,
                c.drag,
                c.energy,
                None if c.ecode is None else encode(c.ecode),
                None if c.evals is None else encode(c.evals),
            ]  # fmt: skip
            for c in v.items
        ]
        return {
            "__t": "walls",
            "v": [items, list(v.par_names), encode(v.par), encode(v.vertex_con),
                  encode(v.film_con)],
        }  # fmt: skip
    if isinstance(v, tuple):
        return {"__t": "tuple", "v": [encode(x) for x in v]}
    if isinstance(v, (set, frozenset)):
        items = sorted((encode(x) for x in v), key=repr)
        return {"__t": "set" if isinstance(v, set) else "frozenset", "v": items}
    if isinstance(v, list):
        return [encode(x) for x in v]
    if isinstance(v, dict):
        if all(isinstance(k, str) and k != "__t" for k in v):
            return {k: encode(x) for k, x in v.items()}
        return {"__t": "dict", "v": [[encode(k), encode(x)] for k, x in v.items()]}
    raise TypeError(f"cannot checkpoint a {type(v).__name__}")


def _energy(rest: list) -> tuple:
    """A constraint's energy (text, code, values) from a checkpoint's fields after its drag
    (none in older checkpoints)."""
    if not rest or not rest[0]:
        return ("", None, None)
    return (str(rest[0]), decode(rest[1]), decode(rest[2]))


def decode(v: object) -> object:
    if isinstance(v, list):
        return [decode(x) for x in v]
    if not isinstance(v, dict):
        return v
    tag = v.get("__t")
    if tag is None:
        return {k: decode(x) for k, x in v.items()}
    if tag == "nd":
        return np.array(v["v"], dtype=np.dtype(v["dtype"])).reshape(v["shape"])
    if tag == "np":
        return np.dtype(v["dtype"]).type(v["v"])
    if tag == "t1":
        return T1Event(*(decode(x) for x in v["v"]))
    if tag == "t2":
        return T2Event(*(decode(x) for x in v["v"]))
    if tag == "walls":
        items, names, par, vcon, fcon = v["v"]
        cons = [
            Constraint(
                int(i),
                str(f),
                decode(c),
                decode(x),
                float(vx),
                float(vy),
                bool(slip),
                float(rest[0]) if rest else 0.0,
                *(float(r) for r in rest[1:4]),
                None if len(rest) < 5 or rest[4] is None else float(rest[4]),
                *_energy(rest[5:]),
            )  # fmt: skip
            for i, f, c, x, vx, vy, slip, *rest in items  # (older checkpoints: no omega, drag)
        ]
        return Constraints(cons, list(names), decode(par), decode(vcon), decode(fcon))
    if tag == "tuple":
        return tuple(decode(x) for x in v["v"])
    if tag == "set":
        return {decode(x) for x in v["v"]}
    if tag == "frozenset":
        return frozenset(decode(x) for x in v["v"])
    if tag == "dict":
        return {decode(k): decode(x) for k, x in v["v"]}
    raise ValueError(f"unknown tag {tag!r}")


def encode_foam(foam: Foam | None) -> object:
    if foam is None:
        return None
    return {name: encode(getattr(foam, name)) for name in foam.__dataclass_fields__}


def decode_foam(data: object) -> Foam | None:
    if data is None:
        return None
    kw = {name: decode(x) for name, x in data.items()}
    kw["t1_log"] = list(kw["t1_log"])
    kw["t2_log"] = list(kw.get("t2_log", []))  # (checkpoints from before T2s have none)
    return Foam(**kw)


def script_hash(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ------------------------------------------------------------------ the file
def write(path: str, state: dict, foam: Foam | None, settings) -> None:
    """Write a checkpoint atomically (froth.fileio): the dump, then the state."""
    body = json.dumps(state, separators=(",", ":"), allow_nan=True)
    digest = hashlib.sha256(body.encode("utf-8")).hexdigest()
    parts = []
    if foam is not None and foam.n_segments:
        try:
            parts.append(writers.dumps_froth(foam, settings))
        except FrothError:
            parts.append("// (this foam cannot be written as a datafile; the state is below)")
    parts.append(HEADER)
    parts += [f"{MARK} {body[i : i + LINE]}" for i in range(0, len(body), LINE)]
    parts.append(f"{MARK}end {digest} {len(body)}")
    fileio.write_text(path, "\n".join(parts) + "\n")


def read(path: str) -> dict:
    """The state of a checkpoint file; a missing, foreign or damaged file is a FrothError.
    Anything but a regular file (a device such as /dev/zero, a FIFO, a folder) and a file
    larger than MAX_CHARS are refused from its stat, before it is opened (opening a FIFO
    would wait for a writer)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise FrothError(f"cannot resume: no such file: {path}") from None
    except OSError as err:
        raise FrothError(f"cannot resume: cannot read {path}: {err.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise FrothError(
            f"cannot resume: {path} is not a regular file (a device, a pipe or a folder)",
            hint='a checkpoint is a file written by `checkpoint "FILE"` in the script',
        )
    if st.st_size > MAX_CHARS:
        raise FrothError(f"cannot resume: {path} is larger than {MAX_CHARS} bytes")
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_CHARS + 1)
    except FileNotFoundError:
        raise FrothError(f"cannot resume: no such file: {path}") from None
    except OSError as err:
        raise FrothError(f"cannot resume: cannot read {path}: {err.strerror}") from None
    if len(data) > MAX_CHARS:
        raise FrothError(f"cannot resume: {path} is larger than {MAX_CHARS} bytes")
    text = data.decode("utf-8", "replace")
    pieces: list[str] = []
    end = None
    for line in text.splitlines():
        if line.startswith(MARK + "end "):
            end = line[len(MARK) + 4 :].split()
        elif line.startswith(MARK + " "):
            pieces.append(line[len(MARK) + 1 :])
    if not pieces and end is None:
        raise FrothError(
            f"cannot resume: {path} is not a froth checkpoint (no checkpoint section)",
            hint='a checkpoint is written by `checkpoint "FILE"` in the script',
        )
    body = "".join(pieces)
    digest = hashlib.sha256(body.encode("utf-8")).hexdigest()
    if end is None or len(end) != 2 or end[0] != digest or end[1] != str(len(body)):
        raise FrothError(
            f"cannot resume: the checkpoint {path} is damaged (its state section is cut short "
            "or was edited: the checksum does not match)"
        )
    try:
        state = json.loads(body)
    except ValueError as err:
        raise FrothError(f"cannot resume: the checkpoint {path} is damaged ({err})") from None
    if not isinstance(state, dict) or state.get("version") != VERSION:
        found = state.get("version") if isinstance(state, dict) else None
        raise FrothError(
            f"cannot resume: {path} is a checkpoint of version {found}, and this froth reads "
            f"version {VERSION}"
        )
    return state


# ------------------------------------------------------------------ the record CSV
def csv_prefix_hash(path: str, size: int) -> str | None:
    """SHA-256 of the first ``size`` bytes of ``path``, or None if it is shorter."""
    h = hashlib.sha256()
    left = size
    try:
        with open(path, "rb") as f:
            while left:
                chunk = f.read(min(left, 1 << 20))
                if not chunk:
                    return None
                h.update(chunk)
                left -= len(chunk)
    except OSError:
        return None
    return h.hexdigest()


def restore_csv(path: str, size: int, digest: str, checkpoint: str) -> None:
    """Cut a streamed output (the record CSV, a trajectory) back to its length at the
    checkpoint (what a killed run wrote after it goes), after checking that its first
    ``size`` bytes are the ones checkpointed."""
    found = csv_prefix_hash(path, size)
    if found != digest:
        raise FrothError(
            f"cannot resume from {checkpoint}: the output {path} is not the one the "
            "checkpoint was taken with (it is missing, shorter, or its contents differ)",
            hint="resume in the folder the run was started in, with its CSV as the run left it",
        )
    try:
        fd = os.open(path, os.O_RDWR | os.O_CLOEXEC)
        try:
            os.ftruncate(fd, size)
        finally:
            os.close(fd)
    except OSError as err:
        raise fileio.write_error(path, err) from None


def next_due(time: float, every: float) -> float:
    """The first multiple of ``every`` after ``time``."""
    return (math.floor(time / every) + 1.0) * every
