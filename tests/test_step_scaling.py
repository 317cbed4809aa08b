"""Steps independent of the foam's size: in a foam of many films a T1 no
longer shortens every point's step (docs/physics.md, "Local events at step ends")."""

from __future__ import annotations

import io

import numpy as np
import pytest

from froth.interp.session import Session
from froth.kernel import areas, control, protocols, rkc, run_rkc
from froth.settings import Settings


def _session() -> Session:
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.settings.progress = False
    return s


def _one_film_shrinking():
    """A honeycomb (every vertex 120 degrees) of one-segment films 0.04 long, with one vertex
    moving at speed 1 along one film towards the film's other end, every other point at rest:
    that film shrinks at rate 1 and the vertex's two other films grow (at rate 1/2)."""
    s = _session()
    s.run("honeycomb 4 4 area 0.0041569")  # side 0.04 = sqrt(2 A / (3 sqrt 3))
    foam = s.foam
    run = protocols.Run(foam, Settings(), None, None, "test")
    mesh = run._mesh()
    prm = run._params(0, 0.0, 0.0, 0.0, 0.0, 0.0)
    S = len(foam.seg_a)
    dx, dy, ln = np.empty(S), np.empty(S), np.empty(S)
    areas.segments(foam.pos, foam.seg_a, foam.seg_b, foam.seg_wrap, foam.periods, dx, dy, ln)
    f = int(np.flatnonzero(mesh.seg_single == 1)[0])
    vel = np.zeros_like(foam.pos)
    b = foam.seg_b[f]
    vel[b] = [-dx[f] / ln[f], -dy[f] / ln[f]]  # towards the film's start
    return mesh, prm, foam.pos, vel, dx, dy, ln, ln[f], float(prm.l_min)


def test_a_film_heading_for_its_t1_cuts_the_step_only_where_it_lands():
    mesh, prm, pos, vel, dx, dy, ln, length, l_min = _one_film_shrinking()
    assert abs(length - 0.04) < 1e-4 and l_min == 0.021
    # T1s at step ends (slack -1 and the floor of a foam of many films): the film is held only
    # so that it keeps T1_SHRINK_FLOOR l_min, as any segment: at rate 1 a step of length -
    # 0.25 l_min (exact up to the rounding of the rate: 1e-12)
    floor = run_rkc.T1_SHRINK_FLOOR
    h = control.shrink_limit(mesh, prm, 0.0, pos, vel, dx, dy, ln, -1.0, floor)
    assert h == pytest.approx(length - floor * l_min, rel=1e-12)
    # without the floor (a foam of few films) the half-length rule: length / 2
    h_half = control.shrink_limit(mesh, prm, 0.0, pos, vel, dx, dy, ln, -1.0, 0.0)
    assert h_half == pytest.approx(0.5 * length, rel=1e-12)
    # landing (a small foam, or set steps): the step ends a slack of the gap past l_min
    h_set = control.shrink_limit(mesh, prm, 0.0, pos, vel, dx, dy, ln, control.T1_LOCATE, 0.0)
    gap = length - l_min
    assert h_set == pytest.approx(
        gap * (1 + control.T1_LOCATE) + control.T1_OVERSHOOT * l_min, rel=1e-12
    )
    # and with every point at rest nothing limits the step
    assert control.shrink_limit(mesh, prm, 0.0, pos, 0 * vel, dx, dy, ln, -1.0, 0.25) == 1e300


def test_the_shrink_is_checked_after_the_step_where_t1s_are_at_step_ends():
    # rkc.shrink_after: the film 0.04 long, its end vertex moved a distance d towards its start
    # (every other point still). The bound is the least of half its length and the floor
    # T1_SHRINK_FLOOR l_min = 0.00525; a step that ends above it stands (1.0), one that ends
    # below it, or turned round, is retried at SHRINK_AFTER_CUT of the way to the bound at the
    # step's mean rate: 0.9 (0.04 - 0.00525) / d (exact but for rounding: 1e-12)
    mesh, prm, pos, vel, dx, dy, ln, length, l_min = _one_film_shrinking()
    floor = run_rkc.T1_SHRINK_FLOOR * l_min
    same = _session()
    same.run("honeycomb 4 4 area 0.0041569")  # (the helper's foam: its box)
    box = same.foam.periods
    f = int(np.flatnonzero(mesh.seg_single == 1)[0])
    for d, want in ((0.03, 1.0), (0.038, 0.9 * (length - floor) / 0.038),
                    (0.05, 0.9 * (length - floor) / 0.05)):  # fmt: skip
        end = pos + d * vel  # (vel: unit speed along the film, at its end vertex only)
        ex, ey, el = np.empty_like(dx), np.empty_like(dy), np.empty_like(ln)
        areas.segments(end, mesh.seg_a, mesh.seg_b, mesh.seg_wrap, box, ex, ey, el)
        assert el[f] == pytest.approx(abs(length - d), rel=1e-9)
        got = rkc.shrink_after(mesh, pos, box, ex, ey, floor)
        assert got == pytest.approx(want, rel=1e-12), (d, got, want)


def test_a_step_that_takes_a_bubble_below_half_its_area_is_retried():
    # rkc.area_after, with the shrink checked after the step: a bubble may lose at most
    # AREA_AFTER_KEEP = half its area in one step. The honeycomb's areas (0.0041569 each: the
    # sums of its segment vectors, to 1e-9) and one bubble's end area set to a share q of
    # them: q >= 1/2 stands (1.0); below it the step is retried at SHRINK_AFTER_CUT of the way
    # to half its area at the step's mean rate, 0.9 x 0.5 / (1 - q), exact but for rounding
    # (1e-12), down to the floor 0.1 (inside out many times over: q = -10)
    s = _session()
    s.run("honeycomb 4 4 area 0.0041569")
    foam = s.foam
    mesh = protocols.Run(foam, Settings(), None, None, "test")._mesh()
    S, nb = len(foam.seg_a), len(mesh.bubble_start) - 1
    dx, dy, ln = np.empty(S), np.empty(S), np.empty(S)
    areas.segments(foam.pos, foam.seg_a, foam.seg_b, foam.seg_wrap, foam.periods, dx, dy, ln)
    a0 = np.empty(nb)
    areas.areas_from_d(dx, dy, foam.pos, mesh.seg_a, mesh.seg_b, mesh.film_start,
                       mesh.bubble_start, mesh.bubble_film, mesh.bubble_sign, a0)  # fmt: skip
    assert nb == 16 and a0 == pytest.approx(np.full(nb, 0.0041569), rel=1e-9)
    for q, want in ((1.5, 1.0), (1.0, 1.0), (0.5, 1.0), (0.36, 0.9 * 0.5 / 0.64),
                    (-0.1, 0.9 * 0.5 / 1.1), (-10.0, 0.1)):  # fmt: skip
        a1 = a0.copy()
        a1[5] = q * a0[5]
        got = rkc.area_after(a0, a1)
        assert got == pytest.approx(want, rel=1e-12), (q, got, want)
    # the worst bubble sets the share; a bubble of no area at the start is not one
    a1 = a0.copy()
    a1[2], a1[7] = 0.4 * a0[2], 0.2 * a0[7]
    assert rkc.area_after(a0, a1) == pytest.approx(0.9 * 0.5 / 0.8, rel=1e-12)
    assert rkc.area_after(np.zeros(3), -np.ones(3)) == 1.0


def test_which_foams_do_their_t1s_at_step_ends():
    # one T1 weighs 1 / films of the stress; it is landed on while that is at least the local
    # tolerance (a tenth of accuracy): the paper's foams (section 3.1: 960 films; section 4:
    # 300) at every accuracy up to 1e-2, and at the default accuracy every foam of fewer than
    # 10,000 films (3,333 bubbles); a set step (no tolerance: inf) always lands
    assert not protocols.local_events(960, 1e-4)
    assert not protocols.local_events(960, run_rkc.RKC_LOCAL_FRACTION * 1e-2)
    assert not protocols.local_events(300, 3e-3)
    assert not protocols.local_events(9_999, 1e-4)
    assert protocols.local_events(10_000, 1e-4)
    assert protocols.local_events(30_000, 1e-4)  # 10,000 bubbles
    assert not protocols.local_events(10**9, float("inf"))


def test_the_shears_steps_do_not_grow_with_the_foam_when_its_t1s_are_local():
    # At accuracy 1e-2 (local tolerance 1e-3) foams of 334 bubbles and more do their T1s at
    # step ends. voronoi N seed 1 area 0.09, relax 0.5, shear 0.3 rate 1 (measured: 76
    # steps at N = 400 and 88 at 1,600; 148 at 1,600 when every T1 lands, as before). The
    # bounds: the four times larger foam within 20% of the small one's steps, and a quarter
    # fewer steps than the same shear landing on each of its ~45 T1s.
    steps = {}
    for n in (400, 1600):
        s = _session()
        s.run(f"set accuracy 1e-2\nvoronoi {n} seed 1 area 0.09\nrelax 0.5")
        out = s.run("shear 0.3 rate 1")[-1]
        steps[n] = out["steps"]
        if n == 1600:
            assert out["t1"] >= 30  # the large foam does have its T1s
            landed = _session()
            landed.run(f"set accuracy 1e-2\nvoronoi {n} seed 1 area 0.09\nrelax 0.5")
            old = run_rkc.local_events  # (the RKC driver reads it)
            run_rkc.local_events = lambda n_films, accuracy: False
            try:
                steps["landed"] = landed.run("shear 0.3 rate 1")[-1]["steps"]
            finally:
                run_rkc.local_events = old
    assert 60 <= steps[400] <= 100, steps  # at least the strain cap's 60
    assert steps[1600] <= 1.2 * steps[400], steps
    assert steps[1600] <= 0.75 * steps["landed"], steps
