"""``python -m froth`` is the ``froth`` command."""

import sys

from .cli import main

sys.exit(main())
