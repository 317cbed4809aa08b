"""The vertex drag's share of the spatial error (docs/convergence.md, section 1b), measured on the foam.

    python bench/vertex_drag.py --json     # four l_max studies, two at a time (~1 min)
    python bench/vertex_drag.py --D-m 0    # the same without the exchange of Eq. 5
    python bench/vertex_drag.py --levels 4 # down to l_max 0.015 (~3 min)

docs/convergence.md derives that the first-order error in l_max is the vertex drag of Eq. 4,
lambda (sum l_i) v_V, isotropic and on whole segments, and shows it on an analytic Y. The
consistent drag (`set vertex_drag consistent`) is the one the vertex's half-segments carry, as
each interior point carries the half-segments around it (normal drag lambda, tangential mu
where the surfactant is on):

    M_V v_V = sum gamma_i u_i + F_P,    M_V = sum_i (l_i / 2) (lambda n_i n_i^T + mu_t t_i t_i^T)

with mu_t = mu when E_hat > 0 (Eq. 3) and 0 when E_hat = 0 (a film without surfactant does
not resist sliding along itself). With mu_hat = 1 it is lambda (sum l_i / 2) I, half the
paper's drag; with E_hat = 0 it is normal-only.

bench/convergence.py's l_max study (the n = 40 foam, shear 0.3 at rate 1, l_max 0.12, 0.06,
0.03, one dt, forward Euler) runs with either drag at E_hat = 1 (the paper's) and E_hat = 0,
each in its own process. Printed: the Richardson orders and the error at each l_max relative
to the extrapolated value of sigma_xy at strain 0.3.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LEVELS = (0.12, 0.06, 0.03, 0.015)


def _worker(drag: str, E_hat: float, D_m: str, levels: int) -> dict:
    """The l_max study of bench/convergence.py with the vertex drag ``drag`` at E_hat and
    D_m."""
    import functools

    sys.path.insert(0, str(ROOT / "bench"))
    import convergence

    convergence.base_settings = functools.partial(
        convergence.base_settings,
        E_hat=E_hat,
        D_m=D_m if D_m == "auto" else float(D_m),
        vertex_drag=drag,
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


def _run(drag: str, E_hat: float, D_m: str = "auto", levels: int = 3) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run(
        [sys.executable, __file__, "--worker", drag, "--E-hat", str(E_hat), "--D-m", D_m,
         "--levels", str(levels)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--D-m", default="auto", help="the exchange coefficient (0: none)")
    ap.add_argument("--levels", type=int, default=3, choices=(3, 4))
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--E-hat", type=float, default=1.0, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker is not None:
        print(json.dumps(_worker(args.worker, args.E_hat, args.D_m, args.levels)))
        return 0
    jobs = [(drag, E_hat) for E_hat in (1.0, 0.0) for drag in ("paper", "consistent")]
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda j: _run(j[0], j[1], args.D_m, args.levels), jobs))
    rows = [
        {"drag": drag, "E_hat": E_hat, "D_m": args.D_m, **res}
        for (drag, E_hat), res in zip(jobs, results, strict=True)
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
