r"""Per-joint velocity limits :math:`|\dot\theta_i| \le \dot\theta_{max,i}`, three ways.

- **scale**: :math:`\dot\theta = s\,J^{+}\nu`,
  :math:`s = \min(1, \min_i \dot\theta_{max,i}/|(J^{+}\nu)_i|)`: the hand keeps its
  direction and slows down.
- **clip**: :math:`\dot\theta_i = \mathrm{clip}((J^{+}\nu)_i, \pm\dot\theta_{max,i})`: each
  joint on its own; :math:`J\dot\theta` no longer points along ν — the hand goes off course.
- **qp**: the constrained least-squares problem (MIT 6.4210's differential IK)

  .. math:: \min_{\dot\theta} \lVert J\dot\theta - \nu\rVert^2 + \epsilon\lVert\dot\theta\rVert^2
            \quad \text{s.t.} \quad -\dot\theta_{max} \le \dot\theta \le \dot\theta_{max},

  solved by DAQP (a dual active-set QP solver). A redundant arm uses its null space to
  meet ν exactly within the limits whenever that is possible; otherwise the best
  reachable velocity. ε (1e-6) picks the smallest θ̇ among equally good ones.
"""

from __future__ import annotations

from collections.abc import Callable

import daqp
import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.control import pinv_rates
from jacobian_tutor.lessons.errors import TutorError
from jacobian_tutor.lessons.robots import Robot
from jacobian_tutor.lessons.types import Array

METHODS = ("scale", "clip", "qp")
REGULARIZATION = 1e-6


class SolverError(TutorError, RuntimeError):
    """The QP solver did not report an optimal solution (it never should: the box is never
    empty and the cost is strictly convex)."""


def scale_rates(J: ArrayLike, nu: ArrayLike, limits: ArrayLike) -> Array:
    """``s·J⁺ν`` with the largest s ≤ 1 that keeps every joint within its limit."""
    qdot = pinv_rates(J, nu)
    return scale_factor(qdot, limits) * qdot


def scale_factor(qdot: ArrayLike, limits: ArrayLike) -> float:
    """``min(1, min_i limit_i / |θ̇_i|)``: what scaling multiplies the whole θ̇ by."""
    q, lim = np.abs(np.asarray(qdot, dtype=float)), np.asarray(limits, dtype=float)
    with np.errstate(divide="ignore"):
        ratios = np.where(q > 0, lim / np.where(q > 0, q, 1.0), np.inf)
    return float(min(1.0, ratios.min()))


def clip_rates(J: ArrayLike, nu: ArrayLike, limits: ArrayLike) -> Array:
    """Each joint of J⁺ν clipped to ``±limit`` on its own."""
    lim = np.asarray(limits, dtype=float)
    return np.clip(pinv_rates(J, nu), -lim, lim)


def qp_rates(J: ArrayLike, nu: ArrayLike, limits: ArrayLike) -> Array:
    """The constrained least-squares θ̇ (DAQP, box constraints only).

    Raises:
        SolverError: DAQP did not find the optimum.
    """
    J, nu = np.asarray(J, dtype=float), np.asarray(nu, dtype=float)
    lim = np.asarray(limits, dtype=float)
    n = J.shape[1]
    H = J.T @ J + REGULARIZATION * np.eye(n)  # (n, n), positive definite
    f = -J.T @ nu  # (n,)
    A = np.zeros((0, n))  # no general constraints: the bounds are simple bounds
    x, _, exitflag, _ = daqp.solve(H, f, A, lim.copy(), -lim.copy())
    if exitflag != 1:
        raise SolverError(f"DAQP exit flag {exitflag}")
    return np.clip(np.asarray(x, dtype=float), -lim, lim)


SOLVERS: dict[str, Callable[[ArrayLike, ArrayLike, ArrayLike], Array]] = {
    "scale": scale_rates,
    "clip": clip_rates,
    "qp": qp_rates,
}


def run(
    robot: Robot, q0: ArrayLike, nu: ArrayLike, limits: ArrayLike, method: str,
    duration: float, dt: float,
) -> tuple[Array, Array, Array]:  # fmt: skip
    """Integrate θ̇ = method(J, ν, limits) open loop from ``q0``: ``(t, tips, q_end)``,
    (k,), (k, 2) and (n,). The commanded tip path is the straight line p0 + ν t."""
    q = robot.check_q(q0)
    steps = int(round(duration / dt))
    tips = [robot.task_point(q)[:2]]
    for _ in range(steps):
        qdot = SOLVERS[method](robot.task_jacobian(q), nu, limits)
        q = robot.clamp(robot.integrate(q, qdot, dt))
        tips.append(robot.task_point(q)[:2])
    t = np.arange(steps + 1, dtype=float) * dt  # (k,)
    return t, np.array(tips, dtype=float), q


def off_course(tips: ArrayLike, p0: ArrayLike, nu: ArrayLike) -> Array:
    """Distance (k,) of each tip position from the commanded line through p0 along ν."""
    d = np.asarray(tips, dtype=float) - np.asarray(p0, dtype=float)
    u = np.asarray(nu, dtype=float) / np.linalg.norm(nu)
    return np.abs(d[:, 0] * u[1] - d[:, 1] * u[0])
