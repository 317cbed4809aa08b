"""quickstart: make a Voronoi foam, relax it, shear it, write a CSV and a picture.

    python scripts/quickstart.py [OUTPUT_DIR]

The same as scripts/quickstart.froth, through the Python API: each `Session` method is what
the command of the same name calls, and returns the dict the command prints.
"""

from __future__ import annotations

import sys
from pathlib import Path

import froth
from froth import analysis
from froth.mesh import geometry


def main(out_dir: str = ".") -> int:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = out / "quickstart.csv", out / "quickstart_foam.png"

    with froth.Session() as s:
        s.settings.progress = False
        s.voronoi(64, seed=1, area=0.09)
        s.relax(until=1e-2)
        info = s.info()
        print(f"foam: {info['bubbles']} bubbles, {info['films']} films, mu2 = {info['mu2']:.3f}")

        s.record(csv_path)  # stream rows to the CSV while shearing
        s.shear(1.0, rate=1.0)
        s.record(None)

        series = s.series  # numpy arrays of the shear just recorded
        G, err = analysis.modulus(series["strain"], series["sxy"])
        sigma_m, strain_m = analysis.max_stress(series["strain"], series["sxy"])
        stress = geometry.stress(s.foam, s.settings.E_hat)
        print(
            f"after strain {stress['strain']:.2f}: sxy = {stress['sxy']:.4f}, gamma_av = {stress['gamma_av']:.3f}"
        )
        print(
            f"G = {G:.4f} +- {err:.4f}; overshoot sigma_M = {sigma_m:.4f} at strain {strain_m:.3f}"
        )
        print(f"T1s so far: {len(s.foam.t1_log)}; points (numpy): {s.foam.pos.shape}")

        s.plot(png_path)
    print(f"wrote {csv_path} and {png_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:2]))
