"""Type aliases shared by the backends (one place)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
"""A float64 numpy array; shapes are given in comments, e.g. ``# (6, n)``."""

Color = tuple[float, float, float]
"""An RGB colour, each channel in [0, 1]."""

Setter = Callable[[Any], None]
"""What a lesson's value control does with its validated value (float, bool or str)."""

Action = Callable[[], None]
"""What a lesson's button does."""
