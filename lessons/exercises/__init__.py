"""Checking a student's typed answers, never evaluating them as code.

- :mod:`lessons.exercises.jacobian` — a typed 2-DOF Jacobian, entry by entry.
- :mod:`lessons.exercises.angles` — a typed list of angles (degrees or radians, modulo 360°).
- :mod:`lessons.exercises.choice` — a multiple-choice answer, with a feedback per option.
- :mod:`lessons.exercises.predict` — a typed prediction (numbers, a direction, a null-space
  vector) with the usual mistake diagnosed.
"""

from jacobian_tutor.lessons.exercises.angles import AnswerFeedback, check_angle_answer
from jacobian_tutor.lessons.exercises.choice import MultipleChoice
from jacobian_tutor.lessons.exercises.jacobian import (
    Counterexample,
    EntryVerdict,
    Feedback,
    check_jacobian_answer,
)
from jacobian_tutor.lessons.exercises.predict import (
    Mistake,
    Verdict,
    check_direction,
    check_null_vector,
    check_numbers,
    check_values,
    read_numbers,
)

__all__ = [
    "AnswerFeedback",
    "Counterexample",
    "EntryVerdict",
    "Feedback",
    "Mistake",
    "MultipleChoice",
    "Verdict",
    "check_angle_answer",
    "check_direction",
    "check_jacobian_answer",
    "check_null_vector",
    "check_numbers",
    "check_values",
    "read_numbers",
]
