r"""Modern Robotics' three manipulability measures (§5.4), of :math:`A = J J^T` for the
linear part :math:`J_v` or the angular part :math:`J_\omega` of a spatial arm's Jacobian,
with :math:`\lambda_i = \sigma_i^2` the eigenvalues of A:

.. math:: \mu_1 = \sqrt{\lambda_{max}/\lambda_{min}} = \sigma_{max}/\sigma_{min} \ge 1, \quad
          \mu_2 = \lambda_{max}/\lambda_{min} = \mu_1^2, \quad
          \mu_3 = \sqrt{\lambda_1\lambda_2\cdots} = \sqrt{\det A} = \prod\sigma_i

(μ1 and μ2 near 1: isotropic; μ3 is proportional to the ellipsoid's volume). The two parts
are split because m/s and rad/s do not mix: one ellipsoid for each.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.types import Array


@dataclass(frozen=True)
class Measures:
    """μ1, μ2, μ3 of one ellipsoid, and its σ (descending)."""

    mu1: float
    mu2: float
    mu3: float
    sigma: Array


def measures(J_part: ArrayLike) -> Measures:
    """The three measures of ``A = J_part J_partᵀ`` (J_part (3, n)), from A's eigenvalues
    (μ1, μ2 are ∞ where λ_min is 0)."""
    J = np.asarray(J_part, dtype=float)
    lam = np.clip(np.linalg.eigvalsh(J @ J.T)[::-1], 0.0, None)  # descending, ≥ 0
    tol = 1e-12 * max(float(lam[0]), 1e-300)
    ratio = float(lam[0] / lam[-1]) if lam[-1] > tol else math.inf
    return Measures(math.sqrt(ratio), ratio, math.sqrt(float(np.prod(lam))), np.sqrt(lam))


def split(J: ArrayLike) -> tuple[Array, Array]:
    """``(J_v, J_ω)`` (3, n) each, from pinocchio's [v; ω] Jacobian (6, n)."""
    J = np.asarray(J, dtype=float)
    return J[:3].copy(), J[3:].copy()


def ellipsoid_axes(J_part: ArrayLike) -> Array:
    """Semi-axes (3, 3) σᵢuᵢ of the ellipsoid {J_part θ̇ : ‖θ̇‖ ≤ 1}."""
    U, s, _ = np.linalg.svd(np.asarray(J_part, dtype=float))
    sigma = np.zeros(3)
    sigma[: s.size] = s[:3]
    return U * sigma


def weakest_combination(J_part: ArrayLike) -> tuple[float, Array]:
    """``(σ_min, v_min)``: the smallest of the three task singular values and its right
    singular vector (n,): the joint *combination* that moves the hand least."""
    _, s, Vt = np.linalg.svd(np.asarray(J_part, dtype=float))
    return float(s[2]), Vt[2].copy()
