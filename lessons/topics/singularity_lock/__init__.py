"""Lesson ``singularity-lock``: where does the 2-DOF arm lock?

The lesson is in :mod:`.lesson`; :mod:`.heatmap` holds its private math (the det J heat map
over joint space).
"""

from jacobian_tutor.lessons.topics.singularity_lock.lesson import LESSON

__all__ = ["LESSON"]
