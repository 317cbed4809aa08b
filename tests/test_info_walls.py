"""`info`'s box_area in walled scenes: the area the stress is divided by, the region the walls
bound, which the bubbles fill. A channel is built on a torus whose y period is not its height
(2 x 1 channel: the torus's cell is 4), so the torus's cell is not the answer there."""

import json

import pytest
from conftest import froth_run


def _info(tmp_path, scene: str) -> dict:
    (tmp_path / "s.froth").write_text(f"{scene}\ninfo\n")
    out = froth_run("run", "s.froth", "--json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    rows = [json.loads(line) for line in out.stdout.splitlines() if line.startswith("{")]
    return next(r for r in rows if r.get("command") == "info")


@pytest.mark.integration
@pytest.mark.parametrize(
    "scene",
    [
        "voronoi 40 seed 1 area 0.05 channel 1",  # a channel of height 1 and length 2
        "voronoi 40 seed 1 area 0.05 walls",  # a closed square box
        "voronoi 40 seed 1 area 0.05",  # the torus: its cell
    ],
)
def test_box_area_is_the_region_the_bubbles_fill(tmp_path, scene):
    info = _info(tmp_path, scene)
    # 40 bubbles of mean area 0.05 fill 2.0; the generators fill their region to rounding
    # (1e-12 relative is many times the sums' rounding of 40 areas)
    assert info["box_area"] == pytest.approx(2.0, rel=1e-12)
    assert info["box_area"] == pytest.approx(info["total_area"], rel=1e-12)
