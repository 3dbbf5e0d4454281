"""Lesson ``manipulability-measures``: μ1, μ2, μ3 of the linear and angular ellipsoids, and
what a singular value belongs to.

The lesson is in :mod:`.lesson`; :mod:`.measures` holds the math.
"""

from jacobian_tutor.lessons.topics.manipulability_measures.lesson import LESSON

__all__ = ["LESSON"]
