r"""Lesson ``error-amplification``: a slightly noisy command and the joint-rate error it causes.

Seed 000 (and seed 001 §4–5): the condition number κ = σmax/σmin measures how much a small
error in the commanded velocity can grow in the joint rates. The tip of the 2-link arm is
commanded ν (along u_max or u_min) with noise δν of a chosen relative size ε; the lesson
shows the joint-rate errors :math:`\delta\dot\theta = J^{+}\delta\nu` beside the arm and plots
the worst relative error against κ over the elbow angle, under the bound κ·ε
(:mod:`.amplification`).
"""

from __future__ import annotations

import numpy as np

from jacobian_tutor.lessons.analysis import ellipse_points
from jacobian_tutor.lessons.control import pinv_rates
from jacobian_tutor.lessons.exercises import Verdict
from jacobian_tutor.lessons.exercises.predict import told_apart
from jacobian_tutor.lessons.framework import (
    Arrow,
    Button,
    Choice,
    Lesson,
    Message,
    Plot,
    Points,
    Polyline,
    Question,
    Readout,
    Series,
    Slider,
    already_shown,
    fmt,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.colors import GREEN, ORANGE, RED
from jacobian_tutor.lessons.topics.error_amplification.amplification import (
    noise_samples,
    relative_errors,
    sweep,
    worst_case,
)
from jacobian_tutor.lessons.topics.error_amplification.predictions import (
    DIRECTION_CHOICE,
    RTOL,
    judge_error,
)
from jacobian_tutor.lessons.types import Array

DIRECTIONS = ("along u_max (the strong direction)", "along u_min (the weak direction)")
SAMPLES = 120
ARROW_SCALE = 2.0  # m drawn per m/s
NOISE_DRAW = 20.0  # the noise circle at the tip is drawn this many times larger
INSET = 0.5  # m: the largest joint-rate error is drawn this long in the inset


class ErrorAmplification(Lesson):
    """Noise in ν, error in θ̇: the ratio of the relative errors is at most κ."""

    id = "error-amplification"
    title = "κ amplifies errors"
    goal = "See a 1 % error in the commanded velocity become a κ % error in the joint rates."
    robots = ("planar2",)
    prerequisites = ("manipulability",)
    hand = True  # drag the hand to pose the arm: κ and the red cloud follow the posture
    text = r"""
A real command is never exact: ν arrives with a small error δν (sensor noise, rounding, a
vision estimate). The joint rates θ̇ = J⁻¹ν then carry the error δθ̇ = J⁻¹δν.

**Do.** The green arrow is ν; the circle around its tip (drawn ×20) holds the noisy commands
ν + δν with ‖δν‖ = ε‖ν‖. Below right of the arm, each red dot is one joint-rate error δθ̇ =
(δθ̇1, δθ̇2), scaled so the largest is 0.5 m; the grey circle is what the errors would
be if θ̇ were as accurate as ν (a relative error of ε). Fold and stretch the elbow: the
red cloud stretches along v_min as κ grows.

**Predict, then verify.** Before the tutor shows the numbers: with ν along u_max and noise
ε, what is the worst relative joint-rate error ‖δθ̇‖/‖θ̇‖? And which noise direction
does the most harm? The plot (after you predict) shows the worst of the noisy commands
against κ for every elbow angle, under the line κ·ε. Then switch ν to u_min and predict
the worst relative error again: the question follows ν's direction.
"""

    direction = Choice("ν", DIRECTIONS, DIRECTIONS[0], group="command")
    speed = Slider("‖ν‖", 0.05, 0.5, 0.01, 0.2, "m/s", group="command")
    noise_percent = Slider("noise ε", 0.1, 10.0, 0.1, 1.0, "%", group="command", name="noise")
    resample = Button("new noisy commands", group="command", then=lambda self: self.redraw())
    # κ·ε depends on the posture and ε: each (q, ε) is a round. The harmful direction has
    # one answer: one round.
    worst_error = Question(
        lambda self: f"predict the worst ‖δθ̇‖/‖θ̇‖ (ν along {self.along()})", "Check the error",
        "predicted the worst relative joint-rate error (κ·ε)",
        placeholder="in %", key=lambda self: self.settings(),
        shown=already_shown("The worst error", "posture", "ε", "ν"), name="error",
        judge=lambda self: self.judge_error(), unit="%", expected=lambda self: self.worst(),
        answer=lambda self: f"{self.worst_name()} = {self.worst():.3g} %",
        situation=lambda self: self.new_situation(),
        inputs=("kappa", "noise"),
        formula=lambda self, kappa, eps: kappa[0] * eps[0] if self.along() == "u_max" else eps[0],
    )  # fmt: skip
    harmful_direction = Question(
        "which δν hurts most?", "Check the direction",
        "predicted the most harmful noise direction", name="direction", choice=DIRECTION_CHOICE,
    )  # fmt: skip

    def setup(self) -> None:
        self.seed = 0  # the noise draw: "new noisy commands" takes the next
        reach = sum(self.robot.link_lengths)  # the inset sits below right, outside the reach
        self.joint_center = np.array([1.03 * reach, -0.89 * reach, 0.0])
        self._sweep_key: tuple[object, ...] = ()
        self._sweep: tuple[Array, Array, Array] = (np.zeros(0),) * 3

    def redraw(self) -> None:
        """A new seeded draw of the noise."""
        self.seed += 1

    def settings(self) -> tuple[float, ...]:
        """What the worst error depends on: the posture, ε and ν's direction."""
        return (*self.q.tolist(), self.noise_percent, float(self.along() == "u_max"))

    def along(self) -> str:
        """ν's direction: "u_max" or "u_min"."""
        return "u_max" if self.direction == DIRECTIONS[0] else "u_min"

    # -- the math at the current posture --------------------------------------------------
    def level(self) -> float:
        """ε as a fraction."""
        return self.noise_percent / 100.0

    def nu(self) -> Array:
        """ν (2,): ‖ν‖ along u_max or u_min of J."""
        a = self.current_analysis()
        return self.speed * (a.U[:, 0] if self.direction == DIRECTIONS[0] else a.U[:, -1])

    def noise(self) -> Array:
        """The noisy commands' errors δν (SAMPLES, 2)."""
        return noise_samples(self.nu(), self.level(), SAMPLES, self.seed)

    def singular(self) -> bool:
        """Whether J is singular here (κ = ∞: J⁻¹ν does not exist)."""
        return self.current_analysis().rank < 2

    # -- the predictions ------------------------------------------------------------------
    def kappa_eps(self) -> float:
        """The worst relative joint-rate error κ·ε in % (∞ at a singularity)."""
        kappa = self.current_analysis().condition_number
        return float(kappa * self.noise_percent)

    def worst(self) -> float:
        """The worst relative joint-rate error (%) for ν's direction: κ·ε along u_max, ε
        along u_min (∞ at a singularity along u_max)."""
        return self.kappa_eps() if self.along() == "u_max" else float(self.noise_percent)

    def worst_name(self) -> str:
        """How the worst error is written: "κ·ε" or "ε"."""
        return "κ·ε" if self.along() == "u_max" else "ε"

    def new_situation(self) -> None:
        """A new round of κ·ε: another bend of the elbow and another noise level, drawn
        again while a usual mistake gives the answer within the judge's tolerance (e.g.
        ε/σmin = 8.80 % for κ·ε = 8.79 % where σmax ≈ 1)."""
        rng = self.worst_error.rng()
        for _ in range(100):
            elbow = float(rng.uniform(0.3, 2.6)) * float(rng.choice([-1.0, 1.0]))
            self.set_joints([float(rng.uniform(-np.pi, np.pi)), elbow])
            self.noise_percent = float(rng.integers(1, 101)) / 10
            sigma = self.current_analysis().singular_values
            eps, s_max, s_min = self.noise_percent, float(sigma[0]), float(sigma[-1])
            verdict = judge_error(repr(self.worst()), eps, s_max, s_min, self.along())
            if told_apart(self.worst(), verdict.mistakes, atol=0.0, rtol=RTOL):
                break

    def judge_error(self) -> Verdict:
        if self.singular():
            return Verdict("invalid", "The arm is singular here (κ = ∞): bend the elbow first.")
        sigma = self.current_analysis().singular_values
        text = self.worst_error.answer
        eps, s_max, s_min = self.noise_percent, float(sigma[0]), float(sigma[-1])
        return judge_error(text, eps, s_max, s_min, self.along())

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """ν and the noise circle at the tip, the joint-rate errors beside the arm; a prompt
        to predict first, a warning at a singularity."""
        if self.singular():
            text = "Singular (κ = ∞): J⁻¹ does not exist here; bend the elbow."
            return (Message("warning", text),)
        note: tuple[Message, ...] = ()
        if not self.worst_error.revealed:
            text = (
                "Predict first (exercises): the measured errors and the plot against κ appear "
                "once you have."
            )
            note = (Message("info", text),)
        tip, nu, dnu = self.robot.task_point(self.q), self.nu(), self.noise()
        J = self.robot.task_jacobian(self.q)
        end = tip + ARROW_SCALE * np.array([*nu, 0.0])
        radius = NOISE_DRAW * ARROW_SCALE * self.level() * self.speed
        circle = ellipse_points(radius * np.eye(2), end)
        dq = dnu @ np.linalg.pinv(J).T  # (SAMPLES, 2) joint-rate errors
        scale = INSET / float(np.linalg.norm(dq, axis=1).max())
        c = self.joint_center
        pts = c + scale * np.column_stack([dq, np.zeros(SAMPLES)])
        ref = scale * self.level() * float(np.linalg.norm(pinv_rates(J, nu)))
        a = self.current_analysis()
        v_min = np.array([*a.Vt[-1], 0.0])
        return (
            Arrow("nu", tip, end - tip, GREEN, "ν"),
            Polyline("noise_circle", circle, GREEN),
            Points("joint_errors", pts, RED, 0.025),
            Polyline("no_amplification", ellipse_points(ref * np.eye(2), c), (0.5, 0.5, 0.5)),
            Arrow("v_min", c, INSET * v_min, (0.55, 0.3, 0.75), "v_min (δθ̇1, δθ̇2)"),
            *note,
        )

    def readouts(self) -> tuple[Read, ...]:
        """The command and noise; once predicted, the measured and exact worst errors and a
        plot of the worst and median relative error against κ, under κ·ε."""
        out: list[Read] = [
            Readout("speed", "‖ν‖", self.speed, f"{fmt(self.speed)} m/s"),
            Readout("noise", "ε = ‖δν‖/‖ν‖", self.noise_percent, f"{self.noise_percent:.3g} %"),
            Readout("drawing", "drawn", NOISE_DRAW, f"noise ×{NOISE_DRAW:g}; ν ×{ARROW_SCALE:g}"),
        ]
        if not self.worst_error.revealed:
            return tuple(out)
        if self.singular():
            return (*out, self.error_plot())
        J = self.robot.task_jacobian(self.q)
        rel = 100.0 * relative_errors(J, self.nu(), self.noise())
        kappa = self.current_analysis().condition_number
        if self.along() == "u_max":
            exact = worst_case(J, self.level())[2] * self.noise_percent
            how = f"κ·ε = {fmt(kappa)}·{self.noise_percent:.3g} %"
        else:  # ‖δθ̇‖ ≤ ‖δν‖/σmin over ‖θ̇‖ = ‖ν‖/σmin
            dnu = self.level() * self.speed * self.current_analysis().U[:, -1]
            exact = 100.0 * float(relative_errors(J, self.nu(), dnu[None, :])[0])
            how = "ε (‖θ̇‖ = ‖ν‖/σmin)"
        out += [
            Readout("worst", "worst ‖δθ̇‖/‖θ̇‖ of the draws", float(rel.max()),
                    f"{rel.max():.3g} %"),
            Readout("exact", f"worst case, ν ∥ {self.along()}, δν ∥ u_min", exact,
                    f"{exact:.3g} % = {how}"),
        ]  # fmt: skip
        return (*out, self.error_plot())

    def _sweep_now(self) -> tuple[Array, Array, Array]:
        key = (self.direction, self.noise_percent, self.seed, self.robot.link_lengths)
        if key != self._sweep_key:
            unit = noise_samples(np.array([1.0, 0.0]), 1.0, SAMPLES, self.seed)
            which = "u_max" if self.direction == DIRECTIONS[0] else "u_min"
            lengths = (self.robot.link_lengths[0], self.robot.link_lengths[1])
            self._sweep = sweep(lengths, which, self.level(), unit)
            self._sweep_key = key
        return self._sweep

    def error_plot(self) -> Plot:
        """Worst and median relative joint-rate error against κ, and κ·ε."""
        kappa, worst, median = self._sweep_now()
        return Plot(
            "error_vs_kappa",
            "relative joint-rate error vs κ (elbow angle 6°…174°)",
            "κ",
            kappa,
            (
                Series("worst of the draws [%]", worst, RED),
                Series("median [%]", median, ORANGE),
                Series("bound κ·ε [%]", kappa * self.noise_percent, (0.4, 0.4, 0.4)),
            ),
        )


LESSON = ErrorAmplification
