"""Protocols: relax, shear, oscillate. The only place (with froth.topology) that mutates a Foam.

API used by the interpreter (signatures are stable; bodies land with the kernel issue):

    relax(foam, settings, time=None, until=None, *, recorder=None, interrupt=None) -> dict
    shear(foam, settings, strain, rate=None, *, recorder=None, interrupt=None) -> dict
    oscillate(foam, settings, amp, omega, cycles, *, recorder=None, interrupt=None) -> dict

``recorder`` is a ``Recorder`` (or anything with ``row(dict)``); ``interrupt`` is a
``threading.Event``: when set, the run stops at the next safe point with the foam intact and
raises ``FrothInterrupted``. Each returns a summary dict (steps, time, strain, dt, binding
stability limit, T1 count).
"""

from __future__ import annotations

from .errors import FrothError


def _unavailable(name: str):
    raise FrothError(f"`{name}` is not available yet: the viscous froth kernel has not landed")


def relax(foam, settings, time=None, until=None, *, recorder=None, interrupt=None) -> dict:
    _unavailable("relax")


def shear(foam, settings, strain, rate=None, *, recorder=None, interrupt=None) -> dict:
    _unavailable("shear")


def oscillate(foam, settings, amp, omega, cycles, *, recorder=None, interrupt=None) -> dict:
    _unavailable("oscillate")
