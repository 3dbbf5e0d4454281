"""Headless tests of lessons 1–4 (jacobian-2dof, singularity-lock, velocity-control,
nullspace), driven the way the browser drives them: declared controls in, a plain-data view
out."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from lesson_checks import choose_option, make, predict_near

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.control import inverse_rates
from jacobian_tutor.lessons.errors import InputError, SingularJacobianError
from jacobian_tutor.lessons.expr import parse_vector
from jacobian_tutor.lessons.framework import Lesson
from jacobian_tutor.lessons.topics.nullspace.lesson import OBJECTIVES
from jacobian_tutor.lessons.topics.nullspace.predictions import WHY
from jacobian_tutor.lessons.topics.singularity_lock.heatmap import det_heat_map
from jacobian_tutor.lessons.topics.singularity_lock.lesson import DIRECTIONS, RATE_LIMIT, SIGMA_STOP
from jacobian_tutor.lessons.topics.velocity_control.dls_trial import TRIAL_LIMIT, dls_trial
from jacobian_tutor.lessons.topics.velocity_control.lesson import FREEZE_SIGMA

RIGHT_J = {
    "j11": "-l1*sin(θ1) - l2*sin(θ1+θ2)",
    "j12": "-l2*sin(θ1+θ2)",
    "j21": "l1*cos(θ1) + l2*cos(θ1+θ2)",
    "j22": "l2*cos(θ1+θ2)",
}


def find(items: tuple[Any, ...], name: str) -> Any:
    return next(x for x in items if x.name == name)


def passed(lesson: Lesson, name: str) -> bool:
    return find(lesson.view().checks, name).passed


def feedback(lesson: Lesson, name: str) -> str:
    return str(find(lesson.view().checks, name).feedback)


def run(lesson: Lesson, seconds: float, dt: float = 1 / 30) -> None:
    for _ in range(round(seconds / dt)):
        lesson.tick(dt)


def planar_target(x: float, y: float) -> np.ndarray:
    T = np.eye(4)
    T[:2, 3] = x, y
    return T


# The generic properties (every control, NaN walk, bad input changes nothing) run over
# every catalog lesson × robot in tests/test_lesson_properties.py.


# -- 1. jacobian-2dof --------------------------------------------------------------------


def type_answer(lesson: Lesson, answer: dict[str, str]) -> None:
    for name, text in answer.items():
        lesson.set_control(name, text)
    lesson.press("check")


def test_right_jacobian_passes_and_drives_the_prediction() -> None:
    """The right J (any spelling) passes with four 'right' verdicts, and J·θ̇ then uses it."""
    lesson = make("jacobian-2dof")
    choose_option(lesson, "column")  # the column arrows wait for it
    type_answer(lesson, {**RIGHT_J, "j11": "-(l1*sin(t1) + l2*sin(t1 + t2))"})
    view = lesson.view()
    assert find(view.checks, "jacobian").passed
    assert feedback(lesson, "jacobian").count(" is right") == 4  # a verdict per entry
    assert "your J" in find(view.readouts, "J").label
    J = planar2.jacobian(lesson.q, 1.0, 0.8)
    assert np.allclose(find(view.overlays, "col1").vector[:2], J[:, 0])


@pytest.mark.parametrize(
    ("field", "wrong"),
    [("j11", "l1*sin(t1) + l2*sin(t1+t2)"), ("j12", "-l1*sin(t1+t2)"),
     ("j21", "l2*cos(t1+t2)"), ("j22", "l2*cos(t2)")],
)  # fmt: skip
def test_wrong_entry_fails_with_a_counterexample(field: str, wrong: str) -> None:
    """One wrong entry fails, is the entry marked wrong, and the feedback gives a counterexample."""
    lesson = make("jacobian-2dof")
    type_answer(lesson, {**RIGHT_J, field: wrong})
    view = lesson.view()
    assert not find(view.checks, "jacobian").passed
    label = f"J[{field[1]},{field[2]}]"
    assert f"✗ {label}" in feedback(lesson, "jacobian")
    assert feedback(lesson, "jacobian").count("✗ J[") == 1
    assert "should be" in feedback(lesson, "jacobian") and "θ1 =" in feedback(lesson, "jacobian")
    assert "reference" in find(view.readouts, "J").label


def test_hostile_or_empty_answers_are_reported_not_run() -> None:
    """Unreadable entries (code, empty) are reported as invalid; nothing is evaluated."""
    lesson = make("jacobian-2dof")
    type_answer(lesson, {**RIGHT_J, "j11": "__import__('os').system('true')", "j22": ""})
    view = lesson.view()
    assert not find(view.checks, "jacobian").passed
    assert feedback(lesson, "jacobian").count("⚠ J[") == 2


def test_j_qdot_matches_the_measured_velocity() -> None:
    """J·θ̇ equals the measured tip velocity, paused and playing; the match and column checks pass."""
    lesson = make("jacobian-2dof")
    type_answer(lesson, RIGHT_J)  # the match check compares the student's own J
    lesson.set_control("l1", 1.2)
    assert lesson.robot.link_lengths == (1.2, 0.8)
    assert find(lesson.view().readouts, "gap").value < 1e-6  # paused
    assert not passed(lesson, "match")
    lesson.set_control("play", True)
    run(lesson, 0.5)
    view = lesson.view()
    gap, speed = find(view.readouts, "gap").value, find(view.readouts, "v_meas").value
    assert speed > 0.3 and gap < 1e-3 * speed
    assert passed(lesson, "match") and not passed(lesson, "columns")
    lesson.set_control("qdot2", 0.0)
    run(lesson, 0.2)
    v_meas = find(lesson.view().overlays, "v_meas").vector[:2]
    q_mid = lesson.last_step[0] + lesson.qdot * lesson.last_step[1] / 2
    column = planar2.jacobian(q_mid, 1.2, 0.8)[:, 0]  # the velocity of joint 1 alone
    assert np.allclose(v_meas, lesson.qdot[0] * column, rtol=1e-4, atol=1e-9)
    lesson.set_control("qdot2", 20.0)
    lesson.set_control("qdot1", 0.0)
    run(lesson, 0.2)
    assert passed(lesson, "columns")


def test_no_match_without_motion() -> None:
    """Playing with zero joint rates does not earn the match check."""
    lesson = make("jacobian-2dof")
    lesson.set_control("qdot1", 0.0)
    lesson.set_control("qdot2", 0.0)
    lesson.set_control("play", True)
    run(lesson, 0.3)
    names = {o.name for o in lesson.view().overlays}
    assert not passed(lesson, "match") and not names & {"v_pred", "v_meas"}


def test_scaled_columns_add_up_to_j_qdot() -> None:
    """In the 'θ̇ⱼ × column' mode the two column arrows, tip to tail, end where J·θ̇ ends."""
    lesson = make("jacobian-2dof")
    choose_option(lesson, "column")  # the column arrows wait for it
    lesson.set_control("columns", "θ̇ⱼ × column j (they add up to J·θ̇)")
    view = lesson.view()
    col1, col2, pred = (find(view.overlays, n) for n in ("col1", "col2", "v_pred"))
    assert np.allclose(col2.origin + col2.vector, pred.origin + pred.vector)
    assert np.allclose(col1.origin + col1.vector, col2.origin)


# -- 2. singularity-lock -----------------------------------------------------------------


def test_heat_map_shows_det_sign_and_zero_lines() -> None:
    """The det J map: (128, 128, 3) uint8, red for θ2 > 0, blue below, black rows at θ2 = 0, ±180°."""
    for l1, l2 in [(1.0, 0.8), (0.3, 1.5)]:
        rgb = det_heat_map(l1, l2)
        assert rgb.shape == (128, 128, 3) and rgb.dtype == np.uint8
        black = np.flatnonzero(np.all(rgb == 0, axis=-1).all(axis=1))
        assert list(black) == [0, 63, 64, 127]
        assert rgb[32, 10, 0] > rgb[32, 10, 2] and rgb[96, 10, 2] > rgb[96, 10, 0]


def test_cursor_sits_on_the_map_at_the_configuration() -> None:
    """The cursor dot is at the heat-map pixel of (θ1, θ2) (column θ1, row θ2, top = +π)."""
    lesson = make("singularity-lock")
    lesson.set_control("det_zero_answer", "0, 180")  # the map is shown once committed
    lesson.press("check_det_zero")
    lesson.set_joints([1.0, -2.0])
    view = lesson.view()
    image, cursor = find(view.overlays, "det_map"), find(view.overlays, "cursor").points[0]
    w, h = image.size
    j = (cursor[0] - image.center[0] + w / 2) / w * 128 - 0.5
    i = (image.center[1] + h / 2 - cursor[1]) / h * 128 - 0.5
    assert j == pytest.approx((1.0 + math.pi) / (2 * math.pi) * 128 - 0.5)
    assert i == pytest.approx((math.pi - -2.0) / (2 * math.pi) * 128 - 0.5)
    assert w == pytest.approx(1.8) and image.center[0] - w / 2 > 1.8  # beside the workspace


def predicted(lesson: Lesson) -> Lesson:
    """``lesson`` (singularity-lock) with θ̇ = J⁻¹v and the lost direction committed (each
    hides its plot or arrows until then), back at its start with the default speed."""
    q0, speed = lesson.q.copy(), lesson.speed
    lesson.set_control("rates_answer", "1, 1")
    lesson.press("check_rates")
    lesson.set_control("lost_stretched", "1, 0")
    lesson.set_control("lost_folded", "1, 0")
    lesson.press("check_lost")
    assert lesson.rates.revealed and lesson.lost.revealed
    lesson.set_joints(q0)
    lesson.set_control("speed", speed)
    return lesson


def drive(lesson: Lesson, direction: str, max_seconds: float = 30.0) -> None:
    lesson.set_control("direction", direction)
    lesson.set_control("drive", True)
    for _ in range(round(max_seconds * 30)):
        if not lesson.animating():
            return
        lesson.tick(1 / 30)
    raise AssertionError("the drive never stopped")


def test_driving_straight_out_stops_at_the_singularity() -> None:
    """Driving straight out stops near θ2 = 0: 'singular', rates past the limit, u_min along the arm."""
    lesson = predicted(make("singularity-lock"))
    drive(lesson, DIRECTIONS[0])
    view = lesson.view()
    assert abs(lesson.q[1]) < math.radians(2.0)
    assert any(m.level == "error" and "singular" in m.text.lower() for m in view.messages)
    rates = find(view.plots, "rates").series[0].y
    sigma_min = find(view.plots, "det").series[1].y
    assert rates[-1] > RATE_LIMIT or sigma_min[-1] < SIGMA_STOP
    assert rates[-1] > 10 * rates[0]  # ‖θ̇‖ blew up on the way
    lost = find(view.overlays, "lost_direction").vector
    tip = lesson.robot.task_point(lesson.q)
    radial = tip / np.linalg.norm(tip)
    u_min = analyze(planar2.jacobian(lesson.q, 1.0, 0.8)).U[:, -1]
    assert abs(float(lost[:2] @ u_min)) / np.linalg.norm(lost) == pytest.approx(1.0, abs=1e-9)
    assert float(lost @ radial) / np.linalg.norm(lost) > 0.999  # outward, as commanded
    kept = find(view.overlays, "kept_direction").vector
    assert abs(float(kept @ radial)) / np.linalg.norm(kept) < 0.05  # tangential
    assert passed(lesson, "locked") and not lesson.animating()


def test_driving_straight_in_stops_folded() -> None:
    """Driving radially in stops with the arm folded (|θ2| near 180°)."""
    lesson = predicted(make("singularity-lock"))
    drive(lesson, DIRECTIONS[1])
    assert abs(abs(lesson.q[1]) - math.pi) < math.radians(2.0)
    assert find(lesson.view().overlays, "lost_direction")


@pytest.mark.parametrize("direction", DIRECTIONS[2:])
def test_driving_along_an_axis_stops_at_the_rim(direction: str) -> None:
    """Driving along +x or +y also ends at the stretched singularity, not anywhere else."""
    lesson = make("singularity-lock")
    drive(lesson, direction)
    assert abs(math.sin(lesson.q[1])) < 0.05
    assert np.linalg.norm(lesson.robot.task_point(lesson.q)) == pytest.approx(1.8, abs=1e-3)


@pytest.mark.parametrize(
    ("answer", "ok"),
    [("0, 180", True), ("0 and pi", True), ("0°, ±180°", True), ("180, 0", True),
     ("0", False), ("90", False), ("0, 90, 180", False), ("abc", False), ("", False),
     ("__import__('os')", False)],
)  # fmt: skip
def test_det_zero_angles_exercise(answer: str, ok: bool) -> None:
    """'For which θ2 is det J = 0?' accepts 0 and ±180° in degrees or radians, nothing else."""
    lesson = make("singularity-lock")
    lesson.set_control("det_zero_answer", answer)
    lesson.press("check_det_zero")
    assert passed(lesson, "det_zero") is ok
    assert feedback(lesson, "det_zero")


def test_rates_and_stop_arrows_hidden_until_predicted() -> None:
    """Issue 19: driving +x at the θ̇ round's pose plotted θ̇ = J⁻¹v (the answer), and a
    stop drew u_min, before either was predicted. Now the rate plot and ‖θ̇‖ wait for the
    θ̇ prediction, the arrows for the lost direction's (the stop's message says so); a new
    round hides them again."""
    lesson = make("singularity-lock")
    lesson.set_joints(np.radians(lesson.rate_case()))
    lesson.set_control("speed", 0.1)
    lesson.set_control("direction", "+x")
    lesson.set_control("drive", True)
    lesson.tick(1 / 30)
    view = lesson.view()
    assert "rates" not in {p.name for p in view.plots}
    assert "qdot_norm" not in {r.name for r in view.readouts}
    drive(lesson, DIRECTIONS[0])
    names = {o.name for o in lesson.view().overlays}
    assert not names & {"lost_direction", "kept_direction"}
    assert any("Predict it" in m.text for m in lesson.view().messages)
    predicted(lesson)
    assert "rates" in {p.name for p in lesson.view().plots}
    lesson.press("new_rates")
    assert "rates" not in {p.name for p in lesson.view().plots}


def test_the_stretched_range_of_j_is_tangential() -> None:
    """The fact behind the exercise: at θ2 = 0 both columns of J are perpendicular to the arm."""
    for theta1 in np.linspace(-3, 3, 7):
        J = planar2.jacobian([theta1, 0.0], 1.0, 0.8)
        arm = np.array([math.cos(theta1), math.sin(theta1)])
        assert np.allclose(arm @ J, 0.0)


# -- 3. velocity-control -----------------------------------------------------------------


def test_inverse_freezes_where_dls_stays_bounded() -> None:
    """Target out of reach: the inverse ghost raises SingularJacobianError, DLS stays ≤ ‖ν‖/(2λ)."""
    lesson = make("velocity-control")
    predict_near(lesson)  # the rates and the ghosts' notes wait for it
    lesson.set_control("damping", 0.1)
    lesson.set_target(planar_target(2.3, 1.0))
    bound = lesson.kp * (np.hypot(2.3, 1.0) + 1.8) / (2 * 0.1)  # Kp‖e‖max / (2λ)
    dls_rates = []
    for _ in range(150):
        lesson.tick(1 / 20)
        dls_rates.append(float(np.linalg.norm(lesson.cmd["dls"])))
    assert "inverse" in lesson.frozen and "σ_min" in lesson.frozen["inverse"]
    with pytest.raises(SingularJacobianError):
        inverse_rates(lesson.robot.task_jacobian(lesson.qs["inverse"]), [1.0, 0.0], FREEZE_SIGMA)
    assert max(dls_rates) < bound and all(math.isfinite(r) for r in dls_rates)
    assert any("inverse ghost frozen" in m.text for m in lesson.view().messages)
    rim = np.linalg.norm(lesson.robot.task_point(lesson.q)[:2])
    assert rim == pytest.approx(1.8, abs=5e-3)
    # DLS peaked over the 4 rad/s limit on the way out: not "bounded" (tests/test_verdicts.py)
    assert max(dls_rates) > lesson.qdot_max and not passed(lesson, "bounded")


def test_saturation_clips_motion_not_the_plotted_rate() -> None:
    """Saturate clips the motion to the speed limit, not the plotted commanded ‖θ̇‖."""
    lesson = make("velocity-control")
    predict_near(lesson)  # the ‖θ̇‖ plot waits for it
    lesson.set_control("qdot_max", 1.0)
    lesson.set_target(planar_target(0.3, 0.3))
    before = lesson.qs["pinv"].copy()
    lesson.tick(0.05)
    assert np.linalg.norm(lesson.cmd["pinv"]) > 1.0
    assert np.linalg.norm(lesson.qs["pinv"] - before) <= 1.0 * 0.05 + 1e-12
    assert find(lesson.view().plots, "rates").series[0].y[-1] > 1.0


@pytest.mark.parametrize("damping", [0.05, 0.1, 0.2, 0.3])
def test_test_run_passes_for_moderate_damping(damping: float) -> None:
    """Run the test: λ in [0.05, 0.3] keeps ‖θ̇‖ under the limit and tracks the target."""
    lesson = make("velocity-control")
    lesson.set_control("damping", damping)
    lesson.press("run_test")
    assert passed(lesson, "test"), feedback(lesson, "test")
    assert find(lesson.view().plots, "test").series[0].y.max() <= TRIAL_LIMIT


def test_test_run_fails_too_fast_and_too_slow() -> None:
    """λ = 0.001 fails on speed only; λ = 2 fails on tracking only; feedback says which."""
    fast, slow = dls_trial(0.001), dls_trial(2.0)
    assert not fast.fast_ok and fast.track_ok
    assert slow.fast_ok and not slow.track_ok
    lesson = make("velocity-control")
    for damping, word in [(0.001, "Too fast"), (2.0, "Too slow")]:
        lesson.set_control("damping", damping)
        lesson.press("run_test")
        assert not passed(lesson, "test") and word in feedback(lesson, "test")


def test_gain_plot_is_one_over_sigma_and_dls_gain() -> None:
    """The gain plot's series are 1/σ and σ/(σ²+λ²), with a vertical spike at σ_min."""
    lesson = make("velocity-control")
    assert "gain" not in {p.name for p in lesson.view().plots}  # hidden until predicted
    lesson.set_control("dls_peak_answer", "1, 1")
    lesson.press("check_dls_peak")
    lesson.set_control("damping", 0.3)
    plot = find(lesson.view().plots, "gain")
    x = plot.x
    inverse, dls, mark = (s.y for s in plot.series)
    assert np.allclose(inverse, 1 / x) and np.allclose(dls, x / (x**2 + 0.09))
    i = int(np.argmax(mark))
    s_min = analyze(lesson.robot.task_jacobian(lesson.q)).sigma_min
    assert x[i - 1] == x[i] == x[i + 1] == pytest.approx(s_min)
    assert np.all(np.diff(x) >= 0)


def test_redundant_arm_has_no_inverse_ghost() -> None:
    """With the 3-link arm (J is 2×3) there is no inverse ghost; the others still track."""
    lesson = make("velocity-control", "planar3")
    assert "inverse" not in lesson.methods
    assert {a.name for a in lesson.view().arms} == {"robot", "pinv", "transpose"}
    lesson.set_target(planar_target(1.0, 1.0))
    run(lesson, 3.0)
    assert lesson.error("dls") < 1e-3 and lesson.error("pinv") < 1e-3


# -- 4. nullspace ------------------------------------------------------------------------


@pytest.mark.parametrize("robot", ["planar3", "panda"])
def test_null_space_jog_leaves_the_end_effector_still(robot: str) -> None:
    """The null-space jog moves the joints while the end effector moves < 1e-6 per step."""
    lesson = make("nullspace", robot)
    T0, q0 = lesson.robot.fk(lesson.q), lesson.q.copy()
    lesson.set_control("jog", 0.8)
    for _ in range(20):
        p_before = lesson.robot.fk(lesson.q)
        lesson.tick(1 / 30)
        T = lesson.robot.fk(lesson.q)
        assert np.linalg.norm(T[:3, 3] - p_before[:3, 3]) < 1e-6
        if robot == "panda":
            assert np.linalg.norm(T[:3, :3] - p_before[:3, :3]) < 1e-6
        assert lesson.drift < 1e-6
    assert np.linalg.norm(lesson.q - q0) > 0.3
    assert np.linalg.norm(lesson.robot.fk(lesson.q)[:3, 3] - T0[:3, 3]) < 1e-6
    assert passed(lesson, "held")


@pytest.mark.parametrize("robot", ["planar3", "panda"])
@pytest.mark.parametrize("objective", OBJECTIVES[1:])
def test_secondary_objectives_improve_while_the_tip_holds(robot: str, objective: str) -> None:
    """Each secondary objective improves while the end effector holds and ‖J N θ̇₀‖ ≈ 0."""
    lesson = make("nullspace", robot)
    lesson.set_control("objective", objective)
    start = lesson.objective_value(lesson.q)
    tip = lesson.robot.task_point(lesson.q)
    run(lesson, 1.0)
    end = lesson.objective_value(lesson.q)
    assert (end < start) if objective == OBJECTIVES[1] else (end > start)
    assert np.linalg.norm(lesson.robot.task_point(lesson.q) - tip) < 1e-6
    view = lesson.view()
    assert find(view.readouts, "tip_from_null").value < 1e-12
    assert find(view.readouts, "qdot0").value > 0
    assert len(find(view.plots, "objective").series[0].y) == 30


@pytest.mark.parametrize("robot", ["planar3", "panda"])
def test_dragged_target_is_tracked(robot: str) -> None:
    """The task part J⁺ν follows a moved target while an objective keeps working."""
    lesson = make("nullspace", robot)
    lesson.set_control("objective", OBJECTIVES[3])
    T = lesson.target()
    T[0, 3] += 0.05
    lesson.set_target(T)
    run(lesson, 2.0)
    assert lesson.task_error() < 1e-4


def test_held_check_follows_the_task_error_the_panel_shows() -> None:
    """Issue 23: the Panda jogged into its joint limits (q2, q7) ends 0.145 off its target;
    the "held" check said "tip still" beside the panel's task error 0.145. Now its verdict
    names the error as the panel shows it, held or not, and joint motion off the target
    does not count toward a pass."""
    lesson = make("nullspace", "panda")
    lesson.set_control("jog", 1.0)
    run(lesson, 1.5)  # held: ~1.5 rad moved, the target kept
    shown = find(lesson.view().readouts, "task_error").text
    assert passed(lesson, "held") and shown == "0.000"
    assert f"task error ‖e‖ {shown}" in feedback(lesson, "held")
    run(lesson, 8.5)  # into the limits: the clamp cuts the null step, the hand leaves
    shown = find(lesson.view().readouts, "task_error").text
    assert lesson.at_limit and float(shown) > 0.1, shown
    c = feedback(lesson, "held")
    assert f"task error ‖e‖ {shown}" in c and "off its target" in c and "still" not in c, c
    assert lesson.moved == 0.0  # motion while off the target counts for nothing
    fresh = make("nullspace", "panda")  # never held: the same run never passes
    fresh.set_control("jog", 1.0)
    fresh.q = lesson.q.copy()
    fresh.T_target = lesson.T_target.copy()
    run(fresh, 3.0)
    assert not passed(fresh, "held") and feedback(fresh, "held") == ""


@pytest.mark.parametrize("round_", range(4))
def test_the_panda_predicts_the_size_of_its_null_space(round_: int) -> None:
    """Issue 23: the Panda no longer repeats the planar 2×3 null-vector question; it asks how
    many independent joint motions keep a task of its 6×7 J (round 0: the lesson's own task,
    the whole pose: 1); the right option is 7 − rank of the task's rows (numpy's
    matrix_rank here), the joint and row counts are named, and the whole-pose round's
    reveal shows the one n the jog moves along (the panel's readout)."""
    from jacobian_tutor.lessons.topics.nullspace.predictions import NULL_SIZES, panda_task

    lesson = make("nullspace", "panda")
    names = {c.name for c in lesson.controls()}
    assert "null_direction_answer" not in names and "null_size_answer" in names
    assert "null_J" not in {r.name for r in lesson.view().readouts}
    for _ in range(round_):
        lesson.press("new_null_size")
    words, rows = panda_task(round_)
    J = lesson.robot.posture(lesson.q).local_jacobian
    dim = 7 - int(np.linalg.matrix_rank(J[list(rows)]))
    assert dim == (1, 4, 2, 5)[round_]
    label = next(c.label for c in lesson.controls() if c.name == "null_size_answer")
    assert words.removeprefix("its ") in label
    for k, slip in ((7, "counts the joints"), (len(rows), "number of rows")):
        trial = make("nullspace", "panda")
        for _ in range(round_):
            trial.press("new_null_size")
        trial.set_control("null_size_answer", NULL_SIZES[1 + k])
        trial.press("check_null_size")
        assert not passed(trial, "null_size") and slip in feedback(trial, "null_size")
    lesson.set_control("null_size_answer", NULL_SIZES[1 + dim])
    lesson.press("check_null_size")
    text = feedback(lesson, "null_size")
    assert passed(lesson, "null_size") and f"7 − {7 - dim} = {dim}" in text, text
    if round_ == 0:
        assert find(lesson.view().readouts, "null_direction").text in text


@pytest.mark.parametrize("answer", WHY)
def test_why_exercise(answer: str) -> None:
    """Only 'projected onto the null space, so J(I−J⁺J)θ̇₀ = 0' passes the why question."""
    lesson = make("nullspace")
    lesson.set_control("why", answer)
    lesson.press("check_why")
    assert passed(lesson, "why") is (answer == WHY[1]) and feedback(lesson, "why")


def test_hold_still_prediction_replaces_the_calculator_exercise() -> None:
    """The N θ̇₀ calculator exercise is gone; on the 3-link arm the student predicts rates
    that hold the hand still at a named pose; on the Panda there is no such question."""
    lesson = make("nullspace")
    names = [n for n, _ in lesson.check_names()]
    assert "projection" not in names and "hold_still" in names
    assert "hold_still" not in [n for n, _ in make("nullspace", "panda").check_names()]
    assert not any(c.name in ("projection", "new_exercise") for c in lesson.controls())


def test_parse_vector_reads_plain_numbers_only() -> None:
    """parse_vector accepts plain numbers in brackets, commas or spaces, and nothing else."""
    assert np.allclose(parse_vector("[0.1, -2e-3, 3]", 3), [0.1, -0.002, 3])
    assert np.allclose(parse_vector("0.1 -0.2  .3", 3), [0.1, -0.2, 0.3])
    assert np.allclose(parse_vector("−0.5; 1; 2.", 3), [-0.5, 1, 2])
    for bad in ["1+1, 2, 3", "nan, 1, 2", "1e999, 1, 2", "0x10, 1, 2", "1, 2", "a, b, c", 3]:
        with pytest.raises(InputError):
            parse_vector(bad, 3)  # type: ignore[arg-type]
