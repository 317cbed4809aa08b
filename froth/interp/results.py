"""How a result dict is shown: one line of strict JSON (``froth run --json``) or indented
text (``froth run``, the REPL). froth.interp.session re-exports both."""

from __future__ import annotations

import numpy as np

from froth import jsonio


def to_json(result: dict) -> str:
    """One line of strict JSON for a result dict (froth.jsonio: numpy to Python, NaN to null)."""
    return jsonio.dumps(result)


def format_result(result: dict) -> str:
    """Human-readable text for a result dict."""
    name = result.get("command", "result")
    items = [(k, v) for k, v in result.items() if k != "command"]
    lines = [f"{name}:"]
    width = max((len(k) for k, _ in items), default=0)
    for k, v in items:
        lines.append(f"  {k.ljust(width)}  {_show(v)}")
    return "\n".join(lines)


def _show(v: object, depth: int = 0) -> str:
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}"
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_show(x, depth + 1)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        shown = [_show(x, depth + 1) for x in v[:12]]
        more = f", ... ({len(v)} in all)" if len(v) > 12 else ""
        return "[" + ", ".join(shown) + more + "]"
    return str(v)
