"""Fig. 7 of Zaccagnino & Cox (2020) alone: `fig6_7.py --only 7` (see its docstring).

python scripts/paper/fig7.py [OUT] [--quick] [--seeds K]
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import fig6_7  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(fig6_7.main([*sys.argv[1:], "--only", "7"]))
