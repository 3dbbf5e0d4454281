"""One student (one browser connection): their own lesson, panel, scene and inputs.

viser callbacks call the :class:`~app.controls.InputSink` methods, which only record the
latest value per input (a burst of slider events keeps the last) and wake the scheduler.
:meth:`Session.step` then runs on a scheduler worker: apply the inputs to the lesson, tick
it while it animates, take its view and render what changed. Lesson code runs only there.
"""

from __future__ import annotations

import itertools
import logging
import threading
import time
from collections.abc import Callable, Hashable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from jacobian_tutor.app.arms import SharedRobots
from jacobian_tutor.app.classroom import (
    LOCAL_STUDENT,
    ClassConfig,
    Dashboard,
    JoinForm,
    ProgressRecorder,
)
from jacobian_tutor.app.gui import LIVE_REMOVE_DELAY, Picker, remove_quietly
from jacobian_tutor.app.progress import Student
from jacobian_tutor.app.registry import Registry
from jacobian_tutor.app.renderer import ClientLike, Renderer
from jacobian_tutor.app.scene import TargetGizmo
from jacobian_tutor.app.viser_internals.wire import frame_queued
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import Lesson

if TYPE_CHECKING:
    from jacobian_tutor.app.scheduler import Scheduler

log = logging.getLogger(__name__)

TICK_INTERVAL = 1.0 / 30.0  # an animating lesson is ticked at ~30 Hz
MAX_DT = 0.1  # a late tick never advances a lesson by more than this
# Simulation is paid per rendered frame: a tick may spend this much CPU (seconds), from
# SIM_BUDGET[0] when the scheduler keeps up to SIM_BUDGET[1] when it is fully loaded
# (Scheduler.load). A lesson whose simulated time costs more than that advances less
# than the wall time per frame (slow motion) instead of every student's frames stalling.
SIM_BUDGET = (0.004, 0.0003)
MIN_SIM_DT = 1.0 / 120.0  # a tick always advances a lesson by at least this (or the wall dt)
# Back-pressure per student: while the previous frame still waits in viser's per-client
# buffer (its event-loop thread has not taken it yet), a step would only compute poses
# that replace the queued ones unseen. The step then waits (inputs kept, checked again
# HOLD_POLL later, or the scheduler's interval after the held step if that is longer), for
# at most HOLD_MAX since it was first held, then runs anyway.
HOLD_POLL = 0.004
HOLD_MAX = 0.1
NOTIFY_REPEAT = 3.0  # seconds before the same notification is shown again
_NONE = object()  # "no pending input" (None is a value: a reset has none)


class Session:
    """A student's state on the server; freed when their browser disconnects.

    Args:
        client: The viser client handle (or a fake, in tests).
        registry: The lessons offered.
        shared: The shared robot meshes.
        scheduler: Runs :meth:`step`.
        lesson_id: Lesson to start with.
        robot: Robot to start with (None: the lesson's default).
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
    ) -> None:
        self.client = client
        self.registry = registry
        self.shared = shared
        self.scheduler = scheduler
        self.closed = False
        self.lesson: Lesson | None = None
        self.lesson_id = lesson_id
        self.robot_name = robot
        self.renderer: Renderer | None = None
        if hasattr(client.camera, "on_update"):  # refit the first view as the canvas settles
            client.camera.on_update(self._on_camera)
        self.picker: Picker | None = None
        self._lock = threading.Lock()
        self._pending: dict[Hashable, Any] = {("lesson",): lesson_id, ("robot",): robot}
        self._presses = itertools.count()
        self._last_tick: float | None = None
        self._sim_cost = 0.0  # CPU seconds per simulated second of this lesson (moving avg)
        self._held_since: float | None = None  # first held step of the frame waited for
        self.holds = 0  # steps held back (for tests and benchmarks)
        # Moving average of "this frame was held back first": the share of this student's
        # frames paced by the network side rather than by the workers (see :meth:`load`).
        self.pressure = 0.0
        self._notified: dict[tuple[str, str], float] = {}
        self._removals: list[tuple[float, Any]] = []  # (when, GUI element) to remove then
        self.steps = 0
        self.config = config if config is not None else ClassConfig()
        self.display_name = LOCAL_STUDENT[0]
        self.progress = ProgressRecorder(None, None)
        self.dashboard: Dashboard | None = None
        self.admitted = False
        if self.config.ask_name:
            # A classroom: nothing is built for this connection until code and name pass.
            self._pending.clear()
            self.join_form: JoinForm | None = JoinForm(
                client.gui, self.config, self._admit, lambda: self._open_dashboard(roster)
            )
        else:
            self.join_form = None
            store = self.config.store
            local = store.student(*LOCAL_STUDENT) if store is not None else None
            self._admit(local, LOCAL_STUDENT[0])

    # -- joining ---------------------------------------------------------------------------
    def _admit(self, student: Student | None, name: str) -> None:
        """Let the student in: their progress is kept, their first lesson gets built."""
        self.display_name = name
        self.progress = ProgressRecorder(self.config.store, student, self.notify)
        self.admitted = True
        self._record(("lesson",), self.lesson_id)

    def _open_dashboard(self, roster: Callable[[], Sequence[Session]] | None) -> None:
        """This connection is the instructor's: show the dashboard instead of a lesson."""
        self.dashboard = Dashboard(
            self.client,
            self.registry,
            self.config,
            roster or (lambda: ()),
        )
        self.scheduler.wake(self.dashboard)

    # -- InputSink: called from viser's threads; record only -----------------------------
    def _record(self, key: Hashable, value: Any = None) -> None:
        with self._lock:
            self._pending.pop(key, None)  # re-insert: inputs apply in arrival order
            self._pending[key] = value
        self.scheduler.wake(self)

    def _record_drag(self, target: TargetGizmo) -> None:
        """Record that ``target`` holds a new drag pose. Woken once per step, not per
        message: while the key is pending, a wake was made for it and no step took it."""
        key = ("target",)
        with self._lock:
            queued = self._pending.pop(key, _NONE) is target
            self._pending[key] = target  # re-insert: inputs apply in arrival order
        if not queued:
            self.scheduler.wake(self)

    def joint(self, index: int, value: float) -> None:
        self._record(("joint", index), value)

    def control(self, name: str, value: Any) -> None:
        self._record(("control", name), value)

    def press(self, name: str) -> None:
        self._record(("press", name, next(self._presses)))

    def reset(self) -> None:
        self._record(("reset",))

    def target(self, T_world_target: np.ndarray) -> None:
        self._record(("target",), T_world_target)

    def drag(self, client_id: int, drag: tuple[str, str, Sequence[float], Sequence[float]]) -> bool:
        """A drag message of this client's target gizmo, taken before viser dispatches it
        (the guard's fast path); False if it is not for the current gizmo
        (viser's own handlers then get it)."""
        renderer = self.renderer
        target = renderer.scene.target if renderer is not None else None
        name, owner, wxyz, position = drag
        if self.closed or target is None or not target.owns(name, owner):
            return False
        target.drag(wxyz, position, client_id)
        self._record_drag(target)  # the step takes the newest pose from the gizmo
        return True

    def refresh(self) -> None:
        """Draw the lesson again on the next step (code outside the browser changed it: a
        notebook, :mod:`jacobian_tutor.notebook`)."""
        self._record(("refresh",))

    def pick_lesson(self, lesson_id: str) -> None:
        self._record(("lesson",), lesson_id)

    def pick_robot(self, robot: str) -> None:
        self._record(("robot",), robot)

    def pending_keys(self) -> set[Hashable]:
        """Keys of inputs recorded and not yet applied."""
        with self._lock:
            return set(self._pending)

    # -- the worker side -----------------------------------------------------------------
    def step(self, now: float) -> float | None:
        """Apply pending inputs, tick, render; return when to run again (or None: idle).

        Held back instead (nothing applied, the inputs kept; run again :data:`HOLD_POLL`
        later) while this student's previous frame waits unsent in viser's buffer, for at
        most :data:`HOLD_MAX`."""
        if self.closed:
            return None
        if frame_queued(self.client):
            if self._held_since is None:
                self._held_since = now
            if now - self._held_since < HOLD_MAX:
                self.holds += 1
                return now + HOLD_POLL
        held, self._held_since = self._held_since is not None, None
        self.pressure += 0.2 * (float(held) - self.pressure)
        return self._step(now)

    def _step(self, now: float) -> float | None:
        """One frame: apply pending inputs, tick, render."""
        with self._lock:
            inputs, self._pending = self._pending, {}
        if self.closed:
            return None
        self.steps += 1
        switched = self._switch(inputs, now)
        removal = self._remove_due(now)
        lesson, renderer = self.lesson, self.renderer
        if lesson is None or renderer is None:
            return removal
        for key, value in inputs.items():
            if not switched:  # inputs recorded before a switch belong to the old panel
                self._apply(lesson, key, value)
        ticked = self._tick(lesson, now)
        if self.closed:  # the browser left while the lesson computed
            return None
        renderer.pace(self.load())
        if inputs or ticked or renderer.panel_stale(now):
            # Readouts and plots only for the frames whose panel texts are due (a person
            # reads them at a few Hz); the other frames move the arm and the scene. (A
            # switch hides the old live panel at once and removes it LIVE_REMOVE_DELAY
            # later, so its last texts never meet its removal in one browser frame.)
            full = renderer.wants_readouts(now)
            view = lesson.view(readouts=full)
            pending = self.pending_keys()
            due = renderer.render(view, lesson.controls(), now, pending, readouts=full)
            self.progress.record(self.lesson_id, view)
        else:
            due = renderer.flush(now, self.pending_keys())
        again = now + TICK_INTERVAL if lesson.animating() else None
        wanted = [t for t in (again, due, removal) if t is not None]
        return min(wanted) if wanted else None

    def _remove_due(self, now: float) -> float | None:
        """Remove the old panels' elements whose delay has passed (no thread per switch:
        the step that is due then does it); return when the next one is due."""
        if not self._removals:
            return None
        due = [(at, h) for at, h in self._removals if at <= now]
        self._removals = [(at, h) for at, h in self._removals if at > now]
        for _, handle in due:
            remove_quietly(handle)
        return min((at for at, _ in self._removals), default=None)

    def _switch(self, inputs: dict[Hashable, Any], now: float) -> bool:
        """Build the requested lesson/robot if the inputs ask for one; True if they did."""
        if ("lesson",) not in inputs and ("robot",) not in inputs:
            return False
        lesson_id = inputs.pop(("lesson",), self.lesson_id)
        robot = inputs.pop(("robot",), None)
        try:
            self._build(lesson_id, robot, now)
        except InputError as exc:
            self.notify("Not available", str(exc), "yellow")
        finally:
            if self.picker is not None and self.lesson is not None:
                assert self.robot_name is not None
                self.picker.show(self.lesson_id, self.robot_name)
        return True

    def _build(self, lesson_id: str, robot: str | None, now: float) -> None:
        if self.picker is None:
            self.picker = Picker(self.client.gui, self.registry, self)
        entry = self.registry.get(lesson_id)
        if robot is None:  # a new lesson starts with its own robot; a new robot keeps it
            same = lesson_id == self.lesson_id and self.robot_name in entry.robots
            robot = self.robot_name if same else entry.robots[0]
        robot = self.registry.check_robot(lesson_id, robot)
        self._ensure_meshes(robot)
        lesson = self.registry.create(lesson_id, robot)
        self.progress.restore(lesson_id, lesson)
        if self.renderer is not None:
            later = self.renderer.remove()
            self._removals += [(now + LIVE_REMOVE_DELAY, handle) for handle in later]
            self.renderer = None
        # A new robot or lesson gets its own first view (a lesson may lay a map beside the arm).
        new_view = robot != self.robot_name or lesson_id != self.lesson_id or self.lesson is None
        self.lesson, self.lesson_id, self.robot_name = lesson, lesson_id, robot
        self._last_tick = None
        self._sim_cost = 0.0
        path = self.registry.path(lesson_id)
        self.renderer = Renderer(self.client, lesson, self, set_camera=new_view, path=path)
        self.renderer.render(lesson.view(), lesson.controls(), now)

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

    def _apply(self, lesson: Lesson, key: Hashable, value: Any) -> None:
        """Give one input to the lesson; a rejected input is shown to the student."""
        assert isinstance(key, tuple)
        try:
            if key[0] == "joint":
                lesson.set_joint(key[1], value)
            elif key[0] == "control":
                lesson.set_control(key[1], value)
            elif key[0] == "press":
                lesson.press(key[1])
            elif key[0] == "reset":
                lesson.reset()
            elif key[0] == "target":
                T = value.take() if isinstance(value, TargetGizmo) else value
                if T is not None:
                    lesson.set_target(T)
        except InputError as exc:
            self.notify("Input rejected", str(exc), "yellow")

    def _tick(self, lesson: Lesson, now: float) -> bool:
        if not lesson.animating():
            self._last_tick = None
            return False
        last = self._last_tick
        dt = TICK_INTERVAL if last is None else min(max(now - last, 0.0), MAX_DT)
        self._last_tick = now
        dt = min(dt, self.sim_dt_limit())
        t0 = time.thread_time()
        ticked = bool(lesson.tick(dt))
        if dt > 0:
            rate = (time.thread_time() - t0) / dt
            self._sim_cost = rate if self._sim_cost == 0.0 else 0.8 * self._sim_cost + 0.2 * rate
        return ticked

    def load(self) -> float:
        """How loaded the server is for this student, 0–1: the scheduler's load (its workers
        lag), or this student's :attr:`pressure` if higher. Held-back steps are cheap and
        start on time, so with back-pressure the workers lag less while the server is just
        as full (the event-loop thread is then the bottleneck): the scheduler's load alone
        would then buy every tick more simulation and every panel more texts, making each
        delivered frame dearer. A student whose frames wait for the network counts as
        fully loaded instead."""
        return max(float(getattr(self.scheduler, "load", 0.0)), self.pressure)

    def sim_dt_limit(self) -> float:
        """The most simulated time one tick may advance now: what the frame's CPU budget
        (:data:`SIM_BUDGET`, by :meth:`load`) buys at this lesson's measured cost."""
        if self._sim_cost <= 0.0:
            return MAX_DT
        idle, loaded = SIM_BUDGET
        budget = idle * (loaded / idle) ** self.load()  # geometric: 4 → 1.1 → 0.3 ms
        return min(MAX_DT, max(MIN_SIM_DT, budget / self._sim_cost))

    def step_failed(self, exc: Exception) -> None:
        """Show a lesson's exception to this student (the scheduler has logged it)."""
        self.notify("Lesson error", f"{type(exc).__name__}: {exc}", "red")
        if self.picker is not None and self.lesson is not None and self.robot_name is not None:
            self.picker.show(self.lesson_id, self.robot_name)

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
        if self.dashboard is not None:
            self.dashboard.closed = True
            self.scheduler.forget(self.dashboard)
        self.lesson = None
        self.renderer = None
        self.picker = None
        self._removals = []  # the browser is gone, and its elements with it
