r"""Lesson ``error-amplification``: a slightly noisy command and the joint-rate error it causes.

Seed 000 (and seed 001 §4–5): the condition number κ = σmax/σmin measures how much a small
error in the commanded velocity can grow in the joint rates. The tip of the 2-link arm is
commanded ν (along u_max or u_min) with noise δν of a chosen relative size ε; the lesson
shows the joint-rate errors :math:`\delta\dot\theta = J^{+}\delta\nu` beside the arm and plots
the worst relative error against κ over the elbow angle, under the bound κ·ε
(:mod:`.amplification`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping

import numpy as np

from jacobian_tutor.lessons.analysis import ellipse_points
from jacobian_tutor.lessons.control import pinv_rates
from jacobian_tutor.lessons.framework.colors import GREEN, ORANGE, RED
from jacobian_tutor.lessons.framework.controls import Button, Choice, Control, Slider
from jacobian_tutor.lessons.framework.legacy import Judgement, Lesson, Question, already_shown, fmt
from jacobian_tutor.lessons.framework.view import (
    Arrow,
    Message,
    Overlay,
    Plot,
    Points,
    Polyline,
    Readout,
    Series,
)
from jacobian_tutor.lessons.topics.error_amplification.amplification import (
    noise_samples,
    relative_errors,
    sweep,
    worst_case,
)
from jacobian_tutor.lessons.topics.error_amplification.predictions import (
    DIRECTION_CHOICE,
    diagnose_error,
)
from jacobian_tutor.lessons.topics.typed_number import typed_value
from jacobian_tutor.lessons.types import Action, Array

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
against κ for every elbow angle, under the line κ·ε. Switch ν to u_min: the *relative*
error no longer grows, because θ̇ itself is large there.
"""

    def __init__(self, robot: str | None = None, clock: Callable[[], float] = time.monotonic):
        super().__init__(robot, clock)
        self.direction = DIRECTIONS[0]
        self.speed, self.noise_percent, self.seed = 0.2, 1.0, 0
        # κ·ε depends on the posture and ε: each (q, ε) is a round. The harmful direction
        # has one answer: one round.
        self.worst_error = Question(
            "error", "predict the worst ‖δθ̇‖/‖θ̇‖", "Check the error",
            "predicted the worst relative joint-rate error (κ·ε)",
            placeholder="in % (ν along u_max)", key=self.settings,
            shown=already_shown("The worst error", "posture", "ε"),
            judge=self._check_error,
        )  # fmt: skip
        self.harmful_direction = Question(
            "direction", "which δν hurts most?", "Check the direction",
            "predicted the most harmful noise direction", judge=DIRECTION_CHOICE,
        )  # fmt: skip
        reach = sum(self.robot.link_lengths)  # the inset sits below right, outside the reach
        self.joint_center = np.array([1.03 * reach, -0.89 * reach, 0.0])
        self._sweep_key: tuple[object, ...] = ()
        self._sweep: tuple[Array, Array, Array] = (np.zeros(0),) * 3

    # -- declarations ---------------------------------------------------------------------
    def controls(self) -> tuple[Control, ...]:
        """ν's direction and speed, the noise level, a new draw, and the two predictions."""
        g = "command"
        return (
            Choice("direction", "ν", DIRECTIONS, self.direction, group=g, store="direction"),
            Slider("speed", "‖ν‖", 0.05, 0.5, 0.01, self.speed, "m/s", group=g, store="speed"),
            Slider(
                "noise",
                "noise ε",
                0.1,
                10.0,
                0.1,
                self.noise_percent,
                "%",
                group=g,
                store="noise_percent",
            ),
            Button("resample", "new noisy commands", group=g),
            *super().controls(),
        )

    def actions(self) -> Mapping[str, Action]:
        """``resample``: a new seeded draw of the noise; the two Check buttons."""
        return {
            "resample": self._resample,
            **super().actions(),
        }

    def _resample(self) -> None:
        self.seed += 1

    def settings(self) -> tuple[float, ...]:
        """What κ·ε depends on: the posture and ε."""
        return (*self.q.tolist(), self.noise_percent)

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
    def _check_error(self) -> Judgement:
        if self.singular():
            self.pass_check("predict_error", False, "The arm is singular here (κ = ∞): bend "
                            "the elbow first.")  # fmt: skip
            return None
        value = typed_value(self, self.worst_error, "%")
        if value is None:
            return None
        sigma = self.current_analysis().singular_values
        return diagnose_error(value, self.noise_percent, float(sigma[0]), float(sigma[-1]))

    # -- output ---------------------------------------------------------------------------
    def overlays(self) -> tuple[Overlay, ...]:
        """ν and the noise circle at the tip; the joint-rate errors beside the arm."""
        if self.singular():
            return ()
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
        )

    def readouts(self) -> tuple[Readout, ...]:
        """The command and noise; once predicted, the measured and exact worst errors."""
        out = [
            Readout("speed", "‖ν‖", self.speed, f"{fmt(self.speed)} m/s"),
            Readout("noise", "ε = ‖δν‖/‖ν‖", self.noise_percent, f"{self.noise_percent:.3g} %"),
            Readout("drawing", "drawn", NOISE_DRAW, f"noise ×{NOISE_DRAW:g}; ν ×{ARROW_SCALE:g}"),
        ]
        if not self.worst_error.revealed or self.singular():
            return tuple(out)
        J = self.robot.task_jacobian(self.q)
        rel = 100.0 * relative_errors(J, self.nu(), self.noise())
        kappa = self.current_analysis().condition_number
        exact = worst_case(J, self.level())[2] * self.noise_percent
        out += [
            Readout("worst", "worst ‖δθ̇‖/‖θ̇‖ of the draws", float(rel.max()),
                    f"{rel.max():.3g} %"),
            Readout("exact", "worst case, ν ∥ u_max, δν ∥ u_min", exact,
                    f"{exact:.3g} % = κ·ε = {fmt(kappa)}·{self.noise_percent:.3g} %"),
        ]  # fmt: skip
        return tuple(out)

    def _sweep_now(self) -> tuple[Array, Array, Array]:
        key = (self.direction, self.noise_percent, self.seed, self.robot.link_lengths)
        if key != self._sweep_key:
            unit = noise_samples(np.array([1.0, 0.0]), 1.0, SAMPLES, self.seed)
            which = "u_max" if self.direction == DIRECTIONS[0] else "u_min"
            lengths = (self.robot.link_lengths[0], self.robot.link_lengths[1])
            self._sweep = sweep(lengths, which, self.level(), unit)
            self._sweep_key = key
        return self._sweep

    def plots(self) -> tuple[Plot, ...]:
        """Once predicted: worst and median relative joint-rate error against κ, and κ·ε."""
        if not self.worst_error.revealed:
            return ()
        kappa, worst, median = self._sweep_now()
        return (
            Plot(
                "error_vs_kappa",
                "relative joint-rate error vs κ (elbow angle 6°…174°)",
                "κ",
                kappa,
                (
                    Series("worst of the draws [%]", worst, RED),
                    Series("median [%]", median, ORANGE),
                    Series("bound κ·ε [%]", kappa * self.noise_percent, (0.4, 0.4, 0.4)),
                ),
            ),
        )

    def current_messages(self) -> tuple[Message, ...]:
        """A prompt to predict first; a warning at a singularity."""
        if self.singular():
            return (Message("warning", "Singular (κ = ∞): J⁻¹ does not exist here; bend the "
                            "elbow."),)  # fmt: skip
        if not self.worst_error.revealed:
            return (Message("info", "Predict first (exercises): the measured errors and the "
                            "plot against κ appear once you have."),)  # fmt: skip
        return ()


LESSON = ErrorAmplification
