"""How far other correct runs, and a small physics change, move a scenario's results, in units
of the tolerances `froth golden record` derives for it (docs/golden.md, "Measured").

Two scenarios: froth's own tests/golden/relax_shear.froth (relax until 1e-2, then shear 0.2 at
rate 1: the derived rtol is 1e-2, from the relax) and the same foam relaxed for a time instead
(relax 0.5: pure dynamics, the derived rtol is `accuracy`, 1e-3). Each variant is run, and for
every number of every result |got - recorded| / max(rtol |recorded|, atol) is taken; the four
largest are printed, and any T1 count that changed. A ratio below 1 passes the check.

    PYTHONPATH=. python bench/golden_tolerances.py     # about a minute
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from froth import golden

REPO = Path(__file__).resolve().parent.parent
RELAX_SHEAR = (REPO / "tests/golden/relax_shear.froth").read_text()
DYNAMICS = (
    "voronoi 16 seed 2 area 0.09\nset progress off\nrelax 0.5\nshear 0.2 rate 1\n"
    "stress\nenergy\nt1\ninfo\n"
)


def run(text: str) -> golden.Run:
    path = Path("scenario.froth")
    path.write_text(text)
    return golden.run_script(path)


def ratios(got: golden.Run, ref: golden.Run) -> dict:
    data = golden.build(ref)
    worst: dict = {}
    for want, res in zip(data["results"], got.results, strict=True):
        for key, value in want["expected"].items():
            tol = want["tolerance"].get(key)
            where = f"{want['command']}.{key}"
            if key in ("t1", "t1_total", "count") and res.get(key) != value:
                worst[where + " (count)"] = (value, res.get(key))
            if key == "accuracy" or not isinstance(tol, dict) or "rtol" not in tol:
                continue  # the setting itself, exact keys
            pairs = (
                zip(value, res[key], strict=True)
                if isinstance(value, list)
                else [(value, res[key])]
            )
            for a, b in pairs:
                if a is None or b is None:
                    continue
                r = abs(a - b) / max(tol["rtol"] * abs(a), tol["atol"])
                worst[where] = max(worst.get(where, 0.0), r)
    return worst


def report(label: str, worst: dict) -> None:
    top = sorted(((v, k) for k, v in worst.items() if not isinstance(v, tuple)), reverse=True)
    counts = {k: v for k, v in worst.items() if isinstance(v, tuple)}
    shown = ", ".join(f"{k} {v:.2g}" for v, k in top[:4])
    print(f"  {label}: {shown}" + (f"; T1 counts changed {counts}" if counts else ""), flush=True)


def with_setting(text: str, line: str) -> str:
    return text.replace("set progress off", "set progress off\n" + line)


def main() -> None:
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            print("relax_shear (derived rtol 1e-2 from relax until 1e-2):")
            ref = run(RELAX_SHEAR)
            for label, text in [
                ("accuracy 1e-4", with_setting(RELAX_SHEAR, "set accuracy 1e-4")),
                ("relax until 1e-3", RELAX_SHEAR.replace("until 1e-2", "until 1e-3")),
                ("E_hat 1.01 (physics)", with_setting(RELAX_SHEAR, "set E_hat 1.01")),
            ]:
                report(label, ratios(run(text), ref))
            print("relax 0.5 then shear (derived rtol 1e-3 from accuracy):")
            ref = run(DYNAMICS)
            for label, text in [
                ("accuracy 1e-4", with_setting(DYNAMICS, "set accuracy 1e-4")),
                ("accuracy 3e-4", with_setting(DYNAMICS, "set accuracy 3e-4")),
                ("integrator explicit", with_setting(DYNAMICS, "set integrator explicit")),
                ("E_hat 1.01 (physics)", with_setting(DYNAMICS, "set E_hat 1.01")),
            ]:
                report(label, ratios(run(text), ref))
        finally:
            os.chdir(here)


if __name__ == "__main__":
    main()
