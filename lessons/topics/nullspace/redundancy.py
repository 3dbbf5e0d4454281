r"""Redundancy resolution: hold the end-effector task, move the rest of the arm.

With more joints than task rows, :math:`\dot\theta = J^{+}\nu + N\dot\theta_0`,
:math:`N = I - J^{+}J`, tracks the task while :math:`N\dot\theta_0` adds no end-effector
velocity (:math:`JN = 0`). The task (:func:`task`): on a planar arm the tip position (x, y)
in world axes, J (2, n); on a spatial arm the full pose, J (6, n) ``[v; ω]`` in the
end-effector frame. Pure functions of the robot and ``q``;
:mod:`lessons.topics.nullspace.lesson` is the lesson built on them.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from jacobian_tutor.lessons.analysis import Analysis, norm
from jacobian_tutor.lessons.control import pinv_of, pose_error, pose_error_of
from jacobian_tutor.lessons.robots import Posture, Robot, planar_pose
from jacobian_tutor.lessons.types import Array

ELBOW = {"planar3": 1, "panda": 3}  # index in joint_poses of the elbow joint
POLISH_RADIUS, POLISH_ITERS = 1e-2, 3  # Newton re-projection after each step (see step_on_task)


def hold_pose(robot: Robot, q: Array) -> Array:
    """The target (4, 4) that ``q`` satisfies exactly (planar: tip position, identity rotation)."""
    if robot.planar:
        return planar_pose(robot.task_point(q)[:2])
    return robot.fk(q)


def task(robot: Robot, q: Array, T_goal: Array) -> tuple[Array, Array]:
    """``(J, e)`` toward ``T_goal``, in the frames of :func:`lessons.control.task_space_rates`.

    Planar: J (2, n), the world x, y rows, and the position error e (2,). Spatial: J (6, n),
    ``[v; ω]`` in the end-effector frame, and e = ``pose_error`` (6,).
    """
    p = robot.posture(q)
    if robot.planar:
        return task_jacobian_at(p), task_error_at(p, T_goal)
    return task_jacobian_at(p), pose_error(p.T, T_goal)  # T_goal checked here


def task_jacobian_at(p: Posture) -> Array:
    """:func:`task`'s J at posture ``p`` (read-only)."""
    return p.task_jacobian if p.robot.planar else p.local_jacobian


def task_error_at(p: Posture, T_goal: Array) -> Array:
    """:func:`task`'s e (2,) or (6,) from posture ``p`` toward ``T_goal``, a finite (4, 4)
    pose the caller has checked (the lesson's validated target, a pose it computed)."""
    if p.robot.planar:
        return T_goal[:2, 3] - p.T[:2, 3]
    return pose_error_of(p.T, np.asarray(T_goal, dtype=float))


def task_analysis(p: Posture) -> Analysis:
    """``analyze(J)`` of :func:`task`'s J at ``p``: its SVD, computed once per posture."""
    return p.analysis if p.robot.planar else p.local_analysis


def null_direction(J: Array, ref: Array) -> Array:
    """Unit n (n,) with J n = 0: the last right singular vector of J (m, n), m < n.

    Its sign is chosen so that ``n · ref ≥ 0`` (continuous along a motion); with ``ref`` all
    zero, so that the largest component of n is positive.
    """
    return _signed(np.linalg.svd(J)[2][-1], ref)


def null_direction_of(a: Analysis, ref: Array) -> Array:
    """:func:`null_direction` from ``analyze(J)``'s SVD (the same full SVD: the same n)."""
    return _signed(a.Vt[-1], ref)


def _signed(n: Array, ref: Array) -> Array:
    ref = ref if np.any(ref) else np.sign(n[np.argmax(np.abs(n))]) * n
    return n.copy() if float(n @ ref) >= 0 else -n


def step_on_task(robot: Robot, q: Array, J: Array, qdot: Array, h: float) -> Array:
    r"""Integrate ``qdot`` (n,) for ``h`` seconds from ``q``, then re-project onto the task.

    The step is :math:`q \oplus \dot\theta h`, then up to ``POLISH_ITERS`` Newton steps
    :math:`q \leftarrow q + J^{+}(x_{goal} - x(q))` onto the end-effector pose the step
    predicts, :math:`x_{goal} = x(q) + J\dot\theta h` (planar) or
    :math:`T\exp([J\dot\theta h])` (spatial), with ``J`` (m, n) the task Jacobian at ``q``.
    This removes the second-order drift of null motion (JN = 0 only to first order); the
    minimum-norm J⁺ correction adds no null motion of its own.

    Returns:
        ``q_next`` (n,), clamped to the joint limits.
    """
    twist = J @ qdot * h  # (m,) the end-effector motion this step should make
    T = robot.posture(q).T
    if robot.planar:
        T_goal = planar_pose(T[:3, 3][:2] + twist)
    else:
        T_goal = T @ pin.exp6(pin.Motion(twist)).homogeneous
    q = robot.clamp(robot.integrate(q, qdot, h))
    for _ in range(POLISH_ITERS):
        p = robot.posture(q)  # kept: the next step (or the readouts) may start here
        e = task_error_at(p, T_goal)
        size = norm(e)
        if size > POLISH_RADIUS or size < 1e-14:
            break
        q = robot.clamp(robot.integrate(q, pinv_of(task_analysis(p)) @ e, 1.0))
    return q


def joint_limit_cost(robot: Robot, q: Array) -> float:
    r"""How far ``q`` is from the middle of its joint ranges.

    .. math:: \varphi(q) = \sum_i \left(\frac{q_i - \bar q_i}{q^{max}_i - q^{min}_i}\right)^2,
              \quad \bar q = (q^{min} + q^{max}) / 2
    """
    return float(np.sum(((q - (robot.lower + robot.upper) / 2) / (robot.upper - robot.lower)) ** 2))


def elbow_position(robot: Robot, q: Array) -> Array:
    """World position (3,) of the elbow joint (``ELBOW``) of a planar3 or Panda arm."""
    return robot.joint_poses(q)[ELBOW[robot.name]][:3, 3]


def elbow_distance(robot: Robot, q: Array, obstacle: Array) -> float:
    """Distance (m) from the elbow joint to the point ``obstacle`` (3,)."""
    return float(np.linalg.norm(elbow_position(robot, q) - obstacle))


def central_gradient(phi: Callable[[Array], float], q: Array, h: float = 1e-6) -> Array:
    r"""∇φ(q) (n,) by central differences, :math:`(\varphi(q + h e_i) - \varphi(q - h e_i))/2h`."""
    eye = np.eye(q.size)
    return np.array([phi(q + h * d) - phi(q - h * d) for d in eye]) / (2 * h)  # (n,)


def null_space_rates(J_pinv: Array, J: Array, nu: Array, qdot0: Array) -> Array:
    r""":func:`lessons.control.pinv_rates` with ``J⁺`` given: :math:`J^{+}\nu + \dot\theta_0
    - J^{+}(J\dot\theta_0)` (the same operations, without a second SVD)."""
    return J_pinv @ nu + qdot0 - J_pinv @ (J @ qdot0)
