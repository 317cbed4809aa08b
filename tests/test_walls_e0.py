"""Walls at E_hat = 0 (docs/physics.md, "Walls at Ê = 0"): interior points move along their
chord under the whole tangential force, so at rest every free point balances in full and the
walls of a sheared channel take exactly the bulk's Eq. 7 stress; Newton's rest state (interior
points in 2D) is the dynamics' rest state. Through `froth run` with default settings."""

from __future__ import annotations

import numpy as np
import pytest

import froth
from tests.conftest import froth_run

# a small plane Couette cell (the quasi-static one of scripts/scenes/couette_plane_qs.froth,
# 60 bubbles in a gap of 4): both walls hold their film ends, the top one moved by 0.05, then
# Newton to rest; the walls' shear stresses against the bulk's; then the dynamics from
# Newton's state for a time 1 (explicit integrator: RKC's own drift at rest is its own matter)
SCRIPT = """set progress off
set E_hat 0
N = 60
W = 4
L = N / W
voronoi N seed 1 area 1 lloyd 5 channel W
relax 2
constraint[1].slip = 0
constraint[2].slip = 0
relax until 1e-9
foreach vertex v where y > W - 1e-9 do v.x += 0.05
relax until 1e-9
top = -constraint[2].fx / L * sqrt(info.mean_area)
bot = constraint[1].fx / L * sqrt(info.mean_area)
printf "= %.17g %.17g %.17g\\n", top, bot, stress.sxy
dump "newton.froth"
set integrator explicit
relax 1
dump "after.froth"
"""


@pytest.mark.integration
def test_at_e_hat_0_the_walls_take_the_bulk_stress_and_newtons_state_is_the_dynamics_rest(
    tmp_path,
):
    (tmp_path / "s.froth").write_text(SCRIPT)
    r = froth_run("run", "s.froth", cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    rows = [ln.split()[1:] for ln in r.stdout.splitlines() if ln.startswith("=")]
    top, bot, bulk = map(float, rows[0])
    # the sheared cell carries a stress (measured -0.0209 with the top wall moved by 0.05)
    assert bulk == pytest.approx(-0.0209, rel=0.01)
    # at rest every free point balances in full, so the walls' force is the films' end pulls
    # and equals the bulk's Eq. 7 stress to Newton's residual (1e-9): 1e-6 is the bound asked
    # (measured 3e-12, 1.8e-14 since Newton respaces the films; before, with interior points
    # moving along their normals only, the walls were 1.6% and 1.7% off)
    assert top == pytest.approx(bulk, rel=1e-6)
    assert bot == pytest.approx(bulk, rel=1e-6)
    # Newton's state is the dynamics' rest state: a time 1 of the dynamics from it moves no
    # point more than 1e-9 (measured 1.4e-11: the residual 1e-9 over the drag lam h; since
    # Newton respaces the films its residual is lower and no point moves by one bit)
    a = froth.load(tmp_path / "newton.froth")
    b = froth.load(tmp_path / "after.froth")
    assert a.pos.shape == b.pos.shape
    d = b.pos - a.pos
    d[:, 0] -= 15.0 * np.round(d[:, 0] / 15.0)  # (x is periodic, of period L = 15)
    assert float(np.max(np.hypot(d[:, 0], d[:, 1]))) <= 1e-9
