"""What the classroom reads of a student's session (a :class:`Member`), so that it never
imports :mod:`app.session` (which imports the classroom)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from jacobian_tutor.app.classroom.join import JoinForm
    from jacobian_tutor.app.classroom.recorder import ProgressRecorder
    from jacobian_tutor.lessons.framework import Lesson


class Member(Protocol):
    """A joined student's session as the dashboard and the class sync see it."""

    @property
    def display_name(self) -> str: ...
    @property
    def lesson_id(self) -> str: ...
    @property
    def lesson(self) -> Lesson | None: ...
    @property
    def progress(self) -> ProgressRecorder: ...
    @property
    def join_form(self) -> JoinForm | None: ...

    def pick_lesson(self, lesson_id: str) -> None:
        """Switch this student to a lesson (applied by their own worker)."""

    def notify(self, title: str, body: str, color: str) -> None:
        """Show this student a notification."""
