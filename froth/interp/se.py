"""Surface Evolver's commands and keywords that froth does not have, with froth's answer.

A Surface Evolver user types SE's spellings (`g 10`, `r`, `hessian`, `constraint 1`); a
"did you mean" guessed from the letters sends them to an unrelated froth command (`define`
is not `refine`, `quantity` is not `quit`). This table is looked up first, by the exact word
(as typed, else lower-cased: SE's `V` and `v` differ): the message says "froth has no X" and names the nearest froth command.
docs/surface-evolver.md lists the same words with what froth does for each (a test keeps
the two in step).
"""

from __future__ import annotations

# word -> (the message, the hint naming froth's nearest command)
SE_ANSWERS: dict[str, tuple[str, str]] = {
    "g": (
        "froth has no g (Surface Evolver's gradient-descent iteration)",
        "`relax until TOL` runs Newton to the constrained equilibrium (TOL on the force "
        "residual); `relax T` runs the viscous dynamics for a time T",
    ),
    "r": ("froth has no r (Surface Evolver's refine)", "write `refine` (every segment halved)"),
    "u": (
        "froth has no u (Surface Evolver's equiangulation, of facets: a 2D foam has none)",
        "froth keeps segment lengths in [l_min, l_max] itself while it runs",
    ),
    "V": (
        "froth has no V (Surface Evolver's vertex averaging)",
        "`relax until TOL` moves the points to the equilibrium instead",
    ),
    "v": (
        "froth has no v (Surface Evolver's volume report)",
        "`areas` prints every bubble's area and target",
    ),
    "hessian": (
        "froth has no hessian (Surface Evolver's Newton step)",
        "`relax until TOL` runs Newton on the constrained energy to the tolerance",
    ),
    "hessian_seek": (
        "froth has no hessian_seek (Surface Evolver's Newton step with a line search)",
        "`relax until TOL` runs Newton with a line search on the constrained energy",
    ),
    "t1_edgeswap": (
        "froth has no t1_edgeswap (Surface Evolver's T1 on an edge)",
        "write `t1 film[ID]`",
    ),
    "list": (
        "froth has no list yet (Surface Evolver's element listing)",
        "`print film[ID].length` prints one attribute, `info` the foam's counts",
    ),
    "histogram": (
        "froth has no histogram yet (Surface Evolver's histogram(ELEMENT, ATTR))",
        "the aggregates count, sum, min, max and avg: `print max(film, length)`",
    ),
    "printf": ("froth has no printf yet (C formats)", 'write `print "text", EXPR`'),
    "q": ("froth has no q (Surface Evolver's quit)", "write `quit`"),
    "constraint": (
        "constraints are declared in a datafile, as in Surface Evolver (`constraint N` then "
        "`formula: LHS = RHS`, docs/scenes.md), not in a script",
        "in a script, `print constraint[N].fy` reads the force on one",
    ),
    "boundary": (
        "froth has no boundaries yet (Surface Evolver's constraint/boundary: planned, see "
        "docs/surface-evolver.md)",
        "the nearest froth feature is `fix vertex[ID]` (a vertex held in place)",
    ),
    "quantity": (
        "froth has no quantities yet (Surface Evolver's `quantity NAME energy method M`: "
        "planned, see docs/surface-evolver.md)",
        "`energy` prints the film energy; `print sum(film, length)` sums over films",
    ),
    "define": (
        "froth has no define yet (Surface Evolver's variables and user attributes: "
        "planned, see docs/surface-evolver.md)",
        "a script variable is `NAME = EXPR`; `help print` lists the element attributes",
    ),
    "unset": (
        "froth has no unset yet (Surface Evolver's `unset body[ID] target`)",
        "`set bubble[ID].target_area VALUE` sets a target area",
    ),
    "diffusion": (
        "froth has no gas diffusion between bubbles (Surface Evolver's DIFFUSION)",
        "bubble areas are held by `set pressure gas` (P·A = C_w) or `set pressure exact`",
    ),
    "then": (
        "froth has no `if C then S` yet",
        "write `if C { COMMANDS } else { COMMANDS }`",
    ),
}

# assignment operators of SE that froth's language does not have yet
SE_OPERATORS = (":=", "+=", "-=", "*=", "/=")


def se_answer(word: str) -> tuple[str, str] | None:
    """(message, hint) for a Surface Evolver word froth does not have, else None."""
    entry = SE_ANSWERS.get(word) or SE_ANSWERS.get(word.lower())
    if entry is None:
        return None
    return entry


def operator_answer(name: str, op: str, rest: str) -> tuple[str, str]:
    """(message, hint) for `NAME op= EXPR`: froth writes it `NAME = NAME op EXPR`."""
    rest = rest.strip() or "EXPR"
    if op == ":=":
        return "froth has no := yet", f"write {name} = {rest}"
    return f"froth has no {op} yet; write {name} = {name} {op[0]} {rest}", ""
