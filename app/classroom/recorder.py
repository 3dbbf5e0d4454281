"""One student's exercise results, written to the store as they happen and restored."""

from __future__ import annotations

from app.progress import ProgressStore, Student
from lessons.framework import Lesson
from lessons.framework.view import View


class ProgressRecorder:
    """Keeps one student's exercise results in the store, as they happen."""

    def __init__(self, store: ProgressStore | None, student: Student | None) -> None:
        self.store, self.student = store, student
        self._seen: dict[tuple[str, str], tuple[bool, str]] = {}

    def restore(self, lesson_id: str, lesson: Lesson) -> None:
        """Mark the checks this student passed before (another visit, a restart) as passed."""
        if self.store is None or self.student is None:
            return
        names = {name for name, _ in lesson.check_names()}
        for done_lesson, exercise in self.store.passed(self.student.token, lesson_id):
            if done_lesson == lesson_id and exercise in names:
                lesson.restore_passed(exercise)
        for check in lesson.view().checks:
            self._seen[(lesson_id, check.name)] = (check.passed, check.feedback)

    def record(self, lesson_id: str, view: View) -> None:
        """Store every check whose result or feedback changed since last time (an attempt)."""
        if self.store is None or self.student is None:
            return
        for check in view.checks:
            key, state = (lesson_id, check.name), (check.passed, check.feedback)
            if self._seen.get(key) != state:
                self._seen[key] = state
                if check.feedback or check.passed:
                    self.store.record(self.student.token, lesson_id, check.name, check.passed)

    def passed_count(self, lesson_id: str | None = None) -> int:
        """Distinct exercises this student has passed (in one lesson, or in all)."""
        if self.store is None or self.student is None:
            return 0
        return len(self.store.passed(self.student.token, lesson_id))
