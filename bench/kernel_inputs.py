"""The RKC kernel's inputs for a foam at rest, as a run builds them: for the benches that call
one kernel function alone (``threads.py``, ``locality.py --rhs``, ``k_assemble.py``)."""

from __future__ import annotations

import numpy as np

from froth.kernel import protocols, work


def kernel_inputs(foam, settings, pressure=None, remesh=True):
    """(mesh, prm, w, stage) for ``foam`` with ``settings``, no shear: the mesh and the
    parameters as ``Run`` makes them for a kernel call, and fresh work arrays and stage vectors
    (``work.arrays``). remesh: ``Run._topology`` first (it may split, merge and swap, so the
    arrays are sized after it; the foam is changed in place). pressure: the bubbles' pressures
    the work arrays start from (default: ones)."""
    run = protocols.Run(foam, settings, None, None, "bench")
    if remesh:
        run._topology()
    mesh = run._mesh()
    prm = run._params(0, 0.0, 0.0, 0.0, 0.0, 0.0)
    nb = foam.n_bubbles
    start = np.ones(nb) if pressure is None else pressure
    w, stage = work.arrays(mesh, foam.n_points, foam.n_segments, nb, start)
    return mesh, prm, w, stage
