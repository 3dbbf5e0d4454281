"""The hand-derived 2-DOF arm: worked example, finite differences, batching."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from jacobian_check import assert_jacobian_close, numerical_jacobian

from jacobian_tutor.lessons import planar2

angles = st.floats(-np.pi, np.pi)
lengths = st.floats(0.1, 3.0)


def test_worked_example():
    """θ = (30°, 60°), l = (1, 1): p = (cos30 + cos90, sin30 + sin90), det J = sin 60°."""
    q = np.radians([30.0, 60.0])
    np.testing.assert_allclose(planar2.fk(q, 1, 1), [np.sqrt(3) / 2, 1.5], atol=1e-12)
    J = planar2.jacobian(q, 1, 1)
    np.testing.assert_allclose(J, [[-1.5, -1.0], [np.sqrt(3) / 2, 0.0]], atol=1e-12)
    assert planar2.det_jacobian(q, 1, 1) == pytest.approx(np.sqrt(3) / 2)


@given(angles, angles, lengths, lengths)
def test_jacobian_is_derivative_of_fk(t1, t2, l1, l2):
    """J = ∂f/∂θ: each column is the finite-difference derivative along one joint."""
    q = np.array([t1, t2])
    J_fd = numerical_jacobian(lambda x: planar2.fk(x, l1, l2), q)
    assert_jacobian_close(planar2.jacobian(q, l1, l2), J_fd, atol=1e-7)


@given(angles, angles, lengths, lengths)
def test_det_is_l1_l2_sin_theta2(t1, t2, l1, l2):
    """det J = l1 l2 sin θ2, independent of θ1."""
    q = np.array([t1, t2])
    det = np.linalg.det(planar2.jacobian(q, l1, l2))
    assert planar2.det_jacobian(q, l1, l2) == pytest.approx(det, abs=1e-9)
    assert det == pytest.approx(l1 * l2 * np.sin(t2), abs=1e-9)


def test_velocity_kinematics_j_times_qdot():
    """J·θ̇ equals the measured end-effector velocity (fk difference over a small dt)."""
    q, qdot, dt = np.array([0.3, 0.9]), np.array([0.5, -1.2]), 1e-6
    v_fd = (planar2.fk(q + qdot * dt, 1, 0.8) - planar2.fk(q - qdot * dt, 1, 0.8)) / (2 * dt)
    np.testing.assert_allclose(planar2.jacobian(q, 1, 0.8) @ qdot, v_fd, atol=1e-8)


def test_batched_shapes_agree_with_single_calls():
    """fk, jacobian and det_jacobian broadcast over a leading batch shape (..., 2)."""
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, size=(4, 3, 2))
    assert planar2.fk(q, 1, 2).shape == (4, 3, 2)
    assert planar2.jacobian(q, 1, 2).shape == (4, 3, 2, 2)
    assert planar2.det_jacobian(q, 1, 2).shape == (4, 3)
    np.testing.assert_allclose(planar2.jacobian(q, 1, 2)[2, 1], planar2.jacobian(q[2, 1], 1, 2))


def test_bad_shape_raises():
    """q without a trailing axis of 2 is rejected."""
    with pytest.raises(ValueError, match=r"\(\.\.\., 2\)"):
        planar2.fk(np.zeros(3), 1, 1)


@given(st.floats(-50.0, 50.0))
def test_wrap_lands_in_minus_pi_to_pi_on_the_same_angle(t):
    """wrap(θ) is in [−π, π) and differs from θ by a whole number of turns."""
    w = planar2.wrap(np.array([t, -t]))
    assert np.all((-np.pi <= w) & (w < np.pi))
    turns = (np.array([t, -t]) - w) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
