"""Checking a student's typed answers, never evaluating them as code.

- :mod:`lessons.exercises.jacobian` — a typed 2-DOF Jacobian, entry by entry.
- :mod:`lessons.exercises.angles` — a typed list of angles (degrees or radians, modulo 360°).
"""

from lessons.exercises.angles import AnswerFeedback, check_angle_answer
from lessons.exercises.jacobian import (
    Counterexample,
    EntryVerdict,
    Feedback,
    check_jacobian_answer,
)

__all__ = [
    "AnswerFeedback",
    "Counterexample",
    "EntryVerdict",
    "Feedback",
    "check_angle_answer",
    "check_jacobian_answer",
]
