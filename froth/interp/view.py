"""The live view (``show``): a window that redraws the foam and the stress curve as runs go.

A ``LiveView`` owns one matplotlib Figure on the Tk backend (TkAgg: tkinter comes with
Python, so no extra is needed): the foam on the left, films coloured by tension as
``froth.plot.plot_foam`` colours them (the box dashed, bubble ids with ``show ids``), and the
recorded series' σxy on the right (against strain in a shear, against time otherwise).

The kernel draws nothing (it may not import matplotlib): the Session hands the protocols a
callable for their chunk boundaries (the one the checkpoints use), which calls ``update``
here. The view keeps an account of the wall time it takes (redraws, and letting the window
handle its events) since its clock started (``rest``: each line of the REPL, each text given
to ``Session.run``): ``update`` redraws at most every ``interval`` seconds, and only when one
more redraw, costing MARGIN (2) times what the last one did, keeps that account within FRACTION (5%) of the
wall time; between redraws the window handles its events, at most every PUMP_INTERVAL
seconds and within the same account. So the view takes at most about 5% of a run's wall
time, and after a slow redraw it waits longer (docs/viewing.md has the measurement). At the
end of each REPL line (``Session.run``) the view is redrawn whatever it costs, so what the
window shows between lines is the foam as it is.

Without a display (no ``DISPLAY`` on X11, or Tk cannot open a window) ``open_view`` returns
the reason instead of a view; the command says so in a note and the script goes on.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

INTERVAL = 0.5  # seconds of wall time between redraws, at least
FRACTION = 0.05  # the share of the wall time the view may take (redraws and events)
PUMP_INTERVAL = 0.1  # seconds between letting the window handle its events, at least
MARGIN = 2.0  # a redraw is budgeted at this many times the last one's cost (a shared
# machine's load moves it: at 1x, a 20-strain shear's view took 6.2% of it)
MAX_CURVE_POINTS = 2000  # the stress curve is drawn through at most this many of its rows
TITLE = "froth: the live view"


def display_problem() -> str | None:
    """Why no window can open here, or None when one may (a Tk window is then tried)."""
    if sys.platform.startswith("linux") or "bsd" in sys.platform:
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            return "there is no display (DISPLAY is not set)"
    try:
        import tkinter  # noqa: F401 - only to see that Tk is there
    except ImportError as err:  # a Python built without Tk
        return f"tkinter cannot be imported ({err})"
    return None


def open_view(ids: bool = False) -> LiveView | str:
    """A LiveView with its window open, or the reason (a str) why none can open."""
    why = display_problem()
    if why is not None:
        return why
    try:
        return LiveView(ids=ids)
    except Exception as err:  # noqa: BLE001 - Tk's TclError, a backend's RuntimeError
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        return f"no window could be opened ({first})"


def bubble_centres(foam) -> np.ndarray:
    """(B, 2) a point inside the box for each bubble: the mean of its loop's points, the loop
    unwrapped across the box (for the ids; not a centroid by area)."""
    d = foam.seg_vectors()
    out = np.zeros((foam.n_bubbles, 2))
    for b in range(foam.n_bubbles):
        steps, first = [], None
        for k in range(foam.bubble_start[b], foam.bubble_start[b + 1]):
            f, sign = int(foam.bubble_film[k]), int(foam.bubble_sign[k])
            segs = np.arange(foam.film_start[f], foam.film_start[f + 1])
            if sign > 0:
                vec = d[segs]
                start = foam.seg_a[segs[0]]
            else:
                vec = -d[segs[::-1]]
                start = foam.seg_b[segs[-1]]
            if first is None:
                first = foam.pos[start]
            steps.append(vec)
        if first is None:
            continue
        loop = first + np.cumsum(np.concatenate(steps), axis=0)
        out[b] = loop.mean(axis=0)
    if foam.periods is not None and len(out):
        P = np.asarray(foam.periods, dtype=float)
        u = out @ np.linalg.inv(P)
        out = (u - np.floor(u)) @ P
    return out


class LiveView:
    """One window: the foam and the stress curve, redrawn by ``update``."""

    def __init__(self, ids: bool = False, interval: float = INTERVAL):
        from matplotlib.backends.backend_tkagg import FigureCanvasTkAgg
        from matplotlib.collections import LineCollection
        from matplotlib.figure import Figure

        self.ids = ids
        self.interval = float(interval)
        self.closed = False
        self.draws = 0
        self.draw_seconds = 0.0  # wall time spent redrawing and handling events, in all
        self.spent = 0.0  # the same since the budget's clock started (``rest``)
        self._since = time.perf_counter()
        self._last_draw = -np.inf
        self._last_cost = 0.0
        self._last_pump = -np.inf
        self._pump_cost = 0.0
        self._labels: list = []
        fig = Figure(figsize=(11.0, 5.0), dpi=100)
        self.manager = FigureCanvasTkAgg.new_manager(fig, 1)
        self.manager.set_window_title(TITLE)
        self.figure, self.canvas = fig, fig.canvas
        self.ax_foam = fig.add_subplot(1, 2, 1)
        self.ax_stress = fig.add_subplot(1, 2, 2)
        self.lines = LineCollection(np.zeros((0, 2, 2)), cmap="viridis", linewidths=1.0)
        self.lines.set_array(np.zeros(0))
        self.ax_foam.add_collection(self.lines)
        self.colorbar = fig.colorbar(self.lines, ax=self.ax_foam, label="film tension γ / γ_eq")
        (self.box,) = self.ax_foam.plot([], [], color="0.4", lw=0.8, ls="--")
        self.ax_foam.set_aspect("equal")
        self.ax_foam.set_xlabel("x")
        self.ax_foam.set_ylabel("y")
        (self.curve,) = self.ax_stress.plot([], [], "-", lw=1.2, color="C0")
        self.ax_stress.set_ylabel("σ_xy / (γ_eq / √A_av)")
        self.ax_stress.set_xlabel("strain ε")  # (before tight_layout: it makes room)
        self.ax_stress.grid(alpha=0.3)
        self.ax_stress.set_title("no series recorded yet", fontsize=9)
        fig.tight_layout()
        self.canvas.mpl_connect("close_event", self._closed)
        self.manager.show()
        self.pump(force=True)

    def _closed(self, _event) -> None:
        self.closed = True

    # ------------------------------------------------------------ drawing
    def _affordable(self, now: float, cost: float) -> bool:
        """Whether spending ``cost`` (MARGIN times it, to be safe) more seconds now keeps the
        view's time since the budget's clock started (``rest``) within FRACTION of the wall
        time."""
        return self.spent + MARGIN * cost <= FRACTION * (now - self._since)

    def due(self) -> bool:
        """Whether a redraw is due: ``interval`` seconds since the last, and one more redraw
        (costing MARGIN times what the last did) keeps the view within its FRACTION of the
        wall time."""
        if self.closed:
            return False
        now = time.perf_counter()
        return now - self._last_draw >= self.interval and self._affordable(now, self._last_cost)

    def rest(self) -> None:
        """Start the budget's clock again (the REPL's next line, ``Session.run``): the
        window shows the foam as it is, and the time the user spent typing is not run
        time that the view may take its share of."""
        self._since = time.perf_counter()
        self.spent = 0.0

    def update(self, foam, tension, series: dict | None, kind: str | None, force=False) -> bool:
        """Redraw if due (or ``force``); otherwise let the window handle its events. True if
        it redrew."""
        if self.closed:
            return False
        if not force and not self.due():
            self.pump()
            return False
        now = time.perf_counter()
        try:
            self._draw(foam, tension, series, kind)
            self.canvas.draw()
            self.canvas.flush_events()
        except Exception:  # noqa: BLE001 - the window was closed under us (TclError)
            self.closed = True
            return False
        done = time.perf_counter()
        self._last_cost = done - now
        self._spend(done - now)
        self._last_draw = self._last_pump = done
        self.draws += 1
        return True

    def pump(self, force: bool = False) -> None:
        """Let the window handle its events: at most every PUMP_INTERVAL seconds, and only
        within the view's FRACTION of the wall time (or at once: ``force``)."""
        if self.closed:
            return
        now = time.perf_counter()
        if not force and (
            now - self._last_pump < PUMP_INTERVAL or not self._affordable(now, self._pump_cost)
        ):
            return
        try:
            self.canvas.flush_events()
        except Exception:  # noqa: BLE001 - the window is gone
            self.closed = True
        done = time.perf_counter()
        self._pump_cost = done - now
        self._spend(done - now)
        self._last_pump = done

    def _spend(self, seconds: float) -> None:
        self.spent += seconds
        self.draw_seconds += seconds

    def _draw(self, foam, tension, series, kind) -> None:
        from froth.plot import _clim, foam_lines

        ax = self.ax_foam
        for label in self._labels:
            label.remove()
        self._labels = []
        if foam is None:
            self.lines.set_segments([])
            ax.set_title("no foam yet", fontsize=9)
        else:
            lines, idx = foam_lines(foam, return_index=True)
            vals = np.asarray(tension, dtype=float)[idx]
            self.lines.set_segments(lines)
            self.lines.set_array(vals)
            self.lines.set_clim(*_clim(vals[np.isfinite(vals)]))
            if foam.periods is not None:
                P = np.asarray(foam.periods, dtype=float)
                pts = np.array([[0.0, 0.0], P[0], P[0] + P[1], P[1], [0.0, 0.0]])
                self.box.set_data(pts[:, 0], pts[:, 1])
            else:
                pts = lines.reshape(-1, 2) if len(lines) else np.zeros((1, 2))
                self.box.set_data([], [])
            span = float(np.ptp(pts, axis=0).max()) if len(pts) else 1.0
            pad = 0.02 * (span if span > 0 else 1.0)
            ax.set_xlim(pts[:, 0].min() - pad, pts[:, 0].max() + pad)
            ax.set_ylim(pts[:, 1].min() - pad, pts[:, 1].max() + pad)
            if self.ids and foam.n_bubbles:
                for b, (x, y) in enumerate(bubble_centres(foam)):
                    self._labels.append(
                        ax.text(x, y, str(b + 1), fontsize=7, ha="center", va="center")
                    )
            ax.set_title(
                f"{foam.n_bubbles} bubbles, {len(foam.t1_log)} T1s; t = {foam.time:.4g}, "
                f"ε = {foam.strain:.4g}",
                fontsize=9,
            )
        ax2 = self.ax_stress
        if series is not None and len(series.get("t", ())):
            against_strain = kind == "shear" and np.ptp(series["strain"]) > 0
            every = max(1, -(-len(series["t"]) // MAX_CURVE_POINTS))  # thinned for drawing
            x = (series["strain"] if against_strain else series["t"])[::every]
            y = series["sxy"][::every]
            self.curve.set_data(x, y)
            ax2.set_xlabel("strain ε" if against_strain else "time t")
            n = len(series["t"])
            ax2.set_title(f"σ_xy of the {kind or 'last'} series ({n} rows)", fontsize=9)
            ax2.relim()
            ax2.autoscale_view()
        else:
            self.curve.set_data([], [])
            ax2.set_title("no series recorded yet", fontsize=9)

    def save(self, path) -> None:
        """The window's picture as it is now, to a PNG (what ``docs/img/show.png`` is)."""
        self.figure.savefig(path, format="png")

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            try:
                self.manager.destroy()
            except Exception:  # noqa: BLE001 - already gone
                pass
