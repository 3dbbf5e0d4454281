"""A submission with the usual mistakes, for examples/assignment.md: each is named by the grader.

Expected: jacobian_2dof 0/20 (every sign flipped), planar_jacobian 0/15
(each link at its own angle), pinv_rates partly right (inverts JJᵀ: wrong at the singular
poses), dls_rates 0/15 (λ not squared), nullspace_projector 0/10 (J⁺J),
manipulability 3.33/10 (det JJᵀ without the square root: right
only where both are 0), resolved_rate_step 0/15 (no dt).
"""

import numpy as np

print("debug: loading my submission")  # prints are kept apart from the results


def jacobian_2dof(theta1, theta2, l1, l2):
    s1, c1 = np.sin(theta1), np.cos(theta1)
    s12, c12 = np.sin(theta1 + theta2), np.cos(theta1 + theta2)
    return -np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])


def planar_jacobian(q, lengths):
    dx = -np.asarray(lengths) * np.sin(q)  # each link at its own θk: the usual slip
    dy = np.asarray(lengths) * np.cos(q)
    return np.array([np.cumsum(dx[::-1])[::-1], np.cumsum(dy[::-1])[::-1]])


def pinv_rates(J, v):
    return J.T @ np.linalg.inv(J @ J.T) @ v  # fails where JJᵀ is singular


def dls_rates(J, v, damping):
    return J.T @ np.linalg.solve(J @ J.T + damping * np.eye(J.shape[0]), v)


def nullspace_projector(J):
    return np.linalg.pinv(J, rcond=1e-9) @ J


def manipulability(J):
    return float(np.linalg.det(J @ J.T))


def resolved_rate_step(q, p_target, l1, l2, kp, dt):
    p = np.array(
        [l1 * np.cos(q[0]) + l2 * np.cos(q[0] + q[1]), l1 * np.sin(q[0]) + l2 * np.sin(q[0] + q[1])]
    )
    J = jacobian_2dof(q[0], q[1], l1, l2) * -1.0
    return q + np.linalg.pinv(J, rcond=1e-9) @ (kp * (p_target - p))  # forgot dt
