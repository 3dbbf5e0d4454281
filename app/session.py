"""One student (one browser connection): their own lesson, panel, scene and inputs.

viser callbacks call the :class:`~app.controls.InputSink` methods, which only post a typed
event to the student's :class:`~app.mailbox.Mailbox` (a burst of slider events keeps the
last) and wake the scheduler. :meth:`Session.step` then runs on a scheduler worker: apply
the events to the lesson, tick it while it animates, take its view and render what changed.
Lesson code runs only there. The session's jobs live in their own parts: who the
connection is (:class:`~app.admission.Admission`), its inputs (the mailbox), how fast it
runs (:class:`~app.pacing.Pacing`) and the lesson it is in
(:class:`~app.student_lesson.StudentLesson`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from jacobian_tutor.app.admission import Admission
from jacobian_tutor.app.arms import SharedRobots
from jacobian_tutor.app.classroom import ClassConfig, Dashboard, JoinForm, ProgressRecorder
from jacobian_tutor.app.export import ExportRequested
from jacobian_tutor.app.mailbox import (
    ControlSet,
    Event,
    JointSet,
    LessonPicked,
    Mailbox,
    Pressed,
    Refresh,
    Reset,
    RobotPicked,
    Switch,
    TargetDragged,
)
from jacobian_tutor.app.marks import LessonMarks
from jacobian_tutor.app.pacing import TICK_INTERVAL, Pacing
from jacobian_tutor.app.place import LocalPlace
from jacobian_tutor.app.renderer import ClientLike, Renderer
from jacobian_tutor.app.scene import TargetGizmo
from jacobian_tutor.app.student_lesson import StudentLesson
from jacobian_tutor.app.viser_internals.keys import run_script
from jacobian_tutor.app.viser_internals.navigation import top_script
from jacobian_tutor.lessons.catalog import Registry
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import Lesson

if TYPE_CHECKING:
    from jacobian_tutor.app.scheduler import Scheduler

NOTIFY_REPEAT = 3.0  # seconds before the same notification is shown again


class Session:
    """A student's state on the server; freed when their browser disconnects.

    Args:
        client: The viser client handle (or a fake, in tests).
        registry: The lessons offered.
        shared: The shared robot meshes.
        scheduler: Runs :meth:`step`.
        lesson_id: Lesson to start with.
        robot: Robot to start with (None: the lesson's default).
        config: The class (codes, store), or a local tutor for one person.
        roster: The joined students (the instructor's dashboard lists them).
        entered: Called when the connection is let in (see :class:`~app.admission.Admission`).
    """

    def __init__(
        self,
        client: ClientLike,
        registry: Registry,
        shared: SharedRobots,
        scheduler: Scheduler,
        lesson_id: str,
        robot: str | None = None,
        config: ClassConfig | None = None,
        roster: Callable[[], Sequence[Session]] | None = None,
        entered: Callable[[Callable[[], None] | None], None] | None = None,
    ) -> None:
        self.client = client
        self.scheduler = scheduler
        self.closed = False
        self.steps = 0
        self.mailbox = Mailbox(lambda: scheduler.wake(self))
        self.pacing = Pacing(client, scheduler)
        self.state = StudentLesson(client, registry, shared, self, lesson_id, robot)
        self._notified: dict[tuple[str, str], float] = {}
        self._start = (lesson_id, robot)
        self.marks = LessonMarks()
        self._stored: set[tuple[str, str]] = set()  # the store's passes, read at each switch
        cfg = config if config is not None else ClassConfig()
        # A local tutor's page offers the place it kept (a reload); a class's join form does.
        self.place = None if cfg.ask_name else LocalPlace(client.gui, registry, self._go_back)
        self.admission = Admission(
            client,
            registry,
            cfg,
            scheduler,
            roster,
            self._admitted,
            self.notify,
            entered,
        )

    def _admitted(self, lesson_id: str | None = None) -> None:
        """The student is in: build their first lesson (``lesson_id``: where they were)."""
        start, robot = self._start
        if lesson_id and lesson_id != start:  # another lesson starts with its own robot
            robot = None
        lesson_id = lesson_id or start
        self.mailbox.post(RobotPicked(robot))
        self.mailbox.post(LessonPicked(lesson_id))

    def _go_back(self, lesson_id: str, robot: str) -> None:
        """The page offered the place it kept (a reload of a local tutor's page): go there."""
        if (lesson_id, robot) != (self.state.lesson_id, self.state.robot_name):
            self.mailbox.post(RobotPicked(robot))
            self.mailbox.post(LessonPicked(lesson_id))

    # -- what the server, the classroom and tests read ---------------------------------
    @property
    def lesson(self) -> Lesson | None:
        return self.state.lesson

    @property
    def lesson_id(self) -> str:
        return self.state.lesson_id

    @property
    def robot_name(self) -> str | None:
        return self.state.robot_name

    @property
    def renderer(self) -> Renderer | None:
        return self.state.renderer

    @property
    def admitted(self) -> bool:
        return self.admission.admitted

    @property
    def display_name(self) -> str:
        return self.admission.display_name

    @property
    def progress(self) -> ProgressRecorder:
        return self.admission.progress

    @property
    def dashboard(self) -> Dashboard | None:
        return self.admission.dashboard

    @property
    def join_form(self) -> JoinForm | None:
        return self.admission.join_form

    # -- InputSink: called from viser's threads; post only -------------------------------
    def joint(self, index: int, value: float) -> None:
        self.mailbox.post(JointSet(index, value))

    def control(self, name: str, value: object) -> None:
        self.mailbox.post(ControlSet(name, value))

    def press(self, name: str) -> None:
        self.mailbox.post(Pressed.new(name))

    def reset(self) -> None:
        self.mailbox.post(Reset())

    def target_moved(self, gizmo: TargetGizmo) -> None:
        """The gizmo holds a newer drag pose (the one drag route: viser's callback and the
        guard's fast path both end here). Woken once per step, not per message."""
        self.mailbox.post(TargetDragged(gizmo))

    def drag(self, client_id: int, drag: tuple[str, str, Sequence[float], Sequence[float]]) -> bool:
        """A drag message of this client's target gizmo, taken before viser dispatches it
        (the guard's fast path); False if it is not for the current gizmo (viser's own
        handlers then get it)."""
        renderer = self.state.renderer
        target = renderer.scene.target if renderer is not None else None
        name, owner, wxyz, position = drag
        if self.closed or target is None or not target.owns(name, owner):
            return False
        target.drag(wxyz, position, client_id)  # calls no one: the event is posted here
        self.target_moved(target)
        return True

    def refresh(self) -> None:
        """Draw the lesson again on the next step (code outside the browser changed it: a
        notebook, :mod:`jacobian_tutor.notebook`)."""
        self.mailbox.post(Refresh())

    def export_report(self) -> None:
        """Send the student their view as PNG and the plots as CSV (:mod:`app.export`)."""
        self.mailbox.post(ExportRequested(self.client))

    def pick_lesson(self, lesson_id: str) -> None:
        self.mailbox.post(LessonPicked(lesson_id))

    def pick_robot(self, robot: str) -> None:
        self.mailbox.post(RobotPicked(robot))

    # -- the worker side -----------------------------------------------------------------
    def step(self, now: float) -> float | None:
        """Apply pending inputs, tick, render; return when to run again (or None: idle).

        Held back instead (nothing applied, the inputs kept) while this student's previous
        frame waits unsent in viser's buffer (:meth:`Pacing.hold`)."""
        if self.closed:
            return None
        again = self.pacing.hold(now)
        return again if again is not None else self._step(now)

    def _step(self, now: float) -> float | None:
        """One frame: apply pending inputs, tick, render."""
        events = self.mailbox.take()
        if self.closed:
            return None
        self.steps += 1
        state, pacing = self.state, self.pacing
        switches = [e for e in events if isinstance(e, Switch)]
        before = state.lesson_id if state.lesson is not None else None
        if switches and state.switch(switches, now, self.progress, self.notify):
            pacing.restart()
            self._switched(before)
        removal = state.remove_due(now)
        lesson, renderer = state.lesson, state.renderer
        if lesson is None or renderer is None:
            return removal
        if not switches:  # inputs posted before a switch belong to the old panel
            for event in events:
                self._apply(lesson, event, renderer)
        ticked = pacing.tick(lesson, now)
        if self.closed:  # the browser left while the lesson computed
            return None
        renderer.pace(pacing.load())
        if events or ticked or renderer.panel_stale(now):
            # Readouts and plots only for the frames whose panel texts are due (a person
            # reads them at a few Hz); the other frames move the arm and the scene. (A
            # switch hides the old live panel at once and removes it LIVE_REMOVE_DELAY
            # later, so its last texts never meet its removal in one browser frame.)
            full = renderer.wants_readouts(now)
            view = lesson.view(readouts=full)
            waiting = self.mailbox.waiting()
            due = renderer.render(view, lesson.controls(), now, waiting, readouts=full)
            self.progress.record(state.lesson_id, view)
            if self.marks.record(state.lesson_id, view):  # a check newly passed
                state.show_marks(self.marks.marks(self._stored))
        else:
            due = renderer.flush(now, self.mailbox.waiting())
        again = now + TICK_INTERVAL if lesson.animating() else None
        wanted = [t for t in (again, due, removal) if t is not None]
        return min(wanted) if wanted else None

    def _switched(self, before: str | None) -> None:
        """After a lesson or robot was built: a new lesson opens at its top (``before``: the
        lesson left, None for the first), the page keeps the place (a local tutor), the
        picker's marks follow the student's progress."""
        state, lesson = self.state, self.state.lesson
        if lesson is None or state.robot_name is None:
            return
        if before is not None and before != state.lesson_id:
            run_script(self.client.gui, top_script(lesson.title))
        if self.place is not None:
            self.place.keep(state.lesson_id, state.robot_name)
        self.marks.learn(state.lesson_id, lesson)
        self._stored = self.progress.passed()
        state.show_marks(self.marks.marks(self._stored))

    def _apply(self, lesson: Lesson, event: Event, renderer: Renderer) -> None:
        """Give one input to the lesson; a rejected input is shown to the student."""
        try:
            event.apply(lesson)
        except InputError as exc:
            self.notify("Input rejected", str(exc), "yellow")
        else:
            if isinstance(event, ControlSet):
                renderer.student_applied(event.name, event.value)

    def step_failed(self, exc: Exception) -> None:
        """Show a lesson's exception to this student (the scheduler has logged it)."""
        self.notify("Lesson error", f"{type(exc).__name__}: {exc}", "red")
        self.state.show_picker()

    def notify(self, title: str, body: str, color: str) -> None:
        """A notification for this student (the same one at most every few seconds)."""
        now = time.monotonic()
        if now - self._notified.get((title, body), -1e9) < NOTIFY_REPEAT:
            return
        self._notified[(title, body)] = now
        self.client.add_notification(title, body, auto_close_seconds=6.0, color=color)

    def close(self) -> None:
        """Free the student's state (the browser disconnected)."""
        self.closed = True
        self.scheduler.forget(self)
        self.admission.close()
        self.state.close()
        self.mailbox.clear()
