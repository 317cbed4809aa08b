"""Surface Evolver's commands and keywords that froth does not have, with froth's answer.
(The SE commands froth has are in froth.interp.se_commands and froth.interp.se_lang.)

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
    "read": (
        "froth has no read command (Surface Evolver's running of a file of commands)",
        '`include "FILE"` runs the commands of FILE here; `load "FILE"` reads a datafile',
    ),
    "pop": (
        "froth has no pop (Surface Evolver's splitting of a vertex of more than three edges): "
        "froth's vertices always have three films (a datafile's vertex of four or more edges "
        "is refused at its line, and a T1 passes the four-fold vertex in one swap), so there "
        "is none to pop",
        "`t1 film[ID]` swaps a film's neighbours now (Surface Evolver's t1_edgeswap); the "
        "dynamics swap every film shorter than l_min themselves",
    ),
    "constraint": (
        "constraints are declared in a datafile, as in Surface Evolver (`constraint N` then "
        "`formula: LHS = RHS`, docs/scenes.md), not in a script",
        "in a script, `print constraint[N].fy` reads the force on one",
    ),
    "boundary": (
        "froth has no boundary (Surface Evolver's parametrised curve x = f(p), y = g(p)) yet",
        "a constraint in the datafile (`constraint N` with `formula: LHS = RHS`) holds points "
        "on a curve given by an equation (docs/scenes.md); `fix vertex[ID]` holds one still",
    ),
    "diffusion": (
        "froth has no diffusion command (Surface Evolver's toggle of its DIFFUSION): gas "
        "diffusion through the films is froth's setting `diffusion`",
        "`set diffusion K` turns it on with SE's constant K (a datafile's DIFFUSION K sets "
        "it too), `set diffusion 0` off (docs/coarsening.md)",
    ),
}

# Surface Evolver's other single-letter commands (its manual, "Single-letter commands"), each
# case-sensitive as in SE (`U` is not `u`): (what it does in SE, froth's answer)
_LETTERS = {
    "c": ("report the count of elements", "`info` prints the counts of vertices, films, bubbles"),
    "i": ("information on status", "`info` prints the foam's counts, areas, time and strain"),
    "d": (
        "dump the surface",
        '`dump "f.fe"` writes Surface Evolver\'s format, `dump "f.froth"` froth\'s',
    ),
    "s": ("screen display", '`show` opens a live window; `plot "f.png"` draws the foam to a file'),
    "P": (
        "graphics output",
        '`plot "f.png"` (or .pdf, .svg) draws the foam; `dump "f.vtu"` for ParaView',
    ),
    "A": ("set variables and parameters", "`set` with no arguments lists froth's settings"),
    "f": ("set the diffusion constant", "`set diffusion K` (docs/coarsening.md)"),
    "t": (
        "remove tiny edges",
        "froth swaps (T1) every film shorter than `l_min` itself: `set l_min`",
    ),
    "l": (
        "subdivide long edges",
        "froth splits every segment longer than `l_max` itself: `set l_max`",
    ),
    "o": (
        "pop non-minimal vertices",
        "froth's vertices always have three films, so none needs popping",
    ),
    "O": (
        "pop non-minimal edges",
        "froth's vertices always have three films, so none needs popping",
    ),
    "j": ("jiggle the vertices", "froth has no random moves; `vertex[ID].x += D` moves one vertex"),
    "m": (
        "toggle the fixed motion scale",
        "froth's time step is `set dt` (or `auto`) and `set accuracy`",
    ),
    "M": (
        "toggle the linear/quadratic model",
        "froth's films are chains of straight segments (`refine` halves them)",
    ),
    "G": ("set gravity", "froth's foams are weightless (the paper's horizontal 2D foam)"),
    "e": (
        "extrapolate the energy",
        "`energy` prints the energy; `refine` and `relax until TOL` show its convergence",
    ),
    "C": ("run consistency checks", "froth checks a foam when it loads it (`froth check FILE`)"),
    "w": (
        "weed out small triangles",
        "a 2D string foam has no facets; froth keeps segments in [l_min, l_max]",
    ),
}
for _letter, (_what, _hint) in _LETTERS.items():
    SE_ANSWERS.setdefault(_letter, (f"froth has no {_letter} (Surface Evolver's: {_what})", _hint))

# the aggregates of no element, as Surface Evolver 2.70 gives them (measured with
# `printf "%.17g"` of each over `edge where length > 100`): count and sum 0, avg 0, max
# -1e38 and min 1e38 (SE's starting values, left as they are when nothing matches)
EMPTY_AGGREGATE = {"avg": 0.0, "max": -1e38, "min": 1e38}

# assignment operators of SE that froth's language does not have yet
SE_OPERATORS = (":=", "+=", "-=", "*=", "/=")


def se_answer(word: str) -> tuple[str, str] | None:
    """(message, hint) for a Surface Evolver word froth does not have, else None."""
    entry = SE_ANSWERS.get(word)
    if entry is None and len(word) > 1:  # one letter is as typed: SE's `U` is not its `u`
        entry = SE_ANSWERS.get(word.lower())
    if entry is None:
        return None
    return entry
