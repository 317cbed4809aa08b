"""Obstacles in a channel (docs/scenes.md, "An obstacle in a channel"): the generator
`voronoi N ... channel W obstacle R`, a datafile's constraint circle with the obstacle's edges
on it, the bubbles' areas next to the curved obstacle, and the refusals of an obstacle that
does not fit. Through the Session API the CLI uses (and `froth run` for the messages), with
the default settings.
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import froth
from froth.kernel.walls import kernel_cons
from froth.mesh.geometry import bubble_areas
from tests.conftest import froth_run

DATA = Path(__file__).parent / "data" / "obstacle"


def _obstacle_points(foam):
    """The positions of the points on constraint 3 (the obstacle) and its (ox, oy, R)."""
    point = kernel_cons(foam).point
    c = foam.constraints
    i = c.index(3)
    on = (point[:, 0] == i) | (point[:, 1] == i)
    ox, oy, r = (c.par[c.par_names.index(n)] for n in ("ox", "oy", "radius"))
    return foam.pos[on], ox, oy, r


def test_the_generated_channel_fills_it_around_the_obstacle_exactly():
    s = froth.Session()
    (res,) = s.run("voronoi 200 seed 1 area 0.01 lloyd 5 channel 1 obstacle 0.15")
    f = s.foam
    W, L = res["width"], res["length"]
    assert W == 1.0 and L == pytest.approx((200 * 0.01 + math.pi * 0.15**2) / 1.0, rel=1e-15)
    a = bubble_areas(f)
    # the bubbles fill the channel less the disc: the wall pieces on the circle count their
    # circular segments (exact for a circle), so only rounding is left (1e-13 of the total)
    assert a.sum() == pytest.approx(L * W - math.pi * 0.15**2, rel=1e-13)
    # without the arcs they would be short by the segments: the ring's polygon of
    # res["ring"] or more chords misses ~ (2 pi^3 / 3 n^2) R^2 > 1e-4 here, so the test can fail
    assert res["ring"] == 13
    xy, ox, oy, r = _obstacle_points(f)
    # every point of the obstacle on its circle (put there along the radius, exactly to
    # rounding: 1e-15 of the radius)
    assert np.abs(np.hypot(xy[:, 0] - ox, xy[:, 1] - oy) - r).max() < 1e-15
    assert (ox, oy) == (L / 2, W / 2)
    # the torus holds one obstacle: V - E + F = -1
    assert f.euler == -1
    assert a.min() > 0


def test_a_datafile_circle_with_the_obstacles_edges_on_it_counts_the_arcs(capsys):
    s = froth.Session()
    s.open(str(DATA / "circle.froth"), commands="skip")
    a = bubble_areas(s.foam)
    # each bubble: 1 - pi R^2 / 2 with R = 0.25 (the chords alone: 0.9375); to rounding
    assert a == pytest.approx([1 - math.pi * 0.0625 / 2] * 2, abs=1e-14)
    assert s.foam.euler == -1
    # at rest by symmetry: the foam pushes the obstacle with no net force (to rounding)
    capsys.readouterr()
    s.run('printf "%.3e %.3e\\n", constraint[3].fx, constraint[3].fy')
    fx, fy = (float(v) for v in capsys.readouterr().out.split())
    assert abs(fx) < 1e-14 and abs(fy) < 1e-14
    # relaxing keeps the obstacle's points on the circle (to 1e-14 of R) and the areas
    s.run("set progress off\nrelax 0.5")
    xy, ox, oy, r = _obstacle_points(s.foam)
    assert np.abs(np.hypot(xy[:, 0] - ox, xy[:, 1] - oy) - r).max() < 1e-14
    # the two bubbles keep their areas (gas pressure: within C_w's compressibility, 1e-3)
    assert bubble_areas(s.foam) == pytest.approx(a, rel=1e-3)


def test_moving_the_obstacle_keeps_its_points_on_the_moved_circle():
    s = froth.Session()
    s.run("voronoi 150 seed 1 area 0.01 lloyd 5 channel 0.8 obstacle 0.1\nset progress off")
    before = bubble_areas(s.foam).sum()
    s.run("ox := ox + 0.005")
    xy, ox, oy, r = _obstacle_points(s.foam)
    assert ox == pytest.approx(0.5 * s.foam.periods[0, 0] + 0.005, abs=1e-15)
    # Newton along the gradient onto the moved circle: 1e-14 of R
    assert np.abs(np.hypot(xy[:, 0] - ox, xy[:, 1] - oy) - r).max() < 1e-14
    # the bubbles still fill the channel less the disc (the disc only moved): 1e-12
    assert bubble_areas(s.foam).sum() == pytest.approx(before, rel=1e-12)


def _refused(tmp_path, line: str) -> subprocess.CompletedProcess:
    script = tmp_path / "s.froth"
    script.write_text(f'print "start"\n{line}\n')
    r = froth_run("run", "s.froth", cwd=tmp_path, timeout=600)
    return r


@pytest.mark.integration
@pytest.mark.parametrize(
    "line, message",
    [
        (
            "voronoi 200 seed 1 area 0.01 channel 0.5 obstacle 0.3",
            "voronoi: an obstacle of radius 0.3 (diameter 0.6) does not fit in a "
            "channel of width 0.5",
        ),
        (
            "voronoi 200 seed 1 area 0.01 channel 0.5 obstacle 0.2",
            "voronoi: the obstacle of radius 0.2 leaves a gap of 0.05 to each "
            "wall, less than one bubble (sqrt(area) = 0.1): bubbles cannot pass it",
        ),
        (
            "voronoi 20 seed 1 area 0.01 channel 1 obstacle 0.2",
            "voronoi: 20 bubbles of area 0.01 make a channel 0.3257 long, too "
            "short for an obstacle of diameter 0.4 and a bubble either side of it",
        ),
    ],
)
def test_an_obstacle_that_does_not_fit_is_refused_before_the_run(tmp_path, line, message):
    r = _refused(tmp_path, line)
    # exit 1, the message at the obstacle's radius with the line and a caret, a hint, no
    # traceback
    assert r.returncode == 1, r.stderr
    col = line.index("obstacle ") + len("obstacle ") + 1  # (the radius's column)
    assert r.stderr.splitlines()[0] == f"s.froth:2:{col}: {message}", r.stderr
    assert "^" in r.stderr and "hint:" in r.stderr
    assert "Traceback" not in r.stderr


def _table(stdout: str, header: str) -> np.ndarray:
    """The rows of numbers after the line starting with ``header``."""
    lines = stdout.splitlines()
    at = next(i for i, ln in enumerate(lines) if ln.split()[:1] == [header])
    rows = []
    for ln in lines[at + 1 :]:
        try:
            rows.append([float(v) for v in ln.split()])
        except ValueError:
            continue
    return np.array([r for r in rows if len(r) == 6])


@pytest.mark.slow  # 3.5 to 9 minutes on the shared 2-core machine (about 3 of CPU)
@pytest.mark.integration
def test_the_yield_drag_is_linear_in_the_obstacles_size(tmp_path):
    script = Path(__file__).parent.parent / "scripts" / "scenes" / "obstacle_drag.froth"
    r = froth_run("run", str(script), cwd=tmp_path, timeout=3600)
    assert r.returncode == 0, r.stderr
    t = _table(r.stdout, "2R/d")
    assert t[:, 0].tolist() == [1.0, 2.0, 3.0, 4.0]
    drag = t[:, 2]
    # linear in 2R/d from 2 to 4 (docs/scenes.md, c4c2f99: 2.66, 5.65, 8.61): the drag at 3 within
    # 0.46 of the line through those at 2 and 4. Why 0.46: twice the statistical error of
    # that residual, sigma sqrt(1 + 1/2) with sigma ~0.19 the error of one mean drag (the
    # same script with the obstacle's interior points moved slightly differently (before
    # e737118) gave drags 0.28 and 0.18 apart at 3
    # and 4: sigma ~ 0.27 / sqrt 2); a drag linear in the obstacle's area would miss by 0.49
    line3 = 0.5 * (drag[1] + drag[3])
    assert abs(drag[2] - line3) < 0.46
    slope = 0.5 * (drag[3] - drag[1])
    assert slope > 2.0  # it rises: 2.92 per bubble diameter of obstacle
    # the obstacle of one bubble's size is far above that line (2.45 against -0.23): the
    # drag does not vanish with the obstacle
    assert drag[0] > drag[1] - slope + 1.0
    # the picture the docs show was written
    assert (tmp_path / "obstacle_drag.png").stat().st_size > 10_000


def test_an_obstacle_crosses_the_channels_periodic_end():
    # the generator's circle reads x - ox modulo the channel's length, so when the points past
    # x = L are put back into the box they are still on the obstacle (its image)
    s = froth.Session()
    s.run(
        "voronoi 40 seed 1 area 0.01 lloyd 3 channel 0.4 obstacle 0.05\nset E_hat 0\n"
        "set l_min 0.01\nset l_max 0.04\nset progress off\nconstraint[1].slip = 0\n"
        "constraint[2].slip = 0\nrelax 0.1"
    )
    L = s.foam.periods[0, 0]
    total = bubble_areas(s.foam).sum()
    for _ in range(125):  # from L/2 to L/2 + 0.625: the whole obstacle past x = L
        s.run("ox := ox + 0.005\nrelax 0.02")
    xy, ox, oy, r = _obstacle_points(s.foam)
    assert ox - r > L
    # every point in the box (x in [0, L)) and on the circle's image ox - L: to 1e-13 of R
    assert xy[:, 0].max() < L and xy[:, 0].min() >= 0
    assert np.abs(np.hypot(xy[:, 0] - (ox - L), xy[:, 1] - oy) - r).max() < 1e-13 * r
    # the bubbles fill the channel less the disc as before, within the gas law's breathing
    # (C_w = 50: the areas change by ~1/C_w of their pressure's change; 1e-2 bounds it); a
    # broken obstacle (points snapped onto the circle at ox from its image) would lose ~pi R^2
    assert bubble_areas(s.foam).sum() == pytest.approx(total, rel=1e-2)
    assert abs(bubble_areas(s.foam).sum() - total) < 0.5 * math.pi * r * r


@pytest.mark.slow  # about 2 minutes of CPU (240 relax commands on 200 bubbles)
@pytest.mark.integration
def test_the_t1s_around_a_moving_obstacle_are_mostly_ahead_of_it(tmp_path):
    # scripts/scenes/obstacle_t1s.froth with seed 1 as a user runs it, its output read by
    # scripts/scenes/obstacle_t1s.py: of the T1s within 3 bubble sizes of the obstacle over
    # 8 d of travel, 93 of 134 (69%) were ahead of it (seeds 2 and 3: 62%, 55%; docs/scenes.md)
    root = Path(__file__).resolve().parent.parent
    run = froth_run(
        "run",
        str(root / "scripts/scenes/obstacle_t1s.froth"),
        "--var",
        "s=1",
        "--json",
        cwd=tmp_path,
        timeout=1800,
    )
    assert run.returncode == 0, run.stderr
    import importlib.util

    spec = importlib.util.spec_from_file_location("t1s", root / "scripts/scenes/obstacle_t1s.py")
    t1s = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(t1s)
    res = t1s.main((run.stdout + "\n" + run.stderr).splitlines())
    assert res["travel_in_d"] == pytest.approx(8.0, rel=1e-9)
    # the fraction ahead: 0.69 measured on 0b0b81d, 0.67 on c4c2f99 (docs/scenes.md); the
    # three seeds span 0.55-0.69, and 0.1 either side
    # of seed 1's value still tells "mostly ahead" (above 0.5) from no asymmetry
    fore = res["fore"] / res["within_3d"]
    assert fore == pytest.approx(0.69, abs=0.1)
    assert res["within_3d"] >= 100  # enough T1s near the obstacle for a fraction to mean it


SETTLE = """set E_hat 0
set l_min 0.01
set l_max 0.04
set progress off
voronoi 200 seed 1 area 0.01 lloyd 5 channel 1 obstacle 0.15
constraint[1].slip = 0
constraint[2].slip = 0
relax 0.2
dump "settled.froth"
"""
TOW = """load "settled.froth"
constraint[3].vx = 0.1
constraint[3].slip = 1
for k = 1 to 40 {
  relax 0.01
  printf "drag %.12g %.12g\\n", constraint[3].fx, constraint[3].fy
}
"""


def _drag_errors(tmp_path, seed: int) -> np.ndarray:
    """The 40 fx of TOW at the default settings less those at accuracy 1e-6, from SETTLE's
    foam on ``seed``, each run through `froth run` as a user runs it."""
    folder = tmp_path / f"seed{seed}"
    folder.mkdir()
    (folder / "settle.froth").write_text(SETTLE.replace("seed 1 ", f"seed {seed} "))
    (folder / "tow.froth").write_text(TOW)
    r = froth_run("run", "settle.froth", cwd=folder, timeout=300)
    assert r.returncode == 0, r.stderr
    drags = []
    for extra in ([], ["--set", "accuracy=1e-6"]):
        r = froth_run("run", "tow.froth", *extra, cwd=folder, timeout=300)
        assert r.returncode == 0, r.stderr
        rows = [ln.split()[1:] for ln in r.stdout.splitlines() if ln.startswith("drag ")]
        drags.append(np.array(rows, float))
    assert drags[0].shape == drags[1].shape == (40, 2)
    return drags[0][:, 0] - drags[1][:, 0]


@pytest.mark.integration
def test_a_towed_obstacles_drag_at_the_default_accuracy_follows_a_tight_run(tmp_path):
    """The towed obstacle of scripts/scenes/obstacle_towed.froth (200 bubbles, 2R/d = 3),
    settled once and dumped, then towed at 0.1 from the dump by `froth run` at the default
    settings and with `--set accuracy=1e-6`: the 40 drags (fx every 0.01 of time, |fx| up to
    1.4 gamma) of the default run against the tight run's. Measured on 25 Dec 2026 with every
    kernel at fastmath nsz alone (the same on any numba cache, docs/limits.md): RMS 0.031,
    largest 0.146; with contract, on one cache's history, 0.022 and 0.081 (5,352 evaluations;
    0.029 and 0.12 in 5,673 before a step's end was snapped onto the curves ahead of its FSAL
    evaluation); the kernel before the gas pressures' drift
    on walls (docs/physics.md, "The gas pressures' drift") gave 0.045 and 0.25 (6,279). The
    error is in the gas law's pressures on the obstacle (the films' share is 1e-4), read at
    areas the stages leave off the gas law: the bounds, 0.04 RMS (inside a tenth of the drag's
    0.5 gamma s.d. over the travel, docs/scenes.md, which is 0.05, and below the kernel before's
    0.045) and 0.2 at most (two fifths of the s.d.), hold the drift's gain (the kernel before
    fails both). They are seed 1's: the same scene on seeds 2-5 gives
    RMS 0.043-0.056 and largest 0.17-0.21 on the same kernel (a T1 near the obstacle a sample
    earlier or later than the tight run's; docs/performance-history.md, "The snap before the
    FSAL evaluation"): a regression check on one realisation, and the five seeds' test below
    (slow) the bound the kernel keeps over realisations."""
    err = _drag_errors(tmp_path, 1)
    assert np.sqrt(np.mean(err**2)) < 0.04
    assert np.abs(err).max() < 0.2


@pytest.mark.slow  # 45 s on 2 cores: five seeds, each settled and towed twice
@pytest.mark.integration
def test_the_towed_obstacles_drag_over_five_seeds_follows_tight_runs(tmp_path):
    """The drag test above over seeds 1-5 (200 drags), the form of it that does not rest on
    one realisation of where the T1s near the obstacle fall. Measured on 25 Dec 2026 (34cd81f,
    every kernel at fastmath nsz alone, each seed's 40 fx against its run at 1e-6): RMS 0.031,
    0.056, 0.048, 0.048, 0.043 by seed, 0.046 over the 200, the largest 0.21 (seed 2; 0.15-0.18
    on the others); with contract the figures followed the numba cache's history (0.044 over
    the 200 on one, 0.065 and a largest of 0.63 on another). Bounds: the RMS
    over the 200 at most 0.05, a tenth of the drag's 0.5 gamma s.d. over the travel
    (docs/scenes.md), the default's error small against the drag's own fluctuation; no drag
    off by more than 0.4 (four fifths of the s.d.: a T1 near the obstacle a sample earlier or
    later than the tight run's moves one drag that far, no more)."""
    err = np.concatenate([_drag_errors(tmp_path, seed) for seed in range(1, 6)])
    assert np.sqrt(np.mean(err**2)) < 0.05
    assert np.abs(err).max() < 0.4
