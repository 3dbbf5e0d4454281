r"""The det J heat map of the 2-DOF arm over joint space, as an image.

:math:`\det J = l_1 l_2 \sin\theta_2` (:func:`lessons.planar2.det_jacobian`) on a grid of
(θ1, θ2) ∈ [−π, π)², coloured by a diverging colormap with the zero lines drawn black:
what lesson ``singularity-lock`` shows beside the arm.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from jacobian_tutor.lessons import planar2

HEAT_N = 128  # heat-map pixels per side
DET_SCALE = 1.0  # m²: |det J| at which the colours saturate (fixed, so lengths change them)
COLD = np.array([0.23, 0.3, 0.75])  # det J < 0
MID = np.array([0.92, 0.92, 0.92])  # det J ≈ 0 (the zero lines themselves are black)
HOT = np.array([0.7, 0.02, 0.15])  # det J > 0


def diverging(s: ArrayLike) -> NDArray[np.float64]:
    """RGB (..., 3) in [0, 1] of ``s`` (...): ``COLD`` at −1, ``MID`` at 0, ``HOT`` at +1.

    Linear in between; ``s`` is clipped to [−1, 1] first.
    """
    x = np.clip(np.asarray(s, dtype=float), -1.0, 1.0)[..., None]  # (..., 1)
    return np.where(x < 0, MID + (COLD - MID) * -x, MID + (HOT - MID) * x)


@functools.lru_cache(maxsize=32)
def det_heat_map(l1: float, l2: float, n: int = HEAT_N) -> NDArray[np.uint8]:
    r"""RGB (n, n, 3) image of :math:`\det J(\theta_1, \theta_2)` over [−π, π)².

    Columns run along θ1 (left → right), rows along θ2 (top = +π, as
    :class:`lessons.framework.view.Image` is drawn). Blue < 0 < red (:func:`diverging`) on a fixed
    scale ``DET_SCALE``; pixels within half a pixel of det J = 0 are black. Read-only (cached).
    """
    theta = -np.pi + (np.arange(n) + 0.5) * 2 * np.pi / n  # (n,) pixel centres
    t1, t2 = np.meshgrid(theta, theta[::-1])  # (n, n): row 0 is θ2 ≈ +π
    det = planar2.det_jacobian(np.stack([t1, t2], -1), l1, l2)  # (n, n)
    rgb = diverging(det / DET_SCALE)  # (n, n, 3)
    rgb[np.abs(det) <= l1 * l2 * math.sin(1.01 * np.pi / n)] = 0.0
    out = np.round(rgb * 255).astype(np.uint8)
    out.flags.writeable = False
    return out
