"""The progress bar of long runs (docs/viewing.md): physical time and strain rounded to the
run's scale (`t 209.1/1000`, `ε 0.42/5`), the T1s of the run, elapsed<remaining wall time;
`set progress off` and `froth run --quiet` silence it. The bar is driven through a Session
(what `froth run` uses) with stderr a fake terminal (a StringIO that says it is a tty), its
2 s delay and 0.1 s redraw interval set to 0 so that every update is rendered."""

from __future__ import annotations

import io
import re
import sys

import pytest

from froth.interp import cli
from froth.kernel import progress
from froth.kernel.progress import progress_postfix


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.fixture
def terminal(monkeypatch, tmp_path):
    """``terminal()`` (called in the test: pytest's capture puts its own sys.stderr back
    between a fixture's setup and the test) makes sys.stderr a fake terminal and returns it."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(progress, "PROGRESS_DELAY", 0.0)
    monkeypatch.setattr(progress, "PROGRESS_MININTERVAL", 0.0)

    def install() -> FakeTerminal:
        fake = FakeTerminal()
        monkeypatch.setattr(sys, "stderr", fake)
        return fake

    return install


def renders(text: str) -> list[str]:
    """The bar's successive renderings (tqdm redraws with a carriage return)."""
    return [r.strip() for r in text.split("\r") if r.strip()]


ETA = re.compile(r"\[\d\d:\d\d<\d\d:\d\d\]$")  # tqdm's elapsed<remaining


def test_the_postfix_rounds_to_the_scale_of_the_run():
    # the examples of the issue, exactly
    assert progress_postfix(209.1432, 1000, None, None, 3) == "t 209.1/1000  T1 3"
    assert progress_postfix(2.0, 5, 0.4213, 5, 0) == "t 2.00/5  ε 0.42/5  T1 0"
    # a short run keeps two significant digits past the total's leading one
    assert progress_postfix(0.00421, 0.01, None, None, 0) == "t 0.0042/0.01  T1 0"
    # an oscillation has no end strain: the signed strain now
    assert progress_postfix(1.5, 6.28319, -0.0312, None, 2) == "t 1.50/6.28319  ε -0.031  T1 2"


@pytest.mark.parametrize("integrator", ["rkc", "explicit"])
def test_a_shear_shows_time_strain_t1s_and_an_eta(quiet, terminal, integrator):
    terminal = terminal()
    q = quiet()
    q.run(f"set integrator {integrator}\nvoronoi 16 seed 3 area 1/16\nrelax 0.05", "s.froth")
    terminal.seek(0)
    terminal.truncate()
    (result,) = [r for r in q.run("shear 0.5 rate 1", "s.froth") if r["command"] == "shear"]
    shown = renders(terminal.getvalue())
    assert shown, "no progress bar was drawn"
    t0 = 0.05  # the clock after `relax 0.05`
    # every rendering: the label, a percentage, t of the run's end t0 + 0.5, ε of 0.5 (to 3
    # decimals: two digits past the leading one of 0.55), the T1s, an ETA
    line = re.compile(
        r"^shear +(\d+)%\|.*\| t (\d\.\d{3})/0\.55  ε (\d\.\d{3})/0\.5  T1 (\d+) \[\d\d:\d\d<(?:\d\d:\d\d|\?)\]$"
    )
    parsed = [line.match(r) for r in shown]
    assert all(parsed), shown
    last = parsed[-1]
    # the last rendering is the run's end: t and strain at their totals (to the 3 decimals
    # shown), 100%, and the T1 count is the run's, as its result gives it
    assert last.group(1) == "100" and last.group(2) == "0.550" and last.group(3) == "0.500", shown
    assert int(last.group(4)) == result["t1"]
    assert ETA.search(shown[-1]), shown[-1]  # a remaining time once the rate is known
    # the strain shown is the foam's: ε - (t - t0) = 0 in a shear at rate 1 from strain 0
    for m in parsed:
        assert abs(float(m.group(3)) - (float(m.group(2)) - t0)) <= 0.0011  # two roundings
    assert "Traceback" not in terminal.getvalue()


def test_relax_shows_time_and_t1s_but_no_strain(quiet, terminal):
    terminal = terminal()
    q = quiet()
    q.run("voronoi 16 seed 3 area 1/16\nrelax 0.2", "s.froth")
    shown = renders(terminal.getvalue())
    assert shown and all(r.startswith("relax ") and "ε" not in r for r in shown), shown
    assert "t 0.200/0.2  T1 " in shown[-1] and ETA.search(shown[-1]), shown[-1]


def test_set_progress_off_silences_it(quiet, terminal):
    terminal = terminal()
    q = quiet()
    q.run("set progress off\nvoronoi 16 seed 3 area 1/16\nshear 0.2 rate 1", "s.froth")
    assert terminal.getvalue() == ""  # nothing at all on the terminal


def test_froth_run_quiet_silences_it(terminal, tmp_path):
    terminal = terminal()
    (tmp_path / "s.froth").write_text("voronoi 16 seed 3 area 1/16\nshear 0.2 rate 1\n")
    assert cli.main(["run", "s.froth"]) == 0
    assert "t 0.200/0.2" in terminal.getvalue()  # without --quiet: the bar
    terminal.seek(0)
    terminal.truncate()
    assert cli.main(["run", "s.froth", "--quiet"]) == 0
    assert terminal.getvalue() == ""


def test_an_oscillation_shows_the_signed_strain_now(quiet, terminal):
    terminal = terminal()
    q = quiet()
    q.run("voronoi 16 seed 3 area 1/16\noscillate 0.05 10 cycles 1", "s.froth")
    shown = renders(terminal.getvalue())
    # t runs to 2 pi / 10 = 0.628319 (shown as %g); ε is the strain now, signed, 3 decimals
    line = re.compile(r"^oscillate +\d+%\|.*\| t \d\.\d{3}/0\.628319  ε [+-]0\.0\d\d  T1 \d+ \[")
    assert shown and all(line.match(r) for r in shown), shown
    # one cycle ends where it started: ε back to 0 (to the 3 decimals shown)
    assert "t 0.628/0.628319  ε " in shown[-1] and re.search(r"ε [+-]0\.000 ", shown[-1])
