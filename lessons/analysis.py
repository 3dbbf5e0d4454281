r"""``analyze(J)``: what the singular value decomposition of a Jacobian says about motion.

For ``J = U Σ Vᵀ`` (``J`` of shape (m, n)): joint rates along ``vᵢ`` move the end effector
along ``uᵢ`` at ``σᵢ`` times the rate. The velocity ellipsoid ``{J θ̇ : ‖θ̇‖ ≤ 1}`` has
semi-axes ``σᵢ uᵢ``; task directions ``uᵢ`` with ``σᵢ ≈ 0`` are lost.

Tolerance: a singular value counts as zero when it is below
``max(ATOL, RTOL_EPS · max(m, n) · eps · σ_max)`` (numpy's ``matrix_rank`` rule plus an
absolute floor ``ATOL``), or below the ``tol`` passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.types import Array

ATOL = 1e-9
"""Absolute floor below which a singular value is treated as zero."""
_EPS = float(np.finfo(float).eps)


def norm(v: Array) -> float:
    """‖v‖ of a 1-D float array: ``np.linalg.norm(v)``'s own formula, ``sqrt(v · v)`` (the
    same number), without its wrapper's cost (a lesson's inner loop asks many times)."""
    return math.sqrt(float(v @ v))


@dataclass(frozen=True)
class Analysis:
    """The SVD of a Jacobian, read as motion.

    Attributes:
        singular_values: σ₁ ≥ … ≥ σₖ, k = min(m, n).
        manipulability: μ = sqrt(det(J Jᵀ)) = Π σᵢ when rank J = m, else exactly 0.0.
        condition_number: κ = σ_max / σ_min over the m task directions; ``inf`` when
            σ_min is below the tolerance (or m > n).
        rank: Number of σᵢ above the tolerance.
        ellipsoid_axes: (m, m); column i is σᵢ uᵢ (zero for i ≥ k).
        lost_directions: (m, r) unit columns uᵢ whose σᵢ is below the tolerance (including
            the m − n directions a short Jacobian cannot reach at all).
        U: (m, m) left singular vectors (task space).
        Vt: (n, n) right singular vectors, as rows (joint space).
        tol: The tolerance used.
    """

    singular_values: Array
    manipulability: float
    condition_number: float
    rank: int
    ellipsoid_axes: Array
    lost_directions: Array
    U: Array
    Vt: Array
    tol: float

    @property
    def sigma_min(self) -> float:
        """The smallest of the m task-space singular values (0.0 when m > n)."""
        m = self.U.shape[0]
        s = self.singular_values
        return float(s[-1]) if s.size == m else 0.0


def analyze(J: ArrayLike, tol: float | None = None) -> Analysis:
    """Singular values, manipulability, condition number, rank and ellipsoid of ``J``.

    Args:
        J: Jacobian of shape (m, n), finite.
        tol: Singular values below this count as zero; default see module docstring.

    Returns:
        An :class:`Analysis`; every field is finite except ``condition_number`` (``inf`` at
        a singularity). Never NaN.

    Example:
        >>> a = analyze([[2.0, 0.0], [0.0, 0.5]])
        >>> a.manipulability, a.condition_number, a.rank
        (1.0, 4.0, 2)
    """
    J = np.asarray(J, dtype=float)
    if J.ndim != 2 or J.shape[0] == 0 or J.shape[1] == 0:
        raise ValueError(f"J must be a non-empty 2-D matrix, got shape {J.shape}")
    m, n = J.shape
    try:
        U, s, Vt = np.linalg.svd(J)  # U (m, m), s (k,), Vt (n, n)
    except np.linalg.LinAlgError as exc:  # NaN in J: LAPACK does not converge
        raise ValueError("J must be finite") from exc
    # Scalars in plain Python: for a 6x7 J, numpy's per-call overhead would dominate.
    s_list = s.tolist()
    s_max = s_list[0]
    if not math.isfinite(s_max):  # inf in J gives NaN singular values
        raise ValueError("J must be finite")
    if tol is None:
        tol = max(ATOL, max(m, n) * _EPS * s_max)
    rank = sum(1 for x in s_list if x > tol)
    k = len(s_list)
    if rank == m:
        manipulability = math.prod(s_list[:m])
        condition_number = s_max / s_list[m - 1]
    else:
        manipulability = 0.0
        condition_number = math.inf
    sigma_task = s if k == m else np.concatenate([s, np.zeros(m - k)])
    # σ is descending, so the lost directions are the trailing columns of U.
    return Analysis(
        singular_values=s,
        manipulability=manipulability,
        condition_number=condition_number,
        rank=rank,
        ellipsoid_axes=U * sigma_task,
        lost_directions=U[:, rank:],
        U=U,
        Vt=Vt,
        tol=float(tol),
    )


def ellipse_points(axes: ArrayLike, center: ArrayLike, n: int = 64) -> Array:
    """Points (n + 1, 3) on the ellipse spanned by the first two columns of ``axes``.

    ``axes`` is (2, 2) (planar, z = 0) or (3, k) with k >= 2; the curve is closed.
    """
    A = np.asarray(axes, dtype=float)
    c = np.asarray(center, dtype=float).reshape(3)
    if A.shape[0] == 2:
        A = np.vstack([A, np.zeros((1, A.shape[1]))])
    t = np.linspace(0.0, 2 * np.pi, n + 1)
    return c + np.outer(np.cos(t), A[:, 0]) + np.outer(np.sin(t), A[:, 1])


def force_ellipsoid_axes(a: Analysis, floor: float = 1e-3) -> Array:
    """Semi-axes (m, m) of the force ellipsoid ``{f : ‖Jᵀ f‖ ≤ 1}``: column i is uᵢ / σᵢ.

    The dual of the velocity ellipsoid: long where the velocity ellipsoid is short.
    Lengths are capped at ``1 / floor`` so a singular direction stays drawable.
    """
    m = a.U.shape[0]
    sigma = np.zeros(m)
    sigma[: a.singular_values.size] = a.singular_values
    return a.U / np.maximum(sigma, floor)
