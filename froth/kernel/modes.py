"""The kernels' mode codes, in one place: how the pressures are found, which strain protocol
runs. (The drag laws' codes, DRAG_PAPER and DRAG_CONSISTENT, and the kernels' status codes are
``froth.kernel.step``'s, which the explicit kernel and RKC share.)

- ``PRESSURE_NONE``: no area law (every pressure 0); ``PRESSURE_GAS``: the gas law, evaluated
  at every stage; ``PRESSURE_EXACT``: the area multipliers solved at the start of each step
  and the step projected onto the areas; ``PRESSURE_GAS_IMPLICIT``: the gas law with the
  pressures solved linearly implicitly once a step and held over its stages (the default).
- ``SHEAR_NONE``, ``SHEAR_RATE`` (strain0 + rate (t - t0)), ``SHEAR_OSCILLATE``
  (strain0 + amp sin(omega (t - t0))).
"""

from __future__ import annotations

# pressure modes; PRESSURE_GAS_IMPLICIT is the gas law with the pressures solved linearly
# implicitly once a step (``gas_pressures``) and held over its stages
PRESSURE_NONE, PRESSURE_GAS, PRESSURE_EXACT, PRESSURE_GAS_IMPLICIT = 0, 1, 2, 3
# strain protocols
SHEAR_NONE, SHEAR_RATE, SHEAR_OSCILLATE = 0, 1, 2
