r"""Tracking a moving planar pose :math:`T_d(t) = (x_d, y_d, \varphi_d)(t)` with a 3-link arm.

The hand's pose is (x, y, φ), φ the angle of the last link; its Jacobian
:func:`pose_jacobian` is the (vx, vy, ωz) rows of pinocchio's world-aligned J (3 × 3). The
control law (Modern Robotics §11.3, seed 001 §8) is

.. math:: \nu = f\,\nu_d(t) + K_p\,e, \quad e = T_d - T, \quad
          K_p = \mathrm{diag}(k_p, k_p, k_\varphi), \quad \dot\theta = J^{\#}\nu

with :math:`f = 1` (feedforward + feedback) or :math:`f = 0` (feedback only), J^# damped
least squares with a small λ (finite even at a singularity). In continuous time with an exact
inverse the error obeys :math:`\dot e = (1 - f)\nu_d - K_p e`: feedforward makes it decay as
:math:`e^{-K_p t}`; feedback alone leaves a lag. On a circle of radius r at angular speed ω
that lag settles to :math:`r\omega/\sqrt{k_p^2 + \omega^2}` (:func:`steady_lag`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.control import dls_rates
from jacobian_tutor.lessons.robots import Robot
from jacobian_tutor.lessons.types import Array

DAMPING = 0.01
ROWS = (0, 1, 5)  # vx, vy, ωz of pinocchio's [v; ω]


def pose(robot: Robot, q: ArrayLike) -> Array:
    """(x, y, φ) (3,) of the hand."""
    T = robot.fk(q)
    return np.array([T[0, 3], T[1, 3], math.atan2(T[1, 0], T[0, 0])])


def pose_jacobian(robot: Robot, q: ArrayLike) -> Array:
    """∂(x, y, φ)/∂θ (3, n): the (vx, vy, ωz) rows of :meth:`Robot.jacobian`."""
    return robot.jacobian(q)[list(ROWS)]


def wrap(a: ArrayLike) -> Array:
    """Angles wrapped to (−π, π]."""
    return np.asarray(-((-np.asarray(a, dtype=float) + math.pi) % (2 * math.pi) - math.pi))


@dataclass(frozen=True)
class Circle:
    """The desired motion: the hand's point on a circle, its angle swinging ±``swing``."""

    center: tuple[float, float]
    radius: float
    omega: float  # rad/s
    phi0: float  # rad
    swing: float = math.radians(30.0)

    def pose(self, t: float) -> Array:
        """T_d(t) as (x_d, y_d, φ_d) (3,)."""
        a = self.omega * t
        cx, cy = self.center
        return np.array([cx + self.radius * math.cos(a), cy + self.radius * math.sin(a),
                         self.phi0 + self.swing * math.sin(a)])  # fmt: skip

    def velocity(self, t: float) -> Array:
        """ν_d(t) = dT_d/dt (3,)."""
        a, w = self.omega * t, self.omega
        return np.array([-self.radius * w * math.sin(a), self.radius * w * math.cos(a),
                         self.swing * w * math.cos(a)])  # fmt: skip


def error(robot: Robot, q: ArrayLike, goal: ArrayLike) -> Array:
    """e = T_d − T (3,), the angle wrapped."""
    e = np.asarray(goal, dtype=float) - pose(robot, q)
    e[2] = float(wrap(e[2]))
    return e


def solve_start(robot: Robot, goal: ArrayLike, seed: ArrayLike, iterations: int = 60) -> Array:
    """A posture near ``seed`` whose hand is at ``goal`` (damped Newton steps; the closest
    it gets when ``goal`` is out of reach)."""
    q = robot.clamp(seed)
    for _ in range(iterations):
        e = error(robot, q, goal)
        if np.linalg.norm(e) < 1e-10:
            break
        q = robot.clamp(q + dls_rates(pose_jacobian(robot, q), e, 0.05))
    return q


def run(
    robot: Robot, circle: Circle, q0: ArrayLike, gains: ArrayLike, feedforward: bool,
    duration: float, dt: float,
) -> tuple[Array, Array, Array]:  # fmt: skip
    """Simulate the law from ``q0``: ``(t, qs, errors)``, shapes (k,), (k, n), (k, 3)."""
    Kp = np.asarray(gains, dtype=float)  # (3,) the diagonal of Kp
    q = robot.check_q(q0)
    steps = int(round(duration / dt))
    qs, errs = [q], [error(robot, q, circle.pose(0.0))]
    for k in range(steps):
        t = k * dt
        nu = Kp * error(robot, q, circle.pose(t))
        if feedforward:
            nu = nu + circle.velocity(t)
        q = robot.clamp(q + dls_rates(pose_jacobian(robot, q), nu, DAMPING) * dt)
        qs.append(q)
        errs.append(error(robot, q, circle.pose(t + dt)))
    t_all = np.arange(steps + 1, dtype=float) * dt
    return t_all, np.array(qs, dtype=float), np.array(errs, dtype=float)


def steady_lag(radius: float, omega: float, kp: float) -> float:
    r"""The settled position error of feedback alone on the circle:
    :math:`r\omega/\sqrt{k_p^2 + \omega^2}` (ė = ṗ_d − k_p e, a rotating input)."""
    return radius * omega / math.hypot(kp, omega)
