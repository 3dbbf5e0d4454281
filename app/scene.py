"""One client's 3-D scene: the student's arm, ghost arms, overlays and the draggable target."""

from __future__ import annotations

import functools
import logging
import math
import threading
from collections.abc import Callable, Sequence

import numpy as np
import viser

from jacobian_tutor.app import sanitize
from jacobian_tutor.app.arms import ArmDrawer, ghost_drawer, robot_root
from jacobian_tutor.app.meshes import geometry_parts
from jacobian_tutor.app.overlays import OverlayDrawer
from jacobian_tutor.app.viser_internals import gizmo
from jacobian_tutor.app.viser_internals.wire import set_position, set_wxyz
from jacobian_tutor.lessons.framework.hand import hand_reach
from jacobian_tutor.lessons.framework.view import ArmView, TargetSpec, View
from jacobian_tutor.lessons.robots import Robot, from_geometry, load

log = logging.getLogger(__name__)

TARGET = "/target"


def robot_size(robot: Robot) -> float:
    """A length scale of the robot (metres): the lessons' own,
    :func:`lessons.framework.hand.hand_reach` (one idea, one minimum)."""
    return hand_reach(robot)


class TargetGizmo:
    """The draggable end-effector target of one client.

    Planar: translation in the xy-plane only. Spatial: full pose, or translation only when
    the spec has no rotations. A browser drag of this client's gizmo arrives by one route
    whichever way viser delivered it (its callback, or the guard's fast path calling
    :meth:`drag`): the newest pose is kept, ``on_moved(gizmo)`` is called, and the step
    takes the pose (:meth:`take`). The gizmo is at least ``MIN_GIZMO`` of the
    robot's size, so it is big enough to grab at the default view.
    """

    MIN_GIZMO = 0.25  # planar2 in Chromium 1400×900: arrows about 68 px (test_browser_view)

    def __init__(
        self,
        scene: viser.SceneApi,
        spec: TargetSpec,
        on_moved: Callable[[TargetGizmo], None],
        size: float = 1.0,
    ) -> None:
        self.planar = spec.planar
        self.translate_only = spec.planar or not spec.rotations
        self.scale = scale = self.scale_for(spec, size)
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
            self.handle = scene.add_transform_controls(
                TARGET, scale=scale, disable_rotations=not spec.rotations, depth_test=False
            )
        self._lock = threading.Lock()
        self.known: tuple[np.ndarray, np.ndarray] | None = None  # pose the browser shows
        self._latest: tuple[Sequence[float], Sequence[float], int] | None = None  # drag()
        self.handle.on_update(self._on_update(on_moved))
        gizmo.drop_echo(self.handle, scene)  # a client-scoped gizmo has no other viewer

    def resize(self, scale: float) -> None:
        """A new size (m) for the gizmo: a first view wider than the arm's reach."""
        if math.isfinite(scale) and scale > 0 and not math.isclose(scale, self.scale):
            self.scale = scale
            self.handle.scale = scale

    @classmethod
    def scale_for(cls, spec: TargetSpec, size: float) -> float:
        """The gizmo's size (m): the spec's, at least ``MIN_GIZMO`` of the robot's size."""
        scale = float(spec.scale) if np.isfinite(spec.scale) and spec.scale > 0 else 0.2
        return max(scale, cls.MIN_GIZMO * size)

    def _on_update(self, on_moved: Callable[[TargetGizmo], None]) -> Callable:

        # async: viser awaits it on its event loop instead of handing every drag event to
        # its thread pool (32 threads contending for the GIL under a class's drags); it only
        # records the pose, so it never blocks the loop.
        async def on_update(event: viser.TransformControlsEvent) -> None:
            if event.client_id is None:
                return
            self._keep(tuple(self.handle.wxyz), tuple(self.handle.position), event.client_id)
            on_moved(self)

        return on_update

    def owns(self, name: str, owner: str) -> bool:
        """Whether a drag message naming ``name`` with viser's ``owner`` stamp is for this
        gizmo (a client-scoped one, not removed): what viser's owner-scoped handler checks."""
        return gizmo.owns(self.handle, name, owner)

    def drag(self, wxyz: Sequence[float], position: Sequence[float], client_id: int) -> None:
        """A browser drag update delivered without viser's dispatch (the guard's fast
        path, for a message :meth:`owns` accepted). Only the newest pose is kept: a burst
        of drag messages before the next step costs one assignment each, and the step's
        :meth:`take` validates and applies the last one."""
        gizmo.store_pose(self.handle, wxyz, position)  # as viser's handler stores it
        self._keep(wxyz, position, client_id)

    def _keep(self, wxyz: Sequence[float], position: Sequence[float], client_id: int) -> None:
        with self._lock:
            self._latest = (wxyz, position, client_id)

    def take(self) -> np.ndarray | None:
        """The newest pose :meth:`drag` kept, as ``T_world_target`` (4, 4), once (None if
        there is none or it is not a valid pose)."""
        with self._lock:
            latest, self._latest = self._latest, None
        if latest is None:
            return None
        wxyz, position, client_id = latest
        gizmo.touch(self.handle)
        pose = self._valid(wxyz, position, client_id)
        return pose_matrix(*pose) if pose is not None else None

    def _valid(
        self, wxyz: object, position: object, client_id: int
    ) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
        """``(quat, position)`` of a pose the browser sent, as this gizmo allows it (planar:
        in the plane; translation-only: no turn), now the pose it shows; None for a
        non-finite pose or a zero quaternion."""
        quat = sanitize.floats(wxyz, 4)
        xyz = sanitize.floats(position, 3)
        size = math.sqrt(sum(v * v for v in quat)) if quat is not None else 0.0
        if quat is None or xyz is None or size < 1e-6:
            log.warning("ignoring a non-finite target pose from client %s", client_id)
            return None
        if self.planar:
            quat, xyz = (1.0, 0.0, 0.0, 0.0), (xyz[0], xyz[1], 0.0)
        elif self.translate_only:
            quat = (1.0, 0.0, 0.0, 0.0)
        else:
            quat = tuple(v / size for v in quat)
        with self._lock:
            self.known = (np.array(quat), np.array(xyz))
        return quat, xyz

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
        set_wxyz(self.handle, tuple(quat.tolist()))
        set_position(self.handle, tuple(position.tolist()))

    def remove(self) -> None:
        self.handle.remove()


def _close(a: np.ndarray, b: np.ndarray, atol: float = 1e-6) -> bool:
    """Equal within ``atol`` (a quaternion also when negated: the same rotation)."""
    x, y = a.tolist(), b.tolist()
    if all(abs(u - v) <= atol for u, v in zip(x, y, strict=True)):
        return True
    return len(x) == 4 and all(abs(u + v) <= atol for u, v in zip(x, y, strict=True))


def pose_matrix(wxyz: Sequence[float], position: Sequence[float]) -> np.ndarray:
    """(4, 4) homogeneous matrix of a unit quaternion ``(w, x, y, z)`` and a position."""
    w, x, y, z = (float(v) for v in wxyz)
    px, py, pz = (float(v) for v in position)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), px],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x), py],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y), pz],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


Geometry = tuple[str, tuple[float, ...]]  # ArmView.geometry: (robot, link lengths)


@functools.cache
def own_geometry(name: str) -> Geometry:
    """The geometry of robot ``name`` as loaded (what the shared meshes show)."""
    return (name, load(name).link_lengths)


class SceneRenderer:
    """Draws views into one client's scene; the robot's meshes must already be shared.

    The student's arm is drawn with the geometry its :class:`ArmView` carries: when a
    lesson changes a link length, this client's arm gets that robot's kinematics and
    meshes (per client, over the shared ones); back at the robot's own lengths it shows the
    shared meshes again.
    """

    def __init__(
        self,
        scene: viser.SceneApi,
        robot_name: str,
        target_spec: TargetSpec | None,
        on_target: Callable[[TargetGizmo], None],
        robot: Robot | None = None,
        arm: ArmDrawer | None = None,
    ) -> None:
        self.scene = scene
        # The kinematics scratch (pinocchio Data, ~80 kB for the Panda): the lesson's robot
        # when given (its session draws right after the lesson steps, on the same worker,
        # never at the same time, and every Robot call recomputes from q), else our own.
        self.geometry = own_geometry(robot_name)  # what the student's arm is drawn as
        fits = robot is not None and (robot.name, robot.link_lengths) == self.geometry
        self.robot = robot if robot is not None and fits else load(robot_name)
        self.size = robot_size(self.robot)
        if arm is not None and arm.paths[0] == robot_root(robot_name):
            arm.adopt(self.robot)  # the previous lesson's arm of this robot: drawn on
            self.arm = arm
        else:
            self.arm = ArmDrawer(scene, self.robot, robot_root(robot_name))
        self.ghosts: dict[str, tuple[tuple, ArmDrawer]] = {}  # name -> (look, drawer)
        self.overlays = OverlayDrawer(scene, self.size, self.robot.planar)
        self.target = TargetGizmo(scene, target_spec, on_target, self.size) if target_spec else None

    def draw(self, view: View, target_pending: bool = False) -> None:
        """Make the client's scene match ``view``, sending only what changed."""
        for arm in view.arms:
            if arm.name == "robot":
                self.fit_arm(arm)
                self.arm.draw(arm.q)
        self.draw_ghosts([a for a in view.arms if a.name != "robot"])
        gizmo = None
        if self.target is not None and view.target is not None:
            gizmo = (view.target, self.target.scale)
        self.overlays.draw(view.overlays, gizmo)
        if self.target is not None:
            self.target.draw(view.target, target_pending)

    def _geometry(self, arm: ArmView) -> Geometry:
        """The arm's geometry (an arm that names none is the lesson's current robot)."""
        return arm.geometry if arm.robot else self.geometry

    def _robot(self, geometry: Geometry) -> Robot | None:
        """A robot with ``geometry`` (ours when it is the drawn one); None if there is none."""
        if geometry == self.geometry:
            return self.robot
        try:
            return from_geometry(*geometry)
        except ValueError as exc:
            log.warning("not redrawing an arm with geometry %r: %s", geometry, exc)
            return None

    def fit_arm(self, arm: ArmView) -> None:
        """Give the student's arm the geometry ``arm`` carries, if it changed."""
        geometry = self._geometry(arm)
        if geometry == self.geometry:
            return
        if geometry[0] != self.geometry[0]:  # another robot is another session build
            log.warning("arm of robot %r drawn in a %r scene; ignored", geometry[0], self.robot)
            return
        robot = self._robot(geometry)
        if robot is None:
            return
        own = geometry == own_geometry(geometry[0])
        self.arm.reshape(robot, None if own else geometry_parts(*geometry))
        self.robot, self.geometry = robot, geometry

    def draw_ghosts(self, ghosts: list[ArmView]) -> None:
        seen = set()
        for arm in ghosts:
            seen.add(arm.name)
            geometry = self._geometry(arm)
            look = (arm.color, arm.opacity, geometry)
            have = self.ghosts.get(arm.name)
            if have is not None and have[0] != look:
                have[1].remove()
                del self.ghosts[arm.name]
                have = None
            if have is None:
                robot = self._robot(geometry)
                if robot is None:
                    continue
                drawer = ghost_drawer(self.scene, robot, arm.name, arm.color, arm.opacity)
                have = self.ghosts[arm.name] = (look, drawer)
            have[1].draw(arm.q)
        for name in [n for n in self.ghosts if n not in seen]:
            self.ghosts.pop(name)[1].remove()

    def remove(self, keep_arm: bool = False) -> None:
        """Remove this client's arm variant (unless ``keep_arm``: back at the robot's own
        lengths, for the next lesson on this robot), ghosts, overlays and target."""
        if not keep_arm:
            self.arm.remove()
        elif self.geometry != own_geometry(self.geometry[0]):
            self.arm.reshape(load(self.geometry[0]), None)
        for _, drawer in self.ghosts.values():
            drawer.remove()
        self.ghosts.clear()
        self.overlays.clear()
        if self.target is not None:
            self.target.remove()
