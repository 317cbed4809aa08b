"""The language's own commands: ``set``, ``print``, the blocks (``repeat``, ``for``, ``if``,
``while``, ``break``, ``continue``, ``foreach``), the element edits (``fix``, ``unfix``,
``refine``), ``procedure``, ``help`` and ``quit``.

Each is registered with ``@command`` (froth.interp.commands.registry); its docstring is its
help page."""

from __future__ import annotations

from contextlib import nullcontext

import numpy as np
from lark import Tree

from froth.errors import FrothError
from froth.interp import user_data, vectorized
from froth.interp.commands.registry import (
    COMMANDS,
    canonical,
    command,
    command_names,
    help_text,
    overview,
)
from froth.interp.context import BreakLoop, ContinueLoop, QuitScript, suggest
from froth.interp.elements import LIST_ATTRIBUTES, element_kind
from froth.interp.se import se_answer
from froth.lang import args as A
from froth.settings import MESH_SCALE, lookup

MAX_REFINED_SEGMENTS = 10_000_000  # refine refuses more (a loop of refines doubles each time)


@command("set", "change a physics or numerics setting (no arguments: list them)")
def set_(ctx, a: A.Set):
    """
    ## Syntax

        set NAME VALUE
        set
        set bubble[ID].target_area VALUE
        set KIND[ID].ATTR VALUE
        set KIND[ID] ATTR VALUE

    ## Examples

        set E_hat 2
        set mu_hat 0.5
        set pressure exact
        set dt auto
        set dt 1e-5
        set progress off
        set bubble[3].target_area 1.2 * bubble[3].target_area
        set body[3] target 0.1

    ## Description

    Sets one of the registered settings below. VALUE is an expression (`set C_w 2*25`), or a
    word for settings that take one (`auto`, `gas`, `exact`, `on`, `off`). Names are
    case-insensitive. `set` alone lists every setting with its value (a result: JSON key
    `settings`). Settings apply from the next command on and are written by `dump`. Every
    setting reads as a number in expressions by its name (`print 2*l_min`; on/off as 1/0).

    `set bubble[ID].target_area VALUE` changes one bubble's target area A0: the area the
    gas law (`pressure gas`) holds it near and the exact constraint (`pressure exact`)
    holds it at. It is written by `dump`. On a torus the areas always add up to the box
    area: when a change leaves the targets summing to something else, a note says so with
    both sums. Under `pressure gas` the run goes on (the bubbles share the box by their gas,
    each near box/sum of its target); under `pressure exact` the next `relax`, `shear` or
    `oscillate` is refused, naming both sums, until the targets sum to the box area again.
    A target must be positive; `unset body[ID] target` frees a bubble of it (`help unset`).

    The other settable element attributes, in froth's spelling and Surface Evolver's:
    `set vertex[ID].x VALUE` (and `.y`: the point moves there, nothing relaxes),
    `set film[ID].rest_tension VALUE` (the film's equilibrium tension gamma_eq),
    `set edge[ID].tension VALUE` (SE's edge is froth's segment: allowed when it is its
    film's only one, as froth has one gamma_eq per film; otherwise the message names the
    film), and SE's forms without the dot: `set body[ID] target VALUE` (`body` and `facet`
    mean a bubble, `target` its target area), `set edge[ID] tension VALUE`. The same
    attributes take `:=`, `=`, `+=`, `-=`, `*=`, `/=` as statements (`vertex[1].x := 0.5`,
    `body[2].target *= 1.1`).

    The time step, by integrator. With `dt auto`, `integrator rkc` (the default) chooses
    each step for `accuracy`, at most 0.05 and 0.005 of strain a step; `dt_max` caps it
    only when set (its default `auto` adds no cap: `set dt_max 1e-7` makes every RKC step
    at most 1e-7); `integrator explicit` takes `safety` x the smallest stability limit, at
    most `dt_max` (auto: 1e-4, the paper's step). In an oscillation either is also at most
    the period / `steps_per_cycle`. A set `dt` is the step itself (dt_max does not cap
    it): forward Euler refuses one above a stability limit, naming it; RKC takes it as a
    fixed step, still estimates its local error (the result's `error_estimate`) and, when
    that is above the local tolerance dt auto keeps (a tenth of `accuracy`), warns once
    with the estimate and `set dt auto` (docs/physics.md). Where a set `dt`, or a `dt_max`
    below RKC's own caps, is at most `safety` x the smallest explicit stability limit, an
    RKC step costs more than forward Euler's stable step of the same size, so under
    `pressure gas` (and where forward Euler's modelled time error is within `accuracy`)
    `rkc` takes forward Euler's steps there (the same steps and bits as `integrator explicit`; its
    record spacing stays RKC's) and the result says so: `kernel` explicit,
    `explicit_steps`, `kernel_reason`, and no `error_estimate`; where the limits fall
    below the step in mid-run, RKC takes the rest (`kernel` "explicit, then rkc").
    `dt_max` also sets the spacing
    of the recorded series, `record_every` x `dt_max` of simulated time (auto counts as
    1e-4 there, and in expressions: `2*dt_max` is 2e-4), so a small dt_max gives a fine
    record with steps as short. A relax, shear or oscillate that a set step would make
    longer than 1e9 steps (or, under rkc with both dt and dt_max set, 1e9 rows) is refused
    before it starts (docs/limits.md).

    T1s under `integrator rkc` with `dt auto`: in a foam of fewer films than 10 /
    `accuracy` (3,333 bubbles at the default) a step lands on each T1 and the next starts
    small; in a larger one, where one T1 weighs less in the stress than the local tolerance,
    it is done at the end of the step that took its film below `l_min`, and the step goes
    on (docs/physics.md, "Local events at step ends"). With a set `dt` the step lands.

    {settings_table}

    ## Restrictions

    An unknown setting name is an error (before the script runs), as is a value of the wrong
    kind or out of range.

    ## Related

    info, dump

    ## Default

    The defaults are in the table above.
    """
    s = ctx.session.settings
    if a.name is None:
        return {"settings": s.as_dict()}
    try:
        setting = lookup(str(a.name))
    except FrothError as err:
        raise err.with_loc(ctx.loc(a.name)) from None
    word = a.value.bare_name if isinstance(a.value, A.Expr) else None
    if not isinstance(a.value, A.Expr):  # a STRING
        value: object = ctx.string(a.value)
    elif (
        word is not None
        and (
            setting.kind in ("choice", "bool", "float_or_auto")
            or (setting.name.lower() in MESH_SCALE and str(word).lower() == "auto")
        )
        and str(word).lower() not in ctx.env()
    ):
        value = str(word)
    else:
        value = ctx.value(a.value)
        if isinstance(value, bool):
            value = float(value)
    try:
        s.set(setting.name, value)
    except FrothError as err:
        raise err.with_loc(ctx.loc(a.value)) from None
    if setting.name.lower() in MESH_SCALE and value == "auto":
        ctx.session.follow_scale()  # back to the foam's scale now
    return None


@command("print", "print values of expressions and strings")
def print_(ctx, a: A.Print):
    """
    ## Syntax

        print ITEM [, ITEM ...]

    ## Examples

        print "E_hat =", e
        print 2*pi, sqrt(2)
        print x > 1 and y < 2

    ## Description

    Prints its items separated by spaces: strings as they are, numbers with up to 10
    significant digits, conditions as true/false. Output is human text (on stderr under
    `froth run --json`, so stdout stays pure JSON).

    ## Restrictions

    Strings are in double or single quotes and end on the same line.

    ## Related

    printf, set, info

    ## Default

    none
    """
    parts = []
    for item in a.items:
        if not isinstance(item, A.Expr):  # a STRING
            parts.append(ctx.string(item))
        elif (listed := _list_attribute(ctx, item.node)) is not None:
            parts.append(listed)
        else:
            v = ctx.value(item)
            parts.append(("true" if v else "false") if isinstance(v, bool) else f"{v:.10g}")
    ctx.session.say(" ".join(parts))
    return None


def _list_attribute(ctx, item: Tree) -> str | None:
    """The text of a list: `film[i].bubbles`, `f.bubbles`, `vertex[i].films` (ids), a list in
    a result (`areas.areas`); else None."""
    if not isinstance(item, Tree) or item.data not in ("element_attr", "quantity"):
        return None
    attr = str(item.children[1])
    if item.data == "quantity" and str(item.children[0]) not in ctx.bound:
        _what, v = ctx.result_value(item)  # a list in a result (areas.areas, modulus.window)
        if isinstance(v, (list, tuple)) and all(
            isinstance(x, (int, float, np.integer, np.floating)) for x in v
        ):
            return " ".join(f"{float(x):.10g}" for x in v)
        return None
    if item.data == "element_attr":
        kind = element_kind(item.children[0].children[0])
        if (kind, attr) not in LIST_ATTRIBUTES:
            return None
        kind, index = ctx.element(item.children[0])
    else:
        bound = ctx.bound.get(str(item.children[0]))
        if bound is None or (bound[0], attr) not in LIST_ATTRIBUTES:
            return None
        kind, index = bound
    return ctx.element_text(kind, index, attr)


@command("repeat", "run a block a number of times")
def repeat(ctx, a: A.Repeat):
    """
    ## Syntax

        repeat N { COMMANDS }

    ## Examples

        repeat 10 { shear 0.01; stress }
        repeat 3 {
            relax 0.1
            energy
        }
        { relax 0.1; energy } 3    // Surface Evolver's spelling of the same loop

    ## Description

    Runs the block N times. N is evaluated once, before the first pass. Surface
    Evolver's repetition counts are the same loop: `{ COMMANDS } N` (a block, then N, on
    its line) and `NAME N` (a procedure without parameters run N times: `gogo := { r; g
    5 }` then `gogo 2`; there N is a number as written, not an expression). Unlike SE's, they are loops for `break`
    and `continue`. A block alone, `{ COMMANDS }` without N, is refused: give it its count.

    ## Restrictions

    N is a whole number >= 0. The `{` must be on the same line as `repeat`. Ctrl-C stops
    the loop between commands (the foam stays as the last finished command left it).
    `break` leaves the loop, `continue` starts its next pass.

    ## Related

    for, while, foreach, if, break, procedure

    ## Default

    none
    """

    def setup() -> dict:
        n = ctx.integer(a.count, "the repeat count", minimum=0)
        if n > 10**9:  # the same cap as `for` (docs/limits.md)
            raise FrothError(f"repeat runs a block at most 1e9 times, not {n}", ctx.loc(a.count))
        return {"n": n}

    ctx.loop("repeat", setup, lambda frame: range(frame["pass"], frame["n"]), a.body.node)
    return None


@command("for", "loop a variable over a range or a list of values")
def for_(ctx, a: A.ForTo | A.ForIn):
    """
    ## Syntax

        for VAR = A to B [step C] { COMMANDS }
        for VAR in A..B { COMMANDS }
        for VAR in V1, V2, ... { COMMANDS }

    ## Examples

        for i = 1 to 5 { print i }
        for eps = 0 to 1 step 0.25 { print eps }
        for i in 1..count(bubble) { print bubble[i].area }
        for e in 0.5, 1, 2 {
            set E_hat e
            print e
        }

    ## Description

    The first form counts VAR from A to B inclusive in steps of C (negative C counts down);
    the bounds are evaluated once. `for VAR in A..B` counts the whole numbers A, A+1, ..., B
    (none when B < A). The last form takes VAR through the listed values in order. VAR is an
    ordinary variable and keeps its last value after the loop. `break` leaves the loop,
    `continue` starts its next pass.

    ## Restrictions

    C must not be 0. A range is counted as A + k C for whole k (no accumulated rounding),
    and B is included if it is reached within 1e-9 of a step. A and B of `A..B` are whole
    numbers. VAR may not be the name of a setting or a quantity (`time`, `strain`,
    `energy`): that is an error naming both.

    ## Related

    repeat, while, foreach, if, break

    ## Default

    step 1
    """
    var = str(a.var)
    if isinstance(a, A.ForTo):

        def setup() -> dict:
            x0 = ctx.number(a.start)
            x1 = ctx.number(a.stop)
            dx = ctx.number(a.step) if a.step is not None else 1.0
            if dx == 0:
                raise FrothError("the for step must not be 0", ctx.loc(a.step))
            n = int((x1 - x0) / dx + 1e-9) + 1 if (x1 - x0) * dx >= 0 else 0
            if n > 10**9:
                raise FrothError("the for loop would run more than 1e9 times", ctx.loc(a.meta))
            ctx.check_variable_name(var, ctx.loc(a.var))
            return {"a": x0, "c": dx, "n": n}

        def steps(frame):
            for k in range(frame["pass"], frame["n"]):
                if not frame.get("resumed"):
                    ctx.assign_name(var, frame["a"] + k * frame["c"])
                yield k

        ctx.loop("for", setup, steps, a.body.node)
        return None

    def listed() -> dict:
        values = [ctx.number(v) for v in a.values]
        ctx.check_variable_name(var, ctx.loc(a.var))
        return {"values": values}

    def passes(frame):
        for k in range(frame["pass"], len(frame["values"])):
            if not frame.get("resumed"):
                ctx.assign_name(var, frame["values"][k])
            yield k

    ctx.loop("for", listed, passes, a.body.node)
    return None


@command("if", "run a block when a condition holds")
def if_(ctx, a: A.If):
    """
    ## Syntax

        if COND { COMMANDS }
        if COND { COMMANDS } else { COMMANDS }
        if COND { COMMANDS } else if COND { COMMANDS } else { COMMANDS }
        if COND then STATEMENT [else STATEMENT]

    ## Examples

        if n > 100 { print "big" } else { print "small" }
        if e >= 1 and not (mu < 0.5 or mu > 2) { relax 1 }
        if stress.sxy > 0.1 {
            print "yielding"
        }
        else if count(film where length < 2*l_min) > 0 {
            print "short films"
        }
        else {
            print "fine"
        }

    ## Description

    COND compares expressions with `==`, `!=`, `<`, `<=`, `>`, `>=` and combines them with
    `and`, `or`, `not` (loosest first: or, and, not, comparison); parentheses group.
    A bare expression is true when it is not 0. Expressions read the foam when they are
    evaluated: `stress.sxy`, `info.bubbles`, `energy`, `time`, `strain`, `t1.count`, every
    setting by name (`E_hat`, `l_min`), the last `modulus`/`yield`/`moduli` result
    (`modulus.G`, `yield.sigma_Y`, `moduli.G1`), elements (`film[3].length`) and aggregates
    (`count(film where length < 2*l_min)`, `sum(bubble, area)`; see `foreach`).

    `else` (and `else if`) may follow the `}` on the same line or start the next line;
    blank lines and comments may stand between. Surface Evolver's `if C then S else S`
    takes one statement (or a `{ }` block) after `then` and after `else`, on one line; a
    dangling `else` belongs to the innermost `if`.

    ## Restrictions

    Comparisons do not chain (write `a < b and b < c`). Blocks `{ }` nest at most 50 deep in
    a file (an `else if` counts as a block inside the `else`; a procedure's body counts from
    its own `{`): a deeper one is refused before anything runs. In the REPL an `if` runs as soon
    as its line is complete, so there an `else` must be on the `}` line (or put the whole
    `if` inside `{ }`).

    ## Related

    while, for, repeat, foreach

    ## Default

    none
    """
    back = ctx.resume_frame("if")
    branch = back["branch"] if back is not None else (0 if ctx.value(a.cond) else 1)
    if branch == 1 and a.orelse is None:
        return None
    ctx.position.append({"k": "if", "branch": branch})
    try:
        ctx.visit(a.body.node if branch == 0 else a.orelse.node)
    finally:
        ctx.position.pop()
    return None


@command("while", "run a block as long as a condition holds")
def while_(ctx, a: A.While):
    """
    ## Syntax

        while COND { COMMANDS }
        while COND do STATEMENT

    ## Examples

        while stress.sxy < 0.2 { shear 0.01 }
        n = 0
        while n < 10 {
            n = n + 1
            if n == 3 { continue }
            if energy < 4 { break }
        }

    ## Description

    Evaluates COND (as `if` does: comparisons, `and`, `or`, `not`, quantities such as
    `stress.sxy` or `count(film where length < 2*l_min)` read from the foam now) and, while
    it is true, runs the block and evaluates it again. `break` leaves the loop, `continue`
    starts its next pass (COND is evaluated first). Surface Evolver's `while C do S` takes
    one statement (or a `{ }` block) after `do`.

    ## Restrictions

    A loop that never ends runs until stopped: Ctrl-C (in the REPL and under `froth run`)
    stops it between commands, with the foam as the last finished command left it.

    ## Related

    if, for, repeat, foreach, break, continue

    ## Default

    none
    """

    def passes(frame):
        k = frame["pass"]
        while frame.get("resumed") or ctx.value(a.cond):  # (a resumed pass was begun)
            yield k
            k += 1

    ctx.loop("while", dict, passes, a.body.node)
    return None


@command("break", "leave the innermost loop")
def break_(ctx, a: A.NoArguments):
    """
    ## Syntax

        break

    ## Examples

        repeat 100 {
            shear 0.01
            if stress.sxy > 0.3 { break }
        }

    ## Description

    Leaves the innermost `repeat`, `for`, `while` or `foreach` at once; the script goes on
    after the loop.

    ## Restrictions

    Only inside a loop (an error before the script runs otherwise); inside a procedure, only
    inside a loop of that procedure.

    ## Related

    continue, while, repeat, for, foreach

    ## Default

    none
    """
    raise BreakLoop()


@command("continue", "start the next pass of the innermost loop")
def continue_(ctx, a: A.NoArguments):
    """
    ## Syntax

        continue

    ## Examples

        for i in 1..10 {
            if i == 5 { continue }
            print i
        }

    ## Description

    Skips the rest of the innermost loop's block: `repeat` and `for` go on with their next
    pass, `while` evaluates its condition again, `foreach` goes to the next element.

    ## Restrictions

    Only inside a loop (an error before the script runs otherwise).

    ## Related

    break, while, repeat, for, foreach

    ## Default

    none
    """
    raise ContinueLoop()


@command("foreach", "run a block for every film, bubble or vertex (that matches a condition)")
def foreach(ctx, a: A.Foreach):
    """
    ## Syntax

        foreach film NAME [where COND] { COMMANDS }
        foreach bubble NAME [where COND] { COMMANDS }
        foreach vertex NAME [where COND] { COMMANDS }
        foreach edge NAME [where COND] [do] { COMMANDS }
        foreach KIND NAME [where COND] do STATEMENT
        foreach KIND [where COND] do STATEMENT

    ## Examples

        foreach film f where f.length < 2*l_min { print f.id, f.length, f.bubbles }
        foreach bubble b where sides == 5 {
            set bubble[b.id].target_area 1.1*b.target_area
        }
        print count(film where length < 2*l_min), sum(bubble, area), avg(bubble, pressure)
        print max(bubble where sides == 5, pressure), min(film, length)
        print film[3].length, bubble[1].x, vertex[2].fixed
        foreach edge e where e.length < 0.01 do { print e.id, e.film }
        print total_energy, body[1].area, edge_count

    ## Description

    Runs the block once for each element, in id order, with NAME standing for it:
    `NAME.ATTR` reads an attribute (read when evaluated), `NAME.id` its id. In COND the
    attributes may also be written bare (`where length < 0.1`). One element is
    `film[i]`, `bubble[i]`, `vertex[i]`; aggregates over all elements (or those matching
    `where COND`, attributes bare inside) are `count(KIND [where COND])` and
    `sum|min|max|avg(KIND [where COND], EXPR)`.

    Attributes. film: `id`, `length`, `tension` (length-weighted mean at the current
    E_hat), `rest_tension` (gamma_eq), `surfactant` (mass), `points` (points along it,
    both ends included), `bubbles` (the two ids, left and right of its direction; 0 is the
    outside; `bubble1`, `bubble2` one each). bubble: `id`, `area`, `target_area`,
    `pressure`, `sides` (films around it), `perimeter`, `x`, `y` (centroid of its loop,
    unwrapped from its first point). vertex (every point, as `dump` writes them): `id`,
    `x`, `y`, `films` (ids of the films it is on), `valence` (2 inside a film, 3 at a
    Plateau vertex), `fixed` (1 or 0). edge (a segment, as `dump` writes it): `id`,
    `length`, `tension`, `surfactant`, `concentration` (mass / length), `film`, `v1`, `v2`
    (its vertex ids). Lists of ids print; they are not numbers.

    For Surface Evolver users: `body[i]` and `facet[i]` are `bubble[i]`, `edge` is SE's
    edge (froth's segment; a film is a chain of them), `do` may precede the block or one
    statement, NAME may be left out (`foreach edge where length > 0.1 do printf "%d\\n",
    id`: the body reads the attributes bare, as COND does), and
    `total_energy`, `vertex_count`, `edge_count`, `facet_count`, `body_count` read as in
    SE.

    `pressure` is the gas law C_w (A0/A_av)/A under `pressure gas`; under `pressure exact`
    the pressures are the area constraints' multipliers, read from Laplace's law
    (P_left - P_right = gamma kappa on every curved film) by least squares, with mean 0 on a
    torus (only differences have a meaning there).

    Ids are those `dump` writes and `load` reads: bubbles are the faces 1..B, vertices the
    points 1..P, edges the segments 1..S, films 1..F in the order of their segments in a
    dump. Bubble and film ids are stable through T1s (a swap rewires the film in place)
    and remeshing (every film is kept, in order); vertex and edge ids change when the
    dynamics split or merge segments (relax, shear, oscillate renumber the points and
    segments of the films they remesh). The ids of a `foreach` are those at its start; an
    id that no longer exists is an error.

    ## Restrictions

    Needs a foam. NAME may not be a variable, a setting or a quantity name. A script
    variable with the name of an attribute is an error where the attribute is written bare.

    ## Related

    fix, set, while, for, info

    ## Default

    every element (no where)
    """
    kind = element_kind(a.kind)
    anonymous = a.name is None  # SE's `foreach edge do print length`: attributes bare
    name = "" if anonymous else str(a.name)
    if not anonymous:
        ctx.check_variable_name(name, ctx.loc(a.name))
    if name in ctx.env():
        raise FrothError(
            f"'{name}' is a variable; a foreach name must be a new name", ctx.loc(a.name)
        )

    chosen = None  # with a read-only body: the where over whole arrays, once

    def passes(frame):
        for index in range(frame["pass"], frame["n"]):
            ctx.check_interrupt()
            if index >= ctx.table().count(kind):
                raise FrothError(
                    f"{kind} {index + 1} no longer exists (the block changed the topology)",
                    ctx.loc(a.meta),
                )
            ctx.bound[name] = (kind, index)
            if chosen is not None:
                if index not in chosen:
                    continue
            elif a.where is not None and not frame.get("resumed"):
                ctx.current.append((kind, index))
                try:
                    keep = ctx.value(a.where)
                finally:
                    ctx.current.pop()
                if not keep:
                    continue
            if anonymous:  # the body reads the element's attributes bare
                ctx.current.append((kind, index))
            try:
                yield index
            finally:
                if anonymous:
                    ctx.current.pop()

    # a body that changes nothing the element table reads keeps one table for every pass
    walls = ctx.session.foam.constraints if ctx.session.foam is not None else None
    moving = walls is not None and bool(walls.par_names)
    read_only = vectorized.read_only(a.body.node, COMMANDS, moving)
    held = ctx.one_table() if read_only else nullcontext()
    with held:
        if read_only and a.where is not None:
            outer = ctx.bound.get(name)
            ctx.bound[name] = (kind, 0)
            try:
                found = vectorized.selected(ctx, kind, a.where, None if anonymous else name)
            finally:
                if outer is None:
                    del ctx.bound[name]
                else:
                    ctx.bound[name] = outer
            chosen = set(found) if found is not None else None
        if anonymous:
            ctx.loop("foreach", lambda: {"n": ctx.table().count(kind)}, passes, a.body.node)
            return None
        ctx.bound[name] = (kind, 0)
        try:
            ctx.loop("foreach", lambda: {"n": ctx.table().count(kind)}, passes, a.body.node)
        finally:
            del ctx.bound[name]
    return None


def _set_fixed(ctx, elem: A.Element, fixed: bool) -> None:
    """`fix` (``fixed`` True) and `unfix`: set the vertex's flag, after the check that it may
    change (only a point that ends films can be fixed; one that ends a film, with fewer than
    three films, must stay fixed)."""
    kind, index = ctx.element(elem)
    if kind != "vertex":
        raise FrothError(f"only vertices can be fixed, not a {kind}", ctx.loc(elem))
    foam = ctx.session.need_foam()
    if fixed and not foam.is_vertex[index]:
        raise FrothError(
            f"vertex {index + 1} is a point inside a film; only points that end films can be fixed",
            ctx.loc(elem),
        )
    if not fixed:
        valence = ctx.table().value("vertex", "valence", index)
        if foam.fixed[index] and valence < 3:
            raise FrothError(
                f"vertex {index + 1} ends a film with {int(valence)} segment(s) and must stay fixed",
                ctx.loc(elem),
            )
    foam.fixed[index] = fixed
    ctx._table = None


@command("fix", "hold a vertex still: it no longer relaxes")
def fix(ctx, a: A.Fix):
    """
    ## Syntax

        fix vertex[ID]

    ## Examples

        fix vertex[1]
        foreach vertex v where v.valence == 3 and v.x < 0.1 { fix vertex[v.id] }

    ## Description

    Fixes the vertex (a point that ends films: a Plateau vertex) with this id (as `dump`
    writes it): the dynamics no longer move it and the films ending at it never T1. `dump`
    writes it `fixed`. Under shear a fixed vertex is kept as an affine point: it moves with
    the imposed strain, x += d(strain) y, like every point and the box, and only does not
    relax. Held in place instead, it would be dragged through the periodic images of the
    sheared box and the films ending at it would stretch without bound.

    ## Restrictions

    Needs a foam. Only points that end films can be fixed (a point inside a film cannot:
    the film would have to be split there).

    ## Related

    unfix, foreach, dump

    ## Default

    none
    """
    _set_fixed(ctx, a.element, True)
    return None


@command("unfix", "let a fixed vertex move again")
def unfix(ctx, a: A.Fix):
    """
    ## Syntax

        unfix vertex[ID]

    ## Examples

        unfix vertex[1]

    ## Description

    The vertex moves with the dynamics again (see `fix`).

    ## Restrictions

    Needs a foam. A fixed vertex where fewer than three films meet stays fixed (it is the
    end of a film, which a free point cannot be).

    ## Related

    fix, foreach

    ## Default

    none
    """
    _set_fixed(ctx, a.element, False)
    return None


@command("refine", "split every segment in two at its midpoint", aliases=("r",))
def refine(ctx, a: A.NoArguments):
    """
    ## Syntax

        refine
        refine N

    ## Examples

        honeycomb 2 2
        refine
        print count(edge), count(film)
        r 2    // Surface Evolver's spelling: refine twice

    ## Description

    Splits every segment of every film at its midpoint (Surface Evolver's `r`): the new
    point is an interior point of its film, each half keeps half the surfactant (so the
    concentration, the tensions, the lengths, the areas and the energy are unchanged), and
    the film, bubble and Plateau-vertex ids stay. Reports `points` and `segments`.
    `refine N` (or SE's `r N`) refines N times, as `repeat N { refine }`.

    ## Restrictions

    Needs a foam; refused when it would make more than 10,000,000 segments. The mesh stays
    refined: `l_min` and `l_max`, while they follow the foam's scale (not set), halve with
    each `refine` of the foam (0.07 and 0.4 sqrt(A_av) / 2^k after k of them; a new foam
    starts again), so the remesher neither merges the halves back nor lets them grow past
    the new l_max. A set `l_min` or `l_max` stays as set: the dynamics then merge segments
    shorter than it again at their next step (`set l_min auto`, or a lower value, keeps the
    finer mesh). Vertex and edge ids change: the new points come after the old ones, and
    every segment becomes two consecutive ones.

    ## Related

    t1, set, info

    ## Default

    none
    """
    foam = ctx.session.need_foam()
    S, P = foam.n_segments, foam.n_points
    if 2 * S > MAX_REFINED_SEGMENTS:
        raise FrothError(
            f"refine would make {2 * S} segments (at most {MAX_REFINED_SEGMENTS})",
            ctx.loc(a.meta),
        )
    snap = user_data.snapshot(foam)
    d = foam.seg_vectors()
    mid = np.arange(P, P + S)  # the new point of segment s is P + s
    a = np.empty(2 * S, dtype=np.int64)
    b = np.empty(2 * S, dtype=np.int64)
    a[0::2], b[0::2] = foam.seg_a, mid
    a[1::2], b[1::2] = mid, foam.seg_b
    wrap = np.zeros((2 * S, 2), dtype=np.int64)
    wrap[1::2] = foam.seg_wrap  # the second half crosses the box if the segment did
    half = foam.seg_mass / 2
    mass = np.empty(2 * S)
    mass[0::2], mass[1::2] = half, foam.seg_mass - half
    foam.pos = np.concatenate([foam.pos, foam.pos[foam.seg_a] + d / 2])
    foam.fixed = np.concatenate([foam.fixed, np.zeros(S, dtype=bool)])
    foam.is_vertex = np.concatenate([foam.is_vertex, np.zeros(S, dtype=bool)])
    foam.seg_a, foam.seg_b, foam.seg_wrap, foam.seg_mass = a, b, wrap, mass
    foam.film_start = 2 * foam.film_start
    user_data.carry(foam, snap)  # both halves keep an edge attribute (as SE's refine)
    ctx._table = None
    ctx.session.settings.refined()  # the lengths that follow the foam halve: it stays refined
    return {"points": foam.n_points, "segments": foam.n_segments}


@command("procedure", "define a named block of commands with parameters")
def procedure(ctx, a: A.Procedure):
    """
    ## Syntax

        procedure NAME(P1, P2, ...) { COMMANDS }
        procedure NAME { COMMANDS }

    ## Examples

        procedure step(de) {
            shear de
            stress
        }
        step(0.01)
        repeat 10 { step(0.02) }

        procedure report { info; energy }
        report

    ## Description

    Defines NAME; a statement `NAME(ARGS)` (or `NAME` when there are no parameters) runs
    the block with the parameters bound to the argument values. Parameters and variables
    first assigned inside the procedure are local to the call; other variables are the
    script's globals. Procedures may call themselves.

    ## Restrictions

    A procedure must be defined before it runs (calls to names defined nowhere in the
    script or its includes are errors before anything runs). Calls nest at most 100 deep,
    wherever the call sits (inside any number of blocks): the 101st nested call is refused at
    that call, `procedure calls nested more than 100 deep`. `froth check` refuses the same
    call, with the same message, when the depth is in the text: a chain of procedures calling
    one another (in any branch); a procedure that calls itself, directly or through others,
    nests as deep as its values say when it runs, so check accepts it with a note saying so
    and run stops it at the 101st call. A body's blocks count from its own `{` towards the limit of 50 nested blocks
    (`help if`). A command name cannot be a procedure name.

    ## Related

    include, repeat

    ## Default

    none
    """
    ctx.define(str(a.name), [str(p) for p in a.params], a.body.node, a.name)
    return None


@command("help", "show the help page of a command, or list the commands")
def help_(ctx, a: A.Help):
    """
    ## Syntax

        help
        help NAME

    ## Examples

        help
        help shear
        help set

    ## Description

    `help` lists every command with a one-line summary; `help NAME` prints the command's page
    (the same text as docs/commands/NAME.md): Syntax, Examples, Description, Restrictions,
    Related, Default. `help set` also lists every setting.

    ## Restrictions

    none

    ## Related

    set

    ## Default

    none
    """
    name_tok = a.name
    if name_tok is None:
        ctx.session.say(overview())
        return None
    name = canonical(str(name_tok))
    if name is None:
        answer = se_answer(str(name_tok))
        raise FrothError(
            f"no help for '{name_tok}': " + (answer[0] if answer else "not a command"),
            ctx.loc(name_tok),
            hint=answer[1]
            if answer is not None
            else suggest(str(name_tok), command_names()) or "`help` lists the commands",
        )
    ctx.session.say(help_text(name).rstrip())
    return None


@command("quit", "stop the script (in the REPL: leave)", aliases=("exit", "q"))
def quit_(ctx, a: A.NoArguments):
    """
    ## Syntax

        quit
        exit

    ## Examples

        if bad { print "giving up"; quit }

    ## Description

    Stops the running script successfully; in the REPL, leaves it (as Ctrl-D does). An
    open `record` file is closed.

    ## Restrictions

    none

    ## Related

    help

    ## Default

    none
    """
    raise QuitScript()
