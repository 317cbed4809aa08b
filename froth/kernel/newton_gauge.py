"""The gauge of a film point's place along its film in Newton at Ê = 0 with walls
(``froth.kernel.minimize``, its ``plain`` case with interior points in 2D; docs/physics.md,
"Walls at Ê = 0", and docs/equilibrium.md, "Walls").

    films_to_space(model) -> (F',) the films whose interior points may be respaced
    equidistribute(model, pos, films) -> (P, 2) positions, those films' points respaced

With uniform tension along a film, an interior point's force along its chord is
F_p . t = gamma0 (l+ - l-)(1 - cos theta) / |p+ - p-|, so at rest every point where the film
bends (theta != 0) has l+ = l-: the rest state's films are equally spaced. The force that
sets the spacing is second order in the turning angle (exactly zero on a straight film), and
Newton, started from an uneven spacing (the dynamics' relax, a split's midpoint), must move
points a good part of a segment along modes whose stiffness is ~theta^2 times the normal
one: far outside the region where its quadratic model holds, so the damping and the trust
radius take ~1,500 iterations. Respacing each film at equal arc length along its polygon
before Newton puts the points at the rest state's spacing at once (the new polygon is
inscribed in the old one: the shape moves by at most kappa l^2 / 8 along the normals, which
Newton's stiff normal modes take in a few iterations), and what is left along the films is
the small tangential change the shapes' own change induces.

Only a film of uniform tension whose interior points are all free in 2D is respaced (wall
pieces, films with held or fixed points inside, per-edge tensions are left as they are).
Units as minimize's: lengths.
"""

from __future__ import annotations

import numpy as np


def films_to_space(model) -> np.ndarray:
    """(F',) the indices of the films whose interior points ``equidistribute`` may move: at least one
    interior point, all of them moving in 2D (``model.move2``), one tension gamma0 > 0 on
    every segment, not a wall piece."""
    foam = model.foam
    start = foam.film_start
    nseg = np.diff(start)
    F = len(nseg)
    free = np.zeros(model.P, bool)
    free[model.move2] = True
    free &= ~foam.is_vertex
    seg_film = np.repeat(np.arange(F), nseg)
    # every segment but a film's last ends at an interior point of the film
    last = np.zeros(model.S, bool)
    last[start[1:] - 1] = True
    inner_ok = np.ones(F, bool)
    np.logical_and.at(inner_ok, seg_film[~last], free[model.b[~last]])
    lo = np.full(F, np.inf)
    hi = np.full(F, -np.inf)
    np.minimum.at(lo, seg_film, model.gamma0)
    np.maximum.at(hi, seg_film, model.gamma0)
    ok = (nseg >= 2) & inner_ok & (lo == hi) & (lo > 0)
    if model.walls is not None:
        wall = np.zeros(F, bool)
        np.logical_or.at(wall, seg_film, model.walls.seg_wall)
        ok &= ~wall
    return np.flatnonzero(ok)


def equidistribute(model, pos: np.ndarray, films: np.ndarray) -> np.ndarray:
    """(P, 2) a copy of ``pos`` with the interior points of each film in ``films`` (indices)
    moved along the film's polygon to equal arc length between its two ends (the ends stay).
    Periodic segments are followed through their wrap shifts (points move by displacements,
    so each keeps its own image). All films at once, each padded to the longest's segments."""
    out = pos.copy()
    if not len(films):
        return out
    d, length = model.seg(pos)
    start = model.foam.film_start[films]
    n = model.foam.film_start[films + 1] - start  # (F,) segments of each film
    m = int(n.max())
    j = np.arange(m)
    real = j[None, :] < n[:, None]  # (F, m)
    idx = np.where(real, start[:, None] + j[None, :], 0)
    ll = np.where(real, length[idx], 0.0)
    dd = np.where(real[:, :, None], d[idx], 0.0)
    # each film unwrapped from its first point: arc length and position at each point
    cum = np.cumsum(ll, axis=1)  # (F, m): at the end of each segment
    xy = np.cumsum(dd, axis=1)
    inner = j[None, : m - 1] < (n - 1)[:, None]  # (F, m - 1): interior point j + 1
    target = cum[:, -1:] * (j[None, 1:] / n[:, None])
    # the segment each target falls in, and how far along it
    k = np.sum(cum[:, None, :] <= target[:, :, None], axis=2)
    k = np.minimum(k, (n - 1)[:, None])
    rows = np.arange(len(films))[:, None]
    before = np.where(k > 0, cum[rows, k - 1], 0.0)
    at = np.where(k[:, :, None] > 0, xy[rows, k - 1], 0.0)
    frac = (target - before) / ll[rows, k]
    new = at + frac[:, :, None] * dd[rows, k]
    moved = new - xy[:, : m - 1]
    points = model.b[idx[:, : m - 1]]
    out[points[inner]] += moved[inner]
    return out
