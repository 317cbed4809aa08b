"""Notebooks (docs/viewing.md): a Session shows its foam, a Trajectory plays as an HTML/JS
animation (no ffmpeg), the series are pandas DataFrames (the extra `notebook`), and the
example notebook docs/notebooks/quickstart.ipynb runs in a real kernel with the outputs
checked."""

from __future__ import annotations

import base64
import builtins
import io
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import froth
from froth.errors import FrothError
from froth.record import COLUMNS

REPO = Path(__file__).resolve().parent.parent
NOTEBOOK = REPO / "docs" / "notebooks" / "quickstart.ipynb"
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def sheared(tmp_path_factory):
    """A small foam sheared by 0.2 with its trajectory every 0.05: (session, trajectory)."""
    where = tmp_path_factory.mktemp("nb")
    s = froth.Session(out=io.StringIO(), err=io.StringIO())
    s.voronoi(16, seed=1, area=0.09)
    s.relax(until=1e-2)
    s.record_positions(where / "s.traj", every=0.05)
    s.shear(0.2, rate=1.0)
    s.record_positions(None)
    yield s, froth.load_trajectory(where / "s.traj")
    s.close()


def test_a_session_shows_its_foam_as_a_png(sheared):
    s, _ = sheared
    png = s._repr_png_()
    assert png[:8] == PNG
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    assert img.shape == (259, 302, 3)  # foam_png's 4.2 x 3.6 inches at 72 dpi
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50  # films in colour, not a blank
    # no foam yet: no picture (Jupyter then shows the text repr)
    assert froth.Session(out=io.StringIO())._repr_png_() is None


def test_the_series_is_a_dataframe_with_the_record_columns(sheared):
    s, _ = sheared
    df = s.dataframe()
    assert list(df.columns) == list(COLUMNS)
    # the same numbers as Session.series, exactly (a copy, not a recomputation)
    for k in COLUMNS:
        np.testing.assert_array_equal(df[k].to_numpy(), s.series[k])
    assert df["strain"].iloc[-1] == pytest.approx(0.2, abs=1e-12)  # ended on the strain
    relax = s.dataframe("relax")
    assert len(relax) == len(s.series_by_kind["relax"]["t"])
    with pytest.raises(FrothError, match="there is no oscillate series yet"):
        s.dataframe("oscillate")


def test_a_trajectory_dataframe_has_a_row_a_frame_with_its_stress(sheared):
    _, traj = sheared
    df = traj.dataframe()
    assert len(df) == len(traj) == 5  # t = 0, 0.05, ..., 0.2 of the shear
    np.testing.assert_array_equal(df["time"].to_numpy(), traj.times)
    np.testing.assert_array_equal(df["strain"].to_numpy(), traj.strains)
    # each row's stress is Eq. 7 of that frame's foam, exactly as `stress` computes it
    from froth.mesh.geometry import stress

    last = stress(traj[-1], float(traj.arrays(-1)["E_hat"]))
    assert df["sxy"].iloc[-1] == last["sxy"]
    assert list(df["bubbles"]) == [16] * 5
    assert list(traj.dataframe(stress=False).columns) == ["frame", "time", "strain"]


def test_without_pandas_the_error_names_the_extra(sheared, monkeypatch):
    s, traj = sheared
    real = builtins.__import__

    def no_pandas(name, *a, **kw):
        if name == "pandas" or name.startswith("pandas."):
            raise ImportError("No module named 'pandas'")
        return real(name, *a, **kw)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    for call, what in ((s.dataframe, "Session.dataframe()"), (traj.dataframe, "Trajectory")):
        with pytest.raises(FrothError) as err:
            call()
        assert err.value.message.startswith(f"{what}")
        assert "needs pandas, which is not installed" in err.value.message
        assert err.value.hint == 'pip install "froth[notebook]" (or pip install pandas)'


def test_a_trajectory_plays_as_html_without_ffmpeg(sheared, monkeypatch):
    _, traj = sheared
    monkeypatch.setattr(shutil, "which", lambda *_a, **_k: None)  # no ffmpeg anywhere
    html = traj._repr_html_()
    # every frame embedded as a PNG, with matplotlib's JavaScript player
    assert html.count("data:image/png;base64,") == len(traj) == 5
    assert "Animation" in html and "<script" in html
    first = re.search(r'frames\[0\] = "data:image/png;base64,([^"]+)"', html).group(1)
    assert base64.b64decode(first.replace("\\\n", ""))[:8] == PNG
    # a long trajectory is thinned to the cap, evenly, first and last kept
    from froth.plot import trajectory_html

    assert trajectory_html(traj, frames=3).count("data:image/png;base64,") == 3


@pytest.mark.integration
def test_the_example_notebook_runs_and_shows_its_outputs(tmp_path):
    nbformat = pytest.importorskip("nbformat", reason="the test extra installs nbformat")
    nbclient = pytest.importorskip("nbclient", reason="the test extra installs nbclient")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    # the kernel is this Python (ipykernel's own spec), in a scratch folder
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(not [o for o in c.outputs if o.output_type == "error"] for c in code)
    by_source = {c.source.splitlines()[-1]: c.outputs for c in code}
    # the session's foam: a PNG
    (foam,) = by_source["s"]
    assert base64.b64decode(foam["data"]["image/png"])[:8] == PNG
    # the series: a DataFrame shown as a table with the columns asked for
    (table,) = by_source['df[["t", "strain", "sxy", "sxy_uniform", "t1"]].iloc[::100]']
    html = table["data"]["text/html"]
    assert "<table" in html
    for col in ("t", "strain", "sxy", "sxy_uniform", "t1"):
        assert f"<th>{col}</th>" in html
    # the animation: every frame of the file the notebook wrote
    traj = froth.load_trajectory(tmp_path / "shear.traj")
    assert len(traj) == 26  # t = 0, 0.02, ..., 0.5
    (anim,) = by_source["traj"]
    assert anim["data"]["text/html"].count("data:image/png;base64,") == len(traj)
    # the frames' table: its last row is the end of the shear
    (frames,) = by_source['frames[["time", "strain", "sxy", "t1", "bubbles"]].tail()']
    assert "<table" in frames["data"]["text/html"]
    assert "0.5" in frames["data"]["text/plain"].splitlines()[-1]
