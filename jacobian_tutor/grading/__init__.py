"""An autograder for the tutor's math: ``jacobian-tutor grade SUBMISSION.py``.

A student's functions (``examples/assignment.md``: the 2-DOF and n-link planar Jacobians,
pseudoinverse and damped least-squares rates, the null-space projector, manipulability, a
resolved-rate step) are run in child processes with time and memory limits
(:mod:`~jacobian_tutor.grading.sandbox`), checked at random poses and at singularities
against :mod:`jacobian_tutor.lessons` (:mod:`~jacobian_tutor.grading.assignment`), and the
usual mistake is named. :func:`grade` returns a :class:`GradeResult`;
:func:`~jacobian_tutor.grading.results.write` writes Gradescope's ``results.json`` and a
plain report.

Example::

    from jacobian_tutor.grading import grade, report
    result = grade("submission.py")
    print(result.score, report(result))
"""

from jacobian_tutor.grading.grader import GradeResult, TestResult, grade
from jacobian_tutor.grading.results import gradescope, report, write
from jacobian_tutor.grading.sandbox import Limits

__all__ = ["GradeResult", "Limits", "TestResult", "grade", "gradescope", "report", "write"]
