"""``python -m vbikit``: the same as the ``vbikit`` command."""

import sys

from .cli import main

sys.exit(main())
