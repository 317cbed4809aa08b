"""Files other tools open: the foam as a VTK unstructured grid (ParaView), a trajectory as
HDF5.

``write_vtk(foam, path, E_hat, pressure)`` writes ``.vtu`` (VTK XML) or ``.vtk`` (legacy)
through meshio (the ``export`` extra): every segment a line cell (``VTK_LINE``) with its
``tension``, surfactant concentration ``Gamma`` and ``mass`` and its ``film`` id (1-based, as
`dump` numbers films), every bubble a polygon cell (``VTK_POLYGON``) through all the points
of its loop with its ``area``, ``target_area``, ``pressure`` and ``bubble`` id; a cell of the
other kind holds NaN (ids -1). In a ``.vtu`` the foam's time and strain (and the box's period
vectors on a torus) are field data (the legacy ``.vtk`` has no room for them here). On a torus each film and each bubble is unwrapped: its points follow
its segment vectors from its first point, and the whole piece is shifted by a lattice vector
so that its first point (a film) or its centroid (a bubble) lies in the box, so no film or
polygon is torn across the box (ParaView draws a bubble that crosses an edge sticking out of
the box, whole; froth's own ``plot`` cuts pieces at the box instead). Each cell has points of
its own, so a Plateau vertex appears once per film and bubble that meets it.

``trajectory_to_hdf5(traj, path)`` writes a ``Trajectory`` (``record positions``) to HDF5
through h5py (the ``export`` extra): top-level datasets ``time``, ``strain``, ``t1`` and the
film stress ``sxx``, ``syy``, ``sxy``, ``sxy_uniform``, ``gamma_av`` (Eq. 7, as `stress`
gives it) with one entry per frame, and a group ``frames/NNNNNN`` per frame holding that
frame's arrays (froth.trajectory's ``FOAM_ARRAYS`` and ``EXTRA_ARRAYS``) at its own size (a
frame's point and segment counts change with remeshing and T1s). HDF5 rather than netCDF:
netCDF's dimensions are fixed, so frames of changing size would need padding or ragged
index variables, while an HDF5 group per frame holds each whole; h5py is one package (it
ships libhdf5), xarray with a netCDF engine three.
"""

from __future__ import annotations

import importlib
import os

import numpy as np

from froth import fileio
from froth.errors import FrothError
from froth.mesh.foam import Foam
from froth.mesh.geometry import bubble_areas, seg_lengths, seg_tensions, stress
from froth.trajectory import Trajectory

VTK_FORMATS = (".vtu", ".vtk")
HDF5_FORMATS = (".h5", ".hdf5")
STRESS_KEYS = ("sxx", "syy", "sxy", "sxy_uniform", "gamma_av")


def _need(module: str, what: str):
    try:
        return importlib.import_module(module)
    except ImportError:
        raise FrothError(
            f"{what} needs the Python package {module}, which is not installed",
            hint='pip install "froth[export]"',
        ) from None


# ------------------------------------------------------------------ unwrapping
def _into_box(x: np.ndarray, periods: np.ndarray) -> np.ndarray:
    """The lattice vector that brings point ``x`` into the box (lattice coordinates in [0, 1))."""
    u = x @ np.linalg.inv(periods)
    return -np.floor(u) @ periods


def film_polylines(foam: Foam) -> list[np.ndarray]:
    """(F,) arrays of shape (n_f + 1, 2): every film's points, unwrapped along its segments
    (on a torus the first point shifted into the box, the rest following it)."""
    d = foam.seg_vectors()
    out = []
    for f in range(foam.n_films):
        s0, s1 = int(foam.film_start[f]), int(foam.film_start[f + 1])
        start = foam.pos[foam.seg_a[s0]]
        pts = np.vstack([start, start + np.cumsum(d[s0:s1], axis=0)])
        if foam.periods is not None:
            pts = pts + _into_box(start, np.asarray(foam.periods, dtype=float))
        out.append(pts)
    return out


def bubble_polygons(foam: Foam) -> list[np.ndarray]:
    """(B,) arrays of shape (k, 2): every bubble's loop of points (counter-clockwise, each
    point once), unwrapped along its segments; on a torus shifted so its centroid (the mean
    of its points) lies in the box."""
    d = foam.seg_vectors()
    out = []
    for b in range(foam.n_bubbles):
        steps = []
        first = None
        for k in range(int(foam.bubble_start[b]), int(foam.bubble_start[b + 1])):
            f, sign = int(foam.bubble_film[k]), int(foam.bubble_sign[k])
            s0, s1 = int(foam.film_start[f]), int(foam.film_start[f + 1])
            if sign > 0:
                if first is None:
                    first = foam.pos[foam.seg_a[s0]]
                steps.append(d[s0:s1])
            else:
                if first is None:
                    first = foam.pos[foam.seg_b[s1 - 1]]
                steps.append(-d[s0:s1][::-1])
        if first is None:
            out.append(np.zeros((0, 2)))
            continue
        walk = np.concatenate(steps) if steps else np.zeros((0, 2))
        pts = np.vstack([first, first + np.cumsum(walk[:-1], axis=0)])
        if foam.periods is not None:
            pts = pts + _into_box(pts.mean(axis=0), np.asarray(foam.periods, dtype=float))
        out.append(pts)
    return out


def _polygon_area(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


# ------------------------------------------------------------------ VTK
def vtk_mesh(foam: Foam, E_hat: float, pressure: np.ndarray | None = None):
    """The foam as a ``meshio.Mesh`` (see the module's docstring)."""
    meshio = _need("meshio", "a .vtu/.vtk dump")
    films = film_polylines(foam)
    polys = bubble_polygons(foam)
    points: list[np.ndarray] = []
    n = 0
    line_cells = np.zeros((foam.n_segments, 2), dtype=np.int64)
    for f, pts in enumerate(films):
        s0 = int(foam.film_start[f])
        k = len(pts) - 1
        line_cells[s0 : s0 + k] = n + np.stack([np.arange(k), np.arange(1, k + 1)], axis=1)
        points.append(pts)
        n += len(pts)
    by_size: dict[int, list[int]] = {}
    for b, pts in enumerate(polys):
        by_size.setdefault(len(pts), []).append(b)
    blocks = [("line", line_cells)]
    bubble_order = []
    for size in sorted(by_size):
        if size < 3:
            raise FrothError(f"cannot write a VTK dump: a bubble has only {size} points")
        cells = []
        for b in by_size[size]:
            cells.append(n + np.arange(size))
            points.append(polys[b])
            n += size
            bubble_order.append(b)
        blocks.append(("polygon", np.array(cells, dtype=np.int64)))
    order = np.array(bubble_order, dtype=np.int64)
    sizes = [len(c) for _, c in blocks[1:]]
    splits = np.cumsum(sizes)[:-1] if sizes else []

    lengths = seg_lengths(foam)
    with np.errstate(divide="ignore", invalid="ignore"):
        gamma_conc = np.asarray(foam.seg_mass, dtype=float) / lengths
    seg_data = {
        "tension": seg_tensions(foam, float(E_hat)),
        "Gamma": gamma_conc,
        "mass": np.asarray(foam.seg_mass, dtype=float),
        "film": foam.seg_film().astype(np.int64) + 1,
    }
    areas = bubble_areas(foam)
    press = np.full(foam.n_bubbles, np.nan) if pressure is None else np.asarray(pressure, float)
    bub_data = {
        "area": areas,
        "target_area": np.asarray(foam.target_area, dtype=float),
        "pressure": press,
        "bubble": np.arange(1, foam.n_bubbles + 1, dtype=np.int64),
    }
    cell_data: dict[str, list[np.ndarray]] = {}
    for name, values in seg_data.items():
        blank = np.full(foam.n_bubbles, -1 if name == "film" else np.nan)
        cell_data[name] = [values, *np.split(blank[order].astype(values.dtype), splits)]
    for name, values in bub_data.items():
        blank = np.full(foam.n_segments, -1 if name == "bubble" else np.nan, dtype=values.dtype)
        cell_data[name] = [blank, *np.split(values[order], splits)]
    field = {"time": np.array([float(foam.time)]), "strain": np.array([float(foam.strain)])}
    if foam.periods is not None:
        field["periods"] = np.asarray(foam.periods, dtype=float).ravel()
    xy = np.concatenate(points) if points else np.zeros((0, 2))
    xyz = np.column_stack([xy, np.zeros(len(xy))])  # VTK's points are 3D
    return meshio.Mesh(xyz, blocks, cell_data=cell_data, field_data=field)


def write_vtk(foam: Foam, path, E_hat: float, pressure: np.ndarray | None = None) -> None:
    """Write the foam to ``path`` (``.vtu`` or ``.vtk``) atomically."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in VTK_FORMATS:
        raise FrothError(f"a VTK dump is .vtu or .vtk, not '{ext}'")
    mesh = vtk_mesh(foam, E_hat, pressure)
    meshio = _need("meshio", "a .vtu/.vtk dump")
    with fileio.atomic_path(path) as tmp:
        try:
            meshio.write(tmp, mesh, file_format="vtu" if ext == ".vtu" else "vtk")
            if ext == ".vtu":
                _add_field_data(tmp, mesh.field_data)
        except OSError as err:
            raise fileio.write_error(os.fspath(path), err) from None


def _add_field_data(path: str, field: dict[str, np.ndarray]) -> None:
    """Put ``field`` in the .vtu's ``<FieldData>`` (ParaView shows it; meshio 5.3 reads it
    but does not write it), the numbers in ASCII at full precision."""
    arrays = "".join(
        f'<DataArray type="Float64" Name="{name}" NumberOfTuples="{len(values)}" '
        f'format="ascii">{" ".join(repr(float(v)) for v in values)}</DataArray>'
        for name, values in field.items()
    )
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    tag = "<UnstructuredGrid>"
    at = text.find(tag)
    if at < 0:  # not the file meshio writes: leave it as it is
        return
    at += len(tag)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text[:at] + f"\n<FieldData>{arrays}</FieldData>" + text[at:])


# ------------------------------------------------------------------ HDF5
def trajectory_to_hdf5(traj: Trajectory | str | os.PathLike, path) -> int:
    """Write the frames of ``traj`` (a Trajectory or its file) to the HDF5 file ``path``
    atomically; returns the number of frames. See the module's docstring for the layout."""
    h5py = _need("h5py", "an HDF5 export")
    if not isinstance(traj, Trajectory):
        traj = Trajectory(traj)
    n = len(traj)
    if n == 0:
        raise FrothError(f"cannot write {os.fspath(path)}: the trajectory has no frames")
    series = {k: np.empty(n) for k in STRESS_KEYS}
    t1 = np.empty(n, dtype=np.int64)
    with fileio.atomic_path(path) as tmp:
        try:
            with h5py.File(tmp, "w") as h5:
                h5.attrs["format"] = "froth trajectory (HDF5)"
                h5.attrs["source"] = os.fspath(traj.path)
                frames = h5.create_group("frames")
                for i in range(n):
                    arrays = traj.arrays(i)
                    g = frames.create_group(f"{i:06d}")
                    for name, value in arrays.items():
                        g.create_dataset(name, data=value)
                    foam = traj.foam(i)
                    st = stress(foam, float(arrays["E_hat"]))
                    for k in STRESS_KEYS:
                        series[k][i] = st[k]
                    t1[i] = int(arrays["t1"])
                h5.create_dataset("time", data=np.asarray(traj.times, dtype=float))
                h5.create_dataset("strain", data=np.asarray(traj.strains, dtype=float))
                h5.create_dataset("t1", data=t1)
                for k in STRESS_KEYS:
                    h5.create_dataset(k, data=series[k])
        except OSError as err:
            raise fileio.write_error(os.fspath(path), err) from None
    return n
