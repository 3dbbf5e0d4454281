"""The best-conditioned and the most manipulable postures of a planar arm.

σ of a planar arm's (2, n) Jacobian in closed form, batched over postures
(:func:`planar_sigmas`), and the extremes of κ = σ₁/σ₂ and μ = σ₁σ₂ found by grid search
(:func:`planar_extremes`): the targets of lesson ``manipulability``'s exercises.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from jacobian_tutor.lessons.types import Array


def planar_sigmas(thetas: Array, lengths: tuple[float, ...]) -> tuple[Array, Array]:
    r"""σ₁ ≥ σ₂ (each (N,)) of the (2, n) Jacobians of a planar arm at ``thetas`` (N, n).

    With :math:`\varphi_i = \theta_1 + \dots + \theta_i`,
    :math:`J_{:,j} = \sum_{i \ge j} l_i (-\sin\varphi_i, \cos\varphi_i)`; the σ² are the
    eigenvalues of the 2×2 matrix ``J Jᵀ``.
    """
    phi = np.cumsum(thetas, axis=1)  # (N, n)
    L = np.asarray(lengths)
    Jx = np.cumsum((-L * np.sin(phi))[:, ::-1], axis=1)[:, ::-1]  # (N, n)
    Jy = np.cumsum((L * np.cos(phi))[:, ::-1], axis=1)[:, ::-1]
    a, b, c = (Jx * Jx).sum(1), (Jx * Jy).sum(1), (Jy * Jy).sum(1)
    half, d = (a + c) / 2, np.hypot((a - c) / 2, b)
    return np.sqrt(half + d), np.sqrt(np.maximum(half - d, 0.0))


@functools.lru_cache(maxsize=8)
def planar_extremes(lengths: tuple[float, ...]) -> tuple[float, Array, float, Array]:
    """``(κ_min, q_κ, μ_max, q_μ)`` of a planar arm's (2, n) Jacobian, n = 2 or 3.

    θ1 turns the whole arm rigidly, so σ depends on θ2..θn only: a grid search over those,
    refined three times around the best point (error well below 1e-6).
    """
    n = len(lengths)
    if n not in (2, 3):
        raise ValueError(f"planar_extremes handles 2 or 3 links, got {n}")
    score: dict[str, Callable[[Array, Array], Array]] = {
        "kappa": lambda s1, s2: s2 / s1,  # maximise 1/κ
        "mu": lambda s1, s2: s1 * s2,
    }
    best: dict[str, Array] = {}
    for key, f in score.items():
        center, half, points = np.zeros(n - 1), math.pi, 721 if n == 2 else 121
        for _ in range(4):
            axes = [np.linspace(c - half, c + half, points) for c in center]
            grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, n - 1)
            thetas = np.hstack([np.zeros((len(grid), 1)), grid])  # (N, n)
            center = grid[int(np.argmax(f(*planar_sigmas(thetas, lengths))))]
            half, points = 4 * half / (points - 1), 41
        best[key] = np.concatenate([[0.0], np.remainder(center + math.pi, 2 * math.pi) - math.pi])
    s1, s2 = planar_sigmas(np.stack([best["kappa"], best["mu"]]), lengths)
    return float(s1[0] / s2[0]), best["kappa"], float(s1[1] * s2[1]), best["mu"]
