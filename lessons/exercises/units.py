"""An answer off by a unit factor: named as a unit, never diagnosed as a concept.

A prediction field asks for a unit (``"m"``, ``"%"``, ``"rad/s"``, …). A typed value that
is the right one in another unit of the same quantity (cm for m, a fraction for %, deg for
rad, ms for s) is told "That is in cm; the field asks m." rather than a hint about the
idea (:func:`unit_slip`). :data:`NO_UNIT` declares a pure number (a ratio such as κ or μ1,
a gain times a step), :data:`FRACTION` a share of a whole (often typed in %).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

#: The unit of a pure number (a ratio): shown as such in the answer field.
NO_UNIT = "no unit"
#: A share of a whole (a speed scale, a relative error) asked as a fraction, not in %.
FRACTION = "fraction"

# The field's unit -> (another unit, factor): a value in the other unit is the value in
# the field's unit times the factor.
_OTHER_UNITS: dict[str, tuple[tuple[str, float], ...]] = {
    "m": (("cm", 100.0), ("mm", 1000.0)),
    "cm": (("m", 0.01), ("mm", 10.0)),
    "m/s": (("cm/s", 100.0), ("mm/s", 1000.0)),
    "rad": (("deg", 180.0 / math.pi),),
    "rad/s": (("deg/s", 180.0 / math.pi),),
    "deg": (("rad", math.pi / 180.0),),
    "°": (("rad", math.pi / 180.0),),
    "deg/s": (("rad/s", math.pi / 180.0),),
    "s": (("ms", 1000.0),),
    "ms": (("s", 0.001),),
    "%": (("a fraction", 0.01),),
    FRACTION: (("%", 100.0),),
}

SLIP_RTOL = 0.02  # how close, relatively, the value in the other unit must be


def other_units(unit: str) -> tuple[tuple[str, float], ...]:
    """The units a value asked in ``unit`` is often typed in, with their factors."""
    return _OTHER_UNITS.get(unit, ())


def unit_slip(given: ArrayLike, expected: ArrayLike, unit: str) -> str | None:
    """The message for ``given`` that is ``expected`` in another unit, else None.

    Args:
        given: The numbers as read.
        expected: The right numbers, in ``unit`` (same shape as ``given``).
        unit: The unit the field asks.

    Returns:
        "That is in cm; the field asks m: …" or None (not a unit slip, or the right value is
        zero, where every unit gives the same number).
    """
    g = np.atleast_1d(np.asarray(given, dtype=float))
    e = np.atleast_1d(np.asarray(expected, dtype=float))
    scale = float(np.max(np.abs(e))) if e.size else 0.0
    if g.shape != e.shape or scale == 0.0 or not np.all(np.isfinite(g)):
        return None
    for other, factor in other_units(unit):
        want = e * factor
        if np.all(np.abs(g - want) <= SLIP_RTOL * abs(factor) * scale):
            asks = "a fraction" if unit == FRACTION else unit
            return (
                f"That is in {other}; the field asks {asks}. Type the same value in {asks} "
                "(nothing was counted)."
            )
    return None
