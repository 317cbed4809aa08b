"""Dumps load back to the same foam exactly (Foam.same_as), in both formats.

The foams: the brick wall of tests/data, Surface Evolver's 100grain, and both refined into
multi-segment films with random surfactant masses, tensions and fixed vertices, sheared
affinely, with a clock. Exact means bit-for-bit: repr() floats, the same point, segment,
film and bubble order."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from froth.errors import FrothError
from froth.lang.datafile import load, loads
from froth.mesh.foam import Foam
from froth.mesh.geometry import bubble_areas
from froth.mesh.writers import dump, dumps_fe, dumps_froth
from froth.settings import Settings

DATA = Path(__file__).parent / "data"
GRAIN = DATA / "se" / "100grain.fe"  # Surface Evolver's example (tests/data/se/README.md)

OPEN = """// two triangles sharing edge 1, in the open plane
vertices
1 0 0 fixed
2 1 0 fixed
3 0.5 0.8
4 0.5 -0.8
edges
1 1 2 tension 1.5
2 2 3
3 3 1
4 1 4
5 4 2
faces
1 1 2 3
2 4 5 -1 area 0.2
"""


SQUARE = """// one bubble bounded by a single closed film of four segments (no Plateau vertex)
vertices
1 0 0
2 1 0
3 1 1
4 0 1
edges
1 1 2
2 2 3
3 3 4
4 4 1
faces
1 1 2 3 4
"""


def refine(foam: Foam, pieces: int, seed: int, shear: float = 0.3) -> Foam:
    """Every segment split into ``pieces`` (new points appended in segment order), random
    masses and film tensions, every third vertex fixed, an affine shear and a clock."""
    rng = np.random.default_rng(seed)
    d = foam.seg_vectors()
    pos = [foam.pos]
    seg_a, seg_b, seg_wrap = [], [], []
    nxt = foam.n_points
    for s in range(foam.n_segments):
        chain = [int(foam.seg_a[s])]
        new = foam.pos[foam.seg_a[s]] + np.outer(np.arange(1, pieces) / pieces, d[s])
        pos.append(new)
        chain += list(range(nxt, nxt + pieces - 1))
        nxt += pieces - 1
        chain.append(int(foam.seg_b[s]))
        for j in range(pieces):
            seg_a.append(chain[j])
            seg_b.append(chain[j + 1])
            seg_wrap.append(foam.seg_wrap[s] if j == pieces - 1 else np.zeros(2, dtype=np.int64))
    pos = np.vstack(pos)
    n_new = len(pos) - foam.n_points
    tension = 1.0 + rng.uniform(0.0, 0.5, foam.n_films)
    tension[::4] = 1.0  # some at the default, which the dump leaves out
    fixed = np.concatenate([foam.fixed | (np.arange(foam.n_points) % 3 == 0) & foam.is_vertex,
                            np.zeros(n_new, dtype=bool)])  # fmt: skip
    periods = None
    if foam.periods is not None:
        strain = np.array([[1.0, 0.0], [shear, 1.0]])  # x += shear * y
        pos = pos @ strain.T
        periods = foam.periods @ strain.T
    S = len(seg_a)
    return Foam(
        pos=pos,
        fixed=fixed,
        is_vertex=np.concatenate([foam.is_vertex, np.zeros(n_new, dtype=bool)]),
        seg_a=np.array(seg_a, dtype=np.int64),
        seg_b=np.array(seg_b, dtype=np.int64),
        seg_wrap=np.array(seg_wrap, dtype=np.int64).reshape(S, 2),
        seg_mass=rng.uniform(0.5, 1.5, S) * np.repeat(foam.seg_mass / pieces, pieces),
        film_start=foam.film_start * pieces,
        film_tension=tension,
        film_left=foam.film_left.copy(),
        film_right=foam.film_right.copy(),
        bubble_start=foam.bubble_start.copy(),
        bubble_film=foam.bubble_film.copy(),
        bubble_sign=foam.bubble_sign.copy(),
        target_area=foam.target_area * rng.uniform(0.9, 1.1, foam.n_bubbles),
        periods=periods,
        time=float(rng.uniform(0, 10)),
        strain=shear,
    )


def foams() -> list[tuple[str, Foam]]:
    bricks = load(DATA / "bricks.froth").foam
    out = [
        ("bricks", bricks),
        ("bricks-refined", refine(bricks, 3, seed=1)),
        ("open", loads(OPEN).foam),
        ("open-refined", refine(loads(OPEN).foam, 4, seed=2)),
        ("square-loop", loads(SQUARE).foam),
    ]
    grain = load(GRAIN).foam
    out += [("100grain", grain), ("100grain-refined", refine(grain, 3, seed=3))]
    return out


FOAMS = foams()
IDS = [name for name, _ in FOAMS]


def test_refined_foams_are_the_same_bubbles():
    """The refinement itself is sound, so the round trips below test the dump, not it:
    splitting straight segments and shearing affinely keep every area (round-off only)."""
    for name, foam in FOAMS:
        if name.endswith("-refined"):
            base = dict(FOAMS)[name.removesuffix("-refined")]
            np.testing.assert_allclose(bubble_areas(foam), bubble_areas(base), rtol=1e-12)


@pytest.mark.parametrize("name, foam", FOAMS, ids=IDS)
def test_froth_round_trip_is_exact(name, foam):
    again = loads(dumps_froth(foam, None), f"{name}.froth").foam
    assert again.same_as(foam)
    # and the text is a fixed point
    assert dumps_froth(again, None) == dumps_froth(foam, None)


@pytest.mark.parametrize("name, foam", FOAMS, ids=IDS)
def test_fe_round_trip_is_exact_for_the_mesh(name, foam):
    again = loads(dumps_fe(foam, None), f"{name}.fe").foam
    assert again.same_as(foam)  # the clock too: `// froth: time T strain S` after `read`
    assert loads(dumps_fe(foam, None), f"{name}.fe").ignored == []


def test_se_to_froth_to_se_to_froth_is_exact():
    first = load(GRAIN).foam
    fe = dumps_fe(first, None)
    second = loads(fe, "a.fe").foam
    third = loads(dumps_froth(second, None), "a.froth").foam
    fourth = loads(dumps_fe(third, None), "b.fe").foam
    for foam in (second, third, fourth):
        assert foam.same_as(first)
    assert dumps_fe(fourth, None) == fe


def test_same_as_is_not_trivially_true():
    """A one-ulp change in one coordinate breaks the round-trip equality."""
    foam = load(GRAIN).foam
    other = foam.copy()
    other.pos[17, 1] = np.nextafter(other.pos[17, 1], 2.0)
    assert not foam.same_as(other)
    assert not loads(dumps_froth(other, None)).foam.same_as(foam)


def test_settings_that_differ_from_defaults_round_trip():
    settings = Settings(
        E_hat=0.5,
        mu_hat=1.5,
        D_m=2.5,
        pressure="exact",
        dt=1e-5,
        exchange="cyclic",
        vertex_pressure=False,
        progress=False,
        record_every=5,
        l_min=0.01,
    )
    foam = load(DATA / "bricks.froth").foam
    for text in (dumps_froth(foam, settings),):
        result = loads(text, "s.froth")
        assert Settings(**result.settings).changed() == settings.changed()
        assert Settings(**result.settings) == settings
    # the defaults write nothing
    assert loads(dumps_froth(foam, Settings()), "d.froth").settings == {}


def test_fe_writes_se_notation_and_refuses_wraps_beyond_one_period():
    foam = load(DATA / "bricks.froth").foam
    text = dumps_fe(foam, Settings(E_hat=0.25))
    lines = text.split("\n")
    assert lines[1:4] == ["STRING", "SPACE_DIMENSION 2", "define edge attribute surfactant real"]
    assert (
        "TORUS" in lines
        and "BODIES" in lines
        and lines[-3:] == ["read", "// froth: E_hat 0.25", ""]
    )
    # edge 4 crosses the x period once (froth_edge: its segment id, tests/test_se_roundtrip.py)
    assert "4 4 1 + * surfactant 0.5 froth_edge 4" in lines
    assert "// froth: E_hat 0.25" in lines
    wide = foam.copy()
    wide.seg_wrap[3] = (2, 0)
    with pytest.raises(FrothError, match=r"segment 4 crosses the box \(2, 0\) times"):
        dumps_fe(wide, None)


def test_dump_chooses_the_format_from_the_extension(tmp_path):
    foam = refine(load(DATA / "bricks.froth").foam, 2, seed=4)
    settings = Settings(E_hat=2.0)
    dump(foam, settings, tmp_path / "a.froth")
    dump(foam, settings, tmp_path / "a.fe")
    assert load(tmp_path / "a.froth").foam.same_as(foam)
    assert load(tmp_path / "a.froth").settings == {"E_hat": 2.0}
    assert load(tmp_path / "a.fe").format == "fe"
    assert (tmp_path / "a.fe").read_text().startswith("// Surface Evolver")
    with pytest.raises(FrothError, match="cannot tell the format"):
        dump(foam, settings, tmp_path / "a.txt")


def test_a_failed_dump_leaves_the_old_file_and_no_temporary(tmp_path):
    foam = load(DATA / "bricks.froth").foam
    target = tmp_path / "keep.fe"
    dump(foam, None, target)
    before = target.read_text()
    wide = foam.copy()
    wide.seg_wrap[3] = (2, 0)
    with pytest.raises(FrothError):
        dump(wide, None, target)
    assert target.read_text() == before
    assert sorted(os.listdir(tmp_path)) == ["keep.fe"]
    with pytest.raises(FrothError, match="cannot write"):
        dump(foam, None, tmp_path / "missing" / "x.froth")
    assert sorted(os.listdir(tmp_path)) == ["keep.fe"]


def test_a_write_error_midway_leaves_the_old_file(tmp_path, monkeypatch):
    foam = load(DATA / "bricks.froth").foam
    target = tmp_path / "keep.froth"
    dump(foam, None, target)
    before = target.read_text()

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(FrothError, match="No space left"):
        dump(refine(foam, 2, seed=5), None, target)
    assert target.read_text() == before
    assert sorted(os.listdir(tmp_path)) == ["keep.froth"]


def test_a_generated_foam_round_trips():
    """Foams the generator makes (a periodic Voronoi foam) dump exactly."""
    generate = pytest.importorskip("froth.mesh.generate")
    foam, _ = generate.voronoi(30, seed=1)
    again = loads(dumps_froth(foam, None), "v.froth").foam
    assert again.same_as(foam)
    assert loads(dumps_fe(foam, None), "v.fe").foam.same_as(foam)
