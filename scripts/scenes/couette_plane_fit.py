"""The quasi-static limit of the plane Couette cell from several runs (docs/scenes.md, "Plane
Couette", "The quasi-static limit, seed by seed"): reads the outputs of
`froth run scripts/scenes/couette_plane_seeds.froth --var s=S --json` (or of
couette_plane.froth), each file one run with its table (stderr) and profiles (stdout), and fits
the weighted lines

    top - bulk = a + C m_top,    bulk - bottom = a + C m_bottom

through every (speed, seed) window, m the drag's first moment from the window's velocity
profile (couette_plane.py), each difference weighted by its block standard error. Prints each
window, then a and C with their standard errors, a over the mean bulk stress, and the largest
distance of a window from its line in its standard errors; with several runs, the lines with
one intercept and a slope C for each run too.

    python scripts/scenes/couette_plane_fit.py seed1.out seed2.out seed3.out
"""

from __future__ import annotations

import json
import sys

import numpy as np
from couette_plane import ROW


def windows(path: str) -> list[tuple[list[float], dict]]:
    """(the table's row, the window's last profile) of each speed of one run."""
    rows, profiles = [], []
    for ln in open(path).read().splitlines():
        if ln.startswith("{"):
            d = json.loads(ln)
            if d.get("command") == "profile" and d.get("mark"):
                profiles.append(None)
            elif d.get("command") == "profile" and "y" in d:
                profiles[-1] = d
        elif m := ROW.match(ln):
            rows.append([float(x) for x in m.groups()])
    return list(zip(rows, profiles, strict=False))


def moment(p: dict, top: bool) -> float:
    """sum_k (y_k or H - y_k) v_k dy / H over the profile's layers (couette_plane.py)."""
    y, v = np.array(p["y"]), np.array(p["v_x"])
    lo, hi = p["walls_y"]
    H = hi - lo
    return float(np.sum(((y - lo) if top else (hi - y)) * v * (H / len(y))) / H)


def fit(d, se, m):
    """The weighted line d = a + C m: (a, s.e. of a, C, s.e. of C, max |residual| / se)."""
    w = 1.0 / se**2
    A = np.column_stack([np.ones_like(m), m])
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    a, C = cov @ (A.T @ (w * d))
    worst = float(np.max(np.abs(d - a - C * m) / se))
    return a, float(np.sqrt(cov[0, 0])), C, float(np.sqrt(cov[1, 1])), worst


def fit_per_run(d, se, m, run):
    """The weighted lines d = a + C_r m with one intercept a and a slope C_r for each run r
    (its foam's drag per area where it flows): (a, s.e. of a, the C_r, max |residual| / se)."""
    w = 1.0 / se**2
    runs = sorted(set(run))
    A = np.column_stack([np.ones_like(m)] + [m * (np.array(run) == r) for r in runs])
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    coef = cov @ (A.T @ (w * d))
    worst = float(np.max(np.abs(d - A @ coef) / se))
    return coef[0], float(np.sqrt(cov[0, 0])), coef[1:], worst


def main(paths) -> None:
    runs = [(path, row, p) for path in paths for row, p in windows(path)]
    print(f"{'run':>12} {'U':>9} {'bulk':>8} {'top-bulk':>9} {'se':>7} {'m_top':>8} "
          f"{'bulk-bot':>9} {'se':>7} {'m_bot':>8}")  # fmt: skip
    for path, row, p in runs:
        print(f"{path[-12:]:>12} {row[0]:9.4g} {row[3]:8.5f} {row[6]:9.5f} {row[7]:7.5f} "
              f"{moment(p, True):8.5f} {row[8]:9.5f} {row[9]:7.5f} {moment(p, False):8.5f}")  # fmt: skip
    # (a row: U, top, bottom, bulk, its s.d. and s.e., top - bulk and its s.e., bulk -
    # bottom and its s.e., the T1s)
    bulk = float(np.mean([row[3] for _, row, _ in runs]))
    for name, top, cols in (("top", True, (6, 7)), ("bottom", False, (8, 9))):
        d = np.array([row[cols[0]] for _, row, _ in runs])
        se = np.array([row[cols[1]] for _, row, _ in runs])
        m = np.array([moment(p, top) for _, _, p in runs])
        a, sa, C, sC, worst = fit(d, se, m)
        print(f"{name:>6}: a = {a:+.5f} +- {sa:.5f} ({100 * a / bulk:+.2f}% +- "
              f"{100 * sa / bulk:.2f}% of the mean bulk {bulk:.4f}), C = {C:.3f} +- {sC:.3f}, "
              f"{len(d)} windows, the farthest {worst:.2f} s.e. from the line")  # fmt: skip
        if len(paths) > 1:
            a, sa, Cs, worst = fit_per_run(d, se, m, [path for path, _, _ in runs])
            print(f"{'':>6}  one C a run: a = {a:+.5f} +- {sa:.5f} ({100 * a / bulk:+.2f}% +- "
                  f"{100 * sa / bulk:.2f}%), C = {' '.join(f'{c:.3f}' for c in Cs)}, the "
                  f"farthest {worst:.2f} s.e. from its line")  # fmt: skip


if __name__ == "__main__":
    main(sys.argv[1:])
