"""Lesson ``minimum-norm``: the math of J⁺ν (minimum norm, least squares) and the verdicts of
its activity and predictions, driven as the browser drives them."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from jacobian_check import assert_jacobian_close, numerical_jacobian
from lesson_checks import assert_finite, choose_option, exercise_every_control, make, readout

from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.minimum_norm.least_squares import (
    best_residual,
    family_norm,
    null_direction,
    projected_rates,
    residual,
)
from jacobian_tutor.lessons.topics.minimum_norm.lesson import S_PREDICT
from jacobian_tutor.lessons.topics.minimum_norm.predictions import judge_norm, judge_residual

ARM = load("planar3")
angles = st.floats(-math.pi, math.pi, allow_nan=False)
speeds = st.floats(-1.0, 1.0, allow_nan=False)


def pinv_norm(lesson: Any) -> float:
    return float(np.linalg.norm(np.linalg.pinv(lesson.jacobian()) @ lesson.nu))


# -- the math ----------------------------------------------------------------------------


def test_jacobian_matches_finite_differences() -> None:
    """The (vx, vy) Jacobian the lesson uses is ∂p/∂θ of the planar arm's tip."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = ARM.random_configuration(rng)
        J_num = numerical_jacobian(lambda x: ARM.task_point(x)[:2], q)
        assert_jacobian_close(ARM.task_jacobian(q), J_num)


@settings(max_examples=60, deadline=None)
@given(st.tuples(angles, angles, angles), st.tuples(speeds, speeds), st.tuples(*[speeds] * 3))
def test_null_space_rates_never_beat_the_pseudoinverse(q: Any, nu: Any, qdot0: Any) -> None:
    """Every J⁺ν + Nθ̇₀ gives the same Jθ̇ and ‖θ̇‖² = ‖J⁺ν‖² + ‖Nθ̇₀‖² ≥ ‖J⁺ν‖²."""
    J = ARM.task_jacobian(np.array(q))
    qdot, null_part = projected_rates(J, nu, qdot0)
    base = np.linalg.pinv(J) @ np.array(nu)
    assert np.allclose(J @ qdot, J @ base, atol=1e-9)
    assert math.isclose(qdot @ qdot, base @ base + null_part @ null_part, abs_tol=1e-9)
    assert np.linalg.norm(qdot) >= np.linalg.norm(base) - 1e-12


@settings(max_examples=60, deadline=None)
@given(st.tuples(angles, angles, angles), st.tuples(speeds, speeds), st.tuples(*[speeds] * 3))
def test_pseudoinverse_is_the_least_squares_solution(q: Any, nu: Any, other: Any) -> None:
    """No θ̇ has a smaller ‖Jθ̇ − ν‖ than J⁺ν (numpy's lstsq agrees); an equal one is longer."""
    J = ARM.task_jacobian(np.array(q))
    best = best_residual(J, nu)
    x_ls = np.linalg.lstsq(J, np.array(nu), rcond=None)[0]
    assert math.isclose(best, residual(J, x_ls, nu), abs_tol=1e-9)
    assert residual(J, other, nu) >= best - 1e-9


def test_stretched_worked_example() -> None:
    """Stretched along x (lengths 1, 0.8, 0.6), ν = (0.3, 0.1): J = [[0, 0, 0], [2.4, 1.4,
    0.6]], J⁺ν = (2.4, 1.4, 0.6)·0.1/8.08 and the least-squares error is the x part, 0.3."""
    J = ARM.task_jacobian(np.zeros(3))
    assert np.allclose(J, [[0, 0, 0], [2.4, 1.4, 0.6]], atol=1e-12)
    nu = np.array([0.3, 0.1])
    x = np.array([2.4, 1.4, 0.6]) * 0.1 / 8.08
    assert np.allclose(np.linalg.pinv(J) @ nu, x)
    assert math.isclose(best_residual(J, nu), 0.3, rel_tol=1e-9)


def test_null_direction_and_family_norm() -> None:
    """n is a unit vector with J n = 0; ‖J⁺ν + s n‖ equals √(‖J⁺ν‖² + s²) measured."""
    J = ARM.task_jacobian(ARM.neutral())
    n = null_direction(J)
    assert n is not None and math.isclose(np.linalg.norm(n), 1.0) and np.allclose(J @ n, 0)
    base = np.linalg.pinv(J) @ np.array([0.3, 0.1])
    for s in (-0.7, 0.0, 0.5):
        measured = float(np.linalg.norm(base + s * n))
        assert math.isclose(measured, float(family_norm(np.linalg.norm(base), s)))
    assert null_direction(np.eye(2)) is None


# -- the lesson, every control -----------------------------------------------------------


def test_every_control_keeps_the_view_finite() -> None:
    """Every slider extreme, choice, text and button gives a finite view, stretched too."""
    lesson = make("minimum-norm")
    exercise_every_control(lesson)
    lesson.press("stretch")
    exercise_every_control(lesson)
    assert_finite(lesson.view())


CHECK_BUTTON = {"predict_norm": "check_norm", "predict_residual": "check_residual"}


def try_rates(lesson: Any, text: str) -> None:
    """Type joint rates into the try field and press "Try these rates"."""
    lesson.set_control("try", text)
    lesson.press("check_try")


# -- the activity: tries -----------------------------------------------------------------


def test_three_null_space_tries_pass_and_none_is_shorter() -> None:
    """Three projected tries: each reports ‖θ̇‖ ≥ ‖J⁺ν‖ and the same tip velocity; the third
    passes the check. A zero θ̇₀ (θ̇ = J⁺ν itself) does not count."""
    lesson = make("minimum-norm")
    try_rates(lesson, "0, 0, 0")
    assert "0 of 3" in lesson.feedback["tries"]
    for text in ("1, 0, 0", "0.2; -0.4; 0.3", "[-1 2 0.5]"):
        try_rates(lesson, text)
    assert lesson.passed["tries"], lesson.feedback["tries"]
    assert "none shorter than J⁺ν" in lesson.feedback["tries"]
    norms = [t[0] for t in lesson.tries]
    assert all(n >= pinv_norm(lesson) - 1e-12 for n in norms)
    plot = next(p for p in lesson.view().plots if p.name == "tries")
    assert plot.x.size == 4


def test_typed_rates_that_miss_are_called_least_squares() -> None:
    """In "θ̇ itself" mode a θ̇ that misses ν is told its error and J⁺ν's (smaller)."""
    lesson = make("minimum-norm")
    lesson.set_control("try_mode", "θ̇ itself, as typed")
    try_rates(lesson, "0.5, 0.5, 0.5")
    assert "misses ν" in lesson.feedback["tries"] and not lesson.passed["tries"]


@pytest.mark.parametrize("text", ["", "1, 2", "a, b, c", "import os", "1, 2, inf"])
def test_unreadable_tries_are_reported(text: str) -> None:
    """A try that is not three plain numbers is refused with a reason and records nothing."""
    lesson = make("minimum-norm")
    try_rates(lesson, text)
    assert lesson.feedback["tries"].startswith("Could not read") and not lesson.tries


# -- prediction 1: ‖J⁺ν + 0.5 n‖ ----------------------------------------------------------


def predict(lesson: Any, field: str, text: str) -> tuple[bool, str]:
    lesson.set_control(field, text)
    lesson.press(CHECK_BUTTON[field])
    return lesson.passed.get(field, False), lesson.feedback[field]


def test_norm_readouts_are_hidden_until_predicted() -> None:
    """Before both predictions (the shape over s, the norm at s = 0.5) the ‖θ̇‖ readout and
    the family plot are hidden; after, shown."""
    lesson = make("minimum-norm")
    assert readout(lesson, "qdot_norm") is None
    assert not [p for p in lesson.view().plots if p.name == "family"]
    predict(lesson, "predict_norm", "1")
    assert readout(lesson, "qdot_norm") is None  # the shape is not predicted yet
    choose_option(lesson, "shape")
    lesson.set_control("s", S_PREDICT)
    shown = readout(lesson, "qdot_norm")
    assert shown is not None and math.isclose(shown.value, math.hypot(pinv_norm(lesson), 0.5))


@pytest.mark.parametrize(
    "spelling", ["{r}", "{r} rad/s", "sqrt({a}^2 + 0.5^2)", "({a}**2+0.25)**0.5", "{r:.3f}"]
)
def test_right_norm_in_equivalent_spellings(spelling: str) -> None:
    """√(‖J⁺ν‖² + 0.5²) passes written as a number, with a unit, or as arithmetic."""
    lesson = make("minimum-norm")
    a = pinv_norm(lesson)
    ok, msg = predict(lesson, "predict_norm", spelling.format(a=a, r=math.hypot(a, 0.5)))
    assert ok and "orthogonal" in msg, msg


@pytest.mark.parametrize(
    ("wrong", "diagnosis"),
    [
        (lambda a: a + 0.5, "You added the lengths"),
        (lambda a: a, "the joints do move"),
        (lambda a: abs(a - 0.5), "cannot shorten"),
        (lambda a: math.sqrt(a * a + 0.5), "Square s"),
        (lambda a: 3.0, "You gave"),
    ],
)
def test_typical_wrong_norms_are_diagnosed(wrong: Any, diagnosis: str) -> None:
    """Each usual mistake fails with its own explanation and the way to verify."""
    lesson = make("minimum-norm")
    ok, msg = predict(lesson, "predict_norm", repr(wrong(pinv_norm(lesson))))
    assert not ok and diagnosis in msg and "Verify" in msg, msg


def test_norm_tolerance_boundary() -> None:
    """Right within 1 % (inclusive), wrong just outside it."""
    a, s = 0.4, 0.5
    r = math.hypot(a, s)
    assert judge_norm(str(r * 1.0099), a, s).correct and judge_norm(str(r * 0.9901), a, s).correct
    assert (
        not judge_norm(str(r * 1.0101), a, s).correct
        and not judge_norm(str(r * 0.9899), a, s).correct
    )


@pytest.mark.parametrize("text", ["", "abc", "__import__('os')", "1/0", "[1, 2]"])
def test_unreadable_norm_predictions_are_refused(text: str) -> None:
    """Empty, non-numeric, hostile or infinite text fails with a reason, revealing nothing."""
    lesson = make("minimum-norm")
    ok, msg = predict(lesson, "predict_norm", text)
    assert not ok and msg and "orthogonal" not in msg
    assert readout(lesson, "qdot_norm") is None


# -- prediction 2: the least-squares error when stretched --------------------------------


def test_residual_prediction_is_for_the_arm_stretched_at_this_theta1() -> None:
    """At a regular posture the prediction is for the arm stretched at this θ1 (it was
    refused there: a dead end for the no-dead-end guarantee): 0 is the range-of-J mistake,
    |u_minᵀν| with u_min along the arm passes, and 'stretch the arm' then shows it."""
    lesson = make("minimum-norm")
    ok, msg = predict(lesson, "predict_residual", "0")
    assert not ok and "range of J" in msg and "stretch the arm" in msg
    lesson = make("minimum-norm")
    t1 = lesson.q[0]
    lost = abs(math.cos(t1) * lesson.vx + math.sin(t1) * lesson.vy)
    ok, msg = predict(lesson, "predict_residual", f"{lost:.4f}")
    assert ok, msg
    lesson.press("stretch")
    best = readout(lesson, "best_error")
    assert best is not None and math.isclose(best.value, lost, rel_tol=1e-9)


def test_the_same_try_three_times_is_one_try() -> None:
    """minimum-norm's "three tries" passed with the same θ̇₀ typed three times (issue 19):
    a repeated θ̇ counts once, and is told so."""
    lesson = make("minimum-norm")
    for _ in range(3):
        try_rates(lesson, "1, 0, 0")
    assert not lesson.passed["tries"], lesson.feedback["tries"]
    assert "1 of 3 tries" in lesson.feedback["tries"]
    assert "counts once" in lesson.feedback["tries"]
    try_rates(lesson, "0, 1, 0")
    try_rates(lesson, "0, 0, 1")
    assert lesson.passed["tries"], lesson.feedback["tries"]


@pytest.mark.parametrize(
    ("text", "ok", "diagnosis"),
    [
        ("0.3", True, "no joint motion"),
        ("0.3 m/s", True, "no joint motion"),
        ("3/10", True, "no joint motion"),
        ("0", False, "range of J"),
        ("sqrt(0.3^2+0.1^2)", False, "Not all of ν"),
        ("0.1", False, "can still produce"),
        ("0.25", False, "You gave"),
    ],
)
def test_stretched_residual_verdicts(text: str, ok: bool, diagnosis: str) -> None:
    """Stretched along x with ν = (0.3, 0.1): the smallest ‖Jθ̇ − ν‖ is 0.3 (the x part)."""
    lesson = make("minimum-norm")
    lesson.set_control("vx", 0.3)
    lesson.set_control("vy", 0.1)
    lesson.set_joints([0.0, 0.0, 0.0])
    got, msg = predict(lesson, "predict_residual", text)
    assert got is ok and diagnosis in msg, msg
    best = readout(lesson, "best_error")
    assert best is not None and math.isclose(best.value, 0.3, rel_tol=1e-9)


def test_residual_tolerance_boundary() -> None:
    """Right within 1 % of |u_minᵀν| (or 0.002 near zero), wrong outside."""
    assert (
        judge_residual("0.30299", 0.3, 0.1).correct
        and not judge_residual("0.30301", 0.3, 0.1).correct
    )
    assert (
        judge_residual("0.002", 0.0, 0.2).correct and not judge_residual("0.0021", 0.0, 0.2).correct
    )


def test_a_right_norm_typed_after_the_reveal_counts_for_nothing() -> None:
    """Regression: a wrong ‖J⁺ν + 0.5·n‖ reveals the answer; typing it then passes nothing
    (the feedback says it was shown); a new posture is a new round, where it counts."""
    lesson = make("minimum-norm")
    choose_option(lesson, "shape")  # the ‖θ̇‖ readout waits for the shape prediction too
    lesson.set_control("predict_norm", "9")
    lesson.press("check_norm")
    assert lesson.shifted_norm.revealed and readout(lesson, "qdot_norm") is not None
    right = math.hypot(pinv_norm(lesson), S_PREDICT)
    lesson.set_control("predict_norm", f"{right:.5f}")
    lesson.press("check_norm")
    c = next(c for c in lesson.view().checks if c.name == "predict_norm")
    assert not c.passed and c.last is False and "already shown" in c.feedback
    lesson.set_joints(lesson.q + np.array([0.0, 0.3, -0.2]))  # a new round: hidden again
    assert not lesson.shifted_norm.revealed and readout(lesson, "qdot_norm") is None
    lesson.set_control("predict_norm", f"{math.hypot(pinv_norm(lesson), S_PREDICT):.5f}")
    lesson.press("check_norm")
    assert lesson.passed["predict_norm"]


def test_a_right_residual_typed_after_the_reveal_counts_for_nothing() -> None:
    """Regression: stretched, a wrong smallest error reveals it; the right one then passes
    nothing, also after going away and coming back to the same posture and ν."""
    lesson = make("minimum-norm")
    lesson.press("stretch")
    stretched = lesson.q.copy()
    lesson.set_control("predict_residual", "0")
    lesson.press("check_residual")
    assert not lesson.passed["predict_residual"] and lesson.least_error.revealed
    J = lesson.jacobian()
    right = float(np.linalg.norm(J @ np.linalg.pinv(J) @ lesson.nu - lesson.nu))
    lesson.set_joints(stretched + 0.4)
    lesson.set_joints(stretched)  # back to the round already shown
    lesson.set_control("predict_residual", f"{right:.5f}")
    lesson.press("check_residual")
    c = next(c for c in lesson.view().checks if c.name == "predict_residual")
    assert not c.passed and "already shown" in c.feedback
    lesson.set_control("vx", lesson.vx + 0.1)  # another ν: a new round
    J = lesson.jacobian()
    right = float(np.linalg.norm(J @ np.linalg.pinv(J) @ lesson.nu - lesson.nu))
    lesson.set_control("predict_residual", f"{right:.5f}")
    lesson.press("check_residual")
    assert lesson.passed["predict_residual"]
