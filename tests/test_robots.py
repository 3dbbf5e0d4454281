"""Robots: every Jacobian against finite differences, shapes, limits and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from jacobian_check import (
    assert_jacobian_close,
    body_twist_diff,
    numerical_jacobian,
    space_twist_diff,
    world_aligned_diff,
)

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.robots import available, load, planar_arm

ALL = available()


@pytest.fixture(scope="module", params=ALL)
def robot(request):
    return load(request.param)


def _configs(robot, n=5, seed=0):
    rng = np.random.default_rng(seed)
    # Stay a little inside the limits so q ± h is valid for the central difference.
    lo, hi = robot.lower + 1e-3, robot.upper - 1e-3
    return [robot.neutral()] + [rng.uniform(lo, hi) for _ in range(n)]


def test_jacobian_matches_finite_differences(robot):
    """Robot.jacobian is d[p; rot]/dq in world axes ([v; ω], LOCAL_WORLD_ALIGNED)."""
    for q in _configs(robot):
        J_fd = numerical_jacobian(robot.fk, q, world_aligned_diff)
        assert_jacobian_close(robot.jacobian(q), J_fd)


def test_space_jacobian_matches_finite_differences(robot):
    """Robot.space_jacobian is Modern Robotics' J_s ([ω; v]): Ṫ T⁻¹ = [J_s θ̇]."""
    for q in _configs(robot, seed=1):
        J_fd = numerical_jacobian(robot.fk, q, space_twist_diff)
        assert_jacobian_close(robot.space_jacobian(q), J_fd)


def test_body_jacobian_matches_finite_differences(robot):
    """Robot.body_jacobian is Modern Robotics' J_b ([ω; v]): T⁻¹ Ṫ = [J_b θ̇]."""
    for q in _configs(robot, seed=2):
        J_fd = numerical_jacobian(robot.fk, q, body_twist_diff)
        assert_jacobian_close(robot.body_jacobian(q), J_fd)


def test_space_and_body_jacobians_related_by_adjoint(robot):
    """J_s = Ad(T_world_ee) J_b (Modern Robotics convention, [ω; v])."""
    q = _configs(robot, 1, seed=3)[1]
    T = robot.fk(q)
    R, p = T[:3, :3], T[:3, 3]
    p_hat = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    Ad = np.block([[R, np.zeros((3, 3))], [p_hat @ R, R]])
    np.testing.assert_allclose(robot.space_jacobian(q), Ad @ robot.body_jacobian(q), atol=1e-10)


def test_shapes_and_neutral_inside_limits(robot):
    """fk is (4, 4), jacobians (6, nq), neutral() strictly inside the joint limits."""
    q = robot.neutral()
    assert q.shape == (robot.nq,) and len(robot.joint_names) == robot.nq
    assert np.all(q > robot.lower) and np.all(q < robot.upper)
    assert robot.fk(q).shape == (4, 4)
    for J in (robot.jacobian(q), robot.space_jacobian(q), robot.body_jacobian(q)):
        assert J.shape == (6, robot.nq)


def test_random_configuration_within_limits(robot):
    """random_configuration(rng) is reproducible and within the limits."""
    a = robot.random_configuration(np.random.default_rng(7))
    b = robot.random_configuration(np.random.default_rng(7))
    np.testing.assert_array_equal(a, b)
    assert np.all(a >= robot.lower) and np.all(a <= robot.upper)


@pytest.mark.parametrize(
    "bad", [[0.0], np.zeros(20), [np.nan] * 7, [np.inf] * 7, "abc", None, [[0.0] * 7]]
)
def test_bad_q_raises_clear_value_error(panda, bad):
    """Every function taking q rejects a wrong shape or non-finite q with ValueError."""
    for fn in (panda.fk, panda.jacobian, panda.space_jacobian, panda.body_jacobian):
        with pytest.raises(ValueError, match="q must"):
            fn(bad)


def test_arm_degrees_of_freedom_and_frames():
    """Panda has 7 arm joints (fingers locked) at panda_hand_tcp; UR5 has 6 at tool0."""
    panda, ur5 = load("panda"), load("ur5")
    assert (panda.nq, panda.ee_frame) == (7, "panda_hand_tcp")
    assert (ur5.nq, ur5.ee_frame) == (6, "tool0")
    assert panda.upper[3] < -0.069  # joint 4 must stay below about -0.07 rad
    assert panda.neutral()[3] < -0.07


def test_unknown_robot_lists_valid_names():
    """load() of an unknown name raises ValueError naming every valid robot."""
    with pytest.raises(ValueError) as exc:
        load("r2d2")
    for name in ("panda", "ur5", "planar2"):
        assert name in str(exc.value)


def test_planar_arm_matches_closed_form():
    """planar_arm((l1, l2)) agrees with the hand-derived planar2 fk and Jacobian."""
    l1, l2 = 0.7, 0.45
    arm = planar_arm((l1, l2))
    rng = np.random.default_rng(4)
    for q in rng.uniform(-np.pi, np.pi, size=(20, 2)):
        np.testing.assert_allclose(arm.fk(q)[:2, 3], planar2.fk(q, l1, l2), atol=1e-12)
        np.testing.assert_allclose(arm.jacobian(q)[:2], planar2.jacobian(q, l1, l2), atol=1e-12)
        # Planar: no z velocity, rotation only about z, each joint contributes ω_z = 1.
        np.testing.assert_allclose(arm.jacobian(q)[[2, 3, 4]], 0.0, atol=1e-12)
        np.testing.assert_allclose(arm.jacobian(q)[5], 1.0)


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_planar_arm_any_length(n):
    """An n-link planar arm reaches sum(lengths) stretched out along x."""
    lengths = np.linspace(0.3, 1.0, n)
    arm = planar_arm(lengths)
    assert arm.nq == n
    np.testing.assert_allclose(arm.fk(np.zeros(n))[:3, 3], [lengths.sum(), 0, 0], atol=1e-12)


@pytest.mark.parametrize("bad", [[], [1.0, -1.0], [np.nan], [0.0]])
def test_planar_arm_rejects_bad_lengths(bad):
    """planar_arm needs >= 1 positive finite link lengths."""
    with pytest.raises(ValueError, match="lengths"):
        planar_arm(bad)


def test_screw_jacobians_match_modern_robotics():
    """space/body Jacobians equal modern_robotics' JacobianSpace/JacobianBody from the
    screw axes at q = 0 (the book's product-of-exponentials construction)."""
    mr = pytest.importorskip("modern_robotics", reason="modern-robotics is in the test extra")
    for name in ("ur5", "panda", "planar3"):
        robot = load(name)
        zero = np.clip(np.zeros(robot.nq), robot.lower, robot.upper)
        S_list = robot.space_jacobian(zero)  # screw axes in space at the home of the PoE
        M = robot.fk(zero)
        B_list = mr.Adjoint(mr.TransInv(M)) @ S_list
        rng = np.random.default_rng(5)
        for _ in range(5):
            q = robot.random_configuration(rng)
            dq = q - zero
            np.testing.assert_allclose(
                robot.space_jacobian(q), mr.JacobianSpace(S_list, dq), atol=1e-9
            )
            np.testing.assert_allclose(
                robot.body_jacobian(q), mr.JacobianBody(B_list, dq), atol=1e-9
            )


def test_robot_data_requirement_matches_the_loaders_pin() -> None:
    """pyproject asks for exactly the example-robot-data the loaders pin, so pip resolves
    without fetching another release first (one download of the robot data)."""
    import importlib.metadata
    from pathlib import Path

    import tomllib
    from packaging.requirements import Requirement

    pyproject = Path(__file__).resolve().parents[1] / "pyproject.toml"
    deps = tomllib.loads(pyproject.read_text())["project"]["dependencies"]
    ours = {r.name: r.specifier for r in map(Requirement, deps)}
    pinned = next(
        Requirement(r).specifier
        for r in importlib.metadata.requires("example-robot-data-loaders") or []
        if Requirement(r).name == "example-robot-data" and not Requirement(r).marker
    )
    loaders = importlib.metadata.version("example-robot-data-loaders")
    assert ours["example-robot-data-loaders"].contains(loaders)
    assert ours["example-robot-data"] == pinned, (ours["example-robot-data"], pinned)
