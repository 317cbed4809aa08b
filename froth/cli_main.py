"""The ``froth`` console command: froth.interp.cli with the subcommands of the layers above it.

``froth sweep`` and ``froth golden`` live in froth.sweep and froth.golden, which drive
Sessions and so sit above froth.interp; froth.interp.cli cannot import them without an import
cycle. This module, above both, hands
the CLI its subcommands: ``froth = "froth.cli_main:main"`` in pyproject.toml.
"""

from __future__ import annotations

from froth.golden import cli as golden_cli
from froth.interp import cli
from froth.sweep import cli as sweep_cli

SUBCOMMANDS = {"sweep": sweep_cli.main, "golden": golden_cli.main}  # each parses its own options
HELPS = {
    "sweep": "a parameter sweep of a template script (docs/sweep.md)",
    "golden": "record a script's results with tolerances, or check them (docs/golden.md)",
}


def main(argv: list[str] | None = None) -> int:
    """``froth ...``: exit status as froth.interp.cli.main (0, 1, 2, 130, 143)."""
    return cli.main(argv, subcommands=SUBCOMMANDS, helps=HELPS)
