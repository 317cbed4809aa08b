"""The record's wall columns: ``record "f.csv" columns constraint[N].fx, constraint[N].fy,
constraint[N].torque`` appends the forces on walls (froth.mesh.geometry.wall_loads) to each
row of the CSV.

A row of the record is the state at its time t, and the kernels hand back rows only after
their steps, so a force read from the foam as a row arrives would be the foam of a later
time. ``WallColumns`` is therefore also a schedule of the runs (the protocols' ``frames``,
as ``record positions`` is): a run ends its kernel calls on each row's time, t0 + k spacing,
and the forces are sampled there, from the foam exactly at that time; a row takes the
sample of its own time (to 1e-9 of it), or the foam's own forces if it is the foam's time
(a run's last row). Stopping there costs a kernel call per row: only a record that asks for
wall columns pays it. The columns go to the CSV only; the in-memory series (for `modulus`
and `plot stress`) keeps the contract's columns.
"""

from __future__ import annotations

import math
import re

import numpy as np

from froth.kernel.protocols import gas_constants
from froth.mesh import geometry
from froth.settings import record_unit

COLUMN = re.compile(r"constraint\s*\[\s*(\d+)\s*\]\s*\.\s*(fx|fy|torque)", re.IGNORECASE)
KIND = {"fx": 0, "fy": 1, "torque": 2}


def parse(text: str) -> tuple[int, str]:
    """(constraint id, fx | fy | torque) of a column's text."""
    m = COLUMN.fullmatch(text.strip())
    return int(m.group(1)), m.group(2).lower()


def column_name(cid: int, kind: str) -> str:
    return f"constraint[{cid}].{kind}"


def wall_loads_now(foam, settings) -> np.ndarray:
    """(C, 3) the forces (fx, fy) and torques on the constraints of the foam as it is, with
    the gas pressures (walls refuse exact areas) and the outside at C_w / A_av, as
    ``constraint[N].fx`` reads them (froth.interp.elements)."""
    held = foam.target_area > 0.0
    p_out = float(settings.C_w) / float(np.mean(foam.target_area[held])) if np.any(held) else 0.0
    if foam.n_bubbles and np.any(held):
        pres = gas_constants(foam, settings) / geometry.bubble_areas(foam)
    else:
        pres = np.zeros(foam.n_bubbles)
    return geometry.wall_loads(
        foam, float(settings.E_hat), np.asarray(pres, float), p_out,
        lam=float(settings.get("lambda")), wall_drag=float(settings.wall_drag),
    )  # fmt: skip


class WallColumns:
    """The samples of the wall columns ``columns`` ([(index of the constraint, kind)]) on
    the record's schedule (``next_time``, ``write``, ``settled``: the protocols' frames)."""

    def __init__(self, columns: list[tuple[int, int]], names: list[str], settings) -> None:
        self.columns = columns
        self.names = names
        self.settings = settings
        self.spacing = float(settings.record_every) * record_unit(settings)
        self._t0: float | None = None
        self._k = 0
        self.next_time = -math.inf
        self._samples: list[tuple[float, list[float]]] = []
        self.foam = None

    def _values(self, foam) -> list[float]:
        loads = wall_loads_now(foam, self.settings)
        return [float(loads[i, k]) for i, k in self.columns]

    def _advance(self, t: float) -> None:
        if self._t0 is None or t < self._t0 + (self._k - 1) * self.spacing - 1e-12:
            self._t0, self._k = t, 0  # the first sample, or the clock went back
            self._samples = []
        tol = 1e-9 * max(1.0, abs(t))
        while self._t0 + self._k * self.spacing <= t + tol:
            self._k += 1
        self.next_time = self._t0 + self._k * self.spacing

    def write(self, foam) -> None:
        """A sample of the foam now (a due time of the schedule)."""
        self.foam = foam
        self._advance(float(foam.time))
        self._samples.append((float(foam.time), self._values(foam)))
        del self._samples[:-64]  # (the rows come within a kernel call of their sample)

    def settled(self, foam) -> None:
        self.foam = foam

    def rewind(self, time: float) -> None:
        """The foam's clock went back (a new foam): the schedule starts again."""
        self._t0, self._k, self.next_time, self._samples = None, 0, -math.inf, []

    def values_at(self, t: float) -> list[float]:
        """The columns of the row at time t: its sample, or the foam's if t is its time."""
        tol = 1e-9 * max(1.0, abs(t))
        if self.foam is not None and abs(float(self.foam.time) - t) <= tol:
            return self._values(self.foam)
        for ts, values in reversed(self._samples):
            if abs(ts - t) <= tol:
                return values
        return [math.nan] * len(self.columns)


class Frames:
    """The trajectory's frames and the wall columns' samples as one schedule for a run."""

    def __init__(self, *members) -> None:
        self.members = [m for m in members if m is not None]

    @property
    def next_time(self) -> float:
        return min(m.next_time for m in self.members)

    def write(self, foam) -> None:
        t = float(foam.time)
        for m in self.members:
            if t >= m.next_time - 1e-9 * max(1.0, abs(m.next_time)):
                m.write(foam)

    def settled(self, foam) -> None:
        for m in self.members:
            m.settled(foam)
