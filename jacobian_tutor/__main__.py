"""``python -m jacobian_tutor``: run the tutor (see :mod:`jacobian_tutor.app.cli`)."""

import sys

from jacobian_tutor.app.cli import main

sys.exit(main())
