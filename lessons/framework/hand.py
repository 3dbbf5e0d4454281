r"""Pose the arm by dragging its hand: the target mode a lesson opts into with ``hand = True``.

The gizmo sits on the end effector. Dragging it to a point ``p_goal`` moves the arm there by
damped least squares on the hand's position, within the joint limits:

.. math:: \Delta\theta = J_p^T (J_p J_p^T + \lambda^2 I)^{-1} (p_{goal} - p(\theta)),
          \quad \theta \leftarrow \mathrm{clip}(\theta + \Delta\theta, \theta_{lo}, \theta_{hi})

with λ adapted as in Levenberg-Marquardt (raised until a step brings the hand closer,
lowered after one that does), repeated until the hand is there (or no step helps: out of
reach, or held by a limit).
``J_p`` is the hand point's linear-velocity Jacobian in world axes: rows (x, y) of a planar
arm, (x, y, z) of a spatial one. The orientation is free: the gizmo only translates.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.control import dls_rates
from jacobian_tutor.lessons.framework.view import TargetSpec
from jacobian_tutor.lessons.robots import Robot
from jacobian_tutor.lessons.types import Array

HAND_HINT = (
    "✥ **Drag the hand** (the arrows at the tip): the arm follows by damped least squares "
    "within its joint limits, and the sliders, readouts and plots follow the arm."
)
GOAL_HINT = (
    "✥ **Drag the target** (the arrows): it is the controller's goal; the lesson drives the "
    "hand toward it."
)
DAMPING = 0.05  # m: the first λ of the damped least squares steps
MAX_STEP = 0.3  # rad (or m): at most this joint change per iteration
TOLERANCE = 1e-7  # m: the hand is "there"


def hand_reach(robot: Robot) -> float:
    """A length scale of the arm (m): the sum of a planar arm's links, else the distance of
    the hand from the base at the home posture (at least 0.4)."""
    if robot.planar and robot.link_lengths:
        return float(sum(robot.link_lengths))
    return max(0.4, float(np.linalg.norm(robot.fk(robot.neutral())[:3, 3])))


def hand_scale(robot: Robot) -> float:
    """Gizmo size (m): a quarter of the arm's reach, so it is big enough to grab."""
    return 0.25 * hand_reach(robot)


def hand_spec(robot: Robot) -> TargetSpec:
    """The translation-only gizmo of the "pose by dragging the hand" mode."""
    return TargetSpec(planar=robot.planar, scale=hand_scale(robot), rotations=False, hint=HAND_HINT)


def hand_point(robot: Robot, q: ArrayLike) -> Array:
    """The hand's position the gizmo drags: (x, y) for a planar arm, (x, y, z) otherwise."""
    p = robot.fk(q)[:3, 3]
    return p[:2] if robot.planar else p


def hand_pose(robot: Robot, p: ArrayLike) -> Array:
    """``T_world_target`` (4, 4) of the gizmo at hand point ``p``: world-aligned axes."""
    T = np.eye(4)
    p = np.asarray(p, dtype=float)
    T[: p.shape[0], 3] = p
    return T


def follow_hand(
    robot: Robot,
    q: ArrayLike,
    p_goal: ArrayLike,
    damping: float = DAMPING,
    iterations: int = 100,
) -> Array:
    """The joint values that bring the hand from ``q`` to ``p_goal`` (or as near as the
    reach and the joint limits allow), by clipped damped least squares steps.

    Args:
        robot: The arm.
        q: Start configuration (nq,).
        p_goal: Goal of the hand point, (2,) planar or (3,) spatial, world metres.
        damping: λ of each step (bounded steps through singularities).
        iterations: At most this many steps.

    Returns:
        ``q`` (nq,) within the joint limits.
    """
    q = robot.clamp(q)
    rows = 2 if robot.planar else 3
    p_goal = np.asarray(p_goal, dtype=float)
    if p_goal.shape != (rows,) or not np.isfinite(p_goal).all():
        raise ValueError(f"p_goal must be finite with shape ({rows},), got {p_goal.shape}")
    distance = float(np.linalg.norm(p_goal - hand_point(robot, q)))
    lam = damping
    for _ in range(iterations):
        if distance < TOLERANCE:
            break
        e = p_goal - hand_point(robot, q)  # (rows,)
        J = robot.jacobian(q)[:rows]  # (rows, nq): the hand point's linear velocity
        for _attempt in range(20):  # Levenberg-Marquardt: more damping until a step helps
            dq = dls_rates(J, e, lam)
            size = float(np.linalg.norm(dq))
            if size > MAX_STEP:
                dq *= MAX_STEP / size
            q_next = robot.clamp(q + dq)
            d_next = float(np.linalg.norm(p_goal - hand_point(robot, q_next)))
            if d_next < distance:
                lam = max(lam / 3.0, 1e-6)
                break
            lam *= 4.0
        else:
            break  # no step helps: stretched toward a goal out of reach, or held by a limit
        q, distance = q_next, d_next
    return q
