r"""The hand-derived 2-DOF planar arm, in closed form (no pinocchio).

Forward kinematics of two revolute joints about z with links ``l1``, ``l2`` along x:

.. math::

    x = l_1 \cos\theta_1 + l_2 \cos(\theta_1 + \theta_2), \quad
    y = l_1 \sin\theta_1 + l_2 \sin(\theta_1 + \theta_2)

Every function takes ``q`` with a leading batch shape ``(..., 2)`` (``q[..., 0]`` is
θ1, ``q[..., 1]`` is θ2, radians) and works on the whole batch at once.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def wrap(q: ArrayLike) -> NDArray[np.float64]:
    """Joint angles wrapped to [−π, π), any shape (both joints of the arm turn freely)."""
    return (np.asarray(q, dtype=float) + np.pi) % (2 * np.pi) - np.pi


def _split(q: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != 2:
        raise ValueError(f"q must have shape (..., 2) (θ1, θ2), got {q.shape}")
    return q[..., 0], q[..., 1]


def fk(q: ArrayLike, l1: float, l2: float) -> NDArray[np.float64]:
    r"""End-effector position ``p = (x, y)``, shape ``(..., 2)``.

    .. math:: p = \begin{bmatrix} l_1 c_1 + l_2 c_{12} \\ l_1 s_1 + l_2 s_{12} \end{bmatrix}
    """
    t1, t2 = _split(q)
    t12 = t1 + t2
    return np.stack([l1 * np.cos(t1) + l2 * np.cos(t12), l1 * np.sin(t1) + l2 * np.sin(t12)], -1)


def jacobian(q: ArrayLike, l1: float, l2: float) -> NDArray[np.float64]:
    r"""The Jacobian ``J = ∂p/∂θ``, shape ``(..., 2, 2)``; rows (x, y), columns (θ1, θ2).

    .. math::

        J = \begin{bmatrix} -l_1 s_1 - l_2 s_{12} & -l_2 s_{12} \\
                            \ \ l_1 c_1 + l_2 c_{12} & \ \ l_2 c_{12} \end{bmatrix}
    """
    t1, t2 = _split(q)
    t12 = t1 + t2
    s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t12), np.cos(t12)
    row_x = np.stack([-l1 * s1 - l2 * s12, -l2 * s12], -1)
    row_y = np.stack([l1 * c1 + l2 * c12, l2 * c12], -1)
    return np.stack([row_x, row_y], -2)


def det_jacobian(q: ArrayLike, l1: float, l2: float) -> NDArray[np.float64]:
    r"""``det J = l1 l2 sin θ2``, shape ``(...)``: zero when the arm is stretched or folded.

    .. math:: \det J = l_1 l_2 \sin\theta_2
    """
    _, t2 = _split(q)
    return l1 * l2 * np.sin(t2)
