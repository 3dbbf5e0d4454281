"""The one generic renderer: a lesson's declarations and views → one client's GUI and scene.

It knows the seam's data types (controls, views, overlays), never a particular lesson.
Every render is one ``client.atomic()`` batch containing only what changed since the last
one; diffing lives in the parts (:mod:`app.gui`, :mod:`app.scene`).
"""

from __future__ import annotations

from collections.abc import Collection, Hashable
from typing import Any, Protocol

import numpy as np

from app.controls import InputSink
from app.gui import LessonPanel
from app.scene import SceneRenderer, robot_size
from lessons.catalog import PathStep
from lessons.framework import Lesson
from lessons.framework.view import Image, View


class ClientLike(Protocol):
    """The part of ``viser.ClientHandle`` the renderer uses (tests pass a fake)."""

    scene: Any
    gui: Any
    camera: Any

    def atomic(self) -> Any: ...
    def flush(self) -> None: ...
    def add_notification(self, title: str, body: str, **kwargs: Any) -> Any: ...


def camera_for(lesson: Lesson) -> tuple[np.ndarray, np.ndarray]:
    """``(position, look_at)`` of a good first view of the lesson's robot.

    Planar arms: from above (+z) onto the xy-plane, the whole reach in view — and any image
    the lesson lays beside the arm (a heat map). Spatial arms: a 3/4 view from the front
    right, looking at the middle of the arm.
    """
    robot = lesson.robot
    size = robot_size(robot)
    if robot.planar:
        lo, hi = np.array([-size, -size]), np.array([size, size])
        for overlay in lesson.view().overlays:
            if isinstance(overlay, Image):
                half = 0.5 * np.asarray(overlay.size, dtype=float)
                lo = np.minimum(lo, np.asarray(overlay.center, dtype=float)[:2] - half)
                hi = np.maximum(hi, np.asarray(overlay.center, dtype=float)[:2] + half)
        extent = float(np.max(hi - lo)) / 2.0
        look_at = np.array([*(0.5 * (lo + hi)), 0.0])
        look_at[:2] += np.array([0.2, 0.1]) * size  # a little off-centre, clear of the panels
        return look_at + extent * np.array([0.0, -0.2, 2.1]), look_at
    ee = robot.fk(robot.neutral())[:3, 3]
    look_at = np.array([0.5 * ee[0], 0.5 * ee[1], 0.5 * max(ee[2], 0.4)])
    return look_at + size * np.array([2.3, -1.9, 1.1]), look_at


def pending_joints(pending: Collection[Hashable]) -> set[int]:
    """Joint indices with an unprocessed slider input (their sliders are not moved)."""
    return {k[1] for k in pending if isinstance(k, tuple) and k[:1] == ("joint",)}


def pending_controls(pending: Collection[Hashable]) -> set[str]:
    """Control names with an unprocessed input (their widgets are not overwritten)."""
    return {k[1] for k in pending if isinstance(k, tuple) and k[:1] == ("control",)}


class Renderer:
    """Draws one lesson for one client; build a new one when the lesson or robot changes.

    Args:
        client: The viser client (or a fake with ``scene``, ``gui``, ``camera``, ``atomic``).
        lesson: The student's lesson (its declarations are read once here).
        sink: Where the new GUI elements and the gizmo deliver inputs.
        set_camera: Move the client's camera to :func:`camera_for` the lesson's robot.
        path: The lesson's place on the guided path (its note and "Next lesson" step).
    """

    def __init__(
        self,
        client: ClientLike,
        lesson: Lesson,
        sink: InputSink,
        set_camera: bool = True,
        path: PathStep | None = None,
    ) -> None:
        self.client = client
        with client.atomic():
            self.panel = LessonPanel(client.gui, lesson, sink, path)
            self.scene = SceneRenderer(
                client.scene, lesson.robot.name, lesson.target_spec(), sink.target, lesson.robot
            )
            if set_camera:
                position, look_at = camera_for(lesson)
                client.camera.position = position
                client.camera.look_at = look_at

    def render(
        self, view: View, controls: Any, now: float, pending: Collection[Hashable] = ()
    ) -> float | None:
        """Send what changed in ``view`` (and in the declared controls' values).

        Args:
            view: The lesson's view.
            controls: ``lesson.controls()`` now (values may have changed).
            now: Monotonic seconds (for the plot throttle).
            pending: Keys of inputs recorded but not yet applied; their widgets are left
                as the student set them.

        Returns:
            When throttled panel texts or plot data want a :meth:`flush`, or None.
        """
        with self.client.atomic():
            self.scene.draw(view, target_pending=("target",) in pending)
            return self.panel.draw(
                view,
                controls,
                now,
                skip_joints=pending_joints(pending),
                skip_controls=pending_controls(pending),
            )

    def flush(self, now: float, pending: Collection[Hashable] = ()) -> float | None:
        """Send throttled panel texts and plot data that are due (no lesson code runs);
        sliders with an unprocessed input (``pending``) are left alone."""
        with self.client.atomic():
            return self.panel.flush(now, skip_joints=pending_joints(pending))

    def remove(self) -> None:
        """Remove this lesson's GUI and scene nodes from the client."""
        with self.client.atomic():
            self.scene.remove()
            self.panel.remove()
