"""Headless tests of lessons 5–7 (manipulability, task-space-control, screw-axes), driven the
way the browser drives them: declared controls in, a plain-data view out."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from lesson_checks import assert_finite, choose_option, make

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.control import simulated_factor
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework.view import View
from jacobian_tutor.lessons.topics.manipulability.lesson import JOINT_SCALE
from jacobian_tutor.lessons.topics.manipulability.planar_extremes import planar_extremes
from jacobian_tutor.lessons.topics.screw_axes import FRAMES, PICK, QUIZ, adjoint, screw_axis_line
from jacobian_tutor.lessons.topics.task_space_control import DT_EXERCISE, MAX_STEPS_PER_TICK


def overlay(view: View, name: str) -> Any:
    return next(o for o in view.overlays if o.name == name)


def readout(view: View, name: str) -> Any:
    return next(r for r in view.readouts if r.name == name)


def check(view: View, name: str) -> Any:
    return next(c for c in view.checks if c.name == name)


# The generic properties (every control, NaN walk, bad input changes nothing) run over
# every catalog lesson × robot in tests/test_lesson_properties.py.


# -- 5. manipulability -------------------------------------------------------------------


def test_mu_readout_is_det_and_l1_l2_sin_theta2() -> None:
    """Planar2: the μ readout equals |det J| and l1·l2·|sin θ2| at random postures."""
    lesson = make("manipulability", "planar2")
    l1, l2 = lesson.robot.link_lengths
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(-math.pi, math.pi, 2)
        lesson.set_joints(q)
        mu = readout(lesson.view(), "mu").value
        J = lesson.robot.task_jacobian(q)
        assert mu == pytest.approx(abs(np.linalg.det(J)), abs=1e-12)
        assert mu == pytest.approx(l1 * l2 * abs(math.sin(q[1])), abs=1e-12)


def test_force_ellipsoid_axes_are_u_over_sigma() -> None:
    """The drawn force ellipsoid has semi-axes uᵢ/σᵢ: on its boundary ‖Jᵀf‖ = 1, and it is
    long where the velocity ellipse is short."""
    lesson = make("manipulability", "planar2")
    lesson.set_control("force", True)
    choose_option(lesson, "force_shape")  # the ellipsoid waits for both predictions
    assert "force_ellipsoid" not in {o.name for o in lesson.view().overlays}  # not predicted
    lesson.set_control("force_axis_answer", "1")
    lesson.press("check_force_axis")  # commits (wrong), which shows the ellipsoid
    rng = np.random.default_rng(1)
    for _ in range(10):
        q = np.array([rng.uniform(-3, 3), rng.uniform(0.8, 2.3)])  # σ2 > the drawing cap
        lesson.set_joints(q)
        view = lesson.view()
        a = analyze(lesson.robot.task_jacobian(q))
        F = overlay(view, "force_ellipsoid").axes[:2, :2]
        assert np.allclose(F, a.U / a.singular_values, atol=1e-12)
        assert np.allclose(np.linalg.norm(lesson.robot.task_jacobian(q).T @ F, axis=0), 1.0)
        vel = overlay(view, "velocity_ellipsoid").axes[:2, :2]
        assert np.linalg.norm(F[:, 1]) > np.linalg.norm(F[:, 0])
        assert np.linalg.norm(vel[:, 1]) < np.linalg.norm(vel[:, 0])
    lesson.set_control("force", False)
    assert not any(o.name.startswith("force") for o in lesson.view().overlays)


@pytest.mark.parametrize("robot", ["planar2", "planar3"])
def test_svd_arrows_map_v_to_sigma_u(robot: str) -> None:
    """J maps each drawn joint-space arrow vᵢ to the drawn σᵢuᵢ, and the probe θ̇ to Jθ̇."""
    lesson = make("manipulability", robot)
    rng = np.random.default_rng(2)
    for _ in range(5):
        lesson.set_joints(lesson.robot.random_configuration(rng))
        lesson.set_control("phi", float(rng.uniform(0, 360)))
        view = lesson.view()
        J = lesson.robot.task_jacobian(lesson.q)  # (2, n)
        n = lesson.robot.nq
        for i in range(2):
            v_i = overlay(view, f"v{i + 1}").vector[:n] / JOINT_SCALE
            assert np.allclose(J @ v_i, overlay(view, f"sigma{i + 1}_u{i + 1}").vector[:2])
        qdot = overlay(view, "probe_qdot").vector[:n] / JOINT_SCALE
        assert np.linalg.norm(qdot) == pytest.approx(1.0)
        assert np.allclose(J @ qdot, overlay(view, "probe_v").vector[:2])
        ellipse = overlay(view, "velocity_ellipse").points - lesson.robot.task_point(lesson.q)
        a = analyze(J)
        radii = np.linalg.norm(ellipse, axis=1)
        assert radii.max() <= a.singular_values[0] + 1e-12
        assert radii.min() >= a.singular_values[-1] - 1e-3


def test_planar_extremes_match_closed_form() -> None:
    """κ_min and μ_max of planar2 agree with a dense grid of analyze() and with μ_max = l1·l2."""
    kappa_min, q_k, mu_max, q_mu = planar_extremes((1.0, 0.8))
    assert mu_max == pytest.approx(0.8, abs=1e-9)
    assert abs(math.degrees(q_mu[1])) == pytest.approx(90.0, abs=1e-3)
    from jacobian_tutor.lessons.robots import load

    arm = load("planar2")
    grid = np.linspace(0.01, math.pi - 0.01, 3001)
    kappas = [analyze(arm.task_jacobian([0.0, t])).condition_number for t in grid]
    assert min(kappas) - 1e-5 < kappa_min <= min(kappas)
    assert analyze(arm.task_jacobian(q_k)).condition_number == pytest.approx(kappa_min)


def test_kappa_check_planar2() -> None:
    """Planar2: the κ target sits just above the reachable minimum; a posture near the best
    θ2 passes, others fail with how far they are."""
    lesson = make("manipulability", "planar2")
    assert lesson.kappa_min == pytest.approx(1.1902, abs=1e-4)
    assert lesson.kappa_min < lesson.kappa_target <= 1.05 * lesson.kappa_min
    for theta2 in (90.0, 0.0, 170.0):
        lesson.set_joints(np.radians([10.0, theta2]))
        lesson.press("check_kappa")
        c = check(lesson.view(), "kappa")
        assert not c.passed and "above the target" in c.feedback
    lesson.set_joints(np.radians([-40.0, -134.6]))
    lesson.press("check_kappa")
    assert check(lesson.view(), "kappa").passed


def test_mu_check_planar2() -> None:
    """Planar2: μ ≥ 98 % of l1·l2 passes at θ2 = ±90°; elsewhere it fails, saying how far,
    without stating μ_max."""
    lesson = make("manipulability", "planar2")
    for theta2 in (60.0, 0.0, -150.0):
        lesson.set_joints(np.radians([0.0, theta2]))
        lesson.press("check_mu")
        c = check(lesson.view(), "mu")
        assert not c.passed and "%" in c.feedback and "0.800" not in c.feedback
    lesson.set_joints(np.radians([25.0, -89.0]))
    lesson.press("check_mu")
    c = check(lesson.view(), "mu")
    assert c.passed and "μ_max = 0.800" in c.feedback


def test_planar3_checks_reachable() -> None:
    """Planar3: both targets are reached at the computed optimal postures, not at the start."""
    lesson = make("manipulability", "planar3")
    lesson.press("check_kappa")
    lesson.press("check_mu")
    assert not any(c.passed for c in lesson.view().checks)
    lesson.set_joints(lesson.q_kappa)
    lesson.press("check_kappa")
    lesson.set_joints(lesson.q_mu)
    lesson.press("check_mu")
    assert all(c.passed for c in lesson.view().checks if c.name in ("kappa", "mu"))


# Postures where κ(J_v) < 1.5, found offline by minimising κ (1.08 and 1.12).
SPATIAL_GOOD = {
    "ur5": [0.0, -0.7825, 2.391, 1.6261, -2.8561, 0.0],
    "panda": [0.0685, 1.1746, 0.0, -2.4737, 0.0, 0.6418, 1.8989],
}


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_spatial_kappa_check_and_parts(robot: str) -> None:
    """Spatial arms: the κ(J_v) check fails at home and passes at a known posture; the part
    choice switches the ellipsoid to J_ω; μ and κ of the full J change with the length unit."""
    lesson = make("manipulability", robot)
    lesson.press("check_kappa")
    assert not check(lesson.view(), "kappa").passed
    with pytest.raises(InputError):
        lesson.press("check_mu")
    view = lesson.view()
    J = lesson.robot.jacobian(lesson.q)
    scale = lesson.part_scale()  # round, stated in the panel, < 1 so it never hides the arm
    assert scale < 1.0 and readout(view, "part_scale").text == f"1 m/s drawn as {scale:g} m"
    assert np.allclose(
        overlay(view, "velocity_ellipsoid").axes, scale * analyze(J[:3]).ellipsoid_axes
    )
    assert readout(view, "kappa_m").value != pytest.approx(readout(view, "kappa_mm").value)
    assert readout(view, "mu_m").value != pytest.approx(readout(view, "mu_mm").value)
    lesson.set_control("part", "rotational (ω)")
    axes = overlay(lesson.view(), "velocity_ellipsoid").axes
    assert np.allclose(axes, lesson.part_scale() * analyze(J[3:]).ellipsoid_axes)
    lesson.set_joints(SPATIAL_GOOD[robot])
    lesson.press("check_kappa")
    assert check(lesson.view(), "kappa").passed


# -- 6. task-space control ---------------------------------------------------------------


def offset_target(lesson: Any, d: float = 0.01) -> np.ndarray:
    """T_world_target: the current hand pose moved d metres along x and turned d rad."""
    import pinocchio as pin

    T = lesson.robot.fk(lesson.q)
    T[:3, :3] = T[:3, :3] @ pin.exp3(np.array([d, 0.0, 0.0]))
    T[:3, 3] += (d, 0.0, 0.0)
    return T


@pytest.mark.parametrize("robot", ["panda", "ur5"])
@pytest.mark.parametrize("kdt", [0.5, 1.0, 1.5, 1.9, 2.1, 2.5])
def test_discrete_theory_matches_simulation(robot: str, kdt: float) -> None:
    """Near the goal with pinv the error contracts by |1 − Kp·Δt| per step (so the loop is
    stable iff Kp·Δt < 2), measured on the lesson's own steps."""
    lesson = make("task-space-control", robot)
    lesson.set_control("dt", 0.05)
    lesson.set_control("kp", kdt / 0.05)
    lesson.set_target(offset_target(lesson, 1e-3))
    e = [lesson.e_norm]
    for _ in range(3):
        lesson.press("step")
        e.append(lesson.e_norm)
    ratios = np.array(e[1:]) / np.array(e[:-1])
    assert np.allclose(ratios, abs(1 - kdt), atol=0.01)
    assert simulated_factor(lesson.robot, lesson.robot.neutral(), kdt / 0.05, 0.05) == (
        pytest.approx(abs(1 - kdt), abs=0.01)
    )


def run(lesson: Any, ticks: int = 400) -> int:
    """Tick at 20 Hz until the lesson stops animating; returns the ticks used."""
    for i in range(ticks):
        if not lesson.animating():
            return i
        lesson.tick(0.05)
    return ticks


def test_converges_for_small_gain() -> None:
    """Kp·Δt = 0.5: Run converges; the plotted ‖e‖ falls monotonically to below 1e-4."""
    lesson = make("task-space-control", "panda")
    lesson.set_control("dt", 0.05)
    lesson.set_control("kp", 10.0)
    lesson.set_target(offset_target(lesson, 0.02))
    lesson.set_control("run", True)
    assert lesson.animating()
    run(lesson)
    view = lesson.view()
    assert not lesson.animating() and lesson.status == "converged"
    y = next(p for p in view.plots if p.name == "error").series[0].y
    assert y[-1] < 1e-4 and np.all(np.diff(y) < 0)
    assert any(m.level == "success" for m in view.messages)


def factor_predicted(lesson: Any) -> Any:
    """``lesson`` (task-space-control) with this round's step factor and the trend committed:
    its regime note and factor readout are hidden until then."""
    if not lesson.trend.revealed:
        choose_option(lesson, "trend")
    lesson.set_control("step_factor_answer", "0.123")
    lesson.press("check_step_factor")
    assert lesson.factor_prediction.revealed
    return lesson


def test_the_regime_note_waits_for_the_step_factor_prediction() -> None:
    """Issue 19: with the sliders set to the round's Kp and Δt, the regime note stated
    |1 − Kp·Δt| before "e_(k+1) = (?)·e_k" was committed. Now it is named "regime" and
    hidden by declaration until the round is committed, in every round; it is back after."""
    lesson = make("task-space-control", "panda")

    def at_round_numbers() -> str:
        kp, dt = lesson.factor_case()
        lesson.set_control("dt", dt)
        lesson.set_control("kp", kp)
        return f"{abs(1 - kp * dt):.3f}"

    for _ in range(5):  # every round, uncommitted
        magnitude = at_round_numbers()
        view = lesson.view()
        texts = [m.text for m in view.messages] + [r.text for r in view.readouts]
        assert not any(magnitude in t for t in texts), (lesson.factor_case(), texts)
        lesson.press("new_step_factor")
    for _ in range(5):  # committed: the note is back, in the sliders' numbers
        magnitude = at_round_numbers()
        factor_predicted(lesson)
        notes = [m for m in lesson.view().messages if m.name == "regime"]
        assert len(notes) == 1 and magnitude in notes[0].text, notes
        lesson.press("new_step_factor")


def test_diverges_for_large_gain() -> None:
    """Kp·Δt = 2.5: a warning says each step overshoots; the plotted ‖e‖ grows and the run
    stops as diverged."""
    lesson = factor_predicted(make("task-space-control", "panda"))
    lesson.set_control("dt", 0.05)
    lesson.set_control("kp", 50.0)
    lesson.set_target(offset_target(lesson, 0.01))
    view = lesson.view()
    assert any(m.level == "warning" and "|1 − Kp·Δt| = 1.500 > 1" in m.text for m in view.messages)
    lesson.set_control("run", True)
    run(lesson)
    view = lesson.view()
    assert lesson.status == "diverged" and not lesson.animating()
    assert any(m.level == "error" and "diverged" in m.text for m in view.messages)
    plot = next(p for p in view.plots if p.name == "error")
    y = plot.series[0].y
    assert y[-1] > 2 * y[0] and np.all(np.diff(y) > 0)
    assert np.all(lesson.robot.lower <= lesson.q) and np.all(lesson.q <= lesson.robot.upper)
    assert_finite(view)


def test_tick_uses_simulated_dt() -> None:
    """tick(dt) does as many steps of the lesson's Δt as fit (at most a few), and the plot's
    x axis is simulated time."""
    lesson = make("task-space-control", "panda")
    lesson.set_control("dt", 0.02)
    lesson.set_control("run", True)
    lesson.tick(0.05)
    assert lesson.steps == 2
    lesson.tick(0.05)  # 0.01 s left over + 0.05
    assert lesson.steps == 5
    lesson.tick(5.0)
    assert lesson.steps == 5 + MAX_STEPS_PER_TICK
    x = next(p for p in lesson.view().plots if p.name == "error").x
    assert x[-1] == pytest.approx(lesson.steps * 0.02)
    lesson.set_control("run", False)
    assert not lesson.tick(1.0) and lesson.steps == 0  # restarted, not stepping


def test_target_move_resets_plot_and_ideal_curve() -> None:
    """Moving the target restarts the plot at t = 0 with ‖e₀‖; the ideal series is
    e^(−Kp t)·‖e₀‖."""
    lesson = make("task-space-control", "panda")
    for _ in range(10):
        lesson.press("step")
    lesson.set_target(offset_target(lesson, 0.05))
    plot = next(p for p in lesson.view().plots if p.name == "error")
    assert plot.x.tolist() == [0.0]
    for _ in range(4):
        lesson.press("step")
    plot = next(p for p in lesson.view().plots if p.name == "error")
    e0 = plot.series[0].y[0]
    assert np.allclose(plot.series[1].y, e0 * np.exp(-lesson.kp * plot.x))
    assert np.allclose(plot.series[2].y, e0 * abs(1 - lesson.kp * lesson.dt_sim) ** np.arange(5))


def test_nullspace_term_keeps_hand_and_nears_home() -> None:
    """Panda: with the null-space term the hand still converges, and the arm ends nearer home."""
    finals = []
    for on in (False, True):
        lesson = make("task-space-control", "panda")
        lesson.set_control("nullspace", on)
        lesson.set_control("run", True)
        run(lesson, 2000)
        assert lesson.status == "converged"
        finals.append(np.linalg.norm(lesson.q - lesson.q_home))
    assert finals[1] < finals[0]


@pytest.mark.parametrize(
    ("answer", "ok"),
    [("40", False), ("2/dt", False), ("2/0.05", False), ("40 1/s", False), ("39.5", True),
     ("39.9 1/s", True), ("0.99*2/dt", True), ("39.2", True),
     ("44", False), ("41", False), ("40.5", False), ("37", False), ("36", False),
     ("20", False), ("50", False), ("45", False), ("-40", False), ("abc", False),
     ("", False), ("__import__('os')", False), ("1e400", False)],
)  # fmt: skip
def test_largest_stable_kp_exercise(answer: str, ok: bool) -> None:
    """Right only from 2 % below 2/Δt up to, not including, 2/Δt: Kp = 44 (factor 1.20) was
    marked Right inside a ±10 % window while its own message said the factor was 1.20; 36
    is stable but not the largest; 2/Δt itself (issue 19: accepted before) is the edge,
    where the error keeps its size. Typing alone gives no verdict; the Check button does."""
    lesson = make("task-space-control", "panda")
    lesson.set_control("kp_answer", answer)
    assert not check(lesson.view(), "kp_max").feedback  # no verdict while typing
    lesson.press("check_kp")
    c = check(lesson.view(), "kp_max")
    assert c.passed is ok and c.last is ok and c.feedback
    assert DT_EXERCISE == 0.05
    if answer in ("44", "41", "40.5", "50", "45"):
        assert "Too large" in c.feedback and "grows" in c.feedback
        factor = abs(1 - float(answer) * DT_EXERCISE)
        assert f"|1 − Kp·Δt| = {factor:.3f}" in c.feedback
    if answer in ("36", "37", "20"):
        assert "not the largest" in c.feedback
    if answer in ("40", "2/dt", "2/0.05", "40 1/s"):
        assert "That is the edge" in c.feedback and "keeps its size" in c.feedback


def test_kp_dt_2_is_not_called_oscillating_down() -> None:
    """At Kp·Δt = 2 the note said "|1 − Kp·Δt| = 1.00 < 1: it oscillates down"."""
    lesson = factor_predicted(make("task-space-control", "panda"))
    lesson.set_control("dt", 0.05)
    lesson.set_control("kp", 40.0)
    texts = [m.text for m in lesson.view().messages]
    assert not any("< 1" in t for t in texts), texts
    assert any("Kp·Δt = 2: |1 − Kp·Δt| = 1" in t for t in texts), texts


@pytest.mark.parametrize("robot", ["panda", "ur5"])
def test_the_suggested_kp_experiment_does_what_the_feedback_says(robot: str) -> None:
    """ "Try it: run with Kp = 38" diverged on the Panda from the default target: the linear
    analysis holds near the goal only. The feedback now says so and suggests a target a few
    cm away, where 0.9·2/Δt settles and 1.1·2/Δt diverges (simulated here)."""
    lesson = make("task-space-control", robot)
    lesson.set_control("kp_answer", "39.5")
    lesson.press("check_kp")
    fb = check(lesson.view(), "kp_max").feedback
    assert "near the goal" in fb and "Kp = 36 settles, 44 diverges" in fb
    for kp, status in ((36.0, "converged"), (44.0, "diverged")):
        trial = make("task-space-control", robot)
        T = trial.robot.fk(trial.q).copy()
        T[:3, 3] += (0.03, -0.03, 0.03)
        trial.set_target(T)
        trial.set_control("dt", DT_EXERCISE)
        trial.set_control("kp", kp)
        trial.set_control("run", True)
        for _ in range(3000):
            if not trial.animating():
                break
            trial.sim_step()
        assert trial.status == status, (robot, kp, trial.status)


def test_nullspace_toggle_says_why_it_does_nothing_from_home_and_matters_elsewhere() -> None:
    """From home the null-space toggle changed nothing and the lesson said nothing. Now a
    note says why and what to try; after moving q3 the toggle ends closer to home."""
    lesson = make("task-space-control", "panda")
    lesson.set_control("nullspace", True)
    assert any("minimum-norm" in m.text for m in lesson.view().messages)
    finals = []
    for on in (False, True):
        trial = make("task-space-control", "panda")
        q = trial.q.copy()
        q[2] += math.radians(45.0)
        trial.set_joints(q)
        trial.set_control("nullspace", on)
        assert not any("minimum-norm" in m.text for m in trial.view().messages)
        trial.set_control("run", True)
        run(trial, 2000)
        assert trial.status == "converged"
        finals.append(float(np.linalg.norm(trial.q - trial.q_home)))
    assert finals[1] < finals[0] - 0.05, finals


def test_set_target_accepts_rigid_transforms() -> None:
    """A rigid target is taken (re-orthonormalised) and shown where the gizmo should be."""
    lesson = make("task-space-control", "ur5")
    T = offset_target(lesson, 0.1)
    T[:3, :3] += 1e-8
    lesson.set_target(T)
    R = lesson.view().target[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-14) and np.allclose(R, T[:3, :3], atol=1e-7)


# -- 7. screw axes -----------------------------------------------------------------------

AXIS_COLUMN = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}


@pytest.mark.parametrize("robot", ["ur5", "panda", "planar3"])
@pytest.mark.parametrize("frame", FRAMES)
def test_drawn_axes_pass_through_joints(robot: str, frame: str) -> None:
    """Each drawn axis (from J_s, or Ad_T·J_b) passes through its joint's world origin along
    the joint's axis, within 1e-9."""
    lesson = make("screw-axes", robot)
    lesson.set_control("frame", frame)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = lesson.robot.random_configuration(rng)
        lesson.set_joints(q)
        view = lesson.view()
        poses = lesson.robot.joint_poses(q)
        joints = list(lesson.robot.model.joints)[1:]
        for i, (T, joint) in enumerate(zip(poses, joints, strict=True)):
            a, b = overlay(view, f"axis{i + 1}").points
            d = (b - a) / np.linalg.norm(b - a)
            z = T[:3, AXIS_COLUMN[joint.shortname()]]
            assert np.linalg.norm(np.cross(d, z)) < 1e-9
            assert np.linalg.norm(np.cross(T[:3, 3] - a, d)) < 1e-9
            arrow = overlay(view, f"S{i + 1}")
            assert arrow.label == f"S{i + 1}"
            assert np.linalg.norm(np.cross(arrow.vector, z)) < 1e-9


def test_screw_axis_line_worked_example() -> None:
    """A z-axis through (1, 2, 5): v = −ω × r = (2, −1, 0), the line point is (1, 2, 0)."""
    r0, w = screw_axis_line(np.array([0.0, 0.0, 1.0, 2.0, -1.0, 0.0]))
    assert np.allclose(r0, [1.0, 2.0, 0.0]) and np.allclose(w, [0.0, 0.0, 1.0])
    rng = np.random.default_rng(4)
    for _ in range(10):
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        r = rng.normal(size=3)
        r0, _ = screw_axis_line(np.concatenate([w, -np.cross(w, r)]))
        assert abs(r0 @ w) < 1e-12 and np.allclose(np.cross(r - r0, w), 0.0)


def test_adjoint_matches_pinocchio(panda: Any) -> None:
    """Ad_T in [ω; v] order equals pinocchio's SE3 action with its blocks swapped, and
    J_s = Ad_T_world_ee · J_b."""
    import pinocchio as pin

    rng = np.random.default_rng(5)
    q = panda.random_configuration(rng)
    T = panda.fk(q)
    P = np.array(pin.SE3(T).action)  # (6, 6) on [v; ω]
    swap = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])
    assert np.allclose(adjoint(T), swap @ P @ swap)
    assert np.allclose(adjoint(T) @ panda.body_jacobian(q), panda.space_jacobian(q))


@pytest.mark.parametrize(("robot", "dependent"), [("ur5", {3, 5}), ("panda", {1, 3, 5})])
def test_singular_posture_rank_and_highlight(robot: str, dependent: set[int]) -> None:
    """The singular-posture button drops rank J_s below 6 (UR5 wrist q5 = 0, Panda elbow) and
    reddens the axes that became dependent (UR5: 4 and 6; Panda: 2, 4 and 6)."""
    lesson = make("screw-axes", robot)
    lesson.restore_passed("rank")  # the rank readout shows once the rank was found
    assert readout(lesson.view(), "rank_sel").value == 6
    choose_option(lesson, "align")  # σ_min waits for the axes prediction (it goes there)
    lesson.set_joints(lesson.robot.neutral())
    lesson.press("singular")
    view = lesson.view()
    J_s = lesson.robot.space_jacobian(lesson.q)
    assert analyze(J_s).rank < 6 and readout(view, "rank_sel").value < 6
    assert readout(view, "sigma_min_sel").value < 1e-9
    heavy = {i for i, w in enumerate(lesson.weights()) if w > 0.4}
    assert heavy == dependent
    red = {i for i in range(lesson.robot.nq) if overlay(view, f"S{i + 1}").color[0] > 0.5}
    assert red == dependent
    if robot == "ur5":
        assert lesson.q[4] == 0.0
        w4, w6 = J_s[:3, 3], J_s[:3, 5]
        assert np.linalg.norm(np.cross(w4, w6)) < 1e-12
    rng = np.random.default_rng(8)
    for _ in range(5):  # from any posture, the button lands on a singularity
        lesson.set_joints(lesson.robot.random_configuration(rng))
        lesson.press("singular")
        assert analyze(lesson.robot.space_jacobian(lesson.q)).rank < 6


def test_planar3_stretched_rank() -> None:
    """Planar3 stretched: J_s (6×3) has rank 2 and the body view has the same rank."""
    lesson = make("screw-axes", "planar3")
    lesson.restore_passed("rank")  # the rank readout shows once the rank was found
    lesson.press("singular")
    assert readout(lesson.view(), "rank_sel").value == 2
    lesson.set_control("frame", FRAMES[1])
    assert readout(lesson.view(), "rank_sel").value == 2


@pytest.mark.parametrize("robot", ["ur5", "panda", "planar3"])
def test_quiz(robot: str) -> None:
    """The aligned-axes question: the right option passes, the placeholder and wrong ones fail."""
    _, options, answer, _ = QUIZ[robot]
    for option in options:
        lesson = make("screw-axes", robot)
        lesson.set_control("quiz", option)
        lesson.press("check_quiz")
        c = check(lesson.view(), "quiz")
        assert c.passed is (option == answer) and c.feedback
        assert (option != PICK) or "Choose" in c.feedback


@pytest.mark.parametrize("robot", ["ur5", "panda", "planar3"])
def test_rank_exercise(robot: str) -> None:
    """The typed rank of J_s is checked against analyze() at the current posture, at home and
    at the singular posture (once the axes prediction is committed: it waits for that)."""
    lesson = make("screw-axes", robot)
    choose_option(lesson, "align")  # committing goes to the singular posture: back home
    lesson.set_joints(lesson.robot.neutral())
    for press_singular in (False, True):
        if press_singular:
            lesson.press("singular")
        rank = analyze(lesson.robot.space_jacobian(lesson.q)).rank
        lesson.passed.clear()
        for text in (str(rank + 1), str(rank - 1), f"{rank}.5", "abc", "", "rank"):
            lesson.set_control("rank_answer", text)
            lesson.press("check_rank")
            assert not check(lesson.view(), "rank").passed, text
        lesson.set_control("rank_answer", f" {rank} ")
        lesson.press("check_rank")
        assert check(lesson.view(), "rank").passed


@pytest.mark.parametrize("robot", ["ur5", "panda", "planar3"])
def test_row_orders_explained(robot: str) -> None:
    """The tables show J_s as [ω; v] and robot.jacobian as [v; ω]; the ω blocks agree and
    pinocchio's v is v_s + ω × p_ee (readouts ≈ 0)."""
    lesson = make("screw-axes", robot)
    rng = np.random.default_rng(6)
    lesson.set_joints(lesson.robot.random_configuration(rng))
    view = lesson.view()
    mr, pin_table = (m.text for m in view.messages[:2])
    assert [line.split("|")[1].strip() for line in mr.splitlines()[4:]] == [
        "ω_x", "ω_y", "ω_z", "v_x", "v_y", "v_z"]  # fmt: skip
    assert [line.split("|")[1].strip() for line in pin_table.splitlines()[4:]] == [
        "v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z"]  # fmt: skip
    assert readout(view, "lwa_check").value < 1e-12
    assert readout(view, "ad_check").value < 1e-12
    J_s, J = lesson.robot.space_jacobian(lesson.q), lesson.robot.jacobian(lesson.q)
    assert np.allclose(J_s[:3], J[3:])


def test_body_and_space_draw_the_same_lines() -> None:
    """Switching space ↔ body changes the table's numbers but not the drawn axis lines."""
    lesson = make("screw-axes", "ur5")
    lesson.set_joints([0.3, -1.0, 1.2, -0.5, 0.7, 0.2])
    space = lesson.view()
    lesson.set_control("frame", FRAMES[1])
    body = lesson.view()
    for i in range(6):
        assert np.allclose(overlay(space, f"axis{i + 1}").points,
                           overlay(body, f"axis{i + 1}").points, atol=1e-12)  # fmt: skip
    assert space.messages[0].text != body.messages[0].text
    assert any(o.name == "ee_z" for o in body.overlays)


def test_lessons_b_import_no_viser() -> None:
    """The three lesson modules contain no viser import."""
    import inspect

    import jacobian_tutor.lessons.topics.manipulability.lesson
    import jacobian_tutor.lessons.topics.screw_axes
    import jacobian_tutor.lessons.topics.task_space_control

    for module in (
        jacobian_tutor.lessons.topics.manipulability.lesson,
        jacobian_tutor.lessons.topics.screw_axes,
        jacobian_tutor.lessons.topics.task_space_control,
    ):
        assert "import viser" not in inspect.getsource(module)
        assert "from viser" not in inspect.getsource(module)
