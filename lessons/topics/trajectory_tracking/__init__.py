"""Lesson ``trajectory-tracking``: follow a moving T_d(t) with feedforward + feedback.

The lesson is in :mod:`.lesson`; :mod:`.tracking` holds the trajectory, the control law
and the runs.
"""

from jacobian_tutor.lessons.topics.trajectory_tracking.lesson import LESSON

__all__ = ["LESSON"]
