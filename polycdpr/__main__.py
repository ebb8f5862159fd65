"""``python -m polycdpr``: the ``polycdpr`` command line (:mod:`polycdpr.cli`)."""

from __future__ import annotations

import sys

from polycdpr.cli import main

if __name__ == "__main__":
    sys.exit(main())
