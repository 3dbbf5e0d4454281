"""Who a browser connection is: a student let in, the instructor, or not yet anyone.

A local tutor lets its one student in at once. A class shows the join form first
(:class:`~app.classroom.JoinForm`): nothing is built for the connection until the class code
and a name pass (then the student's progress is kept and their first lesson is built), or
the instructor code opens the dashboard instead.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from jacobian_tutor.app.classroom import (
    LOCAL_STUDENT,
    ClassConfig,
    Dashboard,
    JoinForm,
    ProgressRecorder,
)
from jacobian_tutor.app.classroom.member import Member
from jacobian_tutor.app.progress import Student
from jacobian_tutor.lessons.catalog import Registry


class Admission:
    """One connection's admission.

    Args:
        client: The viser client (or a fake, in tests).
        registry: The lessons offered (the dashboard lists them).
        config: The class (codes, store) or a local tutor.
        scheduler: Runs the dashboard.
        roster: The joined students (for the dashboard).
        admitted: Called once the student is in, with the lesson to start in (None: the
            server's; a returning student's last lesson, if offered here).
        notify: Shows the student a notification (progress notices).
        entered: Called once the connection is let in (a student, or the instructor's
            dashboard), with what to run once the server has sent it the shared scene
            (:class:`~app.viser_internals.scene_gate.SceneGate`): building the student's
            lesson (None: the dashboard, which needs no scene first).
    """

    def __init__(
        self,
        client: Any,
        registry: Registry,
        config: ClassConfig,
        scheduler: Any,
        roster: Callable[[], Sequence[Member]] | None,
        admitted: Callable[[str | None], None],
        notify: Callable[[str, str, str], None],
        entered: Callable[[Callable[[], None] | None], None] | None = None,
    ) -> None:
        self.client, self.registry, self.config, self.scheduler = (
            client,
            registry,
            config,
            scheduler,
        )
        self._on_admitted, self._notify = admitted, notify
        self._entered = entered
        self.display_name = LOCAL_STUDENT[0]
        self.progress = ProgressRecorder(None, None)
        self.dashboard: Dashboard | None = None
        self.admitted = False
        self.join_form: JoinForm | None = None
        if config.ask_name:  # a class: nothing is built until code and name pass
            self.join_form = JoinForm(
                client.gui, config, self._admit, lambda: self._open_dashboard(roster)
            )
        else:
            local = config.store.student(*LOCAL_STUDENT) if config.store is not None else None
            self._admit(local, LOCAL_STUDENT[0])

    def _admit(self, student: Student | None, name: str, lesson_id: str | None = None) -> None:
        """Let the student in: their progress is kept, their first lesson (``lesson_id``
        if offered here: where a returning student was) gets built."""
        self.display_name = name
        self.progress = ProgressRecorder(self.config.store, student, self._notify)
        self.admitted = True
        start = lesson_id if lesson_id in self.registry.entries else None
        if self._entered is None:
            self._on_admitted(start)
        else:  # the lesson is built once the shared scene is on its way
            self._entered(lambda: self._on_admitted(start))

    def _open_dashboard(self, roster: Callable[[], Sequence[Member]] | None) -> None:
        """This connection is the instructor's: show the dashboard instead of a lesson."""
        if self._entered is not None:
            self._entered(None)
        self.dashboard = Dashboard(self.client, self.registry, self.config, roster or (lambda: ()))
        self.scheduler.wake(self.dashboard)

    def close(self) -> None:
        """The connection is gone: the dashboard stops."""
        if self.dashboard is not None:
            self.dashboard.closed = True
            self.scheduler.forget(self.dashboard)
