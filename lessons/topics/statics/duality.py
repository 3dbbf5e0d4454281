r"""Statics of a planar arm: the joint torques that hold a force at the hand.

By virtual work, a force F at the hand (what the arm must push with to hold a load −F)
needs the joint torques

.. math:: \tau = J^T F, \qquad \tau^T\dot\theta = F^T (J\dot\theta) = F^T v,

the same J that maps joint rates to the hand's velocity, transposed. With the SVD
:math:`J = U\Sigma V^T`: unit torques reach the forces of the **force ellipse**
:math:`\{F : \lVert J^T F\rVert \le 1\}`, semi-axes :math:`u_i/\sigma_i`: long where the
velocity ellipse (semi-axes :math:`\sigma_i u_i`) is short. At a singularity
:math:`\sigma_{min} = 0`: a force along :math:`u_{min}` needs **no torque at all**
(:math:`J^T u_{min} = 0`), the structure carries it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.types import Array


def joint_torques(J: ArrayLike, F: ArrayLike) -> Array:
    """τ = Jᵀ F (n,) for a hand force F (m,) in the rows of J."""
    return np.asarray(J, dtype=float).T @ np.asarray(F, dtype=float)


def force_ellipse_axes(J: ArrayLike, cap: float) -> Array:
    """Semi-axes (m, m) of {F : ‖Jᵀ F‖ ≤ 1}: column i is uᵢ/σᵢ, its length capped at
    ``cap`` (a singular direction is infinitely long)."""
    a = analyze(J)
    m = a.U.shape[0]
    sigma = np.zeros(m)
    sigma[: a.singular_values.size] = a.singular_values
    return a.U * np.minimum(1.0 / np.maximum(sigma, 1e-300), cap)


def zero_torque_direction(J: ArrayLike) -> Array | None:
    """A unit force u (m,) with Jᵀu = 0 (the lost direction u_min), or None when J has
    full rank."""
    a = analyze(J)
    return a.lost_directions[:, 0].copy() if a.lost_directions.shape[1] else None
