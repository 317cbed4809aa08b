"""Files other tools open (docs/viewing.md): `dump "x.vtu"` / `dump "x.vtk"` through meshio
(ParaView), `dump "t.h5" from "run.traj"` through h5py, each read back with that library and
compared with froth's own numbers. Tolerances: 1e-12 where the file holds the number froth
computed (float64 written and read back exactly; 1e-12 allows the last bit of a sum done in
another order, as the areas recomputed from the polygons' points are)."""

from __future__ import annotations

import sys
from pathlib import Path

import h5py  # the export extra: CI installs it with `test` (no skip: it must be there)
import meshio
import numpy as np
import pytest

import froth
from froth import export
from froth.errors import FrothError
from froth.interp.elements import ElementTable
from froth.mesh.geometry import bubble_areas, seg_lengths, seg_tensions, stress

PLANE = Path(__file__).parent / "data" / "se" / "plane.fe"  # an open foam (Evolver's example)
SHEARED = """set E_hat 0.5
voronoi 24 seed 2 area 1/24
shear 0.4 rate 1
"""


@pytest.fixture
def here(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def shoelace(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def cells_and_data(mesh):
    """(lines (S, 2), [polygon point-index arrays], {name: line values}, {name: polygon values})."""
    lines, polys, line_data, poly_data = None, [], {}, {}
    for i, block in enumerate(mesh.cells):
        for name, per_block in mesh.cell_data.items():
            target = line_data if block.type == "line" else poly_data
            target.setdefault(name, []).append(np.asarray(per_block[i]))
        if block.type == "line":
            lines = block.data
        else:
            assert block.type == "polygon", block.type
            polys.extend(block.data)
    line_data = {k: np.concatenate(v) for k, v in line_data.items()}
    poly_data = {k: np.concatenate(v) for k, v in poly_data.items()}
    return lines, polys, line_data, poly_data


@pytest.mark.parametrize("ext", ["vtu", "vtk"])
def test_a_vtk_dump_reads_back_with_meshio(quiet, here, ext):
    q = quiet()
    q.run(SHEARED + f'dump "foam.{ext}"', "s.froth")
    assert f"wrote foam.{ext}" in q.text
    foam = q.session.foam
    mesh = meshio.read(here / f"foam.{ext}")
    lines, polys, ld, pd = cells_and_data(mesh)
    xy = mesh.points[:, :2]
    assert np.all(mesh.points[:, 2] == 0.0)
    # one line cell per segment, in froth's segment order, with its numbers
    assert lines.shape == (foam.n_segments, 2)
    np.testing.assert_allclose(ld["tension"], seg_tensions(foam, 0.5), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ld["mass"], foam.seg_mass, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ld["Gamma"], foam.seg_mass / seg_lengths(foam), rtol=0, atol=1e-12)
    assert np.array_equal(ld["film"], foam.seg_film() + 1)
    # the tension varies (E_hat 0.5 after a shear): the test compares real per-segment data
    assert np.ptp(ld["tension"]) > 1e-3
    # every line is its segment, unwrapped: the lengths are froth's (no piece across the box)
    d = xy[lines[:, 1]] - xy[lines[:, 0]]
    np.testing.assert_allclose(np.hypot(d[:, 0], d[:, 1]), seg_lengths(foam), rtol=0, atol=1e-12)
    # a film is a connected polyline: each segment starts where the one before it ended
    same_film = np.diff(foam.seg_film()) == 0
    gap = xy[lines[1:, 0]][same_film] - xy[lines[:-1, 1]][same_film]
    assert np.abs(gap).max() <= 1e-12
    # one polygon per bubble; its area from its points is froth's area (unwrapped, not torn)
    assert len(polys) == foam.n_bubbles
    order = pd["bubble"] - 1
    assert sorted(order) == list(range(foam.n_bubbles))
    areas = bubble_areas(foam)
    got = np.array([shoelace(xy[p]) for p in polys])
    np.testing.assert_allclose(got, areas[order], rtol=0, atol=1e-12)
    np.testing.assert_allclose(pd["area"], areas[order], rtol=0, atol=1e-12)
    np.testing.assert_allclose(pd["target_area"], foam.target_area[order], rtol=0, atol=1e-12)
    pressure = ElementTable(q.session).column("bubble", "pressure")
    np.testing.assert_allclose(pd["pressure"], pressure[order], rtol=0, atol=1e-12)
    # every polygon's centroid is in the box (lattice coordinates in [0, 1))
    inv = np.linalg.inv(foam.periods)
    u = np.array([xy[p].mean(axis=0) for p in polys]) @ inv
    assert u.min() >= 0.0 and u.max() < 1.0
    # the cells of the other kind hold NaN / -1
    assert np.all(np.isnan(ld["area"])) and np.all(ld["bubble"] == -1)
    assert np.all(np.isnan(pd["tension"])) and np.all(pd["film"] == -1)
    # the clock and the box (.vtu only: the legacy writer has no field data)
    if ext == "vtk":
        return
    assert float(mesh.field_data["time"][0]) == foam.time
    assert float(mesh.field_data["strain"][0]) == foam.strain
    np.testing.assert_array_equal(np.ravel(mesh.field_data["periods"]), foam.periods.ravel())


def test_an_open_foam_dumps_too(quiet, here):
    q = quiet()
    q.run(f'load "{PLANE}"\ndump "open.vtu"', "s.froth")
    foam = q.session.foam
    assert foam.periods is None  # an open foam: the test's point
    mesh = meshio.read(here / "open.vtu")
    _, polys, _, pd = cells_and_data(mesh)
    got = np.array([shoelace(mesh.points[p, :2]) for p in polys])
    np.testing.assert_allclose(got, bubble_areas(foam)[pd["bubble"] - 1], rtol=0, atol=1e-12)
    assert "periods" not in mesh.field_data


def test_a_trajectory_exports_to_hdf5_with_time_strain_and_stress(quiet, here):
    q = quiet()
    q.run(
        'set E_hat 0.5\nvoronoi 16 seed 1 area 1/16\nrecord positions "run.traj" every 0.1\n'
        'shear 0.5 rate 1\ndump "live.h5"\nrecord positions off\ndump "run.h5" from "run.traj"',
        "s.froth",
    )
    assert "wrote run.h5 (6 frames from run.traj)" in q.text, q.text
    assert "wrote live.h5 (6 frames from run.traj)" in q.text
    traj = froth.load_trajectory("run.traj")
    assert len(traj) == 6  # t = 0, 0.1, ..., 0.5
    with h5py.File(here / "run.h5", "r") as h5:
        assert h5.attrs["format"] == "froth trajectory (HDF5)"
        np.testing.assert_array_equal(h5["time"][()], traj.times)  # the same float64s
        np.testing.assert_array_equal(h5["strain"][()], traj.strains)
        assert len(h5["frames"]) == 6
        for i in range(len(traj)):
            st = stress(traj.foam(i), 0.5)
            for k in export.STRESS_KEYS:
                assert abs(h5[k][i] - st[k]) <= 1e-12, (i, k)
            arrays = traj.arrays(i)
            g = h5["frames"][f"{i:06d}"]
            assert set(g) == set(arrays)
            for name, value in arrays.items():
                np.testing.assert_array_equal(g[name][()], value, err_msg=name)
            assert h5["t1"][i] == int(arrays["t1"])
        # the stress moved in the shear (the series is not a constant)
        assert h5["sxy"][-1] - h5["sxy"][0] > 0.05
    # the export while recording has the frames written so far: all six
    with h5py.File(here / "live.h5", "r") as h5:
        np.testing.assert_array_equal(h5["time"][()], traj.times)


def test_hdf5_from_python(here, quiet):
    q = quiet()
    q.run('honeycomb 2 2\nrecord positions "a.traj" every 0.05\nrelax 0.1', "s.froth")
    q.session.record_positions(None)
    assert export.trajectory_to_hdf5("a.traj", "a.h5") == 3  # t = 0, 0.05, 0.1
    with h5py.File("a.h5", "r") as h5:
        np.testing.assert_allclose(h5["time"][()], [0.0, 0.05, 0.1], rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "script, col, message",
    [
        ('honeycomb 2 2\ndump "x.vtp"', 1, "dump writes .froth or .fe (datafiles), .vtu or .vtk"),
        ('honeycomb 2 2\ndump "t.h5"', 1, "dump .h5 writes a trajectory: none is being recorded"),
        (
            'honeycomb 2 2; record positions "r.traj"\ndump "t.h5"',
            1,
            "no frame has been recorded to r.traj yet",
        ),
        ('honeycomb 2 2\ndump "t.h5" from "none.traj"', 18, "cannot read none.traj"),
        ('honeycomb 2 2\ndump "x.vtu" from "a.traj"', 1, "`from` names a trajectory"),
    ],
)
def test_export_errors_are_located(quiet, here, script, col, message):
    q = quiet()
    with pytest.raises(FrothError) as info:
        q.run(script, "s.froth")
    shown = str(info.value)
    assert shown.startswith(f"s.froth:2:{col}:"), shown
    assert message in info.value.message, shown
    assert "^" in shown and "Traceback" not in shown


def test_without_the_export_extra_the_error_names_it(quiet, here, monkeypatch):
    (here / "old.vtu").write_text("kept\n")
    monkeypatch.setitem(sys.modules, "meshio", None)  # `import meshio` fails
    q = quiet()
    with pytest.raises(FrothError) as info:
        q.run('honeycomb 2 2\ndump "old.vtu"', "s.froth")
    assert "needs the Python package meshio, which is not installed" in info.value.message
    assert info.value.hint == 'pip install "froth[export]"'
    assert (here / "old.vtu").read_text() == "kept\n"  # the old file is untouched
    monkeypatch.setitem(sys.modules, "h5py", None)
    q.run('record positions "a.traj" every 0.05\nrelax 0.05\nrecord positions off', "s.froth")
    with pytest.raises(FrothError) as info:
        q.run('dump "t.h5" from "a.traj"', "s.froth")
    assert "needs the Python package h5py" in info.value.message
    assert not (here / "t.h5").exists()


def test_a_surface_evolver_dump_a_frame_for_foamvis(quiet, here):
    q = quiet()
    q.run(
        'set E_hat 0.5\nvoronoi 16 seed 1 area 1/16\nrecord positions "run.traj" every 0.1\n'
        'shear 0.3 rate 1\nrecord positions off\ndump "f%04d.dmp" from "run.traj"',
        "s.froth",
    )
    traj = froth.load_trajectory("run.traj")
    assert "wrote f0000.dmp .. f0003.dmp (4 frames from run.traj)" in q.text, q.text
    names = sorted(p.name for p in here.glob("f*.dmp"))
    assert names == [f"f{i:04d}.dmp" for i in range(len(traj))] and len(traj) == 4
    for i, name in enumerate(names):
        back = quiet()
        back.run(f'load "{name}"', "s.froth")  # froth's own Surface Evolver loader
        foam, frame = back.session.foam, traj.foam(i)
        assert back.session.settings.E_hat == 0.5
        assert (foam.time, foam.strain) == (frame.time, frame.strain)  # read back exactly
        np.testing.assert_allclose(
            np.sort(bubble_areas(foam)), np.sort(bubble_areas(frame)), rtol=0, atol=1e-12
        )
        np.testing.assert_allclose(
            np.sort(seg_tensions(foam, 0.5)), np.sort(traj.tension(i)), rtol=0, atol=1e-12
        )


@pytest.mark.parametrize(
    "name, message",
    [
        ("f.dmp", "dump writes .froth"),  # no pattern: a .dmp of the foam is not a format
        ("f%04d.png", "writes Surface Evolver files (.dmp or .fe) or VTK (.vtu or .vtk)"),
        ("f%s.dmp", "needs one %d in its name"),
        ("f%d%d.dmp", "needs one %d in its name"),
    ],
)
def test_frame_dump_patterns_are_checked(quiet, here, name, message):
    q = quiet()
    q.run('honeycomb 2 2\nrecord positions "a.traj" every 0.05\nrelax 0.05', "s.froth")
    with pytest.raises(FrothError) as info:
        q.run(f'dump "{name}" from "a.traj"', "s.froth")
    assert message in info.value.message, str(info.value)
    assert str(info.value).startswith("s.froth:1:1:"), str(info.value)
    assert list(here.glob("f*")) == []


def test_a_vtk_file_a_frame_for_a_paraview_series(quiet, here):
    q = quiet()
    q.run(
        'set E_hat 0.5\nvoronoi 16 seed 1 area 1/16\nrecord positions "run.traj" every 0.1\n'
        'shear 0.3 rate 1\nrecord positions off\ndump "v%03d.vtu" from "run.traj"',
        "s.froth",
    )
    traj = froth.load_trajectory("run.traj")
    assert "wrote v000.vtu .. v003.vtu (4 frames from run.traj)" in q.text, q.text
    for i in range(len(traj)):
        mesh = meshio.read(here / f"v{i:03d}.vtu")
        lines, polys, ld, pd = cells_and_data(mesh)
        frame = traj.foam(i)
        np.testing.assert_allclose(ld["tension"], traj.tension(i), rtol=0, atol=1e-12)
        got = np.array([shoelace(mesh.points[p, :2]) for p in polys])
        np.testing.assert_allclose(got, bubble_areas(frame)[pd["bubble"] - 1], rtol=0, atol=1e-12)
        assert float(mesh.field_data["time"][0]) == traj.times[i]
    # the last frame is the foam at the end of the shear: its pressures are the live foam's
    assert traj.times[-1] == q.session.foam.time
    pressure = ElementTable(q.session).column("bubble", "pressure")
    np.testing.assert_allclose(pd["pressure"], pressure[pd["bubble"] - 1], rtol=0, atol=1e-12)
