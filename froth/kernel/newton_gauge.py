"""The gauge of a film point's place along its film in Newton at Ê = 0 with walls
(``froth.kernel.minimize``, its ``plain`` case with interior points in 2D; docs/physics.md,
"Walls at Ê = 0", and docs/equilibrium.md, "Walls").

    films_to_space(model, pos) -> (F',) the films whose interior points are respaced
    equidistribute(model, pos, films) -> (P, 2) positions, those films' points respaced

With uniform tension along a film, an interior point's force along its chord is
F_p . t = gamma0 (l+ - l-)(1 - cos theta) / |p+ - p-|, so at rest every point where the film
bends (theta != 0) has l+ = l-: the rest state's films have equal chords. The force that
sets the spacing is second order in the turning angle (exactly zero on a straight film), and
Newton, started from an uneven spacing (the dynamics' relax, a split's midpoint), must move
points a good part of a segment along modes whose stiffness is ~theta^2 times the normal
one: far outside the region where its quadratic model holds, so the damping and the trust
radius took ~1,500 iterations (traced in docs/physics.md). Respacing each film to equal
chords along its own polygon before Newton puts the points at the rest state's spacing at
once (the new polygon is inscribed in the old one: the shape moves by at most kappa l^2 / 8
along the normals, which Newton's stiff normal modes take in a few iterations), and what is
left along the films is the small tangential change that the shapes' own change induces.

Only a film of uniform tension whose interior points are all free in 2D is respaced (wall
pieces, films with held or fixed points inside, per-edge tensions are left as they are),
and only if its chords are not equal already (a foam at rest keeps its points bit for bit).
Units as minimize's: lengths.
"""

from __future__ import annotations

import numpy as np

# a film whose segment lengths spread by less than this x their mean is at the rest state's
# spacing already: its force along the chords, below gamma0 UNEVEN (1 - cos theta), is far
# under any residual asked, and respacing it would only move its points by rounding
UNEVEN = 1e-12
CHORD_SWEEPS = 3  # equidistribute's sweeps from equal arc length to equal chords


def films_to_space(model, pos: np.ndarray) -> np.ndarray:
    """(F',) the indices of the films whose interior points ``equidistribute`` moves: at
    least one interior point, all of them moving in 2D (``model.move2``), one tension
    gamma0 > 0 on every segment, not a wall piece, and not equally spaced already (segment
    lengths spread by more than UNEVEN x their mean: a film at the rest state's spacing keeps
    its points, bit for bit)."""
    foam = model.foam
    start = foam.film_start
    nseg = np.diff(start)
    F = len(nseg)
    free = np.zeros(model.P, bool)
    free[model.move2] = True
    free &= ~foam.is_vertex
    seg_film = np.repeat(np.arange(F), nseg)
    # every segment but a film's last ends at an interior point of the film, where the next
    # segment leaves
    inside = np.ones(model.S, bool)
    inside[start[1:] - 1] = False
    s_in = np.flatnonzero(inside)
    inner_ok = np.ones(F, bool)
    chained = model.b[s_in] == model.a[s_in + 1]  # (a film's segments head to tail)
    np.logical_and.at(inner_ok, seg_film[s_in], free[model.b[s_in]] & chained)
    d, length = model.seg(pos)
    lmin = np.full(F, np.inf)
    lmax = np.zeros(F)
    np.minimum.at(lmin, seg_film, length)
    np.maximum.at(lmax, seg_film, length)
    uneven = lmax - lmin > UNEVEN * np.bincount(seg_film, length, F) / np.maximum(nseg, 1)
    lo = np.full(F, np.inf)
    hi = np.full(F, -np.inf)
    np.minimum.at(lo, seg_film, model.gamma0)
    np.maximum.at(hi, seg_film, model.gamma0)
    ok = (nseg >= 2) & inner_ok & uneven & (lo == hi) & (lo > 0)
    if model.walls is not None:
        wall = np.zeros(F, bool)
        np.logical_or.at(wall, seg_film, model.walls.seg_wall)
        ok &= ~wall
    return np.flatnonzero(ok)


def _locate(knots, q):
    """(F, k) the interval of each query q (F, k) in its row's increasing knots (F, m + 1):
    i with knots[i] <= q < knots[i + 1], clipped to 0 .. m - 1."""
    i = np.sum(knots[:, None, 1:] <= q[:, :, None], axis=2)
    return np.minimum(i, knots.shape[1] - 2)


def _interp(x, y, q):
    """Row-wise piecewise-linear interpolation of (F, m + 1) knots (x increasing, y) at the
    (F, k) queries q; a zero-width interval (a padded row's tail) gives its left value."""
    rows = np.arange(x.shape[0])[:, None]
    i = _locate(x, q)
    w = x[rows, i + 1] - x[rows, i]
    t = np.where(w > 0, (q - x[rows, i]) / np.where(w > 0, w, 1.0), 0.0)
    return y[rows, i] + t * (y[rows, i + 1] - y[rows, i])


def equidistribute(model, pos: np.ndarray, films: np.ndarray) -> np.ndarray:
    """(P, 2) a copy of ``pos`` with the interior points of each film in ``films`` (indices)
    moved along the film's polygon so that its chords are equal (the rest state's spacing;
    the ends stay). The points start at equal arc length along the polygon and are moved
    along it, CHORD_SWEEPS times, to equal fractions of the total chord length (each sweep
    takes the chords' spread from O(theta^2) down by about theta^2 again); a film whose
    chords are equal already is its own respacing. Periodic segments are followed through
    their wrap shifts (points move by displacements, so each keeps its own image). All films
    at once, each padded to the longest's segments."""
    out = pos.copy()
    if not len(films):
        return out
    d, length = model.seg(pos)
    start = model.foam.film_start[films]
    n = model.foam.film_start[films + 1] - start  # (F,) segments of each film
    m = int(n.max())
    F = len(films)
    j = np.arange(m)
    real = j[None, :] < n[:, None]  # (F, m)
    idx = np.where(real, start[:, None] + j[None, :], 0)
    # each film unwrapped from its first point: arc length and position at each of its m + 1
    # points (a padded row repeats its last point)
    arc = np.zeros((F, m + 1))
    arc[:, 1:] = np.cumsum(np.where(real, length[idx], 0.0), axis=1)
    xy = np.zeros((F, m + 1, 2))
    xy[:, 1:] = np.cumsum(np.where(real[:, :, None], d[idx], 0.0), axis=1)
    total = arc[:, -1:]
    frac = np.minimum(np.arange(m + 1)[None, :] / n[:, None], 1.0)  # (F, m + 1)
    s = total * frac  # the new points' arc lengths, ends included
    for _ in range(CHORD_SWEEPS):
        q = np.stack([_interp(arc, xy[:, :, k], s) for k in (0, 1)], axis=2)
        chord = np.zeros((F, m + 1))
        chord[:, 1:] = np.cumsum(np.hypot(*np.moveaxis(np.diff(q, axis=1), 2, 0)), axis=1)
        s = _interp(chord, s, chord[:, -1:] * frac)
        s[:, 0] = 0.0
        s[:, -1:] = total
    new = np.stack([_interp(arc, xy[:, :, k], s) for k in (0, 1)], axis=2)
    inner = j[None, 1:] < n[:, None]  # (F, m - 1): interior point j (1 .. n - 1)
    moved = new[:, 1:m] - xy[:, 1:m]
    points = model.b[idx[:, : m - 1]]
    out[points[inner]] += moved[inner]
    return out
