"""Lesson ``singularity-aware-path``: a straight hand path past the base, under joint speed
limits, at constant speed against a time-scaled plan.

The lesson is in :mod:`.lesson`; :mod:`.path` holds the path, its joint rates and the two
runs; :mod:`.predictions` the verdicts.
"""

from jacobian_tutor.lessons.topics.singularity_aware_path.lesson import LESSON

__all__ = ["LESSON"]
