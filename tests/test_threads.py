"""The RKC kernel on all cores (froth.kernel.parallel; docs/performance.md, "Two cores"): the
parallel kernels against the serial ones, and a large run through `froth run` at 1 and 2
threads. Not timed (bench/threads.py times them)."""

from __future__ import annotations

import filecmp

import numpy as np
import pytest
from conftest import froth_run
from test_kernel_reference import _kernel_inputs

from froth.kernel import (
    chebyshev,
    modes,
    ode,
    parallel,
    rkc,
    run_rkc,
    work,
)


def _inputs(E_hat, pressure_mode, drag):
    """A relaxed 24-bubble foam, sheared at rate 1, and the kernels' structures for it:
    (foam, prm, mesh), as tests/test_kernel_reference.py builds them."""
    foam, _, prm, mesh, _, _ = _kernel_inputs(E_hat, pressure_mode, 1.0, drag)
    return foam, prm, mesh


MODES = [
    (1.0, modes.PRESSURE_GAS, rkc.DRAG_PAPER),
    (1.0, modes.PRESSURE_GAS_IMPLICIT, rkc.DRAG_CONSISTENT),
    (0.0, modes.PRESSURE_NONE, rkc.DRAG_PAPER),
]


@pytest.mark.parametrize("E_hat,pressure_mode,drag", MODES)
def test_parallel_rhs_and_step_are_the_serial_bits(E_hat, pressure_mode, drag):
    # par_rhs and par_step gather each output in the order the serial rhs and rkc_step form
    # it (the pairwise exchange from a segment's two end vertices in point order, as the
    # serial scatter adds them), so the tolerance is zero: the same bits, not rounding-close.
    # (A stage count of 7 and h = 7e-4: the 24-bubble foam's stable step at 7 stages.)
    foam, prm, mesh = _inputs(E_hat, pressure_mode, drag)
    P, S, nb = foam.n_points, foam.n_segments, foam.n_bubbles
    pres = np.full(nb, 1.0)
    out = []
    for kind in ("serial", "parallel"):
        w, stage = work.arrays(mesh, P, S, nb, pres.copy())
        f0x, f0m = stage[0], stage[1]
        evaluate = ode.rhs if kind == "serial" else parallel.par_rhs
        vmax = evaluate(mesh, prm, 0.0, foam.pos, foam.seg_mass, foam.periods, w, f0x, f0m)
        f = (f0x.copy(), f0m.copy(), w.pt.mob.copy(), w.pt.mobt.copy(), w.seg.gam.copy())
        box = np.empty((2, 2))
        ref = (foam.periods.copy(), 0.0)
        args = (mesh, prm, foam.pos, foam.seg_mass, ref, 0.0, 7e-4, 7, w, stage, box)
        ok = chebyshev.rkc_step(*args) if kind == "serial" else parallel.par_step(*args)
        out.append((vmax, f, ok, stage[8].copy(), stage[9].copy()))
    (v1, f1, ok1, x1, m1), (v2, f2, ok2, x2, m2) = out
    assert ok1 and ok2
    assert v1 == v2 and v1 > 0.0
    for a, b in zip(f1, f2, strict=True):
        assert np.array_equal(a, b)
    assert np.array_equal(x1, x2) and np.array_equal(m1, m2)
    if E_hat > 0.0:  # (the exchange ran: its rates are not all zero)
        assert np.max(np.abs(f1[1])) > 0.0
    # the parallel exchange's rare path ran too: a one-segment film between two vertices,
    # whose rate the later vertex writes for both (parallel._vertex_exchange); this foam has
    # two such films among its 174 segments
    both = mesh.is_vertex[mesh.seg_a] & mesh.is_vertex[mesh.seg_b]
    assert np.count_nonzero(both) >= 1


def test_the_parallel_path_is_chosen_by_size_and_threads():
    # par_of: the parallel kernel for a plain scene from PAR_POINTS points given 2 threads or
    # more; it gives the serial kernel's bits (above), so the choice cannot move a result
    foam, prm, mesh = _inputs(1.0, modes.PRESSURE_GAS_IMPLICIT, rkc.DRAG_PAPER)
    assert run_rkc.par_of(mesh, None, 2) is None  # (24 bubbles: far below PAR_POINTS)
    saved = parallel.PAR_POINTS
    try:
        parallel.PAR_POINTS = foam.n_points
        assert run_rkc.par_of(mesh, None, 2) is True
        assert run_rkc.par_of(mesh, None, 1) is None  # (one thread: the serial kernel)
        assert run_rkc.par_of(mesh, True, 2) is None  # (walls and the rest: serial)
    finally:
        parallel.PAR_POINTS = saved


def test_free_cores_reads_the_load(monkeypatch):
    # set threads 0: the cores less the load of other work (the 1-minute load average less
    # this run's own 1), at least 1, at most the cores
    for load, want in ((0.2, 2), (1.0, 2), (1.6, 1), (2.0, 1), (8.0, 1)):
        monkeypatch.setattr(run_rkc.os, "getloadavg", lambda load=load: (load, load, load))
        assert run_rkc.free_cores(2) == want, load


LARGE = """voronoi 3200 seed 2 area 0.09
set progress off
set threads {threads}
relax 0.02
info
shear 0.01 rate 1
dump "large.froth"
"""


def test_a_large_run_is_the_same_bits_on_one_and_two_threads(tmp_path):
    # a foam above PAR_POINTS (3,200 bubbles: ~23,000 points after the relax refines its
    # films) relaxed and sheared through `froth run` with set threads 1 (the serial kernel)
    # and 2 (the parallel one): the dumps are byte-identical (cmp), and the threads setting
    # is not in them
    dumps = []
    for threads in (1, 2):
        folder = tmp_path / f"t{threads}"
        folder.mkdir()
        (folder / "s.froth").write_text(LARGE.format(threads=threads))
        r = froth_run("run", "s.froth", "--json", cwd=folder, timeout=1800)
        assert r.returncode == 0, r.stderr
        points = [int(x) for x in _values(r.stdout, "points")]
        assert points and points[-1] >= parallel.PAR_POINTS  # (the parallel path ran)
        dumps.append(folder / "large.froth")
    assert filecmp.cmp(dumps[0], dumps[1], shallow=False)
    assert "threads" not in dumps[0].read_text()


def _values(stdout, key):
    """Every value of ``key`` in the JSON results of a `froth run --json`."""
    import json

    out = []
    for line in stdout.splitlines():
        if line.startswith("{"):
            row = json.loads(line)
            if key in row:
                out.append(row[key])
            for v in row.values():
                if isinstance(v, dict) and key in v:
                    out.append(v[key])
    return out
