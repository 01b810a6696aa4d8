"""``python -m ddr_escape``: the same command line as ``ddr-escape``."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
