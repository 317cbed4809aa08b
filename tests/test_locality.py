"""Points in film order (froth.mesh.order) and the Voronoi generator built from arrays
(docs/performance-history.md, "Locality and 100,000 bubbles")."""

from __future__ import annotations

import hashlib
import io
import time

import numpy as np
import pytest

import froth
from froth.mesh import generate as G
from froth.mesh import order
from froth.mesh.build import EdgeSpec, FaceSpec, VertexSpec
from froth.mesh.geometry import bubble_areas
from froth.mesh.validate import validate


def _session() -> froth.Session:
    return froth.Session(json=True, out=io.StringIO(), err=io.StringIO())


@pytest.fixture(scope="module")
def relaxed():
    """voronoi 64 seed 1 area 0.09, relax 0.05: remeshed (splits, merges) and swapped."""
    s = _session()
    s.run("voronoi 64 seed 1 area 0.09\nrelax 0.05")
    return s.foam.copy()


def _is_permutation(perm: np.ndarray, n: int) -> bool:
    return perm.shape == (n,) and np.array_equal(np.sort(perm), np.arange(n))


def test_orders_are_permutations(relaxed):
    f = relaxed
    for perm in (order.film_order(f), order.hilbert_order(f)):
        assert _is_permutation(perm, f.n_points)
    # a point on no segment (none in a foam, but first_reached must not lose it) goes last
    perm = order.first_reached(np.array([[3, 1], [1, 0]]), 5)
    assert perm.tolist() == [3, 1, 0, 2, 4]


def test_renumbered_points_keep_the_foam_exactly(relaxed):
    f = relaxed.copy()
    perm = np.random.default_rng(7).permutation(f.n_points)
    order.reorder_points(f, perm)
    validate(f)
    # the same numbers in the same arithmetic: segment vectors and areas to the bit
    assert np.array_equal(f.seg_vectors(), relaxed.seg_vectors())
    assert np.array_equal(bubble_areas(f), bubble_areas(relaxed))
    assert np.array_equal(f.pos[perm.argsort()], relaxed.pos)
    order.reorder_points(f, perm.argsort())  # the inverse permutation: the foam it was
    assert f.same_as(relaxed)


def test_voronoi_points_come_in_film_order():
    foam, _ = G.voronoi(320, seed=11, area=0.09, mu2=0.22)
    # every point is first reached by the segments, in film order, in index order
    assert np.array_equal(order.film_order(foam), np.arange(foam.n_points))
    assert order.order_points(foam) is False  # nothing to renumber


def test_keep_order_puts_a_remeshed_foam_back_in_film_order(relaxed):
    # the run kept the order (froth.kernel.protocols.Run._prepare): the disorder is at most
    # the threshold (it is exactly 0 right after a re-sort)
    assert order.disorder(relaxed) <= order.DISORDER
    f = relaxed.copy()
    order.reorder_points(f, np.random.default_rng(1).permutation(f.n_points))
    assert order.disorder(f) > 0.9  # random numbering: nearly every step along a film jumps
    assert order.keep_order(f) is True
    assert order.disorder(f) == 0.0
    assert order.keep_order(f) is False  # idempotent: what a resumed run relies on


def test_results_agree_with_an_unordered_foam(relaxed, monkeypatch):
    """The same foam with its points numbered at random (and kept so) runs to the same
    state: numbering changes only the order of the kernels' sums over points."""
    out = {}
    for name in ("ordered", "random"):
        f = relaxed.copy()
        if name == "random":
            monkeypatch.setattr(order, "DISORDER", float("inf"))
            order.reorder_points(f, np.random.default_rng(3).permutation(f.n_points))
        s = _session()
        s.set_foam(f)
        r = s.run("relax 0.02\nstress\nenergy")
        out[name] = (r[0], r[1], r[2], f)
    a, b = out["ordered"], out["random"]
    # the same steps and topology changes: the controller took the same decisions
    assert (a[0]["steps"], a[0]["t1"], a[0]["splits"]) == (
        b[0]["steps"],
        b[0]["t1"],
        b[0]["splits"],
    )
    # to rounding: measured 9e-16 relative on sxx, syy and the energy, 3e-16 absolute on sxy
    # (0.0116); 1e-11 leaves room for the last bits of 14 steps' reductions summed in another
    # order on another machine, and is far below any physics froth reports
    for key in ("sxx", "syy", "sxy"):
        assert a[1][key] == pytest.approx(b[1][key], rel=1e-11, abs=1e-13)
    assert a[2]["energy"] == pytest.approx(b[2]["energy"], rel=1e-11)
    assert np.allclose(bubble_areas(a[3]), bubble_areas(b[3]), rtol=1e-11, atol=0)


@pytest.mark.parametrize(("n", "seed"), [(2, 0), (3, 1), (5, 2), (64, 1), (320, 11)])
def test_voronoi_arrays_are_the_foam_build_foam_makes(n, seed):
    """The whole-array build (_torus_arrays) against build_foam of the same specs."""
    side = float(np.sqrt(n * 0.09))
    tess = G._Tessellation(np.random.default_rng(seed).random((n, 2)) * side, (side, side))
    film_v = order.number_by_films(tess.film_v, len(tess.vertex_pos))
    vp = np.empty_like(tess.vertex_pos)
    vp[film_v.ravel()] = tess.vertex_pos[tess.film_v.ravel()]
    fast = G._torus_arrays(tess, vp, film_v)
    vertices = [VertexSpec(i + 1, float(x), float(y)) for i, (x, y) in enumerate(vp)]
    edges = [
        EdgeSpec(f + 1, int(a) + 1, int(b) + 1, (int(w[0]), int(w[1])))
        for f, ((a, b), w) in enumerate(zip(film_v, tess.film_wrap, strict=True))
    ]
    faces = [FaceSpec(b + 1, loop) for b, loop in enumerate(tess.loops())]
    assert fast is not None and fast.same_as(G._on_torus(vertices, edges, faces, tess.box))


def test_voronoi_films_and_bubbles_keep_their_ids():
    """Film f, bubble b, their sides, loops, wraps, masses and end positions are those of
    froth before the points were ordered (the digest was taken on main at e6e99de): only the
    vertex numbering moved."""
    f, _ = G.voronoi(64, seed=1, area=0.09)
    h = hashlib.sha256()
    for name in ("film_left", "film_right", "seg_wrap", "seg_mass", "bubble_start"):
        h.update(np.ascontiguousarray(getattr(f, name)).tobytes())
    for name in ("bubble_film", "bubble_sign", "target_area"):
        h.update(np.ascontiguousarray(getattr(f, name)).tobytes())
    h.update(np.ascontiguousarray(f.pos[f.seg_a]).tobytes())
    h.update(np.ascontiguousarray(f.pos[f.seg_b]).tobytes())
    assert h.hexdigest()[:16] == "a321518e0538ccb2"


def test_unique_rows_is_numpys_row_unique():
    rows = np.random.default_rng(5).integers(0, 40, size=(5000, 3))
    want = np.unique(rows, axis=0, return_inverse=True, return_counts=True)
    got = G._unique_rows(rows)
    for w, g in zip(want, got, strict=True):
        assert np.array_equal(np.asarray(w).ravel(), g.ravel())


@pytest.mark.slow  # a timed test: out of the default run (the speed is bench/big.py's)
def test_voronoi_grows_near_linearly():
    """voronoi at 32,000 bubbles against 3,200 (the best of a few runs each): measured 10x to
    17x on the shared project machine (linear is 10x; qhull's Delaunay, most of the time,
    grows as N log N, 13x). 25x fails for anything growing as N^1.5 (32x) or faster (an
    O(N) piece per bubble: 100x) while leaving room for a loaded machine's noise. In the
    default run, beside xdist's other worker, it measured 27x once (25 Dec 2026, a CI run of a
    change that did not touch the generator): a timing, not a count, so it is run with -m slow
    (alone, `pytest -m slow tests/test_locality.py -k voronoi`), and the growth is measured by
    `python bench/big.py` (docs/performance.md)."""

    def best(n: int, reps: int) -> float:
        out = []
        for _ in range(reps):
            t = time.perf_counter()
            G.voronoi(n, seed=1, area=0.09)
            out.append(time.perf_counter() - t)
        return min(out)

    best(3200, 1)  # (imports and caches warm)
    ratio = best(32000, 2) / best(3200, 3)
    assert ratio < 25.0, ratio
