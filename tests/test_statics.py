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
from jacobian_tutor.lessons.exercises.predict import vector_text
from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.statics.duality import (
    force_ellipse_axes,
    joint_torques,
    zero_torque_direction,
)
from jacobian_tutor.lessons.topics.statics.predictions import (
    ZERO_OPTIONS,
    check_torques,
    torque_tolerance,
)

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
        (lambda J, F: np.array([1.0, 1.0]), "Off by"),
    ],
)
def test_typical_wrong_torques_are_diagnosed(wrong: Any, diagnosis: str) -> None:
    """Each usual mistake fails with its own explanation."""
    lesson = make("statics")
    w = wrong(lesson.jacobian(), lesson.force())
    ok, msg = answer(lesson, "tau", f"{w[0]}, {w[1]}")
    assert not ok and diagnosis in msg, msg


def test_torque_tolerance_boundary() -> None:
    """Within torque_tolerance (0.02 N·m plus what the displayed roundings of J, F and τ
    carry) of each τᵢ is right, beyond it is not."""
    J, F = np.eye(2), np.array([3.0, 4.0])
    tol = torque_tolerance(J, F)
    assert 0.02 < tol < 0.05
    assert check_torques(f"{3 + 0.99 * tol}, {4 - 0.99 * tol}", J, F).correct
    assert not check_torques(f"{3 + 1.01 * tol}, 4", J, F).correct


def test_the_tutors_own_torques_typed_back_pass() -> None:
    """Issue 19: the readout's "(-10.2, -12.3) N·m" typed back failed (0.02 N·m absolute on
    torques of 10-36 N·m); τ as displayed passes over random postures and forces."""
    rng = np.random.default_rng(19)
    for _ in range(200):
        lesson = make("statics")
        lesson.set_joints(rng.uniform([-np.pi, -2.6], [np.pi, 2.6]))
        lesson.set_control("f_angle", float(rng.integers(-180, 181)))
        lesson.set_control("f_size", float(rng.integers(0, 41)) / 2)
        shown = vector_text(lesson.torques())
        assert check_torques(shown, lesson.jacobian(), lesson.force()).correct, shown


def test_torques_from_the_displayed_j_and_f_pass() -> None:
    """Issue 19: Jᵀ F computed from the panel's J (three decimals) and F (three significant
    digits, e.g. (14.1, 14.1)) failed; it passes over random postures and forces."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        lesson = make("statics")
        lesson.set_joints(rng.uniform([-np.pi, -2.6], [np.pi, 2.6]))
        lesson.set_control("f_angle", float(rng.integers(-180, 181)))
        lesson.set_control("f_size", float(rng.integers(1, 41)) / 2)
        J_shown = np.round(lesson.jacobian(), 3)
        F_shown = np.array([float(f"{f:.3g}") for f in lesson.force()])
        tau = J_shown.T @ F_shown
        assert check_torques(f"{tau[0]}, {tau[1]}", lesson.jacobian(), lesson.force()).correct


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


def test_a_wrong_choice_is_no_dead_end() -> None:
    """Issue 19: "which F needs no torque?" answered wrong once could never be passed, and
    a second Check said the answer was "shown above" where nothing showed it. Now the
    verdict names the right option with its explanation, a second Check repeats it, and
    New round (another stretched posture, the options in another order) can be passed."""
    lesson = make("statics")
    lesson.press("stretch")
    ok, msg = answer(lesson, "zero", "across the arm")
    assert ok is False and "The right answer: along the arm." in msg and "tension" in msg
    ok, msg = answer(lesson, "zero", "along the arm")
    assert ok is False and "The right answer: along the arm." in msg
    q_before, options_before = lesson.q.copy(), lesson.zero.shown_options
    lesson.press("new_zero")
    assert lesson.feedback.get("predict_zero") is None and not lesson.zero.revealed
    assert lesson.q[1] == 0.0 and lesson.q[0] != q_before[0]
    assert lesson.zero.shown_options != options_before and set(lesson.zero.shown_options) == set(
        options_before
    )
    ok, msg = answer(lesson, "zero", "along the arm")
    assert ok is True and lesson.zero.prediction.history == [False, True]


def test_a_new_torque_round_is_another_situation() -> None:
    """New round of τ: another posture and force, τ hidden again, the old verdict gone."""
    lesson = make("statics")
    answer(lesson, "tau", "1, 1")
    assert readout(lesson, "tau") is not None
    before = lesson.settings()
    lesson.press("new_tau")
    assert lesson.settings() != before and readout(lesson, "tau") is None
    assert "predict_tau" not in lesson.feedback
