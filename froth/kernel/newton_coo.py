"""The Newton solver's sparse assembly (``froth.kernel.minimize``), in numba: the reduced
Hessian's COO triplets (``hessian_coo``) and those of a matrix with one vector per segment end
(``end_coo``: the reduced area Jacobian, the components' length gradients), each projected on
the points' DOF basis vectors. Kept apart from minimize.py so that the solver's Python can
change without recompiling the kernels (froth._numba_cache keys the cache on the files with
numba functions).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _triplets(n):
    """Room for ``n`` COO triplets (rows, cols, vals): filled from the front, and the first k
    (the count filled) of each returned, by hessian_coo and end_coo."""
    return np.empty(n, np.int64), np.empty(n, np.int64), np.empty(n)


@njit(cache=True)
def hessian_coo(seg_a, seg_b, dof, basis, d, length, gam, f2, w):
    """COO triplets of the reduced Hessian: per segment the 4x4 block [[Q, -Q], [-Q, Q]],
    Q = gamma (I - u u^T)/l + F'' u u^T, plus the area block w M in (a, b) and w M^T in (b, a)
    (M = [[0, 1], [-1, 0]]), each projected on the DOF basis vectors of its two points."""
    S = len(seg_a)
    rows, cols, vals = _triplets(16 * S)
    k = 0
    for s in range(S):
        ux = d[s, 0] / length[s]
        uy = d[s, 1] / length[s]
        inv = 1.0 / length[s]
        qxx = gam[s] * (1 - ux * ux) * inv + f2[s] * ux * ux
        qyy = gam[s] * (1 - uy * uy) * inv + f2[s] * uy * uy
        qxy = -gam[s] * ux * uy * inv + f2[s] * ux * uy
        for e1 in range(2):
            i = seg_a[s] if e1 == 0 else seg_b[s]
            for e2 in range(2):
                j = seg_a[s] if e2 == 0 else seg_b[s]
                sgn = 1.0 if e1 == e2 else -1.0
                for ka in range(2):
                    ri = dof[i, ka]
                    if ri < 0:
                        continue
                    x0 = basis[i, ka, 0]
                    x1 = basis[i, ka, 1]
                    for kb in range(2):
                        cj = dof[j, kb]
                        if cj < 0:
                            continue
                        y0 = basis[j, kb, 0]
                        y1 = basis[j, kb, 1]
                        v = sgn * (x0 * (qxx * y0 + qxy * y1) + x1 * (qxy * y0 + qyy * y1))
                        if e1 != e2:
                            cross = x0 * y1 - x1 * y0
                            v += w[s] * cross if e1 == 0 else -w[s] * cross
                        rows[k] = ri
                        cols[k] = cj
                        vals[k] = v
                        k += 1
    return rows[:k], cols[:k], vals[:k]


@njit(cache=True)
def end_coo(seg_a, seg_b, dof, basis, vec_a, vec_b, col):
    """COO triplets of a (n, k) matrix from per-segment vectors at each end: entry (dof of
    end e, col[s]) = basis . vec_e[s], none where col[s] < 0."""
    S = len(seg_a)
    rows, cols, vals = _triplets(4 * S)
    k = 0
    for s in range(S):
        if col[s] < 0:
            continue
        for e in range(2):
            p = seg_a[s] if e == 0 else seg_b[s]
            for kk in range(2):
                r = dof[p, kk]
                if r < 0:
                    continue
                if e == 0:
                    v = basis[p, kk, 0] * vec_a[s, 0] + basis[p, kk, 1] * vec_a[s, 1]
                else:
                    v = basis[p, kk, 0] * vec_b[s, 0] + basis[p, kk, 1] * vec_b[s, 1]
                rows[k] = r
                cols[k] = col[s]
                vals[k] = v
                k += 1
    return rows[:k], cols[:k], vals[:k]
