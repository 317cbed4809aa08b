"""The model's physical laws, each written once (Zaccagnino & Cox 2020; docs/physics.md).

Every law is a numba function the kernels call on numbers; ``law.py_func`` is the same law,
uncompiled, for numpy arrays (the Newton minimiser, the geometry's measurements, the stability
limits). What follows from a law (its derivatives, its free energy, the stiffness rates the
step control bounds) is here beside it, so changing a law is this file and the numpy oracle
(``froth.kernel.reference``, written separately from the equations on purpose).

- Eq. 6, the tension of a film segment of surfactant concentration Gamma = m / l:
  ``tension``: gamma = gamma_eq (1 - E_hat ln Gamma) (read from ln Gamma, which the kernels
  compute in loops that vectorise); ``tension_change``: its linearisation in the relative
  changes of m and l; ``tension_slope``: d gamma / d ln Gamma; ``film_free_energy``: the free
  energy W = gamma_eq l (1 - E_hat - E_hat ln Gamma) whose length derivative at fixed m is
  gamma; ``film_free_energy_change``: W(l0 + dl) - W(l0), term by term (accurate near a
  minimum).
- Eq. 5, the exchange across vertices, per unit D_m: ``pairwise_exchange`` (the default
  reading) and ``cyclic_exchange`` (the literal one).
- Eq. 7, the film stress: ``film_stress``, a segment's gamma l t t^T.
- The gas law: ``gas_pressure``: P_b = C_b / A_b; ``gas_stiffness``: -dP/dA = C_b / A_b^2.
- The stiffness rates of the laws (the step control's bounds, froth.kernel.stiffness and
  froth.kernel.limits): ``curvature_rate`` (a film's zig-zag mode relaxes at
  4 gamma / lambda l^2), ``marangoni_rate`` (Eq. 3: surfactant diffuses along a film at
  4 E_hat gamma_eq / mu l^2, since d gamma / d ln Gamma = -E_hat gamma_eq), ``exchange_rate``
  (Eq. 5 linearised: a segment's mass relaxes at D_m E_hat gamma_eq / m per unit of the
  exchange's row sum; 8 for the pairwise reading of a one-segment film between two vertices,
  4 for the cyclic one: froth.kernel.stiffness).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# the laws' floating-point flags, which are also RKC's (froth.kernel.modes.FAST_RKC, where the
# reasons are): signed zeros ignored; no contraction, reassociation or approximate functions,
# which let LLVM change a result
FLAGS = {"nsz"}


def _law(fn):
    """A law compiled for the kernels (cached; ``.py_func`` is the same law for arrays)."""
    return njit(cache=True, fastmath=FLAGS, error_model="numpy")(fn)


# ------------------------------------------------------------------ Eq. 6: the tension
@_law
def tension(gamma0, E_hat, log_conc):
    """Eq. 6: gamma = gamma0 (1 - E_hat ln Gamma), from ln Gamma (Gamma = m / l)."""
    return gamma0 * (1.0 - E_hat * log_conc)


@_law
def tension_slope(gamma0, E_hat):
    """d gamma / d ln Gamma = -E_hat gamma0 (Eq. 6): the tension's response to the
    concentration, at every concentration (the law is linear in ln Gamma)."""
    return -E_hat * gamma0


@_law
def tension_change(gamma0, E_hat, rel_dm, rel_dl):
    """Eq. 6 linearised: the tension's change when m and l change by the fractions rel_dm
    and rel_dl (d ln Gamma = dm / m - dl / l)."""
    return tension_slope(gamma0, E_hat) * (rel_dm - rel_dl)


@_law
def film_free_energy(gamma0, E_hat, mass, length):
    """The free energy of a segment (or a film of one concentration) of length l holding
    surfactant m: W = gamma0 l (1 - E_hat - E_hat ln(m / l)), whose derivative in l at fixed m
    is Eq. 6's gamma and second derivative E_hat gamma0 / l (``film_stiffness``)."""
    return gamma0 * length * (1 - E_hat - E_hat * np.log(mass / length))


@_law
def film_stiffness(gamma0, E_hat, length):
    """d2W / dl2 = d gamma / dl at fixed m = E_hat gamma0 / l."""
    return gamma0 * E_hat / length


@_law
def film_free_energy_change(gamma0, E_hat, mass, l0, l1, dl):
    """W(l1) - W(l0) at fixed m, ``dl`` = l1 - l0 formed without cancellation, summed term by
    term (no difference of two large numbers: accurate near a minimum, where dl is tiny):
    gamma0 [(1 - E - E ln m) dl + E (dl ln l1 + l0 ln(1 + dl / l0))]."""
    return gamma0 * (
        (1 - E_hat - E_hat * np.log(mass)) * dl + E_hat * (dl * np.log(l1) + l0 * np.log1p(dl / l0))
    )


# ------------------------------------------------------------------ Eq. 5: the exchange
@_law
def pairwise_exchange(n, gamma_i, gamma_sum):
    """Eq. 5, pairwise: a segment's share of the exchange at one vertex of n films whose
    tensions sum to gamma_sum, per unit D_m: sum_j (gamma_i - gamma_j) = n gamma_i - gamma_sum
    (dm_i/dt is D_m times its sum over the segment's vertices; the total is conserved)."""
    return n * gamma_i - gamma_sum


@_law
def cyclic_exchange(gamma_i, gamma_next):
    """Eq. 5, cyclic (the literal reading): film i's exchange at a three-film vertex, its
    films counter-clockwise, per unit D_m: gamma_i - gamma_next."""
    return gamma_i - gamma_next


# ------------------------------------------------------------------ Eq. 7: the stress
@_law
def film_stress(gamma, dx, dy, length):
    """Eq. 7: a segment's share of the film stress, gamma l t t^T = (gamma / l) d d^T for its
    vector d = (dx, dy): (sxx, syy, sxy), before the sum's normalisation by the area (the
    caller's: 1 / (n A_av), then gamma_eq / sqrt(A_av))."""
    w = gamma / length
    return w * dx * dx, w * dy * dy, w * dx * dy


# ------------------------------------------------------------------ the gas law
@_law
def gas_pressure(gas_c, area):
    """The ideal gas at fixed temperature: P_b = C_b / A_b (C_b = C_w A0_b / A_av: the gas a
    bubble holds, froth.kernel.limits.gas_constants)."""
    return gas_c / area


@_law
def gas_stiffness(gas_c, area):
    """-dP/dA = C_b / A_b^2: how much a bubble's pressure rises as it shrinks."""
    return gas_c / (area * area)


# ------------------------------------------------------------------ the laws' stiffness rates
@_law
def curvature_rate(gamma, lam, length):
    """The fastest rate of Eq. 1 on segments of this length: the zig-zag mode of a film's
    interior points relaxes at 4 gamma / lambda l^2."""
    return 4.0 * gamma / (lam * length * length)


@_law
def marangoni_rate(gamma0, E_hat, mu, length):
    """The fastest rate of Eq. 3 (surfactant carried along a film by its tension gradient,
    |d gamma / d ln Gamma| = E_hat gamma0): 4 E_hat gamma0 / mu l^2."""
    return 4.0 * E_hat * gamma0 / (mu * length * length)


@_law
def exchange_rate(rows, D_m, E_hat, c):
    """Eq. 5 linearised, dm/dt = -D_m A diag(E_hat c) dm with c = gamma0 / m: its rate
    bound rows x D_m E_hat max c, ``rows`` the largest row sum of A (Gershgorin: 8 pairwise,
    4 cyclic)."""
    return rows * D_m * E_hat * c
