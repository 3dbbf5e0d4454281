r"""Why the angular rows :math:`J_\omega` of the geometric Jacobian are not :math:`\partial
f/\partial\theta` of any set of orientation angles, and what the analytic Jacobian is.

If some angles :math:`\alpha(\theta)` had :math:`J_\omega = \partial\alpha/\partial\theta`, then
(i) the mixed partials would agree, :math:`\partial J_{\omega,b}/\partial\theta_a =
\partial J_{\omega,a}/\partial\theta_b`, and (ii) integrating :math:`J_\omega\,d\theta` round
any closed loop in joint space would give 0. Neither holds: for joints a < b in world axes
:math:`\partial\omega_b/\partial\theta_a = \omega_a\times\omega_b` while
:math:`\partial\omega_a/\partial\theta_b = 0`, and a small square loop of side δ in
:math:`(\theta_a, \theta_b)` leaves :math:`\oint J_\omega\,d\theta \approx \delta^2\,\omega_a
\times\omega_b` (:func:`loop_integral`), although the hand is back where it started.

Real angles, e.g. roll-pitch-yaw (pinocchio's ``rpy``: :math:`R = R_z(y)R_y(p)R_x(r)`), have
the **analytic Jacobian** :math:`J_a = \partial(r, p, y)/\partial\theta = E^{-1}J_\omega`,
:math:`\omega = E\,(\dot r, \dot p, \dot y)`, :math:`\det E = \cos p`: it blows up at
p = ±90° (gimbal lock), a singularity of the angles, not of the arm.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.robots import Robot
from jacobian_tutor.lessons.types import Array


def angular_jacobian(robot: Robot, q: ArrayLike) -> Array:
    """J_ω (3, n): the ω rows of pinocchio's world-aligned Jacobian."""
    return robot.jacobian(q)[3:].copy()


def rpy(robot: Robot, q: ArrayLike) -> Array:
    """(roll, pitch, yaw) (3,) of the hand's rotation (pinocchio's ``matrixToRpy``)."""
    return np.asarray(pin.rpy.matrixToRpy(robot.fk(q)[:3, :3]), dtype=float)


def rate_map(angles: ArrayLike) -> Array:
    """E (3, 3) with ω = E (ṙ, ṗ, ẏ) in world axes (pinocchio's ``computeRpyJacobian``)."""
    a = np.asarray(angles, dtype=float)
    return np.asarray(pin.rpy.computeRpyJacobian(a, pin.LOCAL_WORLD_ALIGNED), dtype=float)


def analytic_jacobian(robot: Robot, q: ArrayLike) -> Array:
    """J_a = E⁻¹ J_ω (3, n) = ∂(r, p, y)/∂θ (raises ``LinAlgError`` at gimbal lock)."""
    J_a = np.linalg.solve(rate_map(rpy(robot, q)), angular_jacobian(robot, q))  # (3, n)
    return np.asarray(J_a, dtype=float)


def curl(
    jac: Callable[[Robot, Array], Array], robot: Robot, q: ArrayLike, a: int, b: int,
    eps: float = 1e-6,
) -> Array:  # fmt: skip
    """∂J[:, b]/∂θ_a − ∂J[:, a]/∂θ_b (3,) by central differences, for ``jac(robot, q)``
    (3, n): zero for the Jacobian of any function of θ."""
    q = np.asarray(q, dtype=float)

    def d(col: int, wrt: int) -> Array:
        e = np.zeros_like(q)
        e[wrt] = eps
        return (jac(robot, q + e)[:, col] - jac(robot, q - e)[:, col]) / (2 * eps)

    return np.asarray(d(b, a) - d(a, b), dtype=float)


def loop_integral(robot: Robot, q: ArrayLike, a: int, b: int, delta: float, n: int = 40) -> Array:
    """∮ J_ω dθ (3,) round the square θ_a += δ, θ_b += δ, θ_a −= δ, θ_b −= δ (midpoint rule,
    ``n`` pieces per side): what "integrating ω as angle rates" would accumulate."""
    q0 = np.asarray(q, dtype=float)
    corners = [np.zeros_like(q0) for _ in range(5)]
    corners[1][a] = delta
    corners[2][a], corners[2][b] = delta, delta
    corners[3][b] = delta
    total = np.zeros(3)
    for start, end in zip(corners[:-1], corners[1:], strict=True):
        step = (end - start) / n
        for k in range(n):
            total += angular_jacobian(robot, q0 + start + (k + 0.5) * step) @ step
    return total
