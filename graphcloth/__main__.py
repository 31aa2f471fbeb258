"""``python -m graphcloth``: the ``graphcloth`` command."""

import sys

from graphcloth.cli import main

sys.exit(main())
