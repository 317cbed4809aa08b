"""The live view (`show`, docs/viewing.md): a window under a virtual X server (Debian's
xvfb) that shows the foam and the stress curve and is redrawn while runs go; without a
display a note, and the script goes on."""

from __future__ import annotations

import gc
import io
import json
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import froth_run

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
from xvfb import screenshot, virtual_display, xvfb  # noqa: E402

from froth.interp import checkpoint as ck
from froth.interp import view as live
from froth.interp.interpreter import parse
from froth.interp.session import Session
from froth.lang import args as A

NEEDS_XVFB = pytest.mark.skipif(
    xvfb() is None, reason="Xvfb is not installed (Debian: apt-get install xvfb; .ci/run does)"
)


@pytest.fixture(scope="module")
def xdisplay():
    """One virtual X server for the module's window tests: (display, framebuffer file), with
    DISPLAY pointing at it. (One for all: a Tk interpreter keeps its connection to a display
    until it is collected, and a server stopped under it ends the process at its next
    event.)"""
    with virtual_display() as (display, fb):
        mp = pytest.MonkeyPatch()
        mp.setenv("DISPLAY", display)
        try:
            yield display, fb
        finally:
            mp.undo()
            gc.collect()  # the closed windows' Tk interpreters, before their server goes


# the quickstart foam at rest, as users make it
FOAM = "voronoi 64 seed 1 area 0.09\nrelax until 1e-2\n"


def test_show_without_a_display_says_so_and_the_script_goes_on(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    out, err = io.StringIO(), io.StringIO()
    s = Session(out=out, err=err)
    results = s.run("voronoi 16 seed 1 area 0.09\nshow\nrelax 0.01\nshow off\nstress")
    # the exact note: what is missing and that nothing stops
    assert err.getvalue() == (
        "note: show: there is no display (DISPLAY is not set); no window opens and the "
        "script goes on\n"
    )
    assert s.view is None
    assert [r["command"] for r in results] == ["voronoi", "relax", "stress"]
    s.close()


@pytest.mark.integration
def test_froth_run_show_without_a_display_exits_0_with_the_note(tmp_path, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    script = tmp_path / "s.froth"
    script.write_text("voronoi 16 seed 1 area 0.09\nshow ids\nrelax 0.01\nstress\n")
    done = froth_run("run", str(script), "--json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "note: show: there is no display (DISPLAY is not set)" in done.stderr
    assert "Traceback" not in done.stderr
    assert '"command": "stress"' in done.stdout  # the script went on to its end


def test_show_parses_its_three_forms():
    forms = {}
    for text in ("show", "show ids", "show off", "SHOW IDS"):
        forms[text] = A.arguments(parse(text).children[0])
    assert (forms["show"].off, forms["show"].ids) == (False, False)
    assert (forms["show ids"].off, forms["show ids"].ids) == (False, True)
    assert (forms["show off"].off, forms["show off"].ids) == (True, False)
    assert forms["SHOW IDS"].ids  # keywords are case-insensitive


def test_redraws_keep_to_the_budget(monkeypatch):
    # the throttle alone (no window), on a fake clock: the view may take 5% of the wall
    # time since its clock started, a redraw budgeted at twice the last one's cost. After
    # 0.1 s spent on a redraw at t = 100 (the clock started at t = 98), the next one (0.2 s
    # budgeted) is due when 0.3 s is 5% of the time since 98, at t = 104; and never sooner
    # than the interval (0.5 s) after the last
    view = live.LiveView.__new__(live.LiveView)
    view.closed, view.interval = False, live.INTERVAL
    clock = [98.0]
    monkeypatch.setattr(live.time, "perf_counter", lambda: clock[0])
    view.rest()
    view.spent = view.draw_seconds = 0.1
    view._last_draw, view._last_cost = 100.0, 0.1
    for t, due in ((100.4, False), (102.0, False), (103.99, False), (104.01, True)):
        clock[0] = t
        assert view.due() is due, t
    view.rest()  # a new REPL line at t = 104.01: the typing time is not run time
    view._last_draw, view._last_cost = 104.0, 0.001  # a cheap redraw: the interval binds
    for t, due in ((104.49, False), (104.51, True)):
        clock[0] = t
        assert view.due() is due, t
    # events are handled within the same account (a pump of 0.01 s, budgeted 0.02 s: 5%
    # of 0.4 s)
    view.canvas = type(
        "C", (), {"flush_events": lambda self: clock.__setitem__(0, clock[0] + 0.01)}
    )()
    view.rest()
    view._last_pump, view._pump_cost = -1.0, 0.01
    clock[0] += 0.1
    view.pump()
    assert view.spent == 0.0  # 0.02 s is more than 5% of 0.1 s: not yet
    clock[0] += 0.35
    view.pump()
    assert view.spent == pytest.approx(0.01, abs=1e-12)  # within 5% of 0.45 s: handled
    view.closed = True  # a closed window is never redrawn
    assert view.due() is False


@pytest.mark.integration
@NEEDS_XVFB
def test_the_window_shows_the_foam_and_is_redrawn_while_a_shear_runs(
    xdisplay, monkeypatch, tmp_path
):
    _display, fb = xdisplay
    out, err = io.StringIO(), io.StringIO()
    s = Session(out=out, err=err)
    blank = screenshot(fb)
    s.run(FOAM + "show ids")
    view = s.view
    assert view is not None and not view.closed, err.getvalue()
    # redraw at every chunk boundary, to see that the run calls the view (the throttle
    # that keeps it to 5% is test_redraws_keep_to_the_budget's)
    view.interval = 0.0
    monkeypatch.setattr(live, "FRACTION", 1e9)
    drawn = []
    real = view.update

    def spy(foam, tension, series, kind, force=False):
        done = real(foam, tension, series, kind, force=force)
        if done:
            drawn.append((float(foam.time), len(series["t"]), kind))
        return done

    monkeypatch.setattr(view, "update", spy)
    s.run("shear 1 rate 1")
    during = [d for d in drawn if d[2] == "shear" and 0 < d[0] < drawn[-1][0]]
    # redrawn inside the run (not only after it), each time with the series so far
    assert len(during) >= 2, drawn
    assert all(b[1] > a[1] for a, b in zip(during, during[1:], strict=False))
    # the last redraw (after the command) shows the foam at the end of the shear
    assert drawn[-1][0] == pytest.approx(float(s.foam.time), abs=0)
    shot = screenshot(fb)
    view.save(tmp_path / "show.png")
    s.run("show off")
    assert s.view is None
    off = screenshot(fb)
    s.close()
    # the screen, read back from the X server: the window is there with the foam in it.
    # Xvfb's empty screen is one colour; the window adds the white figure and the films'
    # viridis colours (a colour with blue well above red: the tensions' colour map, which
    # neither the grey box nor the black text has)
    assert len(np.unique(blank.reshape(-1, 3), axis=0)) == 1
    colours = np.unique(shot.reshape(-1, 3), axis=0)
    assert len(colours) > 100, len(colours)  # antialiased coloured films and text
    r, g, b = (shot[..., k].astype(int) for k in range(3))
    filmish = (b - r > 60) & (g > 40)  # viridis from purple through teal
    assert filmish.sum() > 2000, filmish.sum()  # 64 bubbles' films, a few pixels wide
    assert (shot == 255).all(axis=2).sum() > 100_000  # the figure's white background
    # `show off` took the window away again
    assert len(np.unique(off.reshape(-1, 3), axis=0)) < len(colours) / 10


@pytest.mark.integration
@NEEDS_XVFB
def test_closing_the_window_by_hand_turns_the_view_off(xdisplay):
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run("voronoi 16 seed 1 area 0.09\nshow")
    view = s.view
    window = view.manager.window
    window.tk.call(window.protocol("WM_DELETE_WINDOW"))  # what the close button does
    view.pump(force=True)
    results = s.run("relax 0.01\nstress")  # the runs go on without a window
    assert s.view is None
    assert [r["command"] for r in results] == ["relax", "stress"]
    s.close()


@pytest.mark.integration
@NEEDS_XVFB
def test_froth_run_with_show_under_xvfb_exits_0(xdisplay, tmp_path, monkeypatch):
    script = tmp_path / "s.froth"
    script.write_text(
        'voronoi 16 seed 1 area 0.09\ncheckpoint "c.froth" every 0.05\nshow\nrelax 0.05\n'
        "shear 0.1 rate 1\nshow off\nstress\n"
    )
    done = froth_run("run", str(script), "--json", cwd=tmp_path)  # (DISPLAY: the fixture's)
    assert done.returncode == 0, done.stderr
    assert "note: show" not in done.stderr  # a window opened: nothing to say
    assert "Traceback" not in done.stderr
    with_window = ck.read(str(tmp_path / "c.froth"))
    # the same script without a display: the window changes nothing a run computes, and the
    # chunk-boundary hook still takes the checkpoints where it did
    monkeypatch.setenv("DISPLAY", "")
    bare = froth_run("run", str(script), "--json", cwd=tmp_path)
    assert bare.returncode == 0, bare.stderr
    assert "note: show: there is no display" in bare.stderr

    def results(out: str) -> list[dict]:
        rows = [json.loads(line) for line in out.splitlines()]
        return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]

    assert results(done.stdout) == results(bare.stdout)  # every result, to the last digit
    without = ck.read(str(tmp_path / "c.froth"))
    assert with_window["time"] == without["time"]
    assert with_window["position"] == without["position"]


def _film_pixels(shot: np.ndarray) -> int:
    r, g, b = (shot[..., k].astype(int) for k in range(3))
    return int(((b - r > 60) & (g > 40)).sum())  # viridis, as above


# slow: kept out of the default run so the suite stays under 10 minutes on 2 cores (-m slow runs it)
@pytest.mark.slow
@pytest.mark.integration
@NEEDS_XVFB
def test_the_window_from_the_repl_follows_each_line(xdisplay, tmp_path):
    pexpect = pytest.importorskip("pexpect", reason='pip install -e ".[test]" (pexpect)')
    from conftest import froth_env, froth_exe
    from test_repl import PROMPT

    _display, fb = xdisplay
    exe = froth_exe()
    child = pexpect.spawn(
        exe[0],
        exe[1:],
        env=froth_env(FROTH_HISTORY=str(tmp_path / "history"), TERM="xterm"),
        cwd=str(tmp_path),
        encoding="utf-8",
        timeout=120,
        dimensions=(50, 200),
    )
    try:
        child.expect(PROMPT)
        child.sendline("voronoi 36 seed 1 area 0.09")
        child.expect(PROMPT)
        before = screenshot(fb)
        child.sendline("show")
        child.expect(PROMPT)
        opened = screenshot(fb)
        child.sendline("shear 0.5 rate 1")
        child.expect(r"shear:")
        child.expect(PROMPT)
        sheared = screenshot(fb)
        child.sendline("show off")
        child.expect(PROMPT)
        closed = screenshot(fb)
        child.sendline("quit")
        child.expect(pexpect.EOF)
    finally:
        if child.isalive():
            child.terminate(force=True)
    assert _film_pixels(before) == 0  # no window yet
    assert _film_pixels(opened) > 1000, _film_pixels(opened)  # the foam, at `show`
    # after the line the window shows the sheared foam and its stress curve: the screen
    # changed where the films and the curve are (hundreds of pixels, not a cursor's few)
    changed = (sheared != opened).any(axis=2).sum()
    assert changed > 2000, changed
    assert _film_pixels(closed) == 0  # `show off`: gone
