"""Writing the user's files safely: one helper for every output froth writes.

Every output (``dump``, ``plot``, ``record``, the sweep CSV) goes to a temporary file in the
target's own folder and is renamed over the target only when complete, so a crash, a kill or
a full disk never leaves half a file where a whole one was. The rename keeps what the user
expects of the name:

- an existing target keeps its mode (a 0644 file stays 0644); a new file follows the umask;
- a symlink is written through: its target file is replaced, the link stays a link;
- a target that is not a regular file (``/dev/stdout``, ``/dev/full``, a FIFO) is written
  directly, since nothing can be renamed over it.

Temporaries are named ``.tmp-PID-XXXXXXXX-NAME``; one left by a killed run (its process is
gone) is removed the next time froth writes into that folder (as are, once an hour old, the
``.tmp-XXXXXXXX.froth`` and ``.NAME.XXXXXXXX.tmp`` temporaries of earlier froth versions). Every failure is a
``FrothError`` naming the file (``cannot write out.csv: No space left on device``).

``LineStream`` is the streaming variant for CSVs written row by row: rows are whole lines,
the target is replaced only when the first row is complete (an existing file is kept until
then), and a failed write truncates back to the last whole row.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import stat
import time
from collections.abc import Iterator

from froth.errors import FrothError

TMP_PREFIX = ".tmp-"
_TMP_NAME = re.compile(r"\.tmp-(\d+)-[0-9a-f]{8}-")
# temporaries of froth before fileio (tempfile.mkstemp names, no pid): removed once old
_LEGACY = re.compile(r"(\.tmp-[a-z0-9_]{8}\.(froth|fe))|(\..+\.[a-z0-9_]{8}\.tmp)\Z")
LEGACY_AGE = 3600.0  # seconds


def _reason(err: OSError) -> str:
    if err.errno == errno.EPIPE:
        return "broken pipe (the reader went away)"
    return err.strerror or str(err)


def write_error(path: str | os.PathLike, err: OSError) -> FrothError:
    """The FrothError for a failed write to ``path``."""
    return FrothError(f"cannot write {os.fspath(path)}: {_reason(err)}")


def resolve(path: str | os.PathLike) -> str:
    """The file a write to ``path`` lands in: symlinks followed, ``~`` expanded."""
    name = os.fspath(path)
    if not name.strip():
        raise FrothError(f"an output needs a file name, not {name!r}")
    return os.path.realpath(os.path.expanduser(name))


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True
    return True


def clean_stale(directory: str | os.PathLike) -> list[str]:
    """Remove froth temporaries in ``directory`` whose process is gone; return their names."""
    removed = []
    try:
        names = os.listdir(directory)
    except OSError:
        return removed
    now = time.time()
    for name in names:
        m = _TMP_NAME.match(name)
        if m is None:
            if not _LEGACY.fullmatch(name):
                continue
            try:
                if now - os.stat(os.path.join(directory, name)).st_mtime < LEGACY_AGE:
                    continue
            except OSError:
                continue
        elif _pid_alive(int(m.group(1))):
            continue
        try:
            os.unlink(os.path.join(directory, name))
            removed.append(name)
        except OSError:
            pass
    return removed


def _tmp_name(target: str) -> str:
    directory, base = os.path.split(target)
    return os.path.join(directory, f"{TMP_PREFIX}{os.getpid()}-{secrets.token_hex(4)}-{base[:180]}")


def _existing(path: str, shown: str) -> os.stat_result | None:
    """stat of the target if it exists (a folder is an error), else None."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    except OSError as err:
        raise write_error(shown, err) from None
    if stat.S_ISDIR(st.st_mode):
        raise FrothError(f"cannot write {shown}: it is a folder")
    return st


def _folder(target: str, shown: str) -> str:
    directory = os.path.dirname(target) or "."
    if not os.path.isdir(directory):
        raise FrothError(f"cannot write {shown}: no folder {os.path.dirname(shown) or directory}")
    return directory


def check_folder(path: str | os.PathLike) -> None:
    """FrothError now if ``path`` could not be written for want of its folder (or for being
    a folder): for outputs that take long to make (a movie) before their first write."""
    shown = os.fspath(path)
    target = resolve(path)
    _existing(target, shown)
    _folder(target, shown)


def _create_tmp(target: str, st: os.stat_result | None, shown: str) -> tuple[int, str]:
    """A new temporary beside ``target``: (fd, path), once the folder is known to exist and
    the stale temporaries of killed runs in it are gone. Its mode (and, where allowed,
    owner) are the existing target's, else the umask's."""
    clean_stale(_folder(target, shown))
    tmp = _tmp_name(target)
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o666)
    except OSError as err:
        raise write_error(shown, err) from None
    if st is not None:
        with contextlib.suppress(OSError):
            if (st.st_uid, st.st_gid) != (os.geteuid(), os.getegid()):
                os.fchown(fd, st.st_uid, st.st_gid)  # root, or a group the user is in
        with contextlib.suppress(OSError):
            os.fchmod(fd, stat.S_IMODE(st.st_mode))
    return fd, tmp


def _fsync(fd: int) -> None:
    try:
        os.fsync(fd)
    except OSError as err:
        if err.errno not in (errno.EINVAL, errno.ENOTSUP, errno.EROFS):
            raise


@contextlib.contextmanager
def atomic_open(
    path: str | os.PathLike,
    binary: bool = False,
    encoding: str = "utf-8",
    newline: str | None = None,
) -> Iterator:
    """``with atomic_open("out.csv") as f: f.write(...)``: the file appears whole or not at all.

    Raises FrothError naming ``path`` when it cannot be written; an exception inside the
    block leaves any existing file as it was (and is re-raised)."""
    shown = os.fspath(path)
    target = resolve(path)
    st = _existing(target, shown)
    if st is not None and not stat.S_ISREG(st.st_mode):  # a device or a pipe: write in place
        try:
            fh = open(target, "wb" if binary else "w", encoding=None if binary else encoding)  # noqa: SIM115
        except OSError as err:
            raise write_error(shown, err) from None
        try:
            yield fh
            fh.flush()
        except OSError as err:
            raise write_error(shown, err) from None
        finally:
            with contextlib.suppress(OSError):
                fh.close()
        return
    fd, tmp = _create_tmp(target, st, shown)
    done = False
    try:
        if binary:
            fh = os.fdopen(fd, "wb")
        else:
            fh = os.fdopen(fd, "w", encoding=encoding, newline=newline)
        with fh:
            yield fh
            fh.flush()
            _fsync(fh.fileno())
        os.replace(tmp, target)
        done = True
    except OSError as err:
        raise write_error(shown, err) from None
    finally:
        if not done:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically (see ``atomic_open``)."""
    with atomic_open(path) as fh:
        fh.write(text)


def file_id(path: str | os.PathLike) -> tuple[int, int] | None:
    """(device, inode) of the file ``path`` names (symlinks followed), or None."""
    try:
        st = os.stat(os.path.expanduser(os.fspath(path)))
    except (OSError, ValueError):
        return None
    return (st.st_dev, st.st_ino)


# ------------------------------------------------------------------ streams of lines
class _WholeWrites:
    """What LineStream and FrameStream share: each write is whole (a loop of ``os.write``
    from one buffer; on failure the file is cut back to the end of the last whole write,
    the stream closed and a FrothError naming the file raised), and a temporary that
    replaces the target once the first whole row or record is in."""

    shown: str
    target: str
    _fd: int | None = None
    _tmp: str | None = None  # the temporary until the first row or record is in
    _good = 0  # offset after the last whole write
    _regular = True  # a regular file (one that can be cut back)

    def _write_bytes(self, data: bytes) -> None:
        fd = self._fd
        if fd is None:
            raise FrothError(f"cannot write {self.shown}: it is closed")
        try:
            view = memoryview(data)
            while view:
                n = os.write(fd, view)
                view = view[n:]
        except OSError as err:
            if self._regular:
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, self._good)
            self._abandon()
            raise write_error(self.shown, err) from None
        self._good += len(data)

    def _commit(self) -> None:
        """The first whole row or record is in: the temporary replaces the target."""
        if self._tmp is not None:
            try:
                os.replace(self._tmp, self.target)
            except OSError as err:
                self._abandon()
                raise write_error(self.shown, err) from None
            self._tmp = None

    def _abandon(self) -> None:
        fd, self._fd = self._fd, None
        if fd is not None:
            with contextlib.suppress(OSError):
                os.close(fd)
        if self._tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(self._tmp)
            self._tmp = None

    @property
    def closed(self) -> bool:
        return self._fd is None


class LineStream(_WholeWrites):
    """A text file written a whole line at a time (a CSV being recorded).

    ``LineStream(path, header)`` starts a new file: the header and the rows go to a
    temporary that replaces ``path`` when the first row is complete; ``close()`` before any
    row keeps an existing file untouched (and creates a header-only file if there was none).
    ``LineStream(path, header, append=True)`` continues an existing file whose first line is
    ``header`` (a missing file is started as above). ``write_line`` writes one line with a
    single system call; if it fails, the file is truncated back to its last whole line, the
    stream is closed and a FrothError naming the file is raised.
    """

    def __init__(self, path: str | os.PathLike, header: str, append: bool = False) -> None:
        self.shown = os.fspath(path)
        self.target = resolve(path)
        self.header = header.rstrip("\n")
        self.notes: list[str] = []
        self._fd: int | None = None
        self._tmp: str | None = None  # the temporary until the first row is in
        self._regular = True
        self._good = 0  # offset after the last whole line
        self.rows = 0
        st = _existing(self.target, self.shown)
        if st is not None and not stat.S_ISREG(st.st_mode):
            self._open_direct()
        elif append and st is not None:
            self._open_append()
        else:
            self._open_new(st)

    # ------------------------------------------------------------ opening
    def _open_direct(self) -> None:
        self._regular = False
        try:
            self._fd = os.open(self.target, os.O_WRONLY | os.O_CLOEXEC)
        except OSError as err:
            raise write_error(self.shown, err) from None
        self._write(self.header + "\n")

    def _open_new(self, st: os.stat_result | None) -> None:
        self._existed = st is not None
        self._fd, self._tmp = _create_tmp(self.target, st, self.shown)
        self._write(self.header + "\n")

    def _open_append(self) -> None:
        try:
            fd = os.open(self.target, os.O_RDWR | os.O_CLOEXEC)
        except OSError as err:
            raise write_error(self.shown, err) from None
        try:
            size = os.fstat(fd).st_size
            first = os.pread(fd, max(len(self.header) + 2, 4096), 0).split(b"\n", 1)[0]
            first = first.rstrip(b"\r").decode("utf-8", "replace")
            if size and first != self.header:
                raise FrothError(
                    f"cannot append to {self.shown}: its columns are {first[:200]!r}, not "
                    f"{self.header!r}",
                    hint="record to a new file, or move that one away",
                )
            if size == 0:
                self._fd, self._good = fd, 0
                self._write(self.header + "\n")
                return
            tail = os.pread(fd, 1, size - 1)
            if tail != b"\n":  # a row cut short by a kill: drop it
                back = min(size, 1 << 16)
                chunk = os.pread(fd, back, size - back)
                cut = chunk.rfind(b"\n")
                keep = size - back + cut + 1 if cut >= 0 else 0
                os.ftruncate(fd, keep)
                self.notes.append(
                    f"{self.shown} ended in a partial row ({size - keep} bytes); it was removed"
                )
                size = keep
            os.lseek(fd, size, os.SEEK_SET)
        except FrothError:
            os.close(fd)
            raise
        except OSError as err:
            os.close(fd)
            raise write_error(self.shown, err) from None
        self._fd, self._good = fd, size
        self._tmp = None

    # ------------------------------------------------------------ writing
    def _write(self, line: str) -> None:
        self._write_bytes(line.encode("utf-8"))

    def write_line(self, line: str) -> None:
        """Write one whole line (a newline is added if missing)."""
        self._write(line if line.endswith("\n") else line + "\n")
        self.rows += 1
        self._commit()  # the first row is in: the new file replaces the old

    def close(self) -> None:
        """Finish the file. Before any row: an existing file is kept as it was; a new name
        gets the header alone."""
        if self._fd is None:
            return
        if self._tmp is not None and not getattr(self, "_existed", False):
            try:
                os.replace(self._tmp, self.target)
                self._tmp = None
            except OSError:
                pass
        self._abandon()


# ------------------------------------------------------------------ an output's lock
@contextlib.contextmanager
def locked(path: str | os.PathLike, what: str = "another froth process") -> Iterator[None]:
    """Hold an exclusive lock on the output ``path`` (``fcntl.flock`` on a hidden
    ``.NAME.lock`` beside it, removed on release) or refuse at once with a FrothError naming
    the process that holds it: two writers of one file never interleave."""
    import fcntl  # POSIX only: froth still imports where there is none; only a lock needs it

    shown = os.fspath(path)
    target = resolve(path)
    directory, base = os.path.split(target)
    lock = os.path.join(directory or ".", f".{base}.lock")
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
        except OSError as err:
            raise FrothError(f"cannot lock {shown}: {_reason(err)}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            holder = ""
            with contextlib.suppress(OSError, ValueError):
                holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
            os.close(fd)
            if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                by = f" (pid {holder})" if holder.isdigit() else ""
                raise FrothError(
                    f"{what}{by} is writing {shown}; two cannot write one file",
                    hint="wait for it to finish, or choose another output file",
                ) from None
            raise FrothError(f"cannot lock {shown}: {_reason(err)}") from None
        try:  # the lock file may have been removed by its last holder meanwhile
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except OSError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(lock)
        os.close(fd)


# ------------------------------------------------------------------ streams of binary frames
class FrameStream(_WholeWrites):
    """A binary file written a whole record at a time (a trajectory being recorded).

    As ``LineStream``, for bytes: ``FrameStream(path, header)`` writes ``header`` to a
    temporary beside ``path`` that replaces it when the first record is complete (an
    existing file is kept until then; ``close()`` before any record leaves it as it was and
    creates nothing). ``write_record`` appends one record, a loop of ``os.write`` from one
    buffer; if it fails, the file is truncated back to the end of the last whole record,
    the stream is closed and a FrothError naming the file is raised. A kill during a write
    can leave only the last record torn: the format's reader must drop it (froth.trajectory
    checks a length and a checksum per record).
    """

    def __init__(self, path: str | os.PathLike, header: bytes) -> None:
        self.shown = os.fspath(path)
        self.target = resolve(path)
        self.records = 0
        self._fd: int | None = None
        self._tmp: str | None = None
        self._good = 0
        st = _existing(self.target, self.shown)
        if st is not None and not stat.S_ISREG(st.st_mode):
            raise FrothError(
                f"cannot write {self.shown}: not a regular file (a trajectory is read back by "
                "seeking, so it must be one)"
            )
        self._fd, self._tmp = _create_tmp(self.target, st, self.shown)
        self._write_bytes(header)

    @classmethod
    def reopen(cls, path: str | os.PathLike, size: int) -> FrameStream:
        """Go on appending records to ``path``, a file of ``size`` bytes in this stream's
        format (a resumed run's trajectory, cut back to where its checkpoint was taken)."""
        self = cls.__new__(cls)
        self.shown, self.target = os.fspath(path), resolve(path)
        self.records, self._tmp = 0, None
        try:
            self._fd = os.open(self.target, os.O_RDWR | os.O_CLOEXEC)
            found = os.fstat(self._fd).st_size
            if found != size:
                os.close(self._fd)
                raise FrothError(f"cannot append to {self.shown}: it is {found} bytes, not {size}")
            os.lseek(self._fd, size, os.SEEK_SET)
        except OSError as err:
            raise write_error(self.shown, err) from None
        self._good = size
        return self

    def write_record(self, data: bytes) -> None:
        """Append one whole record."""
        self._write_bytes(data)
        self.records += 1
        self._commit()  # the first record is in: the new file replaces the old

    def close(self) -> None:
        """Finish the file (flushed to disk); before any record, nothing is created."""
        if self._fd is not None and self._tmp is None:
            with contextlib.suppress(OSError):
                _fsync(self._fd)
        self._abandon()


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """``with atomic_path("out.mp4") as tmp: tool.write(tmp)``: for writers that need a file
    name (ffmpeg), not a handle. ``tmp`` is a temporary beside the target ending in the
    target's name (so its extension is the target's); it replaces the target when the block
    ends without an exception, and is removed otherwise."""
    shown = os.fspath(path)
    target = resolve(path)
    st = _existing(target, shown)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise FrothError(f"cannot write {shown}: not a regular file")
    fd, tmp = _create_tmp(target, st, shown)
    os.close(fd)
    done = False
    try:
        yield tmp
        try:
            os.replace(tmp, target)
        except OSError as err:
            raise write_error(shown, err) from None
        done = True
    finally:
        if not done:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
