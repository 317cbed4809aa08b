"""Trajectories: the foam at regular simulated times, streamed to one crash-safe file.

``record positions "run.traj" every DT`` opens a ``TrajectoryWriter``; the protocols
(froth.kernel.protocols) end their kernel calls on its ``next_time`` and call ``write(foam)``
there, so every frame is the whole foam exactly at its time. ``load_trajectory(path)`` reads
the file back as a lazy ``Trajectory`` of Foams. docs/trajectories.md says why the format
is what it is.

The file (any name: the extension is not interpreted; little-endian throughout)::

    b"FROTHTRJ"  u32 version  u32 n  header: n bytes of JSON (format, version, every, ...)
    frame*       b"FRAM"  u32 crc32  u64 n  f8 time  f8 strain  payload: n bytes

Each frame's payload is an uncompressed ``.npz`` (``np.load(io.BytesIO(payload))``) of the
arrays in ``FOAM_ARRAYS`` (a Foam, field for field; ``periods`` only on a torus) and
``EXTRA_ARRAYS`` (per-segment tension and surfactant concentration, the T1 count), the
checksum covering time, strain and payload. Frames are only ever appended, each with one
buffer of ``os.write`` calls, so a kill at any moment can leave only the last frame torn;
the reader drops a last frame whose header, length or checksum is incomplete or wrong, and
finds every frame before it whole. Nothing is kept in memory between frames: a writer
holds one frame while writing it, a reader an offset, time and strain per frame.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import struct
import zlib
from collections.abc import Iterator

import numpy as np

from froth import fileio
from froth.errors import FrothError
from froth.mesh import geometry
from froth.mesh.foam import Foam
from froth.mesh.geometry import seg_lengths, seg_tensions
from froth.settings import record_unit

MAGIC = b"FROTHTRJ"
VERSION = 1
FRAME_MAGIC = b"FRAM"
_FILE_HEAD = struct.Struct("<8sII")  # magic, version, header length
_FRAME_HEAD = struct.Struct("<4sIQdd")  # magic, crc32, payload length, time, strain
MAX_HEADER = 1 << 20  # bytes of JSON a file header may have
FORMAT = "froth trajectory"

# the Foam fields every frame holds (all but the T1 log), and what else it carries
FOAM_ARRAYS = (
    "pos",
    "fixed",
    "is_vertex",
    "seg_a",
    "seg_b",
    "seg_wrap",
    "seg_mass",
    "film_start",
    "film_tension",
    "film_left",
    "film_right",
    "bubble_start",
    "bubble_film",
    "bubble_sign",
    "target_area",
)
EXTRA_ARRAYS = ("periods", "time", "strain", "seg_tension", "seg_surfactant", "t1", "E_hat")


def frame_arrays(foam: Foam, E_hat: float) -> dict[str, np.ndarray]:
    """The arrays of one frame of ``foam`` (tensions at Gibbs elasticity ``E_hat``)."""
    out = {name: np.asarray(getattr(foam, name)) for name in FOAM_ARRAYS}
    if foam.periods is not None:
        out["periods"] = np.asarray(foam.periods, dtype=float)
    lengths = seg_lengths(foam)
    with np.errstate(divide="ignore", invalid="ignore"):
        out["seg_surfactant"] = np.asarray(foam.seg_mass, dtype=float) / lengths
    out["seg_tension"] = seg_tensions(foam, float(E_hat))
    out["time"] = np.float64(foam.time)
    out["strain"] = np.float64(foam.strain)
    out["t1"] = np.int64(len(foam.t1_log))
    out["E_hat"] = np.float64(E_hat)
    return out


def encode_frame(arrays: dict[str, np.ndarray]) -> bytes:
    """One frame record: header, then the arrays as an uncompressed .npz."""
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    payload = buf.getvalue()
    t, e = float(arrays["time"]), float(arrays["strain"])
    stamp = struct.pack("<dd", t, e)
    crc = zlib.crc32(payload, zlib.crc32(stamp))
    return _FRAME_HEAD.pack(FRAME_MAGIC, crc, len(payload), t, e) + payload


def encode_header(meta: dict) -> bytes:
    text = json.dumps({"format": FORMAT, "version": VERSION, **meta}, sort_keys=True).encode()
    return _FILE_HEAD.pack(MAGIC, VERSION, len(text)) + text


# ------------------------------------------------------------------ writing
class TrajectoryWriter:
    """Frames of a foam to ``path`` at simulated times ``t0 + k every`` (``t0`` the time of
    the first frame: the start of the first run after opening).

    ``every`` None is the default spacing, ``settings.record_every x settings.dt_max`` (the
    spacing of the CSV's rows, 1e-3 by default: an auto dt_max counts as 1e-4), and then each equilibrium reached
    (``relax until``, a quasi-static ``shear S``) adds a frame too, as it adds a CSV row;
    with ``every`` given, frames are at the regular times only. ``settings`` is read when a
    frame is written (the tension uses the E_hat in force then)."""

    def __init__(self, path: str | os.PathLike, every: float | None, settings) -> None:
        if every is not None and not (math.isfinite(every) and every > 0):
            raise FrothError(f"record positions every DT needs a positive time, not {every}")
        self.path = os.fspath(path)
        self.settings = settings
        self.every = every
        self.spacing = (
            float(every)
            if every is not None
            else float(settings.record_every) * record_unit(settings)
        )
        meta = {"every": every, "spacing": self.spacing}
        header = encode_header(meta)
        self._stream = fileio.FrameStream(path, header)
        self._sha = hashlib.sha256(header)  # of the file's bytes so far (for a checkpoint)
        self._t0: float | None = None  # the time of the first frame of the schedule
        self._k = 0  # frames of the schedule written (the next is at t0 + k spacing)
        self.next_time = -math.inf
        self.frames = 0

    def _advance(self, t: float) -> None:
        if self._t0 is None or t < self._t0 + (self._k - 1) * self.spacing - 1e-12:
            self._t0, self._k = t, 0  # the first frame, or the clock went back (a new foam)
        tol = 1e-9 * max(1.0, abs(t))
        while self._t0 + self._k * self.spacing <= t + tol:
            self._k += 1
        self.next_time = self._t0 + self._k * self.spacing

    def _put(self, foam: Foam) -> None:
        arrays = frame_arrays(foam, float(self.settings.E_hat))
        record = encode_frame(arrays)
        try:
            self._stream.write_record(record)
        except FrothError:
            self.next_time = math.inf
            raise
        self._sha.update(record)
        self.frames += 1

    # ---------------------------------------------------------------- checkpoints
    def state(self) -> dict:
        """Where the writer is (froth.interp.checkpoint): its schedule, and the file's
        length, SHA-256 and whether it is in place yet (the first frame puts it there)."""
        return {
            "path": self.path,
            "every": self.every,
            "spacing": self.spacing,
            "t0": self._t0,
            "k": self._k,
            "next_time": self.next_time,
            "frames": self.frames,
            "size": self._stream._good,
            "sha256": self._sha.hexdigest(),
            "placed": self._stream._tmp is None,
        }

    @classmethod
    def reopen(cls, state: dict, settings) -> TrajectoryWriter:
        """A writer that goes on as the one whose ``state()`` this is: appending to its file
        (which must be as long as it was then: froth.interp.checkpoint cuts it back), or,
        with no frame written yet, starting the file again."""
        writer = cls(state["path"], state["every"], settings) if not state["placed"] else None
        if writer is None:
            writer = cls.__new__(cls)
            writer.path, writer.settings = state["path"], settings
            writer.every = state["every"]
            writer._stream = fileio.FrameStream.reopen(state["path"], state["size"])
            writer._sha = hashlib.sha256()
            with open(writer._stream.target, "rb") as f:
                writer._sha.update(f.read(state["size"]))
        writer.spacing = state["spacing"]
        writer._t0, writer._k = state["t0"], state["k"]
        writer.next_time, writer.frames = state["next_time"], state["frames"]
        writer._stream.records = state["frames"]
        return writer

    def write(self, foam: Foam) -> None:
        """A frame of the foam now (a due time of the schedule)."""
        self._put(foam)
        self._advance(float(foam.time))

    def settled(self, foam: Foam) -> None:
        """An equilibrium was reached: a frame in the default spacing (every row)."""
        if self.every is None:
            self._put(foam)
            if self._t0 is None:
                self._advance(float(foam.time))

    def rewind(self, time: float) -> None:
        """The foam's clock was set to ``time`` (a new foam): the schedule starts again."""
        if self._t0 is not None and time < self.next_time - self.spacing:
            self._t0, self._k, self.next_time = None, 0, -math.inf

    @property
    def active(self) -> bool:
        return not self._stream.closed

    def close(self) -> None:
        self._stream.close()
        self.next_time = math.inf


# ------------------------------------------------------------------ reading
class Trajectory:
    """A trajectory file read lazily: ``len(traj)``, ``traj[i]`` (a Foam; negative indices
    and slices, which give a Trajectory, work), iteration, ``traj.times``, ``traj.strains``.

    Opening reads the file's header and every frame's 32-byte header (their offsets, times
    and strains), and checks the last frame's checksum; a torn last frame (a kill while it
    was written) is dropped, with ``dropped`` its size in bytes and ``note`` saying so. A
    frame's arrays are read only when it is asked for, and its checksum checked then.
    ``arrays(i)`` gives all of a frame's arrays (``seg_tension``, ``seg_surfactant``, ``t1``
    beside the Foam's); ``tension(i)`` its per-segment tensions."""

    def __init__(self, path: str | os.PathLike, _from: Trajectory | None = None, _sel=None):
        if _from is not None:
            self.path, self.header = _from.path, _from.header
            self._offsets = _from._offsets[_sel]
            self._sizes = _from._sizes[_sel]
            self.times = _from.times[_sel]
            self.strains = _from.strains[_sel]
            self.dropped, self.note = _from.dropped, _from.note
            return
        self.path = os.fspath(path)
        self.dropped = 0
        self.note: str | None = None
        try:
            fh = open(self.path, "rb")  # noqa: SIM115 - closed below
        except OSError as err:
            raise FrothError(f"cannot read {self.path}: {err.strerror or err}") from None
        with fh:
            self._scan(fh)

    def _scan(self, fh) -> None:
        size = os.fstat(fh.fileno()).st_size
        head = fh.read(_FILE_HEAD.size)
        if len(head) < _FILE_HEAD.size or head[:8] != MAGIC:
            raise FrothError(
                f"{self.path} is not a froth trajectory (it does not start with {MAGIC!r})",
                hint='write one with `record positions "FILE"`',
            )
        _, version, n = _FILE_HEAD.unpack(head)
        if version != VERSION:
            raise FrothError(f"{self.path}: trajectory version {version}; this froth reads 1")
        if n > MAX_HEADER:
            raise FrothError(f"{self.path}: a trajectory header of {n} bytes is not froth's")
        try:
            self.header = json.loads(fh.read(n).decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            raise FrothError(f"{self.path}: its trajectory header is not JSON") from None
        offsets, sizes, times, strains = [], [], [], []
        pos = _FILE_HEAD.size + n
        while pos < size:
            fh.seek(pos)
            h = fh.read(_FRAME_HEAD.size)
            if len(h) < _FRAME_HEAD.size:
                break
            magic, _crc, length, t, e = _FRAME_HEAD.unpack(h)
            if magic != FRAME_MAGIC or pos + _FRAME_HEAD.size + length > size:
                break
            offsets.append(pos)
            sizes.append(length)
            times.append(t)
            strains.append(e)
            pos += _FRAME_HEAD.size + length
        self._offsets = np.array(offsets, dtype=np.int64)
        self._sizes = np.array(sizes, dtype=np.int64)
        self.times = np.array(times, dtype=float)
        self.strains = np.array(strains, dtype=float)
        if len(offsets):  # the last frame whole? (a torn one can have a plausible length)
            try:
                self._payload(fh, len(offsets) - 1)
            except FrothError:
                pos = int(self._offsets[-1])
                self._offsets, self._sizes = self._offsets[:-1], self._sizes[:-1]
                self.times, self.strains = self.times[:-1], self.strains[:-1]
        if pos < size:
            self.dropped = size - pos
            self.note = (
                f"{self.path} ends in a partial frame ({self.dropped} bytes, a run stopped "
                f"while writing it); its {len(self)} whole frames are read"
            )

    # ------------------------------------------------------------ frames
    def _payload(self, fh, i: int) -> bytes:
        off, n = int(self._offsets[i]), int(self._sizes[i])
        fh.seek(off)
        h = fh.read(_FRAME_HEAD.size)
        payload = fh.read(n)
        _, crc, _, t, e = _FRAME_HEAD.unpack(h)
        if len(payload) != n or zlib.crc32(payload, zlib.crc32(struct.pack("<dd", t, e))) != crc:
            raise FrothError(f"{self.path}: frame {i} is corrupt (its checksum does not match)")
        return payload

    def _index(self, i) -> int:
        n = len(self)
        i = int(i)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError(f"frame {i} of a trajectory of {n} frames")
        return i

    def arrays(self, i: int) -> dict[str, np.ndarray]:
        """Every array of frame ``i`` (see ``FOAM_ARRAYS``, ``EXTRA_ARRAYS``)."""
        i = self._index(i)
        try:
            with open(self.path, "rb") as fh:
                payload = self._payload(fh, i)
        except OSError as err:
            raise FrothError(f"cannot read {self.path}: {err.strerror or err}") from None
        with np.load(io.BytesIO(payload), allow_pickle=False) as z:
            return {k: z[k] for k in z.files}

    def tension(self, i: int) -> np.ndarray:
        """(S,) the segment tensions of frame ``i``."""
        return self.arrays(i)["seg_tension"]

    def foam(self, i: int) -> Foam:
        return _foam_of(self.arrays(i))

    def __len__(self) -> int:
        return len(self._offsets)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return Trajectory(self.path, _from=self, _sel=i)
        return self.foam(i)

    def __iter__(self) -> Iterator[Foam]:
        for i in range(len(self)):
            yield self.foam(i)

    def __repr__(self) -> str:
        span = f", t = {self.times[0]:.6g} .. {self.times[-1]:.6g}" if len(self) else ""
        return f"<Trajectory {self.path!r}: {len(self)} frames{span}>"

    def dataframe(self, stress: bool = True):
        """The frames as a pandas DataFrame, one row a frame: ``frame``, ``time``,
        ``strain`` and (``stress``, reading every frame once, one in memory at a time)
        ``sxx``, ``syy``, ``sxy``, ``sxy_uniform``, ``gamma_av`` (Eq. 7, as ``stress``
        gives them), ``energy``, ``t1``, ``bubbles``. Needs pandas (``pip install
        "froth[notebook]"``)."""
        pd = require_pandas("Trajectory.dataframe()")
        data = {"frame": np.arange(len(self)), "time": self.times, "strain": self.strains}
        if stress:
            rows = []
            for i in range(len(self)):
                a = self.arrays(i)
                foam = _foam_of(a)
                e_hat = float(a["E_hat"])
                row = geometry.stress(foam, e_hat)
                row["energy"] = geometry.energy(foam, e_hat)
                row["t1"] = int(a["t1"])
                row["bubbles"] = foam.n_bubbles
                rows.append(row)
            for key in ("sxx", "syy", "sxy", "sxy_uniform", "gamma_av", "energy", "t1"):
                data[key] = np.array([r[key] for r in rows])
            data["bubbles"] = np.array([r["bubbles"] for r in rows], dtype=int)
        return pd.DataFrame(data)


def _foam_of(a: dict) -> Foam:
    """The Foam of a frame's arrays."""
    kw = {name: a[name] for name in FOAM_ARRAYS}
    return Foam(
        **kw,
        periods=a["periods"] if "periods" in a else None,
        time=float(a["time"]),
        strain=float(a["strain"]),
    )


def require_pandas(what: str):
    """The pandas module, or a FrothError naming the extra that brings it."""
    try:
        import pandas  # the optional extra `notebook`
    except ImportError:
        raise FrothError(
            f"{what} needs pandas, which is not installed",
            hint='pip install "froth[notebook]" (or pip install pandas)',
        ) from None
    return pandas


def load_trajectory(path: str | os.PathLike) -> Trajectory:
    """The frames of a trajectory file written by ``record positions`` (lazily)."""
    return Trajectory(path)
