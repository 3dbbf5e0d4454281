"""Lesson ``trajectory-tracking``: the planar pose Jacobian, the circle, the lag of feedback
alone against rω/√(k_p² + ω²), feedforward's near-zero error, Kp as a matrix, and the
verdicts on the two predictions."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from jacobian_check import assert_jacobian_close, numerical_jacobian
from lesson_checks import answer, make, planar_target

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import fmt
from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.trajectory_tracking.predictions import (
    FEEDFORWARD_OPTIONS,
    judge_lag,
)
from jacobian_tutor.lessons.topics.trajectory_tracking.tracking import (
    Circle,
    error,
    pose,
    pose_jacobian,
    run,
    solve_start,
    steady_lag,
    wrap,
)

ARM = load("planar3")


def circle(period: float = 4.0, radius: float = 0.3) -> Circle:
    return Circle((0.2, 1.2), radius, 2 * math.pi / period, float(pose(ARM, ARM.neutral())[2]))


def settle(errs: np.ndarray) -> np.ndarray:
    return errs[-len(errs) // 4 :]


# -- the math ----------------------------------------------------------------------------


def test_pose_jacobian_matches_finite_differences() -> None:
    """∂(x, y, φ)/∂θ of the planar arm equals pinocchio's (vx, vy, ωz) rows."""
    rng = np.random.default_rng(2)
    for _ in range(5):
        q = ARM.random_configuration(rng)
        J_num = numerical_jacobian(lambda x: pose(ARM, x), q, lambda a, b: wrap(b - a))
        assert_jacobian_close(pose_jacobian(ARM, q), J_num)


def test_circle_velocity_is_the_derivative_of_its_pose() -> None:
    """ν_d(t) = dT_d/dt by central differences; T_d(0) = (cx + r, cy, φ0)."""
    c = circle()
    for t in (0.0, 0.7, 2.3):
        fd = (c.pose(t + 1e-6) - c.pose(t - 1e-6)) / 2e-6
        assert np.allclose(c.velocity(t), fd, atol=1e-6)
    assert np.allclose(c.pose(0.0), [0.5, 1.2, c.phi0])


def test_the_start_is_solved_onto_the_circle() -> None:
    """From the home posture the start posture puts the hand on T_d(0) to 1e-8."""
    c = circle()
    q0 = solve_start(ARM, c.pose(0.0), ARM.neutral())
    assert np.linalg.norm(error(ARM, q0, c.pose(0.0))) < 1e-8


@pytest.mark.parametrize(("kp", "period"), [(5.0, 4.0), (2.0, 4.0), (10.0, 3.0), (5.0, 8.0)])
def test_feedback_alone_lags_by_r_omega_over_sqrt_kp2_omega2(kp: float, period: float) -> None:
    """Feedback only: the settled position error is rω/√(k_p² + ω²) (within 3 %);
    feedforward + feedback: below a tenth of it."""
    c = circle(period)
    q0 = solve_start(ARM, c.pose(0.0), ARM.neutral())
    lag = steady_lag(c.radius, c.omega, kp)
    _, _, fb = run(ARM, c, q0, (kp, kp, kp), False, period, 0.02)
    _, _, ff = run(ARM, c, q0, (kp, kp, kp), True, period, 0.02)
    measured = np.linalg.norm(settle(fb)[:, :2], axis=1).mean()
    assert math.isclose(measured, lag, rel_tol=0.03), (measured, lag)
    assert np.linalg.norm(settle(ff)[:, :2], axis=1).max() < 0.1 * lag


def test_kp_is_a_matrix_position_and_orientation_decoupled() -> None:
    """Changing k_φ leaves the position lag alone and sets the orientation lag's amplitude to
    about Aω/√(k_φ² + ω²) (the swing's amplitude A = 30°), over a settled lap."""
    c = circle()
    q0 = solve_start(ARM, c.pose(0.0), ARM.neutral())
    lags = {}
    for k_phi in (2.0, 10.0):
        _, _, e = run(ARM, c, q0, (5.0, 5.0, k_phi), False, 12.0, 0.02)  # three laps
        e = e[-len(e) // 3 :]  # the last lap, settled
        lags[k_phi] = (np.linalg.norm(e[:, :2], axis=1).mean(), np.abs(e[:, 2]).max())
        expected = c.swing * c.omega / math.hypot(k_phi, c.omega)
        assert math.isclose(lags[k_phi][1], expected, rel_tol=0.1)
    assert math.isclose(lags[2.0][0], lags[10.0][0], rel_tol=0.01)


def test_steady_lag_worked_example() -> None:
    """r = 0.3 m, ω = 4 rad/s, k_p = 3 1/s: 0.3·4/5 = 0.24 m."""
    assert math.isclose(steady_lag(0.3, 4.0, 3.0), 0.24)


# -- the lesson ---------------------------------------------------------------------------


def test_play_advances_the_lap_and_the_arm_follows_the_run() -> None:
    """Play moves the shown time (looping) and the student's arm is the feedforward run's
    posture then; the ghost is the feedback-only one."""
    lesson = make("trajectory-tracking")
    lesson.set_control("play", True)
    for _ in range(9):
        lesson.tick(0.5)
    assert math.isclose(lesson.lap.t, 0.5, abs_tol=1e-9)
    view = lesson.view()
    ff, fb = lesson.runs()[True][1], lesson.runs()[False][1]
    assert np.allclose(view.q, ff[25]) and np.allclose(
        next(a.q for a in view.arms if a.name == "feedback_only"), fb[25]
    )


def test_dragging_the_centre_moves_the_circle_and_far_is_refused() -> None:
    """The gizmo moves the circle's centre; 50 m away raises InputError and changes nothing."""
    lesson = make("trajectory-tracking")
    lesson.set_target(planar_target(0.1, 1.0))
    assert np.allclose(lesson.center, [0.1, 1.0])
    ring = next(o for o in lesson.view().overlays if o.name == "desired").points
    assert np.allclose(ring.mean(axis=0)[:2], [0.1, 1.0], atol=0.01)
    with pytest.raises(InputError):
        lesson.set_target(planar_target(50.0, 0.0))
    assert np.allclose(lesson.center, [0.1, 1.0])


def test_unreachable_circle_warns() -> None:
    """A circle whose start the arm cannot reach is said so, and the view stays finite."""
    lesson = make("trajectory-tracking")
    lesson.set_target(planar_target(4.0, 0.0))
    assert "out of reach" in lesson.view().messages[0].text


# -- prediction 1: the lag ----------------------------------------------------------------


@pytest.mark.parametrize(
    "text", ["0.0899", "0.09 m", "0.3*2*pi/4/sqrt(25 + (2*pi/4)^2)", "0.3*(2*pi/4)/5"]
)
def test_right_lag_in_equivalent_spellings(text: str) -> None:
    """The exact lag and the first-order rω/k_p (4.8 % off here) both pass, in any spelling."""
    ok, msg = answer(make("trajectory-tracking"), "lag", text)
    assert ok and "Verify" in msg, msg


@pytest.mark.parametrize(
    ("text", "diagnosis"),
    [
        ("0", "needs an error"),
        ("0.471", "the speed"),
        ("0.3", "the radius"),
        ("0.3*(2*pi/4)/25", "k_p once"),
        ("0.2", "You gave"),
    ],
)
def test_typical_wrong_lags_are_diagnosed(text: str, diagnosis: str) -> None:
    """Each usual mistake fails with its own explanation, then the lag is shown."""
    lesson = make("trajectory-tracking")
    ok, msg = answer(lesson, "lag", text)
    assert not ok and diagnosis in msg and "Verify" in msg, msg
    assert any(r.name == "lag" for r in lesson.view().readouts)


def test_lag_tolerance_boundary() -> None:
    """Right within 6 %, wrong just outside."""
    right = 0.3 * 4.0 / 5.0  # r = 0.3, ω = 4, k_p = 3
    assert judge_lag(str(right * 1.0599), 0.3, 4.0, 3.0, right).correct
    assert not judge_lag(str(right * 1.0601), 0.3, 4.0, 3.0, right).correct


def test_the_shown_lag_cannot_be_copied() -> None:
    """After a readable prediction the same r, period and k_p cannot be predicted again; a
    new k_p opens a new round (and hides the lag again)."""
    lesson = make("trajectory-tracking")
    answer(lesson, "lag", "0.5")
    ok, msg = answer(lesson, "lag", "0.0899")
    assert not ok and "already shown" in msg
    lesson.set_control("kp", 10.0)
    assert not any(r.name == "lag" for r in lesson.view().readouts)
    assert answer(lesson, "lag", repr(steady_lag(0.3, 2 * math.pi / 4, 10.0)))[0]


@pytest.mark.parametrize("text", ["", "lag", "__import__('os')", "1/0"])
def test_unreadable_lags_are_refused(text: str) -> None:
    """Unreadable text fails with a reason and reveals nothing."""
    lesson = make("trajectory-tracking")
    ok, msg = answer(lesson, "lag", text)
    assert not ok and msg and not any(r.name == "lag" for r in lesson.view().readouts)


# -- prediction 2: feedforward ------------------------------------------------------------


@pytest.mark.parametrize(
    ("option", "ok", "diagnosis"),
    [
        (FEEDFORWARD_OPTIONS[0], False, "Pick"),
        (FEEDFORWARD_OPTIONS[1], True, "e^(−Kp t)"),
        (FEEDFORWARD_OPTIONS[2], False, "not to half"),
        (FEEDFORWARD_OPTIONS[3], False, "without one"),
        (FEEDFORWARD_OPTIONS[4], False, "The two terms add"),
    ],
)
def test_feedforward_verdicts(option: str, ok: bool, diagnosis: str) -> None:
    """With feedforward the lag goes to zero; each other option is told why not."""
    passed, feedback = answer(make("trajectory-tracking"), "ff", option)
    assert passed is ok and diagnosis in feedback


def test_the_lag_in_cm_is_named_and_the_errors_wait_for_both_predictions() -> None:
    """Issue 19: the lag typed in cm got a concept hint ("How large must e be…"); it is now
    told it is in cm and not counted. The errors now and their curves (they settle at the
    lag, and show what feedforward does) are left out until both predictions are committed."""
    from jacobian_tutor.lessons.topics.trajectory_tracking.predictions import FEEDFORWARD_OPTIONS

    lesson = make("trajectory-tracking")
    plots = {"err_fb", "err_ff", "position_error", "orientation_error"}

    def shown() -> set[str]:
        view = lesson.view()
        return {r.name for r in view.readouts} | {p.name for p in view.plots}

    assert not plots & shown()
    lesson.set_control("predict_lag", repr(100 * lesson._lag()))
    lesson.press("check_lag")
    c = next(c for c in lesson.view().checks if c.name == "predict_lag")
    assert "That is in cm; the field asks m" in c.feedback and not lesson.lag.revealed
    lesson.set_control("predict_lag", repr(lesson._lag()))
    lesson.press("check_lag")
    assert lesson.lag.revealed and "lag" in shown() and not plots & shown()
    lesson.set_control("predict_ff", FEEDFORWARD_OPTIONS[1])
    lesson.press("check_ff")
    assert plots <= shown()


@pytest.mark.parametrize(("kp", "period"), [(1.0, 2.0), (0.5, 2.0), (0.5, 8.0), (5.0, 4.0)])
def test_the_verify_figure_is_the_settled_lag_its_own_run_shows(kp: float, period: float) -> None:
    """Issue 19: at k_p = 1, 2 s period one lap had not settled (the red curve ended near
    0.256 m) while the verify text called that the settled lag, next to the formula's
    0.286 m. The run now lasts until feedback alone has settled (two laps more read the
    same to 1 %); the figure the verify text states is the mean
    of the plotted red curve there; and where it differs from rω/√(k_p² + ω²) by more than
    1 % the text says so and why (the time step), and it never differs by more than 6 %."""
    lesson = make("trajectory-tracking")
    lesson.set_control("kp", kp)
    lesson.set_control("period", period)
    lag = lesson._lag()
    ok, msg = answer(lesson, "lag", repr(lag))
    assert ok, msg
    stated = float(re.search(r"settles at ([0-9.]+) m", msg).group(1))
    plot = next(p for p in lesson.error_plots() if p.name == "position_error")
    red = np.asarray(next(s for s in plot.series if s.label == "fb only").y)
    t = np.asarray(plot.x)
    window = red[t >= t[-1] - period / 4 - 1e-9]
    settled = lesson.settled_lag()
    assert fmt(float(window.mean())) == fmt(stated) == fmt(settled), (window.mean(), stated)
    c = lesson.circle()  # two laps more read the same: settled
    q0 = solve_start(lesson.robot, c.pose(0.0), lesson.q_seed)
    longer = 2 * period + float(t[-1])
    t2, _, e2 = run(lesson.robot, c, q0, (kp, kp, lesson.k_phi), False, longer, 0.02)
    later = np.linalg.norm(e2[t2 >= t2[-1] - period / 4 - 1e-9, :2], axis=1).mean()
    assert math.isclose(later, settled, rel_tol=0.01), (later, settled)
    gap = abs(settled - lag) / lag
    assert gap < 0.06, (settled, lag)
    assert (gap > 0.01) == ("off the formula: it advances in steps of Δt = 0.02 s" in msg), msg
