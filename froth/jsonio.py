"""JSON conversion, once: results (dicts of numpy scalars, arrays, dataclasses) made strict JSON.

The one copy used by ``froth run --json``, the sweep table and ``scripts/paper/``. A leaf:
imports numpy only.
"""

from __future__ import annotations

import json
import math

import numpy as np

__all__ = ["dumps", "plain"]


def plain(v: object) -> object:
    """A JSON-safe copy of a value: numpy to Python, NaN and ±inf to None, tuples and sets to
    lists (sets sorted), dict keys to strings, objects with attributes (dataclasses) to dicts,
    anything else to its ``str``."""
    if isinstance(v, dict):
        return {str(k): plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, (set, frozenset)):
        return [plain(x) for x in sorted(v, key=repr)]
    if isinstance(v, np.ndarray):
        return [plain(x) for x in v.tolist()]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        f = float(v)
        return f if math.isfinite(f) else None
    if v is None or isinstance(v, str):
        return v
    if hasattr(v, "__dict__"):
        return plain(vars(v))
    return str(v)


def dumps(v: object, **kw) -> str:
    """Strict JSON text (no NaN) for a value, after :func:`plain`; ``kw`` go to ``json.dumps``."""
    return json.dumps(plain(v), allow_nan=False, **kw)
