"""The one generic renderer: a lesson's declarations and views → one client's GUI and scene.

It knows the seam's data types (controls, views, overlays), never a particular lesson.
Every render is one ``client.atomic()`` batch containing only what changed since the last
one; diffing lives in the parts (:mod:`app.gui`, :mod:`app.scene`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Collection
from typing import Any, Protocol

import numpy as np

from jacobian_tutor.app.arms import ArmDrawer
from jacobian_tutor.app.controls import InputSink
from jacobian_tutor.app.framing import (
    PLANAR_DIRECTION,
    SPATIAL_DIRECTION,
    fit_camera,
    view_points,
)
from jacobian_tutor.app.gui import LessonPanel
from jacobian_tutor.app.mailbox import ControlSet, Event, JointSet, TargetDragged
from jacobian_tutor.app.scene import SceneRenderer, robot_size
from jacobian_tutor.lessons.catalog import PathStep
from jacobian_tutor.lessons.framework import Lesson
from jacobian_tutor.lessons.framework.view import Ellipsoid, Image, Points, Polyline, Text, View

SETTLE_TIME = 3.0  # s: the first view is refitted to the canvas size only this long


class ClientLike(Protocol):
    """The part of ``viser.ClientHandle`` the renderer uses (tests pass a fake)."""

    scene: Any
    gui: Any
    camera: Any

    def atomic(self) -> Any: ...
    def flush(self) -> None: ...
    def add_notification(self, title: str, body: str, **kwargs: Any) -> Any: ...


def lens(camera: Any) -> tuple[float, float]:
    """``(fov, aspect)`` the client reported; a 75° field of view and a 3:4 canvas when it has
    not said (or a test's fake camera)."""
    try:
        fov, aspect = float(camera.fov), float(camera.aspect)
    except (AttributeError, AssertionError, TypeError, ValueError, ZeroDivisionError):
        return math.radians(75.0), 0.75
    if not (math.isfinite(fov) and 0.1 < fov < 3.0 and math.isfinite(aspect) and aspect > 0.1):
        return math.radians(75.0), 0.75
    return fov, aspect


def planar_camera(
    lesson: Lesson, fov: float = math.radians(75.0), aspect: float = 0.75, view: View | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """``(position, look_at)`` of a planar arm's first view: from above (+z) onto the
    xy-plane, fitted to the canvas (``fov``, width/``aspect``) around :func:`planar_frame`:
    the whole reach (the arm stays in view wherever it is moved), and any image (a heat
    map), ellipse, line and point set ``view`` (default: the lesson's) draws."""
    return fit_camera(planar_points(lesson, view), PLANAR_DIRECTION, fov, aspect)


def planar_points(lesson: Lesson, view: View | None = None) -> np.ndarray:
    """(4, 3) the corners of :func:`planar_frame` in the plane z = 0."""
    lo, hi = planar_frame(lesson, view)
    return np.array([[x, y, 0.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])


def planar_frame(lesson: Lesson, view: View | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(lo, hi)`` (2,) each: the xy box of a planar arm's first view: the whole reach
    around the base, any image (a heat map), every ellipsoid (its bounding box), line and
    point set the view (default: the lesson's) draws (manipulability's unit circle or sphere
    of joint rates left of the arm, a force ellipse)."""
    size = robot_size(lesson.robot)
    lo, hi = np.array([-size, -size]), np.array([size, size])
    for overlay in (view if view is not None else lesson.view()).overlays:
        if isinstance(overlay, Image):
            half = 0.5 * np.asarray(overlay.size, dtype=float)
            lo = np.minimum(lo, np.asarray(overlay.center, dtype=float)[:2] - half)
            hi = np.maximum(hi, np.asarray(overlay.center, dtype=float)[:2] + half)
        elif isinstance(overlay, Ellipsoid):  # the unit sphere of joint rates, an ellipse
            c, A = np.asarray(overlay.center, dtype=float), np.asarray(overlay.axes, dtype=float)
            reach = np.abs(A[:2]).sum(axis=1) if A.shape == (3, 3) else np.zeros(2)
            if np.isfinite(c).all() and np.isfinite(reach).all():
                lo, hi = np.minimum(lo, c[:2] - reach), np.maximum(hi, c[:2] + reach)
        elif isinstance(overlay, Polyline | Points | Text):  # a map's axes and tick values
            pts = overlay.position if isinstance(overlay, Text) else overlay.points
            xy = np.asarray(pts, dtype=float).reshape(-1, 3)[:, :2]
            xy = xy[np.isfinite(xy).all(axis=1)]
            if len(xy):
                lo, hi = np.minimum(lo, xy.min(axis=0)), np.maximum(hi, xy.max(axis=0))
    return lo, hi


def planar_zoom(lesson: Lesson, view: View | None = None) -> float:
    """How much wider than the whole reach a planar first view is (1 or more)."""
    lo, hi = planar_frame(lesson, view)
    return max(1.0, float(np.max(hi - lo)) / (2.0 * robot_size(lesson.robot)))


def image_names(view: View) -> frozenset[str]:
    """The names of the images (heat maps) ``view`` draws."""
    return frozenset(o.name for o in view.overlays if isinstance(o, Image))


def pending_joints(pending: Collection[Event]) -> set[int]:
    """Joint indices with an unprocessed slider input (their sliders are not moved)."""
    return {e.index for e in pending if isinstance(e, JointSet)}


def pending_controls(pending: Collection[Event]) -> set[str]:
    """Control names with an unprocessed input (their widgets are not overwritten)."""
    return {e.name for e in pending if isinstance(e, ControlSet)}


class Renderer:
    """Draws one lesson for one client; build a new one when the lesson or robot changes.

    Args:
        client: The viser client (or a fake with ``scene``, ``gui``, ``camera``, ``atomic``).
        lesson: The student's lesson (its declarations are read once here).
        sink: Where the new GUI elements and the gizmo deliver inputs.
        set_camera: Move the client's camera to the lesson's first view.
        path: The lesson's place on the guided path (its note and "Next lesson" step).
        arm: The student's arm drawn by the previous renderer, kept by :meth:`remove`
            (``keep_arm``) when the robot stays: drawn on, not built again.
    """

    def __init__(
        self,
        client: ClientLike,
        lesson: Lesson,
        sink: InputSink,
        set_camera: bool = True,
        path: PathStep | None = None,
        arm: ArmDrawer | None = None,
    ) -> None:
        self.client = client
        with client.atomic():
            self.panel = LessonPanel(client.gui, lesson, sink, path)
            spec, robot = lesson.target_spec(), lesson.robot
            self.scene = SceneRenderer(
                client.scene, robot.name, spec, sink.target_moved, robot, arm=arm
            )
            # What the first view must show, kept to refit when the canvas changes size
            # (the panels dock after the first camera message) until the student moves it.
            self._frame: tuple[np.ndarray, Any, tuple[Any, float]] | None = None
            self._built_at = time.monotonic()
            self._lesson, self._set_camera = lesson, set_camera
            view = lesson.view()
            self._images = image_names(view)  # a new one (a heat map shown) refits the view
            self._zoom = 1.0
            if set_camera and lesson.robot.planar:
                self._frame_planar(view)
            elif set_camera:
                gizmo = self.scene.target.scale if self.scene.target is not None else 0.0
                points = view_points(lesson.view(), lesson.robot, gizmo)
                self._frame = (points, lesson.robot, (None, 0.0))
                self.refit(client.camera, force=True)

    def _frame_planar(self, view: View) -> None:
        """Fit the camera to a planar ``view`` (kept to refit as the canvas settles). A view
        wider than the reach grows the gizmo, the arrows and the label spacing with it, so
        they keep the size on screen they have in a reach-wide view."""
        lesson = self._lesson
        zoom = planar_zoom(lesson, view)
        if not math.isclose(zoom, self._zoom):
            self.scene.overlays.size *= zoom / self._zoom
            if self.scene.target is not None:
                self.scene.target.resize(zoom / self._zoom * self.scene.target.scale)
            self._zoom = zoom
        self._frame = (planar_points(lesson, view), lesson.robot, (None, 0.0))
        self.refit(self.client.camera, force=True)

    def refit(self, camera: Any, force: bool = False) -> None:
        """Fit the camera to the first view's content again if the canvas changed size and
        the camera is still where the last fit put it (the student has not moved it), in the
        first ``SETTLE_TIME`` seconds (the panels docking)."""
        frame = self._frame
        if frame is None or (not force and time.monotonic() > self._built_at + SETTLE_TIME):
            return  # only while the page settles: later, the camera is the student's
        points, robot, placed = frame
        fov, aspect = lens(camera)
        if not force:
            try:
                moved = not np.allclose(camera.position, placed[0], atol=1e-4)
            except (AttributeError, AssertionError, TypeError, ValueError):
                return
            if moved or math.isclose(aspect, placed[1], rel_tol=0.1):
                return  # a scrollbar's few pixels are not a new layout
        direction = PLANAR_DIRECTION if robot.planar else SPATIAL_DIRECTION
        position, look_at = fit_camera(points, direction, fov, aspect)
        camera.position = position
        camera.look_at = look_at
        self._frame = (points, robot, (position, aspect))

    def pace(self, load: float) -> None:
        """Follow the scheduler's load (0–1): the panel's texts slow from 10 Hz to 4 Hz as
        it grows, its plots from 4 Hz to 2 Hz (:meth:`app.gui.LessonPanel.pace`)."""
        self.panel.pace(load)

    def student_applied(self, name: str, value: Any) -> None:
        """The student's ``value`` for control ``name`` was given to the lesson: the lesson
        echoing it is never written back over the field (see ``ControlWidgets.sync``)."""
        self.panel.controls.student_applied(name, value)

    def wants_readouts(self, now: float) -> bool:
        """Whether a view rendered now should have readouts (the panel's texts are due)."""
        return self.panel.texts_due(now)

    def panel_stale(self, now: float) -> bool:
        """Whether the panel waits for a view with readouts and it is due now."""
        return self.panel.stale and self.panel.texts_due(now)

    def render(
        self,
        view: View,
        controls: Any,
        now: float,
        pending: Collection[Event] = (),
        readouts: bool = True,
    ) -> float | None:
        """Send what changed in ``view`` (and in the declared controls' values).

        Args:
            view: The lesson's view.
            controls: ``lesson.controls()`` now (values may have changed).
            now: Monotonic seconds (for the plot throttle).
            pending: Inputs posted but not yet applied; their widgets are left
                as the student set them.
            readouts: False if ``view`` has no readouts and plots
                (``lesson.view(readouts=False)``, when :meth:`wants_readouts` is False):
                the scene is drawn, the panel waits for the next full view.

        Returns:
            When throttled panel texts or plot data want a :meth:`flush`, or None.
        """
        with self.client.atomic():
            images = image_names(view)
            if images - self._images and self._set_camera and self._lesson.robot.planar:
                self._frame_planar(view)  # a heat map appeared (the first answer): show it
            self._images = images
            self.scene.draw(view, target_pending=any(isinstance(e, TargetDragged) for e in pending))
            return self.panel.draw(
                view,
                controls,
                now,
                skip_joints=pending_joints(pending),
                skip_controls=pending_controls(pending),
                readouts=readouts,
            )

    def flush(self, now: float, pending: Collection[Event] = ()) -> float | None:
        """Send throttled panel texts and plot data that are due (no lesson code runs);
        sliders with an unprocessed input (``pending``) are left alone."""
        with self.client.atomic():
            return self.panel.flush(now, skip_joints=pending_joints(pending))

    def remove(self, keep_arm: bool = False) -> tuple[Any, ...]:
        """Remove this lesson's scene nodes from the client and hide its GUI, in the same
        batch as whatever the caller sends next (the new lesson): the browser draws the
        switch once, and nothing waits. (viser drops a removed node's queued updates; a GUI
        element's last update could still meet its removal in one browser frame, "Tried to
        update non-existent component" (DESIGN.md), so the GUI is hidden now and removed
        later.)

        Args:
            keep_arm: Keep the student's arm (its joint tree, and the shared meshes hanging
                from it): the next lesson is on the same robot and draws on it
                (``Renderer(..., arm=renderer.scene.arm)``).

        Returns:
            GUI elements hidden now, for the caller to remove
            :data:`app.gui.LIVE_REMOVE_DELAY` seconds later (the live readouts and plots).
        """
        self._frame = None
        with self.client.atomic():
            self.scene.remove(keep_arm=keep_arm)
            return self.panel.remove()
