"""T1s done from Python: ``swap_short_films`` swaps the films shorter than l_min that the kernels
handed back (froth.kernel.t1_batch.T1Batch), ``settle`` remeshes and swaps a foam before a run
(a new film is born T1_LENGTH_FACTOR x l_min long).
"""

from __future__ import annotations

import math

from froth.errors import FrothError
from froth.kernel import (
    minimize,
    topology,
)
from froth.kernel.limits import (
    CURVE_FACTOR,
)
from froth.kernel.t1_batch import T1Batch
from froth.mesh.foam import Foam
from froth.settings import Settings

T1_LENGTH_FACTOR = 1.2  # a new film is born this many times l_min long


def swap_short_films(
    foam: Foam, l_min: float, blocked: set, gained: set | None, undo: set
) -> tuple[list, bool]:
    """The T1s the mesh asks for: every one-segment film shorter than l_min is swapped
    (``topology.t1``, logged in foam.t1_log) unless a T1 there is impossible (then it joins
    ``blocked``) or it is in ``blocked``. With ``gained`` (the bubble pairs the T1s of one
    equilibrium have joined; None outside one) a T1 that would undo one made during it is
    refused: near a T1 both topologies may want the film shorter than l_min, and the swaps
    would never end; the film is kept short, in ``blocked`` and ``undo``, until it collapses
    below minimize.COLLAPSE x l_min (then the undo is real and is made). Returns (the events,
    whether a film was newly blocked or refused). The one T1 guard of the dynamics' upkeep
    (``Run._topology``) and of ``settle``."""
    events = []
    refused = False
    batch = T1Batch(foam)  # each T1 at the cost of its films (froth.kernel.t1_batch)
    try:
        for f in topology.t1_candidates(foam, l_min):
            f = int(f)
            length = topology.segment_lengths(foam, [foam.film_start[f]])[0]
            if length >= l_min:  # an earlier swap of this pass moved it
                continue
            collapsed = f in undo and length < minimize.COLLAPSE * l_min
            if f in blocked and not collapsed:
                continue
            if batch.reason(f) is not None:
                blocked.add(f)
                refused = True
                continue
            if gained is not None:
                pair = frozenset((int(foam.film_left[f]), int(foam.film_right[f])))
                if pair in gained and not collapsed:
                    blocked.add(f)  # would undo a T1 of this equilibrium: keep it (short)
                    undo.add(f)
                    refused = True
                    continue
            blocked.discard(f)
            undo.discard(f)
            event = batch.swap(f, T1_LENGTH_FACTOR * l_min)
            foam.t1_log.append(event)
            events.append(event)
            if gained is not None:
                gained.add(frozenset(event.gained))
    finally:
        batch.close()
    return events, refused


def settle(
    foam: Foam, settings: Settings, tol: float = 1e-10, counts=None, max_rounds: int = 1000
) -> dict:
    """Newton to rest with the simplest mesh upkeep, no recorder: ``minimize.equilibrate``
    until converged, remeshing and swapping between calls when it asks (status topology);
    within one call a T1 that would undo one made earlier is blocked instead, as a
    quasi-static caller must, unless the film then collapses below COLLAPSE x l_min (which
    equilibrate hands back). ``counts``, if given, gains ``iterations``, ``rounds``, ``t1``.
    Returns the last equilibrate result. (``relax(until=)`` is the full protocol: dynamics
    bursts, records, notes; this loop is what bench/equilibrium.py and the tests time.)"""
    blocked: set[int] = set()
    gained: set[frozenset] = set()
    undo: set[int] = set()
    l_curve = CURVE_FACTOR * settings.l_min if settings.curved_films else math.inf
    counts = counts if counts is not None else {}
    for key in ("iterations", "rounds", "t1"):
        counts.setdefault(key, 0)
    for _ in range(max_rounds):
        r = minimize.equilibrate(foam, settings, tol, blocked=blocked)
        counts["iterations"] += r["iterations"]
        counts["rounds"] += 1
        if r["status"] != "topology":
            return r
        topology.remesh(foam, settings.l_min, settings.l_max, l_curve)
        events, _ = swap_short_films(foam, settings.l_min, blocked, gained, undo)
        counts["t1"] += len(events)
        topology.reduce_box(foam)
        topology.rewrap(foam)
    raise FrothError(f"the mesh kept changing ({max_rounds} rounds of Newton and upkeep)")
