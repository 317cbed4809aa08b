"""The Session's outputs: the record CSV (``record``), the trajectory (``record_positions``),
pictures (``plot``), movies (``movie``), and in a notebook the foam as a picture
(``_repr_png_``) and the series as a DataFrame (``dataframe``).

A mixin of ``froth.interp.session.Session`` (which it does not import, so the two modules
make no cycle): it uses the session's output bookkeeping (``check_output``, ``_claim``,
``_own``: one file, one kind of output, froth.interp.outputs), ``at_once`` (a signal stops a
drawing between frames, the old file kept), ``recorder``, ``positions``, ``need_foam``,
``settings``, ``series`` and ``series_by_kind``.
"""

from __future__ import annotations

import os

import numpy as np

from froth import fileio
from froth.errors import FrothError, FrothInterrupted
from froth.interp import outputs, wall_columns
from froth.mesh import geometry
from froth.trajectory import TrajectoryWriter, load_trajectory, require_pandas


class SessionOutputs:
    """Session methods that write the user's files or show the foam (see the module)."""

    def record(self, path: str | os.PathLike | None, append: bool = False, columns=()) -> list[str]:
        """Stream the recorded rows to a CSV at ``path``; None stops. A new CSV replaces an
        existing file when its first row is written; ``append`` continues an existing CSV
        with the same columns. ``columns``: wall columns after the contract's, each
        (constraint id, fx | fy | torque) (froth.interp.wall_columns). Returns the notes of
        the opening (``note: ...``, e.g. a partial last row that an append removed);
        nothing is written to the streams."""
        self.wall_columns = None
        if path is None:
            self.recorder.close()
            return []
        self.check_output(path, "a record CSV")
        names = [wall_columns.column_name(cid, kind) for cid, kind in columns]
        if columns:
            cons = self.need_foam().constraints
            have = [k.id for k in cons.items] if cons is not None else []
            for cid, _ in columns:
                if cid not in have:
                    raise FrothError(
                        f"the foam has no constraint {cid} to record the force on",
                        hint=f"its constraints: {', '.join(map(str, have)) or 'none'}",
                    )
            index = [(cons.index(cid), wall_columns.KIND[kind]) for cid, kind in columns]
            self.wall_columns = wall_columns.WallColumns(index, names, self.settings)
        key = self._claim(path, "record")
        again = None if append else self._outputs.get(key)
        sampler = self.wall_columns
        self.recorder.open(
            path, append=append, extra=names, extra_at=sampler.values_at if sampler else None
        )
        self._own(key, "record", path)
        notes = [f"note: {note}" for note in self.recorder.notes]
        if again is not None:  # this run recorded to the file before: its rows go
            where = self.interpreter.command_loc()
            loc = where[1] if where is not None else None
            notes.append(outputs.restarted(os.fspath(path), again, loc))
        return notes

    def _frames(self):
        """What a run stops its kernel calls for: the trajectory's frames and the record's
        wall columns' samples (froth.interp.wall_columns)."""
        sampler = getattr(self, "wall_columns", None)
        if sampler is None or not self.recorder.active:
            return self.positions
        if self.foam is not None and self.foam.time < sampler.next_time:
            sampler.rewind(float(self.foam.time))
        if sampler.next_time == -float("inf") and self.foam is not None:
            sampler.write(self.foam)  # (the run's first row is the foam now)
        return wall_columns.Frames(self.positions, sampler)

    def record_positions(self, path: str | os.PathLike | None, every: float | None = None) -> None:
        """Stream the foam itself to a trajectory file at ``path`` every ``every`` of
        simulated time (None: the CSV's row spacing, and every equilibrium); None stops.
        froth.trajectory has the format; ``froth.load_trajectory`` reads it back."""
        key = self._claim(path, "trajectory") if path is not None else None
        if self.positions is not None:
            self.positions.close()
            self.positions = None
        if path is None:
            return
        self.check_output(path, "a trajectory")
        self.positions = TrajectoryWriter(path, every, self.settings)
        self._own(key, "trajectory", path)

    def movie(
        self,
        path: str | os.PathLike,
        source: str | os.PathLike | None = None,
        fps: float | None = None,
    ) -> dict:
        """Render a trajectory (``source``, or the one being recorded) to a .gif or .mp4."""
        from froth import plot  # matplotlib: loaded when a picture is made

        path = os.fspath(path)
        plot.movie_format(path)
        if source is None:
            if self.positions is None:
                raise FrothError(
                    "movie needs a trajectory: none is being recorded",
                    hint='record one first (`record positions "run.traj"`), or name one: '
                    'movie "out.gif" from "run.traj"',
                )
            source = self.positions.path
            if self.positions.frames == 0:
                raise FrothError(f"movie: no frame has been recorded to {source} yet")
        self.check_output(path, "a movie")
        if fileio.file_id(path) is not None and fileio.file_id(path) == fileio.file_id(source):
            raise FrothError(f"refusing to write the movie over its trajectory {source}")
        key = self._claim(path, "movie")
        with self.at_once():
            traj = load_trajectory(source)
        # a signal stops it between frames (polled there, not raised inside matplotlib,
        # whose C++ converters turn an exception raised mid-call into their own ValueError);
        # the old file stays
        shown = plot.movie(traj, path, fps=fps, between=self._stop_between_frames)
        self._own(key, "movie", path)
        result = {"command": "movie", "path": path, "frames": shown, "source": os.fspath(source)}
        if traj.note:  # (a torn last frame, dropped): for the caller to show
            result["notes"] = [f"note: {traj.note}"]
        return result

    def _stop_between_frames(self) -> None:
        """A movie's stop check before each frame: a signal caught since (Ctrl-C, SIGTERM)
        stops it there."""
        if self.interrupt.is_set():
            self.interrupt.clear()
            raise FrothInterrupted("interrupted")

    def plot(self, path: str | os.PathLike, kind: str = "foam") -> str:
        """Draw the foam (kind "foam"), the last stress-strain series ("stress") or the
        last oscillation's Lissajous loop ("lissajous") to an image file."""
        from froth import plot  # matplotlib: loaded when a picture is made

        path = os.fspath(path)
        kind = kind.lower()
        if kind not in ("foam", "stress", "lissajous"):
            raise FrothError(f"plot draws foam, stress or lissajous, not '{kind}'")
        plot.image_format(path)
        self.check_output(path, "a picture")
        key = self._claim(path, "plot")
        with self.at_once():  # a signal stops the drawing; the old file stays (atomic)
            self._draw(path, kind)
        self._own(key, "plot", path)
        return path

    def _draw(self, path: str, kind: str) -> None:
        from froth import plot  # matplotlib: loaded when a picture is made

        if kind == "foam":
            foam = self.need_foam()
            tension = geometry.seg_tensions(foam, float(self.settings.E_hat))
            plot.plot_foam(foam, path, tension=tension)
        elif kind == "stress":
            s = self.series_by_kind.get("shear") or self.series_by_kind.get("oscillate")
            if s is None or len(s["t"]) == 0:
                raise FrothError("plot stress needs a recorded shear or oscillation")
            plot.plot_stress_strain(s["strain"], s["sxy"], s["sxy_uniform"], path=path)
        else:  # lissajous
            s = self.series_by_kind.get("oscillate")
            if s is None or len(s["t"]) == 0:
                raise FrothError("plot lissajous needs a recorded oscillation")
            plot.plot_lissajous(s["strain"], s["sxy"], path=path)

    # ---------------------------------------------------------------- notebooks
    def _repr_png_(self) -> bytes | None:
        """In Jupyter: the foam as a picture, films coloured by their tension at the
        session's E_hat (froth.plot.foam_png); None (the text repr) without a foam."""
        if self.foam is None:
            return None
        from froth.plot import foam_png  # matplotlib: loaded when a picture is asked for

        tension = geometry.seg_tensions(self.foam, float(self.settings.E_hat))
        return foam_png(self.foam, tension=tension)

    def dataframe(self, kind: str | None = None):
        """The recorded series as a pandas DataFrame, one column a record column (t,
        strain, sxy, ...: froth.record.COLUMNS): the last protocol's (``kind`` None, as
        ``series``) or the last relax, shear or oscillate's. Needs pandas (``pip install
        "froth[notebook]"``)."""
        pd = require_pandas("Session.dataframe()")
        if kind is None:
            series = self.series
        elif kind in ("relax", "shear", "oscillate"):
            series = self.series_by_kind.get(kind)
            if series is None:
                raise FrothError(f"there is no {kind} series yet", hint=f"run a {kind} first")
        else:
            raise FrothError(f"a series is of relax, shear or oscillate, not '{kind}'")
        return pd.DataFrame({k: np.asarray(v) for k, v in series.items()})
