"""The generators: ``voronoi`` (a periodic Voronoi foam, optionally Lloyd-smoothed to a target mu2,
or bounded by walls) and ``honeycomb``; both refuse more than ``MAX_BUBBLES`` bubbles.

Each is registered with ``@command`` (froth.interp.commands.registry); its docstring is its
help page."""

from __future__ import annotations

import math

from froth.errors import FrothError
from froth.interp.commands.registry import command
from froth.lang import args as A

MAX_BUBBLES = 1_000_000  # generators refuse more (a typo like 1e9 would exhaust memory)


@command("voronoi", "generate a periodic Voronoi foam of N bubbles")
def voronoi(ctx, a: A.Voronoi):
    """
    ## Syntax

        voronoi N seed S [area A] [lloyd K] [mu2 M]
        voronoi N seed S [area A] [lloyd K] walls [obstacle R]
        voronoi N seed S [area A] [lloyd K] channel W [obstacle R]
        voronoi N seed S [lloyd K] annulus R1 R2

    ## Examples

        voronoi 320 seed 1 area 0.09
        voronoi 100 seed 1 area 0.09 walls
        voronoi 100 seed 1 area 0.09 lloyd 5 walls obstacle 0.4
        voronoi 400 seed 1 area 0.01 lloyd 5 channel 1 obstacle 0.15
        voronoi 200 seed 1 lloyd 5 annulus 1 2
        voronoi 100 seed 7 area 0.03 mu2 0.11
        voronoi 50 seed 2 lloyd 5

    ## Description

    Replaces the foam with the Voronoi tessellation of N seeded random points in a square
    periodic box, with average bubble area A (the box is N A). `lloyd K` applies K Lloyd
    smoothing steps; `mu2 M` instead smooths until the polydispersity
    mu2 = <(A - A_av)^2>/A_av^2 is about M. The achieved mu2 is reported (JSON key `mu2`).
    The same N, S and options always give the same foam. Its points (`vertex[i]`) are
    numbered in film order, so the kernels read them nearly in sequence; films and bubbles
    keep the tessellation's numbering (docs/generators.md).

    `walls` puts the same generators in a closed square box of walls of the same side instead
    of a torus: each bubble is its cell's part inside the box, the box's sides are wall pieces
    on constraints 1 to 4 (y = 0, x = width, y = height, x = 0, reading the parameters width
    and height: `height = 1.5` moves the top wall), and `constraint[N].fx`, `.fy` are the forces
    on them (docs/scenes.md). `lloyd K` smooths the bubbles in the box (each generator to
    its cell's centroid, the cell clipped by the walls, K times). `obstacle R` adds a
    circular obstacle of radius R at the box's centre, constraint 5, (x - ox)^2 +
    (y - oy)^2 = radius^2, built as a channel's (below), the box's side then
    sqrt(N A + pi R^2) so that the N bubbles have the mean area A. `mu2` is for the torus
    only, as yet.

    `channel W` puts N bubbles in a channel periodic along x between walls at y = 0 and
    y = W (constraints 1 and 2; the top one reads `height`), of length (N A + pi R^2) / W;
    `obstacle R` adds a circular obstacle of radius R at the channel's centre, constraint 3,
    (x - ox)^2 + (y - oy)^2 = radius^2 (`ox := ox + 0.01` moves it), its bubbles' areas
    bounded by the circle exactly; `constraint[3].fx`, `.fy` are the drag and lift.
    `lloyd K` smooths the bubbles
    (each generator to its cell's centroid, K times). `obstacle R` alone makes a square
    channel.

    `annulus R1 R2` puts N bubbles in the plane between two circles about the origin, the
    circular Couette cell: x^2 + y^2 = r_inner^2 (constraint 1, radius R1) and
    x^2 + y^2 = r_outer^2 (constraint 2, radius R2), their mean area pi (R2^2 - R1^2) / N,
    bounded by the circles exactly. `constraint[1].omega = W` turns the inner wall,
    `constraint[N].torque` is the torque on a wall about the centre (docs/scenes.md,
    "Circular Couette"). `lloyd K` smooths it as in a channel.

    When bubbles are smaller than the current `l_min` resolves (a regular hexagon of their
    area, side sqrt(2 A / (3 sqrt 3)), has sides below l_min: their films start at or below
    the T1 length), a note on stderr names how many, the smallest and the mean bubble's
    side, and the fixes: the mean area at which every bubble is resolved, or the l_min
    (and l_max) that resolves them. `voronoi 5000 seed 1` at the default area is such a foam.

    ## Restrictions

    2 <= N <= 1000000; S, K are whole numbers >= 0; A > 0. `lloyd` and `mu2` exclude each
    other. An obstacle must leave a gap of at least one bubble (sqrt A) to each wall, and the
    channel must be at least 2 (R + sqrt A) long (in a box: a gap of a bubble to each wall);
    `walls` (the box) and `channel` exclude each other. An annulus needs 0 < R1 < R2 with a gap R2 - R1 of at least 3 bubble sizes
    (sqrt of the mean area) and more bubbles than fit along its two walls; it takes no
    `area` (the radii and N set it), `mu2`, `walls`, `channel` or `obstacle`.

    ## Related

    honeycomb, load, info

    ## Default

    seed 0, area 1/N (a unit box), lloyd 0
    """
    n = ctx.integer(a.n, "the number of bubbles", minimum=2)
    if n > MAX_BUBBLES:
        raise FrothError(f"voronoi makes at most {MAX_BUBBLES} bubbles, not {n}", ctx.loc(a.n))
    seed = ctx.integer(a.seed, "the seed", minimum=0) if a.seed is not None else 0
    area = ctx.positive(a.area, "the area") if a.area is not None else None
    lloyd = ctx.integer(a.lloyd, "the Lloyd steps", minimum=0) if a.lloyd is not None else 0
    mu2 = None
    if a.mu2 is not None:
        mu2 = ctx.number(a.mu2)
        if mu2 < 0:
            raise FrothError(f"mu2 must be >= 0, not {mu2:g}", ctx.loc(a.mu2))
    if a.lloyd is not None and a.mu2 is not None:
        raise FrothError("give lloyd K or mu2 M, not both", ctx.loc(a.mu2))
    if a.walls and a.mu2 is not None:
        raise FrothError(
            "voronoi ... walls smooths by `lloyd K`, not to a `mu2` (the torus only, as yet)",
            ctx.loc(a.mu2),
        )
    if a.annulus is not None:  # the circular Couette cell
        other = next((x for x in (a.area, a.mu2, a.channel, a.obstacle) if x is not None), None)
        if other is not None or a.walls:
            raise FrothError(
                "voronoi ... annulus R1 R2 takes no `area` (the radii and N set the mean area, "
                "pi (R2^2 - R1^2) / N), `mu2`, `walls`, `channel` or `obstacle`",
                ctx.loc(other if other is not None else a.meta),
            )
        r1 = ctx.positive(a.annulus[0], "the annulus' inner radius")
        r2 = ctx.positive(a.annulus[1], "the annulus' outer radius")
        return _generated(ctx, a, a.annulus[0], ctx.session.voronoi, n, seed=seed, lloyd=lloyd,
                          annulus=(r1, r2))  # fmt: skip
    if a.walls and a.channel is not None:
        raise FrothError("voronoi ... channel takes no `walls` (the box)", ctx.loc(a.meta))
    if (a.channel is not None or a.obstacle is not None) and not a.walls:  # a channel
        if a.mu2 is not None:
            raise FrothError("voronoi ... channel takes no `walls` (the box) or `mu2`",
                             ctx.loc(a.meta))  # fmt: skip
        width = ctx.positive(a.channel, "the channel's width") if a.channel is not None else None
        radius = (
            ctx.positive(a.obstacle, "the obstacle's radius") if a.obstacle is not None else None
        )
        at = a.obstacle if a.obstacle is not None else a.channel
        return _generated(ctx, a, at, ctx.session.voronoi, n, seed=seed, area=area, lloyd=lloyd,
                          channel=width, obstacle=radius)  # fmt: skip
    if a.walls:  # a closed box, around an obstacle
        radius = (
            ctx.positive(a.obstacle, "the obstacle's radius") if a.obstacle is not None else None
        )
        at = a.obstacle if a.obstacle is not None else a.meta
        return _generated(ctx, a, at, ctx.session.voronoi, n, seed=seed, area=area, lloyd=lloyd,
                          walls=True, obstacle=radius)  # fmt: skip
    at = a.mu2 if a.mu2 is not None else a.meta  # a mu2 above the unsmoothed foam's
    return _generated(ctx, a, at, ctx.session.voronoi, n, seed=seed, area=area, lloyd=lloyd,
                      mu2=mu2)  # fmt: skip


def _generated(ctx, a, at, make, *args, **kw):
    """``make(*args, **kw)``, a session generator, its result located as ``_located`` does;
    an error of its that names no place is put at ``at`` (the option it is about)."""
    try:
        result = make(*args, **kw)
    except FrothError as err:
        if err.loc is None:
            err.loc = ctx.loc(at)
        raise
    return _located(ctx, a, result)


def _located(ctx, a, result: dict) -> dict:
    """A generator's result with its notes placed at the command (`note: file:line:col: ...`)."""
    if result.get("notes"):
        where = ctx.loc(a.meta)
        result["notes"] = [n.replace("note: ", f"note: {where}: ", 1) for n in result["notes"]]
    return result


@command("honeycomb", "generate a periodic honeycomb of NX by NY hexagons")
def honeycomb(ctx, a: A.Honeycomb):
    """
    ## Syntax

        honeycomb NX NY [area A] [angle DEG]
        honeycomb NX NY [area A] channel
        honeycomb NX NY [area A] walls

    ## Examples

        honeycomb 4 4
        honeycomb 2 2 area 0.09 angle 90
        honeycomb 8 5 area 0.09 channel
        honeycomb 6 5 area 0.09 walls

    ## Description

    Replaces the foam with a periodic honeycomb of NX x NY regular hexagons, each of area
    A, in a periodic box that fits them, rotated by DEG degrees. A honeycomb is the
    equilibrium foam with a known stress, which makes it the reference test of `stress`.
    Hexagons whose side is below `l_min` get the note `voronoi` gives (see there).

    `channel` puts NY rows of NX pointy-topped hexagons (one film family parallel to y) in a
    channel periodic along x between walls at y = 0 and y = H = 1.5 s (NY + 1), s the
    hexagon's side (constraints 1 and 2; the top one reads `height`, as `voronoi ... channel`
    has them). The walls lie on the lattice's mirror lines beyond the first and last rows, so
    the films against them run straight to them at 90 degrees and the foam is at rest as
    made; the cells against a wall are the lattice's cells extended to it, of area 1.5 A (2 A
    with one row). `constraint[N].fx`, `.fy` are the forces on the walls (docs/scenes.md).

    `walls` puts the same rows in a closed box of walls, x from 0 to 2 h NX and y from 0 to
    H (constraints 1 to 4 as `voronoi ... walls` has them: y = 0, x = width, y = height,
    x = 0), h = sqrt(3) s / 2. The bottom and top walls are the channel's. The side walls lie
    on the lattice's vertical mirror lines: along the outer films of the odd rows (NX whole
    hexagons) and through the centres of the even rows' end cells (NX - 1 hexagons and a
    half-hexagon at each wall). No film of the lattice is horizontal, so none meets a side
    wall at 90 degrees: a half-hexagon's slanted films meet it at 60 degrees, and the foam is
    not at rest as made there (`relax` brings those films to 90 degrees); the films on the
    top and bottom walls meet them at 90 degrees as made.

    ## Restrictions

    NX, NY are whole numbers >= 1 with NX NY <= 1000000; the generator says when a
    combination of NX, NY and DEG cannot tile a periodic box. `channel` and `walls` need
    NX >= 2, take no `angle` and exclude each other.

    ## Related

    voronoi, stress

    ## Default

    area 1/(NX NY) (a box of area 1), angle 0
    """
    nx = ctx.integer(a.nx, "NX", minimum=1)
    ny = ctx.integer(a.ny, "NY", minimum=1)
    if nx * ny > MAX_BUBBLES:
        raise FrothError(
            f"honeycomb makes at most {MAX_BUBBLES} bubbles, not {nx} x {ny}", ctx.loc(a.nx)
        )
    area = ctx.positive(a.area, "the area") if a.area is not None else None
    if a.channel and a.walls:
        raise FrothError("honeycomb: give `channel` or `walls` (a closed box), not both",
                         ctx.loc(a.meta))  # fmt: skip
    if (a.channel or a.walls) and a.angle is not None:
        raise FrothError(
            f"honeycomb ... {'channel' if a.channel else 'walls'} takes no angle (its hexagons "
            "are pointy-topped, one film family across the walls y = 0 and y = H)",
            ctx.loc(a.angle),
        )
    angle = ctx.number(a.angle) if a.angle is not None else 0.0
    at = _honeycomb_option(a, nx, ny, angle)
    return _generated(ctx, a, at, ctx.session.honeycomb, nx, ny, area=area, angle=angle,
                      channel=a.channel, walls=a.walls)  # fmt: skip


def _honeycomb_option(a, nx: int, ny: int, angle: float):
    """Where the lattice's refusal belongs (froth.mesh.generate.honeycomb gives no place):
    an angle off the lattice at the angle; an odd count at NX (flat-topped hexagons, angle
    0, 60, ...: offset columns) or NY (pointy-topped, 30, 90, ...: offset rows); else the
    command."""
    turns = angle / 30.0
    if a.angle is not None and (not math.isfinite(turns) or abs(turns - round(turns)) > 1e-9):
        return a.angle
    if a.channel or a.walls:  # (froth.mesh.walled's lattice takes any counts)
        return a.meta
    if round(turns) % 2:  # pointy-topped
        return a.ny if ny % 2 else a.meta
    return a.nx if nx % 2 else a.meta
