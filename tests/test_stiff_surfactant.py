"""The default integrator where the surfactant is stiff: never worse than forward Euler.

At a large Gibbs elasticity the films shrink until their surfactant is compressed to
Gamma = exp(1 / E_hat) and Eq. 6's tension vanishes (E_hat = 100: Gamma = 1.01005, gamma ~ 1e-10
at t = 0.08 on the 16-bubble foam below). RKC measured its stress error against the film
stress's trace, which vanished with the tensions, so the tolerance went to zero and the step
fell below what the clock resolves ("the run became unstable at t = 0.0797"); forward Euler,
with no error control, went on. The stress reading's scale is now floored at half the trace
the films would carry at their equilibrium tensions (``control.TRACE_FLOOR``, docs/physics.md).

Each case runs the same script under both integrators through the interpreter `froth run`
uses, with default settings but the one named.
"""

from __future__ import annotations

import pytest

from froth.mesh import geometry

SCRIPT = "voronoi 16 seed 1\nset E_hat {E}\nset integrator {integrator}\nrelax 0.1\nstress\n"


def _run(quiet, E: float, integrator: str):
    q = quiet()
    results = q.run(SCRIPT.format(E=E, integrator=integrator))
    relax = next(r for r in results if r["command"] == "relax")
    stress = next(r for r in results if r["command"] == "stress")
    return q.session, relax, stress


@pytest.mark.parametrize(
    "E", [30.0, 100.0, pytest.param(1000.0, marks=pytest.mark.slow)], ids=lambda e: f"E{e:g}"
)
def test_rkc_finishes_where_forward_euler_does_at_large_elasticity(quiet, E):
    rkc, r_relax, r_stress = _run(quiet, E, "rkc")
    fe, e_relax, e_stress = _run(quiet, E, "explicit")
    assert r_relax["time"] == pytest.approx(0.1, abs=1e-12)
    # no more than forward Euler's cost: an evaluation of the right-hand side is what one
    # explicit step costs (measured: 2,470 / 19,437 at E_hat 30, 3,078 / 64,788 at 100,
    # 18,899 / 647,879 at 1000)
    assert r_relax["evaluations"] < e_relax["steps"]
    # the same stress within what accuracy promises: the default 1e-3 of the stress scale the
    # error control now uses, at least half the equilibrium-tension trace, ~0.5 in these
    # normalised units (the honeycomb-like foam's sxx at gamma = 1 is ~1.0). Measured: 1e-5 at
    # E_hat 30, 5e-8 at 100 (both stresses ~0 there: the tensions have collapsed)
    for key in ("sxx", "syy", "sxy"):
        assert abs(r_stress[key] - e_stress[key]) < 1e-3 * 0.5, key
    # the invariants the run must keep: surfactant (splits, merges and the exchange only move
    # it: rounding) and the areas tiling the box
    for s in (rkc, fe):
        assert geometry.bubble_areas(s.foam).sum() == pytest.approx(1.0, rel=1e-12)
    m_rkc = geometry.surfactant_mass(rkc.foam)
    m_fe = geometry.surfactant_mass(fe.foam)
    assert m_rkc == pytest.approx(m_fe, rel=1e-12)


def test_the_tensions_collapse_as_eq6_says_at_large_elasticity(quiet):
    """The physics behind the failure: the films shrink at fixed surfactant until the tension
    vanishes, Gamma -> exp(1 / E_hat). At E_hat = 100 that is 1.01005; by t = 0.1 every
    segment's concentration is there to 1e-6 (the film length has nothing left to gain)."""
    s, _, stress = _run(quiet, 100.0, "rkc")
    foam = s.foam
    gamma = foam.seg_mass / geometry.seg_lengths(foam)
    assert abs(gamma - 1.0100501670841680).max() < 1e-6
    assert abs(stress["gamma_av"]) < 1e-5


@pytest.mark.parametrize(
    "setting, integrator, command, limit",
    [
        ("mu_hat 1e-12", "rkc", "relax 0.1", "surfactant diffusion"),
        ("mu_hat 1e-12", "explicit", "relax 0.1", "surfactant diffusion"),
        ("lambda 1e-12", "rkc", "shear 0.1 rate 1", "curvature"),
        ("lambda 1e-12", "explicit", "oscillate 0.1 1 cycles 1", "curvature"),
    ],
)
def test_a_run_no_integrator_could_finish_is_refused_before_it_starts(
    quiet, setting, integrator, command, limit
):
    """mu_hat and lambda 1e-12 are inside their ranges, but their limits (2.2e-16) would make
    a relax of 0.1 take ~1e12 evaluations under either integrator (RKC's longest stable step
    of 400 stages covers 2.6e-14): both used to start and stop at t = 0 ("the step fell below
    what the clock resolves") or run for ever. Refused at the command, the foam untouched."""
    from froth.errors import StabilityError

    q = quiet()
    q.run(f"voronoi 16 seed 1\nset {setting}\nset integrator {integrator}\n")
    before = q.session.foam.pos.copy()
    with pytest.raises(StabilityError) as err:
        q.run(command + "\n", "s.froth")
    message = str(err.value)
    assert limit in message and "evaluations" in message
    assert err.value.hint and err.value.hint.startswith("raise")
    # nothing ran: the foam is as it was, the clock at 0
    assert (q.session.foam.pos == before).all() and q.session.foam.time == 0.0


def test_forward_euler_at_dt_auto_holds_a_stiff_pairwise_exchange(quiet):
    """The explicit exchange limit is Gershgorin's 8 D_m E_hat max gamma0/m (limits.py): with
    the isolated vertex's 3 D_m E_hat gamma_eq / l_min it was 2.7x too long, and forward Euler
    blew up at dt auto on this foam at t = 3.7e-5 (D_m 4e3; the matrix of
    docs/extremes-matrix.md). Now it finishes, with the areas tiling the box and the
    surfactant kept (rounding: 1e-12)."""
    q = quiet()
    q.run("voronoi 320 seed 1 area 0.09\nset integrator explicit\nset D_m 4e3\n")
    m0 = geometry.surfactant_mass(q.session.foam)
    results = q.run("relax 0.01\nshear 0.02 rate 1\n")
    assert "vertex exchange" in results[0]["dt_reason"]
    foam = q.session.foam
    assert foam.time == pytest.approx(0.03, abs=1e-12)
    assert geometry.bubble_areas(foam).sum() == pytest.approx(1.0 * 320 * 0.09, rel=1e-12)
    assert geometry.surfactant_mass(foam) == pytest.approx(m0, rel=1e-12)


@pytest.mark.parametrize(
    "script",
    # (the paper's l_min set: a default one follows the foam's scale and resolves it)
    [
        "voronoi 16 seed 1\nset l_max 1e6\nset l_min 5e5\n",
        "set l_min 0.021\nset l_max 0.12\nvoronoi 5000 seed 1\n",
    ],  # fmt: skip
    ids=["l_min-5e5", "voronoi-5000"],
)
def test_a_foam_l_min_cannot_resolve_is_refused_before_it_runs(quiet, script):
    """l_min is the T1 length: longer than the bubbles' size sqrt(A_av), every film is shorter
    than it (l_min 5e5 on the unit box finished with the areas 3.7e-4 off the box and the mesh
    tangled; voronoi 5000 at its default area, sqrt(A_av) = 0.0141 < 0.021, took 14,238 T1s in
    t = 1e-6). Refused at the run, the foam untouched, the hint giving the paper's ratios."""
    from froth.errors import FrothError

    q = quiet()
    q.run(script)
    before = q.session.foam.pos.copy()
    with pytest.raises(FrothError) as err:
        q.run("relax 1e-6\n", "s.froth")
    assert "longer than the bubbles' size" in str(err.value)
    assert "set l_min" in err.value.hint
    assert (q.session.foam.pos == before).all()
