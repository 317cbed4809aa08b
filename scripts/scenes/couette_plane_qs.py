"""The quasi-static plane Couette run's table (`froth run scripts/scenes/couette_plane_qs.froth`,
stderr) as a summary and a stress-strain picture (docs/scenes.md, "Plane Couette",
"Quasi-static"): the worst and mean (top - bulk) / bulk and (bottom - bulk) / bulk over the
steps, the bulk stress's peak and its mean over the second half of the strain, the T1s, and
the three stresses against the strain.

    froth run scripts/scenes/couette_plane_qs.froth 2> qs.txt
    python scripts/scenes/couette_plane_qs.py qs.txt docs/img/scenes_couette_plane_qs.png
"""

from __future__ import annotations

import re
import sys

import numpy as np

ROW = re.compile(r"^\s*(\d+)\s+" + r"\s+".join([r"(-?[\d.e+-]+)"] * 7) + r"\s+(\d+)$")


def main(table: str, png: str | None = None) -> None:
    rows = np.array([[float(x) for x in m.groups()] for ln in open(table) if (m := ROW.match(ln))])
    strain, top, bot, bulk, t1 = rows[:, 2], rows[:, 3], rows[:, 4], rows[:, 5], rows[:, 8]
    rel_top, rel_bot = rows[:, 6], rows[:, 7]  # (the script's own, from the unrounded)
    print(f"{len(rows) - 1} steps to a strain of {strain[-1]:.4g}, {int(t1[-1] - t1[0])} T1s")
    for name, r in (("top", rel_top), ("bottom", rel_bot)):
        print(f"({name} - bulk) / bulk: mean {np.mean(r):+.3e}, worst {r[np.argmax(np.abs(r))]:+.3e}"
              f", mean |.| {np.mean(np.abs(r)):.3e}")  # fmt: skip
    half = strain >= strain[-1] / 2
    print(f"bulk: peak {bulk.max():.5f} at strain {strain[np.argmax(bulk)]:.4f}; over strain "
          f">= {strain[-1] / 2:.3g}: mean {bulk[half].mean():.5f}, s.d. {bulk[half].std():.5f}")  # fmt: skip
    if png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6.4, 3.6))
        ax.plot(strain, bulk, "-", color="k", lw=2.5, label="bulk (Eq. 7)")
        ax.plot(strain, top, "--", color="tab:red", lw=1.2, label="top wall, -fx / L")
        ax.plot(strain, bot, ":", color="tab:blue", lw=1.2, label="bottom wall, fx / L")
        ax.set_xlabel("strain (top wall's travel / W)")
        ax.set_ylabel("shear stress (Eq. 7's units)")
        ax.set_title("Quasi-static plane Couette: 240 bubbles, steps of 0.05 d, relax until")
        ax.legend(loc="lower right")
        fig.tight_layout()
        fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main(*sys.argv[1:])
