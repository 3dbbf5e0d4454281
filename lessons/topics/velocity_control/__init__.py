"""Lesson ``velocity-control``: inverse vs pseudoinverse vs damped least squares vs transpose.

The lesson is in :mod:`.lesson`; :mod:`.dls_trial` holds its private math (the deterministic
DLS test run).
"""

from jacobian_tutor.lessons.topics.velocity_control.lesson import LESSON

__all__ = ["LESSON"]
