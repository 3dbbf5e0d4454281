r"""Lesson 6: closed-loop control to a pose (Modern Robotics, Part 4 §8).

Each simulated step of length Δt applies the proportional law to the SE(3) pose error:

.. math:: e = \log(T_{world\_ee}^{-1} T_{world\_target})^\vee, \quad \nu = K_p e, \quad
          \dot\theta = J^{+}\nu + (I - J^{+}J)\dot\theta_0, \quad
          \theta_{k+1} = \theta_k + \dot\theta\,\Delta t

Near the goal (full row rank, pinv) :math:`e_{k+1} \approx (1 - K_p\Delta t)\,e_k`: the loop
converges like :math:`e^{-K_p t}` for small :math:`K_p\Delta t` and diverges iff
:math:`|1 - K_p\Delta t| > 1`, i.e. :math:`K_p\Delta t > 2`.
"""

from __future__ import annotations

import math
import re
from typing import Any, Literal

import numpy as np
import pinocchio as pin

from jacobian_tutor.lessons.control import Method, pose_error, simulated_factor, task_space_step
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises import Mistake, Verdict, check_numbers
from jacobian_tutor.lessons.exercises.units import NO_UNIT
from jacobian_tutor.lessons.expr import parse
from jacobian_tutor.lessons.framework import (
    HIDDEN,
    SIM_T,
    Button,
    Choice,
    History,
    Lesson,
    Message,
    Plot,
    Question,
    Readout,
    Slider,
    Toggle,
    fmt,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.controls import TargetSpec
from jacobian_tutor.lessons.framework.inputs import as_transform
from jacobian_tutor.lessons.topics.task_space_rounds import (
    FACTOR_ATOL,
    TREND_REGIMES,
    draw_factor_case,
    factor_mistake_values,
    trend_cases,
    trend_choice,
)
from jacobian_tutor.lessons.types import Array

Level = Literal["info", "success", "warning", "error"]
METHODS: tuple[Method, ...] = ("pinv", "dls")
TOL = 1e-4  # ‖e‖ below this counts as converged
MAX_STEPS_PER_TICK = 8
DIVERGED = 2.0  # diverged when ‖e‖ > DIVERGED·‖e₀‖ + 0.05
DT_EXERCISE = 0.05  # s: the Δt of the "largest stable Kp" exercise (answer 2/Δt = 40 1/s)
KP_BELOW = 0.02  # a Kp up to 2 % below 2/Δt is accepted (rounded reading); above it is not
_UNIT = re.compile(r"\s*(1/s|/s|s\^-1|s\*\*-1|s-1|s⁻¹|hz)\s*$", re.IGNORECASE)


def _restart(lesson: TaskSpaceControl) -> None:
    lesson._restart()


class TaskSpaceControl(Lesson):
    """ν = Kp·e, θ̇ = J⁺ν stepped with the lesson's own Δt, against e^(−Kp t)."""

    id = "task-space-control"
    title = "Closed-loop control to a pose"
    goal = "Drive the hand to a target pose with ν = Kp·e, θ̇ = J⁺ν, and see when it diverges."
    plot_clock = SIM_T  # the σ/μ history too: one clock beside the run's plots
    robots = ("panda", "ur5")
    prerequisites = ("screw-axes", "velocity-control", "nullspace")  # e: a body twist
    shared_checks = frozenset({"kp_max"})  # 2/Δt whatever the arm
    text = f"""
**Do:** drag the target (position and orientation) and switch on **Run**. Every simulated
step of Δt computes the pose error e = log(T_world_ee⁻¹ T_world_target) (a twist [v; ω] in
the hand frame), commands ν = Kp·e and θ̇ = J⁺ν, and integrates θ += θ̇Δt.

**Predict first:** near the goal, one step of θ += J⁺(Kp·e)Δt multiplies the error e by a
fixed number. Under **Predict one step**, for the Kp and Δt given, type that number (with
its sign) and commit: the tutor then sets Kp and Δt, shows the per-step factor (and the
note on the regime of Kp·Δt once the trend is predicted too), and you can run it.

**Predict the trend:** for the Kp and Δt given under **Predict the trend**, what does the
error do from one step to the next near the goal? Commit, and the tutor sets them, shows
the note on the regime of Kp·Δt (once this and the factor are both predicted), and you can
run it.

**Notice:** the plot of ‖e‖ against simulated time follows the ideal e^(−Kp t)·‖e₀‖ when
Kp·Δt is small; compare it with your predictions when Kp·Δt is not. DLS and the
null-space term differ: DLS (damping λ) trades accuracy for smaller joint rates near a
singularity; only the null-space term N(−k(q − q_home)) pulls the joints toward home
(Panda only: the UR5's 6×6 J has no null space), and it keeps the hand still only to first
order. Exercise: the largest stable Kp for Δt = {DT_EXERCISE:g} s (stable means the error
shrinks; a Kp at which it only keeps its size is the edge, not stable).
"""

    kp = Slider("Kp", 0.1, 60.0, 0.1, 5.0, "1/s", then=_restart)
    dt_sim = Slider("Δt (simulated step)", 0.005, 0.2, 0.005, 0.02, "s", name="dt", then=_restart)
    method = Choice("θ̇ from ν", METHODS, "pinv", then=_restart)
    damping = Slider("λ (dls)", 0.0, 0.5, 0.005, 0.05, then=_restart)
    nullspace = Toggle("null-space: stay near home posture", False, then=_restart)
    k_null = Slider("k (θ̇₀ = −k(q − q_home))", 0.0, 5.0, 0.1, 1.0, "1/s", then=_restart)
    running = Toggle("Run", False, name="run", then=_restart)
    step_once = Button("Step once", name="step", then=lambda self: self.sim_step())
    kp_max = Question(
        "largest stable Kp", "Check", f"largest stable Kp for Δt = {DT_EXERCISE:g} s",
        placeholder="in 1/s", name="kp", check="kp_max", field="kp_answer", retry=True,
        judge=lambda self: self.judge_kp(),
    )  # fmt: skip
    trend = Question(
        lambda self: f"At {self.trend_task()}, near the goal the error from step to step…",
        "Check the trend", "Predicted what the error does from step to step, near the goal",
        group="Predict the trend",
        choice=lambda self: trend_choice(*self.trend_case()),
        reveal=lambda self: self.reveal_trend(), new_label="New numbers",
        hides=("regime",),  # the regime note states the trend of the sliders' Kp·Δt
    )  # fmt: skip
    factor_prediction = Question(
        lambda self: f"e_(k+1) = (?)·e_k at {self.factor_task()}", "Check my prediction",
        "Predicted the per-step error factor, sign included",
        placeholder="one number, with its sign", group="Predict one step",
        new_label="New numbers", name="step_factor", check="step_factor",
        field="step_factor_answer", judge=lambda self: self.judge_factor(),
        reveal=lambda self: self.reveal_factor(), unit=NO_UNIT,
        hides=("factor", "regime"),  # the regime note states |1 − Kp·Δt| of the sliders
        expected=lambda self: 1 - math.prod(self.factor_case()),
        answer=lambda self: f"1 − Kp·Δt = {1 - math.prod(self.factor_case()):.3g}",
    )  # fmt: skip

    def setup(self) -> None:
        self.q_home = self.robot.neutral()
        T_world_ee = self.robot.fk(self.q_home)
        self.T_world_target = T_world_ee.copy()
        self.T_world_target[:3, :3] = T_world_ee[:3, :3] @ pin.exp3(np.array([0.0, 0.3, 0.4]))
        self.T_world_target[:3, 3] += (0.1, -0.1, -0.1)
        self.history = History(
            ["‖e‖ simulated", "e^(−Kp t)·‖e₀‖", "|1 − Kp·Δt|^k·‖e₀‖"], maxlen=300
        )
        self._restart()

    def target_spec(self) -> TargetSpec:
        """A full-pose target (position and orientation)."""
        return TargetSpec(planar=False)

    # -- inputs ---------------------------------------------------------------------------
    def set_target(self, T_world_target: Any) -> None:
        """Move the target ``T_world_target`` (4, 4), a rigid transform within 3 m of the base
        (:func:`lessons.framework.inputs.as_transform`); restarts the plot."""
        self.T_world_target = as_transform("target", T_world_target, 3.0)
        self._restart()

    def posed(self) -> None:
        """The arm was set (sliders, reset): the plot restarts from there."""
        self._restart()

    # -- simulation -----------------------------------------------------------------------
    def error(self) -> Array:
        """The pose error e (6,), rows [v; ω] in the hand frame (control.pose_error)."""
        return pose_error(self.robot.fk(self.q), self.T_world_target)

    def _restart(self) -> None:
        """Start a new run of the plot from the current state: t = 0, ‖e₀‖ = ‖e‖ now."""
        self.e0 = float(np.linalg.norm(self.error()))
        self.t_sim, self.steps, self.acc, self.stalled = 0.0, 0, 0.0, 0
        self.ideal = self.discrete = self.e_norm = self.e0
        self.status = "converged" if self.e0 < TOL else ""
        self.history.clear()
        self.history.add(0.0, dict(zip(self.history.labels, [self.e0] * 3, strict=True)))

    def sim_step(self) -> None:
        """One step of Δt: q ← clamp(q ⊕ J⁺(Kp e)Δt) (control.task_space_step)."""
        secondary = -self.k_null * (self.q - self.q_home) if self.nullspace else None
        self.q = task_space_step(
            self.robot, self.q, self.T_world_target, self.kp, self.dt_sim,
            self.method, self.damping, secondary,
        )  # fmt: skip
        e_prev, self.e_norm = self.e_norm, float(np.linalg.norm(self.error()))
        self.t_sim += self.dt_sim
        self.steps += 1
        self.ideal *= math.exp(-self.kp * self.dt_sim)
        self.discrete = min(self.discrete * abs(1 - self.kp * self.dt_sim), 1e6)
        values = [self.e_norm, self.ideal, self.discrete]
        self.history.add(self.t_sim, dict(zip(self.history.labels, values, strict=True)))
        self.stalled = self.stalled + 1 if abs(e_prev - self.e_norm) < 1e-6 * self.e_norm else 0
        if self.e_norm < TOL:
            self.status = "converged"
        elif self.e_norm > DIVERGED * self.e0 + 0.05:
            self.status = "diverged"
        elif self.stalled >= 25:
            self.status = "stuck"

    def animating(self) -> bool:
        """Running, and neither converged, diverged nor stuck."""
        return self.running and not self.status

    def step(self, dt: float) -> bool:
        """Advance wall-clock ``dt`` s: as many steps of Δt as fit, at most a few per tick."""
        if not self.animating():
            return False
        self.acc += dt
        n = int(self.acc / self.dt_sim + 1e-9)
        self.acc = 0.0 if n > MAX_STEPS_PER_TICK else self.acc - n * self.dt_sim
        for _ in range(min(n, MAX_STEPS_PER_TICK)):
            if not self.animating():
                break
            self.sim_step()
        return n > 0

    def factor_case(self) -> tuple[float, float]:
        """This round's ``(Kp, Δt)``: drawn per student and round (:func:`draw_factor_case`)."""
        asked = self.factor_prediction
        return draw_factor_case(asked.rng(), asked.round)

    def trend_case(self) -> tuple[float, float]:
        """The trend question's ``(Kp, Δt)``: its round's regime (the four in turn), the
        case drawn from the student's generator of that round (:func:`trend_cases`)."""
        cases = trend_cases(self.trend.round % len(TREND_REGIMES))
        return cases[int(self.trend.rng().integers(len(cases)))]

    def trend_task(self) -> str:
        """``Kp = 30 1/s, Δt = 0.05 s`` of the trend question."""
        kp, dt = self.trend_case()
        return f"Kp = {kp:g} 1/s, Δt = {dt:g} s (Kp·Δt = {kp * dt:.3g})"

    def reveal_trend(self) -> str:
        """Committed: Kp and Δt are set to the trend question's, ready to run."""
        self.kp, self.dt_sim = self.trend_case()
        self._restart()
        return " Kp and Δt are set: press Run (near the goal) to watch it."

    def factor_task(self) -> str:
        """``Kp = 30 1/s, Δt = 0.05 s``."""
        kp, dt = self.factor_case()
        return f"Kp = {kp:g} 1/s, Δt = {dt:g} s"

    def factor_mistakes(self) -> tuple[Mistake, ...]:
        """The usual wrong factors of this round: −(1 − Kp·Δt), |1 − Kp·Δt| (when negative),
        e^(−Kp·Δt), Kp·Δt, 1 + Kp·Δt."""
        kp, dt = self.factor_case()
        factor = 1 - kp * dt
        values = factor_mistake_values(kp, dt)
        sign = (
            "Mind the sign: Kp·Δt < 1 here, so the step stops short of the goal and e keeps its "
            "sign." if factor > 0 else "Mind the sign: 1 − Kp·Δt < 0 here, so each step "
            "overshoots the goal and the error flips sign."
        )  # fmt: skip
        texts = (
            sign,
            "Mind the sign: 1 − Kp·Δt < 0 here, so each step overshoots the goal and the "
            "error flips sign.",
            "e^(−Kp·Δt) is the continuous loop's decay over Δt; the sampled step "
            "e ← e − Kp·e·Δt multiplies e by 1 − Kp·Δt.",
            "Kp·Δt is how much of the error one step removes; what is left is "
            "e − Kp·Δt·e = (1 − Kp·Δt)·e.",
            "The step goes toward the goal: e ← e − Kp·Δt·e.",
        )
        return tuple(  # one that gives the answer (|1 − Kp·Δt| for a positive factor) is none
            Mistake(v, t) for v, t in zip(values, texts, strict=True) if abs(v - factor) > 1e-9
        )

    def judge_factor(self) -> Verdict:
        """The signed factor 1 − Kp·Δt of this round's Kp, Δt."""
        factor, mistakes = 1 - math.prod(self.factor_case()), self.factor_mistakes()
        answer = self.factor_prediction.answer
        return check_numbers(answer, factor, atol=FACTOR_ATOL, mistakes=mistakes)

    def reveal_factor(self) -> str:
        """Committed: Kp and Δt are set to this round's, and the factor is simulated."""
        kp, dt = self.factor_case()
        factor = 1 - kp * dt
        self.kp, self.dt_sim = kp, dt
        self._restart()
        measured = simulated_factor(self.robot, self.robot.neutral(), kp, dt)
        fate = (
            "it shrinks monotonically" if 0 <= factor < 1 else
            "it flips sign each step but shrinks" if -1 < factor < 0 else
            "it grows: the loop diverges"
        )  # fmt: skip
        return (
            f" e_(k+1) = (1 − Kp·Δt)·e_k = {factor:.3g}·e_k (simulated on this arm near "
            f"the goal: |factor| = {measured:.3g}): {fate}. Kp and Δt are set: press Run."
        )

    def judge_kp(self) -> Verdict:
        """Check the typed Kp: right from 2 % below 2/Δt up to, not including, 2/Δt (there
        |1 − Kp·Δt| = 1: the error keeps its size; any larger Kp makes it grow), explained
        with a simulation near the goal."""
        text = _UNIT.sub("", self.kp_max.answer).strip()
        answer = 2.0 / DT_EXERCISE
        try:
            kp = float(parse(text, variables={"dt": "dt"}).evaluate({"dt": DT_EXERCISE}))
        except InputError as exc:
            return Verdict("invalid", f"Could not read your answer: {exc}.")
        if not (math.isfinite(kp) and 0 < kp <= 1e4):
            return Verdict("wrong", "Kp must be a positive number (in 1/s).")
        kdt = kp * DT_EXERCISE
        edge = abs(kp - answer) <= 1e-9 * answer
        ok = (1 - KP_BELOW) * answer <= kp < answer and not edge
        factor = abs(1 - kdt)
        measured = simulated_factor(self.robot, self.robot.neutral(), kp, DT_EXERCISE)
        why = (
            f"at Kp = {kp:.4g} 1/s, Kp·Δt = {kdt:.3f}: near the goal each step multiplies the "
            f"error by |1 − Kp·Δt| = {factor:.3f} (simulated: {measured:.3f})"
        )
        if ok:
            msg = (
                f"Right: {why}. e_(k+1) = (1 − Kp·Δt)·e_k shrinks iff |1 − Kp·Δt| < 1, i.e. "
                f"0 < Kp < 2/Δt = {answer:g} 1/s. This is the linear analysis: it holds near "
                "the goal; far from it one step is not small and a smaller Kp can diverge. "
                f"Try it with the target a few cm from the hand, Δt = {DT_EXERCISE:g} s: "
                f"Kp = {0.9 * answer:g} settles, {1.1 * answer:g} diverges."
            )
        elif edge:
            msg = (
                f"That is the edge, not a stable Kp: {why}, so the error flips sign every "
                "step and keeps its size: it never converges. The loop is stable for "
                f"0 < Kp < 2/Δt = {answer:g} 1/s: type a Kp just below the edge."
            )
        elif kp > answer:
            msg = (
                f"Too large: {why} > 1, so the error grows by that factor every step. "
                f"Look for the Kp where it is exactly 1."
            )
        else:
            msg = (
                f"Still stable: {why} < 1. That Kp is stable, but not the largest: "
                "you can go higher before the factor reaches 1."
            )
        return Verdict("correct" if ok else "wrong", msg)

    # -- output ---------------------------------------------------------------------------
    def target(self) -> Array:
        """``T_world_target`` (4, 4)."""
        return self.T_world_target.copy()

    def readouts(self) -> tuple[Read, ...]:
        """‖e‖, its position and rotation parts, Kp·Δt, the per-step factor, simulated t;
        the plot of ‖e‖."""
        e = self.error()  # (6,), [v; ω]
        e_norm, rot = float(np.linalg.norm(e)), math.degrees(float(np.linalg.norm(e[3:])))
        p_err = float(np.linalg.norm(self.T_world_target[:3, 3] - self.robot.task_point(self.q)))
        kdt, t = self.kp * self.dt_sim, self.t_sim
        home = float(np.linalg.norm(self.q - self.q_home))
        factor_text = f"{abs(1 - kdt):.3f}" if self.factor_prediction.revealed else HIDDEN
        return (
            Readout("err", "‖e‖ (twist: m and rad mixed)", e_norm, fmt(e_norm)),
            Readout("err_pos", "position error", p_err, f"{fmt(p_err)} m"),
            Readout("err_rot", "rotation error", rot, f"{rot:.2f}°"),
            Readout("kp_dt", "Kp·Δt", kdt, f"{kdt:.3f}"),
            Readout("factor", "|1 − Kp·Δt| per step", abs(1 - kdt), factor_text),
            Readout("t_sim", "simulated time", t, f"{t:.3f} s ({self.steps} steps)"),
            Readout("home_dist", "‖q − q_home‖", home, f"{fmt(home)} rad"),
            self.error_plot(),
        )

    def error_plot(self) -> Plot:
        """‖e‖ against simulated time, with the continuous and discrete predictions."""
        colors = [(0.12, 0.47, 0.71), (0.17, 0.63, 0.17), (0.6, 0.6, 0.6)]
        theory = self.history.labels[1:]  # the curves the run is compared with
        return self.history.plot("error", "‖e‖ vs simulated time", SIM_T, colors, theory)

    def draw(self) -> tuple[Drawn, ...]:
        """The Kp·Δt regime, the run's outcome, and the UR5's empty null space."""
        kdt, e0, e, k = self.kp * self.dt_sim, fmt(self.e0), fmt(self.e_norm), self.steps
        notes: list[tuple[Level, str]] = []
        if kdt <= 1:
            notes.append(("info", f"Kp·Δt = {kdt:.3f} ≤ 1: each step stops short of the goal: "
                          f"near it the error keeps its sign and shrinks to |1 − Kp·Δt| = "
                          f"{1 - kdt:.3f} of itself per step."))  # fmt: skip
        elif abs(kdt - 2) <= 1e-9:
            notes.append(("warning", "Kp·Δt = 2: |1 − Kp·Δt| = 1: near the goal the error "
                          "flips sign every step and keeps its size (the stability edge); "
                          "away from the goal the nonlinear terms make it grow."))  # fmt: skip
        elif kdt > 2:
            notes.append(("warning", f"Kp·Δt = {kdt:.3f} > 2: each step overshoots: the error "
                          f"is multiplied by |1 − Kp·Δt| = {kdt - 1:.3f} > 1."))  # fmt: skip
        elif kdt > 1:
            notes.append(("info", f"Kp·Δt = {kdt:.3f} > 1: each step overshoots the goal, but "
                          f"|1 − Kp·Δt| = {kdt - 1:.3f} < 1: near the goal it oscillates "
                          "down (far from it, a large step can still diverge)."))  # fmt: skip
        outcome: dict[str, tuple[Level, str]] = {
            "diverged": ("error", f"diverged: ‖e‖ grew from {e0} to {e} in {k} steps. "
                         "Lower Kp or Δt, then reset or move the target."),
            "converged": ("success", f"converged: ‖e‖ < {TOL:g} after {k} steps "
                          f"({self.t_sim:.2f} s simulated)."),
            "stuck": ("warning", "no progress: a joint limit, an unreachable target, or "
                      "Kp·Δt = 2 (the error flips sign and keeps its size)."),
        }  # fmt: skip
        named = [Message(level, text, "regime") for level, text in notes]  # one regime note
        notes = []
        if self.status:
            notes.append(outcome[self.status])
        at_home = float(np.linalg.norm(self.q - self.q_home)) < 1e-6
        if self.nullspace and self.robot.nq > 6 and at_home and not self.steps:
            notes.append(("info", "From home the pinv step is already the minimum-norm one: "
                          "the null-space term has (almost) nothing to pull back. Move a joint "
                          "first (e.g. q3 by 45°), then run with the toggle off and on: "
                          "‖q − q_home‖ ends lower with it on."))  # fmt: skip
        if self.nullspace and self.robot.nq <= 6:
            notes.append(("info", f"{self.robot.name}: J is 6×{self.robot.nq}, its null space "
                          "is empty, so the null-space term does nothing."))  # fmt: skip
        return (*named, *(Message(level, text) for level, text in notes))


LESSON = TaskSpaceControl
