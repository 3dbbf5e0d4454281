"""``python -m app``: run the tutor (see :mod:`app.cli`)."""

import sys

from app.cli import main

sys.exit(main())
