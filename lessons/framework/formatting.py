"""Numbers for a person: one formatting policy for readouts, messages and labels.

:func:`fmt` writes one number; :func:`fmt_vector` and :func:`fmt_matrix` write a vector
``(a, b, …)`` and a matrix ``[a b; c d]`` with it (or with a fixed format ``spec``), and never
show a negative zero such as ``-0.000``. :func:`matrix_table` writes a matrix as the small
markdown table every panel shows a matrix with (a readout's ``table``, a lesson's text).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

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


def fmt_matrix(M: ArrayLike, spec: str | None = "+.3f") -> str:
    """``"[+1.000 +0.500; -0.250 +2.000]"``: rows separated by ``;``."""
    rows = np.atleast_2d(np.asarray(M, dtype=float))
    return "[" + "; ".join(" ".join(fmt_number(x, spec) for x in row) for row in rows) + "]"


def matrix_table(
    M: ArrayLike,
    spec: str | None = "+.3f",
    rows: Sequence[str] = (),
    cols: Sequence[str] = (),
    hidden_col: int | None = None,
) -> str:
    """A matrix as a compact markdown table: one line per row, entries by
    :func:`fmt_number` (right-aligned, so signs and decimal points line up).

    ``cols`` heads the columns (default ``1 … n``); ``rows`` labels the rows in a first
    column; column ``hidden_col`` (0-based) is shown as ``?`` (an exercise's unknown).
    """
    A = np.atleast_2d(np.asarray(M, dtype=float))
    m, n = A.shape
    heads = [str(c) for c in cols] if cols else [str(j + 1) for j in range(n)]
    if len(heads) != n or (rows and len(rows) != m):
        raise ValueError(f"labels for a {m}×{n} matrix: {len(rows)} rows, {len(heads)} columns")
    head = "| " + " | ".join(([""] if rows else []) + heads) + " |"
    sep = "|" + "|".join(([":--"] if rows else []) + ["--:"] * n) + "|"
    body = []
    for i in range(m):
        cells = ["?" if j == hidden_col else fmt_number(A[i, j], spec) for j in range(n)]
        body.append("| " + " | ".join(([str(rows[i])] if rows else []) + cells) + " |")
    return "\n".join([head, sep, *body])


def jacobian_labels(J: ArrayLike) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``(rows, cols)`` for :func:`matrix_table` of a task Jacobian in the tutor's
    row order: (vx, vy) for a planar arm's (2, n), ``[v; ω]`` for a (6, n); columns θ1 … θn."""
    m, n = np.atleast_2d(np.asarray(J)).shape
    rows = {2: ("vx", "vy"), 6: ("vx", "vy", "vz", "ωx", "ωy", "ωz")}.get(m, ())
    return rows, tuple(f"θ{j + 1}" for j in range(n))
