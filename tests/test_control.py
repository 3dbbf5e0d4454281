"""Velocity control: worked examples and properties of every solver and the closed loop."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st

from jacobian_tutor.lessons import SingularJacobianError, planar2
from jacobian_tutor.lessons.control import (
    dls_gain,
    dls_rates,
    inverse_rates,
    nullspace_projector,
    pinv_rates,
    pose_error,
    task_space_step,
    transpose_rates,
)
from jacobian_tutor.lessons.robots import load

seeds = st.integers(0, 2**32 - 1)


def random_J(seed, m, n):
    return np.random.default_rng(seed).normal(size=(m, n))


def J_pinv_of(J):
    """J⁺ as pinv_rates applies it, column by column."""
    return np.stack([pinv_rates(J, e) for e in np.eye(J.shape[0])], axis=1)


def test_inverse_worked_example():
    """J = diag(2, 4), v = (1, 1): θ̇ = (0.5, 0.25)."""
    np.testing.assert_allclose(inverse_rates(np.diag([2.0, 4.0]), [1.0, 1.0]), [0.5, 0.25])


@pytest.mark.parametrize("theta2", [0.0, np.pi, 1e-9])
def test_inverse_raises_at_singularity(theta2):
    """inverse_rates raises SingularJacobianError at θ2 = 0 (and π, and within 1e-9)."""
    J = planar2.jacobian(np.array([0.4, theta2]), 1.0, 0.8)
    with pytest.raises(SingularJacobianError) as exc:
        inverse_rates(J, [1.0, 0.0])
    # The lost direction is along the (stretched or folded) arm, at angle θ1.
    np.testing.assert_allclose(np.abs(exc.value.direction), np.abs([np.cos(0.4), np.sin(0.4)]))


def test_inverse_needs_square():
    """inverse_rates of a 2×3 J is a ValueError pointing to pinv_rates."""
    with pytest.raises(ValueError, match="pinv_rates"):
        inverse_rates(np.ones((2, 3)), [1.0, 0.0])


@given(seeds, st.integers(1, 4), st.integers(1, 6))
def test_moore_penrose_conditions(seed, m, n):
    """J⁺ satisfies J J⁺ J = J, J⁺ J J⁺ = J⁺, (J J⁺)ᵀ = J J⁺, (J⁺ J)ᵀ = J⁺ J."""
    J = random_J(seed, m, n)
    P = J_pinv_of(J)
    np.testing.assert_allclose(J @ P @ J, J, atol=1e-9)
    np.testing.assert_allclose(P @ J @ P, P, atol=1e-9)
    np.testing.assert_allclose((J @ P).T, J @ P, atol=1e-9)
    np.testing.assert_allclose((P @ J).T, P @ J, atol=1e-9)


@given(seeds)
def test_pinv_is_jt_jjt_inverse_for_redundant(seed):
    """For a full-row-rank redundant J, J⁺ = Jᵀ(JJᵀ)⁻¹."""
    J = random_J(seed, 2, 3)
    np.testing.assert_allclose(J_pinv_of(J), J.T @ np.linalg.inv(J @ J.T), atol=1e-8)


@given(seeds, st.integers(1, 4), st.integers(1, 7))
def test_nullspace_projector_properties(seed, m, n):
    """N = I − J⁺J: J N ≈ 0, N² = N, N symmetric."""
    J = random_J(seed, m, n)
    N = nullspace_projector(J)
    np.testing.assert_allclose(J @ N, 0.0, atol=1e-9)
    np.testing.assert_allclose(N @ N, N, atol=1e-9)
    np.testing.assert_allclose(N, N.T, atol=1e-9)


@given(seeds)
def test_secondary_motion_leaves_task_unchanged(seed):
    """pinv_rates(J, v, θ̇₀) still achieves J θ̇ = v for any preferred θ̇₀ (redundant J)."""
    rng = np.random.default_rng(seed)
    J, v, qdot0 = rng.normal(size=(2, 4)), rng.normal(size=2), rng.normal(size=4)
    np.testing.assert_allclose(J @ pinv_rates(J, v, qdot0), v, atol=1e-9)
    assert np.linalg.norm(pinv_rates(J, v)) <= np.linalg.norm(pinv_rates(J, v, qdot0)) + 1e-12


@given(seeds)
def test_dls_tends_to_pinv(seed):
    """DLS → pinv as λ → 0 away from singularity (error shrinks like λ²)."""
    rng = np.random.default_rng(seed)
    J, v = rng.normal(size=(3, 5)), rng.normal(size=3)
    if np.linalg.svd(J, compute_uv=False)[-1] < 0.1:
        return
    ref = pinv_rates(J, v)
    errs = [np.linalg.norm(dls_rates(J, v, lam) - ref) for lam in (1e-1, 1e-2, 1e-3)]
    assert errs[2] < 1e-5 * max(1.0, np.linalg.norm(ref))
    assert errs[0] > errs[1] > errs[2]


def test_dls_bounded_at_singularity():
    """At θ2 = 0 DLS rates stay below ‖v‖/(2λ) where the inverse raises."""
    J = planar2.jacobian(np.array([0.0, 0.0]), 1.0, 0.8)
    v = np.array([1.0, 0.0])  # straight out: the lost direction
    for lam in (0.01, 0.1, 0.5):
        assert np.linalg.norm(dls_rates(J, v, lam)) <= np.linalg.norm(v) / (2 * lam) + 1e-12


def test_dls_gain_formula():
    """The gain along σ is σ/(σ²+λ²): 1/σ when λ = 0, maximal 1/(2λ) at σ = λ."""
    assert dls_gain(0.5, 0.0) == pytest.approx(2.0)
    assert dls_gain(0.1, 0.1) == pytest.approx(1 / 0.2)
    s = np.linspace(1e-3, 2, 2001)
    assert np.max(dls_gain(s, 0.1)) == pytest.approx(1 / 0.2, rel=1e-4)


def test_transpose_worked_example():
    """θ̇ = k Jᵀ v."""
    np.testing.assert_allclose(transpose_rates([[1.0, 2.0]], [3.0], gain=0.5), [1.5, 3.0])


def test_solvers_reject_bad_input():
    """Mismatched shapes and NaN are ValueErrors, not NaN rates."""
    with pytest.raises(ValueError):
        pinv_rates(np.eye(2), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError):
        dls_rates(np.eye(2), [np.nan, 0.0], 0.1)
    with pytest.raises(ValueError):
        dls_rates(np.eye(2), [1.0, 0.0], -1.0)


def test_pose_error_zero_at_goal(panda):
    """pose_error(T, T) = 0."""
    T = panda.fk(panda.neutral())
    np.testing.assert_allclose(pose_error(T, T), 0.0, atol=1e-12)


def test_pose_error_worked_example():
    """A pure translation by d in the end-effector frame gives e = [d; 0]; a rotation of φ
    about z gives e = [0; 0, 0, φ]."""
    T = np.eye(4)
    Td = np.eye(4)
    Td[:3, 3] = [0.1, -0.2, 0.3]
    np.testing.assert_allclose(pose_error(T, Td), [0.1, -0.2, 0.3, 0, 0, 0], atol=1e-12)
    Td = np.eye(4)
    Td[:3, :3] = pin.utils.rotate("z", 0.3)
    np.testing.assert_allclose(pose_error(T, Td), [0, 0, 0, 0, 0, 0.3], atol=1e-12)


def test_pose_error_is_in_end_effector_frame():
    """With T rotated, the same world offset appears rotated into the end-effector frame."""
    T = np.eye(4)
    T[:3, :3] = pin.utils.rotate("z", np.pi / 2)
    Td = T.copy()
    Td[:3, 3] = [1.0, 0.0, 0.0]  # +x in world is −y in the end-effector frame
    np.testing.assert_allclose(pose_error(T, Td)[:3], [0.0, -1.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("method", ["pinv", "dls", "transpose"])
def test_task_space_step_drives_error_down(panda, method):
    """The sign of pose_error drives ‖e‖ down in task_space_step (Panda, small offset)."""
    rng = np.random.default_rng(0)
    q = panda.neutral()
    Td = panda.fk(q + rng.normal(scale=0.1, size=7))
    err0 = np.linalg.norm(pose_error(panda.fk(q), Td))
    for _ in range(30):
        q = task_space_step(panda, q, Td, kp=1.0, dt=0.2, method=method, damping=0.01)
    assert np.linalg.norm(pose_error(panda.fk(q), Td)) < 0.5 * err0


def test_task_space_step_inverse_on_square_arm():
    """method="inverse" converges on the 6-DOF UR5 and refuses the 7-DOF Panda."""
    ur5 = load("ur5")
    q = ur5.neutral()
    Td = ur5.fk(q + 0.05)
    for _ in range(20):
        q = task_space_step(ur5, q, Td, kp=5.0, dt=0.1, method="inverse")
    assert np.linalg.norm(pose_error(ur5.fk(q), Td)) < 1e-6
    panda = load("panda")
    with pytest.raises(ValueError, match="square"):
        task_space_step(panda, panda.neutral(), Td, kp=1.0, dt=0.1, method="inverse")


@pytest.mark.parametrize("kp_dt, converges", [(0.5, True), (1.5, True), (2.5, False)])
def test_closed_loop_stability_boundary(kp_dt, converges):
    """Near the goal e_{k+1} ≈ (1 − Kp Δt) e_k: converges iff Kp·Δt < 2."""
    ur5 = load("ur5")
    q = ur5.neutral()
    Td = ur5.fk(q + 1e-3)
    dt = 0.05
    err0 = np.linalg.norm(pose_error(ur5.fk(q), Td))
    for _ in range(40):
        q = task_space_step(ur5, q, Td, kp=kp_dt / dt, dt=dt, method="pinv")
    err = np.linalg.norm(pose_error(ur5.fk(q), Td))
    assert (err < 1e-3 * err0) == converges


def test_task_space_step_clamps_to_limits(panda):
    """q_next stays within the joint limits even for a huge step."""
    Td = panda.fk(panda.neutral())
    Td[:3, 3] += [2.0, 2.0, 2.0]  # far outside the workspace
    q = task_space_step(panda, panda.neutral(), Td, kp=100.0, dt=1.0, method="dls")
    assert np.all(q >= panda.lower) and np.all(q <= panda.upper)


def test_task_space_step_planar_controls_position():
    """Planar arms track the (x, y) target position."""
    arm = load("planar2")
    q = arm.neutral()
    Td = np.eye(4)
    Td[:2, 3] = [1.2, 0.6]
    for _ in range(50):
        q = task_space_step(arm, q, Td, kp=5.0, dt=0.05, method="dls", damping=0.01)
    np.testing.assert_allclose(arm.fk(q)[:2, 3], [1.2, 0.6], atol=1e-4)


def test_unknown_method():
    """An unknown method name lists the valid ones."""
    arm = load("planar2")
    with pytest.raises(ValueError, match="inverse, pinv, dls, transpose"):
        task_space_step(arm, arm.neutral(), np.eye(4), 1.0, 0.1, method="magic")


@given(seeds, st.floats(0.0, 1.0))
def test_dls_reusing_analysis_matches_direct(seed, lam):
    """dls_rates with a precomputed analyze(J) gives the same rates as the direct solve."""
    from jacobian_tutor.lessons.analysis import analyze

    rng = np.random.default_rng(seed)
    J, v = rng.normal(size=(6, 7)), rng.normal(size=6)
    direct = dls_rates(J, v, lam) if lam > 0 else pinv_rates(J, v)
    np.testing.assert_allclose(dls_rates(J, v, lam, analyze(J)), direct, atol=1e-9)


def test_planar_rates_point_at_target_even_with_rotated_target():
    """Planar arms: J θ̇ = Kp (p_d − p) in world axes, whatever the target's orientation."""
    from jacobian_tutor.lessons.control import task_space_rates

    arm = load("planar2")
    q = arm.neutral()
    Td = pin.SE3(pin.utils.rotate("z", 1.0), arm.fk(q)[:3, 3] + [0.1, 0.0, 0.0]).homogeneous
    qdot, _ = task_space_rates(arm, q, Td, kp=1.0, method="pinv")
    np.testing.assert_allclose(arm.jacobian(q)[:2] @ qdot, [0.1, 0.0], atol=1e-12)
