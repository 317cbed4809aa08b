"""The minimiser's full-space references, written plainly from the same formulas as the
solver's reduced COO assembly (froth.kernel.minimize): tests hold the one to the other.
Each is a method of ``minimize._Model`` (assigned there), so ``self`` is the model. They see
no walls: a wall chord's push at a sliding end (docs/equilibrium.md, "Walls") is the
solver's alone, checked by central differences (tests/test_newton_walls.py)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # (imported where used: as froth.kernel.minimize does)
    import scipy.sparse as sp


def area_jacobian(self, d) -> sp.csr_matrix:
    """(2P, B) sparse: column b is grad A_b (the variational 0.5 rot(segment) per end).
    Full-space reference (tests); the solver assembles ``area_jacobian_r``."""
    a2, b2 = 2 * self.a, 2 * self.b
    hx, hy = 0.5 * d[:, 1], -0.5 * d[:, 0]
    rows, cols, vals = [], [], []
    for side, sign in ((self.left, 1.0), (self.right, -1.0)):
        m = side >= 0
        c = side[m]
        for r, v in ((a2[m], hx[m]), (a2[m] + 1, hy[m]), (b2[m], hx[m]), (b2[m] + 1, hy[m])):
            rows.append(r)
            cols.append(c)
            vals.append(sign * v)
    import scipy.sparse as sp

    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(2 * self.P, self.B),
    )


def length_gradients(self, d, length) -> sp.csr_matrix:
    """(2P, C) sparse: column c is the gradient of component c's total length.
    Full-space reference (tests); the solver assembles ``length_gradients_r``."""
    ux, uy = d[:, 0] / length, d[:, 1] / length
    a2, b2 = 2 * self.a, 2 * self.b
    rows = np.concatenate([a2, a2 + 1, b2, b2 + 1])
    cols = np.tile(self.comp, 4)
    vals = np.concatenate([-ux, -uy, ux, uy])
    import scipy.sparse as sp

    return sp.csr_matrix((vals, (rows, cols)), shape=(2 * self.P, self.n_comp))


def hessian(self, d, length, gam, f2, area_w) -> sp.csr_matrix:
    """(2P, 2P) sparse Hessian: per segment gamma d2l/dx2 + F'' (dl/dx)(dl/dx)^T, plus
    sum_b area_w[b] d2A_b/dx2 (constant per-segment blocks of the shoelace formula).
    Full-space reference (tests); the solver assembles ``hessian_r``. Units: gamma_eq /
    length (film part), pressure (area part)."""
    ux, uy = d[:, 0] / length, d[:, 1] / length
    inv = 1.0 / length
    qxx = gam * (1 - ux * ux) * inv + f2 * ux * ux
    qyy = gam * (1 - uy * uy) * inv + f2 * uy * uy
    qxy = -gam * ux * uy * inv + f2 * ux * uy
    a2, b2 = 2 * self.a, 2 * self.b
    rows, cols, vals = [], [], []
    for i, j, sgn in ((a2, a2, 1.0), (b2, b2, 1.0), (a2, b2, -1.0), (b2, a2, -1.0)):
        rows += [i, i, i + 1, i + 1]
        cols += [j, j + 1, j, j + 1]
        vals += [sgn * qxx, sgn * qxy, sgn * qxy, sgn * qyy]
    if area_w is not None and len(area_w):
        w = 0.5 * self.across(area_w)
        rows += [a2, a2 + 1, b2 + 1, b2]
        cols += [b2 + 1, b2, a2, a2 + 1]
        vals += [w, -w, w, -w]
    import scipy.sparse as sp

    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(2 * self.P, 2 * self.P),
    )


def hessian_r_numpy(self, basis, d, length, gam, f2, area_w):
    """The vectorised-numpy reference of ``hessian_r``."""
    ux, uy = d[:, 0] / length, d[:, 1] / length
    inv = 1.0 / length
    qxx = gam * (1 - ux * ux) * inv + f2 * ux * ux
    qyy = gam * (1 - uy * uy) * inv + f2 * uy * uy
    qxy = -gam * ux * uy * inv + f2 * ux * uy
    w = None
    if area_w is not None and len(area_w):
        w = 0.5 * self.across(area_w)
    rows, cols, vals = [], [], []
    for i, j, sgn in (
        (self.a, self.a, 1.0),
        (self.b, self.b, 1.0),
        (self.a, self.b, -1.0),
        (self.b, self.a, -1.0),
    ):
        for ka in (0, 1):
            bi = basis[i, ka]
            ri = self.dof[i, ka]
            for kb in (0, 1):
                bj = basis[j, kb]
                cj = self.dof[j, kb]
                m = (ri >= 0) & (cj >= 0)
                if not m.any():
                    continue
                x, y = bi[m], bj[m]
                v = sgn * (
                    x[:, 0] * (qxx[m] * y[:, 0] + qxy[m] * y[:, 1])
                    + x[:, 1] * (qxy[m] * y[:, 0] + qyy[m] * y[:, 1])
                )
                if w is not None and sgn < 0:
                    # area block (a, b) = w M, (b, a) = w M^T, M = [[0, 1], [-1, 0]]
                    cross = x[:, 0] * y[:, 1] - x[:, 1] * y[:, 0]
                    v = v + (w[m] * cross if i is self.a else -w[m] * cross)
                rows.append(ri[m])
                cols.append(cj[m])
                vals.append(v)
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
