"""Steps that honour what they are given. Each test is a reproduction from the
issue, run as a user runs it (a script through the Session the CLI uses, default settings but
for what the script sets), with the number that showed the fault."""

from __future__ import annotations

import io
import math
import subprocess
import sys

import numpy as np
import pytest

import froth
from froth import analysis
from froth.errors import FrothError

# the foam of the runs these tests were measured on, with the paper's mesh lengths set (by
# default they follow the foam's scale: 0.0175 and 0.1 at its A_av = 1/16)
FOAM = "set l_min 0.021; set l_max 0.12; voronoi 16 seed 1\n"  # one line (errors name lines)


def session() -> froth.Session:
    return froth.Session(out=io.StringIO(), err=io.StringIO())


def last(s: froth.Session, command: str) -> dict:
    return [r for r in s.results if r.get("command") == command][-1]


def error_of(s: froth.Session, text: str) -> FrothError:
    with pytest.raises(FrothError) as info:
        s.run(text, "s.froth")
    return info.value


# ------------------------------------------------------------------ a set dt under RKC
def test_a_set_dt_under_rkc_reports_its_error_and_warns_once():
    # the issue: `set dt 1000`, `relax 0.1`, `shear 0.3 rate 1` gave sxy 0.0505 (0.0570 with
    # dt auto), worst area error 0.33 and error_estimate 0, silently
    s = session()
    s.run(FOAM + "set dt 1000\nrelax 0.1\nshear 0.3 rate 1")
    relax, shear = last(s, "relax"), last(s, "shear")
    # the estimate is now the step's local error itself: 9.2 for the one relax step of 0.1
    # and 592 in the shear (measured); anything above 1 says the step is far too long, and
    # the tolerance dt auto keeps is 1e-4 (a tenth of accuracy 1e-3)
    assert relax["error_estimate"] > 1.0
    assert shear["error_estimate"] > 1.0
    for r in (relax, shear):
        assert "set dt auto" in r["warning"]
        assert f"{r['error_estimate']:.3g}" in r["warning"], "the warning names the estimate"
    notes = s.err.getvalue().splitlines()
    # once a session for a set dt: the relax warns on stderr, the shear (same dt) does not
    assert sum(line.startswith("warning: dt = 1000 is set under rkc") for line in notes) == 1


def test_a_set_dt_that_meets_the_accuracy_is_not_warned_of():
    # dt 1e-4 on this foam relaxed for 0.1 (dt auto): its estimate is far below the 1e-4
    # local tolerance (measured 2.0e-7), so nothing is warned of. (On the raw Voronoi foam the
    # same dt's first steps estimate 1.2e-4 and warn: the fast start needs shorter steps.)
    s = session()
    s.run(FOAM + "relax 0.1\nset dt 1e-4\nrelax 0.01")
    r = last(s, "relax")
    assert r["steps"] == 100
    assert 0.0 < r["error_estimate"] < 1e-5
    assert "warning" not in r
    assert "warning" not in s.err.getvalue()


def test_the_auto_step_is_unchanged_and_its_estimate_within_the_tolerance():
    # the default run the issue compared against: sxy 0.0570 after the shear (4 digits, as
    # the issue quotes it), its estimate within the local tolerance 1e-4, no warning
    s = session()
    s.run(FOAM + "relax 0.1\nshear 0.3 rate 1\nstress")
    assert last(s, "stress")["sxy"] == pytest.approx(0.0570, abs=5e-5)
    assert last(s, "shear")["error_estimate"] <= 1e-4
    assert "warning" not in last(s, "shear")


# ------------------------------------------------------------------ dt_max
def test_dt_max_caps_every_rkc_step():
    # the issue: `set dt_max 1e-7` then `relax 1` took 287 RKC steps of dt ~ 0.012; relax
    # 1e-5 at a cap of 1e-7 is 100 steps exactly (the clock lands on 1e-5 to 1e-12), none
    # longer. A cap this far inside the explicit limits is taken by forward Euler's steps of
    # it (cheaper than RKC's there: tests/test_set_step_fallback.py), so the cap is the step
    s = session()
    s.run(FOAM + "set dt_max 1e-7\nrelax 1e-5")
    r = last(s, "relax")
    assert r["steps"] == 100
    assert r["kernel"] == "explicit" and r["explicit_steps"] == 100
    assert r["dt"] == r["dt_min"] == 1e-7
    # a cap above the explicit limits (~1e-4 here) caps RKC's own steps: none longer, so
    # relax 0.02 takes at least 20 (measured: 30, 10 of them set by the cap)
    s.run("set dt_max 1e-3\nrelax 0.02")
    r = last(s, "relax")
    assert "kernel" not in r and r["steps"] >= 20 and r["step_set_by"]["dt_max"] >= 1
    assert r["dt"] <= 1e-3 * (1 + 1e-12)
    assert "at most dt_max = 0.001" in r["dt_reason"]


def test_dt_max_auto_keeps_both_integrators_defaults():
    # dt_max auto: forward Euler's step is at most 1e-4 (a honeycomb's limits are above it,
    # the gas one 1.7e-4 x safety 0.7, so exactly 1e-4, 100 steps for 0.01); RKC's is not
    # capped by it (its steps grow past 1e-4: the 0.1 relax takes well under 1000 steps)
    s = session()
    s.run("honeycomb 4 4\nset integrator explicit\nrelax 0.01")
    r = last(s, "relax")
    assert r["dt"] == pytest.approx(1e-4, rel=1e-12)
    assert r["steps"] == 100
    q = session()
    q.run(FOAM + "relax 0.1")
    assert last(q, "relax")["steps"] < 1000
    assert q.settings.dt_max == "auto"


def test_an_old_script_that_sets_dt_max_runs_and_reads_it():
    # `set dt_max X` keeps working under both integrators, and dt_max reads as a number:
    # X when set, 1e-4 when auto (the unit of the record spacing)
    s = session()
    s.run(FOAM + "x = 2*dt_max\nset integrator explicit\nset dt_max 5e-5\nrelax 1e-3\ny = dt_max")
    assert s.interpreter.globals["x"] == pytest.approx(2e-4, rel=1e-15)
    assert s.interpreter.globals["y"] == pytest.approx(5e-5, rel=1e-15)
    assert last(s, "relax")["steps"] == 20  # 1e-3 / 5e-5: the cap binds exactly


def test_a_tiny_dt_max_finishes_with_a_bounded_record(tmp_path):
    # the issue: `set dt_max 1e-12` then `relax 0.1` spun in the recorder's resampling
    # (steps of 0.012 resampled every 1e-11). Now the steps are capped at 1e-12, so relax
    # 1e-9 is 1000 steps (999 + a last one for the clock's rounding: 999 measured) and the
    # rows, every record_every x dt_max = 1e-11, are 100 and the end row: at most 102
    csv = tmp_path / "tiny.csv"
    s = session()
    s.run(FOAM + f'set dt_max 1e-12\nrecord "{csv}"\nrelax 1e-9\nrecord off')
    r = last(s, "relax")
    assert 999 <= r["steps"] <= 1001
    assert 100 <= len(s.recorder) <= 102
    assert len(csv.read_text().splitlines()) == len(s.recorder) + 1  # + the header


def test_the_issues_tiny_dt_max_relax_is_refused_before_it_starts(tmp_path):
    # `set dt_max 1e-12` then `relax 0.1`: at least 1e11 steps (days), now refused at once
    # naming the count and the limit, 1e9 steps, by `froth run` and `froth check` alike;
    # the foam is untouched
    s = session()
    s.run(FOAM + "set dt_max 1e-12")
    err = error_of(s, "relax 0.1")
    assert "relax 0.1 would take at least 1e+11 steps at dt_max = 1e-12" in err.message
    assert "the limit is 1e+09" in err.message
    assert s.foam.time == 0.0
    script = tmp_path / "tiny.froth"
    script.write_text(FOAM + "set dt_max 1e-12\nrelax 0.1\n")
    with pytest.raises(FrothError) as info:
        session().open(str(script), commands="check")
    assert (info.value.loc.line, info.value.loc.column) == (3, 1)
    # and a set dt, and steps_per_cycle x cycles, count the same way
    assert "at dt = 1e-10" in error_of(s, "set dt 1e-10\nshear 1 rate 1").message
    # a set dt under rkc with a tiny dt_max: few steps, but rows record_every x dt_max =
    # 1e-11 apart, 1e10 of them for relax 0.1: refused as rows
    err = error_of(s, "set dt 0.01\nrelax 0.1")
    assert "relax 0.1 would record 1e+10 rows, record_every x dt_max = 1e-11 apart" in err.message
    q = session()
    q.run(FOAM + "set steps_per_cycle 1e6")
    err = error_of(q, "oscillate 0.01 10 cycles 2000")
    assert "at least 2e+09 steps at steps_per_cycle = 1000000" in err.message


def test_the_resampling_stops_at_an_interrupt():
    # a long step resampled finely: the interrupt is looked at every RESAMPLE_CHECK rows,
    # so a set Event stops it within them (not at the end of the command)
    from froth.errors import FrothInterrupted
    from froth.kernel import protocols, run_state
    from froth.kernel.run import RESAMPLE_CHECK

    s = session()
    s.run(FOAM)
    run = protocols.Run(s.foam, s.settings, s.recorder, None, "relax")
    run._record_dt, run._next_record, run._last_row = 1e-9, 0.0, None
    import threading

    run.interrupt = threading.Event()
    run.interrupt.set()
    raw = np.zeros((2, len(run_state.ROW_KEYS)))
    raw[1, 0] = 1.0  # one step of 1 resampled every 1e-9: 1e9 rows
    with pytest.raises(FrothInterrupted):
        run._resample(raw)
    # stopped at the first look: exactly RESAMPLE_CHECK rows written
    assert len(s.recorder) == RESAMPLE_CHECK


# ------------------------------------------------------------------ oscillation
def test_a_fast_oscillation_takes_20_steps_and_rows_a_cycle():
    # the issue: `oscillate 1e-9 1e6 cycles 100` took 2 RKC steps (period 6.3e-6). At
    # period / steps_per_cycle (20) a cycle: 3 cycles are 60 steps, and the record has a row
    # every period / 20 from the start: 61 rows
    s = session()
    s.run(FOAM + "oscillate 0.01 1e6 cycles 3\nmoduli")
    r = last(s, "oscillate")
    assert r["steps"] == 60
    assert len(s.recorder) >= 20 * 3
    t = s.series_by_kind["oscillate"]["t"]
    period = 2 * math.pi / 1e6
    assert float(np.max(np.diff(t))) <= period / 20 * (1 + 1e-9)
    m = last(s, "moduli")
    # a passive material has G'' >= 0: measured 5.1e-5 (G' 0.88); the issue's 2-row run
    # gave G'' = -9.4. The tolerance: the sampling error at 20 a cycle, 3.6e-4 of |G*|
    # (docs/analysis.md), below which a negative G'' could be noise
    assert m["G2"] > -3.6e-4 * math.hypot(m["G1"], m["G2"])
    assert m["G1"] == pytest.approx(m["G1_fit"], rel=1e-9)


def test_the_issues_20_cycles_at_omega_1e4_give_a_positive_loss_modulus():
    # the issue: `oscillate 0.01 1e4 cycles 20` recorded 14 rows and gave G'' = -0.083. Now
    # 20 steps and rows a cycle: 400 steps, 401 rows; G'' measured 4.2e-3 (G' 0.835), and
    # the sampling error at 20 a cycle is 3.6e-4 of |G*|, so G'' is positive beyond it
    s = session()
    s.run(FOAM + "oscillate 0.01 1e4 cycles 20\nmoduli")
    assert last(s, "oscillate")["steps"] == 400
    assert len(s.recorder) == 401
    m = last(s, "moduli")
    assert m["G2"] > 3.6e-4 * math.hypot(m["G1"], m["G2"])


def test_forward_euler_records_20_rows_a_cycle_too():
    # explicit: dt auto capped at period / 20 = 3.14e-5 at omega 1e4 (its limits allow
    # 7e-5) and a row every step: 60 steps and 61 rows for 3 cycles
    s = session()
    s.run(FOAM + "set integrator explicit\noscillate 0.01 1e4 cycles 3")
    r = last(s, "oscillate")
    assert r["steps"] == 60
    assert r["dt"] == pytest.approx(2 * math.pi / 1e4 / 20, rel=1e-12)
    assert len(s.recorder) == 61


def test_a_set_dt_longer_than_the_cycle_allows_is_refused():
    # a set dt is honoured or refused: 1e-3 against period / 20 = 3.1e-5 at omega 1e4, for
    # both integrators, before anything runs
    for integrator in ("rkc", "explicit"):
        s = session()
        s.run(FOAM + f"set integrator {integrator}\nset dt 1e-3")
        t = float(s.foam.time)
        err = error_of(s, "oscillate 0.01 1e4 cycles 3")
        assert "dt = 0.001 is longer than the oscillation's period" in err.message
        assert "steps_per_cycle = 3.14e-05" in err.message
        assert "set dt auto" in err.hint
        assert s.foam.time == t, "nothing ran"
        assert "s.froth:1:1" in str(err) and "^" in str(err)


def test_froth_check_refuses_the_set_dt_against_the_cycle(tmp_path):
    # the same refusal from `froth check`, on the literal values, before running
    script = tmp_path / "osc.froth"
    script.write_text(FOAM + "set dt 1e-3\noscillate 0.01 1e4 cycles 3\n")
    with pytest.raises(FrothError) as info:
        session().open(str(script), commands="check")
    assert "is longer than the oscillation's period" in info.value.message
    assert (info.value.loc.line, info.value.loc.column) == (3, 1)
    # a dt computed at run time is left to run time (dt auto is what refuses least)
    script.write_text(FOAM + "d = 1e-3\nset dt 2*d\noscillate 0.01 1e4 cycles 3\n")
    assert session().open(str(script), commands="check").kind == "script"


def test_moduli_refuses_two_samples_a_cycle_naming_the_fix():
    # `set steps_per_cycle 2`: 2 steps and 2 rows a cycle, what the issue's runs recorded;
    # moduli needs 16 (docs/analysis.md) and says how many there are and what to change
    s = session()
    s.run(FOAM + "set steps_per_cycle 2\noscillate 0.01 1e6 cycles 3")
    assert len(s.recorder) == 7  # 2 a cycle and the end row
    err = error_of(s, "moduli")
    assert "the record has 2 samples a cycle" in err.message
    assert "needs at least 16" in err.message
    assert "steps_per_cycle" in err.hint
    assert "s.froth:1:1" in str(err)


def test_moduli_refuses_sparse_data_through_the_api():
    # the contract function: a clean sinusoid at 8 samples a cycle is refused with
    # froth's error; at 16 it is accepted and within the measured 7e-4 of |G*| (at a
    # random phase; here aligned, so the trapezoid is exact to rounding)
    w, eps0 = 2.0, 0.01
    period = 2 * math.pi / w
    for n, ok in ((8, False), (16, True)):
        t = np.arange(0, 3 * n + 1) * period / n
        sigma = eps0 * (1.0 * np.sin(w * t) + 0.1 * np.cos(w * t))
        if ok:
            g1, g2 = analysis.moduli(t, sigma, eps0, w)
            assert (g1, g2) == pytest.approx((1.0, 0.1), abs=1e-12)
        else:
            with pytest.raises(FrothError, match="8 samples a cycle"):
                analysis.moduli(t, sigma, eps0, w)
            with pytest.raises(FrothError, match="8 samples a cycle"):
                analysis.moduli_fit(t, sigma, eps0, w)


def test_the_first_harmonic_error_against_samples_a_cycle():
    # the measurement behind MIN_SAMPLES_PER_CYCLE (docs/analysis.md): worst of 20 random
    # phases, G' = 1, G'' = 0.1; the error falls as ~0.14 / n^2 of |G*|. The bounds are the
    # measured numbers with 20% room (the phases are seeded, so they are the same each run)
    rng = np.random.default_rng(1)
    w, eps0 = 1.0, 0.01
    period = 2 * math.pi / w
    gstar = math.hypot(1.0, 0.1)

    def worst(n):
        out = 0.0
        for off in rng.uniform(0, period / n, 20):
            t = np.arange(0, 3 * n + 1) * period / n + off
            t = np.concatenate([[0.0], t[t < 3 * period], [3 * period]])
            s = eps0 * (np.sin(w * t) + 0.1 * np.cos(w * t))
            g1, g2 = analysis.moduli(t, s, eps0, w)
            out = max(out, abs(g1 - 1.0) / gstar, abs(g2 - 0.1) / gstar)
        return out

    assert worst(16) < 1.2 * 7.0e-4  # within the default accuracy 1e-3
    assert worst(20) < 1.2 * 3.6e-4


@pytest.mark.integration
def test_froth_run_warns_of_a_set_dt_on_stderr_and_exits_0(tmp_path):
    # what the CLI user sees: the warning once on stderr, the results on stdout, exit 0
    script = tmp_path / "dt.froth"
    script.write_text(FOAM + "set dt 1000\nrelax 0.1\nshear 0.3 rate 1\n")
    p = subprocess.run(
        [sys.executable, "-m", "froth", "run", str(script)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    assert p.stderr.count("warning: dt = 1000 is set under rkc") == 1
    assert "Traceback" not in p.stderr
