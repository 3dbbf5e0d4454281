"""One typed number (a prediction), read without evaluating code and judged against the
right value and the usual mistakes, on the vocabulary of :mod:`lessons.exercises.predict`
(:class:`~lessons.exercises.predict.Mistake` in, one
:class:`~lessons.exercises.predict.Verdict` out).

A prediction may be written as a plain number or as arithmetic (``sqrt(0.3^2 + 0.5^2)``,
``2/3``, ``pi/4``), with an optional trailing unit; :func:`lessons.expr.parse` validates it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence

import numpy as np

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises.predict import Mistake, Verdict
from jacobian_tutor.lessons.expr import ExpressionError, parse


def read_number(text: str, units: str = "") -> float:
    """The value of a typed number or arithmetic expression.

    Args:
        text: What the student typed (untrusted).
        units: A regular expression of unit spellings to strip from the end (e.g.
            ``r"rad/s|1/s"``); matched case-insensitively.

    Returns:
        A finite float.

    Raises:
        InputError: With a plain-language reason (empty, not arithmetic, not finite).
    """
    if not isinstance(text, str):
        raise InputError(f"type a number, got {type(text).__name__}")
    cleaned = text.strip()
    if units:
        cleaned = re.sub(rf"\s*({units})\s*$", "", cleaned, flags=re.IGNORECASE).strip()
    if not cleaned:
        raise InputError("type a number first")
    try:
        value = float(parse(cleaned, variables={}).evaluate({}))
    except ExpressionError as exc:
        raise InputError(f"could not read your answer: {exc}") from exc
    except KeyError as exc:  # unreachable: no variables are allowed
        raise InputError("use numbers only") from exc
    if not math.isfinite(value):
        raise InputError("the answer must be a finite number")
    return value


def close(value: float, expected: float, rtol: float, atol: float = 0.0) -> bool:
    """Whether ``value`` is within ``max(rtol·|expected|, atol)`` of ``expected`` (inclusive)."""
    return abs(value - expected) <= max(rtol * abs(expected), atol)


def check_number(
    text: str,
    right: float,
    *,
    praise: str,
    mistakes: Sequence[Mistake],
    otherwise: str | Callable[[float], str],
    verify: str,
    rtol: float,
    atol: float = 0.0,
    units: str = "",
) -> Verdict:
    """The verdict on a typed number (:func:`read_number`, ``units`` as there).

    Unreadable: ``"invalid"`` with the reason. Right when :func:`close` to ``right``
    (within ``max(rtol·|right|, atol)``): the message is ``praise``. Else the message of
    the first usual mistake the value is close to (same tolerance, or the mistake's own
    ``atol``), else ``otherwise`` (or what it gives for the value read). ``verify`` (where
    the tutor shows the answer) ends every readable verdict.
    """
    known = tuple(mistakes)
    try:
        value = read_number(text, units)
    except InputError as exc:
        return Verdict("invalid", f"{exc}.", mistakes=known)
    given = np.array([value])  # the answer as read
    if close(value, right, rtol, atol):
        return Verdict("correct", f"{praise} {verify}", given, mistakes=known)
    for m in known:
        if close(value, float(m.value), rtol, atol if m.atol is None else m.atol):  # type: ignore[arg-type]
            return Verdict("wrong", f"{m.message} {verify}", given, mistakes=known)
    other = otherwise(value) if callable(otherwise) else otherwise
    return Verdict("wrong", f"{other} {verify}", given, mistakes=known)
