"""Type aliases shared by the backends (one place)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
"""A float64 numpy array; shapes are given in comments, e.g. ``# (6, n)``."""

Color = tuple[float, float, float]
"""An RGB colour, each channel in [0, 1]."""
