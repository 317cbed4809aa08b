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
# without "reassoc": with it LLVM may reorder floating-point sums (vectorised reductions),
# and the code numba runs in the process that compiles the kernel and the code it loads
# from its cache later summed in different orders (results differing in the last bits
# between the first run after an install and every later one). Without it the two agree
# bit for bit, at no measurable cost (docs/limits.md, "Bits and the numba cache").
FAST = {"nsz", "arcp", "contract", "afn"}
# the RKC kernels' fastmath (and of what they call here): FAST without arcp and afn. Once
# numba's numpy error model let their loops vectorise, LLVM's reciprocal estimates (arcp, afn)
# made the code a process compiled and the code it loaded from numba's cache differ in the
# last bits (a run compiled fresh and a run from the cache wrote different CSVs, which broke
# kill-and-resume); without them the two agree bit for bit (docs/limits.md, "Bits and the
# numba cache")
FAST_RKC = FLAGS  # (froth.laws compiles the laws with the same set)

# a segment's film, as the kernels' topology test reads it (Mesh.seg_single): a film of several
# segments (a segment shorter than l_min is merged), a one-segment film (a T1 below l_min), one
# that cannot T1 (it ends at a fixed vertex, or a T1 of it was refused), and, in the Newton
# minimiser only, one whose T1 the caller refused (handed back only if it collapses)
SINGLE_NO, SINGLE_T1, SINGLE_BLOCKED, SINGLE_REFUSED = 0, 1, 2, 3
