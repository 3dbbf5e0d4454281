"""One client's 3-D scene: the student's arm, ghost arms, overlays and the draggable target."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

import numpy as np
import viser

from app import sanitize
from app.arms import ArmDrawer, ghost_drawer, robot_root
from app.overlays import OverlayDrawer
from lessons.robots import Robot, load
from lessons.view import ArmView, TargetSpec, View

log = logging.getLogger(__name__)

TARGET = "/target"


def robot_size(robot: Robot) -> float:
    """A length scale of the robot (metres): its reach at the home posture, at least 0.3."""
    if robot.planar and robot.link_lengths:
        return float(sum(robot.link_lengths))
    return max(0.3, float(np.linalg.norm(robot.fk(robot.neutral())[:3, 3])))


class TargetGizmo:
    """The draggable end-effector target of one client.

    Planar: translation in the xy-plane only. Spatial: full pose. ``on_drag`` receives
    ``T_world_target`` (4, 4) for every browser drag event of this client only.
    """

    def __init__(
        self, scene: viser.SceneApi, spec: TargetSpec, on_drag: Callable[[np.ndarray], None]
    ) -> None:
        self.planar = spec.planar
        scale = float(spec.scale) if np.isfinite(spec.scale) and spec.scale > 0 else 0.2
        if spec.planar:
            self.handle = scene.add_transform_controls(
                TARGET,
                scale=scale,
                disable_rotations=True,
                active_axes=(True, True, False),
                translation_limits=((-1e3, 1e3), (-1e3, 1e3), (0.0, 0.0)),
                depth_test=False,
            )
        else:
            self.handle = scene.add_transform_controls(TARGET, scale=scale, depth_test=False)
        self._lock = threading.Lock()
        self.known: tuple[np.ndarray, np.ndarray] | None = None  # pose the browser shows
        self.handle.on_update(self._on_update(on_drag))

    def _on_update(self, on_drag: Callable[[np.ndarray], None]) -> Callable:
        def on_update(event: viser.TransformControlsEvent) -> None:
            if event.client_id is None:
                return
            quat = sanitize.vector(self.handle.wxyz, 4)
            position = sanitize.vector(self.handle.position, 3)
            if quat is None or position is None or np.linalg.norm(quat) < 1e-6:
                log.warning("ignoring a non-finite target pose from client %s", event.client_id)
                return
            quat = quat / np.linalg.norm(quat)
            if self.planar:
                quat, position = np.array([1.0, 0.0, 0.0, 0.0]), position * (1, 1, 0)
            with self._lock:
                self.known = (quat, position)
            on_drag(pose_matrix(quat, position))

        return on_update

    def draw(self, T_world_target: np.ndarray | None, pending: bool) -> None:
        """Move the gizmo to the lesson's target unless a drag input is still unprocessed."""
        pose = sanitize.pose(T_world_target) if T_world_target is not None else None
        if pose is None or pending:
            return
        quat, position = pose
        if self.planar:  # world-aligned, in the plane: the gizmo's axes stay x and y
            quat, position = np.array([1.0, 0.0, 0.0, 0.0]), position * (1, 1, 0)
        with self._lock:
            known = self.known
            if known is not None and _close(known[0], quat) and _close(known[1], position):
                return
            self.known = (quat, position)
        self.handle.wxyz = quat
        self.handle.position = position

    def remove(self) -> None:
        self.handle.remove()


def _close(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.allclose(a, b, rtol=0.0, atol=1e-6)) or (
        a.shape == (4,) and bool(np.allclose(a, -b, rtol=0.0, atol=1e-6))
    )


def pose_matrix(wxyz: np.ndarray, position: np.ndarray) -> np.ndarray:
    """(4, 4) homogeneous matrix of a unit quaternion ``(w, x, y, z)`` and a position."""
    w, x, y, z = wxyz
    T = np.eye(4)
    T[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    T[:3, 3] = position
    return T


class SceneRenderer:
    """Draws views into one client's scene; the robot's meshes must already be shared."""

    def __init__(
        self,
        scene: viser.SceneApi,
        robot_name: str,
        target_spec: TargetSpec | None,
        on_target: Callable[[np.ndarray], None],
    ) -> None:
        self.scene = scene
        self.robot = load(robot_name)  # own scratch data: the lesson's robot stays the lesson's
        self.size = robot_size(self.robot)
        self.arm = ArmDrawer(scene, self.robot, robot_root(robot_name))
        self.ghosts: dict[str, tuple[ArmView, ArmDrawer]] = {}
        self.overlays = OverlayDrawer(scene, self.size)
        self.target = TargetGizmo(scene, target_spec, on_target) if target_spec else None

    def draw(self, view: View, target_pending: bool = False) -> None:
        """Make the client's scene match ``view``, sending only what changed."""
        for arm in view.arms:
            if arm.name == "robot":
                self.arm.draw(arm.q)
        self.draw_ghosts([a for a in view.arms if a.name != "robot"])
        self.overlays.draw(view.overlays)
        if self.target is not None:
            self.target.draw(view.target, target_pending)

    def draw_ghosts(self, ghosts: list[ArmView]) -> None:
        seen = set()
        for arm in ghosts:
            seen.add(arm.name)
            have = self.ghosts.get(arm.name)
            if have is not None and (have[0].color, have[0].opacity) != (arm.color, arm.opacity):
                have[1].remove()
                have = None
            if have is None:
                drawer = ghost_drawer(
                    self.scene, load(self.robot.name), arm.name, arm.color, arm.opacity
                )
                have = self.ghosts[arm.name] = (arm, drawer)
            have[1].draw(arm.q)
        for name in [n for n in self.ghosts if n not in seen]:
            self.ghosts.pop(name)[1].remove()

    def remove(self) -> None:
        """Remove this client's arm variant, ghosts, overlays and target."""
        self.arm.remove()
        for _, drawer in self.ghosts.values():
            drawer.remove()
        self.ghosts.clear()
        self.overlays.clear()
        if self.target is not None:
            self.target.remove()
