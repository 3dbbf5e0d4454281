"""Redundancy resolution (lessons.topics.nullspace.redundancy): the task, its null direction, a held step."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from jacobian_tutor.lessons.control import nullspace_projector
from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.nullspace.redundancy import (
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


# -- the cached path (Robot.posture: one J and one SVD per posture) equals the direct one --


def _direct_task(robot: Any, q: np.ndarray, T_goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """task() computed from the Robot methods, no posture."""
    from jacobian_tutor.lessons.control import pose_error

    if robot.planar:
        return robot.task_jacobian(q), T_goal[:2, 3] - robot.task_point(q)[:2]
    return robot.local_jacobian(q), pose_error(robot.fk(q), T_goal)


def _direct_step(lesson: Any, q: np.ndarray, h: float) -> np.ndarray:
    """Nullspace.step as written before the posture cache: every J, SVD and J⁺ anew."""
    import pinocchio as pin

    from jacobian_tutor.lessons.control import pinv_rates
    from jacobian_tutor.lessons.robots import planar_pose
    from jacobian_tutor.lessons.topics.nullspace.lesson import MAX_SECONDARY, OBJECTIVES
    from jacobian_tutor.lessons.topics.nullspace.redundancy import POLISH_ITERS, POLISH_RADIUS

    robot = lesson.robot
    J, e = _direct_task(robot, q, lesson.T_target)
    lesson.n_prev = null_direction(J, lesson.n_prev)
    qdot0 = lesson.jog * null_direction(J, lesson.n_prev)
    if lesson.objective != OBJECTIVES[0]:
        grad = central_gradient(lesson.objective_value, q, h=1e-6)
        qdot0 = qdot0 + (-1.0 if lesson.objective == OBJECTIVES[1] else 1.0) * lesson.gain * grad
    size = float(np.linalg.norm(qdot0))
    qdot0 = qdot0 * (MAX_SECONDARY / size) if size > MAX_SECONDARY else qdot0
    qdot = pinv_rates(J, lesson.kp * e, secondary=qdot0)
    twist = J @ qdot * h
    if robot.planar:
        T_goal = planar_pose(robot.task_point(q)[:2] + twist)
    else:
        T_goal = robot.fk(q) @ pin.exp6(pin.Motion(twist)).homogeneous
    q = robot.clamp(robot.integrate(q, qdot, h))
    for _ in range(POLISH_ITERS):
        J, e = _direct_task(robot, q, T_goal)
        size = float(np.linalg.norm(e))
        if size > POLISH_RADIUS or size < 1e-14:
            break
        q = robot.clamp(robot.integrate(q, pinv_rates(J, e), 1.0))
    return q


@pytest.mark.parametrize("robot_name", ["planar3", "panda"])
@pytest.mark.parametrize("objective", [0, 2, 3])
def test_cached_step_and_readouts_equal_the_direct_ones(robot_name: str, objective: int) -> None:
    """Steps of the lesson (postures shared by the readouts, the step and its
    re-projection) follow the direct computation to 1e-12 over 40 steps with a jog, a moved
    target and an objective; each view's readouts equal the direct J, n, N = I − J⁺J, ‖e‖."""
    from jacobian_tutor.lessons.catalog import create
    from jacobian_tutor.lessons.control import nullspace_projector
    from jacobian_tutor.lessons.framework import fmt_vector
    from jacobian_tutor.lessons.topics.nullspace.lesson import OBJECTIVES

    cached, direct = create("nullspace", robot_name), create("nullspace", robot_name)
    for lesson in (cached, direct):
        lesson.set_control("jog", 0.6)
        lesson.set_control("objective", OBJECTIVES[objective])
        T = lesson.target()
        T[:3, 3] += 0.02
        lesson.set_target(T)
    for _ in range(40):
        readouts = {r.name: r for r in cached.readouts()}  # the step then starts from its posture
        J, e = _direct_task(direct.robot, direct.q, direct.T_target)
        n = null_direction(J, direct.n_prev)
        assert readouts["null_direction"].text == fmt_vector(n, ".3f")
        assert readouts["task_error"].value == pytest.approx(np.linalg.norm(e), rel=1e-12)
        if objective == 0:  # θ̇₀ = jog · n
            N = nullspace_projector(J)
            assert readouts["qdot0"].value == pytest.approx(0.6, rel=1e-12)
            assert readouts["null_rate"].value == pytest.approx(
                np.linalg.norm(N @ (0.6 * n)), rel=1e-12
            )
            assert readouts["tip_from_null"].value < 1e-12
        q_cached = cached.jog_step(cached.q, 0.01)
        q_direct = _direct_step(direct, direct.q, 0.01)
        np.testing.assert_allclose(q_cached, q_direct, rtol=0, atol=1e-12)
        np.testing.assert_allclose(cached.n_prev, direct.n_prev, rtol=0, atol=1e-12)
        assert np.linalg.norm(q_cached - cached.q) > 1e-4  # it moved
        cached.q, direct.q = q_cached, q_direct


def test_posture_equals_the_robot_methods(panda: Any) -> None:
    """A posture's pose, Jacobians and analyses are the Robot's, read-only, made once per q."""
    from jacobian_tutor.lessons.analysis import analyze

    for robot in robots(panda):
        q = robot.clamp(robot.neutral() + 0.3)
        p = robot.posture(q)
        assert robot.posture(q.copy()) is p  # the same q: the same posture
        np.testing.assert_array_equal(p.T, robot.fk(q))
        np.testing.assert_array_equal(p.jacobian, robot.jacobian(q))
        np.testing.assert_array_equal(p.local_jacobian, robot.local_jacobian(q))
        np.testing.assert_array_equal(p.task_jacobian, robot.task_jacobian(q))
        a = analyze(robot.task_jacobian(q))
        np.testing.assert_array_equal(p.analysis.singular_values, a.singular_values)
        assert p.analysis.manipulability == a.manipulability
        with pytest.raises(ValueError):
            p.T[0, 0] = 2.0  # shared: read-only
        with pytest.raises(ValueError, match="finite"):
            robot.posture(np.full(robot.nq, np.nan))


def test_pinv_of_equals_pinv_rates() -> None:
    """J⁺ from analyze(J)'s SVD is pinv_rates' J⁺ (also at a singular J)."""
    from jacobian_tutor.lessons.analysis import analyze
    from jacobian_tutor.lessons.control import pinv_of, pinv_rates

    rng = np.random.default_rng(3)
    for J in [rng.normal(size=(2, 3)), rng.normal(size=(6, 7)), np.array([[1.0, 2.0, 0.0]] * 2)]:
        v = rng.normal(size=J.shape[0])
        np.testing.assert_allclose(pinv_of(analyze(J)) @ v, pinv_rates(J, v), rtol=0, atol=1e-12)
