"""Lesson ``joint-velocity-limits``: scale, clip and the constrained least-squares QP (DAQP),
their runs, and the verdicts on the two predictions."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lesson_checks import answer, assert_finite, exercise_every_control, make, readout

from jacobian_tutor.lessons.control import pinv_rates
from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.joint_velocity_limits.lesson import DURATION
from jacobian_tutor.lessons.topics.joint_velocity_limits.limits import (
    REGULARIZATION,
    clip_rates,
    off_course,
    qp_rates,
    run,
    scale_factor,
    scale_rates,
)
from jacobian_tutor.lessons.topics.joint_velocity_limits.predictions import (
    COURSE_OPTIONS,
    judge_scale,
)

ARM = load("planar3")
angles = st.floats(-math.pi, math.pi, allow_nan=False)
speed = st.floats(-0.6, 0.6, allow_nan=False)
limit = st.floats(0.05, 1.5, allow_nan=False)


# -- the math ----------------------------------------------------------------------------


def test_worked_example_one_task_row_two_joints() -> None:
    """J = [1 1], ν = 1, limits (0.2, 1): J⁺ν = (0.5, 0.5); scale gives (0.2, 0.2) (tip 0.4),
    clip (0.2, 0.5) (tip 0.7), the QP (0.2, 0.8): the tip exactly 1, using the second joint."""
    J, nu, lim = np.array([[1.0, 1.0]]), np.array([1.0]), np.array([0.2, 1.0])
    assert np.allclose(scale_rates(J, nu, lim), [0.2, 0.2])
    assert np.allclose(clip_rates(J, nu, lim), [0.2, 0.5])
    assert np.allclose(qp_rates(J, nu, lim), [0.2, 0.8], atol=1e-5)


def test_worked_example_square_jacobian_qp_is_the_box_projection() -> None:
    """J = I, ν = (1, 0.5), limits 0.5: scale s = 0.5 → (0.5, 0.25); for J = I the QP is the
    projection onto the box, i.e. the clip (0.5, 0.5)."""
    J, nu, lim = np.eye(2), np.array([1.0, 0.5]), np.array([0.5, 0.5])
    assert math.isclose(scale_factor(pinv_rates(J, nu), lim), 0.5)
    assert np.allclose(scale_rates(J, nu, lim), [0.5, 0.25])
    assert np.allclose(qp_rates(J, nu, lim), clip_rates(J, nu, lim), atol=1e-5)


@settings(max_examples=60, deadline=None)
@given(st.tuples(angles, angles, angles), st.tuples(speed, speed), st.tuples(limit, limit, limit))
def test_qp_solution_satisfies_the_kkt_conditions(q: Any, nu: Any, lim: Any) -> None:
    """The QP's θ̇ is within the box, its gradient vanishes on free joints and pushes outward
    on bound ones (KKT), and no random θ̇ in the box has a smaller cost."""
    J, nu, lim = ARM.task_jacobian(np.array(q)), np.array(nu), np.array(lim)
    x = qp_rates(J, nu, lim)
    assert np.all(np.abs(x) <= lim + 1e-9)
    g = J.T @ (J @ x - nu) + REGULARIZATION * x  # gradient of ½‖Jx − ν‖² + ½ε‖x‖²
    for i in range(3):
        if abs(x[i]) < lim[i] - 1e-7:
            assert abs(g[i]) < 1e-6
        else:
            assert g[i] * np.sign(x[i]) <= 1e-6
    cost = lambda y: 0.5 * np.sum((J @ y - nu) ** 2) + 0.5 * REGULARIZATION * y @ y  # noqa: E731
    ys = np.random.default_rng(0).uniform(-lim, lim, size=(200, 3))
    assert cost(x) <= min(cost(y) for y in ys) + 1e-9


@settings(max_examples=60, deadline=None)
@given(st.tuples(angles, angles, angles), st.tuples(speed, speed), st.tuples(limit, limit, limit))
def test_scale_keeps_the_direction_and_clip_the_limits(q: Any, nu: Any, lim: Any) -> None:
    """Scale: Jθ̇ = s·ν with 0 < s ≤ 1 and every joint within its limit (one on it when
    s < 1); clip: within the limits, and equal to J⁺ν when J⁺ν fits."""
    J, nu, lim = ARM.task_jacobian(np.array(q)), np.array(nu), np.array(lim)
    if np.linalg.norm(nu) < 1e-6:
        return
    qdot = pinv_rates(J, nu)
    s = scale_factor(qdot, lim)
    x = scale_rates(J, nu, lim)
    assert 0 < s <= 1 and np.all(np.abs(x) <= lim * (1 + 1e-12))
    assert np.allclose(J @ x, s * (J @ qdot), atol=1e-12)
    if s < 1:
        assert math.isclose(float(np.max(np.abs(x) / lim)), 1.0)
    c = clip_rates(J, nu, lim)
    assert np.all(np.abs(c) <= lim) and (np.any(np.abs(qdot) > lim) or np.allclose(c, qdot))


def test_default_runs_scale_slows_clip_leaves_qp_follows() -> None:
    """From home, ν = 0.42 m/s at −45°, limits (0.2, 0.8, 0.8): scale stays within 2 mm of
    the line at s·speed, clip goes more than 5 cm off, the QP stays within 5 mm at full speed."""
    lesson = make("joint-velocity-limits")
    p0, nu = ARM.task_point(lesson.q)[:2], lesson.nu()
    s = scale_factor(pinv_rates(ARM.task_jacobian(lesson.q), nu), lesson.limits())
    end = {}
    for m in ("scale", "clip", "qp"):
        t, tips, _ = run(ARM, lesson.q, nu, lesson.limits(), m, DURATION, 0.02)
        end[m] = (float(off_course(tips, p0, nu).max()), float((tips[-1] - p0) @ nu / 0.42))
    assert end["scale"][0] < 2e-3 and math.isclose(
        end["scale"][1], s * 0.42 * DURATION, rel_tol=0.05
    )
    assert end["clip"][0] > 0.05
    assert end["qp"][0] < 5e-3 and math.isclose(end["qp"][1], 0.42 * DURATION, rel_tol=0.02)


def test_off_course_worked_example() -> None:
    """Points (0, 0), (1, 1), (2, 0) against the line along x: distances 0, 1, 0."""
    assert np.allclose(off_course([[0, 0], [1, 1], [2, 0]], [0, 0], [3, 0]), [0, 1, 0])


# -- the lesson, every control -----------------------------------------------------------


def test_every_control_keeps_the_view_finite() -> None:
    """Every slider extreme, choice, text and button gives a finite view."""
    lesson = make("joint-velocity-limits")
    exercise_every_control(lesson)
    assert_finite(lesson.view())


def test_the_three_ghosts_end_where_their_runs_end() -> None:
    """Each ghost arm's tip is the last point of its drawn path (shown once the method is
    predicted)."""
    lesson = make("joint-velocity-limits")
    answer(lesson, "course", "clip each joint")
    view = lesson.view()
    for m in ("scale", "clip", "qp"):
        q = next(a.q for a in view.arms if a.name == f"ghost_{m}")
        path = next(o for o in view.overlays if o.name == f"path_{m}").points
        assert np.allclose(ARM.task_point(q), path[-1], atol=1e-12)


# -- prediction 1: s ---------------------------------------------------------------------


def qdot_and_s(lesson: Any) -> tuple[np.ndarray, float]:
    qdot = pinv_rates(ARM.task_jacobian(lesson.q), lesson.nu())
    return qdot, scale_factor(qdot, lesson.limits())


@pytest.mark.parametrize("spelling", ["{s}", "{s:.3f}", "0.2/{q1}", "({s}*10)/10"])
def test_right_scale_in_equivalent_spellings(spelling: str) -> None:
    """s = limit₁/|θ̇₁| passes as a number, rounded, or as the ratio itself; and is then
    shown in the panel."""
    lesson = make("joint-velocity-limits")
    qdot, s = qdot_and_s(lesson)
    assert readout(lesson, "scale") is None
    ok, msg = answer(lesson, "scale", spelling.format(s=s, q1=abs(qdot[0])))
    assert ok and "runs out first" in msg, msg
    assert math.isclose(readout(lesson, "scale").value, s)


@pytest.mark.parametrize(
    ("wrong", "diagnosis"),
    [
        (lambda q, lim: float(np.max(lim / np.abs(q))), "largest ratio"),
        (lambda q, lim: abs(q[0]) / lim[0], "Inverted"),
        (lambda q, lim: lim[0] / np.linalg.norm(q), "per joint"),
        (lambda q, lim: 0.9, "You gave"),
    ],
)
def test_typical_wrong_scales_are_diagnosed(wrong: Any, diagnosis: str) -> None:
    """Each usual mistake fails with its own explanation and the way to verify."""
    lesson = make("joint-velocity-limits")
    qdot, _ = qdot_and_s(lesson)
    ok, msg = answer(lesson, "scale", str(float(wrong(qdot, lesson.limits()))))
    assert not ok and diagnosis in msg and "Verify" in msg, msg


def test_scale_above_one_is_diagnosed_when_nothing_is_over() -> None:
    """With every joint within its limit s = 1; the uncapped ratio is told it never exceeds 1."""
    qdot, lim = np.array([0.1, 0.2, -0.1]), np.array([0.5, 0.5, 0.5])
    assert judge_scale("1.0", qdot, lim).correct
    verdict = judge_scale("2.5", qdot, lim)
    ok, msg = verdict.correct, verdict.message
    assert not ok and "never exceeds 1" in msg


def test_scale_tolerance_boundary() -> None:
    """Right within 1 % (inclusive), wrong just outside."""
    qdot, lim = np.array([0.5, 0.1, 0.1]), np.array([0.2, 1.0, 1.0])  # s = 0.4
    assert judge_scale("0.40399", qdot, lim).correct and judge_scale("0.39601", qdot, lim).correct
    assert (
        not judge_scale("0.40401", qdot, lim).correct
        and not judge_scale("0.39599", qdot, lim).correct
    )


def test_a_shown_answer_cannot_be_copied_until_the_settings_change() -> None:
    """After a readable prediction s is shown; the same settings cannot be predicted again
    (a right answer now proves nothing), a new limit opens a new round."""
    lesson = make("joint-velocity-limits")
    ok, _ = answer(lesson, "scale", "0.9")
    assert not ok and readout(lesson, "scale") is not None
    _, s = qdot_and_s(lesson)
    ok, msg = answer(lesson, "scale", repr(s))
    assert not ok and "already shown" in msg
    lesson.set_control("limit1", 0.25)
    assert readout(lesson, "scale") is None
    _, s = qdot_and_s(lesson)
    assert answer(lesson, "scale", repr(s))[0]


@pytest.mark.parametrize("text", ["", "s", "exec('1')", "1/0"])
def test_unreadable_scales_are_refused(text: str) -> None:
    """Unreadable text fails with a reason and reveals nothing."""
    lesson = make("joint-velocity-limits")
    ok, msg = answer(lesson, "scale", text)
    assert not ok and msg and readout(lesson, "scale") is None


# -- prediction 2: which method leaves the line -------------------------------------------


@pytest.mark.parametrize(
    ("option", "ok", "diagnosis"),
    [
        (COURSE_OPTIONS[0], False, "Pick"),
        ("scale the whole θ̇", False, "Jθ̇ = s·ν"),
        ("clip each joint", True, "must not clip"),
        ("the QP (DAQP)", False, "full speed"),
    ],
)
def test_course_verdicts(option: str, ok: bool, diagnosis: str) -> None:
    """Clipping is the method that leaves the line; each other option is told why not."""
    passed, feedback = answer(make("joint-velocity-limits"), "course", option)
    assert passed is ok and diagnosis in feedback


def test_the_runs_are_hidden_until_the_method_is_predicted() -> None:
    """Issue 19: the lesson opened with the three ghost runs drawn and "clip each joint …
    0.127 m off the line" shown before "which method leaves the line?", and its text said
    the red hand leaves the line. Now the ghosts, paths, their ends and the plots appear
    once the method is committed; the blue run's progress (s·‖ν‖t) once s is; a new round
    hides them again; the text tells what each method does, not where its hand goes."""
    lesson = make("joint-velocity-limits")
    lesson_text = type(lesson).text
    assert "leaves the line" not in lesson_text and "on the line" not in lesson_text
    assert "points elsewhere" not in lesson_text and "slows down" not in lesson_text

    def shown(lesson: Any) -> set[str]:
        view = lesson.view()
        parts = (view.arms, view.overlays, view.readouts, view.plots)
        return {x.name for part in parts for x in part}

    runs = {f"{k}_{m}" for k in ("ghost", "path", "end") for m in ("scale", "clip", "qp")}
    runs |= {"off_course", "progress"}
    assert not shown(lesson) & runs
    assert not any("off the line" in r.text for r in lesson.view().readouts)
    answer(lesson, "course", "clip each joint")
    assert shown(lesson) >= runs - {"end_scale", "progress"}  # s is not predicted yet
    answer(lesson, "scale", "0.9")
    assert shown(lesson) >= runs
    lesson.press("new_course")
    assert not shown(lesson) & (runs - {"end_scale", "progress"})


def test_qp_feedback_follows_its_own_run() -> None:
    """Issue 19: the QP's feedback said "stays on the line at full speed" while its own run
    was 0.095 m off under tight limits (0.05 each). Now each option's feedback states its
    run's distance from the line as the readout shows it, and the QP's says it leaves the
    line when no θ̇ in the box gives ν."""
    lesson = make("joint-velocity-limits")
    qp = lesson.course.question.choice_of(lesson).feedback[3]
    assert "stays on the line" in qp
    for name in ("limit1", "limit2", "limit3"):
        lesson.set_control(name, 0.05)
    off = lesson.off_line()["qp"]
    assert off > 0.05
    answer(lesson, "course", "clip each joint")
    qp = lesson.course.question.choice_of(lesson).feedback[3]
    assert "stays on the line" not in qp and "leaves the line as well" in qp
    end = readout(lesson, "end_qp").text
    shown = end.split(", ")[1].split(" m off")[0]
    assert f"{shown} m off" in qp, (qp, end)


def test_scale_verify_states_the_blue_runs_progress() -> None:
    """Issue 19: the verify text said "progress 0.596 of the commanded" (s) while the blue
    run gives 0.614 (open loop: J changes along the way). Now it states the run's ratio."""
    lesson = make("joint-velocity-limits")
    _, s = qdot_and_s(lesson)
    ratio = lesson.scale_progress()
    assert f"{s:.3f}" == "0.596" and f"{ratio:.3f}" == "0.614"
    _, msg = answer(lesson, "scale", "0.9")
    assert "progress is 0.614 of the commanded" in msg and "0.596 of the commanded" not in msg
