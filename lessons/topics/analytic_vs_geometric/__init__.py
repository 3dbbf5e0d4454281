"""Lesson ``analytic-vs-geometric``: the ω rows of J are not the derivative of any angles.

The lesson is in :mod:`.lesson`; :mod:`.angles` holds the math.
"""

from jacobian_tutor.lessons.topics.analytic_vs_geometric.lesson import LESSON

__all__ = ["LESSON"]
