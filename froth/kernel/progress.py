"""The progress bar a run shows on a terminal (tqdm, imported only then): a run shorter than
PROGRESS_DELAY shows none; its text is the time, the strain and the T1 count
(``progress_postfix``).
"""

from __future__ import annotations

import math
import sys

from froth.kernel import (
    modes,
)

PROGRESS_DELAY = 2.0  # s: a run shorter than this shows no bar
PROGRESS_MININTERVAL = 0.1  # s between redraws of the bar


_BAR_CLASS = None


def progress_bar():
    """A tqdm whose bar_format may name ``{text}`` (the time, strain and T1 text): made on
    first use, since tqdm is imported only when a terminal shows a bar."""
    global _BAR_CLASS
    if _BAR_CLASS is None:
        from tqdm import tqdm  # optional at run time: only a terminal needs it

        class _Bar(tqdm):
            def __init__(self, *args, text: str = "", **kw) -> None:
                self.text = text  # (before tqdm's first drawing)
                super().__init__(*args, **kw)

            @property
            def format_dict(self):
                return {**super().format_dict, "text": self.text}

        _BAR_CLASS = _Bar
    return _BAR_CLASS


def _rounded(x: float, total: float) -> str:
    """``x`` with the decimals that ``total`` reads well with: 209.1 of 1000, 0.42 of 5,
    0.0042 of 0.01 (two significant digits past the total's leading one, at least one)."""
    mag = math.floor(math.log10(abs(total))) if total and math.isfinite(total) else 0
    return f"{x:.{min(max(1, 2 - mag), 9)}f}"


def progress_postfix(
    t: float, t_end: float, strain: float | None, strain_end: float | None, t1: int
) -> str:
    """The progress bar's text after the bar: ``t 209.1/1000  ε 0.42/5  T1 3``."""
    parts = [f"t {_rounded(t, t_end)}/{t_end:g}"]
    if strain is not None:
        if strain_end is not None:
            parts.append(f"ε {_rounded(strain, strain_end)}/{strain_end:g}")
        else:
            parts.append(f"ε {strain:+.3f}")
    parts.append(f"T1 {t1}")
    return "  ".join(parts)


class Progress:
    """The run's progress bar (mixed into ``froth.kernel.run.Run``): opened after PROGRESS_DELAY,
    redrawn at most every PROGRESS_MININTERVAL, closed at the run's end.
    """

    # progress --------------------------------------------------------------------
    def _progress_open(
        self,
        t_end: float,
        shear_mode: int = modes.SHEAR_NONE,
        rate: float = 0.0,
        short: bool = False,
    ) -> None:
        """A progress bar on a terminal (stderr) for a run to ``t_end`` in simulated time:
        ``t 209.1/1000``, the strain (``ε 0.42/5`` in a shear at a rate, the strain now in
        an oscillation), the T1s of this run, the elapsed and remaining wall time.
        ``short``: an explicit run of fewer than two chunks of steps shows none."""
        if not self.s.progress or short or not sys.stderr.isatty():
            return
        foam = self.foam
        t0 = float(foam.time)
        span = float(t_end) - t0
        if not span > 0:
            return
        strain_end = float(foam.strain) + rate * span if shear_mode == modes.SHEAR_RATE else None
        self._bar_state = (t0, float(t_end), shear_mode, strain_end, len(foam.t1_log))
        self._bar = progress_bar()(
            text=self._progress_text(),
            total=span,
            desc=self.label,
            delay=PROGRESS_DELAY,
            mininterval=PROGRESS_MININTERVAL,
            miniters=0,  # (the updates are fractions of the total time, not counts)
            file=sys.stderr,
            leave=False,
            bar_format="{desc} {percentage:3.0f}%|{bar:12}| {text} [{elapsed}<{remaining}]",
        )

    def _progress_text(self) -> str:
        _, t_end, shear_mode, strain_end, t1_start = self._bar_state
        foam = self.foam
        return progress_postfix(
            float(foam.time),
            t_end,
            float(foam.strain) if shear_mode else None,
            strain_end,
            len(foam.t1_log) - t1_start,
        )

    def _progress(self) -> None:
        if self._bar is None:
            return
        t0 = self._bar_state[0]
        now = float(self.foam.time)
        self._bar.text = self._progress_text()
        self._bar.update(min(max(now - t0, 0.0), self._bar.total) - self._bar.n)

    def _progress_close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
