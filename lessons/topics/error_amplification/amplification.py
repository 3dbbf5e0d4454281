r"""How a small error in the commanded velocity becomes an error in the joint rates.

With :math:`\dot\theta = J^{+}\nu`, an error δν in the command gives
:math:`\delta\dot\theta = J^{+}\delta\nu`, and for ν in the range of J

.. math:: \frac{\lVert\delta\dot\theta\rVert}{\lVert\dot\theta\rVert}
          \le \kappa\,\frac{\lVert\delta\nu\rVert}{\lVert\nu\rVert},
          \qquad \kappa = \sigma_{max}/\sigma_{min},

because :math:`\lVert J^{+}\nu\rVert \ge \lVert\nu\rVert/\sigma_{max}` and
:math:`\lVert J^{+}\delta\nu\rVert \le \lVert\delta\nu\rVert/\sigma_{min}`. Equality holds for
ν along :math:`u_{max}` and δν along :math:`u_{min}`: the well-supported command is
corrupted along the weak direction.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.control import pinv_rates
from jacobian_tutor.lessons.planar2 import jacobian
from jacobian_tutor.lessons.types import Array


def noise_samples(nu: ArrayLike, level: float, count: int, seed: int) -> Array:
    """``count`` errors δν (count, m) of size ``level·‖ν‖`` in seeded random directions."""
    nu = np.asarray(nu, dtype=float)
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(count, nu.size))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return level * float(np.linalg.norm(nu)) * d


def relative_errors(J: ArrayLike, nu: ArrayLike, dnu: ArrayLike) -> Array:
    r"""``‖J⁺δν_k‖ / ‖J⁺ν‖`` for each row δν_k of ``dnu`` (k,): the relative joint-rate error."""
    J = np.asarray(J, dtype=float)
    qdot = pinv_rates(J, nu)
    dq = np.asarray(dnu, dtype=float) @ np.linalg.pinv(J).T  # (k, n): rows J⁺δν_k
    return np.asarray(np.linalg.norm(dq, axis=1) / np.linalg.norm(qdot), dtype=float)


def worst_case(J: ArrayLike, level: float) -> tuple[Array, Array, float]:
    r"""``(ν, δν, ratio)``: unit ν along u_max, δν = level·u_min, and the relative joint-rate
    error over the relative command error, which equals κ."""
    a = analyze(J)
    nu, dnu = a.U[:, 0].copy(), level * a.U[:, -1]
    ratio = float(relative_errors(J, nu, dnu[None, :])[0]) / level
    return nu, dnu, ratio


def sweep(
    lengths: tuple[float, float], direction: str, level: float, dnu_unit: ArrayLike
) -> tuple[Array, Array, Array]:
    r"""Over elbow angles θ2 ∈ [6°, 174°] of a 2-link arm (θ1 = 0): ``(κ, worst, median)``,
    each (k,), sorted by κ; the errors are relative joint-rate errors in % for noise
    ``level`` (a fraction) in the unit directions ``dnu_unit`` (s, 2), with ν along
    ``direction`` ("u_max", "u_min" or "x").

    The closed form J of :mod:`lessons.planar2` is used (the lesson's robot is the same arm).
    """
    kappas, worst, median = [], [], []
    for t2 in np.radians(np.linspace(6.0, 174.0, 85)):
        J = jacobian(np.array([0.0, t2]), *lengths)
        a = analyze(J)
        nu = {"u_max": a.U[:, 0], "u_min": a.U[:, -1]}.get(direction, np.array([1.0, 0.0]))
        rel = 100.0 * relative_errors(J, nu, level * np.asarray(dnu_unit))
        kappas.append(a.condition_number)
        worst.append(float(rel.max()))
        median.append(float(np.median(rel)))
    order = np.argsort(kappas)
    return np.array(kappas)[order], np.array(worst)[order], np.array(median)[order]
