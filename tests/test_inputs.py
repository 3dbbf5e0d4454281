"""Validation of what the browser sends (lessons.framework.inputs): clean values or InputError."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework.inputs import (
    TEXT_MAX_LENGTH,
    as_float,
    as_transform,
    control_value,
)
from jacobian_tutor.lessons.framework.view import Button, Choice, Slider, TextField, Toggle

CONTROLS = (
    Slider("kp", "Gain", 0.0, 10.0, 0.1, 1.0),
    Toggle("run", "Run", False),
    Choice("method", "Method", ("pinv", "dls"), "pinv"),
    TextField("answer", "Answer"),
    Button("check", "Check"),
)


def test_as_float_accepts_finite_numbers_in_range() -> None:
    """as_float returns a float for ints, floats and numpy scalars inside [lo, hi], ends included."""
    assert as_float("x", 3, 0.0, 3.0) == 3.0 and isinstance(as_float("x", 3, 0.0, 3.0), float)
    assert as_float("x", np.float32(0.5), 0.0, 1.0) == 0.5
    assert as_float("x", np.int64(0), 0.0, 1.0) == 0.0


@pytest.mark.parametrize("bad", [True, "1", None, [1.0], math.nan, math.inf, -0.1, 1.1])
def test_as_float_rejects_non_numbers_and_out_of_range(bad: object) -> None:
    """as_float rejects bools, text, non-finite numbers and values outside [lo, hi]."""
    with pytest.raises(InputError):
        as_float("x", bad, 0.0, 1.0)


def test_as_transform_returns_an_orthonormal_copy() -> None:
    """A rigid transform comes back as a new (4, 4) array with R exactly orthonormal."""
    T = np.eye(4)
    T[:3, :3] = [[1.0, 1e-7, 0.0], [-1e-7, 1.0, 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = (0.3, -0.2, 0.1)
    out = as_transform("target", T, 1.0)
    assert out.shape == (4, 4) and out is not T
    np.testing.assert_allclose(out[:3, :3].T @ out[:3, :3], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(out, T, atol=1e-6)


@pytest.mark.parametrize(
    "bad",
    [
        "abc",
        np.eye(3),
        np.full((4, 4), np.nan),
        np.diag([2.0, 1.0, 1.0, 1.0]),  # not a rotation
        np.diag([-1.0, -1.0, -1.0, 1.0]),  # a reflection
        np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1.0]]),  # last row
    ],
)
def test_as_transform_rejects_what_is_not_a_rigid_transform(bad: object) -> None:
    """Anything but a finite (4, 4) rigid transform with det R = +1 raises InputError."""
    with pytest.raises(InputError):
        as_transform("target", bad, 10.0)


def test_as_transform_rejects_a_far_target() -> None:
    """The origin must be within max_distance of the base."""
    T = np.eye(4)
    T[:3, 3] = (0.0, 0.0, 2.0)
    assert as_transform("target", T, 2.0)[2, 3] == 2.0
    with pytest.raises(InputError, match="more than"):
        as_transform("target", T, 1.9)


def test_control_value_validates_by_control_type() -> None:
    """Each declared control takes its own kind of value, returned as float, bool or str."""
    assert control_value(CONTROLS, "kp", 2) == 2.0
    assert control_value(CONTROLS, "run", np.bool_(True)) is True
    assert control_value(CONTROLS, "method", "dls") == "dls"
    assert control_value(CONTROLS, "answer", "x" * TEXT_MAX_LENGTH) == "x" * TEXT_MAX_LENGTH


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("kp", 11.0),
        ("kp", "2"),
        ("run", 1),
        ("method", "inverse"),
        ("answer", 3),
        ("answer", "x" * (TEXT_MAX_LENGTH + 1)),
        ("check", None),  # a button takes no value
        ("nope", 1.0),
        (None, 1.0),
    ],
)
def test_control_value_rejects_bad_values_and_unknown_names(name: object, value: object) -> None:
    """A value that does not fit its control, a button, or an undeclared name raises InputError."""
    with pytest.raises(InputError):
        control_value(CONTROLS, name, value)


def test_as_transform_accepts_and_rejects_as_the_numpy_checks_do() -> None:
    """The checks in plain floats decide as ``np.allclose`` / ``det`` / ``norm`` on the
    same matrix: random rotations, perturbed by 1e-7 … 1e-5 (across the 1e-6 tolerance),
    mirrored, moved past the distance; an accepted one is R = U Vᵀ of its SVD."""
    rng = np.random.default_rng(7)
    seen = {True: 0, False: 0}
    for k in range(400):
        q = rng.normal(size=4)
        w, x, y, z = q / np.linalg.norm(q)
        R = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        R = R + rng.normal(size=(3, 3)) * 10 ** rng.uniform(-7, -5)
        if k % 7 == 0:
            R[:, 0] *= -1.0  # a reflection
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, rng.normal(size=3) * 0.8
        if k % 11 == 0:
            T[3, :3] = rng.normal(size=3) * 1e-8
        expected = (
            np.allclose(T[3], [0, 0, 0, 1], rtol=1e-5, atol=1e-8)
            and np.allclose(R.T @ R, np.eye(3), rtol=1e-5, atol=1e-6)
            and np.linalg.det(R) >= 0
            and np.linalg.norm(T[:3, 3]) <= 2.0
        )
        try:
            out = as_transform("target", T, 2.0)
        except InputError:
            got = False
        else:
            got = True
            U, _, Vt = np.linalg.svd(R)
            np.testing.assert_array_equal(out[:3, :3], U @ Vt)
            np.testing.assert_array_equal(out[:3, 3], T[:3, 3])
        assert got == expected, (k, T)
        seen[got] += 1
    assert min(seen.values()) > 50  # both sides of every check were exercised
