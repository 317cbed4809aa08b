"""Starting-foam recipes for the paper scripts: how the Voronoi foam is made and relaxed.

Zaccagnino & Cox (2020), section 2.3: "we start from the coordinates of n random seed points
and generate a Voronoi tessellation", then evolve it "with an initially uniform concentration
of surfactant ... towards an equilibrated foam"; sections 3.1 and 4 state the polydispersity
mu2(A_b) of the foam (0.22 at n = 320, 0.11 at n = 100). The paper does not say how a Voronoi
foam of Poisson points (mu2 ~ 0.27 on average) comes to have those mu2, nor how long it is
relaxed. A recipe is one answer, stated in full:

    poisson   the Voronoi tessellation of n Poisson points, unsmoothed (mu2 is whatever the
              points give: 0.27 +- 0.03 at n = 320, 0.27 +- 0.06 at n = 100)
    lloyd     the same points Lloyd-smoothed until mu2 is the stated value (froth's
              ``voronoi N mu2 M``; the scripts' default before this recipe table)
    select    unsmoothed Poisson points, keeping only point sets whose mu2 is within
              SELECT_BAND of the stated value: foam k is the k-th seed (1, 2, 3, ...) that
              qualifies. Reads the paper literally (random points, no smoothing) and meets its
              mu2; at n = 100 no seed in the first 2000 reaches 0.11, so section 4 has no
              select recipe.

and a relaxation, the other half of the recipe (``--relax``):

    time:T    the dynamics for a time T (the paper's "evolve ... towards an equilibrated
              foam", read as a finite evolution; T = 5 is 55 T_lambda at A_av = 0.09)
    rest:TOL  to rest: froth's equilibrium (`relax until TOL`, a Newton solve of the force
              balance with the mesh kept up), the surfactant equilibrated by exchange
    speed:V   the dynamics until the fastest point is slower than V (the scripts' choice
              before this table: speed 1e-3 in section 3, 1e-4 in section 4)

    make_foam(recipe, k, n, area, mu2)   (foam, report) for foam number k (k = 1, 2, ...)
    relax(foam, settings, how)            relax in place; a summary dict
    parse_relax(text)                      "time:5" -> ("time", 5.0)
"""

from __future__ import annotations

import argparse
import time

from froth.errors import FrothError
from froth.kernel import protocols
from froth.mesh.generate import voronoi
from froth.mesh.geometry import bubble_areas, mu2, stress

RECIPES = ("poisson", "lloyd", "select")
SELECT_BAND = 0.015  # |mu2 - target| for the select recipe
SELECT_SEARCH = 2000  # seeds tried before the select recipe gives up
RELAX_KINDS = ("time", "rest", "speed")

_selected: dict[tuple, list[int]] = {}


def select_seed(k: int, n: int, area: float, target: float) -> int:
    """The k-th seed (k >= 1) whose unsmoothed n-bubble Voronoi foam has |mu2 - target| <
    SELECT_BAND. Raises FrothError if fewer than k qualify among the first SELECT_SEARCH."""
    if k < 1:
        raise FrothError(f"select recipe: foams are numbered from 1, not {k}")
    key = (n, area, target)
    found = _selected.setdefault(key, [])
    seed = found[-1] + 1 if found else 1
    while len(found) < k and seed <= SELECT_SEARCH:
        _foam, report = voronoi(n, seed=seed, area=area)
        if abs(report["mu2"] - target) < SELECT_BAND:
            found.append(seed)
        seed += 1
    if len(found) < k:
        raise FrothError(
            f"select recipe: only {len(found)} of the first {SELECT_SEARCH} seeds give an "
            f"unsmoothed {n}-bubble foam with mu2 within {SELECT_BAND} of {target}"
        )
    return found[k - 1]


def make_foam(recipe: str, k: int, n: int, area: float, target_mu2: float):
    """Foam number k (k = 1, 2, ...) of ``recipe``: (foam, report) as froth.mesh.generate's
    voronoi, with report["recipe"] and report["seed"] (the Voronoi seed actually used)."""
    if recipe == "poisson":
        seed = k
        foam, report = voronoi(n, seed=seed, area=area)
    elif recipe == "lloyd":
        seed = k
        foam, report = voronoi(n, seed=seed, area=area, mu2=target_mu2)
    elif recipe == "select":
        seed = select_seed(k, n, area, target_mu2)
        foam, report = voronoi(n, seed=seed, area=area)
    else:
        raise FrothError(f"unknown recipe {recipe!r}: one of {', '.join(RECIPES)}")
    report = dict(report)
    report.update(recipe=recipe, seed=seed, foam_index=k)
    return foam, report


def parse_relax(text: str) -> tuple[str, float]:
    """ "time:5", "rest:1e-6" or "speed:1e-3" -> (kind, value)."""
    kind, _, value = str(text).partition(":")
    if kind not in RELAX_KINDS or not value:
        raise FrothError(f"relax must be time:T, rest:TOL or speed:V, not {text!r}")
    v = float(value)
    if not v > 0:
        raise FrothError(f"relax {kind} needs a positive value, not {value}")
    return kind, v


def relax(foam, settings, how: str) -> dict:
    """Relax ``foam`` in place as ``how`` says (parse_relax). Returns froth's summary plus
    wall (s), the stress at the end (``stress``: froth.mesh.geometry.stress's dict, and its
    gamma_av and sxy), mu2 after, relax_t1 (T1s during the relaxation)."""
    kind, value = parse_relax(how)
    t1_before = len(foam.t1_log)
    t0 = time.perf_counter()
    if kind == "time":
        summary = protocols.relax(foam, settings, time=value)
    elif kind == "rest":
        summary = protocols.relax(foam, settings, until=value)
    else:
        summary = protocols.relax(foam, settings, until=value, method="speed")
    out = dict(summary)
    st = stress(foam, float(settings.E_hat))
    out.update(
        relax=how,
        wall=time.perf_counter() - t0,
        stress=st,
        gamma_av=float(st["gamma_av"]),
        sxy=float(st["sxy"]),
        mu2_after=float(mu2(bubble_areas(foam))),
        relax_t1=len(foam.t1_log) - t1_before,
    )
    return out


# The scripts' defaults (docs/paper.md, "The starting foam", argues the choice).
DEFAULT = {"s3": ("select", "time:5"), "s4": ("lloyd", "time:5")}


def add_arguments(parser, section: str) -> None:
    """--recipe and --relax on a paper script's parser, with the section's defaults."""
    recipe, how = DEFAULT[section]
    choices = RECIPES if section == "s3" else tuple(r for r in RECIPES if r != "select")
    parser.add_argument(
        "--recipe",
        choices=choices,
        default=recipe,
        help=f"starting foam: {', '.join(choices)} (scripts/paper/recipes.py; {recipe})",
    )
    parser.add_argument(
        "--relax",
        default=how,
        type=_relax_arg,
        help=f"relaxation before the protocol: time:T, rest:TOL or speed:V ({how})",
    )
    parser.add_argument(
        "--relax-tol",
        dest="relax",
        type=lambda v: _relax_arg(f"speed:{v}"),
        help="the same as --relax speed:TOL (the old form)",
    )


def _relax_arg(text: str) -> str:
    try:
        parse_relax(text)
    except (FrothError, ValueError) as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text
