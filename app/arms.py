"""Robots in the scene: meshes shared by every student, joint poses per student.

Layout of the scene tree for robot ``panda`` (joint ``i`` under its parent joint)::

    /robots/panda                  frame  shared: hidden;  per client: shown if it is theirs
    /robots/panda/j1               frame  shared: home pose; per client: that student's pose
    /robots/panda/j1/j2 ...
    /robots/panda/j1/panda_link1_0 mesh   shared only (sent once per client, loaded once)

A client-scoped node with the same name as a shared one overrides it for that client, and
the shared meshes hang from whichever variant of their parent is effective, so each student
sees the shared meshes at their own joint angles; a joint change is one small pose message
per moved joint. Ghost arms (other colours or opacity) are drawn with per-client meshes
under ``/ghosts/<name>`` (the mesh arrays are still the shared ones). A student's arm whose
link lengths differ from the robot's own (a length slider) gets per-client meshes of the
same names over the shared ones (:meth:`ArmDrawer.reshape`); removing them shows the
shared ones again.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

import numpy as np
import viser

from jacobian_tutor.app.meshes import MeshPart, geometry_parts, joint_paths, robot_parts
from jacobian_tutor.app.sanitize import rgb8, unit_interval, wxyz, wxyz_rows
from jacobian_tutor.app.viser_internals.wire import keep_shared, set_position, set_wxyz
from jacobian_tutor.lessons.robots import Robot, load

log = logging.getLogger(__name__)


def _near(a: tuple[float, ...], b: tuple[float, ...], atol: float = 1e-9) -> bool:
    """Equal within ``atol`` (plain floats: far cheaper than numpy for 3- and 4-vectors)."""
    return all(abs(x - y) <= atol for x, y in zip(a, b, strict=True))


def robot_root(name: str) -> str:
    """Scene path of a robot's shared node tree."""
    return f"/robots/{name}"


class SharedRobots:
    """Installs each robot's meshes once into the shared scene (``server.scene``)."""

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self._lock = threading.Lock()
        self._installed: set[str] = set()

    def installed(self, name: str) -> bool:
        """Whether ``name``'s meshes are already in the shared scene."""
        return name in self._installed

    def ensure(self, name: str) -> None:
        """Load (once per process) and add robot ``name``'s meshes to the shared scene."""
        with self._lock:
            if name in self._installed:
                return
            robot = load(name)
            parts = robot_parts(name)
            paths = joint_paths(robot, robot_root(name))
            self.scene.add_frame(paths[0], show_axes=False, visible=False)
            for i, T in enumerate(robot.joint_local_poses(robot.neutral()), start=1):
                self.scene.add_frame(
                    paths[i], show_axes=False, wxyz=wxyz(T[:3, :3]), position=T[:3, 3]
                )
            for part in parts:
                self.scene.add_mesh_simple(
                    f"{paths[part.joint]}/{part.name}",
                    part.vertices,
                    part.faces,
                    color=rgb8(part.color),
                    opacity=None if part.opacity >= 1.0 else part.opacity,
                )
            self._installed.add(name)


class ArmDrawer:
    """One arm in one client's scene: a tree of joint frames with local poses.

    Args:
        scene: The client's scene API.
        robot: A robot of the arm's kind (its scratch data is used for kinematics).
        root: Scene path of the arm's root node.
        meshes: None to hang the shared meshes (student's arm: ``root`` must be the
            shared :func:`robot_root`); or the parts to add per client with ``color`` and
            ``opacity`` (a ghost).
    """

    def __init__(
        self,
        scene: viser.SceneApi,
        robot: Robot,
        root: str,
        meshes: tuple[MeshPart, ...] | None = None,
        color: tuple[float, float, float] | None = None,
        opacity: float = 1.0,
    ) -> None:
        self.scene = scene
        self.robot = robot
        self.paths = joint_paths(robot, root)
        self.root = scene.add_frame(root, show_axes=False, visible=True)
        self.frames = [scene.add_frame(p, show_axes=False) for p in self.paths[1:]]
        self.sent: list[tuple[tuple[float, ...], tuple[float, ...]] | None] = [None] * len(
            self.frames
        )
        self.meshes: list[viser.MeshHandle] = []
        self._drawn_q: bytes | None = None  # the q whose poses were sent last
        self._add_meshes(meshes, color, opacity)

    def _add_meshes(
        self,
        meshes: tuple[MeshPart, ...] | None,
        color: tuple[float, float, float] | None,
        opacity: float,
    ) -> None:
        for part in meshes or ():
            handle = self.scene.add_mesh_simple(
                f"{self.paths[part.joint]}/{part.name}",
                part.vertices,
                part.faces,
                color=rgb8(color if color is not None else part.color),
                opacity=None if opacity >= 1.0 else unit_interval(opacity),
                cast_shadow=False,
            )
            keep_shared(handle, vertices=part.vertices, faces=part.faces)
            self.meshes.append(handle)

    def reshape(self, robot: Robot, meshes: tuple[MeshPart, ...] | None) -> None:
        """Draw this arm as ``robot`` from now on (same joint tree, other link lengths):
        its kinematics for the joint poses, and ``meshes`` added per client over the shared
        ones of the same names (None: back to the shared meshes)."""
        if robot.model.njoints != len(self.paths):
            raise ValueError(f"{robot!r} does not fit the joint tree of {self.robot!r}")
        self.robot = robot
        self._drawn_q = None
        for handle in self.meshes:
            handle.remove()
        self.meshes = []
        self._add_meshes(meshes, None, 1.0)

    def adopt(self, robot: Robot) -> None:
        """Draw this arm with ``robot`` (the next lesson's, same joint tree and lengths)
        from now on; the poses the browser has are kept, only changes are sent."""
        if robot.model.njoints != len(self.paths):
            raise ValueError(f"{robot!r} does not fit the joint tree of {self.robot!r}")
        self.robot = robot
        self._drawn_q = None

    def draw(self, q: np.ndarray) -> int:
        """Pose the arm at ``q``; send only the joint poses that changed.

        Returns:
            The number of pose messages sent (0 when nothing moved, or ``q`` is invalid).
        """
        key = np.asarray(q, dtype=float).tobytes()
        if key == self._drawn_q:  # the same q as last time: no kinematics, nothing to send
            return 0
        try:
            poses = self.robot.joint_local_poses(q)
        except ValueError as exc:
            log.warning("not drawing arm at an invalid q: %s", exc)
            return 0
        self._drawn_q = key
        sent = 0
        for i, T in enumerate(poses):
            rows = T.tolist()
            quat, position = wxyz_rows(rows), (rows[0][3], rows[1][3], rows[2][3])
            last = self.sent[i]
            if last is None or not _near(last[0], quat):
                set_wxyz(self.frames[i], quat)
                sent += 1
            if last is None or not _near(last[1], position):
                set_position(self.frames[i], position)
                sent += 1
            self.sent[i] = (quat, position)
        return sent

    def remove(self) -> None:
        """Remove this client's variant of the arm (shared meshes stay for others)."""
        self.root.remove()


def ghost_drawer(
    scene: viser.SceneApi,
    robot: Robot,
    name: str,
    color: tuple[float, float, float] | None,
    opacity: float,
    load_parts: Callable[[str, tuple[float, ...]], tuple[MeshPart, ...]] = geometry_parts,
) -> ArmDrawer:
    """A ghost arm ``name``: per-client copies of the robot's meshes, recoloured."""
    safe = str(name).replace("/", "_") or "_"
    return ArmDrawer(
        scene,
        robot,
        f"/ghosts/{safe}",
        meshes=load_parts(robot.name, robot.link_lengths),
        color=color if color is not None else (0.6, 0.7, 0.9),
        opacity=opacity,
    )
