"""Signals to events: Ctrl-C (and SIGTERM) asks a run to stop at its next safe point.

Shared by the CLI and the REPL (neither imports the other for it)."""

from __future__ import annotations

import signal


class SigintToEvent:
    """While active, the first Ctrl-C (and, with ``sigterm``, the first SIGTERM) sets
    ``event`` (the kernel stops at a safe point); a second one raises KeyboardInterrupt.
    ``signum`` is the last signal caught (None if none)."""

    def __init__(self, event, sigterm: bool = False) -> None:
        self.event = event
        self.signals = (signal.SIGINT, signal.SIGTERM) if sigterm else (signal.SIGINT,)
        self.old: dict[int, object] = {}
        self.signum: int | None = None

    def __enter__(self):
        def handler(signum, frame):
            self.signum = signum
            if self.event.is_set():
                raise KeyboardInterrupt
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
