"""Regression tests for the wrong or hollow verdicts of issue 9, one lesson at a time.

Each test reproduces a measured defect (it failed before its fix) and sweeps the exercise's
answers: right, equivalent spellings, the boundary, a wrong sign, off by 10 %, nonsense.
The rule: a check passes only when the student did what it names, and the feedback says
which part is wrong and why.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from lesson_checks import choose_option, make, predict_near

from jacobian_tutor.lessons.topics.nullspace.predictions import columns_from_points
from jacobian_tutor.lessons.topics.singularity_lock.lesson import DIRECTIONS


def check(lesson: Any, name: str) -> Any:
    return next(c for c in lesson.view().checks if c.name == name)


def vec(v: np.ndarray) -> str:
    return ", ".join(f"{x:.4f}" for x in v)


# -- nullspace ---------------------------------------------------------------------------


@pytest.mark.parametrize("round_", range(4))
def test_hold_still_right_in_any_multiple(round_: int) -> None:
    """Rates with J θ̇ = 0 at the named pose (J from the levers ẑ × (p_hand − p_i), never
    given) pass as any nonzero multiple; J agrees with the arm's own Jacobian there, and
    committing puts the arm in that pose."""
    lesson = make("nullspace")
    for _ in range(round_):
        lesson.press("new_hold_still")
    points = lesson.still_points()
    J = columns_from_points(points)
    q = lesson.still_q()
    assert np.allclose(J, lesson.robot.task_jacobian(q), atol=1e-12)
    assert np.allclose(points[-1], lesson.robot.task_point(q)[:2], atol=1e-12)
    n = np.cross(J[0], J[1])
    c = submit(lesson, vec(-2.5 * n))
    assert c.passed and "≈ 0" in c.feedback, c.feedback
    assert np.allclose(lesson.q, q) and "hidden" not in find_readout(lesson, "still_n")


def test_the_live_null_direction_is_hidden_until_the_hold_still_commit() -> None:
    """Issue 19: at the named pose the live "null direction n" readout showed the answer
    before the prediction, and copying it passed. It is hidden until the round is committed,
    and again in a new round."""
    lesson = make("nullspace")
    lesson.set_joints(lesson.still_q())  # the student puts the arm in the named pose
    names = {r.name for r in lesson.view().readouts}
    assert "null_direction" not in names and "still_n" not in names
    n = np.cross(*columns_from_points(lesson.still_points()))
    c = submit(lesson, vec(n))
    assert c.passed
    assert "null_direction" in {r.name for r in lesson.view().readouts}
    lesson.press("new_hold_still")
    assert "null_direction" not in {r.name for r in lesson.view().readouts}


@pytest.mark.parametrize(
    ("slip", "words"),
    [("joint 1", "sits at the base"), ("sign", "middle component"), ("row x", "x row of J"),
     ("row y", "y row of J"), ("other", "The hand would move at")],
)  # fmt: skip
def test_hold_still_wrong_rates_are_told_the_hand_velocity(slip: str, words: str) -> None:
    """A wrong answer is told J·(rates) and the hand speed they make; joint 1 alone, the
    middle component's sign, and a row of J are each named."""
    lesson = make("nullspace")
    J = columns_from_points(lesson.still_points())
    n = np.cross(J[0], J[1])
    wrong = {"joint 1": np.array([1.0, 0.0, 0.0]), "sign": n * [1.0, -1.0, 1.0],
             "row x": J[0], "row y": J[1], "other": np.array([1.0, 1.0, 1.0])}[slip]  # fmt: skip
    c = submit(lesson, vec(wrong))
    assert not c.passed and words in c.feedback and "J·(" in c.feedback, c.feedback
    assert "The hand would move at" in c.feedback


def test_hold_still_unreadable_or_zero_reveals_nothing_and_counts_once() -> None:
    """Unreadable text and the zero vector reveal nothing; after a wrong commit the right
    rates pass nothing until New pose."""
    lesson = make("nullspace")
    for bad in ("", "1, 2", "abc", "__import__('os')", "0, 0, 0"):
        c = submit(lesson, bad)
        assert not c.passed and not lesson.hold_still.revealed, bad
    J = columns_from_points(lesson.still_points())
    submit(lesson, "1, 1, 1")
    c = submit(lesson, vec(np.cross(J[0], J[1])))
    assert not c.passed and "already shown" in c.feedback
    lesson.press("new_hold_still")
    J = columns_from_points(lesson.still_points())
    assert submit(lesson, vec(np.cross(J[0], J[1]))).passed


def submit(lesson: Any, text: str) -> Any:
    lesson.set_control("hold_still_answer", text)
    lesson.press("check_hold_still")
    return check(lesson, "hold_still")


def find_readout(lesson: Any, name: str) -> str:
    return next(r.text for r in lesson.view().readouts if r.name == name)


def test_jog_into_a_joint_limit_on_the_panda_warns_about_the_drift() -> None:
    """On the Panda the jog pins q2 at its limit within seconds; the task error rose to
    0.145 and the drift to 0.004 (the text promises < 1e-6) with no warning."""
    lesson = make("nullspace", "panda")
    lesson.set_control("jog", 1.0)
    warned = False
    for _ in range(120):
        lesson.tick(0.05)
        texts = [m.text for m in lesson.view().messages]
        if lesson.drift > 1e-6:
            assert lesson.at_limit, "drift without a joint at its limit"
            assert any("joint limit" in t and "drifts" in t for t in texts), texts
            assert any(f"q{lesson.at_limit[0] + 1}" in t for t in texts)
            warned = True
    assert warned, "the jog never reached a limit: the scenario changed"
    lesson.set_control("jog", -1.0)  # away from the limit: the warning goes
    for _ in range(20):
        lesson.tick(0.05)
    assert not lesson.at_limit and not lesson.view().messages


# -- velocity-control --------------------------------------------------------------------


def drive_out(lesson: Any, damping: float, ticks: int = 200) -> None:
    """λ, then one jump of the target to 1.3× the reach, then run."""
    from jacobian_tutor.lessons.robots import planar_pose

    if not lesson.near_seen():
        predict_near(lesson)  # "bounded" waits for the prediction
    lesson.set_control("damping", damping)
    reach = sum(lesson.robot.link_lengths)
    lesson.set_target(planar_pose(np.array([1.3 * reach, 0.3])))
    for _ in range(ticks):
        lesson.tick(0.05)


def test_bounded_needs_the_dls_peak_within_the_limit_not_the_settled_rate() -> None:
    """On planar2 "bounded" passed once DLS had settled although DLS had peaked over the
    4 rad/s limit; the message read "(over: increase λ the limit)"."""
    lesson = make("velocity-control", "planar2")
    drive_out(lesson, 0.1)
    c = check(lesson, "bounded")
    assert "inverse" in lesson.frozen and lesson.peak["dls"] > lesson.qdot_max
    assert not c.passed, c.feedback
    assert "peaked at" in c.feedback and "over the 4.000 rad/s limit: increase λ" in c.feedback
    assert "increase λ the limit" not in c.feedback
    drive_out(lesson, 0.6)  # more damping, target moved out again: bounded
    c = check(lesson, "bounded")
    assert c.passed and lesson.peak["dls"] <= lesson.qdot_max, c.feedback


def test_bounded_is_reachable_on_planar3_without_an_inverse_ghost() -> None:
    """On planar3 (no inverse ghost) "bounded" could never pass. Now J⁺'s blow-up counts
    as the failure; it passes with enough damping and fails with too little."""
    lesson = make("velocity-control", "planar3")
    assert "inverse" not in lesson.methods
    drive_out(lesson, 0.1)
    c = check(lesson, "bounded")
    assert not c.passed and "J⁺ asked for up to" in c.feedback, c.feedback
    drive_out(lesson, 1.0)
    c = check(lesson, "bounded")
    assert c.passed, c.feedback


def test_bounded_does_not_pass_without_a_failure() -> None:
    """Untouched, or with the target inside the workspace, nothing failed: no verdict."""
    for robot in ("planar2", "planar3"):
        lesson = make("velocity-control", robot)
        for _ in range(40):
            lesson.tick(0.05)
        assert not check(lesson, "bounded").passed


# -- jacobian-2dof -----------------------------------------------------------------------

RIGHT_J = {
    "j11": "-l1*sin(t1) - l2*sin(t1+t2)",
    "j12": "-l2*sin(t1+t2)",
    "j21": "l1*cos(t1) + l2*cos(t1+t2)",
    "j22": "l2*cos(t1+t2)",
}


def type_j(lesson: Any, answer: dict[str, str]) -> Any:
    for name, text in answer.items():
        lesson.set_control(name, text)
    lesson.press("check")
    return check(lesson, "jacobian")


def test_a_j_typed_with_todays_lengths_as_numbers_does_not_pass() -> None:
    """`-sin(t1)-0.8*sin(t1+t2)`, … passed; change l1 and "your J" missed the measured
    velocity by 0.2 m/s while the check stayed passed."""
    lesson = make("jacobian-2dof")
    frozen = {
        "j11": "-sin(t1)-0.8*sin(t1+t2)",
        "j12": "-0.8*sin(t1+t2)",
        "j21": "cos(t1)+0.8*cos(t1+t2)",
        "j22": "0.8*cos(t1+t2)",
    }
    c = type_j(lesson, frozen)
    assert not c.passed and c.last is False
    assert "only for today's link lengths" in c.feedback and "write l1 and l2" in c.feedback
    assert "your J" not in next(r for r in lesson.view().readouts if r.name == "J").label
    spellings = [RIGHT_J, {**RIGHT_J, "j11": "-(l1*sin(θ1) + l2*sin(θ1 + θ2))"},
                 {**RIGHT_J, "j22": "l2*(cos(t1)*cos(t2) - sin(t1)*sin(t2))"}]  # fmt: skip
    for answer in spellings:
        fresh = make("jacobian-2dof")
        assert type_j(fresh, answer).passed
    wrong = [{**RIGHT_J, "j12": "l2*sin(t1+t2)"},  # wrong sign
             {**RIGHT_J, "j21": "1.1*(l1*cos(t1) + l2*cos(t1+t2))"},  # off by 10 %
             {**RIGHT_J, "j22": "l2*cos(t2)"}]  # fmt: skip
    for answer in wrong:
        fresh = make("jacobian-2dof")
        c = type_j(fresh, answer)
        assert not c.passed and "should be" in c.feedback, c.feedback
    sign = make("jacobian-2dof")
    assert "sign" in type_j(sign, {**RIGHT_J, "j12": "l2*sin(t1+t2)"}).feedback
    # A right J stays right after l1 changes: the measured velocity still matches it.
    right = make("jacobian-2dof")
    type_j(right, RIGHT_J)
    right.set_control("l1", 1.3)
    gap = next(r for r in right.view().readouts if r.name == "gap").value
    assert gap < 1e-6


def test_match_needs_the_students_own_j() -> None:
    """ "Saw J·θ̇ match" passed with the tutor's own J before the student's J was right."""
    lesson = make("jacobian-2dof")
    lesson.set_control("play", True)
    for _ in range(20):
        lesson.tick(0.05)
    c = check(lesson, "match")
    assert not c.passed and "First get your J right" in c.feedback
    type_j(lesson, RIGHT_J)
    for _ in range(5):
        lesson.tick(0.05)
    c = check(lesson, "match")
    assert c.passed and "your J" in c.feedback


# -- singularity-lock --------------------------------------------------------------------


def drive_to_lock(lesson: Any) -> None:
    lesson.set_control("drive", True)
    for _ in range(400):
        if not lesson.animating():
            break
        lesson.tick(0.05)


def test_the_lock_message_never_says_50_above_50() -> None:
    """ "‖θ̇‖ = 50 rad/s > 50 rad/s": the rate was rounded to the limit."""
    from jacobian_tutor.lessons.topics.singularity_lock.lesson import RATE_LIMIT, _apart

    assert _apart(50.3, 50.0) == "50.3" and _apart(50.004, 50.0) == "50.004"
    assert _apart(59.32, 50.0) == "59"
    lesson = make("singularity-lock")
    lesson.set_control("speed", 0.42)  # stops just above the limit (50.1 rad/s)
    drive_to_lock(lesson)
    fb = check(lesson, "locked").feedback
    assert "rad/s >" in fb, fb
    shown = fb.split("‖θ̇‖ = ")[1].split(" rad/s")[0]
    assert float(shown) > RATE_LIMIT, fb


def test_drive_again_at_the_lock_says_why_nothing_moves_and_earns_nothing() -> None:
    """Ticking Drive again after a lock did nothing and said nothing."""
    lesson = make("singularity-lock")
    drive_to_lock(lesson)
    assert check(lesson, "locked").passed
    q = lesson.q.copy()
    lesson.set_control("drive", True)
    lesson.tick(0.05)
    assert np.allclose(lesson.q, q) and not lesson.drive
    texts = [m.text for m in lesson.view().messages]
    assert any(t.startswith("Still locked") and "starts here" in t for t in texts), texts
    fresh = make("singularity-lock")  # a drive that cannot start is no "drove into"
    fresh.set_joints(q)
    fresh.set_control("drive", True)
    fresh.tick(0.05)
    assert not check(fresh, "locked").passed


@pytest.mark.parametrize("theta1", [0.0, 0.3, 0.92, -1.2])
def test_the_advice_at_the_lock_is_what_starts_the_drive(theta1: float) -> None:
    """Issue 19: "Pick another tip direction (e.g. straight in)" after a lock, though straight
    in lies along the arm, the same lost direction, and stays locked. The advice now names
    only directions whose drive starts there, and each does; straight in is never one."""
    lesson = make("singularity-lock")
    lesson.set_joints([theta1, 0.6])
    drive_to_lock(lesson)
    q = lesson.q.copy()
    lesson.set_control("drive", True)
    lesson.tick(0.05)
    (text,) = [m.text for m in lesson.view().messages if m.text.startswith("Still locked")]
    assert "straight in (toward" not in text.split("). ", 1)[1], text
    named = [d for d in DIRECTIONS if f"{d} starts here" in text or f"{d} or " in text]
    assert named, text
    for d in named:
        trial = make("singularity-lock")
        trial.set_joints(q)
        trial.set_control("direction", d)
        trial.set_control("drive", True)
        trial.tick(0.05)
        assert trial.drive_steps > 0 and not np.allclose(trial.q, q), (d, text)


def test_reset_clears_the_rate_readout() -> None:
    """Reset left the old ‖θ̇‖ readout of the locked drive (shown once θ̇ is predicted)."""
    lesson = make("singularity-lock")
    q0 = lesson.q.copy()
    lesson.set_control("rates_answer", "1, 1")
    lesson.press("check_rates")  # ‖θ̇‖ is hidden until θ̇ = J⁻¹v is predicted
    lesson.set_joints(q0)
    drive_to_lock(lesson)
    rate = next(r for r in lesson.view().readouts if r.name == "qdot_norm")
    assert rate.value > 1.0
    lesson.reset()
    rate = next(r for r in lesson.view().readouts if r.name == "qdot_norm")
    assert rate.value == 0.0


# -- screw-axes --------------------------------------------------------------------------


def test_planar3_rank_feedback_counts_lost_directions_against_what_the_arm_can_span() -> None:
    """On planar3 a right rank answer got "4 of 6 twist directions lost" (three were
    never available to its parallel axes)."""
    from jacobian_tutor.lessons.analysis import analyze

    lesson = make("screw-axes", "planar3")
    choose_option(lesson, "align")  # the rank exercise waits for it (it goes there too)
    lesson.press("singular")
    rank = analyze(lesson.robot.space_jacobian(lesson.q)).rank
    assert rank == 2
    lesson.set_control("rank_answer", "2")
    lesson.press("check_rank")
    c = check(lesson, "rank")
    assert c.passed and "at most 3 of the 6" in c.feedback and "1 of them lost" in c.feedback
    assert "4 of 6" not in c.feedback


@pytest.mark.parametrize("robot", ["ur5", "panda", "planar3"])
def test_the_quiz_feedback_does_not_give_the_rank_away(robot: str) -> None:
    """ "Which axes align" feedback said "rank J_s = 5" (UR5) / "= 2" (planar3): the answer
    of the rank exercise."""
    from jacobian_tutor.lessons.analysis import analyze
    from jacobian_tutor.lessons.topics.screw_axes import QUIZ

    lesson = make("screw-axes", robot)
    lesson.press("singular")
    rank = analyze(lesson.robot.space_jacobian(lesson.q)).rank
    _, options, answer, _ = QUIZ[robot]
    for option in options[1:]:
        lesson.set_control("quiz", option)
        lesson.press("check_quiz")
        fb = check(lesson, "quiz").feedback
        assert f"rank J_s = {rank}" not in fb and "rank J_s =" not in fb, fb
    assert check(lesson, "quiz").passed  # the right option was among them
    assert not check(lesson, "rank").passed  # and the rank is still to be found


def test_screw_axes_quiz_pass_on_one_robot_is_not_shown_on_another(tmp_path) -> None:
    """Different robots' questions shared one check mark."""
    from jacobian_tutor.app.classroom.recorder import ProgressRecorder
    from jacobian_tutor.app.progress import ProgressStore
    from jacobian_tutor.lessons.topics.screw_axes import QUIZ

    store = ProgressStore(tmp_path / "p.sqlite3")
    rec = ProgressRecorder(store, store.student("Di", "C1"))
    ur5 = make("screw-axes", "ur5")
    rec.restore("screw-axes", ur5)
    ur5.set_control("quiz", QUIZ["ur5"][2])
    ur5.press("check_quiz")
    rec.record("screw-axes", ur5.view())
    for robot in ("panda", "planar3"):
        other = make("screw-axes", robot)
        rec.restore("screw-axes", other)
        assert not check(other, "quiz").passed
    again = make("screw-axes", "ur5")
    rec.restore("screw-axes", again)
    assert check(again, "quiz").passed
    store.close()


# -- manipulability ----------------------------------------------------------------------


def test_planar3_probe_reaches_v1_and_v2_as_the_text_says() -> None:
    """On planar3 the probe θ̇ = (cos φ, sin φ, 0) could reach neither v1 nor v2, yet the
    text told the student to put θ̇ on them. Now φ = 0° is v1 and 90° is v2 (and J maps
    them onto σ1u1, σ2u2); on planar2 the probe still sweeps the whole circle."""
    from jacobian_tutor.lessons.analysis import analyze

    lesson = make("manipulability", "planar3")
    a = analyze(lesson.part_jacobian())
    V, U, sigma = a.Vt.T, a.U, a.singular_values
    J = lesson.part_jacobian()
    for phi, i in ((0.0, 0), (90.0, 1)):
        lesson.set_control("phi", phi)
        qdot = lesson.probe()
        assert np.allclose(qdot, V[:, i], atol=1e-9)
        assert np.allclose(J @ qdot, sigma[i] * U[:, i], atol=1e-9)
    best = max(
        abs(float(np.array([np.cos(t), np.sin(t), 0.0]) @ V[:, 0]))
        for t in np.radians(np.arange(0.0, 360.0, 1.0))
    )
    assert best < 0.999  # the old probe really could not reach v1 here
    assert "great circle through v1 and v2" in lesson.text
    planar2 = make("manipulability", "planar2")
    planar2.set_control("phi", 30.0)
    assert np.allclose(planar2.probe(), [np.cos(np.radians(30)), np.sin(np.radians(30))])


@pytest.mark.parametrize("robot", ["ur5", "panda", "planar3"])
def test_the_rank_readouts_do_not_answer_the_rank_exercise(robot: str) -> None:
    """The live panel showed "rank J_s 5 of 6" (and "rank J") beside the question "rank of
    J_s here?": the answer could be read off. They appear once the rank is found."""
    from jacobian_tutor.lessons.analysis import analyze

    lesson = make("screw-axes", robot)
    choose_option(lesson, "align")  # the σ wait for the axes prediction
    lesson.press("singular")
    names = {r.name for r in lesson.view().readouts}
    assert "rank" not in names and "rank_sel" not in names, names
    assert "sigma" in names or "sigma_min_sel" in names  # σ stay: counting them is the way
    lesson.set_control("rank_answer", str(analyze(lesson.robot.space_jacobian(lesson.q)).rank))
    lesson.press("check_rank")
    names = {r.name for r in lesson.view().readouts}
    assert "rank_sel" in names


def test_each_det_question_is_predicted_before_seeing_the_map() -> None:
    """Issue 19: after the first det J question the map stayed on screen, and the next
    ("|det J| largest", "det J = l1·l2/2") was credited "predicted before seeing the map"
    with the map in view. Each new question now hides the map and the formula again."""
    lesson = make("singularity-lock")

    def drawn() -> set[str]:
        view = lesson.view()
        return {o.name for o in view.overlays} | {r.name for r in view.readouts}

    assert not {"det_map", "det_formula"} & drawn()
    lesson.set_control("det_zero_answer", "0, 180")
    lesson.press("check_det_zero")
    assert {"det_map", "det_formula"} <= drawn()
    for _ in range(2):
        lesson.press("new_det_zero")
        assert not {"det_map", "det_formula"} & drawn()
        lesson.set_control("det_zero_answer", "1")  # readable and wrong: commits
        lesson.press("check_det_zero")
        assert {"det_map", "det_formula"} <= drawn()
