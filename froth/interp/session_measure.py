"""The Session's measurements and analyses: ``stress``, ``energy``, ``areas``, ``info`` and
``t1``, ``t2`` of the current foam; ``modulus``, ``yield_`` and ``moduli`` of the recorded series.

A mixin of ``froth.interp.session.Session`` (which it does not import, so the two modules
make no cycle): it reads the session's foam (``need_foam``), ``settings``, ``series_by_kind``
and ``oscillation``. Each method returns the result dict its command prints.
"""

from __future__ import annotations

import math

import numpy as np

from froth import analysis
from froth.errors import FrothError
from froth.lang import quantities
from froth.mesh import geometry


class SessionMeasurements:
    """Session methods that measure the foam or analyse its series (see the module)."""

    def stress(self) -> dict:
        foam = self.need_foam()
        return {"command": "stress", **geometry.stress(foam, float(self.settings.E_hat))}

    def energy(self) -> dict:
        foam = self.need_foam()
        film = geometry.energy(foam, float(self.settings.E_hat))
        if not foam.quantities:
            return {"command": "energy", "energy": film}
        # Surface Evolver's total_energy: the films' and the `energy` quantities'; every
        # quantity's value beside it under its name (froth.lang.quantities)
        values = {q["name"]: quantities.value(foam, q) for q in foam.quantities}
        total = film + sum(values[q["name"]] for q in foam.quantities if q["type"] == "energy")
        return {"command": "energy", "energy": total, "film_energy": film, **values}

    def areas(self) -> dict:
        foam = self.need_foam()
        a = geometry.bubble_areas(foam)
        target = np.asarray(foam.target_area, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            err = np.where(target > 0, np.abs(a - target) / target, np.nan)
        return {
            "command": "areas",
            "areas": a.tolist(),
            "target": target.tolist(),
            "mean": float(a.mean()) if len(a) else math.nan,
            "mu2": geometry.mu2(a),
            "max_area_error": float(np.nanmax(err)) if np.any(np.isfinite(err)) else math.nan,
        }

    def info(self) -> dict:
        foam = self.need_foam()
        a = geometry.bubble_areas(foam) if foam.n_bubbles else np.zeros(0)
        # the area the stress is divided by (froth.kernel.run): a torus's cell; with walls (a
        # channel's torus is not its foam) the region they bound, which the bubbles fill
        box = foam.box_area if foam.constraints is None else float(a.sum())
        return {
            "command": "info",
            "vertices": foam.n_vertices,
            "films": foam.n_films,
            "bubbles": foam.n_bubbles,
            "points": foam.n_points,
            "segments": foam.n_segments,
            "euler": foam.euler,
            "torus": foam.torus,
            "box_area": box,
            "total_area": float(a.sum()),
            "mean_area": geometry.mean_area(foam),
            "mu2": geometry.mu2(a),
            "surfactant_mass": geometry.surfactant_mass(foam),
            "time": float(foam.time),
            "strain": float(foam.strain),
            "t1": len(foam.t1_log),
            "t2": len(foam.t2_log),
            # how the next relax/shear/oscillate will step (docs/physics.md)
            "integrator": self.settings.integrator,
            "accuracy": float(self.settings.accuracy),
        }

    def t1(self) -> dict:
        foam = self.need_foam()
        events = [
            {
                "time": float(e.time),
                "strain": float(e.strain),
                # ids as `film[i]` and `bubble[i]` take them (1-based), as everywhere a
                # user sees an element; the kernel's log keeps its 0-based indices
                "film": int(e.film) + 1,
                "lost": [int(b) + 1 for b in e.lost],
                "gained": [int(b) + 1 for b in e.gained],
                # where (the film's midpoint at the swap; not wrapped into a torus's box)
                "x": float(e.x),
                "y": float(e.y),
            }
            for e in foam.t1_log
        ]
        return {"command": "t1", "count": len(events), "events": events}

    def t2(self) -> dict:
        foam = self.need_foam()
        events = [
            {
                "time": float(e.time),
                "strain": float(e.strain),
                # 1-based ids of the bubbles as they were when it went (the kernel's log
                # keeps 0-based indices before the T2's renumbering; -1: the outside, 0 here)
                "bubble": int(e.bubble) + 1,
                "area": float(e.area),
                "neighbours": [int(b) + 1 for b in e.neighbours],
            }
            for e in foam.t2_log
        ]
        return {"command": "t2", "count": len(events), "events": events}

    # ---------------------------------------------------------------- analysis
    def _shear_series(self, what: str) -> dict[str, np.ndarray]:
        s = self.series_by_kind.get("shear")
        if s is None or len(s["t"]) == 0:
            raise FrothError(
                f"{what} needs a recorded shear", hint="run `shear STRAIN rate R` first"
            )
        return s

    def modulus(self, window: tuple[float, float] = (0.05, 0.35)) -> dict:
        s = self._shear_series("modulus")
        G, stderr = analysis.modulus(s["strain"], s["sxy"], window=window)
        out = {"command": "modulus", "G": G, "stderr": stderr, "window": list(window)}
        try:
            Gu, eu = analysis.modulus(s["strain"], s["sxy_uniform"], window=window)
            out.update(G_uniform=Gu, stderr_uniform=eu)
        except FrothError:
            pass
        return out

    def yield_(self, after: float = 3.0) -> dict:
        s = self._shear_series("yield")
        sigma_M, strain_M = analysis.max_stress(s["strain"], s["sxy"])
        sigma_Y, std = analysis.yield_stress(s["strain"], s["sxy"], after=after)
        return {
            "command": "yield",
            "sigma_M": sigma_M,
            "strain_M": strain_M,
            "sigma_Y": sigma_Y,
            "std": std,
            "after": after,
        }

    def moduli(self) -> dict:
        s = self.series_by_kind.get("oscillate")
        if s is None or self.oscillation is None or len(s["t"]) == 0:
            raise FrothError(
                "moduli needs a recorded oscillation", hint="run `oscillate AMP FREQ cycles N`"
            )
        amp, omega = self.oscillation["amp"], self.oscillation["omega"]
        t = s["t"] - self.oscillation["t0"]
        G1, G2 = analysis.moduli(t, s["sxy"], amp, omega)
        G1f, G2f = analysis.moduli_fit(t, s["sxy"], amp, omega)
        return {
            "command": "moduli",
            "G1": G1,
            "G2": G2,
            "G1_fit": G1f,
            "G2_fit": G2f,
            "amp": amp,
            "omega": omega,
        }
