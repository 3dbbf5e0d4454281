"""Lesson 5: singular values and the ellipse (Modern Robotics, Part 4 §4 and §6).

The lesson is in :mod:`.lesson`; :mod:`.planar_extremes` holds its private math (the extremes
of μ and κ of planar arms).
"""

from jacobian_tutor.lessons.topics.manipulability.lesson import LESSON

__all__ = ["LESSON"]
