"""Lesson ``statics``: τ = Jᵀ F against virtual work by finite differences, the force ellipse
as the dual of the velocity ellipse, the zero-torque direction, and the verdicts."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lesson_checks import answer, make, readout

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.statics.duality import (
    force_ellipse_axes,
    joint_torques,
    zero_torque_direction,
)
from jacobian_tutor.lessons.topics.statics.predictions import ZERO_OPTIONS, check_torques

ARM = load("planar2")
angle = st.floats(-math.pi, math.pi, allow_nan=False)
force = st.floats(-20.0, 20.0, allow_nan=False)


# -- the math ----------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(st.tuples(angle, angle), st.tuples(force, force))
def test_torques_are_the_gradient_of_virtual_work(q: Any, F: Any) -> None:
    """τᵢ = ∂(Fᵀ p(θ))/∂θᵢ by central differences equals (Jᵀ F)ᵢ."""
    q, F = np.array(q), np.array(F)
    eps = 1e-6
    fd = [
        (F @ ARM.task_point(q + eps * e)[:2] - F @ ARM.task_point(q - eps * e)[:2]) / (2 * eps)
        for e in np.eye(2)
    ]
    assert np.allclose(joint_torques(ARM.task_jacobian(q), F), fd, atol=1e-6)


def test_worked_example_stretched_along_x() -> None:
    """Stretched along x (l1 = 1, l2 = 0.8): F = (0, 10) N up needs τ = (18, 8) N·m (force ×
    horizontal lever arm); F = (10, 0) along the arm needs none."""
    J = ARM.task_jacobian(np.zeros(2))
    assert np.allclose(joint_torques(J, [0.0, 10.0]), [18.0, 8.0])
    assert np.allclose(joint_torques(J, [10.0, 0.0]), [0.0, 0.0], atol=1e-12)
    u = zero_torque_direction(J)
    assert u is not None and np.allclose(np.abs(u), [1.0, 0.0])


@settings(max_examples=40, deadline=None)
@given(st.tuples(angle, st.floats(0.05, math.pi - 0.05)))
def test_force_ellipse_is_the_dual_of_the_velocity_ellipse(q: Any) -> None:
    """Force axis i = uᵢ/σᵢ, velocity axis i = σᵢuᵢ: parallel, lengths multiply to 1, and
    every point on the force ellipse needs exactly ‖Jᵀ F‖ = 1."""
    J = ARM.task_jacobian(np.array(q))
    a = analyze(J)
    f_axes, v_axes = force_ellipse_axes(J, 1e9), a.ellipsoid_axes
    for i in range(2):
        assert math.isclose(np.linalg.norm(f_axes[:, i]) * np.linalg.norm(v_axes[:, i]), 1.0)
        assert math.isclose(abs(f_axes[:, i] @ v_axes[:, i]), 1.0)
    for t in np.linspace(0, 2 * np.pi, 13):
        F = f_axes @ np.array([math.cos(t), math.sin(t)])
        assert math.isclose(np.linalg.norm(J.T @ F), 1.0)


def test_regular_posture_has_no_zero_torque_direction_and_caps_the_drawing() -> None:
    """Bent, every force needs torque (None); stretched, the drawn axis is capped."""
    assert zero_torque_direction(ARM.task_jacobian(ARM.neutral())) is None
    axes = force_ellipse_axes(ARM.task_jacobian(np.zeros(2)), 4.0)
    assert np.all(np.isfinite(axes)) and math.isclose(np.linalg.norm(axes, axis=0).max(), 4.0)


# -- prediction 1: τ ---------------------------------------------------------------------


def tau_now(lesson: Any) -> np.ndarray:
    return lesson.jacobian().T @ lesson.force()


@pytest.mark.parametrize("form", ["{0}, {1}", "[{0} {1}]", "({0}; {1})", "{0}*1, {1}+0"])
def test_right_torques_in_equivalent_spellings(form: str) -> None:
    """Jᵀ F passes with commas, spaces, semicolons, brackets or arithmetic; τ is then shown."""
    lesson = make("statics")
    assert readout(lesson, "tau") is None
    ok, msg = answer(lesson, "tau", form.format(*tau_now(lesson)))
    assert ok and "column i of J" in msg, msg
    assert np.isclose(readout(lesson, "tau").value, np.linalg.norm(tau_now(lesson)))


@pytest.mark.parametrize(
    ("wrong", "diagnosis"),
    [
        (lambda J, F: J @ F, "That is J·F"),
        (lambda J, F: -(J.T @ F), "The sign"),
        (lambda J, F: (J.T @ F)[::-1], "swapped"),
        (lambda J, F: np.array([1.0, 1.0]), "Not that"),
    ],
)
def test_typical_wrong_torques_are_diagnosed(wrong: Any, diagnosis: str) -> None:
    """Each usual mistake fails with its own explanation."""
    lesson = make("statics")
    w = wrong(lesson.jacobian(), lesson.force())
    ok, msg = answer(lesson, "tau", f"{w[0]}, {w[1]}")
    assert not ok and diagnosis in msg, msg


def test_torque_tolerance_boundary() -> None:
    """Within 0.02 N·m of each τᵢ is right, beyond it is not."""
    J, F = np.eye(2), np.array([3.0, 4.0])
    assert check_torques("3.0199, 3.9801", J, F).correct
    assert not check_torques("3.0201, 4", J, F).correct


@pytest.mark.parametrize("text", ["", "1", "1, 2, 3", "a, b", "os.system('x'), 1"])
def test_unreadable_torques_are_refused_and_reveal_nothing(text: str) -> None:
    """Wrong counts and non-numbers fail with a reason; τ stays hidden and can still be
    predicted."""
    lesson = make("statics")
    ok, msg = answer(lesson, "tau", text)
    assert not ok and msg.startswith("Could not read") and readout(lesson, "tau") is None
    assert answer(lesson, "tau", "{}, {}".format(*tau_now(lesson)))[0]


def test_the_shown_torques_cannot_be_copied() -> None:
    """After a readable prediction the same posture and F cannot be predicted again; a new F
    opens a new round."""
    lesson = make("statics")
    answer(lesson, "tau", "0, 0")
    ok, msg = answer(lesson, "tau", "{}, {}".format(*tau_now(lesson)))
    assert not ok and "already shown" in msg
    lesson.set_control("f_angle", 30.0)
    assert answer(lesson, "tau", "{}, {}".format(*tau_now(lesson)))[0]


# -- prediction 2: the zero-torque direction ----------------------------------------------


@pytest.mark.parametrize(
    ("option", "ok", "diagnosis"),
    [
        (ZERO_OPTIONS[0], False, "Pick"),
        ("along the arm", True, "tension or compression"),
        ("across the arm", False, "lever arm"),
        ("none: every force needs some torque", False, "null space"),
        ("every direction", False, "rank 1"),
    ],
)
def test_zero_torque_verdicts(option: str, ok: bool, diagnosis: str) -> None:
    """Along the stretched arm is right; each other option is told why not. Once right, the
    zero-torque direction is drawn when the arm is stretched."""
    lesson = make("statics")
    lesson.press("stretch")
    passed, feedback = answer(lesson, "zero", option)
    assert passed is ok and diagnosis in feedback
    drawn = [o.name for o in lesson.view().overlays]
    assert ("zero_torque" in drawn) is ok


def test_along_the_stretched_arm_the_torque_readout_is_zero() -> None:
    """Stretched along θ1, F along the arm: the shown τ is (0, 0)."""
    lesson = make("statics")
    lesson.press("stretch")
    lesson.set_control("f_angle", math.degrees(lesson.q[0]))
    answer(lesson, "tau", "0, 0")
    assert lesson.passed["predict_tau"] and readout(lesson, "tau").value < 1e-9
