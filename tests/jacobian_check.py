"""One reusable finite-difference Jacobian checker, used by every Jacobian test.

``numerical_jacobian(f, q, diff)`` differentiates any map ``q -> y`` by central differences,
where ``diff(y_minus, y_plus)`` returns the (small) change between two outputs as a vector:
plain subtraction for positions, an SE(3)/SO(3) logarithm for poses.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

Array = NDArray[np.float64]


def numerical_jacobian(
    f: Callable[[Array], Array],
    q: Array,
    diff: Callable[[Array, Array], Array] = lambda a, b: b - a,
    eps: float = 1e-6,
) -> Array:
    """Central-difference Jacobian of ``f`` at ``q``; column i is ``diff(f(q-h eᵢ), f(q+h eᵢ))/2h``."""
    q = np.asarray(q, dtype=float)
    cols = []
    for i in range(q.size):
        dq = np.zeros_like(q)
        dq[i] = eps
        cols.append(np.asarray(diff(f(q - dq), f(q + dq))) / (2 * eps))
    return np.stack(cols, axis=-1)


def assert_jacobian_close(J: Array, J_num: Array, atol: float = 1e-6) -> None:
    """Assert two Jacobians agree entrywise, with a readable message."""
    J, J_num = np.asarray(J), np.asarray(J_num)
    assert J.shape == J_num.shape, f"shape {J.shape} != {J_num.shape}"
    err = np.max(np.abs(J - J_num))
    assert err < atol, f"max |J - J_fd| = {err:.3e} >= {atol}\nJ =\n{J}\nJ_fd =\n{J_num}"


# Pose differences, one per Jacobian convention.
def world_aligned_diff(T0: Array, T1: Array) -> Array:
    """``[p1 − p0; log(R1 R0ᵀ)]``: pinocchio's LOCAL_WORLD_ALIGNED ``[v; ω]``."""
    return np.concatenate([T1[:3, 3] - T0[:3, 3], pin.log3(T1[:3, :3] @ T0[:3, :3].T)])


def space_twist_diff(T0: Array, T1: Array) -> Array:
    """``log(T1 T0⁻¹)`` as Modern Robotics' ``[ω; v]`` (space twist)."""
    V = pin.log6(pin.SE3(T1) * pin.SE3(T0).inverse())
    return np.concatenate([V.angular, V.linear])


def body_twist_diff(T0: Array, T1: Array) -> Array:
    """``log(T0⁻¹ T1)`` as Modern Robotics' ``[ω; v]`` (body twist)."""
    V = pin.log6(pin.SE3(T0).inverse() * pin.SE3(T1))
    return np.concatenate([V.angular, V.linear])
