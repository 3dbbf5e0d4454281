"""Lesson ``minimum-norm``: J⁺ν is the smallest joint motion that gives ν (and the best one
when ν cannot be reached).

The lesson is in :mod:`.lesson`; :mod:`.least_squares` holds its math.
"""

from jacobian_tutor.lessons.topics.minimum_norm.lesson import LESSON

__all__ = ["LESSON"]
