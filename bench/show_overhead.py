"""What the live view (`show`) costs a run: `shear 1 rate 1` (or --strain S) on the 64-bubble quickstart foam
(`voronoi 64 seed 1 area 0.09`, `relax until 1e-2`) timed with and without `show`, under a
virtual X server (Debian's xvfb; bench/xvfb.py) or the display in DISPLAY (--display).

    python bench/show_overhead.py [--repeats 5] [--strain 1] [--display]

Prints one JSON line: the median wall time of the shear without and with the window, their
ratio, the same ratio between two runs without (the machine's noise), the view's own accounting within the run (redraws, the seconds they and the event
handling took) and the redraw after it (what the end of a REPL line or `Session.run` adds,
outside the run). The runs alternate (without, with, without, ...) so a load that changes on a shared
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
        s.view.rest()  # as Session.run does before a line of the REPL or a script
        seconds0, draws0 = s.view.draw_seconds, s.view.draws
    t0 = time.perf_counter()
    s.shear(strain, rate=1.0)
    wall = time.perf_counter() - t0
    view = {}
    if s.view is not None:
        v = s.view
        view = {"draws": v.draws - draws0, "view_seconds": v.draw_seconds - seconds0}
        t1 = time.perf_counter()
        s.redraw(force=True)  # what the end of the line does (Session.run)
        view["after_s"] = time.perf_counter() - t1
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
        plain, again, shown, views = [], [], [], []
        for _ in range(args.repeats):  # without, with, without: the noise of the machine too
            plain.append(one(base, False, args.strain)[0])
            wall, view = one(base, True, args.strain)
            shown.append(wall)
            views.append(view)
            again.append(one(base, False, args.strain)[0])
        p, w = statistics.median(plain), statistics.median(shown)
        q = statistics.median(again)
        return {
            "command": f"shear {args.strain:g} rate 1 (64 bubbles)",
            "repeats": args.repeats,
            "without_show_s": round(p, 4),
            "with_show_s": round(w, 4),
            "ratio": round(w / p, 4),
            "noise_ratio": round(q / p, 4),  # the second run without over the first
            "in_run_view_fraction": round(
                statistics.median(v["view_seconds"] / t for v, t in zip(views, shown, strict=True)),
                4,
            ),
            "draws_in_run": [v["draws"] for v in views],
            "view_seconds_in_run": [round(v["view_seconds"], 4) for v in views],
            "redraw_after_s": [round(v["after_s"], 4) for v in views],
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
