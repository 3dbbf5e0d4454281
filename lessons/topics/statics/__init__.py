"""Lesson ``statics``: τ = Jᵀ F, the force ellipse, and the load held with no torque.

The lesson is in :mod:`.lesson`; :mod:`.duality` holds its math.
"""

from jacobian_tutor.lessons.topics.statics.lesson import LESSON

__all__ = ["LESSON"]
