"""The lesson a student is in: which one, on which robot, drawn by which renderer.

Built on the student's scheduler worker when they pick a lesson or a robot; the old panel's
elements are hidden at once and removed :data:`~app.gui.LIVE_REMOVE_DELAY` later (by the
step that is due then: no thread per switch).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from jacobian_tutor.app.arms import SharedRobots
from jacobian_tutor.app.classroom import LOCAL_STUDENT, ProgressRecorder
from jacobian_tutor.app.controls import InputSink
from jacobian_tutor.app.gui import LIVE_REMOVE_DELAY, Picker, remove_quietly
from jacobian_tutor.app.mailbox import LessonPicked, RobotPicked, Switch
from jacobian_tutor.app.renderer import ClientLike, Renderer
from jacobian_tutor.lessons.catalog import Registry
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import Lesson


class StudentLesson:
    """One student's current lesson, robot, renderer and lesson picker.

    Args:
        client: The viser client (or a fake, in tests).
        registry: The lessons offered.
        shared: The shared robot meshes.
        sink: Where the panel and the gizmo deliver inputs (the session).
        lesson_id: The lesson to build first (by the first :class:`LessonPicked`).
        robot: The robot to build first (None: the lesson's default).
    """

    def __init__(
        self,
        client: ClientLike,
        registry: Registry,
        shared: SharedRobots,
        sink: InputSink,
        lesson_id: str,
        robot: str | None,
    ) -> None:
        self.client, self.registry, self.shared, self.sink = client, registry, shared, sink
        self.lesson: Lesson | None = None
        self.lesson_id = lesson_id
        self.robot_name = robot
        self.renderer: Renderer | None = None
        self.picker: Picker | None = None
        self._removals: list[tuple[float, Any]] = []  # (when, GUI element) to remove then
        if hasattr(client.camera, "on_update"):  # refit the first view as the canvas settles
            client.camera.on_update(self._on_camera)

    def switch(
        self,
        switches: list[Switch],
        now: float,
        progress: ProgressRecorder,
        notify: Callable[[str, str, str], None],
    ) -> bool:
        """Build the lesson / robot the newest ``switches`` ask for (a refusal is shown);
        True if a new lesson was built."""
        lesson_id, robot = self.lesson_id, None
        for event in switches:
            if isinstance(event, LessonPicked):
                lesson_id = event.lesson_id
            elif isinstance(event, RobotPicked):
                robot = event.robot
        try:
            self._build(lesson_id, robot, now, progress)
        except InputError as exc:
            notify("Not available", str(exc), "yellow")
            return False
        finally:
            self.show_picker()
        return True

    def show_marks(self, marks: Mapping[str, str]) -> None:
        """Mark the picker's catalog with the student's progress (:mod:`app.marks`)."""
        if self.picker is not None:
            self.picker.show_marks(marks)

    def show_picker(self) -> None:
        """Show the picker at the current lesson and robot (after a switch or an error)."""
        if self.picker is not None and self.lesson is not None and self.robot_name is not None:
            self.picker.show(self.lesson_id, self.robot_name)

    def _build(
        self, lesson_id: str, robot: str | None, now: float, progress: ProgressRecorder
    ) -> None:
        if self.picker is None:
            self.picker = Picker(self.client.gui, self.registry, self.sink)
        entry = self.registry.get(lesson_id)
        if robot is None:  # a new lesson starts with its own robot; a new robot keeps it
            same = lesson_id == self.lesson_id and self.robot_name in entry.robots
            robot = self.robot_name if same else entry.robots[0]
        robot = self.registry.check_robot(lesson_id, robot)
        self._ensure_meshes(robot)
        lesson = self.registry.create(lesson_id, robot)
        student = progress.student
        if student is not None and student.class_code != LOCAL_STUDENT[1]:
            # each student of a class gets their own rounds' numbers (issue 19); the one
            # user of a local tutor keeps the unseeded rounds (the same as a headless lesson)
            lesson.set_student(student.token)
        progress.restore(lesson_id, lesson)
        # One batch: the old lesson's scene removed and its panel hidden, the new one built
        # and drawn (the browser draws the switch once). The robot staying, its arm stays.
        with self.client.atomic():
            kept = None
            if self.renderer is not None:
                same = robot == self.robot_name
                later = self.renderer.remove(keep_arm=same)
                kept = self.renderer.scene.arm if same else None
                self._removals += [(now + LIVE_REMOVE_DELAY, handle) for handle in later]
                self.renderer = None
            # A new robot or lesson gets its own first view (a lesson may lay a map beside
            # the arm).
            new_view = (
                robot != self.robot_name or lesson_id != self.lesson_id or self.lesson is None
            )
            self.lesson, self.lesson_id, self.robot_name = lesson, lesson_id, robot
            path = self.registry.path(lesson_id)
            self.renderer = Renderer(
                self.client, lesson, self.sink, set_camera=new_view, path=path, arm=kept
            )
            self.renderer.render(lesson.view(), lesson.controls(), now)

    def remove_due(self, now: float) -> float | None:
        """Remove the old panels' elements whose delay has passed; return when the next
        one is due."""
        if not self._removals:
            return None
        due = [(at, h) for at, h in self._removals if at <= now]
        self._removals = [(at, h) for at, h in self._removals if at > now]
        for _, handle in due:
            remove_quietly(handle)
        return min((at for at, _ in self._removals), default=None)

    def _on_camera(self, camera: Any) -> None:
        renderer = self.renderer
        if renderer is not None:
            renderer.refit(camera)

    def _ensure_meshes(self, robot: str) -> None:
        """Load the robot's shared meshes, showing progress while that takes time."""
        if self.shared.installed(robot):
            return
        note = self.client.add_notification(
            f"Loading {robot}", "Loading the robot's meshes…", loading=True, with_close_button=False
        )
        self.client.flush()
        try:
            self.shared.ensure(robot)
        finally:
            note.remove()

    def close(self) -> None:
        """The browser is gone, and its elements with it."""
        self.lesson = None
        self.renderer = None
        self.picker = None
        self._removals = []
