"""jacobian-tutor's lesson backends: pure numpy + pinocchio, never viser.

Public entry points:

- :mod:`lessons.robots` — ``planar_arm``, ``load``, ``available``, :class:`~lessons.robots.Robot`.
- :mod:`lessons.planar2` — the hand-derived 2-DOF arm in closed form.
- :mod:`lessons.analysis` — ``analyze(J)``: σ, μ, κ, rank, ellipsoid axes, lost directions.
- :mod:`lessons.control` — inverse / pinv / DLS / transpose rates, null space, pose error,
  closed-loop step.
- :mod:`lessons.exercises` — safe checking of a student's typed answers.
- :mod:`lessons.catalog` — every interactive lesson, by id.
"""

from lessons.errors import InputError, SingularJacobianError, TutorError

__all__ = ["InputError", "SingularJacobianError", "TutorError"]
