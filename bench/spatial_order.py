"""Spatial order of the discretisation on cases with an analytic (or a clean) answer (docs/convergence.md, section 1b).

A standalone numpy model of froth's right-hand side (docs/physics.md, Eqs. 1 and 4 with
E_hat = 0, vertex_pressure on, fixed bubble pressures instead of the gas law), on a
"Y": three films from one free vertex V to three fixed ends E_k = R0 (cos th_k, sin th_k),
th_k = 90 + 120 k degrees, between three sectors ("bubbles") b_k (between film k and film k+1,
each closed by the straight line E_k E_k+1) with fixed pressures P_k. Film k separates b_k (on
its left, going from V outwards) from b_k-1 and has the signed curvature
kappa_k = (P_k - P_k-1) / gamma.

Interior points: lam h v_n = F.n + F_P.n with h = (l- + l+)/2, n normal to the chord p+ - p-
(exactly the kernel's law). The vertex: M v = F + F_P with a choice of the vertex drag M:

* ``paper``: M = lam (sum_i l_i) I, froth's Eq. 4;
* ``half``:  M = lam (sum_i l_i / 2) I, the trapezoid weight (half of each first segment);
* ``normal``: M = lam sum_i (l_i / 2) n_i n_i^T, the trapezoid weight of a film's normal-only
  drag (the films drag the vertex only across themselves, as they drag their interior points).

Cases:

* ``static``: the equilibrium with P = (0, 1.5, -1), R0 = 0.48 (kappa = 1, 1.5, -2.5). The exact
  answer: three circle arcs meeting at 120 degrees (tangents), found by solving sum_k t_k(V) = 0.
  Errors of the vertex position and of the film lengths at l = 0.12, 0.06, 0.03, 0.015.
  Slow (the paper drag relaxes over millions of steps at l = 0.015; minutes to hours), and the
  discrete rest state is not unique: interior points move only normally (E_hat = 0), so their
  spacing at rest depends on the path. Measured at l = 0.12, 0.06 (drag normal): vertex error
  2.38e-3, 0.99e-3, film length error 7.0e-3, 3.0e-3 (order 1.3, pre-asymptotic).
* ``dynamic`` (default): the same Y started from straight films with the vertex at the origin;
  the vertex position at t = T = 0.01 at the same levels, one common dt, and the Richardson
  order from successive differences. (A fifth level, l = 0.0075, is not used: without
  remeshing its first segments, shorter than the vertex's travel, collapse, and its result
  moves with dt.)

    python bench/spatial_order.py                  # the dynamic case, three drag laws (~3 s)
    python bench/spatial_order.py --json
    python bench/spatial_order.py --case static    # slow, see above
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
from scipy.optimize import fsolve

R0 = 0.48
PRESSURES = (0.0, 0.6, -0.4)
THETA = [math.radians(90 + 120 * k) for k in range(3)]
LEVELS = (0.12, 0.06, 0.03, 0.015)


def rot_cw(x):
    return np.stack([x[..., 1], -x[..., 0]], axis=-1)


class Y:
    """Three films of n segments each: points[0] the vertex, then film k's interior points,
    then the three fixed ends."""

    def __init__(self, n: int, pressures=PRESSURES, vertex=(0.0, 0.0), gamma=1.0, lam=1.0):
        self.n = n
        self.P = np.asarray(pressures, float)
        self.gamma, self.lam = gamma, lam
        self.ends = np.array([[R0 * math.cos(t), R0 * math.sin(t)] for t in THETA])
        V = np.asarray(vertex, float)
        s = np.linspace(0.0, 1.0, n + 1)[1:-1, None]
        self.V = V.copy()
        self.films = [V + s * (e - V) for e in self.ends]  # interior points, V -> E

    def polyline(self, k):
        return np.vstack([self.V[None], self.films[k], self.ends[k][None]])

    def kappa(self):
        return [(self.P[k] - self.P[k - 1]) / self.gamma for k in range(3)]

    def velocities(self, drag="paper"):
        g, lam = self.gamma, self.lam
        FV = np.zeros(2)
        MV = np.zeros((2, 2))
        vf = []
        for k in range(3):
            q = self.polyline(k)
            d = np.diff(q, axis=0)
            ln = np.hypot(d[:, 0], d[:, 1])
            u = d / ln[:, None]
            dp = self.P[k] - self.P[k - 1]  # left minus right, going from V outwards
            # interior points j = 1..n-1: F = g (u_j - u_j-1), F_P = 0.5 dp rot_cw(q+ - q-)
            F = g * (u[1:] - u[:-1])
            chord = q[2:] - q[:-2]
            # area gradient of the left bubble at an interior point is 0.5 rot_cw(q- - q+)
            # for a ccw polygon traversed ... the sign is fixed below by the film's bulge test
            Fp = 0.5 * dp * rot_cw(chord)
            t = chord / np.hypot(chord[:, 0], chord[:, 1])[:, None]
            nrm = np.stack([-t[:, 1], t[:, 0]], axis=1)
            h = 0.5 * (ln[1:] + ln[:-1])
            fn = np.sum((F + Fp) * nrm, axis=1)
            vf.append(nrm * (fn / (lam * h))[:, None])
            # vertex: pull of the first segment and its share of the pressure force
            FV += g * u[0] + 0.5 * dp * rot_cw(q[1] - q[0])
            if drag == "paper":
                MV += lam * ln[0] * np.eye(2)
            elif drag == "half":
                MV += lam * 0.5 * ln[0] * np.eye(2)
            elif drag == "normal":
                n0 = np.array([-u[0, 1], u[0, 0]])
                MV += lam * 0.5 * ln[0] * np.outer(n0, n0)
            else:
                raise ValueError(drag)
        vV = np.linalg.solve(MV, FV)
        return vV, vf

    def step(self, dt, drag="paper"):
        vV, vf = self.velocities(drag)
        self.V = self.V + dt * vV
        for k in range(3):
            self.films[k] = self.films[k] + dt * vf[k]
        return max(np.abs(vV).max(), max(np.abs(v).max() for v in vf))

    def lengths(self):
        out = []
        for k in range(3):
            d = np.diff(self.polyline(k), axis=0)
            out.append(float(np.hypot(d[:, 0], d[:, 1]).sum()))
        return out


def arc(V, E, kappa):
    """Unit tangent at V and length of the arc from V to E with signed curvature kappa
    (positive: turning left)."""
    c = E - V
    L = math.hypot(*c)
    e = c / L
    if abs(kappa) < 1e-15:
        return e, L
    phi = math.asin(max(-1.0, min(1.0, kappa * L / 2)))
    cs, sn = math.cos(-phi), math.sin(-phi)
    t = np.array([cs * e[0] - sn * e[1], sn * e[0] + cs * e[1]])
    return t, 2 * phi / kappa


def exact(pressures=PRESSURES, gamma=1.0):
    y = Y(2, pressures, gamma=gamma)
    kap = y.kappa()

    def f(V):
        return sum(arc(V, y.ends[k], kap[k])[0] for k in range(3))

    V = fsolve(f, np.zeros(2), xtol=1e-15)
    return V, [arc(V, y.ends[k], kap[k])[1] for k in range(3)]


def relax(n, drag, tol=1e-10, pressures=PRESSURES):
    y = Y(n, pressures)
    l = R0 / n
    dt = 0.12 * l * l
    steps = 0
    while steps < 2_000_000 and y.step(dt, drag) >= tol:
        steps += 1
    return y, steps


def static_case(drags=("paper", "half", "normal")):
    Vx, Lx = exact()
    rows = []
    for drag in drags:
        for lm in LEVELS:
            n = round(R0 / lm)
            y, steps = relax(n, drag)
            ev = float(np.hypot(*(y.V - Vx)))
            eL = max(abs(a - b) / b for a, b in zip(y.lengths(), Lx, strict=True))
            rows.append(dict(drag=drag, l=R0 / n, steps=steps, vertex_error=ev, length_error=eL))
    return dict(exact_vertex=Vx.tolist(), exact_lengths=Lx, rows=rows)


def run_to(n, drag, T, dt):
    y = Y(n)
    steps = round(T / dt)
    for _ in range(steps):
        y.step(dt, drag)
    return y


def dynamic_case(T=0.01, drags=("paper", "half", "normal"), levels=LEVELS):
    """The vertex position at t = T at each level (one common dt, stable on the finest), the
    successive differences and the Richardson order p = log2(|V_h - V_h/2| / |V_h/2 - V_h/4|)."""
    dt = 0.1 * levels[-1] ** 2
    dt = T / math.ceil(T / dt)
    out = {"T": T, "dt": dt, "levels": list(levels)}
    for drag in drags:
        Vs = [run_to(round(R0 / lm), drag, T, dt).V for lm in levels]
        d = [float(np.hypot(*(Vs[i] - Vs[i + 1]))) for i in range(len(Vs) - 1)]
        p = [math.log2(d[i] / d[i + 1]) for i in range(len(d) - 1)]
        out[drag] = {"vertex": [v.tolist() for v in Vs], "diff": d, "p_richardson": p}
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--case", choices=("static", "dynamic"), default="dynamic")
    a = ap.parse_args()
    res = static_case() if a.case == "static" else dynamic_case()
    if a.json:
        print(json.dumps(res, indent=1))
        return
    if a.case == "static":
        for r in res["rows"]:
            print(
                f"{r['drag']:7s} l={r['l']:.4f}  vertex {r['vertex_error']:.3e}  "
                f"length {r['length_error']:.3e}"
            )
        return
    print(f"T = {res['T']}, dt = {res['dt']:.3g}, l = {res['levels']}")
    for drag in ("paper", "half", "normal"):
        r = res[drag]
        print(
            f"{drag:7s} |V_h - V_h/2| = "
            + ", ".join(f"{x:.3e}" for x in r["diff"])
            + "   p = "
            + ", ".join(f"{x:.2f}" for x in r["p_richardson"])
        )


if __name__ == "__main__":
    main()
