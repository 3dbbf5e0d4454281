"""jacobian-tutor: an interactive web tutor for manipulator velocity kinematics.

One installable package (no generic top-level names): the lesson backends are
:mod:`jacobian_tutor.lessons` (pure numpy + pinocchio, the repository's ``lessons/``), the
browser app is :mod:`jacobian_tutor.app` (viser, the repository's ``app/``). In the
repository this folder holds only this face and two links, ``app -> ../app`` and
``lessons -> ../lessons``, so the code stays where the project's layout puts it.

``python -m jacobian_tutor`` and the ``jacobian-tutor`` script run the tutor.

``jacobian_tutor.show(lesson, robot=...)`` shows a live lesson in a Jupyter cell
(:mod:`jacobian_tutor.notebook`).

Importing this package imports nothing else: ``jacobian_tutor.app.progress`` (the class's
database, standard library only) stays light for a script or a grader.
"""

from typing import Any

__all__ = ["show"]


def __getattr__(name: str) -> Any:
    """``jacobian_tutor.show``: :func:`jacobian_tutor.notebook.show`, imported on first use
    (``import jacobian_tutor`` stays light)."""
    if name == "show":
        from jacobian_tutor.notebook import show

        return show
    raise AttributeError(f"module 'jacobian_tutor' has no attribute {name!r}")
