"""Every check is reachable, none is free.

A scripted student drives every (lesson, robot) through its checks the way the panel lets
a student: typing into fields, choosing, pressing the one Check button, moving joints and
sliders, dragging the target, ticking time. Each check must end passed. And no check passes
on an untouched lesson, after time alone, or by pressing every button without doing what
the check names.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from lesson_checks import make

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.catalog import lesson_class, lesson_ids
from jacobian_tutor.lessons.framework.view import Button, Choice
from jacobian_tutor.lessons.robots import planar_pose

pytestmark = pytest.mark.timeout(300)


def check(lesson: Any, name: str) -> Any:
    return next(c for c in lesson.view().checks if c.name == name)


def run(lesson: Any, seconds: float, dt: float = 0.05, until: Callable[[], bool] | None = None):
    for _ in range(int(seconds / dt)):
        if until is not None and until():
            return
        lesson.tick(dt)


def choose(lesson: Any, name: str, option: str) -> None:
    control = next(c for c in lesson.controls() if c.name == name)
    assert isinstance(control, Choice) and option in control.options, (name, option)
    lesson.set_control(name, option)


def vec(v: np.ndarray) -> str:
    return ", ".join(f"{x:.4f}" for x in v)


def predict(lesson: Any, name: str, text: str) -> None:
    """Type a prediction into ``<name>_answer`` and press its Check (``check_<name>``)."""
    lesson.set_control(f"{name}_answer", text)
    lesson.press(f"check_{name}")


# -- one script per lesson: what a student does to pass each check ----------------------


def jacobian_2dof(lesson: Any) -> None:
    from jacobian_tutor.lessons import planar2
    from jacobian_tutor.lessons.topics.jacobian_2dof import COLUMN_OPTIONS

    choose(lesson, "predict_column", COLUMN_OPTIONS[1])  # across the base–tip line
    lesson.press("check_column")

    theta, rates = lesson.predict_case()  # ẋ, ẏ = J(θ)·θ̇ by hand, θ̇ in rad/s
    v = planar2.jacobian(np.radians(theta), *lesson.robot.link_lengths) @ np.radians(rates)
    predict(lesson, "predict_v", vec(v))
    for name, text in {
        "j11": "-l1*sin(θ1) - l2*sin(θ1 + θ2)",
        "j12": "-l2*sin(θ1 + θ2)",
        "j21": "l1*cos(θ1) + l2*cos(θ1 + θ2)",
        "j22": "l2*cos(θ1 + θ2)",
    }.items():
        lesson.set_control(name, text)
    lesson.press("check")
    lesson.set_control("play", True)
    run(lesson, 0.5)  # match: J·θ̇ (the student's J) equals the measured velocity
    lesson.set_control("qdot2", 0.0)
    run(lesson, 0.3)  # column 1 alone
    lesson.set_control("qdot1", 0.0)
    lesson.set_control("qdot2", 30.0)
    run(lesson, 0.3)  # column 2 alone


def singularity_lock(lesson: Any) -> None:
    from jacobian_tutor.lessons import planar2

    lesson.set_control("drive", True)
    run(lesson, 20.0, until=lambda: not lesson.animating())
    predict(lesson, "det_zero", "0°, 180°")
    J = planar2.jacobian(np.radians(lesson.rate_case()), lesson.l1, lesson.l2)
    predict(lesson, "rates", vec(np.linalg.solve(J, [0.1, 0.0])))
    t1 = math.radians(lesson.lost_theta1())  # along the arm, stretched and folded
    lesson.set_control("lost_stretched", f"{math.cos(t1)}, {math.sin(t1)}")
    lesson.set_control("lost_folded", f"{-math.cos(t1)}, {-math.sin(t1)}")
    lesson.press("check_lost")


def velocity_control(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.velocity_control.predictions import near_options

    square = lesson.robot.nq == 2  # J⁻¹/J⁺ grow without bound, DLS stays bounded
    name = "near" if square else "near_pinv"
    choose(lesson, f"predict_{name}", near_options("J⁻¹ and J⁺" if square else "J⁺")[1])
    lesson.press(f"check_{name}")
    lam = lesson.peak_lambda()
    predict(lesson, "dls_peak", f"{lam}, 1/(2*{lam})")  # the peak of σ/(σ² + λ²)
    lesson.set_control("damping", 0.2)
    lesson.press("run_test")  # λ = 0.2 lies in the passing band
    lesson.set_control("damping", 1.0)
    reach = sum(lesson.robot.link_lengths)
    lesson.set_target(planar_pose(np.array([1.3 * reach, 0.3])))  # out of reach at once
    run(lesson, 10.0)


def nullspace(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.nullspace.predictions import WHY

    choose(lesson, "why", WHY[1])
    lesson.press("check_why")
    if lesson.robot.planar:  # rates that hold the hand still: J from the joint positions
        from jacobian_tutor.lessons.topics.nullspace.predictions import columns_from_points

        J_still = columns_from_points(lesson.still_points())
        predict(lesson, "hold_still", vec(np.cross(J_still[0], J_still[1])))
        J = lesson.null_case()
        predict(lesson, "null_direction", vec(np.cross(J[0], J[1])))
    else:  # the Panda: the size of the null space of its task (7 − rank of the task's rows)
        from jacobian_tutor.lessons.topics.nullspace.predictions import panda_task

        _, rows = panda_task(0)
        J6 = lesson.robot.posture(lesson.q).local_jacobian
        dim = 7 - int(np.linalg.matrix_rank(J6[list(rows)]))
        (options,) = [c.options for c in lesson.controls() if c.name == "null_size_answer"]
        choose(lesson, "null_size_answer", next(o for o in options if o.startswith(f"{dim} ")))
        lesson.press("check_null_size")
    lesson.set_control("jog", 0.3)
    run(lesson, 4.0, until=lambda: check(lesson, "held").passed)


def descend_kappa(lesson: Any, target: float) -> np.ndarray:
    """Coordinate descent on κ of the drawn Jacobian over q, from the current posture: what
    a student does with the sliders while watching κ."""
    q, robot = lesson.q.copy(), lesson.robot

    def kappa(x: np.ndarray) -> float:
        lesson.set_joints(x)
        return float(analyze(lesson.part_jacobian()).condition_number)

    best, step = kappa(q), 0.4
    while step > 1e-3 and best >= target:
        improved = False
        for i in range(robot.nq):
            for sign in (1.0, -1.0):
                x = q.copy()
                x[i] = float(np.clip(x[i] + sign * step, robot.lower[i], robot.upper[i]))
                k = kappa(x)
                if k < best:
                    q, best, improved = x, k, True
        if not improved:
            step /= 2
    lesson.set_joints(q)
    return q


def manipulability(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.manipulability.lesson import SHAPE_OPTIONS

    choose(lesson, "predict_force_shape", SHAPE_OPTIONS[1])  # long along u_min
    lesson.press("check_force_shape")
    sigma = analyze(lesson.part_jacobian()).singular_values
    predict(lesson, "force_axis", f"1/{sigma[-1]:.6f}")  # the force ellipsoid's long axis
    if lesson.robot.planar:
        lesson.set_joints(lesson.q_kappa)
        lesson.press("check_kappa")
        lesson.set_joints(lesson.q_mu)
        lesson.press("check_mu")
    else:
        descend_kappa(lesson, lesson.kappa_target)
        lesson.press("check_kappa")


def task_space_control(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.task_space_rounds import TREND_OPTIONS

    kp, dt = lesson.trend_case()  # the factor 1 − Kp·Δt: its sign and size say the trend
    x = kp * dt
    choose(
        lesson, "predict_trend", TREND_OPTIONS[1 if x < 1 else 2 if x < 2 else 3 if x == 2 else 4]
    )
    lesson.press("check_trend")
    lesson.set_control("kp_answer", "0.99*2/dt")
    lesson.press("check_kp")
    kp, dt = lesson.factor_case()
    predict(lesson, "step_factor", f"1 - {kp}*{dt}")


def screw_axes(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.screw_axes import QUIZ

    options = next(c for c in lesson.controls() if c.name == "predict_align").options
    choose(lesson, "predict_align", next(o for o in options if o.startswith("some axes line")))
    lesson.press("check_align")  # committing goes to the singular posture
    lesson.press("singular")
    choose(lesson, "quiz", QUIZ[lesson.robot.name][2])
    lesson.press("check_quiz")
    lesson.set_control("rank_answer", str(analyze(lesson.robot.space_jacobian(lesson.q)).rank))
    lesson.press("check_rank")
    _, _, S_i = lesson.screw_case()  # (ω; −ω × q) from the ω and q it shows
    predict(lesson, "screw", vec(S_i))


def minimum_norm(lesson: Any) -> None:
    for rates in ("1, 0, 0", "0.2, -0.4, 0.3", "-1, 2, 0.5"):
        lesson.set_control("try", rates)
        lesson.press("check_try")
    from jacobian_tutor.lessons.topics.minimum_norm.lesson import S_PREDICT
    from jacobian_tutor.lessons.topics.minimum_norm.predictions import SHAPE_OPTIONS

    choose(lesson, "predict_shape", SHAPE_OPTIONS[1])  # smallest at s = 0, symmetric
    lesson.press("check_shape")

    a = float(np.linalg.norm(np.linalg.pinv(lesson.jacobian()) @ lesson.nu))
    lesson.set_control("predict_norm", f"{math.hypot(a, S_PREDICT):.5f}")
    lesson.press("check_norm")
    lesson.press("stretch")
    J, nu = lesson.jacobian(), lesson.nu
    residual = float(np.linalg.norm(J @ np.linalg.pinv(J) @ nu - nu))
    lesson.set_control("predict_residual", f"{residual:.5f}")
    lesson.press("check_residual")


def error_amplification(lesson: Any) -> None:
    s = lesson.current_analysis().singular_values
    lesson.set_control("predict_error", f"{s[0]:.6f}/{s[-1]:.6f}")  # κ·ε with ε = 1 %
    lesson.press("check_error")
    choose(lesson, "predict_direction", "along u_min")  # J⁻¹ amplifies it by 1/σ_min
    lesson.press("check_direction")


def joint_velocity_limits(lesson: Any) -> None:
    from jacobian_tutor.lessons.control import pinv_rates
    from jacobian_tutor.lessons.topics.joint_velocity_limits.limits import scale_factor

    qdot = pinv_rates(lesson.robot.task_jacobian(lesson.q), lesson.nu())
    lesson.set_control("predict_scale", f"{scale_factor(qdot, lesson.limits()):.6f}")
    lesson.press("check_scale")
    choose(lesson, "predict_course", "clip each joint")
    lesson.press("check_course")


def trajectory_tracking(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.trajectory_tracking.predictions import FEEDFORWARD_OPTIONS

    lesson.set_control("predict_lag", "0.3*2*pi/4/sqrt(25 + (2*pi/4)^2)")  # r ω / √(k² + ω²)
    lesson.press("check_lag")
    choose(lesson, "predict_ff", FEEDFORWARD_OPTIONS[1])
    lesson.press("check_ff")


def statics(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.statics.predictions import ZERO_OPTIONS

    lesson.set_control("predict_tau", vec(lesson.jacobian().T @ lesson.force()))  # τ = Jᵀ F
    lesson.press("check_tau")
    lesson.press("stretch")
    choose(lesson, "predict_zero", ZERO_OPTIONS[1])  # along the arm
    lesson.press("check_zero")


def manipulability_measures(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.manipulability_measures.predictions import SENTENCE_OPTIONS

    s = np.linalg.svd(lesson.robot.jacobian(lesson.q)[:3], compute_uv=False)  # J_v's σ
    lesson.set_control("predict_mu1", f"{s[0]:.6f}/{s[-1]:.6f}")  # μ1 = σmax/σmin
    lesson.press("check_mu1")
    choose(lesson, "predict_sentence", SENTENCE_OPTIONS[1])
    lesson.press("check_sentence")


def analytic_vs_geometric(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.analytic_vs_geometric.predictions import (
        LOCK_OPTIONS,
        LOOP_OPTIONS,
    )

    choose(lesson, "predict_loop", LOOP_OPTIONS[2])  # not zero
    lesson.press("check_loop")
    choose(lesson, "predict_lock", LOCK_OPTIONS[1])  # pitch ±90°
    lesson.press("check_lock")


def singularity_aware_path(lesson: Any) -> None:
    from jacobian_tutor.lessons.topics.singularity_aware_path.predictions import (
        GHOST_OPTIONS,
        ghost_right,
    )

    behind, off = lesson.clipped_measures()  # what the clipped run does (its readout, later)
    choose(lesson, "predict_ghost", GHOST_OPTIONS[ghost_right(behind, off)])
    lesson.press("check_ghost")
    lesson.set_control("predict_peak", f"{lesson.speed}/{lesson.d}")  # v/d at the base
    lesson.press("check_peak")
    lesson.set_control("predict_speed", f"{lesson.limit}*{lesson.d}")  # ω_max·d
    lesson.press("check_speed")


STUDENT: dict[str, Callable[[Any], None]] = {
    "singularity-aware-path": singularity_aware_path,
    "statics": statics,
    "manipulability-measures": manipulability_measures,
    "analytic-vs-geometric": analytic_vs_geometric,
    "error-amplification": error_amplification,
    "joint-velocity-limits": joint_velocity_limits,
    "trajectory-tracking": trajectory_tracking,
    "jacobian-2dof": jacobian_2dof,
    "singularity-lock": singularity_lock,
    "velocity-control": velocity_control,
    "nullspace": nullspace,
    "manipulability": manipulability,
    "task-space-control": task_space_control,
    "screw-axes": screw_axes,
    "minimum-norm": minimum_norm,
}

PAIRS = [(i, r) for i in lesson_ids() for r in lesson_class(i).robots]
SCRIPTED = [(i, r) for i, r in PAIRS if i in STUDENT]


def test_every_lesson_of_the_issue_has_a_script():
    """Every lesson offered on 2026-12-16 is scripted (a lesson added later is covered by the
    "none is free" tests below; give it a script here)."""
    ids = {i for i, _ in PAIRS}
    for lesson_id in ("jacobian-2dof", "singularity-lock", "velocity-control", "nullspace",
                      "manipulability", "task-space-control", "screw-axes", "minimum-norm",
                      "error-amplification", "joint-velocity-limits",
                      "trajectory-tracking", "statics", "manipulability-measures",
                      "analytic-vs-geometric"):  # fmt: skip
        assert lesson_id in ids and lesson_id in STUDENT


@pytest.mark.parametrize(("lesson_id", "robot"), SCRIPTED)
def test_a_scripted_student_passes_every_check(lesson_id: str, robot: str) -> None:
    lesson = make(lesson_id, robot)
    STUDENT[lesson_id](lesson)
    failed = {c.name: c.feedback for c in lesson.view().checks if not c.passed}
    assert not failed, failed
    assert all(c.feedback for c in lesson.view().checks)  # each says why it passed


@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_no_check_passes_untouched_or_by_time(lesson_id: str, robot: str) -> None:
    lesson = make(lesson_id, robot)
    assert not any(c.passed for c in lesson.view().checks)
    run(lesson, 3.0)
    passed = [c.name for c in lesson.view().checks if c.passed]
    assert not passed, passed


@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_no_check_passes_by_pressing_buttons_alone(lesson_id: str, robot: str) -> None:
    """Every button, twice, in declared order and reversed, with time between: nothing
    typed, chosen, moved or dragged; no check may pass."""
    lesson = make(lesson_id, robot)
    buttons = [c.name for c in lesson.controls() if isinstance(c, Button)]
    for order in (buttons, buttons[::-1], buttons):
        for name in order:
            lesson.press(name)
            run(lesson, 0.3)
    passed = {c.name: c.feedback for c in lesson.view().checks if c.passed}
    assert not passed, passed


@pytest.mark.parametrize(("lesson_id", "robot"), SCRIPTED)
def test_a_scripted_student_reveals_each_prediction_it_commits(lesson_id: str, robot: str):
    """Each prediction the scripted student commits is revealed for its round at once (so
    nothing typed afterwards in that round can count)."""
    lesson = make(lesson_id, robot)
    press = lesson.press
    committed: list[str] = []

    def press_and_look(name: str) -> None:
        press(name)
        button = next(c for c in lesson.controls() if isinstance(c, Button) and c.name == name)
        for p in lesson.predictions():
            if p.name == button.check:
                assert p.revealed, (lesson_id, p.name, check(lesson, p.name).feedback)
                committed.append(p.name)

    lesson.press = press_and_look
    STUDENT[lesson_id](lesson)
    assert set(committed) == {p.name for p in lesson.predictions()}


@pytest.mark.parametrize(("lesson_id", "robot"), SCRIPTED)
def test_right_answers_after_the_reveal_pass_no_prediction(
    lesson_id: str, robot: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With every round already revealed, the scripted student's right answers pass no
    prediction, and each is told its answer was already shown."""
    from jacobian_tutor.lessons.framework.question import Prediction

    monkeypatch.setattr(Prediction, "revealed", property(lambda self: True))
    lesson = make(lesson_id, robot)
    STUDENT[lesson_id](lesson)
    for p in lesson.predictions():
        c = check(lesson, p.name)
        assert not c.passed and c.feedback == p.shown, (p.name, c.feedback)
