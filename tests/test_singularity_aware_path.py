"""Lesson ``singularity-aware-path``: the straight path past the base, its joint rates, the
clipped constant-speed run against the time-scaled plan, and the verdicts on the two
predictions."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lesson_checks import assert_finite, choose_option, make

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.singularity_aware_path.path import (
    X_HALF,
    Path,
    allowed_speed,
    clipped_run,
    closest_rate,
    off_path,
    planned_run,
    time_scaled,
)
from jacobian_tutor.lessons.topics.singularity_aware_path.predictions import (
    judge_peak,
    judge_speed,
)

XS = np.linspace(-X_HALF, X_HALF, 481)


def readout(lesson: Any, name: str) -> Any:
    return next((r for r in lesson.view().readouts if r.name == name), None)


def plot(lesson: Any, name: str) -> Any:
    return next((p for p in lesson.view().plots if p.name == name), None)


def check(lesson: Any, name: str) -> Any:
    return next(c for c in lesson.view().checks if c.name == name)


# -- the math ----------------------------------------------------------------------------


def test_worked_example_at_the_base() -> None:
    """l1 = l2 = 1, d = 0.15, v = 0.4, ω_max = 1.5: at x = 0 the path needs θ̇ = (−v/d, 0) =
    (−2.667, 0) rad/s; the fastest allowed speed there is ω_max·d = 0.225 m/s; the arm is
    nearly folded (det J = sin θ2 ≈ 0.150)."""
    path = Path(0.15, 1.0, 1.0)
    rates = 0.4 * path.rates_per_speed(0.0)
    assert np.allclose(rates, [-0.4 / 0.15, 0.0], atol=1e-12)
    assert math.isclose(closest_rate(0.4, 0.15), 2.6666666, rel_tol=1e-6)
    assert math.isclose(float(allowed_speed(path.rates_per_speed(0.0), 1.5)), 0.225)
    q = path.ik(path.point(0.0))  # r = d = 2 cos(θ2/2): sin θ2 = 2·0.075·√(1 − 0.075²)
    det_j = float(planar2.det_jacobian(q, 1.0, 1.0))
    assert math.isclose(det_j, 0.15 * math.sqrt(1 - 0.075**2), rel_tol=1e-12)
    assert math.isclose(det_j, 0.1496, abs_tol=1e-4)


@settings(max_examples=60, deadline=None)
@given(
    st.floats(0.5, 1.5), st.floats(0.5, 1.5), st.floats(0.02, 0.98), st.floats(-1.0, 1.0),
    st.sampled_from([1.0, -1.0]),
)  # fmt: skip
def test_ik_puts_the_hand_on_the_path(l1: float, l2: float, frac: float, x: float, elbow: float):
    """fk(ik(p)) = p for every point of the path inside the workspace, on either branch."""
    lo, hi = abs(l1 - l2), l1 + l2
    d = lo + 0.01 + frac * (hi - lo - 0.02)
    path = Path(d, l1, l2, elbow)
    p = path.point(x * math.sqrt(max(hi**2 - d**2, 0.0)) * 0.99)
    assert np.allclose(planar2.fk(path.ik(p), l1, l2), p, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(
    st.floats(0.5, 1.5), st.floats(0.5, 1.5), st.floats(0.02, 0.98), st.sampled_from([1.0, -1.0])
)
def test_at_the_base_joint_1_turns_at_v_over_d_and_the_elbow_stands(l1, l2, frac, elbow):
    """Where the path passes the base, J⁻¹x̂ = (−1/d, 0) for any links and either branch."""
    lo, hi = abs(l1 - l2), l1 + l2
    d = lo + 0.01 + frac * (min(hi, 2.0) - lo - 0.02)
    assert np.allclose(Path(d, l1, l2, elbow).rates_per_speed(0.0), [-1.0 / d, 0.0], atol=1e-9)


def test_rates_per_speed_are_the_derivative_of_the_path_ik() -> None:
    """J⁻¹x̂ = dθ/dx along the path (central differences of the closed-form IK)."""
    for d, elbow in ((0.15, 1.0), (0.5, -1.0)):
        path = Path(d, 1.0, 1.0, elbow)
        h = 1e-6
        xs = np.linspace(-1.1, 1.1, 23)
        num = (path.ik(path.point(xs + h)) - path.ik(path.point(xs - h))) / (2 * h)
        assert np.allclose(path.rates_per_speed(xs), num, atol=1e-5)


def test_the_needed_rate_grows_like_one_over_d() -> None:
    """The peak |θ̇1| along the path times d stays ≈ v as d → 0: no rate is enough at d = 0."""
    v = 0.4
    peaks = [float(np.abs(Path(d, 1.0, 1.0).rates_per_speed(XS)[:, 0]).max()) * v
             for d in (0.4, 0.2, 0.1, 0.05)]  # fmt: skip
    assert all(b > 1.9 * a for a, b in zip(peaks, peaks[1:], strict=False))
    assert all(abs(p * d - v) < 0.02 * v for p, d in zip(peaks, (0.4, 0.2, 0.1, 0.05), strict=True))


def test_time_scaling_keeps_every_joint_within_the_limit_and_arrives_later() -> None:
    """The plan's speed is min(v, v_max): its joint rates never exceed ω_max, it slows to
    ω_max·d at the base, and it takes longer than 2L/v (exactly 2L/v when never limited)."""
    path, v, limit = Path(0.15, 1.0, 1.0), 0.4, 1.5
    speed, t = time_scaled(path, XS, v, limit)
    assert np.all(speed <= v + 1e-12) and math.isclose(float(speed[240]), limit * 0.15)
    assert np.all(np.diff(t) > 0) and t[-1] > 2 * X_HALF / v
    far_speed, far_t = time_scaled(Path(0.8, 1.0, 1.0), XS, v, limit)
    assert np.allclose(far_speed, v) and math.isclose(far_t[-1], 2 * X_HALF / v)


@settings(max_examples=15, deadline=None)
@given(st.floats(0.05, 0.8), st.floats(0.1, 1.0), st.floats(0.5, 5.0))
def test_the_plan_stays_on_the_path_within_the_limits(d: float, v: float, limit: float) -> None:
    """For any d, v, ω_max the planned run keeps |θ̇ᵢ| ≤ ω_max, stays on the line and ends at
    the path's end; its hand is where its joints put it."""
    run = planned_run(Path(d, 1.0, 1.0), v, limit)
    assert np.abs(run.qdot).max() <= limit * (1 + 1e-9)
    assert off_path(run.tips, d).max() < 1e-9
    assert math.isclose(float(run.tips[-1, 0]), X_HALF, abs_tol=1e-9)
    assert np.allclose(planar2.fk(run.q, 1.0, 1.0), run.tips, atol=1e-9)


def test_constant_speed_with_clipped_joints_falls_behind_and_off_the_line() -> None:
    """Past the base at d = 0.15 (needed 2.67 rad/s, limit 1.5) the clipped run falls more
    than 5 cm behind and 2 cm off the line; its joints never exceed the limit. With the path
    far from the base (d = 0.8) the same run stays within 1 cm."""
    near = clipped_run(Path(0.15, 1.0, 1.0), 0.4, 1.5)
    assert np.abs(near.qdot).max() <= 1.5
    assert np.linalg.norm(near.tips - near.goal, axis=1).max() > 0.05
    assert off_path(near.tips, 0.15).max() > 0.02
    far = clipped_run(Path(0.8, 1.0, 1.0), 0.4, 1.5)
    assert np.linalg.norm(far.tips - far.goal, axis=1).max() < 0.01


# -- the predictions -----------------------------------------------------------------------


@pytest.mark.parametrize("text", ["0.4/0.15", "2.667", "2.6667 rad/s", "8/3"])
def test_peak_right_in_equivalent_spellings(text: str) -> None:
    """v/d = 2.667 rad/s passes however it is written, and the plot appears."""
    lesson = make("singularity-aware-path")
    assert plot(lesson, "rates") is None and readout(lesson, "peak") is None
    lesson.set_control("predict_peak", text)
    lesson.press("check_peak")
    assert check(lesson, "predict_peak").passed, check(lesson, "predict_peak").feedback
    assert plot(lesson, "rates") is not None
    assert math.isclose(readout(lesson, "peak").value, 2.667, rel_tol=2e-3)


@pytest.mark.parametrize(
    ("value", "words"),
    [(0.4 * 0.15, "speed divided by a distance"), (0.15 / 0.4, "is a time"),
     (math.degrees(0.4 / 0.15), "deg/s"), (0.4, "fixed radius"), (0.2, "fixed radius"),
     (0.0, "elbow"), (5.0, "You gave")],
)  # fmt: skip
def test_peak_mistakes_are_diagnosed(value: float, words: str) -> None:
    """v·d, d/v, deg/s, v/l1 and v/(l1 + l2), and 0 are each told what went wrong."""
    verdict = judge_peak(str(value), 0.4, 0.15, 1.0, 1.0)
    ok, msg = verdict.correct, verdict.message
    assert not ok and words in msg, msg


def test_peak_tolerance_boundary() -> None:
    """Within 2 % of v/d passes; 3 % off does not."""
    right = 0.4 / 0.15
    assert judge_peak(str(right * 1.019), 0.4, 0.15, 1.0, 1.0).correct
    assert not judge_peak(str(right * 1.03), 0.4, 0.15, 1.0, 1.0).correct


@pytest.mark.parametrize(
    ("value", "ok", "words"),
    [(0.225, True, "slows the hand"), (1.5 / 0.15, False, "Inverted"), (0.4, False, "slow down"),
     (1.5, False, "rad/s"), (0.4 * 0.15 / 1.5, False, "Solve"), (0.5, False, "You gave")],
)  # fmt: skip
def test_speed_verdicts(value: float, ok: bool, words: str) -> None:
    """ω_max·d is right; ω_max/d, v, ω_max and v·d/ω_max are each diagnosed."""
    verdict = judge_speed(str(value), 0.4, 0.15, 1.5)
    got, msg = verdict.correct, verdict.message
    assert got is ok and words in msg, msg


def test_speed_right_when_no_slowing_is_needed_says_so() -> None:
    """With ω_max·d above v the right answer is still ω_max·d, and the feedback says v is
    already slow enough."""
    verdict = judge_speed("1.2", 0.4, 0.8, 1.5)
    ok, msg = verdict.correct, verdict.message
    assert ok and "already slow enough" in msg


def test_speed_prediction_reveals_the_plan_once_per_round() -> None:
    """The plan's speed plot appears on a readable prediction; a right answer after a wrong
    one in the same round passes nothing; another ω_max is a new round."""
    lesson = make("singularity-aware-path")
    lesson.set_control("predict_speed", "abc")
    lesson.press("check_speed")
    assert "could not read" in check(lesson, "predict_speed").feedback
    assert plot(lesson, "speed") is None
    lesson.set_control("predict_speed", "0.4")
    lesson.press("check_speed")
    assert plot(lesson, "speed") is not None and readout(lesson, "plan") is not None
    lesson.set_control("predict_speed", "1.5*0.15")
    lesson.press("check_speed")
    c = check(lesson, "predict_speed")
    assert not c.passed and "already shown" in c.feedback
    lesson.set_control("limit", 2.0)
    assert plot(lesson, "speed") is None
    lesson.set_control("predict_speed", "2*0.15")
    lesson.press("check_speed")
    assert check(lesson, "predict_speed").passed


# -- the lesson ------------------------------------------------------------------------------


def test_the_arm_follows_the_plan_on_the_path_and_the_ghost_the_clipped_run() -> None:
    """At every shown time the student's arm has its hand on the line (the plan), the ghost
    is the clipped run; the elbow branch follows the sign of θ2 from the joint sliders."""
    lesson = make("singularity-aware-path")
    choose_option(lesson, "ghost")  # the ghost waits for the prediction
    arm = load("planar2")
    assert lesson.robot.link_lengths == (1.0, 1.0) and arm.name == lesson.robot.name
    for pct in (0.0, 30.0, 50.0, 70.0, 100.0):
        lesson.set_control("time", pct)
        view = lesson.view()
        assert_finite(view)
        tip = planar2.fk(lesson.q, 1.0, 1.0)
        assert abs(tip[1] - lesson.d) < 1e-9
        assert [a.name for a in view.arms] == ["robot", "constant_speed"]
    lesson.set_joints([0.0, -1.0])
    assert lesson.elbow == -1.0 and lesson.q[1] < 0
    lesson.reset()
    assert lesson.elbow == 1.0 and lesson.run.t == lesson.base_time() > 0.0
    assert abs(planar2.fk(lesson.q, 1.0, 1.0)[0]) < 0.01  # shown passing the base


def test_play_advances_and_loops() -> None:
    """Play moves the shown time and wraps at the end of the longer run."""
    lesson = make("singularity-aware-path")
    assert not lesson.tick(0.1)
    lesson.set_control("play", True)
    t0 = lesson.run.t
    assert lesson.animating() and lesson.tick(0.5) and math.isclose(lesson.run.t, t0 + 0.5)
    lesson.tick(lesson.duration())
    assert 0.0 <= lesson.run.t < lesson.duration()


def test_the_clipped_readout_and_the_info_when_nothing_is_limited() -> None:
    """The clipped run's error is read out; with the path far from the base the lesson says
    the joints never reach the limit (each once the ghost is predicted for those settings)."""
    lesson = make("singularity-aware-path")
    choose_option(lesson, "ghost")
    assert readout(lesson, "clipped").value > 0.05
    lesson.set_control("d", 0.8)
    assert readout(lesson, "clipped") is None  # another path: another round
    assert not any("never reach" in m.text for m in lesson.view().messages)
    choose_option(lesson, "ghost")
    assert readout(lesson, "clipped").value < 0.01
    assert any("never reach" in m.text for m in lesson.view().messages)


def test_dragging_the_gizmo_moves_the_path_and_the_time() -> None:
    """The gizmo sits on the planned hand; dragging it across the path sets d (the slider's
    range and step), along it the time (the plan's hand nearest the gizmo's x); it pauses
    Play; a malformed pose changes nothing."""
    lesson = make("singularity-aware-path")
    hand = lambda: lesson.robot.fk(lesson.q)[:2, 3]  # noqa: E731
    assert lesson.target()[:2, 3] == pytest.approx(hand(), abs=1e-9)
    assert lesson.target()[:2, 3] == pytest.approx([0.0, 0.15], abs=0.01)  # at the base
    lesson.set_control("play", True)
    T = np.eye(4)
    T[:3, 3] = [0.2, 0.333, 0.0]
    lesson.set_target(T)
    assert lesson.d == 0.33 and not lesson.run.playing
    assert next(c for c in lesson.controls() if c.name == "d").value == 0.33
    assert readout(lesson, "path").value == pytest.approx(0.33)
    assert hand() == pytest.approx([0.2, 0.33], abs=0.01)  # the plan's hand at that x
    assert lesson.target()[:2, 3] == pytest.approx(hand(), abs=1e-9)
    assert 0.0 < lesson.run.percent() < 100.0
    T[:3, 3] = [-5.0, -2.0, 0.0]
    lesson.set_target(T)
    assert lesson.d == 0.05 and lesson.run.percent() == 0.0  # clamped: d and the start
    with pytest.raises(ValueError):
        lesson.set_target(np.full((4, 4), np.nan))
    assert lesson.d == 0.05


def test_the_verify_text_follows_where_the_needed_rate_peaks() -> None:
    """Issue 19: at d = 0.8, v = 0.4 the verify text said the plot of the needed rates
    "peaks … just where the path passes the base" while its peak lies off the base. It now
    says where the peak is (the plot's own); near the base it still peaks at x = 0."""
    lesson = make("singularity-aware-path")
    lesson.set_control("d", 0.8)
    lesson.set_control("speed", 0.4)
    x, peak = lesson.rate_peak()
    assert abs(x) > 0.1 and peak > 0.4 / 0.8 + 1e-3  # the plot's peak is off the base
    lesson.set_control("predict_peak", "0.4/0.8")
    lesson.press("check_peak")
    c = check(lesson, "predict_peak")
    assert c.passed and "just where the path passes the base" not in c.feedback, c.feedback
    assert f"x = {x:+.2f} m" in c.feedback
    (series,) = [s for s in plot(lesson, "rates").series if s.label == "|θ̇1|"]
    assert float(np.max(series.y)) == pytest.approx(peak)
    near = make("singularity-aware-path")  # d = 0.15: the peak is at the base
    assert abs(near.rate_peak()[0]) < 0.02


def test_the_speed_feedback_follows_the_plans_slowest_point() -> None:
    """Issue 19: at d = 0.8, v = 0.4, ω_max = 0.5 the plan's slowest point is 0.382 m/s at
    x ≈ −0.18 m, off the base, and the feedback said the plan "need not slow down". It now
    states the plan's own slowest speed and where it is."""
    lesson = make("singularity-aware-path")
    for name, value in (("d", 0.8), ("speed", 0.4), ("limit", 0.5)):
        lesson.set_control(name, value)
    x, v_dip = lesson.slowest()
    assert abs(x) > 0.1 and v_dip < 0.4 - 0.01  # the plan slows down, off the base
    lesson.set_control("predict_speed", "0.5*0.8")
    lesson.press("check_speed")
    c = check(lesson, "predict_speed")
    assert c.passed and "need not slow down" not in c.feedback, c.feedback
    assert f"x = {x:+.3f} m" in c.feedback and "0.38" in c.feedback, c.feedback


def test_typing_v_is_not_told_v_over_d_is_over_the_limit_when_it_is_not() -> None:
    """Issue 19: the hint "joint 1 would need v/d … over its limit" was shown for v typed
    when v/d = 0.4 < ω_max = 1.5; there it would be false, so it is not given."""
    verdict = judge_speed("0.4", 0.4, 1.0, 1.5)
    assert not verdict.correct and "over its limit" not in verdict.message, verdict.message
    over = judge_speed("0.4", 0.4, 0.15, 1.5)  # v/d = 2.7 > 1.5: the hint holds
    assert not over.correct and "over" in over.message
