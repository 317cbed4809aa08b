"""Gas diffusion through the films (`set diffusion K`, Surface Evolver's DIFFUSION): von
Neumann's law bubble by bubble, the gas conserved, both integrators and both pressure
models, the step controller's limit, the .fe keyword, bad input (docs/coarsening.md)."""

from __future__ import annotations

import io
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from froth.errors import FrothError
from froth.interp.session import Session
from froth.kernel import protocols
from froth.mesh.geometry import bubble_areas

REPO = Path(__file__).resolve().parent.parent
SCRIPT = REPO / "scripts" / "coarsening" / "von_neumann.froth"
GRAIN = Path(__file__).parent / "data" / "se" / "100grain.fe"


def _von_neumann(tmp_path: Path, before: str = "") -> tuple[dict[int, float], float]:
    """Run the von Neumann script as `froth run` does (``before``: settings put first) and
    give each bubble's error |dA/dt - (pi/3) K (n - 6)| / ((pi/3) K max(|n - 6|, 1)) by
    its side number n (keyed by bubble id, with n), and the script's K."""
    path = tmp_path / "vn.froth"
    path.write_text(before + SCRIPT.read_text())
    out = io.StringIO()
    s = Session(out=out, err=io.StringIO())
    s.settings.set("progress", False)
    s.run_file(path)
    t1_before = len(s.foam.t1_log)
    rows: dict[str, dict[int, tuple[int, float]]] = {"before": {}, "after": {}}
    K = T = math.nan
    for line in out.getvalue().splitlines():
        w = line.split()
        if len(w) == 4 and w[0] in rows:
            rows[w[0]][int(w[1])] = (int(w[2]), float(w[3]))
        elif len(w) == 4 and w[0] == "K":
            K, T = float(w[1]), float(w[3])
    assert len(rows["before"]) == len(rows["after"]) == 100
    assert len(s.foam.t1_log) == t1_before
    unit = math.pi / 3.0 * K  # gamma = 1
    err = {}
    for i, (n, a0) in rows["before"].items():
        n1, a1 = rows["after"][i]
        assert n1 == n  # no T1 moved a side during the measurement
        rate = (a1 - a0) / T
        err[(i, n)] = abs(rate - unit * (n - 6)) / (unit * max(abs(n - 6), 1))
    s.close()
    return err, K


def test_von_neumann_bubble_by_bubble_through_froth_run(tmp_path):
    # scripts/coarsening/von_neumann.froth at default settings (rkc, pressure gas, l_max
    # 0.12): with the films' end segments refined to subtend at most 0.2 rad
    # (froth.kernel.arc_ends), measured: the worst bubble 1.28% (a hexagon, of one side's
    # rate (pi/3) K; its law is 0), the worst non-hexagon 0.76%; without the refinement
    # 3.53% and 1.66% (the vertex angles of end segments that subtend up to 0.46 rad). The
    # bound is the 2% for every bubble.
    err, K = _von_neumann(tmp_path)
    assert K == 1e-3
    assert max(err.values()) < 0.02, max(err.values())


def test_refining_the_end_segments_keeps_the_areas_and_meets_its_bound():
    # froth.kernel.arc_ends on the relaxed foam of the von Neumann check: each split puts a
    # point at its chord's middle, so no area and no surfactant moves (to rounding), the
    # foam stays valid, and afterwards no end segment subtends more than the bound (or it
    # is shorter than 2 l_min). Measured: 39 splits.
    from froth.kernel import arc_ends
    from froth.mesh.geometry import mean_area, seg_tensions, surfactant_mass
    from froth.mesh.validate import validate

    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 100 seed 1 area 0.09\nset E_hat 0\nrelax until 1e-8\n")
    foam = s.foam
    a0, m0, films = bubble_areas(foam), surfactant_mass(foam), foam.n_films
    p = s.settings.C_w * foam.target_area / mean_area(foam) / a0
    gamma = seg_tensions(foam, 0.0)
    n = arc_ends.refine(foam, p, gamma, s.settings.l_min, arc_ends.ARC_END_TURN)
    assert 20 <= n <= 60, n
    validate(foam)
    assert foam.n_films == films
    assert np.max(np.abs(bubble_areas(foam) - a0)) <= 1e-15  # (areas ~0.09: rounding)
    assert abs(surfactant_mass(foam) - m0) <= 1e-13 * m0
    left = arc_ends.end_segments_to_split(
        foam, p, seg_tensions(foam, 0.0), s.settings.l_min, arc_ends.ARC_END_TURN
    )
    assert len(left) == 0
    s.close()


def test_von_neumann_converges_with_l_max(tmp_path):
    # the same script with the segments halved (l_max 0.06, l_min 0.0105: the default
    # ratio), both at accuracy 1e-5: measured worst bubble 0.90% at l_max 0.06 against
    # 1.42% at 0.12 (docs/coarsening.md). The time step's error is taken out first: at the
    # default accuracy the split made at the measurement's start at l_max 0.06 leaves a
    # time-step error of several percent on one bubble, and since the T2 watch follows each
    # bubble's side number and the drain limit is 0.5, accuracy 1e-4 still leaves 1.70% at
    # l_max 0.06 (against 1.43% at 0.12). Bound: below 2% everywhere and below the coarse
    # run's worst.
    coarse, _ = _von_neumann(tmp_path, "set accuracy 1e-5\n")
    fine, _ = _von_neumann(tmp_path, "set accuracy 1e-5\nset l_max 0.06\nset l_min 0.0105\n")
    assert max(fine.values()) < 0.02
    assert max(fine.values()) < max(coarse.values())


def _gas_run(integrator: str, pressure: str, K: float = 1e-2, E_hat: float = 1.0):
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run(
        f"set progress off\nvoronoi 30 seed 2 area 0.09\nset E_hat {E_hat}\n"
        f"set integrator {integrator}\nset pressure {pressure}\nrelax 0.05\n"
    )
    a0 = s.foam.target_area.copy()
    s.run(f"set diffusion {K}\nrelax 0.1\n")
    return s, a0


@pytest.mark.parametrize("integrator", ["rkc", "explicit"])
@pytest.mark.parametrize("pressure", ["gas", "exact"])
def test_the_gas_moves_between_bubbles_and_its_total_is_conserved(integrator, pressure):
    s, a0 = _gas_run(integrator, pressure)
    a1 = s.foam.target_area
    # the flow is antisymmetric film by film: the total target area (the gas at the
    # reference pressure) moves by rounding only (bound 1e-13 relative: a few hundred
    # roundings of the sum)
    assert abs(a1.sum() - a0.sum()) <= 1e-13 * a0.sum()
    # and it does move: small bubbles (high pressure) lose gas. Expected size: K |dp| l T
    # ~ 1e-2 x 3 x 0.3 x 0.1 ~ 1e-3; bound: more than a tenth of that
    change = a1 - a0
    assert np.abs(change).max() > 1e-4
    small = a0 < np.median(a0)
    assert change[small].mean() < 0 < change[~small].mean()
    # the areas follow their targets (exact: projected to 1e-10; gas: within the gas
    # law's compression, < 2% as without diffusion)
    areas = bubble_areas(s.foam)
    tol = 1e-9 if pressure == "exact" else 2e-2
    assert np.abs(areas / a1 - 1).max() < tol
    if pressure == "gas":
        # the gas constants the kernel moved are those of the moved targets, C_w A0 / A_av
        run = protocols.Run(s.foam, s.settings, None, None, "t")
        np.testing.assert_allclose(
            run.gas_c, s.settings.C_w * a1 / (s.foam.box_area / 30), rtol=1e-12
        )
    s.close()


def test_both_integrators_give_the_same_coarsening():
    # rkc (a split gas sub-step after each of its steps, at accuracy 1e-3) against forward
    # Euler (a gas step in each of its 1e-4 steps): the targets after relax 0.1 at K = 0.01
    # agree to the time stepping's error. Measured: 4.3e-6 apart, 1.4e-3 of the largest
    # change (3.1e-3). Bound 5e-3 of it: 3.6x the measured, far below the change itself
    rk, a0 = _gas_run("rkc", "gas", E_hat=0.0)
    fe, b0 = _gas_run("explicit", "gas", E_hat=0.0)
    np.testing.assert_array_equal(a0, b0)  # (no gas had moved before)
    scale = np.abs(fe.foam.target_area - b0).max()
    assert scale > 1e-3
    assert np.abs(rk.foam.target_area - fe.foam.target_area).max() < 5e-3 * scale
    rk.close()
    fe.close()


def test_the_diffusion_limit_binds_forward_euler_and_refuses_a_step_above_it():
    # K = 10 on bubbles of 0.09: 1 / (K (C_w / A_av) max perimeter / A) = 6.5e-6, below the
    # curvature limit (2.2e-4): dt auto takes it, a set dt above it is refused by name
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 30 seed 2 area 0.09\nset integrator explicit\n")
    s.run("set diffusion 10\n")
    limits = protocols.stability_limits(s.foam, s.settings)
    name, value = limits.binding()
    assert name.startswith("diffusion of gas")
    assert 5e-6 < value < 1e-5  # measured 6.5e-6 (1 / (1e4 x 555 x ~0.3 / 0.016): a small bubble's)
    dt, why = protocols.choose_dt(s.foam, s.settings)
    assert dt == pytest.approx(s.settings.safety * value)
    a0 = s.foam.target_area.copy()
    s.run("relax 0.002\n")  # at dt auto: stable, the gas conserved
    assert np.all(np.isfinite(s.foam.pos))
    assert abs(s.foam.target_area.sum() - a0.sum()) <= 1e-13 * a0.sum()
    s.run("set dt 1e-4\n")
    with pytest.raises(FrothError) as info:
        s.run("relax 0.001\n", "x.froth")
    assert "above the diffusion of gas (" in info.value.message
    assert info.value.loc.line == 1 and info.value.loc.column == 1
    s.close()


def test_rkc_with_a_set_dt_above_the_diffusion_limit_is_refused():
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 30 seed 2 area 0.09\nset diffusion 10\nset dt 1e-3\n")
    a0 = s.foam.target_area.copy()
    with pytest.raises(FrothError) as info:
        s.run("relax 0.01\n", "y.froth")
    assert "above the diffusion of gas stability limit" in info.value.message
    assert "set dt" in (info.value.hint or "")
    # refused before a step: no time passed, no gas moved
    assert s.foam.time == 0.0
    np.testing.assert_array_equal(s.foam.target_area, a0)
    s.close()


def test_rkc_with_dt_auto_stays_stable_under_strong_diffusion():
    # K = 10: the rkc step is capped at safety x the diffusion limit; the run finishes and
    # conserves the gas (without the cap the split gas step at rkc's ~1e-3 steps blows up)
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 30 seed 2 area 0.09\nset diffusion 10\n")
    a0 = s.foam.target_area.copy()
    s.run("relax 0.005\n")
    assert s.foam.time == pytest.approx(0.005)
    assert abs(s.foam.target_area.sum() - a0.sum()) <= 1e-13 * a0.sum()
    assert s.foam.target_area.min() > 0
    s.close()


def test_a_negative_diffusion_is_a_user_error_with_a_caret():
    s = Session(out=io.StringIO(), err=io.StringIO())
    with pytest.raises(FrothError) as info:
        s.run("voronoi 4 seed 1\nset diffusion -1\n", "neg.froth")
    err = info.value
    assert err.message == "setting diffusion must be at least 0 (its range is [0, 1e+06]), not -1.0"
    assert (err.loc.line, err.loc.column) == (2, 15)
    shown = str(err).split("\n")
    assert shown[0].startswith("neg.froth:2:15: ")
    assert shown[2] == "    " + " " * 14 + "^"
    s.close()


def test_surface_evolver_diffusion_is_read_into_the_setting(tmp_path):
    text = GRAIN.read_text().split("\n")
    at = next(i for i, line in enumerate(text) if line.lower().startswith("scale"))
    text.insert(at, "DIFFUSION 0.25")
    path = tmp_path / "g.fe"
    path.write_text("\n".join(text))
    s = Session(out=io.StringIO(), err=io.StringIO())
    opened = s.open(path, commands="skip")
    assert s.settings.diffusion == 0.25
    # (each entry is "file:line: what"; the file's folder is named after this test)
    assert not any("diffusion" in e.split(": ", 1)[1].lower() for e in opened.ignored)
    s.close()
    # a negative one: the datafile's line and column
    text[at] = "DIFFUSION -0.25"
    path.write_text("\n".join(text))
    s = Session(out=io.StringIO(), err=io.StringIO())
    with pytest.raises(FrothError) as info:
        s.open(path, commands="skip")
    assert info.value.message.startswith("setting diffusion must be at least 0")
    # (the datafile reader's caret is under the number after the sign, column 12)
    assert (info.value.loc.line, info.value.loc.column) == (at + 1, 12)
    s.close()


def test_the_von_neumann_script_exists_where_the_docs_say():
    doc = (REPO / "docs" / "coarsening.md").read_text()
    assert "scripts/coarsening/von_neumann.froth" in doc
    assert (REPO / "scripts" / "coarsening" / "von_neumann.py").is_file()


RESUME_SCRIPT = """\
voronoi 16 seed 1
set diffusion 0.02
checkpoint "every.froth" every 0.04
record "a.csv"
set integrator explicit
set pressure exact
relax 0.03
set integrator rkc
set pressure gas
relax 0.1
record off
dump "end.froth"
"""


def _resume_run(folder: Path, resume: str | None = None) -> None:
    s = Session(out=io.StringIO(), err=io.StringIO())
    if resume is not None:
        s.resume(str(folder / resume), str(folder / "s.froth"))
    s.run_file(folder / "s.froth")
    s.close()


def test_a_run_with_diffusion_resumed_from_a_checkpoint_writes_the_same_bytes(
    tmp_path, monkeypatch
):
    # the gas contents the kernels move are recomputed from the targets bit for bit
    # (step.diffuse), and the targets are in the checkpoint's foam: resumed from the last
    # checkpoint (t = 0.12, inside the rkc relax under the gas law, after forward Euler's
    # under exact areas) the run goes on exactly, its CSV and dump byte for byte the
    # uninterrupted run's
    ref = tmp_path / "ref"
    ref.mkdir()
    (ref / "s.froth").write_text(RESUME_SCRIPT)
    monkeypatch.chdir(ref)
    _resume_run(ref)
    again = tmp_path / "again"
    shutil.copytree(ref, again)  # (a resume checks the CSV's prefix is the run's)
    monkeypatch.chdir(again)
    _resume_run(again, "every.froth")
    for name in ("a.csv", "end.froth"):
        assert (again / name).read_bytes() == (ref / name).read_bytes(), name


def test_diffusion_on_a_foam_without_bubbles_is_a_user_error(tmp_path):
    # a film between two fixed vertices: no bubble for the gas to leave or enter. Refused at
    # the timed command (the setting alone is fine: a foam with bubbles may be loaded next),
    # naming the setting, with the command's line and column; the film has not moved
    (tmp_path / "film.froth").write_text(
        "vertices\n1 0 0 fixed\n2 1 0 fixed\n3 0.5 0.2\nedges\n1 1 3\n2 3 2\nread\n"
        "set diffusion 1\nrelax 0.01\n"
    )
    s = Session(out=io.StringIO(), err=io.StringIO())
    with pytest.raises(FrothError) as info:
        s.run_file(tmp_path / "film.froth")
    err = info.value
    assert err.message == (
        "diffusion 1 needs bubbles: the gas crosses films between two bubbles, and this foam "
        "has none"
    )
    assert (err.loc.line, err.loc.column) == (10, 1)
    assert s.foam.time == 0.0
    s.close()


def test_a_bubble_that_diffuses_away_is_removed_by_a_t2_and_the_run_goes_on():
    # before T2s this run stopped at t = 0.4275 (measured on main at e6e99de: bubble 7,
    # 3 sides, area 2.5e-14, "no T2 to remove it"). Now bubble 7 goes by a T2 a little
    # before that time (measured 0.4063 once its area was below the threshold (sqrt 3 / 4)
    # l_min^2 = 1.91e-4; 0.4037 since t2.squeezed), and the run reaches t = 3 with the gas
    # conserved to rounding
    from froth.kernel.t2 import area_threshold, lens_threshold

    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 30 seed 2 area 0.09\nset diffusion 0.05\n")
    a0 = s.foam.target_area.sum()
    r = s.run("relax 3\n", "v.froth")[-1]
    assert s.foam.time == pytest.approx(3.0, abs=1e-12)
    first = s.foam.t2_log[0]
    assert first.bubble + 1 == 7
    assert 0.40 < first.time < 0.4275  # measured 0.4037
    threshold = area_threshold(s.settings.l_min)
    # each T2 meets its bubble below the lens threshold and above half the T2 threshold (the
    # kernel calls end by _t2_due before a bubble could pass half of it): a triangle a T1
    # squeezed below half its target (t2.squeezed: 4 of the 13, bubble 7 the first, at
    # 5.4e-4 and t = 0.4037), or one whose film fell below l_min, its T1 refused
    # (t2.collapsed: the other 9, which went just below the threshold before it, now a
    # little before they reach it: all 13 at 1.12 - 2.85 times the threshold, measured)
    assert all(0.5 * threshold <= e.area < lens_threshold(0.021) for e in s.foam.t2_log)
    assert all(e.area >= threshold for e in s.foam.t2_log)
    assert r["t2"] == r["t2_total"] == len(s.foam.t2_log) == 30 - s.foam.n_bubbles  # 13
    assert abs(s.foam.target_area.sum() - a0) <= 1e-13 * a0  # measured 2.3e-15
    s.close()


@pytest.mark.integration
def test_the_documented_command_prints_the_table(tmp_path):
    # docs/coarsening.md's command as a user runs it: `froth run ... --quiet | python
    # scripts/coarsening/von_neumann.py`; the table's last line is the worst bubble
    # (measured 0.0128, a hexagon; the bound as in the in-process test above: 2%)
    import subprocess
    import sys

    from conftest import froth_run

    run = froth_run("run", str(SCRIPT), "--quiet", cwd=tmp_path, timeout=600)
    assert run.returncode == 0, run.stderr
    table = subprocess.run(
        [sys.executable, str(SCRIPT.with_suffix(".py"))],
        input=run.stdout, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert table.returncode == 0, table.stderr
    last = table.stdout.strip().splitlines()[-1]
    assert last.startswith("worst bubble: ")
    assert float(last.split()[-1]) < 0.02
    assert " 5       28 " in table.stdout  # the side-number rows: 28 pentagons


def test_an_fe_dump_carries_diffusion_as_surface_evolver_s_keyword(tmp_path):
    # `DIFFUSION K` in the header, SE's own keyword (SE 2.70 prints it back as diffusion_coeff
    # 0.01 from such a dump), and froth reads it back as the setting
    from froth.interp.session import Session
    from froth.lang.datafile import load

    s = Session()
    s.run(f'voronoi 10 seed 1\nset diffusion 0.01\ndump "{tmp_path / "d.fe"}"\n')
    text = (tmp_path / "d.fe").read_text()
    assert "\nDIFFUSION 0.01\n" in text
    assert load(tmp_path / "d.fe").settings["diffusion"] == 0.01


def test_rkc_s_reason_does_not_name_the_diffusion_limit_it_does_not_apply():
    # under rkc with the gas pressures implicit (the default) the gas flow is implicit in
    # the same solve (froth.kernel.gas_flow), so forward Euler's diffusion limit (6.5e-6 here,
    # the explicit binding limit above) sets neither the stages nor the step: the reason
    # names the stiffest limit the stages do follow (the curvature's)
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("set progress off\nvoronoi 30 seed 2 area 0.09\nset diffusion 10\n")
    _, why = protocols.choose_dt(s.foam, s.settings)
    assert "diffusion of gas" not in why and "curvature" in why
    s.close()
