"""Surface Evolver's commands that froth honours: printf, list, histogram, g, hessian,
hessian_seek and t1_edgeswap (SE's `q` and `r` are aliases of quit and refine).

Each function is registered by froth.interp.commands (``SE_COMMANDS``, at the end of its
``__init__``) exactly as a command there: its grammar rule of the same name (grammar/commands.lark),
its docstring the help page docs/commands/NAME.md. The output formats are Surface Evolver
2.70's (measured with `evolver -f cmds.txt file.fe`; tests/test_se_peer_cmds.py runs SE on
the recorded files when it is installed). docs/surface-evolver.md has the table.
"""

from __future__ import annotations

import math
import re

import numpy as np
from lark import Token, Tree

from froth import fileio
from froth.errors import FrothError
from froth.interp import limits, user_data, vectorized
from froth.interp.elements import element_kind
from froth.kernel import minimize, topology
from froth.kernel.settle import T1_LENGTH_FACTOR
from froth.mesh import geometry, writers

MAX_G = 1_000_000  # `g N` iterations at most (a typo like 1e9 would run for days)
HESSIAN_TOL = 1e-10  # hessian's force residual (gamma_eq): Newton's at rounding on O(1) foams
HISTOGRAM_BINS = 21  # Surface Evolver 2.70 prints 21 bins from min to max (measured)

_CONVERSION = re.compile(
    r"%(?P<flags>[-+ #0]*)(?P<width>\d+)?(?:\.(?P<prec>\d+))?(?P<conv>[diouxXeEfFgGcs%]|.?)"
)
_ESCAPES = {"n": "\n", "t": "\t", "\\": "\\", '"': '"', "'": "'", "a": "\a", "r": "\r"}


def _write(ctx, text: str) -> None:
    """Text as it is (no end of line added): stdout, or stderr when stdout carries JSON."""
    s = ctx.session
    stream = s.err if s.json else s.out
    try:
        stream.write(text)
        stream.flush()
    except OSError as err:
        name = getattr(stream, "name", None)
        raise fileio.write_error(name if isinstance(name, str) else "the output", err) from None


def unescape(text: str) -> str:
    r"""C's escapes in a string: \n \t \\ \" \' \a \r (another backslash stays as written)."""
    return re.sub(r"\\(.)", lambda m: _ESCAPES.get(m.group(1), m.group(0)), text)


def c_format(fmt: str, values: list, where) -> str:
    """``fmt`` (its escapes already replaced) with ``values`` (floats or strings) by C's
    printf rules for %d %i %f %F %e %E %g %G %s and %%, with flags, widths and precisions
    (Python's % operator gives C's output for these). ``where(k)`` locates value k (k = -1:
    the format) for an error."""
    out: list[str] = []
    pos = 0
    k = 0
    for m in _CONVERSION.finditer(fmt):
        out.append(fmt[pos : m.start()])
        pos = m.end()
        conv = m.group("conv")
        if conv == "%":
            out.append("%")
            continue
        if conv not in ("d", "i", "f", "F", "e", "E", "g", "G", "s"):
            shown = m.group(0)
            raise FrothError(
                f"printf: froth has no conversion {shown!r}",
                where(-1),
                hint="conversions: %d %i %f %e %g (%E %G %F), %s, %% with flags, widths, "
                "precisions (no * and no length modifiers such as l)",
            )
        if k >= len(values):
            raise FrothError(
                f"printf: the format has more conversions than the {len(values)} value(s) given",
                where(-1),
            )
        v = values[k]
        spec = m.group(0)
        if conv == "s":
            if not isinstance(v, str):
                raise FrothError("printf: %s takes a string, not a number", where(k))
            out.append(spec % v)
        else:
            if isinstance(v, str):
                raise FrothError(f"printf: %{conv} takes a number, not a string", where(k))
            if conv in ("d", "i"):  # C converts the value to an integer: its whole part
                out.append(spec % math.trunc(v))
            else:
                out.append(spec % v)
        k += 1
    out.append(fmt[pos:])
    if k < len(values):
        raise FrothError(
            f"printf: {len(values)} values given, but the format has {k} conversion(s)",
            where(k),
        )
    return "".join(out)


def printf(ctx, tree: Tree):
    """
    ## Syntax

        printf "FORMAT" [, ITEM ...]

    ## Examples

        printf "energy %.15g\\n", total_energy
        printf "%d edges, the longest %8.4f\\n", count(edge), max(edge, length)
        foreach edge ee where ee.length > 0.1 do printf "%d %g\\n", ee.id, ee.length
        printf "%s: %5.1f%%\\n", "done", 100*t/T

    ## Description

    Surface Evolver's (and C's) formatted output: FORMAT is written with each conversion
    replaced by the next item, exactly as C's printf writes it: `%d` and `%i` (the whole
    part of the value), `%f`, `%e`, `%g` (and `%F`, `%E`, `%G`) for numbers, `%s` for a
    quoted string, `%%` for a percent sign; with flags (`-`, `+`, space, `#`, `0`), a width
    and a precision (`%-8.3f`, `%+.15g`, `%05d`). The escapes `\\n` (end of line), `\\t`
    (tab), `\\\\`, `\\"` are replaced; no end of line is added (write `\\n`). Items are
    expressions (as `print` takes: quantities, elements, aggregates) or strings.

    ## Restrictions

    The number of conversions and of items must agree (an error, before anything is
    written, otherwise); `*` widths and length modifiers (`%ld`) are not taken. Surface
    Evolver's `%i` of a number that is not whole prints 0 (it passes a double where C wants
    an int); froth's prints the whole part, as its `%d` does in both.

    ## Related

    print

    ## Default

    none
    """
    fmt_tok, *items = [c for c in tree.children if c is not None]
    values: list = []
    nodes = list(items)
    for item in items:
        if isinstance(item, Token) and item.type == "STRING":
            values.append(unescape(ctx.string(item)))
        else:
            v = ctx.value(item)
            values.append(float(v))

    def where(k: int):
        return ctx.loc(fmt_tok if k < 0 or k >= len(nodes) else nodes[k])

    _write(ctx, c_format(unescape(ctx.string(fmt_tok)), values, where))
    return None


# ---------------------------------------------------------------- list
# Surface Evolver's plural element names, as `list` takes them (`list vertices`)
PLURALS = {
    "vertices": "vertex",
    "edges": "edge",
    "facets": "facet",
    "bodies": "body",
    "films": "film",
    "bubbles": "bubble",
}


def bound_element(ctx, tok: Token, what: str) -> tuple[str, int]:
    """(kind, 0-based index) of the element a foreach name stands for (SE's `list ee`)."""
    bound = ctx.bound.get(str(tok))
    if bound is None:
        raise FrothError(
            f"'{tok}' is not an element of a foreach",
            ctx.loc(tok),
            hint=f"{what} takes KIND[ID] (`edge[3]`) or the name of a foreach's element "
            f"(`foreach edge ee do {what} ee`)",
        )
    return bound


def _selected(ctx, kind: str, cond) -> list[int]:
    """The 0-based indices of the ``kind`` elements for which ``cond`` holds (all: None)."""
    with ctx.one_table():
        found = vectorized.selected(ctx, kind, cond)
        if found is not None:
            return found
        return _selected_each(ctx, kind, cond)


def _selected_each(ctx, kind: str, cond) -> list[int]:
    """``_selected`` element by element."""
    out = []
    for index in range(ctx.table().count(kind)):
        if cond is not None:
            ctx.current.append((kind, index))
            try:
                if not ctx.value(cond):
                    continue
            finally:
                ctx.current.pop()
        out.append(index)
    return out


def _g(v) -> str:
    return f"{float(v):g}"


def _g15(v) -> str:
    return f"{float(v):.15g}"


def list_lines(ctx, kind: str, indices: list[int], word: str = "") -> list[str]:
    """Surface Evolver's `list` table of ``indices`` of ``kind`` (its header first)."""
    table = ctx.table()
    foam = table.foam
    if kind == "vertex":
        lines = ["// Id               X                Y"]
        for i in indices:
            x, y = foam.pos[i]
            lines.append(f"{i + 1:3d} {float(x):18.15g} {float(y):17.15g}")
        return lines
    if kind == "edge":
        lines = ["// Id    endpoints"]
        length = table.column("edge", "length")
        rest = np.asarray(foam.film_tension, dtype=float)[foam.seg_film()]
        torus = foam.periods is not None
        for i in indices:
            line = f"{i + 1:3d} {int(foam.seg_a[i]) + 1:7d} {int(foam.seg_b[i]) + 1:4d}     "
            if torus:  # SE's wraps, as a dump writes them: * + - per period
                line += writers._se_wrap(foam.seg_wrap[i]).lstrip() + " "
            if rest[i] != 1.0:  # SE lists an edge's density (its tension) when it is not 1
                line += f" density {_g(rest[i])}  "
            line += f"/*length {_g(length[i])}*/  surfactant {float(foam.seg_mass[i]):2.15g}"
            lines.append(line)
        return lines
    if kind == "film":  # froth's own: SE has no films
        lines = ["// Id  points       length      tension  bubbles"]
        for i in indices:
            lines.append(
                f"{i + 1:3d} {int(table.value('film', 'points', i)):7d} "
                f"{table.value('film', 'length', i):12.6g} "
                f"{table.value('film', 'tension', i):12.6g}  "
                + " ".join(str(b) for b in table.value("film", "bubbles", i))
            )
        return lines
    # a bubble: SE's facet (its edges and area) when written facet, else SE's body
    area = table.column("bubble", "area")
    if word == "facet":
        loops = writers._face_loops(foam)
        lines = ["// Id    edges"]
        for i in indices:
            edges = " ".join(str(e) for e in loops[i])
            lines.append(f"{i + 1:3d}   {edges} /*area {_g(area[i])}*/")
        return lines
    pressure = table.column("bubble", "pressure")
    lines = ["// Id    facets"]
    for i in indices:
        lines.append(
            f"{i + 1:3d} {i + 1:7d}  volume {_g15(foam.target_area[i])}  /*actual: "
            f"{_g15(area[i])}*/ lagrange_multiplier {_g15(pressure[i])}"
        )
    return lines


def list_(ctx, tree: Tree):
    """
    ## Syntax

        list KIND[ID]
        list KIND [where COND]
        list KINDS [where COND]
        list NAME

    ## Examples

        list vertex[3]
        list edge where length > 0.05
        list body
        list facet[2]
        list film where points > 2
        foreach edge ee where ee.length < 0.01 do list ee

    ## Description

    Surface Evolver's element listing, in its format: `vertex` (id, x, y), `edge` (id, its
    two vertices, on a torus its wraps `* + -`, `density T` when its tension is not 1, its
    length and its surfactant
    mass, which a froth `.fe` dump writes as SE's edge attribute `surfactant`), `facet`
    (id, its edges as signed ids, its area), `body` (id, its facet, its target area as
    `volume`, its area as `actual`, its pressure as `lagrange_multiplier`); `bubble` lists
    as `body`, and `film` (froth's own: a chain of edges) lists its points, length, mean
    tension and the bubbles on its two sides. `where COND` keeps the elements for which it
    holds (attributes bare, as in `count(edge where length > 0.05)`). SE's plurals are the
    same lists (`list vertices`, `list edges where length > 0.05`; vertices, edges,
    facets, bodies, films, bubbles). `list NAME` lists the element a `foreach` NAME stands
    for.

    Ids are froth's (as `dump` writes them and `vertex[i]` reads them); on a file that froth
    wrote, SE's are the same. A file SE wrote is numbered again when froth loads it
    (vertices and edges in the order of its films), so there `list vertex[3]` may be
    another vertex than SE's.

    ## Restrictions

    Needs a foam. A body's `centerofmass` flag and `volconst` are not listed, and its
    `lagrange_multiplier` is froth's pressure (SE's is 0 until an iteration has set it).
    An empty selection lists the header alone.

    ## Related

    print, foreach, histogram

    ## Default

    every element (no where)
    """
    child = tree.children[0]
    if isinstance(child, Tree):  # list KIND[ID]
        word = str(child.children[0]).lower()
        kind, index = ctx.element(child)
        indices = [index]
    elif child.type == "NAME" and str(child) not in ctx.bound and str(child).lower() in PLURALS:
        word = PLURALS[str(child).lower()]  # SE's `list vertices`, `list edges where ...`
        kind = element_kind(word)
        indices = _selected(ctx, kind, tree.children[1])
    elif child.type == "NAME":  # list ee: the element of a foreach
        if tree.children[1] is not None:
            raise FrothError(
                f"`list {child}` lists the one element a foreach's {child} stands for: it takes "
                "no `where`",
                ctx.loc(tree.children[1]),
                hint="`list KIND where COND` (`list edge where length > 0.05`) selects",
            )
        kind, index = bound_element(ctx, child, "list")
        word, indices = kind, [index]
    else:
        word = str(child).lower()
        kind = element_kind(child)
        indices = _selected(ctx, kind, tree.children[1])
    ctx.session.say("\n".join(list_lines(ctx, kind, indices, word)))
    return None


# ---------------------------------------------------------------- histogram
def histogram_lines(values: list[float]) -> list[str]:
    """Surface Evolver 2.70's histogram: HISTOGRAM_BINS bins of equal width from the least
    value to the greatest (the greatest in the last), one line each, `lo - hi count`; one
    line when every value is the same; "No qualifying values." for none. The count follows
    five spaces, unpadded (SE's `     %d`: measured with counts 6 and 20)."""
    if not values:
        return ["No qualifying values."]
    lo, hi = min(values), max(values)
    if hi == lo:
        return [f"{lo:10.5g} - {hi:10.5g}     {len(values)}"]
    width = (hi - lo) / HISTOGRAM_BINS
    counts = [0] * HISTOGRAM_BINS
    for v in values:
        counts[min(int((v - lo) / width), HISTOGRAM_BINS - 1)] += 1
    return [
        f"{lo + k * width:10.5g} - {lo + (k + 1) * width:10.5g}     {counts[k]}"
        for k in range(HISTOGRAM_BINS)
    ]


def histogram(ctx, tree: Tree):
    """
    ## Syntax

        histogram (KIND [where COND], EXPR)

    ## Examples

        histogram(edge, length)
        histogram(body, volume)
        histogram(vertex where valence == 3, x)

    ## Description

    Surface Evolver's histogram of EXPR over the elements (attributes bare, as in an
    aggregate): 21 bins of equal width from the least value to the greatest (the greatest
    falls in the last), one line a bin, `low - high count`, in SE's format (`%10.5g -
    %10.5g     %d`). When every value is the same it is one line; when no element matches,
    `No qualifying values.` (as SE).

    ## Restrictions

    Needs a foam. SE's `histogram` of a log scale (`loghistogram`) is not taken.

    ## Related

    list, print (aggregates: count, sum, min, max, avg)

    ## Default

    every element (no where)
    """
    kind_tok, cond, body = tree.children
    kind = element_kind(kind_tok)
    with ctx.one_table():
        values = vectorized.values(ctx, kind, cond, body)  # (None: element by element)
        if values is None:
            values = []
            for index in _selected(ctx, kind, cond):
                ctx.current.append((kind, index))
                try:
                    values.append(ctx.number(body))
                finally:
                    ctx.current.pop()
    ctx.session.say("\n".join(histogram_lines(values)))
    return None


# ---------------------------------------------------------------- minimisation
def _minimiser_step(ctx, tol: float, max_iter: int, loc) -> dict:
    """One call of froth's minimiser on the session's foam (its connectivity unchanged)."""
    s = ctx.session
    foam = s.need_foam()
    limits.check_targets("g", foam, s.settings)
    user_data.check_dynamics(foam, "g")
    # g minimises on the mesh as it is (as SE's g without autochop): no bound on the length
    # of a segment, no curved-film split; a film below l_min (a T1 is due) still stops it
    settings = s.settings.copy()
    settings._values["l_max"] = math.inf  # (past the setting's range on purpose: no bound)
    settings._values["curved_films"] = False
    r = minimize.equilibrate(foam, settings, tol, max_iter=max_iter, interrupt=s.interrupt)
    ctx._table = None
    if r["status"] == minimize.UNSUPPORTED:
        raise FrothError(f"froth's minimiser cannot run here: {r['reason']}", loc)
    if r["status"] == minimize.TOPOLOGY:
        raise FrothError(
            "a film is shorter than l_min (a T1 is due) or a segment of a curved film shorter "
            "than l_min / 4: g does not change the mesh",
            loc,
            hint="`hessian` (or `relax until TOL`) makes them between its Newton solves; "
            "`set l_max`, `set l_min` change the bounds",
        )
    return r


def g(ctx, tree: Tree):
    """
    ## Syntax

        g
        g N

    ## Examples

        g
        g 20
        g 5; printf "%.15g\\n", total_energy

    ## Description

    N iterations (1 without N) of froth's minimiser, Surface Evolver's `g` in froth: each
    iteration is one call of the minimiser `relax until` uses (froth.kernel.minimize)
    limited to one accepted step of damped Newton (Levenberg-Marquardt with the sparse
    Hessian; its damping starts afresh each iteration, and a rejected trial step is tried
    again, more damped, within the same iteration) on the energy that `relax until` minimises (the films' energy; with
    `pressure exact` the bubble areas held at their targets, with `pressure gas` the gas
    energy added), not SE's gradient-descent step with a line search. Newton converges fast once its
    steps fit the trust radius (below): tests/data/se/plane_froth.fe (unit films, `l_min`
    0.021) is at rest after 19 iterations; torus6.fe (`l_min` 0.001, so steps of at most
    0.0005) after 368, at SE's energy at rest (3.47099676426892). It prints, as SE does, one line
    an iteration counting down, with the energy after it (sum of tension times length at
    the current E_hat). It stops early, saying so, when the force residual is below 1e-10
    (converged) or no step lowers the energy.

    The mesh is not changed: no T1 and no remeshing (as SE's `g` without autochop), so
    `l_max` and `curved_films` do not apply; a film shorter than `l_min` (a T1 is due)
    stops it with that message. `hessian` and `relax until TOL` make these changes between
    their Newton solves. Each step moves no point further than `l_min` / 2 (the
    minimiser's trust radius), so a coarse foam (films much longer than `l_min`) needs more
    iterations. Points inside a film move only along its normal at `E_hat` 0 (their
    sliding along the film is no change of the foam), where SE moves them in 2D: on a film
    of several straight edges the minimum differs from SE's.

    ## Restrictions

    Needs a foam. N is a whole number from 1 to 1000000. Time does not advance (this is
    minimisation, not the viscous dynamics of `relax T`).

    ## Related

    hessian, hessian_seek, relax

    ## Default

    N = 1
    """
    tok = tree.children[0]
    n = 1
    if tok is not None:
        v = float(tok)
        if v != int(v) or not 1 <= v <= MAX_G:
            raise FrothError(
                f"g takes a whole number of iterations 1..{MAX_G}, not {tok}", ctx.loc(tok)
            )
        n = int(v)
    loc = ctx.loc(tree)
    e_hat = float(ctx.session.settings.E_hat)
    for k in range(n, 0, -1):
        ctx.check_interrupt()
        r = _minimiser_step(ctx, HESSIAN_TOL, 1, loc)
        energy = geometry.energy(ctx.session.foam, e_hat)
        ctx.session.say(f"{k:3d}. energy: {energy:17.15g}")
        if r["status"] == minimize.CONVERGED:
            ctx.session.say(f"g: converged (force residual {r['residual']:.3g} < 1e-10)")
            break
        if r["iterations"] == 0:
            ctx.session.say(f"g: no step lowers the energy ({r['reason']})")
            break
    return None


def _newton(ctx, name: str):
    result = ctx.session.relax(until=HESSIAN_TOL)
    ctx._table = None
    return result


def hessian(ctx, tree: Tree):
    """
    ## Syntax

        hessian

    ## Examples

        hessian
        g 5; hessian; printf "%.15g\\n", total_energy

    ## Description

    Surface Evolver's Newton step to the minimum, in froth: `relax until 1e-10`, damped
    Newton on the constrained energy (with `pressure exact` the areas as constraints) to a
    force residual of 1e-10 gamma_eq, with T1s and remeshing between its solves; its report
    is `relax until`'s. Where SE's `hessian` takes one step (and may fail with "Constraints
    not independent" or a Hessian that is not positive definite), froth's goes on to the
    minimum: damping, a line search and the trust radius keep every step downhill.

    ## Restrictions

    Needs a foam. As `relax until TOL`: a foam that does not converge stops with the reason.

    ## Related

    hessian_seek, g, relax

    ## Default

    tolerance 1e-10
    """
    return _newton(ctx, "hessian")


def hessian_seek(ctx, tree: Tree):
    """
    ## Syntax

        hessian_seek

    ## Examples

        hessian_seek

    ## Description

    Surface Evolver's Newton step with a line search, in froth: the same as `hessian`
    (`relax until 1e-10`: froth's Newton has a line search and a trust radius already).

    ## Restrictions

    Needs a foam.

    ## Related

    hessian, g, relax

    ## Default

    tolerance 1e-10
    """
    return _newton(ctx, "hessian_seek")


def t1_edgeswap(ctx, tree: Tree):
    """
    ## Syntax

        t1_edgeswap edge[ID]
        t1_edgeswap NAME

    ## Examples

        t1_edgeswap edge[7]
        foreach edge ee where ee.length < 0.01 do t1_edgeswap ee

    ## Description

    Surface Evolver's T1 on an edge: froth's `t1 film[F]` of the film F the edge is part of
    (SE's edge is froth's segment; a film of several segments is collapsed to one first,
    as `t1` does); `t1_edgeswap NAME` swaps the edge a `foreach` NAME stands for. The
    report is `t1`'s.

    ## Restrictions

    Needs a foam. Refused, with the reason, where `t1 film[F]` is (a film at a fixed vertex,
    on the outside, ...). Unlike SE, froth also swaps a film of several edges.

    ## Related

    t1

    ## Default

    none
    """
    elem = tree.children[0]
    if isinstance(elem, Tree):
        kind, index = ctx.element(elem)
    else:  # t1_edgeswap ee: the element of a foreach
        kind, index = bound_element(ctx, elem, "t1_edgeswap")
    if kind == "film":
        film = index
    elif kind == "edge":
        film = int(ctx.session.need_foam().seg_film()[index])
    else:
        raise FrothError(f"t1_edgeswap swaps an edge, not a {kind}", ctx.loc(elem))
    force_t1(ctx, film, ctx.loc(elem))
    return ctx.session.t1()


def force_t1(ctx, index: int, loc) -> None:
    """The T1 of film ``index`` (0-based) now, as `t1 film[ID]` makes it (a film of several
    segments collapsed to one first); refused with the reason where it has no valid result."""
    foam = ctx.session.need_foam()
    reason = topology.t1_blocked_reason(foam, index)  # before anything changes
    if reason is not None:
        raise FrothError(f"film {index + 1} cannot be swapped: {reason}", loc)
    snap = user_data.snapshot(foam)
    trial = foam.copy()  # a film of several segments is collapsed to one first
    topology.collapse_film(trial, index)
    try:
        event = topology.t1(trial, index, T1_LENGTH_FACTOR * float(ctx.session.settings.l_min))
    except topology.T1Blocked as err:
        raise FrothError(f"film {index + 1} cannot be swapped: {err}", loc) from None
    foam.__dict__.update(trial.__dict__)  # the session's foam object, swapped
    user_data.carry(foam, snap)
    foam.t1_log.append(event)
    ctx._table = None


def unset(ctx, tree: Tree):
    """
    ## Syntax

        unset body[ID] target
        unset bubble[ID].target_area
        unset NAME target
        unset body target

    ## Examples

        unset body[3] target
        foreach body bb where bb.area < 0.005 do unset bb target
        unset body target

    ## Description

    Surface Evolver's `unset body[ID] target`: the bubble keeps no target area, as SE's
    body without `volume`. A free bubble holds no gas: under `pressure gas` (P_b = C_b / A_b)
    its C_b is 0, so its pressure is 0, and it is no area constraint. Its films move by
    their tension alone, lambda v_n = gamma kappa: a foam of free bubbles coarsens by
    curvature (grain growth, dA/dt = (pi/3) (gamma / lambda) (n - 6) for n sides, von
    Neumann-Mullins), and a free bubble of three sides goes by a T2 below the T2 threshold
    or once a film of it is shorter than `l_min` (docs/coarsening.md, "Grain growth"). `body` and `facet` mean a
    bubble (`bubble[ID].target_area` is froth's name); `unset NAME target` frees the bubble
    a `foreach` NAME stands for; `unset body target` frees every bubble. A free bubble's
    `target_area` reads 0 (`areas`: its target is 0, it has no area error), `dump` writes it
    without a target (`.fe`: no `volume`; `.froth`: `free` on its face) and `set body[ID]
    target V` holds it again.

    ## Restrictions

    Needs a foam. Only a bubble's target can be unset (`unfix vertex[ID]` frees a vertex).
    Under `pressure exact` the held bubbles keep their targets and the free ones, no
    constraint, have pressure 0 (on a torus they share the area the held ones leave: a run
    whose held targets leave them none is refused); with walls, exact pressure beside free
    bubbles is refused. `diffusion` above 0 with any free bubble is refused (it has no gas
    to exchange), naming a free bubble and the fix. Under `pressure gas` a held bubble (P near C_w / A_av) beside a free one (P = 0)
    pushes it out: mix them knowingly. `relax until` on free grains that are not at rest is
    the coarsening run to its end (docs/coarsening.md); grain growth is `relax T`.

    ## Related

    set, areas, relax

    ## Default

    every bubble has a target area (its area when a datafile gives none; a Surface Evolver
    body without `volume` is loaded free)
    """
    foam = ctx.session.need_foam()
    head, attr = tree.children[0], tree.children[-1]
    if isinstance(head, Tree):
        kind, index = ctx.element(head)
        indices = [index]
    elif head.type == "ELEMENT":
        kind = {"body": "bubble", "facet": "bubble"}.get(str(head).lower(), str(head).lower())
        indices = list(range(foam.n_bubbles)) if kind == "bubble" else []
    else:  # unset bb target: the element of a foreach
        kind, index = bound_element(ctx, head, "unset")
        indices = [index]
    name = str(attr).lower()
    if kind != "bubble" or name not in ("target", "target_area", "volume"):
        what = f"{kind} {attr}" if kind != "bubble" else f"a bubble's {attr}"
        raise FrothError(
            f"unset frees a bubble's target area only, not {what}",
            ctx.loc(attr),
            hint="`unset body[ID] target`; `unfix vertex[ID]` lets a fixed vertex move",
        )
    foam.target_area[indices] = 0.0
    ctx._table = None
    return None


# name -> (summary, aliases, function): registered by froth.interp.commands
SE_COMMANDS = {
    "printf": ("formatted output with C's conversions (Surface Evolver's printf)", (), printf),
    "list": (
        "list vertices, edges, facets, bodies or films in Surface Evolver's format",
        (),
        list_,
    ),
    "histogram": ("a histogram of an expression over elements (Surface Evolver's)", (), histogram),
    "g": ("N iterations of froth's minimiser (Surface Evolver's g)", (), g),
    "hessian": ("Newton to the constrained minimum (relax until 1e-10)", (), hessian),
    "hessian_seek": ("Newton to the constrained minimum, as hessian", (), hessian_seek),
    "t1_edgeswap": ("T1 of the film an edge is part of (Surface Evolver's)", (), t1_edgeswap),
    "unset": (
        "free a bubble of its target area (Surface Evolver's unset body[i] target)",
        (),
        unset,
    ),
}
