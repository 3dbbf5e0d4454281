"""One student's exercise results, queued for the store as they happen, and restored."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

from jacobian_tutor.app.progress import DB_ERRORS, Attempt, StoreBase, Student
from jacobian_tutor.lessons.framework import Lesson
from jacobian_tutor.lessons.framework.view import View

log = logging.getLogger(__name__)

Notify = Callable[[str, str, str], None]  # (title, body, color): a note for the student
LAGGING = (
    "Saving is delayed",
    "Your answers are kept here and will be saved as soon as the class database answers. "
    "Keep this page open.",
    "yellow",
)
SAVED = ("Progress saved", "Your answers are saved.", "green")
UNREADABLE = (
    "Earlier progress not shown yet",
    "The class database is busy: your earlier answers are safe and will show when you "
    "open this lesson again in a moment.",
    "yellow",
)


class ProgressRecorder:
    """Keeps one student's exercise results in the store, as they happen.

    Each changed check is queued for the store's writer thread (never written on the
    student's worker); the student is told when saving lags and when it caught up. What
    this process knows of the student's passes (read, queued or stored) stays known even
    while the database cannot be read. Database errors are logged, never shown raw.
    """

    def __init__(
        self, store: StoreBase | None, student: Student | None, notify: Notify | None = None
    ) -> None:
        self.store, self.student, self.notify = store, student, notify
        self._seen: dict[tuple[str, str], tuple[bool, str]] = {}
        self._known: set[tuple[str, str]] = set()  # (lesson, exercise) passes known here
        self._current: tuple[str, Lesson] | None = None  # the lesson open now (restore)

    def restore(self, lesson_id: str, lesson: Lesson) -> None:
        """Mark the checks this student passed before (another visit, a restart) as passed,
        for this lesson *and robot* (:meth:`Lesson.progress_key`).

        Stored rows are never rewritten. A row from before checks were kept per robot (the
        bare check name, for a check now kept per robot) counts for the lesson's default
        robot, where the student was first asked it: that migrates old progress without
        loss and without crediting the other robots' different questions."""
        if self.store is None or self.student is None:
            return
        self._current = (lesson_id, lesson)
        for name in self._passed_names(lesson_id, lesson):
            lesson.restore_passed(name)
        for check in lesson.view().checks:
            self._seen[(lesson_id, check.key or check.name)] = (check.passed, check.feedback)

    def record(self, lesson_id: str, view: View) -> None:
        """Queue every check whose result or feedback changed since last time (an attempt)."""
        if self.store is None or self.student is None:
            return
        for check in view.checks:
            exercise = check.key or check.name
            key, state = (lesson_id, exercise), (check.passed, check.feedback)
            if self._seen.get(key) != state:
                self._seen[key] = state
                if check.feedback or check.passed:
                    if check.passed:
                        self._known.add(key)
                    self.store.submit(
                        Attempt(
                            self.student.token,
                            lesson_id,
                            exercise,
                            check.passed,
                            time.time(),
                            self._notice,
                        )
                    )

    def passed(self, lesson_id: str | None = None) -> set[tuple[str, str]]:
        """``(lesson, exercise)`` pairs this student has passed: stored, queued, or known
        here (the store alone when it can be read; what is known here when it cannot)."""
        if self.store is None or self.student is None:
            return set()
        token = self.student.token
        found = {(a.lesson, a.exercise) for a in self.store.writer.pending(token) if a.passed}
        try:
            stored = self.store.passed(token, lesson_id)
        except DB_ERRORS as exc:
            log.warning("cannot read %s's progress now: %s", self.student.name, exc)
            self._say(UNREADABLE)
            stored = set()
        self._known |= stored | found
        return {k for k in self._known if lesson_id is None or k[0] == lesson_id}

    def _passed_names(self, lesson_id: str, lesson: Lesson) -> list[str]:
        """The checks of ``lesson`` (this robot) passed before (see :meth:`restore`)."""
        stored = {ex for done, ex in self.passed(lesson_id) if done == lesson_id}
        legacy_robot = lesson.robot.name == lesson.robots[0]
        return [
            name
            for name, _ in lesson.check_names()
            if (key := lesson.progress_key(name)) in stored
            or (key != name and name in stored and legacy_robot)
        ]

    def passed_count(self, lesson_id: str | None = None) -> int:
        """Distinct exercises this student has passed: in all lessons (every robot's count),
        or in one lesson — for the lesson open now, its checks passed on this robot (so
        "passed here" never exceeds the checks it has)."""
        current = self._current
        if lesson_id is not None and current is not None and current[0] == lesson_id:
            return len(self._passed_names(lesson_id, current[1]))
        return len(self.passed(lesson_id))

    def _notice(self, saved: bool) -> None:
        self._say(SAVED if saved else LAGGING)

    def _say(self, note: tuple[str, str, str]) -> None:
        if self.notify is not None:
            self.notify(*note)
