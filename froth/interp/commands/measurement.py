"""The measurements of the foam as it is: ``stress`` (Eq. 7), ``info``, ``energy``, ``areas``,
``t1`` (the swaps so far, or one forced) and ``profile`` (a Couette cell's velocity and torque
against r).

Each is registered with ``@command`` (froth.interp.commands.registry); its docstring is its
help page."""

from __future__ import annotations

import numpy as np

from froth.errors import FrothError
from froth.interp.commands.registry import command
from froth.interp.elements import ElementTable
from froth.interp.se_commands import force_t1
from froth.lang import args as A
from froth.mesh import geometry
from froth.mesh.constraints import centres, point_con


@command("stress", "the stress tensor of the films (paper's Eq. 7)")
def stress(ctx, a: A.NoArguments):
    """
    ## Syntax

        stress

    ## Examples

        stress

    ## Description

    The film part of the 2D stress tensor, Eq. 7 of Zaccagnino & Cox (2020):
    sigma_ij = (1/(n A_av)) sum_segments gamma l t_i t_j, normalised by gamma_eq/sqrt(A_av).
    Keys: `sxx`, `syy`, `sxy` with the actual tensions; `sxy_uniform` with every film at the
    length-weighted mean tension `gamma_av` (the paper's "geometric" stress); `strain`,
    `time`. Pressure only adds to the isotropic part and is left out.

    ## Restrictions

    Needs a foam.

    ## Related

    energy, info, record

    ## Default

    none
    """
    return ctx.session.stress()


@command("info", "counts, areas, polydispersity, surfactant mass, time and strain")
def info(ctx, a: A.NoArguments):
    """
    ## Syntax

        info

    ## Examples

        info

    ## Description

    Reports the foam: `vertices`, `films`, `bubbles`, `points`, `segments`, `euler`
    (V - E + F, 0 on a torus), `box_area`, `total_area` (sum of bubble areas),
    `mean_area`, `mu2` (polydispersity), `surfactant_mass`, `time`, `strain`, `t1`
    (T1 count) and `t2` (T2 count: bubbles that diffused away, docs/coarsening.md).

    ## Restrictions

    Needs a foam.

    ## Related

    areas, energy, stress, t1

    ## Default

    none
    """
    return ctx.session.info()


@command("energy", "total film energy: sum of tension times length")
def energy(ctx, a: A.NoArguments):
    """
    ## Syntax

        energy

    ## Examples

        energy

    ## Description

    The sum over segments of tension x length (key `energy`), with the tension of Eq. 6 at
    the current Ê (`set E_hat`); with Ê = 0 the total film length weighted by gamma_eq.

    ## Restrictions

    Needs a foam.

    ## Related

    stress, info

    ## Default

    none
    """
    return ctx.session.energy()


@command("areas", "every bubble's area, target area and the worst area error")
def areas(ctx, a: A.NoArguments):
    """
    ## Syntax

        areas

    ## Examples

        areas

    ## Description

    Keys: `areas` (list, bubble order), `target` (target areas), `mean`, `mu2` and
    `max_area_error` (largest |A - target|/target).

    ## Restrictions

    Needs a foam.

    ## Related

    info

    ## Default

    none
    """
    return ctx.session.areas()


@command("t1", "the number of T1 neighbour swaps so far, and their list; or force one")
def t1(ctx, a: A.T1):
    """
    ## Syntax

        t1
        t1 film[ID]

    ## Examples

        shear 1 rate 0.5
        t1
        honeycomb 2 2
        t1 film[1]
        print t1.count

    ## Description

    `t1` reports the swaps so far. Keys: `count` and `events`, each with `time`, `strain`,
    `film`, `lost` (the two bubbles that stopped touching) and `gained` (the two that now
    share the new film), as the ids of `film[i]` and `bubble[i]` (from 1), and `x`, `y`:
    where it happened (the midpoint of the film at the swap, which the swap turns about;
    on a torus not wrapped into the box).

    `t1 film[ID]` forces the neighbour swap of that film now, as the dynamics do when a
    film shrinks below `l_min`: the two bubbles on its sides stop touching and the two at
    its ends come to share a new film 1.2 `l_min` long, perpendicular to the old one at its
    midpoint; the surfactant of the films involved is conserved. A film of several segments
    (a curved film) is first collapsed to one straight segment between its two vertices,
    its interior points removed and their surfactant masses added (the film's mass is kept
    exactly); the remesher splits the new film again as it runs. The swap is added to the
    list `t1` reports and the result is that list.

    ## Restrictions

    Needs a foam. A forced swap is refused, with the reason, when it has no valid result:
    the film ends at a fixed vertex, is a loop, borders the outside
    or the same bubble twice, would leave a bubble with fewer than three sides, or the four
    bubbles around it are not distinct (a bubble would touch itself). Loading or generating
    a foam starts a new list. A swap renumbers nothing but the films' ends: film and bubble
    ids stay.

    ## Related

    info, shear, foreach

    ## Default

    none
    """
    elem = a.film
    if elem is not None:
        kind, index = ctx.element(elem)
        if kind != "film":
            raise FrothError(f"a T1 swaps a film, not a {kind}", ctx.loc(elem))
        force_t1(ctx, index, ctx.loc(elem))
    return ctx.session.t1()


def _profile_start(ctx, a, session, foam, channel: bool):
    """What `profile BINS` checks before it bins, for rings and for a channel alike: the
    number of bins, a `profile mark` of this foam (of a channel, if ``channel``), the same
    bubbles, and time since the mark. Returns (bins, the mark, the time since it)."""
    bins = ctx.integer(a.bins, "the number of bins", minimum=1)
    if bins > 1000:
        raise FrothError(f"profile takes at most 1000 bins, not {bins}", ctx.loc(a.bins))
    mark = session.profile_mark
    if mark is None or mark["foam"] is not foam or (channel and not mark.get("channel")):
        raise FrothError("profile BINS needs a `profile mark` of this foam first",
                         ctx.loc(a.meta), hint="profile mark")  # fmt: skip
    if len(mark["xy"]) != foam.n_bubbles:
        raise FrothError(
            f"the foam has {foam.n_bubbles} bubbles, and had {len(mark['xy'])} at the mark "
            "(a T2): the bubbles cannot be followed", ctx.loc(a.meta), hint="profile mark")  # fmt: skip
    dt = float(foam.time) - mark["time"]
    if not dt > 0:
        raise FrothError("no time has passed since `profile mark`", ctx.loc(a.meta),
                         hint="relax T between the mark and the profile")  # fmt: skip
    return bins, mark, dt


@command("profile", "a Couette cell's velocity and stress profile, in rings or across a channel")
def profile(ctx, a: A.Profile):
    """
    ## Syntax

        profile mark
        profile BINS [about N]

    ## Examples

        voronoi 200 seed 1 lloyd 5 annulus 1 2
        constraint[1].omega = 0.05
        relax 20
        profile mark
        relax 20
        profile 8

    ## Description

    The velocity profile across a circular Couette cell (docs/scenes.md, "Circular
    Couette"). `profile mark` remembers every bubble's centroid and the time. `profile BINS`
    then bins the bubbles by their distance r from the centre of circle N (constraint N;
    by default the first constraint that is a circle) into BINS rings of equal width between
    the nearest and farthest points of the foam, and reports per ring (lists, innermost
    first):

    - `r`: the ring's middle radius; `count`: the bubbles in it (by their mean distance
      from the centre, at the mark and now);
    - `v_theta`: their mean azimuthal velocity, r times the angle their centroid turned
      through since the mark (taken in (-pi, pi]) over the time since the mark;
      `omega`: the mean of that angle over the time;
    - `v_newtonian`: where the foam lies between two circles about the same centre and one
      of them turns (`constraint[N].omega`), the Newtonian fluid's profile between them,
      v = A r + B / r with the walls' speeds (no slip), at each `r`;
    - `torque`: the torque the foam outside the circle of radius `r` exerts on the foam
      inside it, now: the films' tensions where they cross it (the pressures push across it
      radially and turn nothing); `stress`: torque / (2 pi r^2), the shear stress
      sigma_r_theta that torque balance puts at r, without drag (`torque` is then the same
      at every r).

    Also `time` (since the mark), `centre` and `walls` (each constraint's torque, as
    `constraint[N].torque`). Each `profile BINS` since the mark also adds its torques to a
    mean: `samples` (how many), `torque_mean`, `stress_mean` and `walls_mean` (the same
    rings, to 1e-9: a call of other rings, or after the walls moved, starts its own
    mean). A flowing foam's torques come in bursts, T1 by T1: take the means over many.

    In a channel (a foam periodic along x between straight walls along it: `voronoi ...
    channel W`, `honeycomb ... channel`, a datafile's), `profile BINS` without `about` bins
    the bubbles by height instead, into BINS layers of equal thickness between the lowest and
    the highest wall (the plane Couette cell; docs/scenes.md, "Plane Couette"), and reports
    per layer (lists, lowest first):

    - `y`: the layer's middle height; `count`: the bubbles in it (by the mean of their
      centroid's height at the mark and now);
    - `v_x`: their mean velocity along x since the mark, each bubble's travel followed from
      profile to profile (the nearest image along the channel of its move since the last
      one);
    - `v_newtonian`: where both walls hold their film ends (`constraint[N].slip = 0`) and
      one moves (`constraint[N].vx`), the Newtonian fluid's profile between them, linear in
      y;
    - `t1`: the T1s since the mark in each layer, by the height of the film's midpoint (the
      T1 log's `y`);
    - `sxy`: the shear stress through the layer's middle height, the x force that the foam
      above the line exerts on the foam below it (the films' tensions where they cross it;
      the pressures push across it along y) over the channel's length, times sqrt(A_av) as
      `stress.sxy` is, so that the two compare; `walls`: the same for the bottom wall
      (fx / L) and the top wall (-fx / L). At rest, with no drag, `sxy` is the same at
      every height and equals both walls'.

    Also `time`, `length` (L) and `walls_y`; `samples`, `sxy_mean` and `walls_mean` as
    above. `profile BINS about N` in a channel with a circular obstacle bins in rings about
    it, as in an annulus.

    ## Restrictions

    Needs a foam with a circle constraint, or a channel; `profile BINS` needs a mark of the same foam
    (loading or generating one forgets it) with the same bubbles (a T2 since the mark is
    refused) and some time since it. Between the mark and the profile a bubble must turn by
    less than half a turn (in a channel: move by less than half its length from one
    profile to the next). 1 <= BINS <= 1000. A segment that crosses a circle twice (both
    ends outside it) does not count in its torque.

    ## Related

    info, t1, relax

    ## Default

    about: the first circle constraint; in a channel, layers across it
    """
    session = ctx.session
    foam = session.need_foam()
    if foam.constraints is None:
        raise FrothError(
            "profile bins the foam about a circle wall, and this foam has no constraints",
            ctx.loc(a.meta),
            hint="voronoi N seed S annulus R1 R2",
        )
    if foam.periods is not None and a.about is None:  # a channel: bins across it, in y
        return _channel_profile(ctx, a)
    ctr = centres(foam)
    circles = [i for i in range(len(ctr)) if np.all(np.isfinite(ctr[i]))]
    if a.about is not None:
        cid = ctx.integer(a.about, "the constraint")
        try:
            k = foam.constraints.index(cid)
        except KeyError:
            raise FrothError(f"there is no constraint {cid}", ctx.loc(a.about)) from None
        if k not in circles:
            raise FrothError(f"constraint {cid} is not a circle", ctx.loc(a.about))
    elif circles:
        k = circles[0]
    else:
        raise FrothError("profile: no constraint of this foam is a circle", ctx.loc(a.meta))
    cxy = ctr[k]
    table = ElementTable(session)
    now = np.column_stack([table.column("bubble", "x"), table.column("bubble", "y")]) - cxy
    if a.bins is None:
        session.profile_mark = {"foam": foam, "time": float(foam.time), "xy": now,
                                "about": k}  # fmt: skip
        return {"command": "profile", "mark": True, "time": float(foam.time),
                "bubbles": int(foam.n_bubbles)}  # fmt: skip
    bins, mark, dt = _profile_start(ctx, a, session, foam, channel=False)
    then = mark["xy"] + (ctr[mark["about"]] - cxy)
    turned = np.angle(np.exp(1j * (np.arctan2(now[:, 1], now[:, 0])
                                   - np.arctan2(then[:, 1], then[:, 0]))))  # fmt: skip
    r_b = 0.5 * (np.hypot(now[:, 0], now[:, 1]) + np.hypot(then[:, 0], then[:, 1]))
    rp = np.hypot(foam.pos[:, 0] - cxy[0], foam.pos[:, 1] - cxy[1])
    lo, hi = float(rp.min()), float(rp.max())
    edges = np.linspace(lo, hi, bins + 1)
    mid = 0.5 * (edges[:-1] + edges[1:])
    which = np.clip(np.searchsorted(edges, r_b, side="right") - 1, 0, bins - 1)
    count = np.bincount(which, minlength=bins)
    w = turned / dt
    omega = np.bincount(which, w, minlength=bins) / np.maximum(count, 1)
    v = np.bincount(which, w * r_b, minlength=bins) / np.maximum(count, 1)
    empty = count == 0
    omega[empty] = np.nan
    v[empty] = np.nan
    E_hat = float(session.settings.E_hat)
    T = geometry.torque_through(foam, E_hat, cxy, mid)
    walls = table.column("constraint", "torque")
    out = {"command": "profile", "time": dt, "centre": [float(cxy[0]), float(cxy[1])],
           "r": mid, "count": count, "v_theta": v, "omega": omega}  # fmt: skip
    # the Newtonian profile, where two concentric circles bound the foam and one turns
    same = [i for i in circles if np.allclose(ctr[i], cxy, rtol=0, atol=1e-9 * (1 + hi))]
    if len(same) == 2:
        radius = [float(np.median(rp[_on(foam, i)])) for i in same]
        (r1, w1), (r2, w2) = sorted((radius[j], foam.constraints.items[i].omega)
                                    for j, i in enumerate(same))  # fmt: skip
        if w1 != 0.0 or w2 != 0.0:
            # v = A r + B / r with v(r1) = w1 r1, v(r2) = w2 r2
            A_ = (w2 * r2 * r2 - w1 * r1 * r1) / (r2 * r2 - r1 * r1)
            B_ = (w1 - w2) * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1)
            out["v_newtonian"] = A_ * mid + B_ / mid
    # the torques' means over every `profile` of these rings since the mark (a foam that
    # flows carries drag in bursts, T1 by T1: one sample is noisy)
    acc = mark.setdefault("sums", {})
    key = (bins, k, round(lo, 9), round(hi, 9))  # (the walls: rounding apart)
    n_s, t_s, w_s = acc.get(key, (0, np.zeros(bins), np.zeros(len(walls))))
    acc[key] = (n_s + 1, t_s + T, w_s + walls)
    n_s, t_s, w_s = acc[key]
    out.update(torque=T, stress=T / (2 * np.pi * mid**2), walls=[float(x) for x in walls],
               samples=n_s, torque_mean=t_s / n_s, stress_mean=t_s / n_s / (2 * np.pi * mid**2),
               walls_mean=[float(x) for x in w_s / n_s])  # fmt: skip
    return out


def _channel_walls(foam) -> list[tuple[int, float]]:
    """The channel's straight walls along x: (constraint index, y) of every constraint whose
    points all lie on one height (to 1e-9 of the channel's length), lowest first."""
    c = foam.constraints
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    tol = 1e-9 * float(foam.periods[0, 0])
    out = []
    for i in range(len(c.items)):
        on = (point[:, 0] == i) | (point[:, 1] == i)
        if on.any() and np.ptp(foam.pos[on, 1]) <= tol:
            out.append((i, float(np.median(foam.pos[on, 1]))))
    return sorted(out, key=lambda w: w[1])


def shear_through(foam, E_hat: float, heights) -> np.ndarray:
    """(H,) the force along x, per length of the channel, that the foam above each line
    y = h exerts on the foam below it: sum of gamma t_x over the segments that cross the line,
    t the segment's unit vector pointing up, over the channel's length L. The pressures push
    across a line along y and add nothing. In a foam at rest it is the same at every height
    and equals the top wall's -fx / L and the bottom wall's fx / L; with the plates' drag it
    changes across the gap by the drag on the foam between."""
    d = foam.seg_vectors()
    ya = foam.pos[foam.seg_a, 1]
    yb = ya + d[:, 1]
    ln = np.hypot(d[:, 0], d[:, 1])
    pull = geometry.seg_tensions(foam, E_hat) * d[:, 0] / np.where(ln > 0, ln, 1.0)
    pull = np.where(yb > ya, pull, -pull)  # (t pointing up)
    out = np.zeros(len(heights))
    for k, h in enumerate(heights):
        cross = (np.minimum(ya, yb) < h) & (np.maximum(ya, yb) >= h)
        out[k] = float(np.sum(pull[cross]))
    return out / float(foam.periods[0, 0])


def _channel_profile(ctx, a) -> dict:
    """``profile`` in a channel (periodic along x, walls along it): bins in y (below)."""
    session = ctx.session
    foam = session.need_foam()
    walls = _channel_walls(foam)
    if len(walls) < 2:
        raise FrothError(
            "profile: this foam is periodic and has no two straight walls along x (a channel)",
            ctx.loc(a.meta),
            hint="voronoi N seed S area A channel W",
        )
    L = float(foam.periods[0, 0])
    table = ElementTable(session)
    now = np.column_stack([table.column("bubble", "x"), table.column("bubble", "y")])
    if a.bins is None:
        session.profile_mark = {"foam": foam, "time": float(foam.time), "xy": now,
                                "last": now.copy(), "moved": np.zeros(len(now)),
                                "t1s": len(foam.t1_log), "channel": True}  # fmt: skip
        return {"command": "profile", "mark": True, "time": float(foam.time),
                "bubbles": int(foam.n_bubbles)}  # fmt: skip
    bins, mark, dt = _profile_start(ctx, a, session, foam, channel=True)
    # each bubble's travel along x since the mark, followed from profile to profile (the
    # nearest image of its step since the last one: less than L / 2 each)
    step = now[:, 0] - mark["last"][:, 0]
    mark["moved"] = mark["moved"] + (step - L * np.round(step / L))
    mark["last"] = now.copy()
    y_b = 0.5 * (now[:, 1] + mark["xy"][:, 1])
    (i_lo, lo), (i_hi, hi) = walls[0], walls[-1]
    edges = np.linspace(lo, hi, bins + 1)
    mid = 0.5 * (edges[:-1] + edges[1:])
    which = np.clip(np.searchsorted(edges, y_b, side="right") - 1, 0, bins - 1)
    count = np.bincount(which, minlength=bins)
    vx = np.bincount(which, mark["moved"] / dt, minlength=bins) / np.maximum(count, 1)
    vx[count == 0] = np.nan
    t1y = np.array([e.y for e in foam.t1_log[mark["t1s"] :]], float)
    t1s = np.bincount(np.clip(np.searchsorted(edges, t1y, side="right") - 1, 0, bins - 1),
                      minlength=bins) if len(t1y) else np.zeros(bins, np.int64)  # fmt: skip
    scale = float(np.sqrt(geometry.mean_area(foam)))  # (stress.sxy's units, Eq. 7's)
    s = shear_through(foam, float(session.settings.E_hat), mid) * scale
    fx = table.column("constraint", "fx")
    wall_s = [float(fx[i_lo]) / L * scale, -float(fx[i_hi]) / L * scale]
    out = {"command": "profile", "time": dt, "y": mid, "count": count, "v_x": vx,
           "t1": t1s, "length": L, "walls_y": [lo, hi]}  # fmt: skip
    lo_c, hi_c = foam.constraints.items[i_lo], foam.constraints.items[i_hi]
    if not lo_c.slip and not hi_c.slip and (lo_c.vx != 0.0 or hi_c.vx != 0.0):
        out["v_newtonian"] = lo_c.vx + (hi_c.vx - lo_c.vx) * (mid - lo) / (hi - lo)
    acc = mark.setdefault("sums", {})
    key = (bins, round(lo, 9), round(hi, 9))
    n_s, s_s, w_s = acc.get(key, (0, np.zeros(bins), np.zeros(2)))
    acc[key] = (n_s + 1, s_s + s, w_s + wall_s)
    n_s, s_s, w_s = acc[key]
    out.update(sxy=s, walls=wall_s, samples=n_s, sxy_mean=s_s / n_s,
               walls_mean=[float(x) for x in w_s / n_s])  # fmt: skip
    return out


def _on(foam, i: int) -> np.ndarray:
    """The points on constraint i (a mask)."""
    c = foam.constraints
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    return (point[:, 0] == i) | (point[:, 1] == i)


@command("t2", "the number of T2s (bubbles that shrank away) so far, and their list")
def t2(ctx, a: A.NoArguments):
    """
    ## Syntax

        t2

    ## Examples

        voronoi 400 seed 3 area 0.09
        set diffusion 0.1
        relax 5
        t2
        print t2.count

    ## Description

    `t2` reports the T2s so far: the three-sided bubbles that gas diffusion (`set
    diffusion K`), or curvature alone for free grains (`help unset`), shrank below the T2
    threshold, (sqrt 3 / 4) `l_min`^2, and that were removed, their three films joined at
    one vertex; and the lenses (two-sided bubbles, left where a three-sided bubble went
    beside another) below 1.75 `l_min`^2, removed with their two outer films joined into one
    (docs/coarsening.md). A wall piece is a side: a bubble on a wall goes too, its films
    joined into one film ending on the wall (a wall triangle), its wall piece left to its
    neighbour (a lens on a wall, a bubble in a corner); a triangle with one fixed vertex is
    joined there, the vertex unmoved (docs/coarsening.md, "T2s at walls and at fixed
    points"). Keys: `count` and `events`, each with `time`, `strain`, `bubble`
    (the id it had, as `bubble[i]` takes them, from 1), `area` (its area when it went) and
    `neighbours` (the ids of the three bubbles across its films, two for a lens, 0 for the
    outside), all as they were just before that T2.

    `t2.count` is the number in an expression; `record` has it as the column `t2`, `info`
    as its key `t2`, and a timed run's result has `t2` (the run's) and `t2_total` when
    diffusion is on.

    ## Restrictions

    Needs a foam. Loading or generating a foam starts a new list (a checkpoint carries it).
    A T2 renumbers: the bubbles, films and points after the removed ones move down by one,
    so an event's ids are those of its moment, not of the foam now. Without diffusion and
    free grains no bubble loses area and the list stays empty.

    ## Related

    t1, info, relax, record

    ## Default

    none
    """
    return ctx.session.t2()
