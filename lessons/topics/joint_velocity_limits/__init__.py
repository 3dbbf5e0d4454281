"""Lesson ``joint-velocity-limits``: three ways to respect per-joint speed limits.

The lesson is in :mod:`.lesson`; :mod:`.limits` holds the three solvers and the runs.
"""

from jacobian_tutor.lessons.topics.joint_velocity_limits.lesson import LESSON

__all__ = ["LESSON"]
