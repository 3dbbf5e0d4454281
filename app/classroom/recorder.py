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
        """Mark the checks this student passed before (another visit, a restart) as passed,
        for this lesson *and robot* (:meth:`Lesson.progress_key`).

        Stored rows are never rewritten. A row from before checks were kept per robot (the
        bare check name, for a check now kept per robot) counts for the lesson's default
        robot, where the student was first asked it: that migrates old progress without
        loss and without crediting the other robots' different questions."""
        if self.store is None or self.student is None:
            return
        stored = {ex for done, ex in self.store.passed(self.student.token, lesson_id)
                  if done == lesson_id}  # fmt: skip
        legacy_robot = lesson.robot.name == lesson.robots[0]
        for name, _ in lesson.check_names():
            key = lesson.progress_key(name)
            if key in stored or (key != name and name in stored and legacy_robot):
                lesson.restore_passed(name)
        for check in lesson.view().checks:
            self._seen[(lesson_id, check.key or check.name)] = (check.passed, check.feedback)

    def record(self, lesson_id: str, view: View) -> None:
        """Store every check whose result or feedback changed since last time (an attempt)."""
        if self.store is None or self.student is None:
            return
        for check in view.checks:
            exercise = check.key or check.name
            key, state = (lesson_id, exercise), (check.passed, check.feedback)
            if self._seen.get(key) != state:
                self._seen[key] = state
                if check.feedback or check.passed:
                    self.store.record(self.student.token, lesson_id, exercise, check.passed)

    def passed_count(self, lesson_id: str | None = None) -> int:
        """Distinct exercises this student has passed (in one lesson, or in all)."""
        if self.store is None or self.student is None:
            return 0
        return len(self.store.passed(self.student.token, lesson_id))
