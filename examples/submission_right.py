"""A right submission for examples/assignment.md (100 points)."""

import numpy as np

CUTOFF = 1e-9  # singular values at or below this count as zero


def jacobian_2dof(theta1, theta2, l1, l2):
    s1, c1 = np.sin(theta1), np.cos(theta1)
    s12, c12 = np.sin(theta1 + theta2), np.cos(theta1 + theta2)
    return np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])


def planar_jacobian(q, lengths):
    angles = np.cumsum(q)  # link k points along θ1 + ... + θk
    dx = -np.asarray(lengths) * np.sin(angles)
    dy = np.asarray(lengths) * np.cos(angles)
    # joint j moves every link from j on: sum the links' contributions from j to the tip
    return np.array([np.cumsum(dx[::-1])[::-1], np.cumsum(dy[::-1])[::-1]])


def _pinv(J):
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    s_inv = np.where(s > CUTOFF, 1.0 / np.where(s > CUTOFF, s, 1.0), 0.0)
    return (Vt.T * s_inv) @ U.T


def pinv_rates(J, v):
    return _pinv(J) @ v


def dls_rates(J, v, damping):
    m = J.shape[0]
    return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(m), v)


def nullspace_projector(J):
    return np.eye(J.shape[1]) - _pinv(J) @ J


def manipulability(J):
    return float(np.prod(np.linalg.svd(J, compute_uv=False)))


def _fk(q, l1, l2):
    return np.array(
        [l1 * np.cos(q[0]) + l2 * np.cos(q[0] + q[1]), l1 * np.sin(q[0]) + l2 * np.sin(q[0] + q[1])]
    )


def resolved_rate_step(q, p_target, l1, l2, kp, dt):
    e = p_target - _fk(q, l1, l2)
    return q + dt * pinv_rates(jacobian_2dof(q[0], q[1], l1, l2), kp * e)
