"""Numbers for a person: one formatting policy for readouts, messages and labels.

:func:`fmt` writes one number; :func:`fmt_vector` and :func:`fmt_matrix` write a vector
``(a, b, …)`` and a matrix ``[a b; c d]`` with it (or with a fixed format ``spec``), and never
show a negative zero such as ``-0.000``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike


def fmt(value: float, digits: int = 3) -> str:
    """A number for a person: ``∞`` for inf, fixed or scientific as fits."""
    if math.isinf(value):
        return "∞"
    if math.isnan(value):
        return "—"
    if value != 0 and (abs(value) < 10 ** (-digits) or abs(value) >= 1e5):
        return f"{value:.{digits - 1}e}"
    return f"{value:.{digits}f}"


def fmt_number(value: float, spec: str | None = None) -> str:
    """One entry of a vector or matrix: :func:`fmt`, or ``format(value, spec)`` (e.g.
    ``"+.2f"``); a value that rounds to zero is written without a minus sign."""
    x = float(value) + 0.0  # -0.0 -> 0.0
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
