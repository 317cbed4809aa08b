"""``python -m froth`` is the ``froth`` command."""

import sys

from froth.interp.cli import main

sys.exit(main())
