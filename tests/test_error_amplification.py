"""Lesson ``error-amplification``: the bound ‖δθ̇‖/‖θ̇‖ ≤ κ‖δν‖/‖ν‖, the sweep against κ,
and the verdicts on the two predictions."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from jacobian_check import assert_jacobian_close, numerical_jacobian
from lesson_checks import answer, assert_finite, exercise_every_control, make, readout

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.error_amplification.amplification import (
    noise_samples,
    relative_errors,
    sweep,
    worst_case,
)
from jacobian_tutor.lessons.topics.error_amplification.lesson import DIRECTIONS
from jacobian_tutor.lessons.topics.error_amplification.predictions import (
    DIRECTION_CHOICE,
    DIRECTION_OPTIONS,
    judge_error,
)

ARM = load("planar2")
elbow = st.floats(math.radians(3), math.radians(177), allow_nan=False)
unit = st.floats(-1.0, 1.0, allow_nan=False)


def kappa(lesson: Any) -> float:
    return float(lesson.current_analysis().condition_number)


# -- the math ----------------------------------------------------------------------------


def test_closed_form_jacobian_matches_pinocchio_and_finite_differences() -> None:
    """The sweep's closed-form J equals the robot's (pinocchio) J and ∂p/∂θ by differences."""
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = ARM.random_configuration(rng)
        J = planar2.jacobian(q, 1.0, 0.8)
        assert np.allclose(J, ARM.task_jacobian(q), atol=1e-12)
        assert_jacobian_close(J, numerical_jacobian(lambda x: ARM.task_point(x)[:2], q))


def test_worked_example_diag() -> None:
    """J = diag(2, 0.5) (κ = 4), ν = (1, 0), δν = (0, 0.01): θ̇ = (0.5, 0), δθ̇ = (0, 0.02),
    a 4 % error from a 1 % one."""
    J = np.diag([2.0, 0.5])
    rel = relative_errors(J, [1.0, 0.0], [[0.0, 0.01]])
    assert math.isclose(float(rel[0]), 0.04)
    nu, dnu, ratio = worst_case(J, 0.01)
    assert np.allclose(np.abs(nu), [1, 0]) and np.allclose(np.abs(dnu), [0, 0.01])
    assert math.isclose(ratio, 4.0)


@settings(max_examples=80, deadline=None)
@given(elbow, st.tuples(unit, unit), st.tuples(unit, unit))
def test_relative_error_is_at_most_kappa_times_the_noise(t2: float, nu: Any, d: Any) -> None:
    """For any ν and δν: ‖J⁻¹δν‖/‖J⁻¹ν‖ ≤ κ·‖δν‖/‖ν‖, with equality in the worst case."""
    nu, d = np.array(nu), np.array(d)
    if np.linalg.norm(nu) < 1e-3 or np.linalg.norm(d) < 1e-3:
        return
    J = planar2.jacobian(np.array([0.2, t2]), 1.0, 0.8)
    k = analyze(J).condition_number
    rel = float(relative_errors(J, nu, d[None, :])[0])
    assert rel <= k * np.linalg.norm(d) / np.linalg.norm(nu) * (1 + 1e-9)
    assert math.isclose(worst_case(J, 0.01)[2], k, rel_tol=1e-9)


def test_noise_samples_have_the_asked_size() -> None:
    """Each δν has size ε‖ν‖; the same seed gives the same draw, another seed another."""
    d = noise_samples([0.3, 0.4], 0.02, 50, seed=1)
    assert d.shape == (50, 2) and np.allclose(np.linalg.norm(d, axis=1), 0.01)
    assert np.array_equal(d, noise_samples([0.3, 0.4], 0.02, 50, seed=1))
    assert not np.allclose(d, noise_samples([0.3, 0.4], 0.02, 50, seed=2))


def test_sweep_reaches_the_bound_along_u_max_and_stays_at_epsilon_along_u_min() -> None:
    """Over the elbow sweep, ν ∥ u_max: the worst draw is ≤ κ·ε and within 10 % of it;
    ν ∥ u_min: the relative error never exceeds ε (θ̇ is large there too)."""
    unit_noise = noise_samples([1.0, 0.0], 1.0, 120, seed=0)
    k, worst, median = sweep((1.0, 0.8), "u_max", 0.01, unit_noise)
    assert np.all(np.diff(k) >= 0) and k[0] >= 1 and k[-1] > 20
    assert np.all(worst <= 100 * 0.01 * k * (1 + 1e-9)) and np.all(worst >= 0.9 * k)
    assert np.all(median <= worst)
    _, worst_min, _ = sweep((1.0, 0.8), "u_min", 0.01, unit_noise)
    assert np.all(worst_min <= 1.0 + 1e-9)


# -- the lesson, every control -----------------------------------------------------------


def test_every_control_keeps_the_view_finite_even_when_singular() -> None:
    """Every control and button, at home and stretched (κ = ∞), gives a finite view."""
    lesson = make("error-amplification")
    exercise_every_control(lesson)
    lesson.set_joints([0.4, 0.0])
    exercise_every_control(lesson)
    assert_finite(lesson.view())
    lesson.set_joints([0.4, 0.0])  # New round (issue 19) bends the elbow to another posture
    assert_finite(lesson.view())
    assert "Singular" in lesson.view().messages[0].text


def test_measurements_are_hidden_until_a_prediction() -> None:
    """Before a prediction: no measured error and no plot; after: both, the exact worst case
    equal to κ·ε and the worst draw below it."""
    lesson = make("error-amplification")
    assert readout(lesson, "exact") is None and not lesson.view().plots[1:]
    lesson.set_control("predict_error", "1")
    lesson.press("check_error")
    exact, worst = readout(lesson, "exact"), readout(lesson, "worst")
    assert math.isclose(exact.value, kappa(lesson) * 1.0, rel_tol=1e-9)
    assert worst.value <= exact.value * (1 + 1e-9)
    assert [p.name for p in lesson.view().plots] == ["sigma", "error_vs_kappa"]


def test_resample_draws_new_noise() -> None:
    """ "new noisy commands" changes the draw, not the bound."""
    lesson = make("error-amplification")
    before = lesson.noise()
    lesson.press("resample")
    assert not np.allclose(before, lesson.noise())


# -- prediction 1: κ·ε -------------------------------------------------------------------


@pytest.mark.parametrize("spelling", ["{k}", "{k} %", "{k}*1", "{smax}/{smin}", "{k:.3f}%"])
def test_right_error_in_equivalent_spellings(spelling: str) -> None:
    """κ·ε (ε = 1 %) passes as a number, with %, as a product or as σmax/σmin."""
    lesson = make("error-amplification")
    s = lesson.current_analysis().singular_values
    text = spelling.format(k=kappa(lesson), smax=s[0], smin=s[-1])
    lesson.set_control("predict_error", text)
    lesson.press("check_error")
    assert lesson.passed["predict_error"], lesson.feedback["predict_error"]


@pytest.mark.parametrize(
    ("wrong", "diagnosis"),
    [
        (lambda k, s0, s1: 1.0, "the noise itself"),
        (lambda k, s0, s1: 1.0 / k, "Inverted"),
        (lambda k, s0, s1: 1.0 / s1, "absolute error"),
        (lambda k, s0, s1: k * k, "normal equations"),
        (lambda k, s0, s1: 50.0, "You gave"),
    ],
)
def test_typical_wrong_errors_are_diagnosed(wrong: Any, diagnosis: str) -> None:
    """Each usual mistake fails with its own explanation and the way to verify."""
    lesson = make("error-amplification")
    s = lesson.current_analysis().singular_values
    lesson.set_control("predict_error", str(float(wrong(kappa(lesson), s[0], s[-1]))))
    lesson.press("check_error")
    msg = lesson.feedback["predict_error"]
    assert not lesson.passed["predict_error"] and diagnosis in msg and "Verify" in msg, msg


def test_error_tolerance_boundary_and_noise_level() -> None:
    """Right within 2 % of κ·ε for the slider's ε (here 5 %), wrong just outside."""
    assert judge_error(str(4 * 5 * 1.0199), 5.0, 2.0, 0.5).correct
    assert not judge_error(str(4 * 5 * 1.0201), 5.0, 2.0, 0.5).correct
    lesson = make("error-amplification")
    lesson.set_control("noise", 5.0)
    lesson.set_control("predict_error", repr(5 * kappa(lesson)))
    lesson.press("check_error")
    assert lesson.passed["predict_error"]


@pytest.mark.parametrize("text", ["", "x", "open('f')", "1/0", "1e999"])
def test_unreadable_error_predictions_are_refused(text: str) -> None:
    """Unreadable text fails with a reason and reveals nothing."""
    lesson = make("error-amplification")
    lesson.set_control("predict_error", text)
    lesson.press("check_error")
    assert not lesson.passed["predict_error"] and lesson.feedback["predict_error"]
    assert readout(lesson, "exact") is None


def test_error_prediction_at_a_singularity_is_refused() -> None:
    """Stretched (κ = ∞) the tutor asks to bend the elbow instead of judging."""
    lesson = make("error-amplification")
    lesson.set_joints([0.0, 0.0])
    lesson.set_control("predict_error", "inf")
    lesson.press("check_error")
    assert "bend" in lesson.feedback["predict_error"] and not lesson.passed["predict_error"]


# -- prediction 2: the harmful direction --------------------------------------------------


@pytest.mark.parametrize(
    ("option", "ok", "diagnosis"),
    [
        (DIRECTION_OPTIONS[0], False, "Pick"),
        ("along u_min", True, "divides each part"),
        ("along u_max", False, "largest σ"),
        ("along ν", False, "does not depend on ν"),
        ("every direction the same", False, "κ = 1"),
    ],
)
def test_direction_verdicts(option: str, ok: bool, diagnosis: str) -> None:
    """u_min is the harmful direction; each other option is told why not."""
    assert (
        DIRECTION_CHOICE.diagnose(option)[0] is ok
        and diagnosis in DIRECTION_CHOICE.diagnose(option)[1]
    )
    passed, feedback = answer(make("error-amplification"), "direction", option)
    assert passed is ok


def test_the_cloud_is_longest_along_v_min() -> None:
    """The drawn joint-rate errors spread along v_min: their largest one is parallel to it."""
    lesson = make("error-amplification")
    lesson.set_control("direction", DIRECTIONS[0])
    pts = next(o for o in lesson.view().overlays if o.name == "joint_errors").points
    d = pts - lesson.joint_center
    far = d[np.argmax(np.linalg.norm(d, axis=1))][:2]
    v_min = lesson.current_analysis().Vt[-1]
    assert abs(far @ v_min) / np.linalg.norm(far) > 0.99


def test_a_right_error_typed_after_the_reveal_counts_for_nothing() -> None:
    """Regression: a wrong κ·ε reveals the worst case; typing it then passes nothing (the
    feedback says it was shown); another ε is a new round, where it counts."""
    lesson = make("error-amplification")
    lesson.set_control("predict_error", "1")  # ε itself: wrong
    lesson.press("check_error")
    assert readout(lesson, "exact") is not None
    lesson.set_control("predict_error", f"{kappa(lesson):.6f}")  # κ·ε with ε = 1 %
    lesson.press("check_error")
    c = next(c for c in lesson.view().checks if c.name == "predict_error")
    assert not c.passed and c.last is False and "already shown" in c.feedback
    lesson.set_control("noise", 2.0)
    assert readout(lesson, "exact") is None  # hidden again for the new ε
    lesson.set_control("predict_error", f"2*{kappa(lesson):.6f}")
    lesson.press("check_error")
    assert lesson.passed["predict_error"]


def test_a_right_direction_chosen_after_a_wrong_one_counts_for_nothing() -> None:
    """Regression: the harmful direction is one prediction: after a wrong choice (whose
    feedback explains u_min) choosing u_min passes nothing; the choice does not reveal κ·ε."""
    lesson = make("error-amplification")
    lesson.set_control("predict_direction", "(choose one)")
    lesson.press("check_direction")  # no choice: nothing committed
    assert not lesson.harmful_direction.revealed
    lesson.set_control("predict_direction", "along u_max")
    lesson.press("check_direction")
    lesson.set_control("predict_direction", "along u_min")
    lesson.press("check_direction")
    c = next(c for c in lesson.view().checks if c.name == "predict_direction")
    assert not c.passed and "This round is over. The right answer: along u_min." in c.feedback
    assert readout(lesson, "exact") is None and not lesson.view().plots[1:]


def test_the_worst_error_follows_nus_direction() -> None:
    """Issue 19: the judge ignored the lesson's own ν-direction control (κ·ε was "right"
    with ν along u_min, where the worst relative error is ε). Now the question names ν's
    direction, its answer and the 'worst case' readout follow it, and κ·ε along u_min is
    told it is the u_max case."""
    lesson = make("error-amplification")
    lesson.set_control("direction", DIRECTIONS[1])
    labels = {c.name: c.label for c in lesson.controls()}
    assert "ν along u_min" in labels["predict_error"]
    eps, k = lesson.noise_percent, kappa(lesson)
    ok, msg = answer(lesson, "error", f"{k * eps:.4g}")
    assert not ok and "worst case with ν along u_max" in msg, msg
    assert math.isclose(readout(lesson, "exact").value, eps, rel_tol=1e-6)
    lesson.press("new_error")
    lesson.set_control("direction", DIRECTIONS[1])
    ok, msg = answer(lesson, "error", f"{lesson.noise_percent:.4g}")
    assert ok, msg
    lesson.set_control("direction", DIRECTIONS[0])  # a new round: κ·ε again
    ok, msg = answer(lesson, "error", f"{kappa(lesson) * lesson.noise_percent:.4g}")
    assert ok, msg
