r"""Lesson ``nullspace``: redundancy, and motion that the end effector does not feel.

With more joints than task rows, :math:`\dot\theta = J^{+}\nu + (I - J^{+}J)\,\dot\theta_0`
(:func:`lessons.control.pinv_rates`) tracks the task with :math:`J^{+}\nu` while the
projected preference :math:`N\dot\theta_0`, :math:`N = I - J^{+}J`, moves the rest of the
arm: :math:`JN = 0`, so it adds no end-effector velocity. Tasks: the tip position (x, y)
of the 3-link planar arm (J is 2×3), the full pose of the Panda (J is 6×7).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.analysis import analyze, norm
from jacobian_tutor.lessons.control import pinv_of, pose_error_of
from jacobian_tutor.lessons.exercises import MultipleChoice, Verdict
from jacobian_tutor.lessons.exercises.units import NO_UNIT
from jacobian_tutor.lessons.framework import (
    HIDDEN,
    SIM_T,
    Choice,
    History,
    Lesson,
    Message,
    Points,
    Polyline,
    Question,
    Readout,
    Slider,
    Task,
    fmt,
    fmt_vector,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.inputs import as_transform
from jacobian_tutor.lessons.framework.question import short
from jacobian_tutor.lessons.framework.view import TargetSpec
from jacobian_tutor.lessons.robots import Posture, planar_pose
from jacobian_tutor.lessons.topics.nullspace.predictions import (
    WHY_CHOICE,
    check_null,
    check_still,
    columns_from_points,
    joint_points,
    matrix_text,
    null_case,
    null_revealed,
    null_size,
    null_size_choice,
    panda_task,
    points_text,
    still_pose,
    still_revealed,
)
from jacobian_tutor.lessons.topics.nullspace.redundancy import (
    central_gradient,
    elbow_distance,
    elbow_position,
    hold_pose,
    joint_limit_cost,
    null_direction_of,
    null_space_rates,
    step_on_task,
    task_analysis,
    task_error_at,
    task_jacobian_at,
)
from jacobian_tutor.lessons.types import Array

ANY_MULTIPLE = "rad/s, any multiple"  # rates that hold the hand still: any scale of them does

OBJECTIVES = (
    "none",
    "joint-limit avoidance",
    "maximize manipulability",
    "keep elbow away from obstacle",
)
# What the plot and readout show for each objective (with "none": μ, not optimized).
OBJECTIVE_LABELS = (
    "μ (not optimized)",
    "Σ((q − q_mid)/range)²",
    "μ = √det(JJᵀ)",
    "elbow–obstacle distance [m]",
)
OBSTACLE = {"planar3": (1.1, 0.1, 0.0), "panda": (-0.2, 0.15, 0.7)}  # default, m (off symmetry)
SUBSTEP = 0.01  # s
MAX_SECONDARY = 2.0  # rad/s: ‖θ̇₀‖ is clipped to this
HOLD = 1e-6  # m (the Panda: m and rad): ‖e‖ and drift below it, the end effector holds
G, O = "Null space", "Obstacle"  # control groups


def _planar(lesson: Nullspace) -> bool:
    return lesson.robot.planar


def _spatial(lesson: Nullspace) -> bool:
    return not lesson.robot.planar


def _reach(lesson: Nullspace) -> float:
    """The obstacle's x, y range (m) either side of the base."""
    return 2.4 if lesson.robot.planar else 0.8


class Nullspace(Lesson):
    """Hold the target with J⁺ν; move the rest of the arm with N θ̇₀."""

    id = "nullspace"
    title = "Redundancy and null-space motion"
    goal = (
        "Move a redundant arm without moving its end effector, and use that for a secondary goal."
    )
    robots = ("planar3", "panda")
    own_arm = False  # its obstacle is set per robot, and it needs a redundant arm
    prerequisites = ("velocity-control",)
    plot_clock = SIM_T  # the σ/μ history too: one clock beside the run's plots
    substep = SUBSTEP  # a loaded server gives whole substeps (app.pacing)
    panel_shows = ("ellipse", "sigma", "kappa", "rank", "mu")  # no det J: J is not square
    shared_checks = frozenset({"why"})  # the reason is the same on both arms
    text = r"""
The arm has more joints than its task needs (3 joints for the tip's x, y; the Panda has 7
for a 6-D pose), so many joint motions leave the end effector still: the **null space**
of J. Each tick the arm runs **θ̇ = J⁺ ν + (I − J⁺J) θ̇₀** with ν = Kp e, where
J⁺ = Jᵀ(JJᵀ)⁻¹ for a full-row-rank J and θ̇₀ is any preferred joint motion.

**Do.**
1. Move the **null-space jog** slider: θ̇₀ = jog · n, n the null direction of J. The arm
   folds and swings, the end effector stays on the target. Readout ‖J N θ̇₀‖ ≈ 0.
2. Pick a **secondary objective**: θ̇₀ = k ∇φ climbs its gradient (joint-limit avoidance
   lowers Σ((q − q_mid)/range)², manipulability raises μ = √det(JJᵀ), the obstacle option
   pushes the elbow away). Watch its plot change while the tip does not.
3. Drag the target: the task part J⁺ν follows it, the null part keeps working.

A finite step bends off the curved set of postures that hold the target (J N = 0 only to
first order), so after each step the tutor re-projects with a Newton step
q ← q + J⁺e; the drift readout stays below 1e-6.

**Predict first** (3-link arm). Under **Predict the null direction** a 2×3 J is given
(the planar arm's tip J has this shape). Find a joint-rate direction n that moves no tip coordinate,
J n = 0, and type it (any nonzero multiple counts): n is perpendicular to both rows of J.
The tutor says what J·(your answer) is, then shows the exercise's null direction.

**Predict, at a pose** (3-link arm). The tutor names a pose by its joint positions and
asks for joint rates that keep the hand still there, without giving J: column i of J is
ẑ × (p_hand − p_i) = (−(y_hand − y_i), x_hand − x_i), the hand's velocity when joint i alone
turns at 1 rad/s. Rates that are wrong are told J·(your rates), the hand velocity they would
make; committing puts the arm in that pose, where the jog moves it along your n.

**Predict, on the Panda.** Its J is 6×7. How many independent joint motions keep the
hand's whole pose still, J θ̇ = 0? (New rounds ask for other tasks: the position only, the
direction the gripper points.) Committing shows the singular values of the task's rows of
J and, for the whole pose, the one direction n the jog moves along.
"""

    jog = Slider("Null-space jog (rate along n)", -1.0, 1.0, 0.01, 0.0, "rad/s", group=G)
    objective = Choice(
        "Secondary objective", OBJECTIVES, group=G, then=lambda self: self._new_objective()
    )
    gain = Slider("Objective gain k", 0.0, 20.0, 0.1, 5.0, group=G)
    kp = Slider("Task gain Kp", 0.5, 20.0, 0.1, 5.0, "1/s", group=G)
    obstacle_x = Slider("Obstacle x", lambda s: -_reach(s), _reach, 0.01, 0.0, "m", group=O)
    obstacle_y = Slider("Obstacle y", lambda s: -_reach(s), _reach, 0.01, 0.0, "m", group=O)
    obstacle_z = Slider("Obstacle z", 0.0, 1.2, 0.01, 0.0, "m", group=O, when=_spatial)
    held = Task("Moved the arm while the end effector stayed put")
    why = Question(
        "Why does the tip not move?", "Check the reason", "Explained why the tip does not move",
        group="Exercise", check="why", field="why", retry=True, choice=WHY_CHOICE,
    )  # fmt: skip
    null_direction = Question(
        lambda self: f"a direction n with J n = 0, J = {self.null_case_text()}",
        "Check my prediction", "Predicted the null-space direction of a 2×3 J",
        placeholder="3 numbers", group="Predict the null direction", new_label="New numbers",
        check="null_direction", field="null_direction_answer", when=_planar,
        judge=lambda self: self._check_null(), reveal=lambda self: self._reveal_null(),
        unit=NO_UNIT, expected=lambda self: np.cross(*self.null_case()), hides=("ex_null",),
        answer=lambda self: f"n ∥ r1 × r2 = {short(np.cross(*self.null_case()))}",
    )  # fmt: skip
    # On the 3-link arm: the rates that hold the hand still at a named pose (J not given).
    hold_still = Question(
        lambda self: f"rates (θ̇1, θ̇2, θ̇3) that hold the hand still at {self.still_text()}",
        "Check the rates", "Predicted rates that hold the hand still at a pose",
        placeholder="3 numbers, rad/s", group="Predict: hold the hand still",
        new_label="New pose", check="hold_still", field="hold_still_answer", when=_planar,
        judge=lambda self: self._check_still(), reveal=lambda self: self._reveal_still(),
        unit=ANY_MULTIPLE, expected=lambda self: self.still_n(),
        answer=lambda self: f"θ̇ ∥ r1 × r2 = {short(self.still_n())}",
        # the live n of the arm gives it away once the arm is put in the named pose
        hides=("still_n", "still_J", "null_direction"),
    )  # fmt: skip

    # On the Panda: how many independent joint motions keep a task (J 6×7: the pose, 1).
    null_size = Question(
        lambda self: f"How many independent joint motions keep the hand's {self.size_task()}?",
        "Check my prediction", "Predicted the size of the Panda's null space for a task",
        group="Predict: the null space's size", check="null_size", field="null_size_answer",
        when=_spatial, choice=lambda self: self.size_choice(),
        reveal=lambda self: self._reveal_size(),
    )  # fmt: skip

    def setup(self) -> None:
        self.obstacle_x, self.obstacle_y, self.obstacle_z = OBSTACLE[self.robot.name]
        self.n_prev = np.zeros(self.robot.nq)
        self.t_sim, self.drift, self.moved = 0.0, 0.0, 0.0
        self.at_limit: list[int] = []  # joints at a limit after the last tick
        self.history = History([self.label])
        self.T_target = hold_pose(self.robot, self.q)
        self.messages: list[Message] = []

    @property
    def obstacle(self) -> Array:
        """The obstacle's position (3,) m (z = 0 on a planar arm)."""
        return np.array([self.obstacle_x, self.obstacle_y, self.obstacle_z])

    def target_spec(self) -> TargetSpec:
        return TargetSpec(planar=self.robot.planar, scale=0.2 if self.robot.planar else 0.15)

    # -- inputs ---------------------------------------------------------------------------
    def _new_objective(self) -> None:
        """Another objective: its plot starts empty."""
        self.history = History([self.label])

    def still_points(self) -> Array:
        """This round's pose of the hold-the-hand prediction: joint and hand positions (4, 2)."""
        return joint_points(self.robot.link_lengths, self.still_q())

    def still_q(self) -> Array:
        """This round's named pose (3,) in radians, drawn per student."""
        asked = self.hold_still
        return still_pose(asked.round, asked.rng(), tuple(self.robot.link_lengths))

    def still_text(self) -> str:
        """``joint 1 (0, 0), …, hand (1.6, 0.8)``."""
        return points_text(self.still_points())

    def still_n(self) -> Array:
        """r1 × r2 (3,) of J at this round's named pose: the rates that hold the hand still."""
        J = columns_from_points(self.still_points())
        return np.asarray(np.round(np.cross(J[0], J[1]), 9) + 0.0, dtype=float)

    def _check_still(self) -> Verdict:
        """Rates with J θ̇ = 0 at the named pose; when wrong, J·(rates): the hand's velocity."""
        return check_still(self.hold_still.answer, self.still_points())

    def _reveal_still(self) -> str:
        """Committed: the arm goes to the named pose; the tutor shows J and its n there."""
        text = still_revealed(self.still_points())
        self.set_joints(self.still_q())
        return text

    def null_case(self) -> Array:
        """This round's 2×3 J of the null-direction prediction."""
        asked = self.null_direction
        return null_case(asked.round, asked.rng())  # (2, 3), drawn per student

    def null_case_text(self) -> str:
        """``[1 0 1; 0 1 1]``."""
        return matrix_text(self.null_case())

    def size_round(self) -> int:
        """The null-size question's round."""
        return int(self.null_size.round)

    def size_task(self) -> str:
        """This round's task of the null-size question, in words."""
        return panda_task(self.size_round())[0].removeprefix("its ")

    def size_choice(self) -> MultipleChoice:
        """The null-size question at the arm's pose (the local J's rows the task holds)."""
        J = task_jacobian_at(self.robot.posture(self.q))
        return null_size_choice(J, self.size_round())

    def _reveal_size(self) -> str:
        """Committed: how to see it (the whole pose: the jog moves along the one n)."""
        p = self.robot.posture(self.q)
        words, rows = panda_task(self.size_round())
        dim, _ = null_size(task_jacobian_at(p), rows)
        if len(rows) < 6:
            return (
                f" This lesson holds the whole pose (one free direction: the jog); with only "
                f"{words.split(' (')[0]} held, {dim} directions would be free."
            )
        n = null_direction_of(task_analysis(p), self.n_prev)
        return (
            f" See it: the null-space jog moves the arm along that one direction, n = "
            f"{fmt_vector(n, '.3f')} now (the null direction n readout), and the task error "
            f"stays {fmt(self.task_error())}."
        )

    def _check_null(self) -> Verdict:
        """A typed n with J n = 0; when wrong the tutor says what J·n is."""
        return check_null(self.null_direction.answer, self.null_case())

    def _reveal_null(self) -> str:
        """Committed: the exercise's null direction."""
        return null_revealed(self.null_case())

    def set_target(self, T_world_target: ArrayLike) -> None:
        """Move the target: planar arms use its x, y; the Panda its full pose."""
        limit = 3 * sum(self.robot.link_lengths) if self.robot.planar else 2.0
        T = as_transform("target", T_world_target, limit)
        self.T_target = planar_pose(T[:2, 3]) if self.robot.planar else T
        self.moved = 0.0

    def target(self) -> Array:
        return self.T_target.copy()

    def posed(self) -> None:
        self.T_target = hold_pose(self.robot, self.q)
        self.moved = 0.0

    def animating(self) -> bool:
        return self.jog != 0.0 or self.objective != OBJECTIVES[0] or self.task_error() > 1e-9

    # -- the computation ------------------------------------------------------------------
    def task_error(self) -> float:
        """‖e‖ of the task toward the target (m; on the Panda a twist, m and rad mixed)."""
        return norm(self.task_e(self.robot.posture(self.q)))

    def task_e(self, p: Posture) -> Array:
        """The task's e (2,) or (6,) at posture ``p`` toward the target (read-only), kept
        with the posture: the step's rates and :meth:`task_error` start from the same one."""
        T = self.T_target

        def compute() -> Array:
            e = task_error_at(p, T)
            e.flags.writeable = False
            return e

        return p.memo(("task_e", T.tobytes()), compute)  # type: ignore[no-any-return]

    @property
    def label(self) -> str:
        """What the objective readout and plot show."""
        return OBJECTIVE_LABELS[OBJECTIVES.index(self.objective)]

    def objective_value(self, q: Array) -> float:
        """φ(q) of the chosen objective (the joint-limit cost; μ; the elbow's distance)."""
        if self.objective == OBJECTIVES[1]:
            return joint_limit_cost(self.robot, q)
        if self.objective == OBJECTIVES[3]:
            return elbow_distance(self.robot, q, self.obstacle)
        if np.array_equal(q, self.q):  # the panel's analysis at this q: one SVD for both
            return self.current_analysis().manipulability
        return analyze(self.robot.task_jacobian(q)).manipulability

    def gradient(self, p: Posture) -> Array:
        """∇φ (n,) of the objective at posture ``p`` (central differences, h = 1e-6); kept
        with the posture (it depends on q, the objective and the obstacle only)."""
        key = ("gradient", self.objective, self.obstacle.tobytes())
        return p.memo(key, lambda: central_gradient(self.objective_value, p.q, h=1e-6))  # type: ignore[no-any-return]

    def secondary(self, p: Posture, n: Array) -> Array:
        r"""θ̇₀ (n,) at posture ``p``: jog · n (``n`` the null direction there) plus k times
        the ascent direction of the objective, clipped to ``MAX_SECONDARY``."""
        qdot0 = self.jog * n
        if self.objective != OBJECTIVES[0]:
            grad = self.gradient(p)
            sign = -1.0 if self.objective == OBJECTIVES[1] else 1.0  # lower cost, else higher
            qdot0 = qdot0 + sign * self.gain * grad
        size = norm(qdot0)
        return qdot0 * (MAX_SECONDARY / size) if size > MAX_SECONDARY else qdot0

    def step(self, dt: float) -> bool:
        """Run the loop for ``dt`` s in substeps of ``SUBSTEP``; "held" once the joints moved
        0.3 rad with the hand still (the base samples the σ/μ history after the step)."""
        if dt == 0.0 or not self.animating():
            return False
        T_before, q = self.robot.posture(self.q).T, self.q.copy()
        n_sub = max(1, math.ceil(dt / SUBSTEP - 1e-9))
        for _ in range(n_sub):
            q = self.jog_step(q, dt / n_sub)
        self.moved += norm(q - self.q)
        self.q = q
        T_after = self.robot.posture(q).T
        self.drift = norm(T_after[:3, 3] - T_before[:3, 3])
        if not self.robot.planar:  # plus the turn (rad): the Panda's task is the whole pose
            self.drift += norm(pose_error_of(T_before, T_after)[3:])
        self.t_sim += dt
        self.at_limit = self.joints_at_limit(q)
        warning = self.limit_warning()
        self.messages = [Message("warning", warning)] if warning else []
        self.history.add(self.t_sim, {self.label: self.objective_value(q)})
        self.grade_hold()
        return True

    def grade_hold(self) -> None:
        """The "held" check from the measured task error the panel shows: joint motion
        counts only while the end effector is on its target (‖e‖ and the last step's drift
        below ``HOLD``); off it, the count starts over and a verdict already shown says
        the error now, as the panel does."""
        err = self.task_error()
        if err < HOLD and self.drift < HOLD:
            if self.moved > 0.3:
                text = (
                    f"Joints moved {self.moved:.2f} rad with the end effector on its target: "
                    f"task error ‖e‖ {fmt(err)}, drift {fmt(self.drift)} in the last step."
                )
                self.pass_check("held", True, text)
            return
        self.moved = 0.0
        if not self.feedback.get("held"):
            return
        why = (
            "a joint at its limit cut the null-space step (see the warning)"
            if self.at_limit
            else "the task part J⁺ν is bringing it back"
        )
        text = f"The end effector is off its target now: task error ‖e‖ {fmt(err)} — {why}."
        if self.verdicts.get("held") != Verdict("wrong", text):
            self.pass_check("held", False, text)

    def joints_at_limit(self, q: Array) -> list[int]:
        """Joints (0-based) within 1e-6 of a limit: there the clamp cuts the step."""
        lo, hi = self.robot.lower, self.robot.upper
        return [i for i in range(self.robot.nq) if q[i] <= lo[i] + 1e-6 or q[i] >= hi[i] - 1e-6]

    def limit_warning(self) -> str:
        """Why the tip drifts when a joint sits at its limit ("" when none does)."""
        at = self.at_limit
        if not at:
            return ""
        names = ", ".join(f"q{i + 1}" for i in at)
        its = "its" if len(at) == 1 else "their"
        return (
            f"{names} at {its} joint limit: the clamp cuts the null-space step, so J·(the "
            f"step taken) ≠ 0 and the hand drifts (last step {fmt(self.drift)}, task error "
            f"{fmt(self.task_error())}; < 1e-6 holds only away from the limits). Reverse or "
            "lower the jog, or choose joint-limit avoidance."
        )

    def jog_step(self, q: Array, h: float) -> Array:
        r"""One step of length ``h``: :math:`\dot\theta = J^{+}K_p e + N\dot\theta_0`, then
        re-projection onto the task (:func:`lessons.topics.nullspace.redundancy.step_on_task`)."""
        p = self.robot.posture(q)  # J, its SVD and J⁺ once, for n, the rates and the step
        J, a = task_jacobian_at(p), task_analysis(p)
        e = self.task_e(p)
        self.n_prev = null_direction_of(a, self.n_prev)
        qdot0 = self.secondary(p, self.n_prev)
        # ν = Kp e: planar, Kp (p_target − p) in world x, y; Panda, Kp log(T⁻¹ T_target)
        qdot = null_space_rates(pinv_of(a), J, self.kp * e, qdot0)
        return step_on_task(self.robot, q, J, qdot, h)

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """The obstacle and the elbow's line to it (that objective only); the limit warning."""
        if self.objective != OBJECTIVES[3]:
            return tuple(self.messages)
        elbow = elbow_position(self.robot, self.q)
        return (
            Points("obstacle", self.obstacle[None, :].copy(), (0.85, 0.1, 0.1), 0.08),
            Polyline("elbow_to_obstacle", np.stack([elbow, self.obstacle]), (0.85, 0.1, 0.1)),
            *self.messages,
        )

    def readouts(self) -> tuple[Read, ...]:
        """The null direction, θ̇₀ and what it does, the objective, drift and task error, the
        predictions' J and (once committed) n; the objective's plot."""
        p = self.robot.posture(self.q)
        J, a = task_jacobian_at(p), task_analysis(p)
        n = null_direction_of(a, self.n_prev)
        qdot0 = self.secondary(p, n)
        N = np.eye(J.shape[1]) - pinv_of(a) @ J  # (n, n), nullspace_projector(J)
        tip = float(np.linalg.norm(J @ N @ qdot0))
        null_rate, phi = float(np.linalg.norm(N @ qdot0)), self.objective_value(self.q)
        err = self.task_error()
        out: tuple[Read, ...] = (
            Readout("null_direction", "null direction n", 0.0, fmt_vector(n, ".3f")),
            Readout("qdot0", "θ̇₀ [rad/s]", float(np.linalg.norm(qdot0)), fmt_vector(qdot0, ".3f")),
            Readout("null_rate", "‖N θ̇₀‖ [rad/s]", null_rate, fmt(null_rate)),
            Readout("tip_from_null", "‖J N θ̇₀‖ (tip velocity from it)", tip, fmt(tip)),
            Readout("objective", self.label, phi, fmt(phi)),
            Readout("drift", "end-effector drift, last step", self.drift, fmt(self.drift)),
            Readout("task_error", "task error ‖e‖", err, fmt(err)),
        )
        plot = self.history.plot("objective", f"Secondary objective: {self.label}", SIM_T)
        if not self.robot.planar:
            return (*out, plot)
        J_case = self.null_case()
        n_text = fmt_vector(np.cross(*J_case)) if self.null_direction.revealed else HIDDEN
        out += (
            Readout.matrix("null_J", "prediction J", J_case, "g", 0.0),
            Readout("ex_null", "prediction: n ∥ r1 × r2", 0.0, n_text),
        )
        J_still = np.round(columns_from_points(self.still_points()), 9) + 0.0  # (2, 3)
        shown = self.hold_still.revealed
        still = fmt_vector(np.cross(J_still[0], J_still[1])) if shown else HIDDEN
        out += (
            Readout("still_pose", "hold-still pose", 0.0, self.still_text()),
            Readout("still_n", "hold-still rates n", 0.0, still),
        )
        if shown:
            out += (Readout.matrix("still_J", "hold-still J (x; y rows)", J_still, "g", 0.0),)
        return (*out, plot)


LESSON = Nullspace
