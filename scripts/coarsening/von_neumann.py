"""Compare each bubble's area change with von Neumann's law, from the lines
scripts/coarsening/von_neumann.froth prints (docs/coarsening.md):

    froth run scripts/coarsening/von_neumann.froth --quiet | python scripts/coarsening/von_neumann.py

Prints, by side number n, the measured mean dA/dt / ((pi/3) K gamma) against n - 6, and the
worst bubble's error |dA/dt - (pi/3) K gamma (n - 6)| / ((pi/3) K gamma max(|n - 6|, 1)):
relative for n != 6, in units of one side's rate for hexagons (whose law is 0).
"""

from __future__ import annotations

import math
import sys


def table(text: str) -> tuple[list[tuple[int, int, float]], float, float]:
    """(id, sides, dA/dt) per bubble, K and T, from the script's printed lines."""
    before: dict[int, tuple[int, float]] = {}
    after: dict[int, tuple[int, float]] = {}
    K = T = math.nan
    for line in text.splitlines():
        w = line.split()
        if len(w) == 4 and w[0] in ("before", "after"):
            (before if w[0] == "before" else after)[int(w[1])] = (int(w[2]), float(w[3]))
        elif len(w) == 4 and w[0] == "K" and w[2] == "T":
            K, T = float(w[1]), float(w[3])
    rows = []
    for i, (n, a0) in sorted(before.items()):
        n1, a1 = after[i]
        if n1 != n:
            raise SystemExit(f"bubble {i} changed its sides during the measurement ({n} -> {n1})")
        rows.append((i, n, (a1 - a0) / T))
    return rows, K, T


def errors(rows, K: float, gamma: float = 1.0) -> list[float]:
    unit = math.pi / 3.0 * K * gamma
    return [abs(rate - unit * (n - 6)) / (unit * max(abs(n - 6), 1)) for _, n, rate in rows]


def main() -> None:
    rows, K, T = table(sys.stdin.read())
    unit = math.pi / 3.0 * K
    err = errors(rows, K)
    print(f"K = {K:g}, T = {T:g}, {len(rows)} bubbles")
    print(" n  bubbles  <dA/dt>/((pi/3) K gamma)  law (n-6)  worst error")
    for n in sorted({n for _, n, _ in rows}):
        sel = [(r, e) for (_, m, r), e in zip(rows, err, strict=True) if m == n]
        mean = sum(r for r, _ in sel) / len(sel) / unit
        print(f"{n:2d}  {len(sel):7d}  {mean:24.4f}  {n - 6:9d}  {max(e for _, e in sel):10.4f}")
    print(f"worst bubble: {max(err):.4f}")


if __name__ == "__main__":
    main()
