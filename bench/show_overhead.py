"""What the live view (`show`) costs a run: `shear 1 rate 1` (or --strain S) on the 64-bubble quickstart foam
(`voronoi 64 seed 1 area 0.09`, `relax until 1e-2`) timed with and without `show`, under a
virtual X server (Debian's xvfb; bench/xvfb.py) or the display in DISPLAY (--display).

    python bench/show_overhead.py [--repeats 5] [--strain 1] [--display]

Prints one JSON line: the median wall time of the shear without and with the window, their
ratio, and the view's own accounting (redraws, the seconds they and the event handling
took). The runs alternate (without, with, without, ...) so a load that changes on a shared
machine hits both alike; each starts from the same relaxed foam.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from xvfb import virtual_display  # noqa: E402  (bench/ is not a package)

import froth  # noqa: E402


def one(base, show: bool, strain: float) -> tuple[float, dict]:
    s = froth.Session(out=io.StringIO(), err=io.StringIO())
    s.set_foam(base.copy())
    if show:
        why = s.show(True)
        if why:
            raise SystemExit(f"no window: {why}")
    t0 = time.perf_counter()
    s.shear(strain, rate=1.0)
    s.redraw()  # what the interpreter does after the command
    wall = time.perf_counter() - t0
    view = {}
    if s.view is not None:
        view = {"draws": s.view.draws, "view_seconds": s.view.draw_seconds}
    s.close()
    return wall, view


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--strain", type=float, default=1.0, help="the shear's strain (rate 1)")
    ap.add_argument("--display", action="store_true", help="use DISPLAY, not a new Xvfb")
    args = ap.parse_args(argv)

    def measure() -> dict:
        s = froth.Session(out=io.StringIO(), err=io.StringIO())
        s.voronoi(64, seed=1, area=0.09)
        s.relax(until=1e-2)
        base = s.foam.copy()
        one(base, False, args.strain)  # warm: the kernels' first call, matplotlib's first window
        one(base, True, args.strain)
        plain, shown, views = [], [], []
        for _ in range(args.repeats):
            plain.append(one(base, False, args.strain)[0])
            wall, view = one(base, True, args.strain)
            shown.append(wall)
            views.append(view)
        p, w = statistics.median(plain), statistics.median(shown)
        return {
            "command": f"shear {args.strain:g} rate 1 (64 bubbles)",
            "repeats": args.repeats,
            "without_show_s": round(p, 4),
            "with_show_s": round(w, 4),
            "ratio": round(w / p, 4),
            "draws": [v["draws"] for v in views],
            "view_seconds": [round(v["view_seconds"], 4) for v in views],
        }

    if args.display:
        print(json.dumps(measure()))
        return 0
    with virtual_display() as (display, _fb):
        os.environ["DISPLAY"] = display
        print(json.dumps(measure()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
