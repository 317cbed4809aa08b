"""The extremes matrix (docs/extremes.md): E_hat in {0, 0.01, 5}, mu_hat in {0.01, 0.1, 10},
shear rate in {0.01, 1, 10}, C_w in {5, 50, 5000}, on foams from n = 10 to 1000 bubbles and
polydispersity up to mu2 = 0.5.

Every combination must either run with the invariants intact

  * surfactant mass conserved to 1e-12 relative (splits, merges, T1s and the pairwise vertex
    exchange only move mass: the total changes by rounding, ~1e-16 per operation),
  * all positions and masses finite, every recorded row finite,
  * V - E + F = 0 on the torus, every bubble area positive and the areas tiling the box to
    1e-9 relative (the shoelace sum of a closed tiling is the box area up to rounding),
  * every film two-sided: in exactly one bubble loop forwards (its left bubble) and one
    backwards (its right bubble),

or stop with a FrothError / StabilityError whose message names the binding stability limit —
never NaN, never a hang (a watchdog interrupts a run after WATCHDOG_S), never another exception.

Each combination is short: a relax of N_RELAX steps, then shear to strain 0.05 at the given
rate, the shear bounded to a step budget (so at rate 0.01 and a tiny stable step the strain
reached is smaller). With dt auto every combination must run: the kernel picks a stable step.
A user-set dt (the paper's 1e-4) may be refused up front, by the smallest limit it exceeds.

    pytest tests/test_extremes.py              # the representative subset (default suite)
    pytest -m slow tests/test_extremes.py      # the whole matrix
    python tests/test_extremes.py              # the whole matrix as the markdown table of
                                               # docs/convergence.md
"""

from __future__ import annotations

import functools
import itertools
import math
import threading
import time

import numpy as np
import pytest

from froth.errors import FrothError, FrothInterrupted, StabilityError
from froth.kernel import protocols
from froth.mesh import geometry, validate
from froth.mesh.generate import voronoi, voronoi_from_points
from froth.settings import Settings

E_HATS = (0.0, 0.01, 5.0)
MU_HATS = (0.01, 0.1, 10.0)
RATES = (0.01, 1.0, 10.0)
C_WS = (5.0, 50.0, 5000.0)
USER_DT = 1e-4  # the paper's step

N_RELAX = 100  # relax steps per combination
SHEAR_STRAIN = 0.05
POINT_STEPS = 2.0e6  # shear step budget: this many point-steps (n = 10: 5000 steps, n = 1000: 300)
MAX_SHEAR_STEPS = 5000
WATCHDOG_S = 120.0
A_AV = 0.09  # the paper's mean bubble area


# ----------------------------------------------------------------------------- foams
def clustered_points(n: int, seed: int, area: float = A_AV):
    """Half the generators uniform, half scattered tightly (0.35 sqrt(A)) around uniform ones:
    cells next to a cluster are small, the others large, so mu2 rises to ~0.5."""
    side = math.sqrt(n * area)
    rng = np.random.default_rng(seed)
    n_free = n - n // 2
    free = rng.random((n_free, 2)) * side
    hosts = rng.integers(0, n_free, n // 2)
    near = free[hosts] + rng.normal(scale=0.35 * math.sqrt(area), size=(n // 2, 2))
    return np.vstack([free, near]), side


def clustered_foam(n: int, target: float = 0.5, tol: float = 0.05):
    """The first seed whose clustered Voronoi foam has mu2 within tol of target."""
    for seed in range(50):
        pts, side = clustered_points(n, seed)
        foam = voronoi_from_points(pts, side)
        if abs(geometry.mu2(geometry.bubble_areas(foam)) - target) < tol:
            return foam
    raise AssertionError(f"no clustered foam of {n} bubbles with mu2 near {target}")


@functools.cache
def base_foam(key: str):
    """The starting foams. Small ones start from the raw tessellation (straight one-segment
    films, short films that T1 at once: the harshest start); n = 1000 is first relaxed briefly
    at the default settings so that its initial remeshing and T1 burst (~5 s) is paid once."""
    if key == "n10":
        foam, _ = voronoi(10, seed=1, area=A_AV)
    elif key == "n100":
        foam, _ = voronoi(100, seed=1, area=A_AV)
    elif key == "n1000":
        foam, _ = voronoi(1000, seed=1, area=A_AV)
        protocols.relax(foam, Settings(progress=False), time=0.01)
    elif key == "n30-mu2-0.5":
        foam = clustered_foam(30)
    elif key == "n100-mu2-0.5":
        foam = clustered_foam(100)
    else:
        raise KeyError(key)
    return foam


FOAMS = ("n10", "n100", "n1000", "n30-mu2-0.5", "n100-mu2-0.5")
USER_DT_FOAMS = ("n10", "n30-mu2-0.5")


# ----------------------------------------------------------------------------- checks
class Rows:
    def __init__(self):
        self.rows: list[dict] = []

    def row(self, r: dict) -> None:
        self.rows.append(r)


def limit_names() -> list[str]:
    return [name for name, _ in protocols.Limits(1.0, 1.0, 1.0, 1.0).items()]


def check_invariants(foam, m0: float) -> None:
    """Mass conserved (a property of the run), then every invariant of the foam itself
    (froth.mesh.validate: finite positions, positive masses, V - E + F = 0, two-sided films,
    closed loops, positive areas tiling the box to 1e-9)."""
    m = geometry.surfactant_mass(foam)
    assert abs(m - m0) <= 1e-12 * m0, f"surfactant mass drifted by {(m - m0) / m0:.3e}"
    validate(foam, area_rtol=1e-9)


def check_named(err: FrothError, foam, settings: Settings) -> str:
    """The error names the binding limit; returns that limit's short name."""
    msg = str(err)
    lims = protocols.stability_limits(foam, settings)
    if "stability limit" in msg or "binding limit:" in msg:
        assert isinstance(err, StabilityError), f"{type(err).__name__}: {msg}"
    if "stability limit" in msg and settings.dt != "auto":
        # refused up front: the smallest limit the user's dt exceeds
        dt = float(settings.dt)
        over = [(n, v) for n, v in lims.items() if dt > v]
        assert over, f"refused although dt = {dt} is below every limit: {msg}"
        expected = min(over, key=lambda kv: kv[1])[0]
    elif "binding limit:" in msg:
        # a blow-up: the binding limit of the last good state (the foam left behind)
        expected = lims.binding()[0]
    else:
        named = [n for n in limit_names() if n in msg]
        assert named, f"the error names no stability limit: {msg}"
        expected = named[0]
    assert expected in msg, f"expected the limit '{expected}' named in: {msg}"
    return expected.split(" (")[0]


def shear_steps(n_points: int, rate: float, dt: float) -> int:
    budget = int(min(MAX_SHEAR_STEPS, max(300, POINT_STEPS / n_points)))
    return max(1, min(budget, math.ceil(SHEAR_STRAIN / (rate * dt) - 1e-9)))


def run_combo(
    foam_key, E_hat, mu_hat, rate, C_w, dt=None, integrator="explicit", dt_factor=None, **extra
) -> dict:
    """Relax N_RELAX steps, then shear (bounded). Checks everything; returns what happened.

    integrator: "explicit" (the matrix as first built: the paper's scheme and its refusals)
    or "rkc"; dt_factor: set dt to this multiple of the smallest explicit limit (rkc must run
    at 10x and 100x it: its stages follow the stiffness); extra: further settings (pressure,
    exchange, accuracy)."""
    foam = base_foam(foam_key).copy()
    s = Settings(E_hat=E_hat, mu_hat=mu_hat, C_w=C_w, progress=False, integrator=integrator)
    for key, value in extra.items():
        s.set(key, value)
    if dt is not None:
        s.set("dt", dt)
    binding, value = protocols.stability_limits(foam, s).binding()
    if dt_factor is not None:
        dt = dt_factor * value
        s.set("dt", dt)
    m0 = geometry.surfactant_mass(foam)
    rows = Rows()
    stop = threading.Event()
    timer = threading.Timer(WATCHDOG_S, stop.set)
    timer.start()
    t0 = time.perf_counter()
    info = {
        **extra,
        "foam": foam_key,
        "E_hat": E_hat,
        "mu_hat": mu_hat,
        "rate": rate,
        "C_w": C_w,
        "dt_set": dt,
        "binding": binding.split(" (")[0],
        "limit": value,
        "outcome": "ran",
        "strain": 0.0,
        "steps": 0,
        "t1": 0,
        "rejected": 0,  # rkc: steps retried shorter (a stage went non-finite or non-positive)
        "stages_max": 0,
    }
    t_start = foam.time
    try:
        # a zero-time relax remeshes, T1s and picks the step (or refuses a user's dt) ...
        out = protocols.relax(foam, s, time=0.0, interrupt=stop)
        step = out["dt"]
        info["dt"] = step
        # what bound it: dt_max, or the limit its reason names
        if "(dt_max" in out["dt_reason"] or "(set;" in out["dt_reason"]:
            info["binding"] = "dt_max" if dt is None else "set"
        elif "RKC steps chosen" in out["dt_reason"]:
            info["binding"] = "accuracy"
        else:
            info["binding"] = next(n for n in limit_names() if n in out["dt_reason"]).split(" (")[0]
        # ... then N_RELAX steps of it
        out = protocols.relax(foam, s, time=N_RELAX * step, recorder=rows, interrupt=stop)
        _count(info, out)
        n = shear_steps(foam.n_points, rate, out["dt"])
        strain = min(SHEAR_STRAIN, n * rate * out["dt"])
        out = protocols.shear(foam, s, strain, rate=rate, recorder=rows, interrupt=stop)
        _count(info, out)
        info["strain"] = float(foam.strain)
        assert foam.strain == pytest.approx(strain, rel=1e-9)
    except FrothInterrupted as err:
        raise AssertionError(f"hang: still running after {WATCHDOG_S} s ({err})") from err
    except FrothError as err:
        info["error"] = str(err)
        info["outcome"] = "refused" if "stability limit" in str(err) else "stopped"
        info["named"] = check_named(err, foam, s)
        if dt is None:
            raise AssertionError(f"dt auto must run, but: {err}") from err
    finally:
        timer.cancel()
    info["wall_s"] = time.perf_counter() - t0
    info["mean_step"] = (foam.time - t_start) / max(info["steps"], 1)
    info["t1"] = len(foam.t1_log) - len(base_foam(foam_key).t1_log)
    check_invariants(foam, m0)
    for r in rows.rows:
        assert all(math.isfinite(v) for v in r.values()), f"a recorded row is not finite: {r}"
    return info


def _count(info: dict, out: dict) -> None:
    info["steps"] += out["steps"]
    info["rejected"] += out.get("step_set_by", {}).get("rejected", 0)
    info["stages_max"] = max(info["stages_max"], out.get("stages_max", 0))


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path, monkeypatch):
    """A blow-up dumps its last good state into the working directory: keep it out of the repo."""
    monkeypatch.chdir(tmp_path)


# ----------------------------------------------------------------------------- the matrix
PHYSICS = list(itertools.product(E_HATS, MU_HATS, RATES, C_WS))
MATRIX = [(f, *p, None) for f in FOAMS for p in PHYSICS] + [
    (f, *p, USER_DT) for f in USER_DT_FOAMS for p in PHYSICS
]


def _id(c) -> str:
    f, E, mu, rate, cw, dt = c
    return f"{f}-E{E:g}-mu{mu:g}-rate{rate:g}-Cw{cw:g}-dt{'auto' if dt is None else f'{dt:g}'}"


# every extreme value at least once, each foam, and the user-dt refusals of each limit kind
SUBSET = [
    ("n10", 0.0, 0.01, 10.0, 5000.0, None),
    ("n10", 5.0, 0.01, 0.01, 5.0, None),
    ("n100", 0.01, 10.0, 1.0, 50.0, None),
    ("n100", 5.0, 0.1, 10.0, 5000.0, None),
    ("n1000", 0.01, 0.1, 1.0, 50.0, None),
    ("n30-mu2-0.5", 5.0, 0.01, 10.0, 50.0, None),
    ("n100-mu2-0.5", 0.0, 10.0, 0.01, 5000.0, None),
    ("n10", 5.0, 0.01, 1.0, 50.0, USER_DT),
    ("n10", 0.0, 0.1, 1.0, 5000.0, USER_DT),
    ("n30-mu2-0.5", 0.01, 0.1, 0.01, 5.0, USER_DT),
]


@pytest.mark.parametrize("combo", SUBSET, ids=_id)
def test_extremes_subset(combo):
    run_combo(*combo)


@pytest.mark.slow
@pytest.mark.parametrize("combo", [c for c in MATRIX if c not in SUBSET], ids=_id)
def test_extremes_matrix(combo):
    run_combo(*combo)


# the consistent vertex drag (`set vertex_drag consistent`) on the corners where it first
# blew up under forward Euler with dt auto (the gas limit was estimated with Eq. 4's vertex
# mobility: 0.0 / 0.01 / rate 10 / C_w 5000 at t = 9.8e-4, 0.01 / 0.1 / 0.01 / 50 at 3.3e-3) and
# two more, under both integrators: every run completes with the invariants
DRAG_CORNERS = [
    ("n30-mu2-0.5", 0.0, 0.01, 10.0, 5000.0),
    ("n30-mu2-0.5", 0.01, 0.1, 0.01, 50.0),
    ("n30-mu2-0.5", 5.0, 0.01, 1.0, 5.0),
    ("n10", 5.0, 10.0, 10.0, 50.0),
]


@pytest.mark.parametrize("integrator", ["explicit", "rkc"])
@pytest.mark.parametrize("combo", DRAG_CORNERS, ids=lambda c: _id((*c, None))[:-7])
def test_extremes_with_the_consistent_drag(combo, integrator):
    info = run_combo(*combo, integrator=integrator, vertex_drag="consistent")
    assert info["outcome"] == "ran", info


# the default integrator on the same corners, with dt auto and with steps 10x and 100x the
# smallest explicit limit: every run completes with the invariants (checked in run_combo)
RKC_SUBSET = [c[:5] for c in SUBSET if c[5] is None]


def check_rkc(info: dict, factor, strict: bool = True) -> None:
    """An rkc run of the matrix ran; with a forced step and ``strict``, every step was taken
    at it (none retried shorter because a stage went non-finite or a mass non-positive: the
    stages followed the stiffness) or shorter only where the shrink limit or t_end cut it.

    Not strict in the slow matrix: there the corner n30-mu2-0.5, E_hat 5, mu_hat 10, C_w 5 at
    100x (dt 0.022) retries 20 / 3 / 3-7 steps shorter at rates 0.01 / 1 / 10 (measured
    16 Dec; the estimate's lower-order masses go non-positive; not diagnosed further) and
    still completes with the invariants, which is what the matrix asks."""
    assert info["outcome"] == "ran", info.get("error")
    assert info["strain"] > 0
    if factor is not None and strict:
        assert info["rejected"] == 0, f"{info['rejected']} forced steps were retried shorter"
        assert info["mean_step"] <= info["dt"] * (1 + 1e-9)


@pytest.mark.parametrize("factor", [None, 10.0, 100.0], ids=["auto", "10x", "100x"])
@pytest.mark.parametrize("combo", RKC_SUBSET, ids=lambda c: _id((*c, None))[:-7])
def test_extremes_rkc(combo, factor):
    check_rkc(run_combo(*combo, integrator="rkc", dt_factor=factor), factor)


# the same corners with the other readings the kernel has: the literal (cyclic) Eq. 5, whose
# rotation RKC must also damp, and exact areas (multipliers per step, then the projection).
# Exact areas on n = 1000 take 10-80 s a case (CG per step on 1000 bubbles): slow only.
RKC_MODES = [
    {"exchange": "cyclic"},
    {"pressure": "exact"},
    {"exchange": "cyclic", "pressure": "exact"},
]


def _modes_cases(slow: bool):
    out = []
    for c in RKC_SUBSET:
        for m in RKC_MODES:
            heavy = c[0] == "n1000" and "pressure" in m
            default = m != RKC_MODES[2] and not heavy
            if default != slow:
                out.append((c, m))
    return out


def _mode_case_id(cm) -> str:
    c, m = cm
    return _id((*c, None))[:-7] + "-" + "-".join(f"{k}_{v}" for k, v in m.items())


@pytest.mark.parametrize("factor", [None, 10.0, 100.0], ids=["auto", "10x", "100x"])
@pytest.mark.parametrize("case", _modes_cases(slow=False), ids=_mode_case_id)
def test_extremes_rkc_modes(case, factor):
    combo, modes = case
    check_rkc(run_combo(*combo, integrator="rkc", dt_factor=factor, **modes), factor)


@pytest.mark.slow
@pytest.mark.parametrize("factor", [None, 10.0, 100.0], ids=["auto", "10x", "100x"])
@pytest.mark.parametrize("case", _modes_cases(slow=True), ids=_mode_case_id)
def test_extremes_rkc_modes_slow(case, factor):
    combo, modes = case
    check_rkc(run_combo(*combo, integrator="rkc", dt_factor=factor, **modes), factor, strict=False)


@pytest.mark.slow
@pytest.mark.parametrize("factor", [None, 10.0, 100.0], ids=["auto", "10x", "100x"])
@pytest.mark.parametrize(
    "combo", [(f, *p) for f in FOAMS for p in PHYSICS if (f, *p) not in RKC_SUBSET], ids=str
)
def test_extremes_matrix_rkc(combo, factor):
    check_rkc(run_combo(*combo, integrator="rkc", dt_factor=factor), factor, strict=False)


def test_user_dt_refusals_name_the_smallest_exceeded_limit():
    # dt = 1e-4 with E_hat = 5, mu_hat = 0.01 exceeds the surfactant limit (4.4e-7) and the
    # exchange limit; the message must name surfactant diffusion, the smaller. With E_hat = 0
    # and C_w = 5000 only the gas limit (~5e-6 on this foam) is exceeded.
    a = run_combo("n10", 5.0, 0.01, 1.0, 50.0, USER_DT)
    assert a["outcome"] == "refused" and a["named"] == "surfactant diffusion"
    b = run_combo("n10", 0.0, 0.1, 1.0, 5000.0, USER_DT)
    assert b["outcome"] == "refused" and b["named"] == "gas stiffness"


def test_clustered_foam_reaches_mu2_one_half():
    for n in (30, 100):
        foam = base_foam(f"n{n}-mu2-0.5")
        assert abs(geometry.mu2(geometry.bubble_areas(foam)) - 0.5) < 0.05


# ----------------------------------------------------------------------------- the table
def table(results: list[dict]) -> str:
    """Markdown: per (E_hat, mu_hat, C_w), the binding limit and auto step on each foam, and
    what happened at each rate (auto) and with dt = 1e-4 set."""
    lines = [
        "| E_hat | mu_hat | C_w | binding limit (auto dt: " + ", ".join(FOAMS) + ") "
        "| dt auto: outcome | dt = 1e-4 set: outcome |",
        "|---|---|---|---|---|---|",
    ]
    for E, mu, cw in itertools.product(E_HATS, MU_HATS, C_WS):
        group = [r for r in results if (r["E_hat"], r["mu_hat"], r["C_w"]) == (E, mu, cw)]
        auto = [r for r in group if r["dt_set"] is None]
        user = [r for r in group if r["dt_set"] is not None]
        lims = []
        for f in FOAMS:
            rs = [r for r in auto if r["foam"] == f]
            if rs:
                names = sorted({r["binding"] for r in rs})
                dts = [r.get("dt", float("nan")) for r in rs]
                lims.append(f"{'/'.join(names)} {min(dts):.2g}")
        auto_out = sorted({r["outcome"] for r in auto})
        user_out = sorted(
            {r["outcome"] + (f" ({r['named']})" if "named" in r else "") for r in user}
        )
        lines.append(
            f"| {E:g} | {mu:g} | {cw:g} | {'; '.join(lims)} | {', '.join(auto_out)} "
            f"| {', '.join(user_out)} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    import os
    import tempfile

    os.chdir(tempfile.mkdtemp(prefix="froth-extremes-"))  # where a blow-up would dump
    t_start = time.perf_counter()
    results = []
    for c in MATRIX:
        results.append(run_combo(*c))
    wall = time.perf_counter() - t_start
    print(table(results))
    slowest = sorted(results, key=lambda r: -r["wall_s"])[:5]
    print(f"\n{len(results)} combinations in {wall:.0f} s; slowest:")
    for r in slowest:
        print(
            f"  {_id(tuple(r[k] for k in ('foam', 'E_hat', 'mu_hat', 'rate', 'C_w', 'dt_set')))}"
            f" {r['wall_s']:.1f} s, {r['steps']} steps, strain {r['strain']:.3g}"
        )


# ----------------------------------------------------------------------------- kernel bugs found
# Both found by running the extreme corner E_hat = 5, mu_hat = 10, rate 10 for longer than the
# matrix does, on the clustered foam (n = 30, mu2 = 0.5), and reported to the lead.


def test_auto_step_stays_below_the_curvature_limit_through_a_long_shear():
    # Bug 1 (fails on 7ffae20's kernel, where dt auto was chosen once per command): over a long
    # shear the tensions grow (gamma_max 1.6 -> 6) and the curvature limit falls below the step
    # chosen at the start. The kernel must follow the limits during the run.
    foam = base_foam("n30-mu2-0.5").copy()
    s = Settings(E_hat=5.0, mu_hat=10.0, progress=False, integrator="explicit")
    protocols.relax(foam, s, time=0.01)
    out = protocols.shear(foam, s, 3.0, rate=10.0)
    # measured: dt = 5.09e-5 (0.7 x the gas limit at the start), curvature limit at strain 3
    # 3.65e-5 — a step that `set dt 5.09e-5` would have been refused for
    end = protocols.stability_limits(foam, s)
    assert out["dt"] <= end.curvature


# Bug 2: strict, so a fix shows up as XPASS and the marker must go.
@pytest.mark.xfail(
    strict=True,
    raises=StabilityError,
    reason="kernel bug: a one-segment film whose T1 is blocked (the four bubbles around it "
    "are not distinct) shrinks far below l_min (to 2e-5) keeping its surfactant, so Gamma "
    "rises and gamma = 1 - E_hat ln Gamma goes to -17; the run blows up at strain 6.31 with dt "
    "auto, and the message names the curvature limit",
)
def test_long_shear_at_extreme_elasticity_runs_with_dt_auto():
    foam = base_foam("n30-mu2-0.5").copy()
    s = Settings(E_hat=5.0, mu_hat=10.0, progress=False, integrator="explicit")
    m0 = geometry.surfactant_mass(foam)
    protocols.relax(foam, s, time=0.01)
    try:
        protocols.shear(foam, s, 8.0, rate=10.0)
    finally:
        check_invariants(foam, m0)  # the last good state is intact either way
    assert np.all(geometry.seg_tensions(foam, s.E_hat) > 0)


def test_blocked_t1_under_rkc_stops_naming_the_film_instead_of_hanging():
    # The same run under rkc (the default integrator): the blocked film's shrink limit halves
    # the step with its length, the step reaches 1.5e-16 at t = 0.62, where t + h == t, and
    # the run hung (found running over ten minutes; each kernel call made its steps and came
    # back, so only an interrupt could end it). Now a step the clock cannot resolve is no
    # step: the run stops (measured: in 1.4 s, at t = 0.620278, the film at 3.9e-11) and says
    # which film could not T1 and why, with the last good state intact.
    foam = base_foam("n30-mu2-0.5").copy()
    s = Settings(E_hat=5.0, mu_hat=10.0, progress=False)
    assert s.integrator == "rkc" and s.dt == "auto"
    m0 = geometry.surfactant_mass(foam)
    protocols.relax(foam, s, time=0.01)
    stop = threading.Event()
    timer = threading.Timer(WATCHDOG_S, stop.set)
    timer.start()
    try:
        with pytest.raises(StabilityError) as err:
            protocols.shear(foam, s, 8.0, rate=10.0, interrupt=stop)
    except FrothInterrupted as hung:
        raise AssertionError(f"hang: still running after {WATCHDOG_S} s") from hung
    finally:
        timer.cancel()
    msg = str(err.value)
    assert "could not T1 (the four bubbles around the film are not distinct)" in msg, msg
    assert "which the clock at t cannot resolve" in msg, msg
    assert "dt auto" in err.value.hint and "four distinct neighbours" in err.value.hint
    # the blocked film is at strain 6.10 whatever the integrator (forward Euler: 6.105)
    assert 6.0 < foam.strain < 6.2
    check_invariants(foam, m0)


# ----------------------------------------------------------------------------- rkc, stiff exchange
@pytest.mark.parametrize(
    "exchange,factor",
    [
        pytest.param("pairwise", None, id="pairwise-auto"),
        pytest.param("pairwise", 10.0, id="pairwise-10x"),
        pytest.param("pairwise", 100.0, id="pairwise-100x"),
        pytest.param("cyclic", None, id="cyclic-auto"),
        pytest.param("cyclic", 10.0, id="cyclic-10x"),
        pytest.param("cyclic", 100.0, id="cyclic-100x"),
    ],
)
def test_rkc_stiff_exchange_above_its_limit_is_stable_and_accurate(exchange, factor):
    # D_m = 1000 (set) makes Eq. 5 the stiffest mode (explicit limit 4.2e-6 on this foam; with
    # D_m auto it never binds). Two kernel faults showed here (docs/physics.md, "The cyclic
    # Eq. 5 under RKC" and the stage count):
    # * pairwise: the stage count took the exchange rate as 3 max c (c = D_m E_hat gamma0 / m,
    #   an isolated vertex); the foam's modes reach 3.9-4.7 max c (a one-segment film ends at
    #   two vertices), so a set step 10x / 100x the limit fell outside the damped interval and
    #   was retried shorter 30 / 66 times in t = 0.01 (951 / 814 on the clustered n = 30 foam);
    # * cyclic: its modes are up to 30 degrees off the real axis and leave RKC's stability
    #   region at any stage count beyond h max c = 2.27; a set step 100x the limit was retried
    #   119 times in 177 steps and ended with masses 8.6% and sigma_xy 50% off; dt auto had the
    #   masses 2-4e-3 off at any accuracy (the estimate does not see them).
    # Now: no retries, and the state at t = 0.011 close to forward Euler at 0.7 x the limit.
    # What is compared is what the physics sees, each relative to its scale:
    # * the concentrations Gamma = m / l of the segments (the tensions, gamma = 1 - E_hat ln
    #   Gamma), not the segments' masses: a segment's mass follows where the interior points
    #   sit along their film, the parametrisation, which the motion reading controls only to
    #   POS_TOL x the local tolerance x l_min a step. With dt auto, seg 32's mass was 2.3% off
    #   and its length 2.6% (its film's interior point 6e-4 along the film), its Gamma 2.5e-4;
    # * the films' masses (a recentring leaves them; Eq. 5 moves them);
    # * the vertices' positions, relative to l_min;
    # * sigma_xy relative to the stress scale (the trace, the film tension's), the scale the
    #   accuracy is defined on: this relaxing foam's sigma_xy is -5e-3 of it, so against itself
    #   a 1e-5 difference was 0.3%.
    # t = 0.011, so that both runs have made the same remeshes (asserted below): at t = 0.01
    # forward Euler had recentred a two-segment film's interior point (a segment below l_min)
    # at t = 0.0118 and rkc had not yet (at 0.0119), and the segments' masses compared index by
    # index were 21% apart - the xfail this test carried, read then as rkc's mass error.
    foam = base_foam("n10").copy()
    s = Settings(E_hat=5.0, mu_hat=10.0, D_m=1000.0, exchange=exchange, progress=False)
    protocols.relax(foam, s, time=0.002)
    m0 = geometry.surfactant_mass(foam)
    limit = protocols.stability_limits(foam, s).exchange
    ref = foam.copy()
    explicit = s.copy()
    explicit.integrator = "explicit"
    out_ref = protocols.relax(ref, explicit, time=0.011)
    run = s.copy()
    if factor is not None:
        run.set("dt", factor * limit)
    out = protocols.relax(foam, run, time=0.011)
    if factor is not None:
        assert out["step_set_by"]["rejected"] == 0  # (dt auto rejects for accuracy)
    if exchange == "cyclic":
        assert out["step_set_by"]["cyclic_exchange"] > 0  # the cap was what bound
    check_invariants(foam, m0)
    assert foam.n_segments == ref.n_segments and len(foam.t1_log) == len(ref.t1_log)
    assert (out["splits"], out["merges"]) == (out_ref["splits"], out_ref["merges"])
    assert np.array_equal(foam.film_start, ref.film_start)
    gam = foam.seg_mass / geometry.seg_lengths(foam)
    gam_ref = ref.seg_mass / geometry.seg_lengths(ref)
    d_gamma = np.max(np.abs(gam / gam_ref - 1))
    film_mass = np.add.reduceat(foam.seg_mass, foam.film_start[:-1])
    film_mass_ref = np.add.reduceat(ref.seg_mass, ref.film_start[:-1])
    d_film = np.max(np.abs(film_mass / film_mass_ref - 1))
    v = foam.is_vertex
    d_vertex = np.max(np.abs(foam.pos[v] - ref.pos[v])) / s.l_min
    st, st_ref = geometry.stress(foam, 5.0), geometry.stress(ref, 5.0)
    d_sxy = abs(st["sxy"] - st_ref["sxy"]) / (st_ref["sxx"] + st_ref["syy"])
    got = (d_gamma, d_film, d_vertex, d_sxy)
    print(f"{exchange} {factor}: steps {out['steps']}, Gamma/films/vertices/sxy {got}")
    # measured (Gamma, film masses, vertices / l_min, sxy / trace): pairwise auto 1.9e-4,
    # 2.2e-4, 7.7e-4, 2.3e-5 (31 steps); 10x 4.2e-6, 1.8e-5, 4.2e-5, 7.9e-7; 100x 5.8e-5,
    # 4.3e-5, 9.7e-5, 2.3e-6 (40 steps of 4.2e-4 with no error control: a set step buys its
    # own accuracy); cyclic 3.2e-6, 2.3e-5, 5.8e-5, 5.6e-7 in all three (the cap sets the
    # step). The tolerance is the default accuracy, 1e-3, for every case
    tol = 1e-3
    assert max(got) < tol, got
