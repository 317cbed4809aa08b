"""The Pareto picture of bench/tradeoff.py's rows: wall time against error, per quantity.

python bench/tradeoff.py --json > rows.jsonl
python bench/tradeoff_plot.py rows.jsonl docs/img/tradeoff.png
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter  # noqa: E402

PANELS = [("s31", "G"), ("s31", "sigma_Y"), ("s4", "G1"), ("s4", "G2")]
LABEL = {"G": "G", "sigma_Y": "σ_Y", "G1": "G′", "G2": "G″"}


def main(argv) -> int:
    rows = [json.loads(line) for line in open(argv[0]) if line.strip()]
    spread = {r["section"]: r["spread_between_seeds"] for r in rows if "spread_between_seeds" in r}
    ref_wall = defaultdict(list)
    for r in rows:
        if r.get("integrator") == "explicit" and r.get("dt") == 1e-4 and "wall_s" in r:
            ref_wall[r["section"]].append(r["wall_s"])
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8))
    for ax, (section, key) in zip(axes, PANELS, strict=True):
        pts = defaultdict(list)
        for r in rows:
            if r.get("section") == section and f"err_{key}" in r and r.get("l_max", 0.12) == 0.12:
                pts[r["accuracy"]].append((r["wall_s"], max(r[f"err_{key}"], 1e-6)))
        for acc, p in sorted(pts.items()):
            w = sorted(x for x, _ in p)[len(p) // 2]
            e = sorted(y for _, y in p)[len(p) // 2]
            ax.scatter([x for x, _ in p], [y for _, y in p], s=12, alpha=0.5)
            ax.annotate(f"{acc:g}", (w, e), fontsize=8)
        if ref_wall[section]:
            ax.axvline(sorted(ref_wall[section])[len(ref_wall[section]) // 2], color="k", ls=":",
                       label="explicit dt 1e-4 (reference)")  # fmt: skip
        if section in spread and key in spread[section]:
            ax.axhline(spread[section][key], color="r", ls="--", label="seed-to-seed spread")
        ax.set_xscale("log")
        ax.set_yscale("log")
        # wall times span one decade or two: plain numbers at 1, 2, 5 x 10^k, no minor labels
        ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel(f"relative error of {LABEL[key]}")
        ax.set_title(f"{'section 3.1, rate 1' if section == 's31' else 'section 4, ω = 1'}: "
                     f"{LABEL[key]}", fontsize=9)  # fmt: skip
    axes[0].legend(fontsize=7)
    fig.suptitle(
        "rkc at each accuracy (labels; seeds 1-3) against the explicit scheme", fontsize=10
    )
    fig.tight_layout()
    fig.savefig(argv[1], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
