"""TRANSITION SHIM (issue 18; moved to :mod:`lessons.exercises.typed_number`).

Reading one typed number (a prediction) for the activity lessons, never evaluating code,
and judging it against the right value and the usual mistakes (:func:`diagnose_number`).

A prediction may be written as a plain number or as arithmetic (``sqrt(0.3^2 + 0.5^2)``,
``2/3``, ``pi/4``), with an optional trailing unit; :func:`lessons.expr.parse` validates it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from jacobian_tutor.lessons.exercises.typed_number import close, read_number
from jacobian_tutor.lessons.framework.legacy import LegacyLesson as ChecksMixin
from jacobian_tutor.lessons.framework.predict import Question

__all__ = ["Slip", "close", "diagnose_number", "read_number", "typed_value"]


def typed_value(lesson: ChecksMixin, question: Question, units: str = "") -> float | None:
    """The number typed as ``question``'s answer (:func:`read_number`, ``units`` as there),
    or None when it cannot be read: ``question``'s check has then failed with the reason
    (:meth:`~lessons.framework.checks.ChecksMixin.read_answer`), and the judge returns
    None."""
    return lesson.read_answer(question.check, lambda: read_number(question.answer, units), "")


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
