"""The kernels' mode codes and floating-point flags, in one place: how the pressures are found,
which strain protocol runs, and the fastmath sets the kernels compile with (FAST for the
explicit step's loops, FAST_RKC for RKC's and what it calls). The drag laws' codes,
DRAG_PAPER and DRAG_CONSISTENT, are ``froth.kernel.mobility``'s; the kernels' status codes
``froth.kernel.step``'s, which the explicit kernel and RKC share.

- ``PRESSURE_NONE``: no area law (every pressure 0); ``PRESSURE_GAS``: the gas law, evaluated
  at every stage; ``PRESSURE_EXACT``: the area multipliers solved at the start of each step
  and the step projected onto the areas; ``PRESSURE_GAS_IMPLICIT``: the gas law with the
  pressures solved linearly implicitly once a step and held over its stages (the default).
- ``SHEAR_NONE``, ``SHEAR_RATE`` (strain0 + rate (t - t0)), ``SHEAR_OSCILLATE``
  (strain0 + amp sin(omega (t - t0))).
"""

from __future__ import annotations

from froth.laws import FLAGS

# pressure modes; PRESSURE_GAS_IMPLICIT is the gas law with the pressures solved linearly
# implicitly once a step (``gas_pressures``) and held over its stages
PRESSURE_NONE, PRESSURE_GAS, PRESSURE_EXACT, PRESSURE_GAS_IMPLICIT = 0, 1, 2, 3
# strain protocols
SHEAR_NONE, SHEAR_RATE, SHEAR_OSCILLATE = 0, 1, 2

# fast-math without the no-NaN/no-Inf assumptions: the blow-up checks must see NaN; and
# without any flag that lets LLVM change a result: "reassoc" (sums reordered into vectorised
# reductions), "arcp" and "afn" (reciprocal and function estimates) made the code a process
# compiled and the code it loaded from numba's cache differ in the last bits, and "contract"
# (a * b + c fused) made the code of a kernel depend on which of its callees were compiled
# with it and which loaded from the cache (machine code, not inlined): a scene's bits followed
# the cache's history, what ran first after an install. Only "nsz" (the sign of a zero) is
# left, at about 1% of the default's CPU (docs/limits.md, "Bits and the numba cache"). FAST
# is the explicit step's loops', FAST_RKC RKC's and what it calls: the same set now
FAST = {"nsz"}
FAST_RKC = FLAGS  # (froth.laws compiles the laws with the same set)

# a segment's film, as the kernels' topology test reads it (Mesh.seg_single): a film of several
# segments (a segment shorter than l_min is merged), a one-segment film (a T1 below l_min), one
# that cannot T1 (it ends at a fixed vertex, or a T1 of it was refused), and, in the Newton
# minimiser only, one whose T1 the caller refused (handed back only if it collapses)
SINGLE_NO, SINGLE_T1, SINGLE_BLOCKED, SINGLE_REFUSED = 0, 1, 2, 3
