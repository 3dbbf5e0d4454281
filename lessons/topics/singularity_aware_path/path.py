r"""A straight hand path past the base of a 2-link arm, and what speed limits make of it.

The hand moves along :math:`p(x) = (x, d)`, :math:`x \in [-L, L]`, in +x. The joint rates
per unit hand speed are :math:`\dot\theta/v = J^{-1}\hat x`. Where the path passes the base
(x = 0) the distance r = ‖p‖ is smallest, r stops changing (so the elbow rate is 0), and the
hand's bearing φ = atan2(d, x) turns at φ̇ = −v/d: joint 1 must turn at

.. math:: |\dot\theta_1| = v / d,

which grows without bound as the path passes closer to the base. With equal links the arm
is folded there (θ2 → π, det J = l1 l2 sin θ2 → 0) and the hand's motion is along the lost
direction (along the links): no joint rate can produce it at d = 0.

Per-joint limits :math:`|\dot\theta_i| \le \omega_{max}` then allow the hand at most

.. math:: v_{max}(x) = \min_i \omega_{max} / |(J^{-1}\hat x)_i|, \qquad
          v_{max}(0) = \omega_{max}\, d,

and the time-scaled plan runs at :math:`\min(v, v_{max}(x))`: on the path, within the
limits, slower near the base. Commanding the constant speed v and clipping each joint
instead (:func:`clipped_run`) sends the hand behind and off the path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.control import pinv_rates
from jacobian_tutor.lessons.types import Array

X_HALF = 1.2  # m: the path runs from x = −X_HALF to +X_HALF
HOLD = 1.0  # s: the clipped run keeps going this long after the schedule ends
KP = 5.0  # 1/s: the feedback gain of the resolved-rate run
DT = 0.01  # s: the clipped run's step


@dataclass(frozen=True)
class Path:
    """The straight path y = ``d`` for x in [−X_HALF, X_HALF], for links ``l1``, ``l2``;
    ``elbow`` = +1 or −1 picks the branch (the sign of θ2)."""

    d: float
    l1: float
    l2: float
    elbow: float = 1.0

    def point(self, x: ArrayLike) -> Array:
        """p(x) (..., 2)."""
        x = np.asarray(x, dtype=float)
        return np.stack([x, np.full_like(x, self.d)], -1)

    def ik(self, p: ArrayLike) -> Array:
        """θ (..., 2) with the hand at ``p`` (..., 2), on this path's elbow branch.

        .. math:: \\cos\\theta_2 = \\frac{r^2 - l_1^2 - l_2^2}{2 l_1 l_2}, \\quad
                  \\theta_1 = \\operatorname{atan2}(y, x)
                  - \\operatorname{atan2}(l_2 \\sin\\theta_2, l_1 + l_2\\cos\\theta_2)
        """
        p = np.asarray(p, dtype=float)
        x, y = p[..., 0], p[..., 1]
        c2 = (x * x + y * y - self.l1**2 - self.l2**2) / (2 * self.l1 * self.l2)
        t2 = self.elbow * np.arccos(np.clip(c2, -1.0, 1.0))
        t1 = np.arctan2(y, x) - np.arctan2(self.l2 * np.sin(t2), self.l1 + self.l2 * np.cos(t2))
        return np.stack([t1, t2], -1)

    def rates_per_speed(self, x: ArrayLike) -> Array:
        """J⁻¹x̂ (..., 2): the joint rates the path needs per m/s of hand speed, in rad/m."""
        J = planar2.jacobian(self.ik(self.point(x)), self.l1, self.l2)  # (..., 2, 2)
        rhs = np.broadcast_to(np.array([1.0, 0.0]), J.shape[:-1])
        return np.linalg.solve(J, rhs[..., None])[..., 0]


def closest_rate(v: float, d: float) -> float:
    """|θ̇1| = v/d where the path passes the base (x = 0); θ̇2 = 0 there."""
    return v / d


def allowed_speed(rates_per_speed: ArrayLike, limit: float) -> Array:
    """v_max = min_i limit/|(J⁻¹x̂)_i| (...,): the fastest hand speed within the limits."""
    r = np.abs(np.asarray(rates_per_speed, dtype=float))
    return limit / np.max(r, axis=-1)


def time_scaled(path: Path, xs: ArrayLike, v: float, limit: float) -> tuple[Array, Array]:
    """The plan: speed ``min(v, v_max(x))`` (n,) along ``xs`` and the time t(x) (n,) it
    reaches each x (trapezoid rule on dt = dx/speed)."""
    xs = np.asarray(xs, dtype=float)
    speed = np.minimum(v, allowed_speed(path.rates_per_speed(xs), limit))
    dt = np.diff(xs) * 0.5 * (1.0 / speed[1:] + 1.0 / speed[:-1])
    return speed, np.concatenate([[0.0], np.cumsum(dt)])


@dataclass(frozen=True)
class Run:
    """A run: times ``t`` (n,), joint angles ``q`` (n, 2), hand ``tips`` (n, 2), the
    commanded joint rates ``qdot`` (n, 2) and the desired hand positions ``goal`` (n, 2)."""

    t: Array
    q: Array
    tips: Array
    qdot: Array
    goal: Array


def clipped_run(path: Path, v: float, limit: float, kp: float = KP, dt: float = DT) -> Run:
    r"""Resolved-rate control of the constant-speed schedule with each joint clipped:

    .. math:: \dot\theta = \operatorname{clip}\!\big(J^{+}(\dot p_d + K_p(p_d - p)),
              \pm\omega_{max}\big), \qquad p_d(t) = (-L + \min(vt, 2L),\ d),

    from θ(0) on the path's start, for 2L/v + HOLD seconds.
    """
    duration = 2 * X_HALF / v + HOLD
    n = int(np.ceil(duration / dt)) + 1
    t = np.linspace(0.0, (n - 1) * dt, n)
    goal = path.point(-X_HALF + np.minimum(v * t, 2 * X_HALF))  # (n, 2)
    moving = v * t < 2 * X_HALF
    q = np.zeros((n, 2))
    qdot = np.zeros((n, 2))
    q[0] = path.ik(goal[0])
    for k in range(n):
        J = planar2.jacobian(q[k], path.l1, path.l2)
        tip = planar2.fk(q[k], path.l1, path.l2)
        nu = (v if moving[k] else 0.0) * np.array([1.0, 0.0]) + kp * (goal[k] - tip)
        qdot[k] = np.clip(pinv_rates(J, nu), -limit, limit)
        if k + 1 < n:
            q[k + 1] = q[k] + dt * qdot[k]
    tips = planar2.fk(q, path.l1, path.l2)
    return Run(t, q, tips, qdot, goal)


def planned_run(path: Path, v: float, limit: float, samples: int = 481) -> Run:
    """The time-scaled plan as a run on the same clock (held at the end for HOLD s)."""
    xs = np.linspace(-X_HALF, X_HALF, samples)
    _, t_of_x = time_scaled(path, xs, v, limit)
    t = np.arange(0.0, t_of_x[-1] + HOLD + DT / 2, DT)
    x = np.interp(t, t_of_x, xs)  # the plan's x at each time (x(t) is monotonic)
    tips = path.point(x)
    q = path.ik(tips)
    rates = path.rates_per_speed(x)  # (n, 2) per m/s
    qdot = rates * np.minimum(v, allowed_speed(rates, limit))[:, None]
    qdot[t > t_of_x[-1]] = 0.0
    return Run(t, q, tips, qdot, tips.copy())


def off_path(tips: ArrayLike, d: float) -> Array:
    """|y − d| (n,): how far each hand position is from the path's line."""
    return np.abs(np.asarray(tips, dtype=float)[:, 1] - d)
