"""jacobian-tutor's lesson backends: pure numpy + pinocchio, never viser.

Public entry points:

- :mod:`lessons.robots` — ``planar_arm``, ``load``, ``available``, :class:`~lessons.robots.Robot`.
- :mod:`lessons.planar2` — the hand-derived 2-DOF arm in closed form.
- :mod:`lessons.analysis` — ``analyze(J)``: σ, μ, κ, rank, ellipsoid axes, lost directions.
- :mod:`lessons.control` — inverse / pinv / DLS / transpose rates, null space, pose error,
  closed-loop step.
- :mod:`lessons.expr` — safe reading of typed math (``parse``) and plain numbers
  (``parse_vector``); :mod:`lessons.exercises` — checking a student's typed answers.
- :mod:`lessons.framework` — the seam: the :class:`~lessons.framework.base.Lesson` base class,
  the plain-data view, input validation, the standard panel.
- :mod:`lessons.topics` — the lessons, one module or package each.
- :mod:`lessons.catalog` — every interactive lesson, by id.
"""

from jacobian_tutor.lessons.errors import InputError, SingularJacobianError, TutorError

__all__ = ["InputError", "SingularJacobianError", "TutorError"]
