"""The lesson picker's progress marks: which lessons' checks a student has passed.

From what the student's views showed passed in this session (the in-memory passes: all a
local student without a progress store has) and, with a store, what it holds for them
(:meth:`app.classroom.ProgressRecorder.passed`, read at each switch, not per frame).
"""

from __future__ import annotations

from collections.abc import Iterable

from jacobian_tutor.lessons.framework import Lesson
from jacobian_tutor.lessons.framework.view import View


class LessonMarks:
    """One student's passed checks per lesson, and the checks of the lessons they opened."""

    def __init__(self) -> None:
        self.passed: set[tuple[str, str]] = set()  # (lesson, exercise key) seen passed here
        self.checks: dict[str, tuple[str, ...]] = {}  # lesson -> its checks' keys (last robot)

    def learn(self, lesson_id: str, lesson: Lesson) -> None:
        """Note the checks ``lesson`` has on its robot (their keys, as progress keeps them)."""
        self.checks[lesson_id] = tuple(lesson.progress_key(n) for n, _ in lesson.check_names())

    def record(self, lesson_id: str, view: View) -> bool:
        """Note the checks ``view`` shows passed; True if one is new."""
        seen = {(lesson_id, c.key or c.name) for c in view.checks if c.passed}
        new = seen - self.passed
        self.passed |= new
        return bool(new)

    def marks(self, stored: Iterable[tuple[str, str]] = ()) -> dict[str, str]:
        """Each lesson with a pass: ``"✓ 2/3"`` (of the checks it has on the robot it was
        last opened with here) or ``"✓ 2"`` (passed checks, when that is not known)."""
        done: dict[str, set[str]] = {}
        for lesson_id, exercise in self.passed | set(stored):
            done.setdefault(lesson_id, set()).add(exercise)
        out = {}
        for lesson_id, exercises in done.items():
            keys = self.checks.get(lesson_id, ())
            here = sum(k in exercises for k in keys)
            out[lesson_id] = f"✓ {here}/{len(keys)}" if here else f"✓ {len(exercises)}"
        return out
