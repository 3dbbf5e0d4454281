"""Reading one typed number (a prediction) for the activity lessons, never evaluating code,
and judging it against the right value and the usual mistakes (:func:`diagnose_number`).

A prediction may be written as a plain number or as arithmetic (``sqrt(0.3^2 + 0.5^2)``,
``2/3``, ``pi/4``), with an optional trailing unit; :func:`lessons.expr.parse` validates it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import NamedTuple

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.expr import ExpressionError, parse
from jacobian_tutor.lessons.framework.checks import ChecksMixin
from jacobian_tutor.lessons.framework.predict import Question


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


def typed_value(lesson: ChecksMixin, question: Question, units: str = "") -> float | None:
    """The number typed as ``question``'s answer (:func:`read_number`, ``units`` as there),
    or None when it cannot be read: ``question``'s check has then failed with the reason
    (:meth:`~lessons.framework.checks.ChecksMixin.read_answer`), and the judge returns
    None."""
    return lesson.read_answer(question.check, lambda: read_number(question.answer, units), "")


def close(value: float, expected: float, rtol: float, atol: float = 0.0) -> bool:
    """Whether ``value`` is within ``max(rtol·|expected|, atol)`` of ``expected`` (inclusive)."""
    return abs(value - expected) <= max(rtol * abs(expected), atol)


class Slip(NamedTuple):
    """A usual mistake with one number: the ``value`` it gives and ``why`` it is wrong;
    ``atol`` replaces the question's absolute tolerance for this mistake (e.g. for a 0)."""

    value: float
    why: str
    atol: float | None = None


def diagnose_number(
    value: float,
    right: float,
    praise: str,
    slips: Sequence[Slip],
    otherwise: str,
    verify: str,
    rtol: float,
    atol: float = 0.0,
) -> tuple[bool, str]:
    """``(right, feedback)`` of a predicted number.

    Right when ``value`` is :func:`close` to ``right`` (within ``max(rtol·|right|, atol)``):
    the feedback is ``praise``. Else the ``why`` of the first usual mistake in ``slips``
    that ``value`` is close to (same tolerance, or the slip's own ``atol``), else
    ``otherwise``. ``verify`` (where the tutor shows the answer) ends every feedback.
    """
    if close(value, right, rtol, atol):
        return True, f"{praise} {verify}"
    for slip in slips:
        if close(value, slip.value, rtol, atol if slip.atol is None else slip.atol):
            return False, f"{slip.why} {verify}"
    return False, f"{otherwise} {verify}"
