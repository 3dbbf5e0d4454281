"""Lesson ``analytic-vs-geometric``: J_a = E⁻¹J_ω is ∂(r, p, y)/∂θ, J_ω is not the Jacobian
of any angles (curl and closed-loop integral), gimbal lock, and the verdicts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from jacobian_check import assert_jacobian_close, numerical_jacobian
from lesson_checks import make

from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.analytic_vs_geometric.angles import (
    analytic_jacobian,
    angular_jacobian,
    curl,
    loop_integral,
    rate_map,
    rpy,
)
from jacobian_tutor.lessons.topics.analytic_vs_geometric.predictions import (
    LOCK_OPTIONS,
    LOOP_OPTIONS,
)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_analytic_jacobian_is_the_derivative_of_roll_pitch_yaw(name: str) -> None:
    """J_a = E⁻¹J_ω equals ∂(r, p, y)/∂θ by central differences at random postures away
    from gimbal lock."""
    robot = load(name)
    rng = np.random.default_rng(8)
    checked = 0
    while checked < 4:
        q = robot.random_configuration(rng)
        if abs(math.cos(rpy(robot, q)[1])) < 0.2 or abs(abs(rpy(robot, q)[0]) - math.pi) < 0.2:
            continue  # near gimbal lock or the ±π wrap of roll
        J_num = numerical_jacobian(lambda x: rpy(robot, x), q)
        assert_jacobian_close(analytic_jacobian(robot, q), J_num, 1e-5)
        checked += 1


def test_rate_map_worked_example() -> None:
    """E(r, p, y) has columns Rz(y)Ry(p)x̂, Rz(y)ŷ, ẑ and det E = cos p (0 at p = 90°)."""
    r, p, y = 0.3, 0.4, 0.5
    E = rate_map([r, p, y])
    expected = [[math.cos(y) * math.cos(p), -math.sin(y), 0.0],
                [math.sin(y) * math.cos(p), math.cos(y), 0.0],
                [-math.sin(p), 0.0, 1.0]]  # fmt: skip
    assert np.allclose(E, expected) and math.isclose(np.linalg.det(E), math.cos(p))
    assert abs(np.linalg.det(rate_map([0.1, math.pi / 2, 0.2]))) < 1e-12


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_curl_of_j_omega_is_omega_a_cross_omega_b_and_of_j_a_zero(name: str) -> None:
    """For joints a < b: ∂ω_b/∂θ_a − ∂ω_a/∂θ_b = ω_a × ω_b (not zero where the axes are not
    parallel), while the analytic Jacobian's curl is zero (it is a gradient)."""
    robot = load(name)
    q = robot.neutral()
    J_w = angular_jacobian(robot, q)
    for a, b in [(0, 1), (1, 4), (0, 5)]:
        c = curl(angular_jacobian, robot, q, a, b)
        assert np.allclose(c, np.cross(J_w[:, a], J_w[:, b]), atol=1e-6)
        assert np.allclose(curl(analytic_jacobian, robot, q, a, b), 0.0, atol=1e-5)
    assert np.linalg.norm(curl(angular_jacobian, robot, q, 0, 1)) > 0.5


@pytest.mark.parametrize("delta", [0.05, 0.1, 0.2])
def test_the_closed_loop_leaves_delta_squared_omega_a_cross_omega_b(delta: float) -> None:
    """Round the square of side δ in (θ1, θ2) on the UR5, ∮ J_ω dθ ≈ δ²(ω_1 × ω_2) (to
    O(δ³)), though θ, and so (r, p, y), are back where they started."""
    robot = load("ur5")
    q = robot.neutral()
    J_w = angular_jacobian(robot, q)
    loop = loop_integral(robot, q, 0, 1, delta)
    guess = delta**2 * np.cross(J_w[:, 0], J_w[:, 1])
    assert np.linalg.norm(loop - guess) <= 0.6 * delta * np.linalg.norm(guess)
    assert np.linalg.norm(loop) > 0.5 * delta**2


def test_a_loop_over_parallel_axes_integrates_to_zero() -> None:
    """Over two parallel joint axes (UR5 joints 2 and 3) the loop integral vanishes: the
    failure comes from rotations about different axes not commuting."""
    robot = load("ur5")
    q = robot.neutral()
    assert np.allclose(loop_integral(robot, q, 1, 2, 0.2), 0.0, atol=1e-12)


# -- the lesson ---------------------------------------------------------------------------


def test_loop_readouts_appear_once_predicted() -> None:
    """The loop integral is hidden until a prediction is checked, then shown with the curl."""
    lesson = make("analytic-vs-geometric")
    names = lambda: {r.name for r in lesson.view().readouts}  # noqa: E731
    assert "loop" not in names()
    lesson.set_control("predict_loop", LOOP_OPTIONS[1])
    lesson.press("check_loop")
    assert {"loop", "guess", "curl_w", "curl_a"} <= names()


def test_same_joint_twice_warns_and_shows_no_loop() -> None:
    """a = b is no loop: a warning, no loop readouts."""
    lesson = make("analytic-vs-geometric")
    lesson.set_control("joint_b", 1.0)
    lesson.set_control("predict_loop", LOOP_OPTIONS[2])
    lesson.press("check_loop")
    assert "two different joints" in lesson.view().messages[0].text
    assert "loop" not in {r.name for r in lesson.view().readouts}


@pytest.mark.parametrize(
    ("field", "button", "option", "ok", "diagnosis"),
    [
        ("predict_loop", "check_loop", LOOP_OPTIONS[0], False, "Pick"),
        ("predict_loop", "check_loop", LOOP_OPTIONS[1], False, "is not: about δ²"),
        ("predict_loop", "check_loop", LOOP_OPTIONS[2], True, "do not commute"),
        ("predict_loop", "check_loop", LOOP_OPTIONS[3], False, "No angles at all"),
        ("predict_lock", "check_lock", LOCK_OPTIONS[1], True, "gimbal lock"),
        ("predict_lock", "check_lock", LOCK_OPTIONS[2], False, "fails also where E does"),
        ("predict_lock", "check_lock", LOCK_OPTIONS[3], False, "not orthogonal"),
    ],
)
def test_prediction_verdicts(
    field: str, button: str, option: str, ok: bool, diagnosis: str
) -> None:
    """The right option passes; each other is told why not."""
    lesson = make("analytic-vs-geometric")
    lesson.set_control(field, option)
    lesson.press(button)
    assert lesson.passed[field] is ok and diagnosis in lesson.feedback[field]


def test_nothing_states_the_answers_before_the_predictions() -> None:
    """Issue 19: the text stated "not zero but about δ²·(ω_a × ω_b)" and "det E = cos p",
    and the det E readout was labelled cos(pitch), before either prediction. Now the text
    asks; the loop's readouts wait for the loop prediction and det E for the lock's."""
    lesson = make("analytic-vs-geometric")
    text = type(lesson).text
    assert "δ²" not in text and "cos p" not in text and "**not** zero" not in text
    assert "ω_a × ω_b for J_ω" not in text

    def names() -> set[str]:
        return {r.name for r in lesson.view().readouts}

    assert not names() & {"det_e", "loop", "guess", "curl_w", "curl_a"}
    assert not any("cos" in r.label for r in lesson.view().readouts)
    lesson.set_control("predict_lock", LOCK_OPTIONS[2])
    lesson.press("check_lock")
    assert "det_e" in names() and "loop" not in names()
    lesson.set_control("predict_loop", LOOP_OPTIONS[1])
    lesson.press("check_loop")
    assert {"loop", "guess", "curl_w"} <= names()
