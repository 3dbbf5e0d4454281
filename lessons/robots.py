r"""Robots: planar arms built in code and arms from example-robot-data, behind one class.

Row order conventions (stated once here, used everywhere):

- :meth:`Robot.jacobian` is pinocchio's ``[v; ω]`` of the end-effector point in world axes
  (``LOCAL_WORLD_ALIGNED``): ``v`` is the velocity of the end-effector origin.
- :meth:`Robot.local_jacobian` is pinocchio's ``[v; ω]`` in the end-effector frame (``LOCAL``).
- :meth:`Robot.space_jacobian` / :meth:`Robot.body_jacobian` are Modern Robotics' ``J_s`` /
  ``J_b`` with rows ``[ω; v]``; the conversion from pinocchio's order happens in
  :func:`_to_mr` only.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.analysis import Analysis, analyze
from jacobian_tutor.lessons.types import Array

POSTURES_KEPT = 16  # postures a Robot remembers (Robot.posture): the arm, ghosts, their next

# Arm postures used as ``neutral()``: inside the joint limits and away from singularities.
# Panda's is its SRDF "default" posture (pinocchio's neutral has q4 = 0 > -0.07, outside).
_ERD_ARMS: dict[str, tuple[str, str, tuple[float, ...]]] = {
    # name: (example-robot-data name, end-effector frame, home posture)
    "panda": ("panda", "panda_hand_tcp", (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)),
    "ur5": ("ur5", "tool0", (0.0, -1.571, 1.571, -1.571, -1.571, 0.0)),
    "ur10": ("ur10", "tool0", (0.0, -1.571, 1.571, -1.571, -1.571, 0.0)),
    "xarm7": ("xarm7", "link_eef", (0.0, 0.3, 0.0, 0.8, 0.0, 0.5, 0.0)),
}
# Planar arms offered by name (link lengths in metres).
_PLANAR: dict[str, tuple[float, ...]] = {
    "planar2": (1.0, 0.8),
    "planar3": (1.0, 0.8, 0.6),
}


def available() -> list[str]:
    """Names accepted by :func:`load`: the planar arms, the example-robot-data arms, then
    the instructor's own (:func:`register_urdf`)."""
    return [*_PLANAR, *_ERD_ARMS, *_CUSTOM]


# -- the instructor's own arms (--urdf) ----------------------------------------------------
# Registered once per process from a URDF file (lessons.urdf); offered by every lesson that
# offers a spatial arm (spatial_extras, read by lessons.catalog.Entry.of).
_CUSTOM: dict[str, RobotModel] = {}
SPATIAL = ("ur5", "panda")  # a lesson offering one of these takes any spatial arm


def register_urdf(
    path: str, ee_frame: str, package_dirs: Sequence[str] = (), name: str | None = None
) -> tuple[str, tuple[str, ...]]:
    """Read an arm from a URDF file (:func:`lessons.urdf.read_urdf`) and offer it by name.

    Returns:
        ``(name, warnings)``: the name :func:`load` now accepts, and what was drawn otherwise
        (missing meshes).

    Raises:
        lessons.urdf.UrdfError: The file cannot be used, or the name is already a robot's.
    """
    from jacobian_tutor.lessons.urdf import UrdfError, read_urdf

    arm = read_urdf(path, ee_frame, package_dirs, name)
    if arm.name in _PLANAR or arm.name in _ERD_ARMS:
        raise UrdfError(f"robot name {arm.name!r} is a built-in robot's: choose another name")
    _CUSTOM[arm.name] = RobotModel(
        arm.name, arm.model, arm.visual_model, arm.ee_frame, arm.home, False
    )
    return arm.name, arm.warnings


def unregister(name: str) -> None:
    """Stop offering an arm :func:`register_urdf` added (tests; a no-op for other names)."""
    _CUSTOM.pop(name, None)


def spatial_extras(robots: Sequence[str], own_arm: bool = True) -> tuple[str, ...]:
    """The registered own arms a lesson offering ``robots`` also offers: all of them when
    it offers a spatial arm (:data:`SPATIAL`) and takes any (``own_arm``), else none."""
    return tuple(_CUSTOM) if own_arm and any(r in SPATIAL for r in robots) else ()


@dataclass(frozen=True)
class RobotModel:
    """The immutable part of a robot, parsed once per process and shared by every student."""

    name: str
    model: pin.Model
    visual_model: pin.GeometryModel
    ee_frame: str
    home: tuple[float, ...]
    planar: bool
    link_lengths: tuple[float, ...] = ()


class Robot:
    """A fixed-base serial arm with one end effector.

    Each ``Robot`` owns its own ``pinocchio.Data`` (scratch space), so two students never
    share one; the model and meshes (:class:`RobotModel`) are shared.

    Attributes:
        name: The robot's name (``"panda"``, ``"planar2"``, …).
        nq: Number of joints (grippers are locked out: Panda has 7).
        joint_names: Joint names, in ``q`` order.
        lower, upper: Joint limits (radians), shape ``(nq,)``.
        ee_frame: Name of the end-effector frame.
        planar: True for arms moving in the world xy-plane.
    """

    def __init__(self, shared: RobotModel) -> None:
        self.shared = shared
        self.model = shared.model
        self.visual_model = shared.visual_model
        self.data = shared.model.createData()
        self.name = shared.name
        self.nq = int(shared.model.nq)
        self.joint_names = [str(n) for n in list(shared.model.names)[1:]]
        self.lower = np.array(shared.model.lowerPositionLimit, dtype=float)
        self.upper = np.array(shared.model.upperPositionLimit, dtype=float)
        self.ee_frame = shared.ee_frame
        self.ee_frame_id = int(shared.model.getFrameId(shared.ee_frame))
        self.planar = shared.planar
        self.link_lengths = shared.link_lengths
        self._postures: dict[bytes, Posture] = {}

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, nq={self.nq}, ee_frame={self.ee_frame!r})"

    # -- configurations -------------------------------------------------------------------
    def check_q(self, q: ArrayLike) -> Array:
        """Return ``q`` as a float array of shape ``(nq,)``; raise ``ValueError`` otherwise."""
        if (
            type(q) is np.ndarray
            and q.dtype == np.float64
            and q.shape == (self.nq,)
            and np.isfinite(q).all()
        ):
            return q  # the common case (an array this class made), at a third of the cost
        try:
            q_arr = np.asarray(q, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"q must be {self.nq} numbers, got {q!r}") from exc
        if q_arr.shape != (self.nq,):
            raise ValueError(f"q must have shape ({self.nq},) for {self.name}, got {q_arr.shape}")
        if not np.isfinite(q_arr).all():
            raise ValueError(f"q must be finite, got {q_arr}")
        return q_arr

    def neutral(self) -> Array:
        """A home posture inside the joint limits, away from singularities."""
        return np.array(self.shared.home, dtype=float)

    def random_configuration(self, rng: np.random.Generator) -> Array:
        """A configuration drawn uniformly within the joint limits."""
        return rng.uniform(self.lower, self.upper)

    def clamp(self, q: ArrayLike) -> Array:
        """``q`` clipped to the joint limits."""
        return np.clip(self.check_q(q), self.lower, self.upper)

    def integrate(self, q: ArrayLike, qdot: ArrayLike, dt: float) -> Array:
        """``q ⊕ qdot·dt`` on the configuration manifold (pinocchio's ``integrate``)."""
        v = np.asarray(qdot, dtype=float) * dt
        return np.asarray(pin.integrate(self.model, self.check_q(q), v), dtype=float)

    # -- kinematics -----------------------------------------------------------------------
    def _update(self, q: ArrayLike) -> Array:
        q_arr = self.check_q(q)
        pin.forwardKinematics(self.model, self.data, q_arr)
        pin.updateFramePlacement(self.model, self.data, self.ee_frame_id)
        return q_arr

    def fk(self, q: ArrayLike) -> Array:
        """``T_world_ee``, the (4, 4) homogeneous pose of the end effector."""
        return self._fk(self.check_q(q))

    def _fk(self, q: Array) -> Array:  # q checked
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacement(self.model, self.data, self.ee_frame_id)
        return np.array(self.data.oMf[self.ee_frame_id].homogeneous)

    def joint_poses(self, q: ArrayLike) -> list[Array]:
        """World poses ``T_world_joint`` (4, 4) of every joint frame, in joint order."""
        self._update(q)
        return [np.array(self.data.oMi[i].homogeneous) for i in range(1, self.model.njoints)]

    def joint_local_poses(self, q: ArrayLike) -> list[Array]:
        """Poses ``T_parent_joint`` (4, 4) of every joint in its parent joint's frame."""
        self._update(q)
        return [np.array(self.data.liMi[i].homogeneous) for i in range(1, self.model.njoints)]

    def _frame_jacobian(self, q: ArrayLike, ref: pin.ReferenceFrame) -> Array:
        return self._jacobian(self.check_q(q), ref)

    def _jacobian(self, q: Array, ref: pin.ReferenceFrame) -> Array:  # q checked
        J = pin.computeFrameJacobian(self.model, self.data, q, self.ee_frame_id, ref)
        return np.array(J)  # (6, nq)

    def jacobian(self, q: ArrayLike) -> Array:
        """Geometric Jacobian (6, nq) of the end-effector point, rows ``[v; ω]``, world axes."""
        return self._frame_jacobian(q, pin.LOCAL_WORLD_ALIGNED)

    def local_jacobian(self, q: ArrayLike) -> Array:
        """Jacobian (6, nq), rows ``[v; ω]`` in the end-effector frame (pinocchio ``LOCAL``)."""
        return self._frame_jacobian(q, pin.LOCAL)

    def space_jacobian(self, q: ArrayLike) -> Array:
        r"""Modern Robotics' space Jacobian ``J_s`` (6, nq), rows ``[ω; v]``.

        Column i is the screw axis of joint i in the world (space) frame at ``q``:
        :math:`\dot T T^{-1} = [J_s \dot\theta]`.
        """
        return _to_mr(self._frame_jacobian(q, pin.WORLD))

    def body_jacobian(self, q: ArrayLike) -> Array:
        r"""Modern Robotics' body Jacobian ``J_b`` (6, nq), rows ``[ω; v]``.

        :math:`T^{-1} \dot T = [J_b \dot\theta]`, expressed in the end-effector frame.
        """
        return _to_mr(self._frame_jacobian(q, pin.LOCAL))

    def task_jacobian(self, q: ArrayLike) -> Array:
        """The Jacobian a lesson analyses: ``(2, nq)`` rows (vx, vy) for planar arms, else
        ``(6, nq)`` rows ``[v; ω]`` in world axes."""
        J = self.jacobian(q)
        return J[:2] if self.planar else J

    def task_point(self, q: ArrayLike) -> Array:
        """End-effector position (3,) in world."""
        return self.fk(q)[:3, 3]

    def posture(self, q: ArrayLike) -> Posture:
        """The :class:`Posture` at ``q``: its kinematics, each computed once when first
        asked, shared by whoever asks at the same ``q`` (the last ``POSTURES_KEPT``
        postures are remembered; ``q`` is validated here, once)."""
        if type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (self.nq,):
            # A kept posture's q was validated when it was made: the same bytes at the same
            # dtype and shape are the same finite q (no finiteness check on a hit).
            found = self._postures.get(q.tobytes())
            if found is not None:
                return found
        q_arr = self.check_q(q)
        key = q_arr.tobytes()
        found = self._postures.get(key)
        if found is not None:
            return found
        if len(self._postures) >= POSTURES_KEPT:
            del self._postures[next(iter(self._postures))]  # the oldest
        made = self._postures[key] = Posture(self, q_arr)
        return made


def _frozen(a: Array) -> Array:
    a.flags.writeable = False
    return a


class Posture:
    """A robot's kinematics at one ``q``, each part computed when first asked and then
    kept: the same numbers as the :class:`Robot` methods of the same name, as read-only
    arrays (they are shared: copy before changing one). Made by :meth:`Robot.posture`.

    Attributes:
        robot: The robot.
        q: The joint values (nq,), read-only.
    """

    def __init__(self, robot: Robot, q: Array) -> None:
        self.robot = robot
        self.q = _frozen(np.array(q, dtype=float))
        self._memo: dict[Hashable, Any] = {}

    @functools.cached_property
    def T(self) -> Array:
        """``T_world_ee`` (4, 4), :meth:`Robot.fk`."""
        return _frozen(self.robot._fk(self.q))

    @functools.cached_property
    def jacobian(self) -> Array:
        """(6, nq), :meth:`Robot.jacobian` (rows ``[v; ω]``, world axes)."""
        return _frozen(self.robot._jacobian(self.q, pin.LOCAL_WORLD_ALIGNED))

    @functools.cached_property
    def local_jacobian(self) -> Array:
        """(6, nq), :meth:`Robot.local_jacobian` (rows ``[v; ω]``, end-effector frame)."""
        return _frozen(self.robot._jacobian(self.q, pin.LOCAL))

    @functools.cached_property
    def task_jacobian(self) -> Array:
        """:meth:`Robot.task_jacobian`: (2, nq) planar, else (6, nq)."""
        J = self.jacobian
        return J[:2] if self.robot.planar else J

    @functools.cached_property
    def analysis(self) -> Analysis:
        """``analyze(task_jacobian)`` (:func:`lessons.analysis.analyze`)."""
        return analyze(self.task_jacobian)

    @functools.cached_property
    def local_analysis(self) -> Analysis:
        """``analyze(local_jacobian)``."""
        return analyze(self.local_jacobian)

    def memo(self, key: Hashable, compute: Callable[[], Any]) -> Any:
        """``compute()`` once per ``key`` at this posture (something that depends only on
        ``q`` and what ``key`` names), then the kept value."""
        try:
            return self._memo[key]
        except KeyError:
            value = self._memo[key] = compute()
            return value


def _to_mr(J_pin: Array) -> Array:
    """Reorder a pinocchio ``[v; ω]`` Jacobian to Modern Robotics' ``[ω; v]``."""
    return np.vstack([J_pin[3:], J_pin[:3]])


# -- construction ------------------------------------------------------------------------


def planar_arm(lengths: Sequence[float], name: str | None = None) -> Robot:
    """An n-link planar revolute arm: joints about z, links along x, end effector at the tip.

    Args:
        lengths: Link lengths in metres, n >= 1, each positive and finite.
        name: Optional name; defaults to ``"planar<n>"``.

    Returns:
        A :class:`Robot` with ``nq = n``, limits ``[-π, π]``, end-effector frame ``"ee"``, and
        simple visual geometry (a cylinder per link, a sphere per joint).
    """
    lengths_t = tuple(float(x) for x in lengths)
    if len(lengths_t) < 1 or not all(np.isfinite(x) and x > 0 for x in lengths_t):
        raise ValueError(f"lengths must be >= 1 positive finite numbers, got {lengths!r}")
    return Robot(_planar_model(lengths_t, name or f"planar{len(lengths_t)}"))


@functools.lru_cache(maxsize=32)
def _planar_model(lengths: tuple[float, ...], name: str) -> RobotModel:
    import coal

    model = pin.Model()
    model.name = name
    visual = pin.GeometryModel()
    parent, offset = 0, 0.0
    radius = 0.04 * max(lengths)
    for i, length in enumerate(lengths, start=1):
        placement = pin.SE3(np.eye(3), np.array([offset, 0.0, 0.0]))
        joint = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i}")
        model.lowerPositionLimit[joint - 1] = -np.pi
        model.upperPositionLimit[joint - 1] = np.pi
        model.addJointFrame(joint)
        # A cylinder along the link (coal's cylinders run along z: rotate z onto x).
        R_y = pin.utils.rotate("y", np.pi / 2)
        link = pin.GeometryObject(
            f"link{i}",
            joint,
            pin.SE3(R_y, np.array([length / 2, 0.0, 0.0])),
            coal.Cylinder(radius * 0.6, length),
        )
        link.meshColor = np.array([0.85, 0.55, 0.2, 1.0])
        visual.addGeometryObject(link)
        ball = pin.GeometryObject(f"joint{i}_ball", joint, pin.SE3.Identity(), coal.Sphere(radius))
        ball.meshColor = np.array([0.25, 0.3, 0.35, 1.0])
        visual.addGeometryObject(ball)
        parent, offset = joint, length
    ee_placement = pin.SE3(np.eye(3), np.array([offset, 0.0, 0.0]))
    prev_frame = model.getFrameId(f"joint{len(lengths)}")
    model.addFrame(pin.Frame("ee", parent, prev_frame, ee_placement, pin.FrameType.OP_FRAME))
    home = tuple([0.4, 1.2][: len(lengths)] + [0.8] * max(0, len(lengths) - 2))
    return RobotModel(name, model, visual, "ee", home, True, lengths)


@functools.cache
def _erd_model(name: str) -> RobotModel:
    import example_robot_data

    erd_name, ee_frame, home = _ERD_ARMS[name]
    loaded = example_robot_data.load(erd_name)
    model, visual = loaded.model, loaded.visual_model
    arm_joints = len(home)
    lock = list(range(arm_joints + 1, model.njoints))  # fingers after the arm's joints
    if lock:
        q_ref = pin.neutral(model)
        model, visual = pin.buildReducedModel(model, visual, lock, q_ref)
    if model.nq != arm_joints:
        raise RuntimeError(f"{name}: expected {arm_joints} arm joints, model has {model.nq}")
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    if not np.all((np.array(home) > lo) & (np.array(home) < hi)):
        raise RuntimeError(f"{name}: home posture {home} is outside the joint limits")
    return RobotModel(name, model, visual, ee_frame, home, False)


def load(name: str) -> Robot:
    """A robot by name: ``planar2``, ``planar3``, an example-robot-data arm, or an arm
    registered from a URDF file (:func:`register_urdf`).

    Models and meshes are parsed once per process; each call returns a new :class:`Robot`
    with its own scratch data.

    Raises:
        ValueError: ``name`` is unknown (the message lists the valid names).
    """
    if not isinstance(name, str) or name not in available():
        raise ValueError(f"unknown robot {name!r}; choose one of: {', '.join(available())}")
    if name in _PLANAR:
        return planar_arm(_PLANAR[name], name)
    if name in _CUSTOM:
        return Robot(_CUSTOM[name])
    return Robot(_erd_model(name))


def from_geometry(name: str, link_lengths: Sequence[float] = ()) -> Robot:
    """The robot with geometry ``(name, link_lengths)``, the key ``(robot.name,
    robot.link_lengths)`` of any robot made here: a planar arm with those lengths (``()``:
    its own), or an example-robot-data arm (``link_lengths`` must be ``()``).

    Raises:
        ValueError: Unknown ``name``, or lengths that do not fit it.
    """
    lengths = tuple(link_lengths)
    if not lengths:
        return load(name)
    if name not in _PLANAR:
        raise ValueError(f"robot {name!r} has no adjustable link lengths, got {lengths!r}")
    if len(lengths) != len(_PLANAR[name]):
        raise ValueError(f"{name} has {len(_PLANAR[name])} links, got lengths {lengths!r}")
    return planar_arm(lengths, name)


def planar_pose(p: ArrayLike) -> Array:
    """``T_world_target`` (4, 4) of a planar target at ``p`` = (x, y): identity rotation, z = 0."""
    T = np.eye(4)
    T[:2, 3] = p
    return T
