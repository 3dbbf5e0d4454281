"""Lesson ``nullspace``: redundancy, and motion that the end effector does not feel.

The lesson is in :mod:`.lesson`; :mod:`.redundancy` holds its private math (null-space motion
with Newton re-projection and secondary objectives).
"""

from jacobian_tutor.lessons.topics.nullspace.lesson import LESSON

__all__ = ["LESSON"]
