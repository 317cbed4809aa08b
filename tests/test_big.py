"""Large foams: T1s at the cost of their films (froth.kernel.t1_batch) and element
expressions over whole arrays (froth.interp.vectorized); docs/performance-history.md, "100,000
bubbles"."""

from __future__ import annotations

import io
import os
import subprocess
import sys
import time

import numpy as np
import pytest

import froth
from froth.kernel import t1_batch, topology
from froth.mesh import generate as G
from froth.mesh import geometry
from froth.mesh.validate import validate


def _session() -> froth.Session:
    return froth.Session(json=True, out=io.StringIO(), err=io.StringIO())


def _shortest_films(foam, k: int) -> list[int]:
    lengths = topology.segment_lengths(foam, foam.film_start[:-1])
    return [int(f) for f in np.argsort(lengths, kind="stable")[:k]]


@pytest.mark.parametrize("slack", [t1_batch.SLACK, 0])
def test_a_batch_of_t1s_is_topology_t1_bit_for_bit(monkeypatch, slack):
    """The 1,500 shortest films of a Voronoi foam, each tried in turn (some blocked: three-sided
    bubbles, films made neighbours by an earlier swap): the same reasons, the same events and
    exactly the same foam as one topology.t1 after another. slack 0 lays the loops out again at
    every swap (the path of a bubble that gains more films in a pass than it had room for)."""
    monkeypatch.setattr(t1_batch, "SLACK", slack)
    foam, _ = G.voronoi(1000, seed=3, area=0.09)
    a, b = foam.copy(), foam.copy()
    batch = t1_batch.T1Batch(b)
    before = b.pos  # an array taken before the pass: never written (topology.t1's copies)
    kept = before.copy()
    swaps = blocked = 0
    for f in _shortest_films(foam, 1500):
        why = topology.t1_blocked_reason(a, f)
        assert batch.reason(f) == why
        if why is not None:
            blocked += 1
            continue
        assert batch.swap(f, 0.03) == topology.t1(a, f, 0.03)
        swaps += 1
    batch.close()
    assert swaps > 1000 and blocked > 50  # (measured 1,426 and 74: both paths, many times)
    assert a.same_as(b)  # exact: every array, element for element
    validate(b)
    assert np.array_equal(before, kept)


def test_a_t1_costs_its_films_not_the_foam():
    """30 T1s on foams of 2,000 and 20,000 bubbles (the pass's map built before the clock):
    with a whole-foam scan or copy in each, 10x the foam costs ~10x a T1 (measured 8-11x on
    main's topology.t1); here each touches its films only: measured 0.9-1.6x. 4x leaves the
    loaded machine its noise and fails any O(N) per T1."""

    def per_t1(n: int) -> float:
        foam, _ = G.voronoi(n, seed=1, area=0.09)
        batch = t1_batch.T1Batch(foam)
        films = [f for f in _shortest_films(foam, 200) if batch.reason(f) is None][:31]
        batch.swap(films[0], 0.03)  # (the copies the first swap makes, off the clock)
        spent = 0.0
        for f in films[1:]:
            t = time.perf_counter()
            if batch.reason(f) is None:
                batch.swap(f, 0.03)
            spent += time.perf_counter() - t
        batch.close()
        validate(foam)
        return spent / 30

    per_t1(200)  # compiled, warm
    ratio = min(per_t1(20_000) for _ in range(2)) / min(per_t1(2_000) for _ in range(2))
    assert ratio < 4.0, ratio


@pytest.fixture(scope="module")
def relaxed():
    s = _session()
    s.run("voronoi 400 seed 2 area 0.09\nrelax 0.02")
    return s


EXPRESSIONS = [
    ("film", None, "length"),
    ("film", "length < 0.05", "length*tension"),
    ("film", "length > 0.1 and (tension > 1 or points > 2)", "surfactant"),
    ("bubble", "sides == 6", "area"),
    ("bubble", None, "sqrt(area) + abs(x - 1) ^ 2"),
    ("edge", "not (length < l_min * 2)", "concentration"),
    ("vertex", "valence == 3", "max(x, y) - min(x, 0.5)"),
    ("bubble", "sides >= 5", "perimeter / sides"),
]


@pytest.mark.parametrize(("kind", "cond", "body"), EXPRESSIONS)
def test_arrays_give_the_values_element_by_element_gives(relaxed, kind, cond, body):
    """froth.interp.vectorized against the per-element evaluator on the same foam: the same
    selection and the same doubles, to the bit (the same operations in the same order)."""
    from froth.interp import vectorized
    from froth.interp.parsing import parse

    where = f" where {cond}" if cond else ""
    tree = next(parse(f"print sum({kind}{where}, {body})\n").find_data("aggregate"))
    _, _, cond_tree, body_tree = tree.children
    interp = relaxed.interpreter
    with interp.one_table():
        fast = vectorized.values(interp, kind, cond_tree, body_tree)
        assert fast is not None
        slow = []
        for i in range(interp.table().count(kind)):
            interp.current.append((kind, i))
            try:
                if cond_tree is None or interp.value(cond_tree):
                    slow.append(interp.number(body_tree))
            finally:
                interp.current.pop()
    assert len(fast) == len(slow) > 0
    assert fast == slow  # exact


def test_an_element_that_raises_still_raises_with_its_caret():
    """A body that divides by zero at some element falls back to the per-element evaluator,
    which names the first one (the message and caret of before)."""
    said = io.StringIO()
    s = froth.Session(json=True, out=io.StringIO(), err=said)
    s.run("voronoi 400 seed 2 area 0.09\nrelax 0.02")
    with pytest.raises(froth.FrothError) as err:
        s.run("print sum(film, 1 / (points - 2))")
    assert "division by zero" in str(err.value)
    assert "^" in str(err.value)
    # where the division is never reached (`and` stops first), nothing raises: every film of
    # more than two points counts (1 / (points - 2) > 0 there)
    s.run("print count(film where points > 2 and 1 / (points - 2) > 0)")
    many = float((np.diff(s.foam.film_start) > 1).sum())
    assert float(said.getvalue().split()[-1]) == many > 0


def _froth_run(tmp_path, text: str) -> list[str]:
    """The lines `froth run --json` prints that are not JSON objects (print's, on stderr)."""
    script = tmp_path / "s.froth"
    script.write_text(text)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    done = subprocess.run(
        [sys.executable, "-m", "froth", "run", str(script), "--json"],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    return done.stderr.split()


@pytest.mark.integration
def test_aggregates_through_froth_run_are_numpy_of_the_foam(tmp_path):
    """`froth run --json` of count, max and sum on a generated foam against numpy on the same
    foam (the generator is deterministic): counts exactly, the rest to 1e-9 relative (print
    shows 10 significant digits: 5e-10 of rounding)."""
    out = _froth_run(
        tmp_path,
        "voronoi 1000 seed 4 area 0.09\n"
        "print count(film where length < 0.05)\n"
        "print max(vertex where valence == 3, x)\n"
        "print sum(bubble where sides == 6, area)\n",
    )
    printed = [float(line) for line in out]
    foam, _ = G.voronoi(1000, seed=4, area=0.09)
    lengths = geometry.film_lengths(foam)
    valence = np.bincount(np.concatenate([foam.seg_a, foam.seg_b]), minlength=foam.n_points)
    areas = geometry.bubble_areas(foam)
    sides = np.diff(foam.bubble_start)
    assert printed[0] == int((lengths < 0.05).sum())
    assert printed[1] == pytest.approx(foam.pos[valence == 3, 0].max(), rel=1e-9)
    assert printed[2] == pytest.approx(areas[sides == 6].sum(), rel=1e-9)


def test_element_expressions_grow_linearly():
    """histogram(edge, length), count(film where ...) and a read-only foreach at 400 and 4,000
    bubbles: element by element with a table each (before) they grew as N^1.7 (214 s at 3,200
    bubbles); over arrays, measured 4-9x for 10x the foam (the fixed costs of a command weigh
    at 400). 25x fails N^1.5 (32x) and anything faster."""

    def timed(n: int) -> float:
        s = _session()
        s.run(f"voronoi {n} seed 1 area 0.09\ntotal = 0")
        t = time.perf_counter()
        s.run("histogram(edge, length)")
        s.run("print count(film where length < 0.05)")
        s.run("foreach bubble b where b.sides == 5 { total := total + b.area }")
        return time.perf_counter() - t

    timed(100)
    ratio = min(timed(4000) for _ in range(2)) / min(timed(400) for _ in range(2))
    assert ratio < 25.0, ratio


def test_a_read_only_foreach_selects_and_sums_as_element_by_element(relaxed):
    """A foreach whose body only reads (one element table, its where over whole arrays,
    NAME.ATTR of its own name and bare attributes) against the same loop in Python over the
    table's columns: the same bubbles in the same order, so the same sum to the bit."""
    from froth.interp.elements import ElementTable

    s = relaxed
    s.run("total = 0\nn = 0")
    s.run("foreach bubble b where b.sides == 5 or area < 0.05 { total := total + b.perimeter\n"
          "n := n + 1 }")  # fmt: skip
    table = ElementTable(s)
    sides, area = table.column("bubble", "sides"), table.column("bubble", "area")
    perimeter = table.column("bubble", "perimeter")
    total, count = 0.0, 0
    for b in range(s.foam.n_bubbles):
        if sides[b] == 5 or area[b] < 0.05:
            total += float(perimeter[b])
            count += 1
    g = s.interpreter.globals
    assert (g["n"], g["total"]) == (float(count), total) and count > 10
