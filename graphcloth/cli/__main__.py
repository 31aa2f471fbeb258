import sys

from graphcloth.cli import main

sys.exit(main())
