"""The invariants of a Foam, checked: ``validate(foam)`` raises FrothError naming the first
one that is broken (and returns None when all hold).

In order: the arrays' shapes and index ranges; positions finite, surfactant masses and
tensions positive and finite; segments contiguous along their films (``seg_b[s] ==
seg_a[s + 1]``), films ending at vertices and interior points on exactly two segments, free
vertices on three films; no wraps without a torus; every film in at most one bubble loop
forwards (its left bubble) and one backwards (its right bubble), exactly one each on a torus;
every loop closed, point to point and through its wraps; V - E + F = 0 on a torus; bubble and
target areas positive, the areas tiling the box on a torus. With walls (``foam.constraints``):
a wall piece has no tension and the outside on one side, a vertex held on a wall may end any
number of films, and every point on a wall is on its curve (to WALL_TOL x the scene's size).

For tests and users after any change to a foam; ``build_foam`` checks the same things of a
datafile with the datafile's own locations.
"""

from __future__ import annotations

import numpy as np

from froth.errors import FrothError
from froth.mesh.build import AREA_SUM_RTOL
from froth.mesh.constraints import distance, point_con
from froth.mesh.foam import Foam
from froth.mesh.geometry import bubble_areas

__all__ = ["validate"]

WALL_TOL = 1e-9  # a point on a wall is held there by a Newton snap, exact to rounding


def _fail(message: str) -> None:
    raise FrothError(f"invalid foam: {message}")


def _first(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


def validate(foam: Foam, *, area_rtol: float = AREA_SUM_RTOL) -> None:
    """Check every invariant of ``foam``; raise FrothError naming the first broken one.

    ``area_rtol`` is the relative precision to which the bubble areas must add up to the box
    area on a torus (rounding in the shoelace sums is ~1e-16 a term).
    """
    _shapes(foam)
    _values(foam)
    _films(foam)
    _loops(foam)
    _areas(foam, area_rtol)
    if foam.constraints is not None:
        _walls(foam)


def _walls(foam: Foam) -> None:
    c = foam.constraints
    pieces = np.flatnonzero(c.film_con >= 0)
    bad = (foam.film_left[pieces] >= 0) == (foam.film_right[pieces] >= 0)
    if np.any(bad):
        _fail(f"wall piece {int(pieces[_first(bad)])} does not have the outside on one side")
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    scale = 1.0 + float(np.max(np.abs(foam.pos))) if foam.n_points else 1.0
    for p, k in zip(*np.nonzero(point >= 0), strict=True):
        d = distance(c, int(point[p, k]), float(foam.pos[p, 0]), float(foam.pos[p, 1]), foam.time)
        if not d <= WALL_TOL * scale:
            _fail(f"point {int(p)} is {d:.3g} off its wall (constraint index {point[p, k]})")


def _shapes(foam: Foam) -> None:
    P, S = len(foam.pos), len(foam.seg_a)
    F, B = len(foam.film_start) - 1, len(foam.bubble_start) - 1
    want = {
        "pos": (P, 2),
        "fixed": (P,),
        "is_vertex": (P,),
        "seg_b": (S,),
        "seg_wrap": (S, 2),
        "seg_mass": (S,),
        "film_tension": (F,),
        "film_left": (F,),
        "film_right": (F,),
        "bubble_sign": (len(foam.bubble_film),),
        "target_area": (B,),
    }
    for name, shape in want.items():
        got = np.shape(getattr(foam, name))
        if got != shape:
            _fail(f"{name} has shape {got}, not {shape}")
    if foam.periods is not None and np.shape(foam.periods) != (2, 2):
        _fail(f"periods has shape {np.shape(foam.periods)}, not (2, 2)")
    if F < 0 or foam.film_start[0] != 0 or foam.film_start[-1] != S:
        _fail(f"film_start must run from 0 to the {S} segments")
    if F and np.any(np.diff(foam.film_start) < 1):
        _fail(f"film {_first(np.diff(foam.film_start) < 1)} has no segment")
    if B < 0 or foam.bubble_start[0] != 0 or foam.bubble_start[-1] != len(foam.bubble_film):
        _fail(f"bubble_start must run from 0 to the {len(foam.bubble_film)} loop entries")
    if B and np.any(np.diff(foam.bubble_start) < 1):
        _fail(f"bubble {_first(np.diff(foam.bubble_start) < 1)} has no film")
    for name, hi in (("seg_a", P), ("seg_b", P), ("bubble_film", F)):
        a = np.asarray(getattr(foam, name))
        if len(a) and (a.min() < 0 or a.max() >= hi):
            _fail(f"{name} has an index outside 0..{hi - 1}")
    for name in ("film_left", "film_right"):
        a = np.asarray(getattr(foam, name))
        if len(a) and (a.min() < -1 or a.max() >= B):
            _fail(f"{name} has a bubble outside -1..{B - 1}")
    if len(foam.bubble_sign) and not np.all(np.abs(foam.bubble_sign) == 1):
        _fail(f"loop entry {_first(np.abs(foam.bubble_sign) != 1)} has a sign other than ±1")


def _values(foam: Foam) -> None:
    if not np.all(np.isfinite(foam.pos)):
        _fail(f"point {_first(~np.all(np.isfinite(foam.pos), axis=1))} has a non-finite position")
    bad = ~(np.isfinite(foam.seg_mass) & (foam.seg_mass > 0))
    if np.any(bad):
        s = _first(bad)
        _fail(f"segment {s} has surfactant mass {float(foam.seg_mass[s])!r}; it must be positive")
    bad = ~(np.isfinite(foam.film_tension) & (foam.film_tension > 0))
    if foam.constraints is not None:  # a wall piece's tension (its wall energy) may be 0
        bad &= ~((foam.constraints.film_con >= 0) & (foam.film_tension >= 0))
    if np.any(bad):
        f = _first(bad)
        _fail(f"film {f} has tension {float(foam.film_tension[f])!r}; it must be positive")
    if foam.periods is None:
        if np.any(foam.seg_wrap != 0):
            _fail(
                f"segment {_first(np.any(foam.seg_wrap != 0, axis=1))} wraps but there is no torus"
            )
    else:
        box = foam.box_area
        if not (np.all(np.isfinite(foam.periods)) and box > 0):
            _fail(f"the torus periods span an area of {float(box)!r}")


def _films(foam: Foam) -> None:
    S, P = foam.n_segments, foam.n_points
    last = foam.film_start[1:] - 1  # each film's last segment
    inner = np.ones(S, dtype=bool)
    inner[last] = False  # s and s + 1 in the same film
    broken = inner & (foam.seg_b != np.roll(foam.seg_a, -1))
    if np.any(broken):
        s = _first(broken)
        f = int(np.searchsorted(foam.film_start, s, side="right") - 1)
        _fail(
            f"film {f} is not contiguous: segment {s} ends at point {foam.seg_b[s]} but segment "
            f"{s + 1} starts at point {foam.seg_a[s + 1]}"
        )
    v0, v1 = foam.film_vertices()
    ends = np.concatenate([v0, v1])
    if len(ends) and not np.all(foam.is_vertex[ends]):
        p = int(ends[_first(~foam.is_vertex[ends])])
        _fail(f"point {p} ends a film but is not a vertex")
    interior = foam.seg_b[inner]
    if len(interior) and np.any(foam.is_vertex[interior]):
        p = int(interior[_first(foam.is_vertex[interior])])
        _fail(f"vertex {p} is inside a film")
    degree = np.bincount(np.concatenate([foam.seg_a, foam.seg_b]), minlength=P)
    film_ends = np.bincount(ends, minlength=P)
    bad = ~foam.is_vertex & (degree != 2)
    if np.any(bad):
        p = _first(bad)
        _fail(f"interior point {p} is on {degree[p]} segments, not 2")
    bad = foam.is_vertex & (degree == 0)
    if np.any(bad):
        _fail(f"vertex {_first(bad)} is on no film")
    held = foam.fixed.copy()
    if foam.constraints is not None:
        held |= foam.constraints.vertex_con[:, 0] >= 0
    bad = foam.is_vertex & ~held & (film_ends != 3)
    if np.any(bad):
        p = _first(bad)
        _fail(f"free vertex {p} ends {film_ends[p]} films; dry-foam vertices have three")


def _loops(foam: Foam) -> None:
    F, B = foam.n_films, foam.n_bubbles
    if B == 0:
        return
    fwd = foam.bubble_sign > 0
    n_fwd = np.bincount(foam.bubble_film[fwd], minlength=F)
    n_bwd = np.bincount(foam.bubble_film[~fwd], minlength=F)
    # (a channel, periodic with walls: a wall piece has the outside on one side)
    piece = foam.constraints.film_con >= 0 if foam.constraints is not None else np.zeros(F, bool)
    for name, n in (("forwards", n_fwd), ("backwards", n_bwd)):
        bad = ((n != 1) & ~piece) | (n > 1) if foam.torus else (n > 1)
        if np.any(bad):
            f = _first(bad)
            must = "exactly one" if foam.torus else "at most one"
            _fail(f"film {f} is in {n[f]} bubble loops {name}; it must be in {must}")
    owner = np.repeat(np.arange(B), np.diff(foam.bubble_start))
    left = np.full(F, -1, dtype=np.int64)
    right = np.full(F, -1, dtype=np.int64)
    left[foam.bubble_film[fwd]] = owner[fwd]
    right[foam.bubble_film[~fwd]] = owner[~fwd]
    for name, want, got in (("left", left, foam.film_left), ("right", right, foam.film_right)):
        if not np.array_equal(want, got):
            f = _first(want != got)
            _fail(f"film {f} has film_{name} {got[f]} but its loops say {want[f]}")
    # consecutive loop entries meet at a point, the last one back at the first
    v0, v1 = foam.film_vertices()
    films = foam.bubble_film
    start = np.where(fwd, v0[films], v1[films])
    end = np.where(fwd, v1[films], v0[films])
    nxt = np.arange(len(films)) + 1
    nxt[foam.bubble_start[1:] - 1] = foam.bubble_start[:-1]
    bad = end != start[nxt]
    if np.any(bad):
        k = _first(bad)
        _fail(
            f"the loop of bubble {owner[k]} does not close: film {films[k]} ends at point "
            f"{end[k]} but the next, film {films[nxt[k]]}, starts at point {start[nxt[k]]}"
        )
    if foam.torus:
        film_wrap = np.add.reduceat(foam.seg_wrap, foam.film_start[:-1], axis=0)
        wsum = np.add.reduceat(film_wrap[films] * foam.bubble_sign[:, None], foam.bubble_start[:-1])
        bad = np.any(wsum != 0, axis=1)
        if np.any(bad):
            b = _first(bad)
            _fail(
                f"the loop of bubble {b} does not close through its wraps (they add up to "
                f"{tuple(int(x) for x in wsum[b])}, not (0, 0))"
            )
        if foam.euler != 0 and foam.constraints is None:
            _fail(
                f"V - E + F = {foam.n_vertices} - {F} + {B} = {foam.euler}; on a torus it must be 0"
            )


def _areas(foam: Foam, rtol: float) -> None:
    if foam.n_bubbles == 0:
        if foam.torus and foam.n_segments:
            _fail("the torus has films but no bubbles to tile it")
        return
    bad = ~(np.isfinite(foam.target_area) & (foam.target_area >= 0))  # (0: a free bubble)
    if np.any(bad):
        b = _first(bad)
        _fail(
            f"bubble {b} has target area {float(foam.target_area[b])!r}; it must be positive "
            "(or 0: a free bubble)"
        )
    area = bubble_areas(foam)
    bad = ~(area > 0)
    if np.any(bad):
        b = _first(bad)
        _fail(f"bubble {b} has area {area[b]:.6g}; a bubble's area must be positive")
    if foam.torus and foam.constraints is None:  # (a channel's bubbles fill it, not its box)
        total, box = float(np.sum(area)), foam.box_area
        if not abs(total - box) <= rtol * box:
            _fail(
                f"the bubble areas add up to {total:.12g} but the box area is {box:.12g} "
                f"(relative difference {abs(total - box) / box:.3g} > {rtol:g})"
            )
