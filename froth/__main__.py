"""``python -m froth`` is the ``froth`` command."""

import sys

from froth.cli_main import main

sys.exit(main())
