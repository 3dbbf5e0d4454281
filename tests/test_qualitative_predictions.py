"""The qualitative predictions of issue 19 deliverable 5: a direction, a shape or a trend
chosen before the lesson shows it, in lessons whose only predictions were arithmetic on
panel numbers (velocity-control, minimum-norm, manipulability, …).

For each: the question is a choice the lesson offers; its right option passes at the first
try; a wrong one is told the right option with its explanation, and a new round can pass;
what the question declares it hides is absent before the commit, in the state where the
lesson would show it, and present after; and the lesson's own numbers agree with the
right option (the answer is the physics the screen then shows, not a label).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from lesson_checks import choose_option, make, readout

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.framework.view import Choice
from jacobian_tutor.lessons.robots import planar_pose

#: (lesson, robot, the question's attribute)
QUESTIONS = [
    ("jacobian-2dof", "planar2", "column"),
    ("velocity-control", "planar2", "near"),
    ("velocity-control", "planar3", "near_pinv"),
    ("minimum-norm", "planar3", "shape"),
    ("manipulability", "planar2", "force_shape"),
    ("manipulability", "planar3", "force_shape"),
    ("manipulability", "panda", "force_shape"),
    ("manipulability", "ur5", "force_shape"),
    ("singularity-aware-path", "planar2", "ghost"),
    ("task-space-control", "panda", "trend"),
    ("task-space-control", "ur5", "trend"),
    ("screw-axes", "ur5", "align"),
    ("screw-axes", "panda", "align"),
    ("screw-axes", "planar3", "align"),
]


def question(lesson: Any, attr: str) -> Any:
    return getattr(type(lesson), attr)


def check_of(lesson: Any, attr: str) -> Any:
    name = question(lesson, attr).check
    return next(c for c in lesson.view().checks if c.name == name)


def names(lesson: Any) -> set[str]:
    """What the view shows by name: readouts, plots, overlays, arms and messages."""
    view = lesson.view()
    parts = (view.readouts, view.plots, view.overlays, view.arms, view.messages)
    return {x.name for part in parts for x in part} - {""}


@pytest.mark.parametrize(("lesson_id", "robot", "attr"), QUESTIONS)
def test_the_question_is_a_choice_the_lesson_offers(lesson_id: str, robot: str, attr: str):
    """The qualitative question is a multiple choice in the lesson's controls, a
    prediction (not an exercise) with a New-round button."""
    lesson = make(lesson_id, robot)
    q = question(lesson, attr)
    assert not q.retry and q.choice_of(lesson) is not None
    controls = {c.name: c for c in lesson.controls()}
    field = controls[q.field]
    assert isinstance(field, Choice) and len(field.options) >= 4, field
    assert q.button in controls and q.new_button in controls
    assert q.check in {p.name for p in lesson.predictions()}


@pytest.mark.parametrize(("lesson_id", "robot", "attr"), QUESTIONS)
def test_the_right_option_passes_at_the_first_try(lesson_id: str, robot: str, attr: str):
    """The right option, chosen first, passes and is told why."""
    lesson = make(lesson_id, robot)
    choice = question(lesson, attr).choice_of(lesson)
    choose_option(lesson, attr)
    c = check_of(lesson, attr)
    assert c.passed and c.last is True, c.feedback
    assert c.feedback.startswith(choice.feedback[choice.right]), c.feedback
    assert getattr(lesson, attr).prediction.history == [True]


@pytest.mark.parametrize(("lesson_id", "robot", "attr"), QUESTIONS)
def test_a_wrong_option_is_told_the_answer_and_a_new_round_passes(lesson_id, robot, attr):
    """Each wrong option is told its own feedback, then the right option and its
    explanation; the right option chosen then passes nothing; a new round can pass."""
    probe = make(lesson_id, robot)
    choice = question(probe, attr).choice_of(probe)
    right = choice.options[choice.right]
    for k, option in enumerate(choice.options[1:], start=1):
        if k == choice.right:
            continue
        lesson = make(lesson_id, robot)
        q = question(lesson, attr)
        lesson.set_control(q.field, option)
        lesson.press(q.button)
        c = check_of(lesson, attr)
        assert not c.passed and c.last is False, c.feedback
        assert choice.feedback[k] in c.feedback
        assert f"The right answer: {right}." in c.feedback
        assert choice.feedback[choice.right] in c.feedback
        choose_option(lesson, attr)  # the round is over
        assert not check_of(lesson, attr).passed
        lesson.press(q.new_button)
        assert check_of(lesson, attr).feedback == "" and not getattr(lesson, attr).revealed
        choose_option(lesson, attr)
        assert check_of(lesson, attr).passed
        assert getattr(lesson, attr).prediction.history == [False, True]


# -- jacobian-2dof: which way column 1 points -------------------------------------------


def test_jacobian_2dof_hides_the_column_arrows_until_committed():
    """In both column modes the arrows ∂p/∂θj are absent before the commit and drawn
    after; the other arrows (J·θ̇, measured v) stay."""
    lesson = make("jacobian-2dof")
    modes = [c.options for c in lesson.controls() if c.name == "columns"][0][1:]
    for mode in modes:
        lesson.set_control("columns", mode)
        assert not names(lesson) & {"col1", "col2"}
        assert {"v_pred", "v_meas"} <= names(lesson)
    choose_option(lesson, "column", right=False)
    for mode in modes:
        lesson.set_control("columns", mode)
        assert {"col1", "col2"} <= names(lesson)


def test_jacobian_2dof_right_option_is_the_drawn_column():
    """The drawn column 1 is perpendicular to the line from the base to the tip (and as
    long), and not to the first link unless the arm is straight: over random postures."""
    lesson = make("jacobian-2dof")
    choose_option(lesson, "column")
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = np.array([rng.uniform(-3, 3), rng.uniform(0.5, 2.5)])
        lesson.set_joints(q)
        col1 = next(o for o in lesson.view().overlays if o.name == "col1").vector[:2]
        tip = lesson.robot.task_point(lesson.q)[:2]
        link1 = lesson.l1 * np.array([np.cos(lesson.q[0]), np.sin(lesson.q[0])])
        assert col1 @ tip == pytest.approx(0.0, abs=1e-9)
        assert np.linalg.norm(col1) == pytest.approx(np.linalg.norm(tip))
        assert abs(col1 @ link1) > 0.05


# -- velocity-control: ‖θ̇‖ near the singularity, J⁻¹/J⁺ against DLS --------------------


def drive_out(lesson: Any, ticks: int = 120) -> None:
    """The target jumps to 1.3× the reach; the controllers run."""
    reach = sum(lesson.robot.link_lengths)
    lesson.set_target(planar_pose(np.array([1.3 * reach, 0.3])))
    for _ in range(ticks):
        lesson.tick(0.05)


@pytest.mark.parametrize(("robot", "attr"), [("planar2", "near"), ("planar3", "near_pinv")])
def test_velocity_control_hides_the_rates_and_notes_until_committed(robot: str, attr: str):
    """Driven out of reach before the commit, the view shows no commanded ‖θ̇‖ (readouts,
    plot, the gain on u_min), no frozen-ghost or out-of-reach note, and "bounded" says
    nothing; once committed they all appear, and "bounded" is judged."""
    lesson = make("velocity-control", robot)
    lesson.set_control("damping", 0.6)  # DLS within the limit: "bounded" can pass
    drive_out(lesson)
    hides = set(question(lesson, attr).hides)
    assert {"rate_dls", "rate_pinv", "rates", "gain_now"} <= hides
    assert not names(lesson) & hides
    assert not lesson.view().messages, lesson.view().messages
    c = next(c for c in lesson.view().checks if c.name == "bounded")
    assert c.feedback == "" and not c.passed
    choose_option(lesson, attr)
    assert hides <= names(lesson), hides - names(lesson)
    drive_out(lesson)  # moved out again: the ghosts restart, and fail again
    texts = " ".join(m.text for m in lesson.view().messages)
    assert "outside the workspace" in texts
    if robot == "planar2":
        assert "inverse ghost frozen" in texts
    c = next(c for c in lesson.view().checks if c.name == "bounded")
    assert c.passed, c.feedback


@pytest.mark.parametrize("robot", ["planar2", "planar3"])
def test_velocity_control_right_option_is_what_the_run_shows(robot: str):
    """The right option holds in the lesson's own run out of reach: the undamped ghosts'
    commanded ‖θ̇‖ grows past 10× DLS's peak (or J⁻¹ freezes at σmin < 0.02), while
    DLS's stays within ‖ν‖/(2λ)."""
    lesson = make("velocity-control", robot)
    lesson.set_control("damping", 0.3)
    drive_out(lesson, 200)
    reach = sum(lesson.robot.link_lengths)
    bound = lesson.kp * (np.hypot(1.3 * reach, 0.3) + reach) / (2 * 0.3)  # Kp‖e‖max/(2λ)
    assert lesson.peak["dls"] <= bound
    assert lesson.peak["pinv"] > 10 * lesson.peak["dls"], lesson.peak
    if robot == "planar2":
        assert "inverse" in lesson.frozen


# -- minimum-norm: ‖J⁺ν + s·n‖ over s --------------------------------------------------


def test_minimum_norm_hides_the_norm_over_s_until_committed():
    """With s moved and the norm predicted, the ‖θ̇‖ readouts and the plot over s stay
    hidden until the shape is committed."""
    lesson = make("minimum-norm")
    lesson.set_control("s", 0.7)
    lesson.set_control("predict_norm", "1")
    lesson.press("check_norm")  # the other prediction: its own hides are shown
    assert not names(lesson) & {"qdot", "qdot_norm", "family"}
    assert readout(lesson, "qdot_norm") is None
    choose_option(lesson, "shape", right=False)
    assert {"qdot", "qdot_norm", "family"} <= names(lesson)


def test_minimum_norm_right_option_is_the_plotted_curve():
    """The plot shown after the commit is symmetric in s with its minimum ‖J⁺ν‖ at s = 0,
    as the right option says."""
    lesson = make("minimum-norm")
    choose_option(lesson, "shape")
    lesson.set_control("predict_norm", "1")
    lesson.press("check_norm")
    family = next(p for p in lesson.view().plots if p.name == "family")
    s, norm = family.x, family.series[0].y
    assert np.allclose(norm, norm[::-1]) and np.allclose(s, -s[::-1])
    assert s[int(np.argmin(norm))] == pytest.approx(0.0, abs=1e-12)
    assert norm.min() == pytest.approx(float(readout(lesson, "pinv_norm").value))


# -- manipulability: where the force ellipsoid is long ----------------------------------


@pytest.mark.parametrize("robot", ["planar2", "panda"])
def test_manipulability_hides_the_force_ellipsoid_until_both_are_committed(robot: str):
    """Toggled on with the half-axis predicted, the force ellipse (and its outline) stays
    hidden until its shape is committed too; the verdicts say what is still to predict."""
    lesson = make("manipulability", robot)
    lesson.set_control("force", True)
    lesson.set_control("force_axis_answer", "1")
    lesson.press("check_force_axis")
    assert not {n for n in names(lesson) if n.startswith("force")}
    feedback = next(c for c in lesson.view().checks if c.name == "force_axis").feedback
    assert "Predict its shape too" in feedback, feedback
    choose_option(lesson, "force_shape")
    assert "force_ellipsoid" in names(lesson)
    assert "now drawn" in check_of(lesson, "force_shape").feedback


@pytest.mark.parametrize("robot", ["planar2", "planar3", "panda", "ur5"])
def test_manipulability_right_option_is_the_drawn_ellipsoid(robot: str):
    """The drawn force ellipsoid is long along u_min, the velocity ellipsoid's shortest
    axis: its longest semi-axis is parallel to u_min (rounds at four postures)."""
    lesson = make("manipulability", robot)
    lesson.set_control("force", True)
    for k in range(4):
        if k:
            lesson.press("new_force_axis")
        choose_option(lesson, "force_shape")  # committed once: later rounds keep it shown
        lesson.set_control("force_axis_answer", "1")
        lesson.press("check_force_axis")
        a = analyze(lesson.part_jacobian())
        overlay = next(o for o in lesson.view().overlays if o.name == "force_ellipsoid")
        m = a.U.shape[0]
        F = overlay.axes[:m, :m]  # columns uᵢ/σᵢ (capped), in the order of σ
        lengths = np.linalg.norm(F, axis=0)
        assert lengths[-1] >= lengths.max() - 1e-12, (robot, k, lengths)  # the longest…
        cosine = abs(F[:, -1] @ a.U[:, -1]) / lengths[-1]
        assert cosine == pytest.approx(1.0, abs=1e-9), (robot, k, cosine)  # …along u_min


# -- singularity-aware-path: what clipping does to the hand near the base ---------------

GHOST_SHOWN = {"constant_speed", "path_clipped", "off_line", "clipped"}


def test_singularity_aware_path_hides_the_clipped_run_until_committed():
    """Before the commit neither the red ghost, its path, the distance plot nor its readout
    is shown, nor (far from the base) the note that the joints never reach ω_max; after,
    all are; other settings are another round, hidden again."""
    lesson = make("singularity-aware-path")
    for pct in (0.0, 50.0, 100.0):
        lesson.set_control("time", pct)
        assert not names(lesson) & GHOST_SHOWN
    choose_option(lesson, "ghost")
    assert GHOST_SHOWN <= names(lesson)
    lesson.set_control("d", 0.8)
    assert not names(lesson) & GHOST_SHOWN
    assert not any("never reach" in m.text for m in lesson.view().messages)
    choose_option(lesson, "ghost")
    assert any("never reach" in m.text for m in lesson.view().messages)


def test_singularity_aware_path_right_option_is_what_the_run_shows():
    """At the lesson's start the clipped hand falls behind and off the line (by 1 cm or
    more); far from the base it keeps up; every new round draws a clear case (off the line
    by ≥ 2 cm, or within 5 mm of the schedule), and its right option is the run's."""
    from jacobian_tutor.lessons.topics.singularity_aware_path.predictions import GHOST_OPTIONS

    lesson = make("singularity-aware-path")
    choice = question(lesson, "ghost").choice_of(lesson)
    behind, off = lesson.clipped_measures()
    assert choice.right == 1 and off >= 0.01 and behind > off
    lesson.set_control("d", 0.8)
    assert question(lesson, "ghost").choice_of(lesson).right == GHOST_OPTIONS.index(
        "keeps up, on the line (within 1 cm)"
    )
    kinds = set()
    for _ in range(8):
        lesson.press("new_ghost")
        behind, off = lesson.clipped_measures()
        assert off >= 0.02 or behind <= 0.005, (lesson.d, lesson.speed, lesson.limit)
        right = question(lesson, "ghost").choice_of(lesson).right
        assert right == (1 if off >= 0.02 else 3)
        kinds.add(right)
        choose_option(lesson, "ghost")
        assert check_of(lesson, "ghost").passed
        shown = next(r for r in lesson.view().readouts if r.name == "clipped")
        assert shown.value == pytest.approx(behind)
    assert kinds == {1, 3}, kinds  # both kinds of round occur


# -- task-space-control: the error's trend from step to step ---------------------------


def test_task_space_control_hides_the_regime_note_until_the_trend_is_committed():
    """With the step factor committed (its readout shown), the note on the regime of
    Kp·Δt, which states the trend, still waits for the trend; committed, it is there and
    the sliders hold the trend question's Kp and Δt."""
    lesson = make("task-space-control", "panda")
    lesson.set_control("step_factor_answer", "0.5")
    lesson.press("check_step_factor")
    assert "factor" in names(lesson) and "regime" not in names(lesson)
    choose_option(lesson, "trend", right=False)
    assert "regime" in names(lesson)
    assert (lesson.kp, lesson.dt_sim) == lesson.trend_case()


@pytest.mark.parametrize("robot", ["panda", "ur5"])
def test_task_space_control_right_option_is_what_the_steps_do(robot: str):
    """The rounds take the four regimes in turn, and each round's right option is what
    the lesson's own steps do near the goal at its Kp and Δt (set on the commit): the error
    e_(k+1) against e_k keeps its sign and shrinks, flips and shrinks, flips and keeps its
    size, or grows."""
    import pinocchio as pin

    from jacobian_tutor.lessons.control import pose_error, task_space_step
    from jacobian_tutor.lessons.topics.task_space_rounds import TREND_OPTIONS

    lesson = make("task-space-control", robot)
    seen = []
    for k in range(8):
        if k:
            lesson.press("new_trend")
        choice = question(lesson, "trend").choice_of(lesson)
        seen.append(choice.right)
        choose_option(lesson, "trend")
        assert check_of(lesson, "trend").passed
        kp, dt = lesson.kp, lesson.dt_sim
        q = lesson.robot.neutral()
        twist = pin.Motion(np.full(6, 1e-4 / np.sqrt(6)))
        T_target = lesson.robot.fk(q) @ pin.exp6(twist).homogeneous
        e0 = pose_error(lesson.robot.fk(q), T_target)
        q = task_space_step(lesson.robot, q, T_target, kp, dt, "pinv")
        e1 = pose_error(lesson.robot.fk(q), T_target)
        ratio = float(e1 @ e0 / (e0 @ e0))  # e_(k+1) = ratio·e_k near the goal
        assert {
            "shrinks, keeping its sign": 0 <= ratio < 1,
            "shrinks, flipping its sign every step": -1 < ratio < 0,
            "keeps its size, flipping its sign every step": abs(ratio + 1) < 1e-3,
            "grows: the loop diverges": ratio < -1,
        }[TREND_OPTIONS[choice.right]], (k, kp, dt, ratio, TREND_OPTIONS[choice.right])
    assert seen == [1, 2, 3, 4, 1, 2, 3, 4]


# -- screw-axes: what the joint axes do at the singular posture -------------------------

SCREW_ROBOTS = ["ur5", "panda", "planar3"]


@pytest.mark.parametrize("robot", SCREW_ROBOTS)
def test_screw_axes_hides_sigma_and_the_quiz_until_the_axes_are_committed(robot: str):
    """At the singular posture (the button pressed first) the view shows no σ readout or
    plot, no det, κ, μ, ellipsoid or σ_min(J_s), the quiz does not name the parallel axes
    and the rank exercise waits; committed (even wrongly), all are there, the quiz asks
    its question and the rank passes; a new round hides them again, the arm home."""
    from jacobian_tutor.lessons.topics.screw_axes import QUIZ, RANK_LATER

    lesson = make("screw-axes", robot)
    lesson.press("singular")
    hides = set(question(lesson, "align").hides)
    shown = {"sigma", "sigma_min_sel", "kappa", "mu", "ellipsoid"}
    assert shown <= hides
    shown |= {"det"} if robot == "ur5" else set()  # det J (a square J only) goes with σ
    assert not names(lesson) & hides, names(lesson) & hides
    assert readout(lesson, "sigma_min_sel") is None
    quiz = next(c for c in lesson.controls() if c.name == "quiz")
    assert QUIZ[robot][0] not in quiz.label and "parallel" not in quiz.label, quiz.label
    rank = int(np.linalg.matrix_rank(lesson.robot.space_jacobian(lesson.q)))
    lesson.set_control("rank_answer", str(rank))  # its verdict would answer it too
    lesson.press("check_rank")
    c = next(c for c in lesson.view().checks if c.name == "rank")
    assert not c.passed and c.feedback == RANK_LATER and str(rank) not in c.feedback
    choose_option(lesson, "align", right=False)
    assert shown <= names(lesson), shown - names(lesson)
    assert "sigma" in {p.name for p in lesson.view().plots}
    quiz = next(c for c in lesson.controls() if c.name == "quiz")
    assert quiz.label == QUIZ[robot][0]
    lesson.press("check_rank")
    assert next(c for c in lesson.view().checks if c.name == "rank").passed
    lesson.press("new_align")  # a new round: hidden again, the arm home (full rank)
    assert not names(lesson) & hides
    assert np.array_equal(lesson.q, lesson.robot.neutral())


@pytest.mark.parametrize("robot", SCREW_ROBOTS)
def test_screw_axes_right_option_is_the_rank_at_the_singular_posture(robot: str):
    """Committing takes the arm to the button's singular posture, where numpy's
    matrix_rank of J_s is one less than at home (6 → 5, 3 → 2), as the right option says,
    σ_min(J_s) as shown is 0 to rounding, and no column of J_s is zero."""
    lesson = make("screw-axes", robot)
    full = int(np.linalg.matrix_rank(lesson.robot.space_jacobian(lesson.robot.neutral())))
    assert full == (3 if robot == "planar3" else 6)
    choice = question(lesson, "align").choice_of(lesson)
    right = choice.options[choice.right]
    assert right.startswith("some axes line up") and f"from {full} to {full - 1}" in right
    choose_option(lesson, "align")
    J_s = lesson.robot.space_jacobian(lesson.q)
    assert np.array_equal(lesson.q, lesson.singular_posture())
    assert int(np.linalg.matrix_rank(J_s)) == full - 1
    assert float(readout(lesson, "sigma_min_sel").value) < 1e-9
    assert np.linalg.norm(J_s[:3], axis=0) == pytest.approx(1.0)  # unit ω: none zero
