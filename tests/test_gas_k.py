"""The gas pressures' matrix K after a T1 pass: patched at the bubbles the pass touched
(froth.kernel.pressures.k_patch), as the RKC kernel does between K's assemblies, it must be the
matrix a fresh assembly (k_assemble) of the new mesh gives, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from froth.kernel import events, ode, pressures, protocols, settle, work
from froth.kernel.areas import segments
from froth.mesh.generate import voronoi
from froth.settings import Settings


def _k(w):
    """K's rows as the kernel holds them: (counts, ids, values, diagonal), copies."""
    n = int(w.gas.k_cnt.max())
    ids, vals = w.gas.k_id[:, :n].copy(), w.gas.k_val[:, :n].copy()
    unused = np.arange(n)[None, :] >= w.gas.k_cnt[:, None]  # (a row's room past its count)
    ids[unused], vals[unused] = -1, 0.0
    return w.gas.k_cnt.copy(), ids, vals, w.gas.kdiag.copy()


def _dense(k):
    cnt, ids, vals, _ = k
    out = np.zeros((len(cnt), len(cnt)))
    for b in range(len(cnt)):
        out[b, ids[b, : cnt[b]]] = vals[b, : cnt[b]]
    return out


def _work(mesh, pos, mass, box, prm, room=None, old=None):
    """The kernel's work arrays for the mesh (in ``room`` if it fits, K carried over from
    ``old`` as run_rkc carries it), with the segments and mobilities of (pos, mass) in them
    and F0 kept as the step's start keeps it (gas_start, K not assembled)."""
    P, S, nb = len(pos), len(mass), len(mesh.bubble_start) - 1
    degree, k_width = work.sizes(mesh, P, S, nb, np.empty(P, np.int64))
    if room is None or not work.fits(room, P, S, degree, k_width):
        room = work.with_room(P, S, nb, degree, k_width)
        w, stage = work.arrays_in(room, mesh, P, S, nb, np.zeros(nb), False)
        if old is not None:
            pressures.keep_gas(old.gas, w.gas)
    else:
        w, stage = work.arrays_in(room, mesh, P, S, nb, np.zeros(nb), old is not None)
    ode.rhs(mesh, prm, 0.0, pos, mass, box, w, stage[0], stage[1])
    pressures.gas_start(mesh, prm, 0.0, pos, w, stage[0], False)
    return w, room


@pytest.mark.parametrize("drag", ["paper", "consistent"])
@pytest.mark.parametrize("n,seed", [(60, 5), (1000, 1)])
def test_k_patched_after_t1s_is_a_fresh_assembly(n, seed, drag):
    # A raw Voronoi foam has many films shorter than l_min: remeshed (films split into
    # segments, so that K has its films' interior points) and then swapped in one T1 pass of
    # many T1s, each changing the next one's neighbours, as run_rkc does. K assembled before
    # the pass and patched after it at the T1s' bubbles must equal K assembled afresh on the
    # new mesh exactly (array_equal: the same entries in the same places with the same
    # bits), the T1s having changed it (else the check could not fail)
    foam, _ = voronoi(n, seed=seed, area=0.09)
    s = Settings(integrator="rkc", vertex_drag=drag)
    run = protocols.Run(foam, s, None, None, "test")
    mesh = run._mesh()
    prm = run._params(0, 0.0, 0.0, 0.0, 0.0, 0.0)
    drag_code = ode.mobility_kind(mesh, prm)
    pos, mass, box = foam.pos.copy(), foam.seg_mass.copy(), foam.periods.copy()
    S = len(mass)
    dx, dy, ln = np.empty(S), np.empty(S), np.empty(S)
    segments(pos, mesh.seg_a, mesh.seg_b, mesh.seg_wrap, box, dx, dy, ln)
    pos, mass, mesh, n_split, _ = events.remesh_mesh(mesh, prm, pos, mass, box, ln)
    assert n_split > 0
    w, room = _work(mesh, pos, mass, box, prm)
    pressures.k_assemble(mesh, w.seg.dx0, w.seg.dy0, w.pt.mob0, w.pt.mobt0, drag_code, w)
    before = _k(w)

    log = np.empty((4 * n, 9))
    l_new = settle.T1_LENGTH_FACTOR * s.l_min
    mesh, n_t1, _ = events.t1_pass(mesh, prm, pos, mass, box, True, l_new, log, 0, 0.0, 0.0)
    assert n_t1 >= (5 if n < 100 else 50)  # a pass of many T1s
    touched = np.zeros(len(mesh.bubble_start) - 1, np.bool_)
    touched[log[:n_t1, 3:7].astype(np.int64).ravel()] = True
    w, room = _work(mesh, pos, mass, box, prm, room, old=w)
    pressures.k_patch(mesh, w.seg.dx0, w.seg.dy0, w.pt.mob0, w.pt.mobt0, drag_code, w, touched)
    patched = _k(w)
    pressures.k_assemble(mesh, w.seg.dx0, w.seg.dy0, w.pt.mob0, w.pt.mobt0, drag_code, w)
    fresh = _k(w)

    for got, want in zip(patched, fresh, strict=True):
        np.testing.assert_array_equal(got, want)
    # the T1s moved K: rows of their bubbles and (a film of one segment at a T1's vertex
    # moves the vertex at its far end) of some of their neighbours, no others
    old, new = _dense(before), _dense(fresh)
    changed = np.any(old != new, axis=1)
    near = touched | np.any(new[touched] != 0.0, axis=0)
    assert np.all(changed[touched]) and np.any(changed & ~touched)
    assert not np.any(changed & ~near)
    # and a T1 changes the pattern: the pairs that lost their film are gone
    lost = log[:n_t1, 3:5].astype(np.int64)
    assert np.any(old[lost[:, 0], lost[:, 1]] != 0.0)
