"""How the T2s of a coarsening run go (docs/coarsening.md, "A triangle whose film shrinks
away"): each T2 of ``froth.kernel.run.Run._vanish`` is put under the rule that picked it (below
the area threshold, a lens below its threshold, squeezed by a T1 (t2.squeezed), or a film
shrunk below l_min whose T1 is refused (t2.collapsed)), and for the collapsed ones the
bubble's area over its target and over the two thresholds, and its shortest film over
l_min, at the moment it went; and how often a triangle above the lens threshold (which the
rule leaves) has a film below l_min at a check's end. In-process (the same kernel as `froth run`), default settings
but `set diffusion 0.1`; `--off` runs without t2.collapsed (the stop it mends).

    python scripts/coarsening/collapsed.py channel2       # voronoi 200 seed 2 channel 1
    python scripts/coarsening/collapsed.py torus --off    # voronoi 200 seed 1, without the rule
    python scripts/coarsening/collapsed.py v1000          # voronoi 1000 seed 1 area 0.09, E_hat 0
"""

from __future__ import annotations

import argparse
import io
import sys
import time
from collections import Counter
from pathlib import Path

SCENES = {
    "channel2": ("voronoi 200 seed 2 area 0.01 channel 1", 10),
    "torus": ("voronoi 200 seed 1 area 0.01", 15),
    # the speed check of docs/coarsening.md ("Not done yet"): the scaling runs' settings
    "v1000": ("voronoi 1000 seed 1 area 0.09\nset E_hat 0", 3),
}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("scene", choices=sorted(SCENES))
    p.add_argument("--off", action="store_true", help="without t2.collapsed")
    a = p.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
    import numpy as np

    from froth.errors import FrothError
    from froth.interp.session import Session
    from froth.kernel import t2
    from froth.mesh.geometry import bubble_areas, film_lengths

    l_min = [0.0]
    routes: Counter = Counter()
    rows = []
    collapsed, real_t2 = t2.collapsed, t2.t2
    if a.off:
        t2.collapsed = lambda foam, l: []

    def watched(foam, b):
        area = float(bubble_areas(foam)[b])
        sides = int(foam.bubble_start[b + 1] - foam.bubble_start[b])
        lm = l_min[0]
        if sides == 2:
            routes["lens"] += 1
        elif area < t2.area_threshold(lm):
            routes["below the threshold"] += 1
        elif b in t2.squeezed(foam, lm):
            routes["squeezed"] += 1
        elif b in collapsed(foam, lm):
            routes["collapsed"] += 1
            films = foam.bubble_film[foam.bubble_start[b] : foam.bubble_start[b + 1]]
            rows.append((float(foam.time), area / float(foam.target_area[b]),
                         area / t2.area_threshold(lm), area / t2.lens_threshold(lm),
                         float(film_lengths(foam)[films].min()) / lm))  # fmt: skip
        else:
            routes["early (kernel's pick)"] += 1
        return real_t2(foam, b)

    t2.t2 = watched
    from froth.kernel import run

    above = []  # a triangle above the lens threshold with a film below l_min, at a check's end
    vanish = run.Run._vanish

    def checked(self):
        out = vanish(self)
        f, lm = self.foam, l_min[0]
        sides, areas, length = np.diff(f.bubble_start), bubble_areas(f), film_lengths(f)
        big = (sides == 3) & (f.target_area > 0.0) & (areas >= t2.lens_threshold(lm))
        for b in np.flatnonzero(big):
            m = float(length[f.bubble_film[f.bubble_start[b] : f.bubble_start[b + 1]]].min())
            if m < lm:
                above.append(m / lm)
        return out

    run.Run._vanish = checked
    scene, relaxes = SCENES[a.scene]
    s = Session(out=io.StringIO(), err=io.StringIO())
    s.run(f"set progress off\n{scene}\nset diffusion 0.1\n")
    l_min[0] = float(s.settings.l_min)
    t0 = time.process_time()
    try:
        for _ in range(relaxes):
            s.run("relax 0.2\n")
            print(f"t = {s.foam.time:.2f}: {s.foam.n_bubbles} bubbles", flush=True)
    except FrothError as e:
        print(f"stopped: {str(e)[:300]}")
    print(f"{scene}, set diffusion 0.1, l_min {l_min[0]:g}: T2s {dict(routes)}; "
          f"{time.process_time() - t0:.1f} s of CPU")  # fmt: skip
    if above:
        print(f"  above the lens threshold with a film below l_min at a check's end: "
              f"{len(above)} times, the film down to {min(above):.3g} l_min")  # fmt: skip
    if rows:
        r = np.array(rows)
        for k, name in enumerate(("area / target", "area / T2 threshold",
                                  "area / lens threshold", "shortest film / l_min"), 1):  # fmt: skip
            print(f"  collapsed: {name}: {r[:, k].min():.3g} - {r[:, k].max():.3g} "
                  f"(median {np.median(r[:, k]):.3g})")  # fmt: skip
        print(f"  first at t = {r[0, 0]:.4f}")
    s.close()


if __name__ == "__main__":
    main()
