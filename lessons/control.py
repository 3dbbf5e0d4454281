r"""Velocity control: from a desired end-effector velocity to joint rates, and closed loop.

All solvers take ``J`` (m, n) and a task velocity ``v`` (m,) in the same row order as
``J`` and return joint rates ``qdot`` (n,).

Closed loop (:func:`task_space_step`) uses the pose error of :func:`pose_error`: the twist
``e = log(T⁻¹ T_d)`` in the end-effector frame with rows ``[v; ω]`` (pinocchio's order),
paired with :meth:`Robot.local_jacobian` (same frame, same order).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.analysis import ATOL, Analysis
from jacobian_tutor.lessons.errors import SingularJacobianError
from jacobian_tutor.lessons.robots import Robot
from jacobian_tutor.lessons.types import Array

Method = Literal["inverse", "pinv", "dls", "transpose"]
METHODS: tuple[Method, ...] = ("inverse", "pinv", "dls", "transpose")

INVERSE_MIN_SIGMA = 1e-6
"""``inverse_rates`` refuses a Jacobian whose smallest singular value is below this."""


def _check(J: ArrayLike, v: ArrayLike) -> tuple[Array, Array]:
    J = np.asarray(J, dtype=float)
    v = np.asarray(v, dtype=float)
    if J.ndim != 2:
        raise ValueError(f"J must be 2-D, got shape {J.shape}")
    if v.shape != (J.shape[0],):
        raise ValueError(f"v must have shape ({J.shape[0]},) to match J {J.shape}, got {v.shape}")
    if not (np.isfinite(J).all() and np.isfinite(v).all()):
        raise ValueError("J and v must be finite")
    return J, v


def inverse_rates(J: ArrayLike, v: ArrayLike, min_sigma: float = INVERSE_MIN_SIGMA) -> Array:
    r"""Exact inverse :math:`\dot\theta = J^{-1} v` for a square, non-singular ``J``.

    Raises:
        ValueError: ``J`` is not square.
        SingularJacobianError: σ_min(J) < ``min_sigma``: the rates would be huge or NaN.
            The error carries ``sigma_min`` and the lost task direction ``u_min``.
    """
    J, v = _check(J, v)
    if J.shape[0] != J.shape[1]:
        raise ValueError(f"inverse_rates needs a square J, got {J.shape}; use pinv_rates")
    U, s, _ = np.linalg.svd(J)
    if s[-1] < min_sigma:
        raise SingularJacobianError(
            f"J is singular (σ_min = {s[-1]:.2e}): the direction {np.round(U[:, -1], 3)} is lost",
            sigma_min=float(s[-1]),
            direction=U[:, -1].copy(),
        )
    return np.asarray(np.linalg.solve(J, v), dtype=np.float64)


def pinv_rates(J: ArrayLike, v: ArrayLike, secondary: ArrayLike | None = None) -> Array:
    r"""Minimum-norm rates plus null-space motion.

    .. math:: \dot\theta = J^{+} v + (I - J^{+} J)\,\dot\theta_0

    ``J⁺`` is the Moore–Penrose pseudoinverse (singular values below the analysis
    tolerance are treated as zero); for full row rank ``J⁺ = Jᵀ(JJᵀ)⁻¹``.
    """
    J, v = _check(J, v)
    J_pinv = _pinv(J)  # (n, m)
    qdot = J_pinv @ v
    if secondary is not None:
        qdot0 = np.asarray(secondary, dtype=float)
        if qdot0.shape != (J.shape[1],) or not np.all(np.isfinite(qdot0)):
            raise ValueError(f"secondary must be finite with shape ({J.shape[1]},)")
        qdot = qdot + qdot0 - J_pinv @ (J @ qdot0)
    return qdot


def _pinv(J: Array) -> Array:
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    tol = max(ATOL, max(J.shape) * np.finfo(float).eps * (s[0] if s.size else 0.0))
    s_inv = np.where(s > tol, 1.0 / np.where(s > tol, s, 1.0), 0.0)
    return (Vt.T * s_inv) @ U.T


def pinv_of(a: Analysis) -> Array:
    """``J⁺`` (n, m) from ``analyze(J)``'s SVD: the pseudoinverse of :func:`pinv_rates`
    (singular values at or below ``a.tol``, the same tolerance, are treated as zero),
    without a second SVD."""
    s = a.singular_values
    s_inv = np.where(s > a.tol, 1.0 / np.where(s > a.tol, s, 1.0), 0.0)
    return (a.Vt[: s.size].T * s_inv) @ a.U[:, : s.size].T


def dls_rates(
    J: ArrayLike, v: ArrayLike, damping: float, analysis: Analysis | None = None
) -> Array:
    r"""Damped least squares: bounded rates even at a singularity.

    .. math:: \dot\theta = J^T (J J^T + \lambda^2 I)^{-1} v
              = \sum_i \frac{\sigma_i}{\sigma_i^2 + \lambda^2} v_i u_i^T v

    The gain along a direction with singular value σ is σ / (σ² + λ²) ≤ 1 / (2λ);
    as λ → 0 it tends to 1/σ, i.e. to :func:`pinv_rates` away from singularities.

    Args:
        damping: λ >= 0. With λ = 0 this is the pseudoinverse.
        analysis: ``analyze(J)`` if already computed: its SVD is reused (one SVD serves
            both the analysis and the solve).
    """
    if not (math.isfinite(damping) and damping >= 0):
        raise ValueError(f"damping must be a finite number >= 0, got {damping!r}")
    if analysis is not None:  # J was checked by analyze(); only v is new
        v = np.asarray(v, dtype=float)
        if v.shape != (analysis.U.shape[0],) or not np.isfinite(v).all():
            raise ValueError(f"v must be finite with shape ({analysis.U.shape[0]},)")
        s = analysis.singular_values
        k = s.shape[0]
        if damping == 0.0:
            gain = np.where(s > analysis.tol, 1.0 / np.where(s > analysis.tol, s, 1.0), 0.0)
        else:
            gain = s / (s * s + damping * damping)
        return analysis.Vt[:k].T @ (gain * (analysis.U[:, :k].T @ v))
    J, v = _check(J, v)
    if damping == 0.0:
        return _pinv(J) @ v
    m = J.shape[0]
    return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(m), v)


def transpose_rates(J: ArrayLike, v: ArrayLike, gain: float = 1.0) -> Array:
    r"""Jacobian transpose: :math:`\dot\theta = k J^T v` (no inverse; slow but never singular)."""
    J, v = _check(J, v)
    return gain * (J.T @ v)


def nullspace_projector(J: ArrayLike) -> Array:
    r"""``N = I − J⁺J`` (n, n): projects joint rates onto motions that leave ``J θ̇`` at zero.

    ``J N = 0`` and ``N² = N``.
    """
    J = np.asarray(J, dtype=float)
    if J.ndim != 2 or not np.all(np.isfinite(J)):
        raise ValueError(f"J must be a finite 2-D matrix, got shape {J.shape}")
    return np.eye(J.shape[1]) - _pinv(J) @ J


def dls_gain(sigma: ArrayLike, damping: float) -> Array:
    """The gain σ / (σ² + λ²) damped least squares applies along a direction of value σ."""
    s = np.asarray(sigma, dtype=float)
    return s / (s**2 + damping**2)


def pose_error(T: ArrayLike, T_desired: ArrayLike) -> Array:
    r"""Twist error (6,) that moves ``T`` to ``T_desired`` in unit time.

    .. math:: e = \log\left(T^{-1} T_d\right)^\vee

    ``e`` is expressed in the current end-effector frame, rows ``[v; ω]`` (pinocchio's
    order, matching :meth:`Robot.local_jacobian`). Computed with pinocchio's SE(3) log.
    """
    T_arr, Td_arr = np.asarray(T, dtype=float), np.asarray(T_desired, dtype=float)
    for name, M in (("T", T_arr), ("T_desired", Td_arr)):
        if M.shape != (4, 4) or not np.isfinite(M).all():
            raise ValueError(f"{name} must be a finite (4, 4) homogeneous matrix")
    return pose_error_of(T_arr, Td_arr)


def pose_error_of(T: Array, T_desired: Array) -> Array:
    """:func:`pose_error` of two poses already known to be finite (4, 4) float arrays (a
    :class:`~lessons.robots.Posture`'s ``T``, a validated target): the same numbers, without
    checking them again (a lesson's inner loop asks several times per frame)."""
    return np.array(pin.log6(pin.SE3(T).actInv(pin.SE3(T_desired))).vector)


def task_space_rates(
    robot: Robot,
    q: ArrayLike,
    T_desired: ArrayLike,
    kp: float,
    method: Method = "dls",
    damping: float = 0.05,
    secondary: ArrayLike | None = None,
) -> tuple[Array, Array]:
    r"""Joint rates of the closed-loop law :math:`\nu = K_p e`, :math:`\dot\theta = J^{\#}\nu`.

    For planar robots only the (x, y) position is controlled, with ``ν = K_p (p_d − p)`` in
    world axes and the (vx, vy) rows of :meth:`Robot.jacobian`.

    Returns:
        ``(qdot, e)``: joint rates (nq,) and the pose error (6,) of :func:`pose_error`.
    """
    q = robot.check_q(q)
    T = robot.fk(q)
    Td = np.asarray(T_desired, dtype=float)
    e = pose_error(T, Td)
    if robot.planar:
        # Position only, in world axes: ν = Kp (p_d − p) for the (x, y) rows. (The translation
        # part of log(T⁻¹T_d) is not the position error when the orientations differ.)
        J = robot.jacobian(q)[:2]  # (2, nq)
        nu = kp * (Td[:2, 3] - T[:2, 3])
    else:
        J = robot.local_jacobian(q)  # (6, nq), [v; ω] in the end-effector frame
        nu = kp * e
    solvers: dict[str, Callable[[], Array]] = {
        "inverse": lambda: inverse_rates(J, nu),
        "pinv": lambda: pinv_rates(J, nu, secondary),
        "dls": lambda: dls_rates(J, nu, damping) + _null(J, secondary),
        "transpose": lambda: transpose_rates(J, nu),
    }
    if method not in solvers:
        raise ValueError(f"unknown method {method!r}; choose one of: {', '.join(METHODS)}")
    return solvers[method](), e


def _null(J: Array, secondary: ArrayLike | None) -> Array | float:
    return 0.0 if secondary is None else nullspace_projector(J) @ np.asarray(secondary, float)


def task_space_step(
    robot: Robot,
    q: ArrayLike,
    T_desired: ArrayLike,
    kp: float,
    dt: float,
    method: Method = "dls",
    damping: float = 0.05,
    secondary: ArrayLike | None = None,
) -> Array:
    r"""One step of closed-loop task-space control; returns ``q_next`` (nq,).

    .. math:: q_{k+1} = \mathrm{clamp}(q_k \oplus \dot\theta\,\Delta t), \quad
              \dot\theta = J^{\#}(K_p e) + (I - J^{+}J)\dot\theta_0

    Integrates on the configuration manifold (pinocchio's ``integrate``) and clamps to the
    joint limits. The error contracts by about (1 − K_p Δt) per step near the goal, so the
    loop diverges for K_p Δt > 2.
    """
    if not (np.isfinite(kp) and np.isfinite(dt) and dt > 0):
        raise ValueError(f"kp must be finite and dt > 0, got kp={kp!r}, dt={dt!r}")
    qdot, _ = task_space_rates(robot, q, T_desired, kp, method, damping, secondary)
    return robot.clamp(robot.integrate(q, qdot, dt))


def simulated_factor(
    robot: Robot, q: Array, kp: float, dt: float, steps: int = 3, offset: float = 1e-4
) -> float:
    r"""The per-step error factor of :func:`task_space_step`, measured.

    .. math:: \left(\lVert e_N \rVert / \lVert e_0 \rVert\right)^{1/N}

    over ``N = steps`` steps from ``q`` toward a target ``offset`` metres (and radians) away,
    pinv, no null-space term: the linear regime, where it is about :math:`|1 - K_p\Delta t|`.
    """
    T_target = robot.fk(q) @ pin.exp6(pin.Motion(np.full(6, offset / math.sqrt(6)))).homogeneous
    e0 = e = float(np.linalg.norm(pose_error(robot.fk(q), T_target)))
    for _ in range(steps):
        q = task_space_step(robot, q, T_target, kp, dt, "pinv")
        e = float(np.linalg.norm(pose_error(robot.fk(q), T_target)))
    return (e / e0) ** (1.0 / steps)
