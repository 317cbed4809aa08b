"""The model's constants and the explicit step's stability limits for a foam and settings:
D_m (Eq. 5), the per-bubble gas constants, the curvature/surfactant/gas/exchange limits on dt.
Shared by the protocols, the RKC stage count and the minimiser."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from froth import laws
from froth.kernel import mobility, step
from froth.mesh.foam import Foam
from froth.mesh.geometry import bubble_areas, mean_area, seg_lengths, seg_tensions
from froth.settings import Settings

CURVE_FACTOR = 2.2  # with curved_films, a film longer than this x l_min has >= 2 segments


@dataclass
class Limits:
    """Forward-Euler stability limits on dt for the current foam and settings."""

    curvature: float
    surfactant: float
    gas: float
    exchange: float
    diffusion: float = math.inf  # gas through the films (set diffusion K > 0)

    def items(self) -> list[tuple[str, float]]:
        out = [
            ("curvature (lambda l_min^2 / 2 gamma_max)", self.curvature),
            ("surfactant diffusion (mu l_min^2 / 2 E_hat gamma_eq)", self.surfactant),
            ("gas stiffness (2 / fastest area-mode rate)", self.gas),
            ("vertex exchange (Eq. 5: 1 / 4 D_m E_hat max gamma0 / m pairwise)", self.exchange),
        ]
        if math.isfinite(self.diffusion):  # (only with diffusion on: else as before)
            out.append(("diffusion of gas (1 / K max dp_b/dA0_b perimeter_b)", self.diffusion))
        return out

    def binding(self) -> tuple[str, float]:
        return min(self.items(), key=lambda kv: kv[1])


def d_m(foam: Foam, settings: Settings) -> float:
    """D_m: the setting, or auto = Gamma_eq / (mu sqrt(A_av)) (the paper's definition with the
    bubble size as the reference length)."""
    if settings.D_m != "auto":
        return float(settings.D_m)
    a_av = mean_area(foam)
    length = math.sqrt(a_av) if math.isfinite(a_av) else 1.0
    return 1.0 / (settings.mu_hat * settings.get("lambda") * length)


def gas_constants(foam: Foam, settings: Settings) -> np.ndarray:
    """(B,) C_b with P_b = C_b / A_b."""
    if foam.n_bubbles == 0:
        return np.zeros(0)
    a_av = mean_area(foam)
    return settings.C_w * foam.target_area / a_av


def _exchange_c(foam: Foam, l_min: float) -> float:
    """max over segments of gamma0_s / (Gamma_s max(l_s, l_min / 2)): Eq. 5's linearised rate
    per unit D_m E_hat, as stiffness.spectral_radius takes it."""
    if foam.n_segments == 0:
        return 1.0 / l_min
    gamma0 = np.repeat(foam.film_tension, np.diff(foam.film_start))
    ln = seg_lengths(foam)
    return float(np.max(gamma0 * ln / (foam.seg_mass * np.maximum(ln, 0.5 * l_min))))


def stability_limits(foam: Foam, settings: Settings) -> Limits:
    lam = settings.get("lambda")
    mu = settings.mu_hat * lam
    E = settings.E_hat
    l_min = settings.l_min
    inf = math.inf
    gamma = seg_tensions(foam, E) if foam.n_segments else np.ones(1)
    gmax = max(float(np.max(gamma)), float(np.max(foam.film_tension, initial=1.0)))
    g0 = float(np.max(foam.film_tension, initial=1.0))
    curvature = 2.0 / laws.curvature_rate.py_func(gmax, lam, l_min)
    if settings.vertex_drag == "consistent":
        # a vertex's rate under the consistent drag is up to twice the zig-zag's: its
        # stiffness is at most sum gamma / l (3 gamma / l_min), its drag at least DRAG_FLOOR
        # lam sum l (0.375 lam l_min), 8 gamma / (lam l_min^2) against 4
        curvature *= 0.5
    surfactant = 2.0 / laws.marangoni_rate.py_func(g0, E, mu, l_min) if E > 0 else inf
    dm = d_m(foam, settings)
    # cyclic: eigenvalues c (1.5 +- 0.87i) at an isolated vertex, c = D_m E gamma_eq / l_min,
    # Euler stable for dt < 2 Re / |lambda|^2 = 1 / c. Pairwise: the linearised Eq. 5 is
    # dm/dt = -D_m A diag(c_s) dm with c_s = E gamma0_s / m_s (the length floored at l_min / 2,
    # as RKC's stage count takes it, stiffness.spectral_radius), and by Gershgorin its rate is at
    # most 8 D_m max c_s (4 per end of a one-segment film): dt < 2 / (8 D_m max c_s). (The
    # isolated vertex's 3 c, the limit until 23 Dec 2026, was 2.7x too long on the 320-bubble
    # foam at D_m 4e3 and 1e6: forward Euler blew up at dt auto, docs/extremes-matrix.md.)
    if E > 0 and dm > 0:
        if settings.exchange == "pairwise":
            rate = laws.exchange_rate.py_func(8.0, dm, E, _exchange_c(foam, l_min))
            exchange = 2.0 / rate if rate > 0 else inf  # (no film with tension: no exchange)
        else:
            exchange = 1.0 / laws.exchange_rate.py_func(1.0, dm, E, g0 / l_min)
    else:
        exchange = inf
    gas = inf
    if foam.n_bubbles and settings.pressure == "gas":
        rate = gas_rate(foam, settings)
        gas = 2.0 / rate if rate > 0 else inf
    return Limits(curvature, surfactant, gas, exchange, diffusion_limit(foam, settings))


def diffusion_limit(foam: Foam, settings: Settings, laplace: bool = False) -> float:
    """Forward Euler's limit on the gas diffusion's step (``set diffusion K``), the films held
    still: the flow dA0_i/dt = -K sum_j (p_i - p_j) l_ij responds to A0 through the pressures
    only, and by Gershgorin its rate is at most 2 K max_b (dp_b/dA0_b) perimeter_b, so Euler is
    stable for dt < 1 / (K max_b dp_b/dA0_b perimeter_b). Under the gas law dp_b/dA0_b =
    (C_w / A_av) / A_b (the areas held); under exact areas the pressure is Laplace's, whose
    response for a round bubble is gamma / (2 A R), taken with gamma_max and R = sqrt(A / pi)
    (an estimate: a polygonal bubble's is smaller). ``laplace``: Laplace's response under the
    gas law too, for a step whose gas pressures are solved implicitly (rkc's gas_implicit:
    each step's pressures are those the areas relax to, so the gas a step moves changes the
    next step's pressures by Laplace's response, not the held areas' C_w / (A_av A_b), which
    is 188x larger on a bubble of 0.09 at C_w 50). inf without diffusion or bubbles."""
    K = float(settings.diffusion)
    if K <= 0.0 or foam.n_bubbles == 0:
        return math.inf
    areas = np.abs(bubble_areas(foam))
    ln = seg_lengths(foam)
    seg_film = foam.seg_film()
    left = foam.film_left[seg_film]
    right = foam.film_right[seg_film]
    perim = np.zeros(foam.n_bubbles)
    inside = (left >= 0) & (right >= 0) & (left != right)
    np.add.at(perim, left[inside], ln[inside])
    np.add.at(perim, right[inside], ln[inside])
    if settings.pressure == "gas" and not laplace:
        dpda = (settings.C_w / mean_area(foam)) / areas
    else:
        gmax = float(np.max(foam.film_tension, initial=1.0))
        dpda = gmax / (2.0 * areas * np.sqrt(areas / math.pi))
    rate = K * float(np.max(dpda * perim))
    return 1.0 / rate if rate > 0.0 else math.inf


def gas_rate(foam: Foam, settings: Settings) -> float:
    """The fastest decay rate of an area perturbation under the gas law, from the actual mesh
    (power iteration; 1.05 x the estimate, which converges from below). For one bubble with
    every film point free it is C_b perimeter / (lambda A^2), the step limit 2/r being
    2 lambda A^2/(C_w perimeter); neighbours couple (up to ~2x), and films without interior
    points soften it."""
    areas = np.abs(bubble_areas(foam))
    stiffness = laws.gas_stiffness.py_func(gas_constants(foam, settings), areas)
    seg_film = foam.seg_film()
    periods = foam.periods if foam.periods is not None else np.zeros((2, 2))
    rate = step.gas_rate_max(
        (foam.pos, foam.seg_a, foam.seg_b, foam.seg_wrap),
        (foam.film_left[seg_film], foam.film_right[seg_film], foam.is_vertex, foam.fixed),
        periods,
        stiffness,
        float(settings.get("lambda")),
        bool(settings.vertex_pressure),
        60,
        mobility.DRAG_CONSISTENT if settings.vertex_drag == "consistent" else mobility.DRAG_PAPER,
        float(settings.mu_hat * settings.get("lambda")) if settings.E_hat > 0 else 0.0,
    )
    return 1.05 * float(rate)
