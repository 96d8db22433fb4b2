"""``python -m omffd``: the ``omffd`` command (see :mod:`omffd.cli`)."""

import sys

from omffd.cli import main

if __name__ == "__main__":
    sys.exit(main())
