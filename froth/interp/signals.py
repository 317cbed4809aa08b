"""Signals to events: Ctrl-C (and SIGTERM) asks a run to stop at its next safe point.

Shared by the CLI and the REPL (neither imports the other for it)."""

from __future__ import annotations

import signal
from contextlib import contextmanager

from froth.errors import FrothInterrupted


class SigintToEvent:
    """While active, the first Ctrl-C (and, with ``sigterm``, the first SIGTERM) sets
    ``event`` (the kernel stops at a safe point); a second one raises KeyboardInterrupt.
    ``signum`` is the last signal caught (None if none).

    Inside ``at_once()`` (work that changes nothing until it returns: a generator, parsing
    a script, reading a datafile; nothing there polls the event) the first signal raises
    FrothInterrupted where the work is, so one Ctrl-C stops it at once."""

    def __init__(self, event, sigterm: bool = False) -> None:
        self.event = event
        self.signals = (signal.SIGINT, signal.SIGTERM) if sigterm else (signal.SIGINT,)
        self.old: dict[int, object] = {}
        self.signum: int | None = None
        self.immediate = 0  # the depth of at_once()

    def __enter__(self):
        def handler(signum, frame):
            self.signum = signum
            if self.event.is_set():
                raise KeyboardInterrupt
            if self.immediate:
                self.immediate = 0  # raised once: the code that catches it is not at_once
                raise FrothInterrupted("interrupted")
            self.event.set()

        for sig in self.signals:
            try:
                self.old[sig] = signal.signal(sig, handler)
            except ValueError:  # not the main thread
                pass
        return self

    def __exit__(self, *exc) -> None:
        for sig, old in self.old.items():
            signal.signal(sig, old)
        self.old = {}

    @contextmanager
    def at_once(self):
        """A region where the first signal interrupts at once (see the class)."""
        if self.event.is_set():  # a signal came just before
            self.event.clear()
            raise FrothInterrupted("interrupted")
        depth = self.immediate
        self.immediate = depth + 1
        try:
            yield
        finally:
            self.immediate = depth
