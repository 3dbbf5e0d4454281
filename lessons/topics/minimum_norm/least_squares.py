r"""The two properties of :math:`J^{+}\nu` the lesson lets a student test.

- **Minimum norm.** Every :math:`\dot\theta = J^{+}\nu + N\dot\theta_0` (:math:`N = I - J^{+}J`)
  gives the same :math:`J\dot\theta`, and since :math:`J^{+}\nu` lies in the row space of J,
  orthogonal to the null space,
  :math:`\lVert\dot\theta\rVert^2 = \lVert J^{+}\nu\rVert^2 + \lVert N\dot\theta_0\rVert^2`.
- **Least squares.** :math:`J^{+}\nu` minimises :math:`\lVert J\dot\theta - \nu\rVert`; the
  smallest error is :math:`\lVert (I - JJ^{+})\nu\rVert`, the part of ν outside the range of
  J (zero at a regular posture; the lost direction's share at a singular one).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.control import nullspace_projector, pinv_rates
from jacobian_tutor.lessons.types import Array


def null_direction(J: ArrayLike) -> Array | None:
    """A unit vector n (n,) with ``J n = 0`` (the last right singular vector), sign fixed so
    its largest component is positive; None when J has no null space."""
    a = analyze(J)
    if a.rank >= a.Vt.shape[0]:
        return None
    n = a.Vt[-1].copy()
    return n if n[np.argmax(np.abs(n))] > 0 else -n


def projected_rates(J: ArrayLike, nu: ArrayLike, qdot0: ArrayLike) -> tuple[Array, Array]:
    r"""``(θ̇, Nθ̇₀)``: :math:`\dot\theta = J^{+}\nu + (I - J^{+}J)\dot\theta_0` and its null part."""
    qdot0 = np.asarray(qdot0, dtype=float)
    null_part = nullspace_projector(J) @ qdot0  # (n,)
    return pinv_rates(J, nu) + null_part, null_part


def residual(J: ArrayLike, qdot: ArrayLike, nu: ArrayLike) -> float:
    r""":math:`\lVert J\dot\theta - \nu\rVert`, the tip-velocity error of ``qdot``."""
    return float(np.linalg.norm(np.asarray(J) @ np.asarray(qdot) - np.asarray(nu)))


def best_residual(J: ArrayLike, nu: ArrayLike) -> float:
    r"""The smallest :math:`\lVert J\dot\theta - \nu\rVert` of any θ̇:
    :math:`\lVert(I - JJ^{+})\nu\rVert`, reached by :math:`J^{+}\nu`."""
    return residual(J, pinv_rates(J, nu), nu)


def family_norm(norm_pinv: float, s: ArrayLike) -> Array:
    r""":math:`\lVert J^{+}\nu + s\,n\rVert = \sqrt{\lVert J^{+}\nu\rVert^2 + s^2}` for a unit null
    direction n (Pythagoras: the two parts are orthogonal)."""
    return np.sqrt(norm_pinv**2 + np.asarray(s, dtype=float) ** 2)
