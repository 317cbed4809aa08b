"""Newton at E_hat = 0 with walls: a point's place along its film is a gauge, set to the rest
state's equal chords before Newton (froth.kernel.newton_gauge; docs/physics.md, "Walls at
Ê = 0"), so the first `relax until` of a walled cell takes tens of iterations, not ~1,500.
Through `froth run` with default settings, and the respacing itself on a loaded scene."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from froth.kernel import minimize, newton_gauge
from tests.conftest import froth_run

SCENES = Path(__file__).parent.parent / "scripts" / "scenes"
DATA = Path(__file__).parent / "data" / "walls"
QS_ROW = re.compile(r"^\s*(\d+)\s+" + r"\s+".join([r"(-?[\d.e+-]+)"] * 7) + r"\s+(\d+)$")


@pytest.mark.integration
def test_the_first_relax_until_of_the_quasi_static_cell_at_e_hat_0_takes_tens_of_iterations(
    tmp_path,
):
    # scripts/scenes/couette_plane_qs.froth, its first 6 steps, with --set E_hat=0: the
    # 240-bubble plane Couette cell relaxed for 2, both walls holding, then `relax until 1e-9`
    # and 6 steps of the top wall by 0.05, each to rest. The first relax until took 1,435
    # Newton iterations in 9 rounds with 7 dynamics bursts before the respacing (the softest
    # Hessian modes, ~1e-8 x the mean stiffness, were single points of nearly straight films
    # needing a tangential step of about twice the trust radius); measured 49 in 2 rounds and
    # no burst with it. Bound 100: twice that, and half of one Newton stall (max_iter 200,
    # after which a dynamics burst runs), so a return of the creep fails it.
    text = (SCENES / "couette_plane_qs.froth").read_text()
    assert text.count("for k = 0 to 240 {") == 1
    (tmp_path / "s.froth").write_text(text.replace("for k = 0 to 240 {", "for k = 0 to 6 {"))
    r = froth_run(
        "run", "s.froth", "--set", "E_hat=0", "--json", cwd=tmp_path, timeout=900
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    results = [json.loads(ln) for ln in r.stdout.splitlines() if ln.startswith("{")]
    newton = [x for x in results if x.get("method") == "newton"]
    assert len(newton) == 7 and all(x["settled"] and x["residual"] < 1e-9 for x in newton)
    first = newton[0]
    assert first["newton_iterations"] <= 100, first
    assert first["dynamics_bursts"] == 0, first
    # the later steps: 16 to 17 iterations measured (16 to 18 before: their spacing is the
    # last rest state's already); 30 bounds them with the same margin
    assert all(x["newton_iterations"] <= 30 and x["dynamics_bursts"] == 0 for x in newton[1:])
    # and the rest states are the full balance's: both walls on the bulk Eq. 7 stress to
    # 1e-6 (test_walls_e0's bound; measured 1.2e-11 at most)
    rows = [[float(x) for x in m.groups()] for ln in r.stderr.splitlines() if (m := QS_ROW.match(ln))]  # fmt: skip
    assert [row[0] for row in rows] == list(range(7)), r.stderr
    for _, _, _, top, bot, bulk, _, _, _ in rows:
        assert abs(top - bulk) <= 1e-6 * abs(bulk) and abs(bot - bulk) <= 1e-6 * abs(bulk)


def _session(scene: Path, settings: str):
    from froth.interp.session import Session

    s = Session()
    s.run(f'load "{scene}"\n{settings}\n')
    return s


def test_the_respacing_gives_equal_chords_on_the_old_polygon_and_keeps_equal_films():
    # the semicircle's arc (tests/data/walls/semicircle.froth, refined by the remesh of a
    # first relax until at l_max 0.12), its interior points then moved along the polygon to
    # an uneven spacing (chords spread by 0.48 of their mean): the respacing puts them back
    # at equal chords (equal arc length, then three sweeps: spread 8.9e-4, 4.1e-6, 3.5e-8,
    # 5.5e-10 measured; 1e-8 bounds it) with every point on the old polygon, its ends fixed
    s = _session(DATA / "semicircle.froth", "set E_hat 0\nset l_min 0.021\nset l_max 0.12")
    s.run("relax until 1e-10\n")
    foam = s.foam
    model = minimize._Model(foam, s.settings, ())
    # at rest the arc's chords are equal (spread 1.2e-13 of a chord measured, below
    # UNEVEN = 1e-12): no film is respaced, so a foam at rest keeps its points bit for bit
    assert len(newton_gauge.films_to_space(model, foam.pos)) == 0
    arc = int(np.argmax(np.diff(foam.film_start)))  # the film with the most segments
    lo, hi = foam.film_start[arc], foam.film_start[arc + 1]
    pts = foam.seg_b[lo : hi - 1]
    assert len(pts) >= 20
    pos = foam.pos.copy()
    rng = np.random.default_rng(1)
    for k, p in enumerate(pts):  # each point along its outgoing segment by up to 30%
        seg = lo + k + 1
        pos[p] += rng.uniform(0, 0.3) * (pos[foam.seg_b[seg]] - pos[p])
    films = newton_gauge.films_to_space(model, pos)
    assert arc in films
    new = newton_gauge.equidistribute(model, pos, films)
    _, chords = model.seg(new)
    c = chords[lo:hi]
    assert np.ptp(c) < 1e-8 * c.mean(), np.ptp(c) / c.mean()
    # each new point on the old polygon: its distance to the nearest old segment ~ rounding
    a, b = pos[foam.seg_a[lo:hi]], pos[foam.seg_b[lo:hi]]
    for p in pts:
        t = np.clip(np.sum((new[p] - a) * (b - a), axis=1) / np.sum((b - a) ** 2, axis=1), 0, 1)
        gap = np.min(np.hypot(*(a + t[:, None] * (b - a) - new[p]).T))
        assert gap < 1e-12
    ends = [foam.seg_a[lo], foam.seg_b[hi - 1]]
    assert np.array_equal(new[ends], pos[ends])
