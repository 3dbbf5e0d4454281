"""Numbers for a person: one formatting policy for readouts, messages and labels."""

from __future__ import annotations

import math


def fmt(value: float, digits: int = 3) -> str:
    """A number for a person: ``∞`` for inf, fixed or scientific as fits."""
    if math.isinf(value):
        return "∞"
    if math.isnan(value):
        return "—"
    if value != 0 and (abs(value) < 10 ** (-digits) or abs(value) >= 1e5):
        return f"{value:.{digits - 1}e}"
    return f"{value:.{digits}f}"
