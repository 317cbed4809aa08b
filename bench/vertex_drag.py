"""The vertex drag's share of the spatial error (issue 7, item 5), measured on the foam.

    python bench/vertex_drag.py --json     # four l_max studies, two at a time (~1 min)
    python bench/vertex_drag.py --D-m 0    # the same without the exchange of Eq. 5
    python bench/vertex_drag.py --levels 4 # down to l_max 0.015 (~3 min)

docs/convergence.md derives that the first-order error in l_max is the vertex drag of Eq. 4,
lambda (sum l_i) v_V, isotropic and on whole segments, and shows it on an analytic Y. The
consistent drag is the one the vertex's half-segments carry, as each interior point carries the
half-segments around it (normal drag lambda, tangential mu where the surfactant is on):

    M_V v_V = sum gamma_i u_i + F_P,    M_V = sum_i (l_i / 2) (lambda n_i n_i^T + mu_t t_i t_i^T)

with mu_t = mu when E_hat > 0 (Eq. 3) and 0 when E_hat = 0 (a film without surfactant does
not resist sliding along itself). With mu_hat = 1 it is lambda (sum l_i / 2) I, half the
paper's drag; with E_hat = 0 it is normal-only.

This is an experiment, not a setting: the drag is written into a copy of the explicit kernel
(``_patched_copy``; gas pressures only: the exact projection and the RKC kernel keep the
paper's scalar mobility) and bench/convergence.py's l_max study (the n = 40 foam, shear 0.3
at rate 1, l_max 0.12, 0.06, 0.03, one dt) runs on it and on this repository's kernel, at
E_hat = 1 (the paper's) and E_hat = 0. Printed: the Richardson order and the error at each
l_max relative to the extrapolated value of sigma_xy at strain 0.3.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# (what the paper's kernel says, what the consistent drag's says), in froth/kernel/step.py
PATCH = [
    (
        """        # velocities: Eq. 1 (normal, drag lambda), Eq. 3 (tangential, drag mu), Eq. 4 (vertices)
        vmax = 0.0
""",
        """        # velocities: Eq. 1 (normal, drag lambda), Eq. 3 (tangential, drag mu), Eq. 4 (vertices)
        vmax = 0.0
        # the consistent vertex drag's tensor: sum over the point's segments of d d^T / l
        sxx = np.zeros(P)
        sxy = np.zeros(P)
        syy = np.zeros(P)
        for sg in range(S):
            for q in (seg_a[sg], seg_b[sg]):
                sxx[q] += dx[sg] * dx[sg] / ln[sg]
                sxy[q] += dx[sg] * dy[sg] / ln[sg]
                syy[q] += dy[sg] * dy[sg] / ln[sg]
        mu_t = mu if surf else 0.0
""",
    ),
    (
        """            if is_vertex[p]:
                vx[p] = fx[p] / (lam * hsum[p]) + mob[p] * px[p]
                vy[p] = fy[p] / (lam * hsum[p]) + mob[p] * py[p]
""",
        """            if is_vertex[p]:
                # M = sum (l/2) (lam n n^T + mu_t t t^T) = (lam/2) sum l I + ((mu_t - lam)/2) sum d d^T/l
                mxx = 0.5 * lam * hsum[p] + 0.5 * (mu_t - lam) * sxx[p]
                mxy = 0.5 * (mu_t - lam) * sxy[p]
                myy = 0.5 * lam * hsum[p] + 0.5 * (mu_t - lam) * syy[p]
                det = mxx * myy - mxy * mxy
                bx = fx[p] + (px[p] if vertex_pressure else 0.0)
                by = fy[p] + (py[p] if vertex_pressure else 0.0)
                vx[p] = (myy * bx - mxy * by) / det
                vy[p] = (mxx * by - mxy * bx) / det
""",
    ),
]


def _patched_copy(where: Path) -> Path:
    """A copy of froth whose explicit kernel moves vertices with the consistent drag."""
    dest = where / "froth"
    shutil.copytree(ROOT / "froth", dest, ignore=shutil.ignore_patterns("__pycache__"))
    step = dest / "kernel" / "step.py"
    text = step.read_text()
    for old, new in PATCH:
        if text.count(old) != 1:
            raise SystemExit(f"the kernel has changed: the patch no longer applies at\n{old}")
        text = text.replace(old, new)
    step.write_text(text)
    return where


LEVELS = (0.12, 0.06, 0.03, 0.015)


def _worker(E_hat: float, D_m: str, levels: int) -> dict:
    """The l_max study of bench/convergence.py at E_hat and D_m, on whichever froth is
    importable."""
    import functools

    sys.path.insert(0, str(ROOT / "bench"))
    import convergence

    convergence.base_settings = functools.partial(
        convergence.base_settings, E_hat=E_hat, D_m=D_m if D_m == "auto" else float(D_m)
    )
    foam, _ = convergence.relaxed_foam(n=40, seed=3, until=1e-4)
    res = convergence.lmax_study(foam, strain=0.3, l_maxes=LEVELS[:levels])
    return {
        "l_max": list(LEVELS[:levels]),
        "p_richardson_max": res["p_richardson_max"],
        "p_richardson_rms": res["p_richardson_rms"],
        "rel_error_vs_extrapolated_last": res["rel_error_vs_extrapolated_last"],
        "sxy_at_0.3": res["pointwise"][-1]["sxy"],
        "t1_during_run": res["t1_during_run"],
    }


def _run(path: Path, cache: Path, E_hat: float, D_m: str = "auto", levels: int = 3) -> dict:
    env = dict(os.environ, PYTHONPATH=str(path), NUMBA_CACHE_DIR=str(cache))
    out = subprocess.run(
        [sys.executable, __file__, "--worker", str(E_hat), "--D-m", D_m, "--levels", str(levels)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--D-m", default="auto", help="the exchange coefficient (0: none)")
    ap.add_argument("--levels", type=int, default=3, choices=(3, 4))
    ap.add_argument("--worker", type=float, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker is not None:
        print(json.dumps(_worker(args.worker, args.D_m, args.levels)))
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        copy = _patched_copy(tmp / "consistent")
        jobs = [
            (drag, E_hat, path, tmp / f"cache-{drag}")
            for E_hat in (1.0, 0.0)
            for drag, path in (("paper", ROOT), ("consistent", copy))
        ]
        with ThreadPoolExecutor(2) as pool:
            results = list(pool.map(lambda j: _run(j[2], j[3], j[1], args.D_m, args.levels), jobs))
    rows = [
        {"drag": drag, "E_hat": E_hat, "D_m": args.D_m, **res}
        for (drag, E_hat, _, _), res in zip(jobs, results, strict=True)
    ]
    for row in rows:
        if args.json:
            print(json.dumps(row))
        else:
            errs = ", ".join(f"{e:.2%}" for e in row["rel_error_vs_extrapolated_last"])
            ps = ", ".join(f"{p:.2f}" for p in row["p_richardson_max"])
            print(
                f"E_hat {row['E_hat']:g}, D_m {row['D_m']}, {row['drag']:>10} drag: p = {ps} "
                f"(max); error at l_max {', '.join(f'{lm:g}' for lm in row['l_max'])}: {errs}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
