"""Redundancy resolution (lessons.topics.nullspace.redundancy): the task, its null direction, a held step."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from lessons.control import nullspace_projector
from lessons.robots import load
from lessons.topics.nullspace.redundancy import (
    central_gradient,
    elbow_distance,
    elbow_position,
    hold_pose,
    joint_limit_cost,
    null_direction,
    step_on_task,
    task,
)

Q3 = np.array([0.3, 0.5, -0.2])


def robots(panda: Any) -> list[Any]:
    return [load("planar3"), panda]


def test_hold_pose_has_zero_task_error(panda: Any) -> None:
    """The pose hold_pose(q) is reached exactly at q: e = 0; J is (2, 3) planar, (6, 7) Panda."""
    for robot in robots(panda):
        q = robot.clamp(robot.neutral() + 0.1)
        J, e = task(robot, q, hold_pose(robot, q))
        assert J.shape == ((2, 3) if robot.planar else (6, 7))
        np.testing.assert_allclose(e, 0.0, atol=1e-12)


def test_null_direction_is_a_unit_null_vector_with_a_chosen_sign() -> None:
    """J n = 0, ‖n‖ = 1; its sign follows ref, or makes the largest component positive."""
    J = load("planar3").task_jacobian(Q3)  # (2, 3)
    n = null_direction(J, np.zeros(3))
    np.testing.assert_allclose(J @ n, 0.0, atol=1e-12)
    assert np.linalg.norm(n) == pytest.approx(1.0)
    assert n[np.argmax(np.abs(n))] > 0
    np.testing.assert_allclose(null_direction(J, -n), -n)


def test_step_on_task_moves_the_joints_but_not_the_end_effector(panda: Any) -> None:
    """A null-space step of 0.01 s at ~1 rad/s moves q, and the task error stays below 1e-9."""
    for robot in robots(panda):
        q = robot.clamp(robot.neutral() + 0.2)
        T = hold_pose(robot, q)
        J, _ = task(robot, q, T)
        qdot = nullspace_projector(J) @ np.ones(robot.nq)
        qdot /= np.linalg.norm(qdot)
        q_next = step_on_task(robot, q, J, qdot, 0.01)
        assert np.linalg.norm(q_next - q) == pytest.approx(0.01, rel=1e-3)
        assert np.linalg.norm(task(robot, q_next, T)[1]) < 1e-9


def test_joint_limit_cost_worked_example() -> None:
    """Zero at the middle of the ranges; at every upper limit Σ(½)² = n/4."""
    robot = load("planar3")
    assert joint_limit_cost(robot, (robot.lower + robot.upper) / 2) == 0.0
    assert joint_limit_cost(robot, robot.upper) == pytest.approx(3 / 4)


def test_elbow_distance_planar3() -> None:
    """The planar3 elbow is at l1 (cos θ1, sin θ1, 0); its distance to a point is Euclidean."""
    robot = load("planar3")
    l1 = robot.link_lengths[0]
    np.testing.assert_allclose(
        elbow_position(robot, Q3), [l1 * math.cos(0.3), l1 * math.sin(0.3), 0.0], atol=1e-12
    )
    obstacle = np.array([1.0, 1.0, 0.0])
    expected = math.hypot(l1 * math.cos(0.3) - 1.0, l1 * math.sin(0.3) - 1.0)
    assert elbow_distance(robot, Q3, obstacle) == pytest.approx(expected)


def test_central_gradient_of_a_quadratic() -> None:
    """∇(qᵀAq) = (A + Aᵀ)q, to rounding (central differences are exact on quadratics)."""
    A = np.array([[2.0, 1.0, 0.0], [0.0, 3.0, -1.0], [0.5, 0.0, 1.0]])
    q = np.array([0.3, -0.7, 1.1])
    grad = central_gradient(lambda x: float(x @ A @ x), q)
    np.testing.assert_allclose(grad, (A + A.T) @ q, atol=1e-8)
