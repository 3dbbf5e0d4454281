"""Numbers for a person: one formatting policy for readouts, messages and labels.

:func:`fmt` writes one number; :func:`fmt_vector` and :func:`fmt_matrix` write a vector
``(a, b, …)`` and a matrix ``[a b; c d]`` with it (or with a fixed format ``spec``), and never
show a negative zero such as ``-0.000``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

ZERO = 1e-12  # below this magnitude a computed value is round-off: it is shown as 0


def fmt(value: float, digits: int = 3, zero: float = ZERO) -> str:
    """A number for a person: ``∞`` for inf, fixed or scientific as fits.

    Tolerance-aware: a magnitude below ``zero`` (round-off such as 2.2e-16) is written as
    ``0.000``, and a value that rounds to zero never shows a minus sign (no ``-0.000``).
    """
    if math.isinf(value):
        return "∞"
    if math.isnan(value):
        return "—"
    if abs(value) < zero:
        value = 0.0
    if value != 0 and (abs(value) < 10 ** (-digits) or abs(value) >= 1e5):
        return f"{value:.{digits - 1}e}"
    text = f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and set(text[1:]) <= set("0.") else text


def fmt_number(value: float, spec: str | None = None) -> str:
    """One entry of a vector or matrix: :func:`fmt`, or ``format(value, spec)`` (e.g.
    ``"+.2f"``); a value that rounds to zero is written without a minus sign."""
    x = float(value) + 0.0  # -0.0 -> 0.0
    x = 0.0 if abs(x) < ZERO else x  # round-off is 0
    text = fmt(x) if spec is None else format(x, spec)
    if text.startswith("-") and set(text[1:].split("e")[0]) <= set("0."):
        text = ("+" if "+" in (spec or "") else "") + text[1:]
    return text


def fmt_vector(values: ArrayLike, spec: str | None = None) -> str:
    """``"(0.214, -0.554, 0.804)"``: each entry by :func:`fmt_number`."""
    return "(" + ", ".join(fmt_number(x, spec) for x in np.ravel(values)) + ")"


def fmt_matrix(M: ArrayLike, spec: str = "+.3f") -> str:
    """``"[+1.000 +0.500; -0.250 +2.000]"``: rows separated by ``;``."""
    rows = np.atleast_2d(np.asarray(M, dtype=float))
    return "[" + "; ".join(" ".join(fmt_number(x, spec) for x in row) for row in rows) + "]"
