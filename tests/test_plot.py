"""froth.plot: PNGs are written and readable; the periodic-aware line set stays in the box."""

from __future__ import annotations

import math

import matplotlib.image
import numpy as np
import pytest

from froth import analysis as an
from froth import plot
from froth.errors import FrothError
from froth.mesh.build import EdgeSpec, FaceSpec, VertexSpec, build_foam
from froth.mesh.geometry import bubble_areas, seg_lengths

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def brick_foam(L=1.0, offset=(0.2, 0.1), k=3):
    """Two bricks on an L x L torus: row 1 is [0, L] x [0, L/2], row 2 is offset by L/2.

    Four three-film vertices, six films (V - E + F = 4 - 6 + 2 = 0), each film cut into k
    straight segments. The whole pattern is moved by ``offset`` and the points wrapped back
    into the box, so several segments cross the box boundary.
    """
    P = np.array([[L, 0.0], [0.0, L]])
    inv = np.linalg.inv(P)
    h = L / 2
    verts = np.array([[0, 0], [0, h], [h, h], [h, 0]], dtype=float) + offset
    films = {  # name: (from vertex, to vertex, wrap)
        "v1": (0, 1, (0, 0)),
        "v2": (2, 3, (0, 1)),
        "h1": (1, 2, (0, 0)),
        "h2": (2, 1, (1, 0)),
        "h3": (0, 3, (0, 0)),
        "h4": (3, 0, (1, 0)),
    }
    faces = {
        1: ["+h3", "+h4", "+v1", "-h2", "-h1", "-v1"],
        2: ["+h2", "+h1", "+v2", "-h3", "-h4", "-v2"],
    }

    def cell(q):
        return np.floor(q @ inv + 1e-12).astype(int)

    vspecs = []
    vid = {}
    for i, q in enumerate(verts):
        n = cell(q)
        p = q - n @ P
        vid[i] = len(vspecs) + 1
        vspecs.append(VertexSpec(vid[i], *p))
    vcell = {i: cell(q) for i, q in enumerate(verts)}
    especs, sub = [], {}
    for name, (a, b, w) in films.items():
        qa, qb = verts[a], verts[b] + np.array(w) @ P
        ids, prev_id, prev_cell = [], vid[a], vcell[a]
        for s in range(1, k + 1):
            if s < k:
                q = qa + (qb - qa) * s / k
                n = cell(q)
                vspecs.append(VertexSpec(len(vspecs) + 1, *(q - n @ P)))
                this_id, this_cell = len(vspecs), n
            else:
                this_id, this_cell = vid[b], vcell[b] + np.array(w)
            eid = len(especs) + 1
            wrap = tuple(int(x) for x in this_cell - prev_cell)
            especs.append(EdgeSpec(eid, prev_id, this_id, wrap=wrap))
            ids.append(eid)
            prev_id, prev_cell = this_id, (this_cell if s < k else vcell[b])
        sub[name] = ids
    fspecs = []
    for fid, loop in faces.items():
        edges = []
        for signed in loop:
            ids = sub[signed[1:]]
            edges += ids if signed[0] == "+" else [-e for e in reversed(ids)]
        fspecs.append(FaceSpec(fid, edges))
    return build_foam(vspecs, especs, fspecs, periods=P)


def shear(foam, amount):
    """Shear the box and the points affinely: x += amount * y (the brief's test)."""
    f = foam.copy()
    f.periods[1, 0] += amount * f.periods[1, 1]
    f.pos[:, 0] += amount * f.pos[:, 1]
    return f


def check_png(path, fig):
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    w, h = fig.get_size_inches() * fig.dpi
    img = matplotlib.image.imread(str(path))
    assert img.shape[:2] == (round(h), round(w))


def test_brick_foam_is_a_valid_torus_foam():
    # the builder's checks passed; the bricks have area L^2/2 each (1e-12) and 18 segments
    foam = brick_foam()
    assert foam.n_bubbles == 2 and foam.n_films == 6 and foam.n_segments == 18
    assert bubble_areas(foam) == pytest.approx([0.5, 0.5], abs=1e-12)


@pytest.mark.parametrize("sheared", [0.0, 0.3, -0.45])
def test_foam_lines_stay_in_the_box(sheared):
    # Nothing is drawn across the box: no piece is longer than the longest segment, every
    # end point has lattice coordinates in [0, 1] (1e-9), and the pieces add up to the total
    # segment length (1e-12 relative: clipping cuts, it neither loses nor duplicates).
    foam = shear(brick_foam(), sheared)
    lines, idx = plot.foam_lines(foam, return_index=True)
    assert lines.shape[1:] == (2, 2)
    length = seg_lengths(foam)
    piece = np.hypot(*(lines[:, 1] - lines[:, 0]).T)
    assert len(lines) > foam.n_segments  # some segments do cross the boundary
    assert piece.max() <= length.max() + 1e-12
    u = lines.reshape(-1, 2) @ np.linalg.inv(foam.periods)
    assert u.min() >= -1e-9 and u.max() <= 1 + 1e-9
    assert piece.sum() == pytest.approx(length.sum(), rel=1e-12)
    # per segment too
    assert np.bincount(idx, piece, foam.n_segments) == pytest.approx(length, rel=1e-12)
    # and the naive drawing pos[a] -> pos[a] + d does leave the box (so the test can fail)
    naive_end = (foam.pos[foam.seg_a] + foam.seg_vectors()) @ np.linalg.inv(foam.periods)
    assert naive_end.max() > 1 + 1e-3 or naive_end.min() < -1e-3


def test_foam_lines_of_a_long_segment_crossing_several_cells():
    # a segment spanning 2.5 box widths is cut into 3 pieces of total length 2.5 (1e-12)
    foam = brick_foam()
    foam.pos[foam.seg_b[0]] = foam.pos[foam.seg_a[0]] + [0.5, 0.0]
    foam.seg_wrap[0] = (2, 0)
    lines, idx = plot.foam_lines(foam, return_index=True)
    mine = lines[idx == 0]
    assert len(mine) == 3
    assert np.hypot(*(mine[:, 1] - mine[:, 0]).T).sum() == pytest.approx(2.5, rel=1e-12)
    assert (mine.reshape(-1, 2) @ np.linalg.inv(foam.periods)).max() <= 1 + 1e-9


def test_foam_lines_on_a_plane_foam_are_the_segments():
    foam = brick_foam()
    foam.periods = None
    foam.seg_wrap[:] = 0
    lines = plot.foam_lines(foam)
    assert lines.shape == (foam.n_segments, 2, 2)
    assert np.array_equal(lines[:, 0], foam.pos[foam.seg_a])
    assert np.array_equal(lines[:, 1], foam.pos[foam.seg_b])


@pytest.mark.parametrize("sheared", [0.0, 0.3])
def test_plot_foam_writes_a_png(tmp_path, sheared):
    foam = shear(brick_foam(), sheared)
    tension = np.linspace(0.8, 1.2, foam.n_segments)
    path = tmp_path / "foam.png"
    fig = plot.plot_foam(foam, path, tension=tension)
    check_png(path, fig)
    # default tension (uniform gamma_eq) works too
    fig = plot.plot_foam(foam, tmp_path / "uniform.png")
    check_png(tmp_path / "uniform.png", fig)


def test_plot_foam_rejects_wrong_tension_shape():
    with pytest.raises(FrothError, match="one value per segment"):
        plot.plot_foam(brick_foam(), tension=np.ones(3))


def test_rheology_plots_write_pngs(tmp_path):
    eps = np.linspace(0, 5, 200)
    sig = np.tanh(3 * eps)
    fig = plot.plot_stress_strain(eps, sig, 0.9 * sig, tmp_path / "ss.png")
    check_png(tmp_path / "ss.png", fig)
    # a path in third place (no uniform curve) is taken as the path, as froth.interp.session calls it
    fig = plot.plot_stress_strain(eps, sig, str(tmp_path / "ss1.png"))
    check_png(tmp_path / "ss1.png", fig)
    fig = plot.plot_stress_strain(
        eps, [sig, 2 * sig], [0.9 * sig, 1.8 * sig], tmp_path / "ss2.png", labels=["a", "b"]
    )
    check_png(tmp_path / "ss2.png", fig)
    w = 1.0
    t = np.linspace(0, 3 * 2 * math.pi, 3001)
    le, ls = an.lissajous(t, np.sin(w * t), np.sin(w * t + 0.5), w)
    fig = plot.plot_lissajous(le, ls, tmp_path / "liss.png")
    check_png(tmp_path / "liss.png", fig)
    rates = np.logspace(-1, 0, 8)
    sy = 0.3 + 0.5 * rates**0.4
    fig = plot.plot_flow_curve(rates, sy, np.full(8, 0.01), fit=True, path=tmp_path / "flow.png")
    check_png(tmp_path / "flow.png", fig)
    fig = plot.plot_moduli(
        np.logspace(-1, 1, 7), np.ones(7), np.logspace(-1, 0, 7), tmp_path / "m.png"
    )
    check_png(tmp_path / "m.png", fig)


def test_plot_foam_is_fast_enough_for_ten_thousand_segments(tmp_path):
    # 10^4 segments: the clip is vectorised and one LineCollection draws them; we only check
    # that it completes and keeps every segment (not a timing assertion)
    foam = brick_foam(k=1700)
    assert foam.n_segments == 10200
    lines = plot.foam_lines(foam)
    assert len(lines) >= foam.n_segments
    fig = plot.plot_foam(foam, tmp_path / "big.png")
    check_png(tmp_path / "big.png", fig)
