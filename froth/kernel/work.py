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


# The work arrays in four parts, by what they are indexed by. Several are scratch that
# more than one stage of an evaluation writes in turn (their users say which).
# segments (S): each segment's vector (dx, dy), length, tension, unit tangent (tx, ty) and
# cs (the stress's per-segment term), mlow (the limits' scratch), the step start's vectors
Segments = namedtuple("Segments", "dx dy ln gam tx ty cs mlow dx0 dy0")
# points (P): the vertex table (each vertex's end segments), the forces fx and hsum (the
# drag's length sums), mobilities (mob, mob0 at the step's start; mobt, mobt0 the
# tangential parts), g (the error estimate, and which of positions 0 or stress 1 set it),
# fb (F0 at the gas pressures' linearisation), eg (the gas pressures' error), the slots of
# each point's bubbles and their area gradients (slot_b, slot_g)
Points = namedtuple("Points", "vtab fx hsum mob g fb mob0 slot_b slot_g eg mobt mobt0 which")
# bubbles (nb): areas and pressures, the exact-area solve's residual and multipliers (err,
# mult), the gas pressures' linearisation (pold, shift, ra, inv_diag, a_end, dpe)
Bubbles = namedtuple("Bubbles", "areas pres err mult pold shift ra inv_diag a_end dpe")
# the implicit gas pressures' matrix K (rows of k_id, k_val, k_cnt entries, its diagonal) and
# the last step's pressure change: what ``arrays_in`` carries across calls with keep_gas; the
# area rates a step's solve predicts at its start (pred) and their drift (pressures.drift_rates)
GasMatrix = namedtuple("GasMatrix", "k_id k_val k_cnt kdiag dp_last pred drift")
Work = namedtuple("Work", "seg pt bub gas")


@njit(cache=True)
def _work(P, S, nb, k_width=1, degree=3):
    """Work arrays for P points, S segments, nb bubbles; K's rows ``k_width`` wide (1 + the
    most films a bubble has: a bubble's row holds itself and the bubbles across its films) and
    ``degree`` slots a point (the most segments at a point: the bubbles it borders). vtab is
    left for ``_vertex_table``."""
    P2 = (P, 2)
    return Work(
        Segments(
            np.empty(S), np.empty(S), np.empty(S), np.empty(S), np.empty(S), np.empty(S),
            np.empty(S), np.empty(S), np.empty(S), np.empty(S),
        ),
        Points(
            np.full((P, degree), -1, np.int64), np.empty(P), np.empty(P), np.empty(P),
            np.empty(P2), np.empty(P2), np.empty(P), np.empty((P, degree), np.int64),
            np.empty((P, degree, 2)), np.zeros(P2), np.zeros(P2), np.zeros(P2),
            np.zeros(1, np.int64),
        ),
        Bubbles(
            np.zeros(nb), np.zeros(nb), np.zeros(nb), np.zeros(nb), np.zeros(nb), np.zeros(nb),
            np.zeros(nb), np.zeros(nb), np.zeros(nb), np.zeros(nb),
        ),
        GasMatrix(
            np.empty((nb, k_width), np.int64), np.empty((nb, k_width)), np.zeros(nb, np.int64),
            np.zeros(nb), np.zeros(nb), np.zeros(nb), np.zeros(nb),
        ),
    )  # fmt: skip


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
    _vertex_table(mesh, w.pt.vtab)
    for b in range(nb):
        w.bub.pres[b] = pressure_out[b]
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
        w.pt.hsum.shape[0] >= P
        and w.seg.dx.shape[0] >= S
        and w.pt.vtab.shape[1] >= degree
        and w.gas.k_id.shape[1] >= k_width
    )


@njit(cache=True)
def arrays_in(room, mesh, P, S, nb, pressure_out, keep_gas):
    """``arrays`` for a mesh that fits ``room`` (``fits``): its arrays' leading parts, set as
    ``arrays`` sets fresh ones (the rows of a vertex table wider than needed end in -1, K's
    rows and the point slots wider than needed stay unused: the same values in the same
    order; w.pt.eg, zero in fresh arrays, is written by ``gas_error`` before each read with the
    gas pressures implicit and never written otherwise). keep_gas: K and the last pressure
    change carried over (as ``keep_gas``)."""
    r, rs, _ = room
    seg, pt, bub, gas = r.seg, r.pt, r.bub, r.gas
    w = Work(
        Segments(
            seg.dx[:S], seg.dy[:S], seg.ln[:S], seg.gam[:S], seg.tx[:S], seg.ty[:S],
            seg.cs[:S], seg.mlow[:S], seg.dx0[:S], seg.dy0[:S],
        ),
        Points(
            pt.vtab[:P], pt.fx[:P], pt.hsum[:P], pt.mob[:P], pt.g[:P], pt.fb[:P],
            pt.mob0[:P], pt.slot_b[:P], pt.slot_g[:P], pt.eg[:P], pt.mobt[:P], pt.mobt0[:P],
            pt.which,
        ),
        bub,
        gas,
    )  # fmt: skip
    w.pt.vtab[:, :] = -1
    _vertex_table(mesh, w.pt.vtab)
    w.pt.which[0] = 0
    for b in range(nb):
        w.bub.areas[b] = 0.0
        w.bub.pres[b] = pressure_out[b]
        w.bub.err[b] = 0.0
        w.bub.mult[b] = 0.0
        w.bub.pold[b] = 0.0
        w.bub.shift[b] = 0.0
        w.bub.ra[b] = 0.0
        w.bub.inv_diag[b] = 0.0
        w.bub.a_end[b] = 0.0
        w.bub.dpe[b] = 0.0
        if not keep_gas:
            w.gas.dp_last[b] = 0.0
            w.gas.kdiag[b] = 0.0
            w.gas.k_cnt[b] = 0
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
