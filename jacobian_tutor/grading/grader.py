"""Grading a submission: run each test's calls in a child process, judge every answer.

:func:`grade` is the module API behind ``jacobian-tutor grade``: it never imports the
submission (:mod:`jacobian_tutor.grading.sandbox` runs it), judges each returned value with
:func:`jacobian_tutor.lessons.exercises.check_numbers` against the lessons' answer and the
usual mistakes, and gives each test its weight times the share of calls answered right.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from jacobian_tutor.grading.assignment import Case, Test, tests
from jacobian_tutor.grading.sandbox import Limits, Run, run_calls
from jacobian_tutor.lessons.exercises import Mistake, check_values
from jacobian_tutor.lessons.exercises.predict import OFF_BY, vector_text


@dataclass(frozen=True)
class TestResult:
    """One test's outcome: Gradescope's ``name``, ``score``, ``max_score``, ``output``."""

    name: str
    function: str
    score: float
    max_score: float
    output: str
    passed: int
    total: int
    seconds: float


@dataclass(frozen=True)
class GradeResult:
    """A graded submission.

    Attributes:
        submission: The file graded.
        tests: One :class:`TestResult` per test, in the assignment's order.
        seconds: Wall time of the whole grading.
        seed: The seed the poses were drawn with.
    """

    submission: Path
    tests: tuple[TestResult, ...]
    seconds: float
    seed: int
    notes: tuple[str, ...] = field(default=())

    @property
    def score(self) -> float:
        """The total score (sum of the tests' scores)."""
        return round(sum(t.score for t in self.tests), 2)

    @property
    def max_score(self) -> float:
        """The most the assignment can give."""
        return round(sum(t.max_score for t in self.tests), 2)


SINGULAR_HINT = (
    "J is singular there (σ_min = 0): JJᵀ has no inverse, and a formula that inverts it gives "
    "noise; the pseudoinverse drops the singular values σ ≤ 1e-9 instead."
)


def _given(entry: dict[str, Any]) -> np.ndarray:
    value = entry["value"]
    return np.array([float(v) for v in value["values"]], dtype=float).reshape(value["shape"])


def judge(case: Case, entry: dict[str, Any], test: Test) -> str | None:
    """Why one returned value is wrong (in the tutor's words), or None when it is right."""
    if not entry.get("ok"):
        error = str(entry.get("error"))
        if error.startswith("MemoryError"):
            return f"At {case.where}: your function ran out of memory ({error})."
        hint = f" {SINGULAR_HINT}" if case.singular and "LinAlgError" in error else ""
        return f"At {case.where}: your function raised {error}.{hint}"
    given = _given(entry)
    expected = np.asarray(case.expected, dtype=float)
    if given.size != expected.size or (given.ndim and given.shape != expected.shape):
        return (
            f"At {case.where}: your function returned shape {tuple(given.shape)}, "
            f"the answer has shape {tuple(expected.shape)}."
        )
    if not np.all(np.isfinite(given)):
        why = " (a singular pose: divide by σ only where σ > 1e-9)" if case.singular else ""
        return f"At {case.where}: your function returned {vector_text(given.ravel())}{why}."
    mistakes = [Mistake(np.ravel(m.value), m.message) for m in case.mistakes]
    scale = max(1.0, float(np.max(np.abs(expected))))
    verdict = check_values(
        given.ravel(), expected.ravel(), atol=test.atol * scale, rtol=test.rtol, mistakes=mistakes
    )
    if verdict.correct:
        return None
    got, want = vector_text(given.ravel(), 4), vector_text(expected.ravel(), 4)
    named = verdict.message if not verdict.message.startswith(OFF_BY) else ""
    if not named and case.singular:
        named = SINGULAR_HINT
    return f"At {case.where}: expected {want}, got {got}." + (f" {named}" if named else "")


def _grade_test(test: Test, run: Run) -> TestResult:
    n = len(test.cases)
    if run.missing:
        lines = [f"Your file defines no function {test.function}()."]
        passed = 0
    elif run.failure is not None:
        lines = [f"Your {test.function}() {run.failure}."]
        passed = 0
    else:
        problems = [judge(c, e, test) for c, e in zip(test.cases, run.calls, strict=False)]
        problems += ["(no answer)"] * (n - len(run.calls))
        wrong = [p for p in problems if p is not None]
        passed = n - len(wrong)
        lines = [f"{passed} of {n} poses right."]
        if wrong:
            lines.append(wrong[0])
            if len(wrong) > 1:
                lines.append(f"({len(wrong) - 1} more poses wrong; the next: {wrong[1]})")
    if run.printed.strip():
        printed = run.printed.strip().replace("\n", " | ")[:200]
        lines.append(f"Your code printed: {printed}")
    score = round(test.weight * passed / n, 2) if n else 0.0
    return TestResult(
        test.name, test.function, score, test.weight, "\n".join(lines), passed, n, run.seconds
    )


def grade(submission: str | Path, seed: int = 0, limits: Limits | None = None) -> GradeResult:
    """Grade a submission file against every test of the assignment.

    Args:
        submission: Path of the student's ``.py`` file (it is run only in child processes).
        seed: Seed of the poses (the same seed gives the same poses and scores).
        limits: Time and memory limits per test (default :class:`Limits`).

    Returns:
        The :class:`GradeResult`.

    Raises:
        FileNotFoundError: ``submission`` is not a readable file.
    """
    path = Path(submission)
    if not path.is_file():
        raise FileNotFoundError(f"no submission file {path}")
    limits = limits if limits is not None else Limits()
    t0 = time.perf_counter()
    results = []
    for test in tests(seed):
        run = run_calls(path, test.function, [c.args for c in test.cases], limits)
        results.append(_grade_test(test, run))
    seconds = time.perf_counter() - t0
    assert all(math.isfinite(r.score) for r in results)
    return GradeResult(path, tuple(results), seconds, seed)
