"""Lesson ``error-amplification``: κ multiplies the relative error of a commanded velocity.

The lesson is in :mod:`.lesson`; :mod:`.amplification` holds its math and
:mod:`.predictions` the verdicts on the student's predictions.
"""

from jacobian_tutor.lessons.topics.error_amplification.lesson import LESSON

__all__ = ["LESSON"]
