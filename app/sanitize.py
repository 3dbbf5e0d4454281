"""Turn lesson data into values that are safe to send to a browser.

Nothing non-finite ever leaves the server: every function here returns either clean
arrays (float32 points, uint8 colours, unit quaternions) or ``None`` meaning "hide it".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

F32 = NDArray[np.float32]

RGB8 = tuple[int, int, int]


def wxyz(R: NDArray[np.float64]) -> NDArray[np.float64]:
    """The unit quaternion ``(w, x, y, z)`` of a (3, 3) rotation matrix (:func:`wxyz_rows`,
    pinocchio's conversion: ``tests/test_sanitize.py`` compares them)."""
    return np.array(wxyz_rows(np.asarray(R, dtype=float).tolist()))


def wxyz_rows(R: Sequence[Sequence[float]]) -> tuple[float, float, float, float]:
    """:func:`wxyz` of a rotation matrix given as rows of plain floats (``M.tolist()``; a
    (4, 4) pose's rows do too, its first three columns are read), in plain Python: Eigen's
    conversion (the one pinocchio's ``Quaternion`` runs: the trace branch, else the largest
    diagonal element's), then scaled to unit length. The same quaternion as :func:`wxyz` to
    rounding, at a fraction of its cost (the arm's joints, every frame)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = R[0][:3], R[1][:3], R[2][:3]
    t = m00 + m11 + m22
    if t > 0.0:
        t = math.sqrt(t + 1.0)
        w = 0.5 * t
        t = 0.5 / t
        x, y, z = (m21 - m12) * t, (m02 - m20) * t, (m10 - m01) * t
    else:
        m = ((m00, m01, m02), (m10, m11, m12), (m20, m21, m22))
        i = 1 if m11 > m00 else 0
        if m22 > m[i][i]:
            i = 2
        j, k = (i + 1) % 3, (i + 2) % 3
        t = m[i][i] - m[j][j] - m[k][k] + 1.0
        if not t > 0.0:  # not a rotation (a lesson's junk, NaN): pinocchio's answer
            return _pin_wxyz(m)
        t = math.sqrt(t)
        v = [0.0, 0.0, 0.0]
        v[i] = 0.5 * t
        t = 0.5 / t
        w = (m[k][j] - m[j][k]) * t
        v[j] = (m[j][i] + m[i][j]) * t
        v[k] = (m[k][i] + m[i][k]) * t
        x, y, z = v
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if not 0.0 < n < math.inf:
        return _pin_wxyz(R)
    return (w / n, x / n, y / n, z / n)


def _pin_wxyz(R: Sequence[Sequence[float]]) -> tuple[float, float, float, float]:
    """pinocchio's quaternion of the (3, 3) part of ``R``, scaled to unit length."""
    M = np.array([list(r[:3]) for r in R[:3]], dtype=float)
    x, y, z, w = pin.Quaternion(M).coeffs()
    q = np.array([w, x, y, z])
    q = q / np.linalg.norm(q)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def rgb8(color: Any, default: RGB8 = (128, 128, 128)) -> RGB8:
    """An RGB colour with channels in [0, 1] as a uint8 triple (clamped; junk → ``default``)."""
    try:
        c = np.asarray(color, dtype=float).reshape(-1)[:3]
    except (TypeError, ValueError):
        return default
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        return default
    c = np.clip(c, 0.0, 1.0)
    return (int(round(c[0] * 255)), int(round(c[1] * 255)), int(round(c[2] * 255)))


def unit_interval(value: Any, default: float = 1.0) -> float:
    """A float clamped to [0, 1]; non-numbers and non-finite values give ``default``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return default
    return min(max(v, 0.0), 1.0) if math.isfinite(v) else default


def vector(value: Any, n: int) -> NDArray[np.float64] | None:
    """A finite float vector of length ``n``, or None."""
    try:
        v = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        return None
    return v


def finite_array(value: Any, shape: tuple[int, ...]) -> NDArray[np.float64] | None:
    """``value`` as a float array of exactly ``shape`` with every entry finite, or None
    (not numbers, another shape, a NaN or an infinity). Not reshaped, unlike :func:`vector`."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if a.shape != shape or not np.all(np.isfinite(a)):
        return None
    return a


def floats(value: Any, n: int) -> tuple[float, ...] | None:
    """``n`` finite plain floats, or None (pure Python: cheap for the 3 or 4 of a pose)."""
    try:
        items = value.tolist() if isinstance(value, np.ndarray) else list(value)
        out = tuple(float(v) for v in items)
    except (TypeError, ValueError):
        return None
    if len(out) != n or not all(math.isfinite(v) for v in out):
        return None
    return out


def points3(value: Any) -> F32 | None:
    """Finite rows of a (k, 3) (or (k, 2), padded with z = 0) array as float32, or None.

    Rows with a non-finite entry are dropped; None when no row is left.
    """
    try:
        p = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if p.ndim != 2 or p.shape[1] not in (2, 3) or p.shape[0] == 0:
        return None
    if p.shape[1] == 2:
        p = np.hstack([p, np.zeros((p.shape[0], 1))])
    p = p[np.all(np.isfinite(p), axis=1)]
    return np.ascontiguousarray(p, dtype=np.float32) if len(p) else None


def segments(value: Any) -> F32 | None:
    """A polyline (k, 3) as line segments (m, 2, 3), skipping segments with a non-finite end."""
    try:
        p = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if p.ndim != 2 or p.shape[1] not in (2, 3) or p.shape[0] < 2:
        return None
    if p.shape[1] == 2:
        p = np.hstack([p, np.zeros((p.shape[0], 1))])
    seg = np.stack([p[:-1], p[1:]], axis=1)  # (k-1, 2, 3)
    seg = seg[np.all(np.isfinite(seg), axis=(1, 2))]
    return np.ascontiguousarray(seg, dtype=np.float32) if len(seg) else None


def arrow(origin: Any, vec: Any, min_length: float = 1e-9) -> F32 | None:
    """Start and end of an arrow as (1, 2, 3) float32, or None (non-finite or zero length)."""
    o, v = vector(origin, 3), vector(vec, 3)
    if o is None or v is None or float(np.linalg.norm(v)) < min_length:
        return None
    return np.array([[o, o + v]], dtype=np.float32)


def ellipsoid_pose(
    axes: Any, floor: float
) -> tuple[NDArray[np.float64], tuple[float, float, float]] | None:
    r"""Orientation and per-axis scale of the ellipsoid ``{A u : ‖u‖ = 1}`` for ``A = axes``.

    With the SVD :math:`A = U \Sigma V^T`, :math:`\{A u\} = \{U \Sigma w : \|w\| = 1\}`: a unit
    sphere scaled by σ and rotated by U (made proper). Semi-axes below ``floor`` are drawn
    ``floor`` thick, so a singular (flat) ellipsoid is still visible.

    Returns:
        ``(wxyz, (sx, sy, sz))`` or None when ``axes`` is not a finite (3, 3) matrix.
    """
    A = finite_array(axes, (3, 3))
    if A is None:
        return None
    U, s, _ = np.linalg.svd(A)
    if np.linalg.det(U) < 0:
        U[:, 2] *= -1.0
    sx, sy, sz = (float(max(x, floor)) for x in s)
    return wxyz(U), (sx, sy, sz)


def pose(T: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """``(wxyz, position)`` of a finite (4, 4) homogeneous matrix, or None."""
    M = finite_array(T, (4, 4))
    if M is None:
        return None
    return wxyz(M[:3, :3]), M[:3, 3].copy()


def image_rgb(value: Any) -> NDArray[np.uint8] | None:
    """An (h, w, 3) uint8 image (floats in [0, 1] are scaled; NaN → 0), or None."""
    try:
        img = np.asarray(value)
    except (TypeError, ValueError):
        return None
    if img.ndim != 3 or img.shape[2] != 3 or img.shape[0] == 0 or img.shape[1] == 0:
        return None
    if img.dtype == np.uint8:
        return np.ascontiguousarray(img)
    f = np.nan_to_num(img.astype(float), nan=0.0, posinf=1.0, neginf=0.0)
    if f.max(initial=0.0) <= 1.0:
        f = f * 255.0
    return np.ascontiguousarray(np.clip(f, 0, 255).astype(np.uint8))


def finite_series(y: Any, n: int) -> NDArray[np.float64]:
    """A plot series as n float64 values: non-finite entries become 0.0 (never NaN)."""
    try:
        a = np.asarray(y, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        a = np.zeros(0)
    out = np.zeros(n)
    m = min(n, a.size)
    out[:m] = a[:m]
    out[~np.isfinite(out)] = 0.0
    return out
