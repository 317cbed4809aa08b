"""The l_max convergence of the *quasi-static* stress of the convergence.py foam (docs/convergence.md, section 1b).

The same foam as bench/convergence.py --quick (voronoi(40, seed=3, area=0.09) relaxed for t = 2
at the paper's settings), refined to l_max = 0.12, 0.06, 0.03, 0.015 (l_min = l_max / 5.7) by
splitting, relaxed to rest (until the fastest point is slower than 1e-7), then sheared
quasi-statically twice by 0.05 (``shear 0.05`` without a rate: affine strain, relax to rest).
Printed: sigma_xy at strain 0, 0.05, 0.1 and the total film length at each level, with the
Richardson orders p = log2(|s_h - s_h/2| / |s_h/2 - s_h/4|). At rest the drag plays no part, so
this separates the equilibrium geometry (curvature, Plateau angles with vertex pressure) from
the vertex drag that the rate-1 curve of convergence.py also contains.

    python bench/spatial_quasistatic.py      # about 10 s
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import convergence as C  # noqa: E402

from froth.kernel import protocols as dyn  # noqa: E402
from froth.mesh import geometry  # noqa: E402


def main(until: float = 1e-7):
    foam, _ = C.relaxed_foam(relax_time=2.0)
    out = []
    for lm in (0.12, 0.06, 0.03, 0.015):
        s = C.base_settings()
        s.set("l_max", lm)
        s.set("l_min", lm / C.RATIO)
        f = C.refine(foam, lm)
        t = time.time()
        dyn.relax(f, s, until=until)
        vals = [geometry.stress(f, s.E_hat)["sxy"]]
        for _ in range(2):
            dyn.shear(f, s, 0.05)
            vals.append(geometry.stress(f, s.E_hat)["sxy"])
        length = float(np.hypot(*f.seg_vectors().T).sum())
        out.append(
            dict(l_max=lm, points=int(f.n_points), t1=len(f.t1_log), sxy=vals, length=length)
        )
        print(out[-1], f"{time.time() - t:.1f} s", flush=True)

    def p(v):
        d = [abs(v[i] - v[i + 1]) for i in range(len(v) - 1)]
        return [round(math.log2(d[i] / d[i + 1]), 2) for i in range(len(d) - 1)]

    for k in range(3):
        v = [o["sxy"][k] for o in out]
        print(f"strain {0.05 * k:.2f}: sxy {[f'{x:.6f}' for x in v]}  p {p(v)}")
    v = [o["length"] for o in out]
    print(f"total film length {[f'{x:.6f}' for x in v]}  p {p(v)}")


if __name__ == "__main__":
    main()
