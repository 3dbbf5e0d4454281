"""``python -m jacobian_tutor.app``, the same as ``python -m jacobian_tutor`` (:mod:`app.cli`)."""

import sys

from jacobian_tutor.app.cli import main

sys.exit(main())
