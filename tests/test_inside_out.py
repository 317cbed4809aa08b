"""A bubble turned inside out within one kernel call (froth.kernel.run.Run._check_inside_out):
the run stops at that call's end naming the bubble, and the state dumped is the call's start,
which loads back (the loader refuses a bubble of negative area; docs/coarsening.md)."""

from __future__ import annotations

import re

import numpy as np
from conftest import froth_run

from froth.lang.datafile import load
from froth.mesh.geometry import bubble_areas

# Bubble 3 of a relaxed 30-bubble foam (area 0.032) given a target of 1e-7 by hand: under the
# gas law its pressure falls to ~3e-6 of its neighbours' and the first kernel call of the next
# relax (t = 0.05 to 0.0504) takes it through zero to area -0.72 (measured). Before the check,
# the run went on to t = 0.0701 and stopped on another bubble's film ("film 88 could not T1"),
# dumping a state with bubble 3 inside out.
SCRIPT = """\
voronoi 30 seed 1
relax 0.05
bubble[3].target_area := 1e-7
relax 0.5
"""


def test_a_bubble_turned_inside_out_stops_the_run_with_a_loadable_dump(tmp_path):
    (tmp_path / "s.froth").write_text(SCRIPT)
    run = froth_run("run", "s.froth", cwd=tmp_path, timeout=300)
    assert run.returncode == 1, run.stderr
    err = run.stderr
    assert "Traceback" not in err
    m = re.search(
        r"s\.froth:4:1: bubble 3 \((\d+) sides, area (\S+), target 1e-07\) turned inside out "
        r"within one kernel call, between t = 0\.05 and t = (\S+):",
        err,
    )
    assert m, err
    sides, area, t_end = int(m.group(1)), float(m.group(2)), float(m.group(3))
    assert 3 <= sides <= 8
    assert area <= 0.0
    # the stop is at the first call's end: within one chunk of the relax's start, far before
    # the misleading stop at t = 0.0701 the run came to without the check
    assert 0.05 < t_end < 0.06
    assert "hint:" in err
    dumps = sorted(tmp_path.glob("froth-blowup-t*.froth"))
    assert [d.name for d in dumps] == ["froth-blowup-t0.05.froth"], err
    assert str(dumps[0]) in err
    # the dump is the call's start: it loads (positive areas), at t = 0.05, the target kept
    foam = load(dumps[0]).foam
    assert foam.time == 0.05
    assert foam.target_area[2] == 1e-7
    assert np.all(bubble_areas(foam) > 0.0)
    # and froth run takes it back
    (tmp_path / "l.froth").write_text(f'load "{dumps[0].name}"\nprint bubble[3].area\n')
    back = froth_run("run", "l.froth", cwd=tmp_path, timeout=300)
    assert back.returncode == 0, back.stderr
    # the same foam as the loader gave here: bubble 3's area as printed (10 digits, so 1e-9
    # relative: a dump loads back to the same foam exactly, froth.mesh.writers)
    printed = float(back.stdout.strip().splitlines()[-1])
    assert abs(printed / bubble_areas(foam)[2] - 1.0) < 1e-9, back.stdout
    assert abs(printed - 0.0321) < 5e-4  # (its area at the relax's start, measured: 0.03209)
