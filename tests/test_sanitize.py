"""The browser-side quaternions: the plain-Python conversion against pinocchio's."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from jacobian_tutor.app.sanitize import wxyz, wxyz_rows


def pin_wxyz(R: np.ndarray) -> np.ndarray:
    x, y, z, w = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


def rotations() -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    out = [
        pin.exp3(rng.normal(size=3) * s) for s in (1e-3, 0.3, 1.0, 3.0, 10.0) for _ in range(400)
    ]
    # every branch of the conversion: trace > 0, and each diagonal element the largest
    out += [np.eye(3), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0])]
    out += [np.diag([-1.0, -1.0, 1.0]), pin.exp3(np.array([0.0, math.pi, 0.0]))]
    out += [pin.exp3(np.array([0.0, 0.0, math.pi - 1e-9]))]
    return out


def test_wxyz_rows_is_pinocchios_quaternion() -> None:
    """The same unit quaternion (the same sign, too) as pinocchio's, for rotations of every
    branch; the (4, 4) rows of a pose give the same as the (3, 3) rows."""
    branches = set()
    for R in rotations():
        want = pin_wxyz(R)
        got = np.array(wxyz_rows(R.tolist()))
        assert np.abs(got - want).max() <= 1e-14, (R, got, want)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, (1.0, 2.0, 3.0)
        assert wxyz_rows(T.tolist()) == wxyz_rows(R.tolist())
        assert np.abs(wxyz(R) - want).max() <= 1e-14
        branches.add(-1 if np.trace(R) > 0 else int(np.argmax(np.diag(R))))
    assert branches == {-1, 0, 1, 2}


@pytest.mark.parametrize(
    "M", [np.zeros((3, 3)), np.diag([-1.0, -1.0, -1.5]), np.diag([-2.0, -3.0, -4.0]), 5 * np.eye(3)]
)
def test_wxyz_of_a_non_rotation_is_pinocchios(M: np.ndarray) -> None:
    """A matrix that is no rotation (a lesson's junk) gives what pinocchio gives, never an
    exception."""
    assert np.allclose(wxyz(M), pin_wxyz(M), atol=1e-14, equal_nan=True)


def test_wxyz_of_nan_is_nan() -> None:
    """NaN in, NaN out (the callers check finiteness before sending)."""
    assert np.isnan(wxyz(np.full((3, 3), np.nan))).all()
