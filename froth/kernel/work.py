"""RKC's work arrays: the named tuple ``Work`` of every array a kernel call needs, sized with
room (CAPACITY) so a remesh that adds points reuses them; ``arrays`` makes them, ``fits`` says
whether a mesh still fits, ``with_room`` and ``arrays_in`` grow or reuse them, ``sizes`` measures a
mesh's widths (the most films a bubble has, the most segments at a point).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

CAPACITY = 1.25  # the work arrays' room for points and segments (a remesh reuses them)


Work = namedtuple(
    "Work",
    "dx dy ln gam tx ty cs vtab areas pres fx hsum mob err mult g mlow which "
    "fb pold shift dx0 dy0 mob0 ra dp_last kdiag inv_diag slot_b slot_g k_id k_val k_cnt eg a_end "
    "dpe mobt mobt0",
)


@njit(cache=True)
def _work(P, S, nb, k_width=1, degree=3):
    """Work arrays for P points, S segments, nb bubbles; K's rows ``k_width`` wide (1 + the
    most films a bubble has: a bubble's row holds itself and the bubbles across its films) and
    ``degree`` slots a point (the most segments at a point: the bubbles it borders). vtab is
    left for ``_vertex_table``."""
    return Work(
        np.empty(S),
        np.empty(S),
        np.empty(S),
        np.empty(S),
        np.empty(S),
        np.empty(S),
        np.empty(S),
        np.full((P, degree), -1, np.int64),
        np.zeros(nb),
        np.zeros(nb),
        np.empty(P),
        np.empty(P),
        np.empty(P),
        np.zeros(nb),
        np.zeros(nb),
        np.empty((P, 2)),
        np.empty(S),
        np.zeros(1, np.int64),
        np.empty((P, 2)),
        np.zeros(nb),
        np.zeros(nb),
        np.empty(S),
        np.empty(S),
        np.empty(P),
        np.zeros(nb),
        np.zeros(nb),
        np.zeros(nb),
        np.zeros(nb),
        np.empty((P, degree), np.int64),
        np.empty((P, degree, 2)),
        np.empty((nb, k_width), np.int64),
        np.empty((nb, k_width)),
        np.zeros(nb, np.int64),
        np.zeros((P, 2)),
        np.zeros(nb),
        np.zeros(nb),
        np.zeros((P, 2)),
        np.zeros((P, 2)),
    )


@njit(cache=True)
def _vertex_table(mesh, vtab):
    """Each vertex's end segments in segment order, into its row of vtab (-1 after them): 2 s
    where segment s starts at the vertex, 2 s + 1 where it ends there."""
    cnt = np.zeros(vtab.shape[0], np.int64)
    for s in range(len(mesh.seg_a)):
        a = mesh.seg_a[s]
        if mesh.is_vertex[a]:
            vtab[a, cnt[a]] = 2 * s
            cnt[a] += 1
        b = mesh.seg_b[s]
        if mesh.is_vertex[b]:
            vtab[b, cnt[b]] = 2 * s + 1
            cnt[b] += 1


@njit(cache=True)
def sizes(mesh, P, S, nb, ends):
    """The widths the work arrays need for this mesh: (degree, k_width) as ``_work`` takes them
    (``ends``: P ints of scratch)."""
    bubble_start, seg_a, seg_b = mesh.bubble_start, mesh.seg_a, mesh.seg_b
    films = 1
    for b in range(nb):
        films = max(films, bubble_start[b + 1] - bubble_start[b])
    for p in range(P):
        ends[p] = 0
    for s in range(S):
        ends[seg_a[s]] += 1
        ends[seg_b[s]] += 1
    degree = 3
    for p in range(P):
        degree = max(degree, ends[p])
    # a bubble's row: itself, the bubbles across its films, and at a vertex of more than three
    # films those it meets only there
    return degree, 1 + films * (degree - 2)


@njit(cache=True)
def _stage_vectors(P, S):
    """The stage vectors: F0, Fj, Y_j-1, Y_j-2, Y_j as positions (P, 2) and masses (S,)."""
    return (
        np.empty((P, 2)),
        np.empty(S),
        np.empty((P, 2)),
        np.empty(S),
        np.empty((P, 2)),
        np.empty(S),
        np.empty((P, 2)),
        np.empty(S),
        np.empty((P, 2)),
        np.empty(S),
    )


@njit(cache=True)
def arrays(mesh, P, S, nb, pressure_out):
    """The work arrays and the stage vectors (a tuple: F0, Fj, Y_j-1, Y_j-2, Y_j as positions
    (P, 2) and masses (S,)) for a mesh of P points and S segments, freshly allocated; the
    exact-area multipliers warm-started from ``pressure_out``. (run_rkc takes views of arrays
    with room instead, ``arrays_in``, which must set what this sets: tested against it.)"""
    degree, k_width = sizes(mesh, P, S, nb, np.empty(P, np.int64))
    w = _work(P, S, nb, k_width, degree)
    _vertex_table(mesh, w.vtab)
    for b in range(nb):
        w.pres[b] = pressure_out[b]
    return w, _stage_vectors(P, S)


@njit(cache=True)
def with_room(P, S, nb, degree, k_width):
    """Work arrays and stage vectors with room to spare (CAPACITY), for ``arrays_in``."""
    Pc = int(CAPACITY * P) + 16
    Sc = int(CAPACITY * S) + 16
    return (
        _work(Pc, Sc, nb, k_width + 2, degree + 1),
        _stage_vectors(Pc, Sc),
        np.empty(Pc, np.int64),
    )


@njit(cache=True)
def fits(room, P, S, degree, k_width):
    w = room[0]
    return (
        w.hsum.shape[0] >= P
        and w.dx.shape[0] >= S
        and w.vtab.shape[1] >= degree
        and w.k_id.shape[1] >= k_width
    )


@njit(cache=True)
def arrays_in(room, mesh, P, S, nb, pressure_out, keep_gas):
    """``arrays`` for a mesh that fits ``room`` (``fits``): its arrays' leading parts, set as
    ``arrays`` sets fresh ones (the rows of a vertex table wider than needed end in -1, K's
    rows and the point slots wider than needed stay unused: the same values in the same
    order; w.eg, zero in fresh arrays, is written by ``gas_error`` before each read with the
    gas pressures implicit and never written otherwise). keep_gas: K and the last pressure
    change carried over (as ``keep_gas``)."""
    r, rs, _ = room
    w = Work(
        r.dx[:S],
        r.dy[:S],
        r.ln[:S],
        r.gam[:S],
        r.tx[:S],
        r.ty[:S],
        r.cs[:S],
        r.vtab[:P],
        r.areas,
        r.pres,
        r.fx[:P],
        r.hsum[:P],
        r.mob[:P],
        r.err,
        r.mult,
        r.g[:P],
        r.mlow[:S],
        r.which,
        r.fb[:P],
        r.pold,
        r.shift,
        r.dx0[:S],
        r.dy0[:S],
        r.mob0[:P],
        r.ra,
        r.dp_last,
        r.kdiag,
        r.inv_diag,
        r.slot_b[:P],
        r.slot_g[:P],
        r.k_id,
        r.k_val,
        r.k_cnt,
        r.eg[:P],
        r.a_end,
        r.dpe,
        r.mobt[:P],
        r.mobt0[:P],
    )
    w.vtab[:, :] = -1
    _vertex_table(mesh, w.vtab)
    w.which[0] = 0
    for b in range(nb):
        w.areas[b] = 0.0
        w.pres[b] = pressure_out[b]
        w.err[b] = 0.0
        w.mult[b] = 0.0
        w.pold[b] = 0.0
        w.shift[b] = 0.0
        w.ra[b] = 0.0
        w.inv_diag[b] = 0.0
        w.a_end[b] = 0.0
        w.dpe[b] = 0.0
        if not keep_gas:
            w.dp_last[b] = 0.0
            w.kdiag[b] = 0.0
            w.k_cnt[b] = 0
    stage = (
        rs[0][:P],
        rs[1][:S],
        rs[2][:P],
        rs[3][:S],
        rs[4][:P],
        rs[5][:S],
        rs[6][:P],
        rs[7][:S],
        rs[8][:P],
        rs[9][:S],
    )
    return w, stage
