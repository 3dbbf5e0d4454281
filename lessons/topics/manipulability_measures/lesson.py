r"""Lesson ``manipulability-measures``: μ1, μ2, μ3 and the linear vs angular ellipsoids of a
spatial arm (Modern Robotics §5.4), and the seed's sentence about singular values, corrected.

The 6×n Jacobian mixes m/s and rad/s, so it is split: J_v (the hand's linear velocity) and
J_ω (its angular velocity), each with its own ellipsoid and its own three measures
(:mod:`.measures`).
"""

from __future__ import annotations

import numpy as np

from jacobian_tutor.lessons.exercises import Verdict
from jacobian_tutor.lessons.exercises.units import NO_UNIT
from jacobian_tutor.lessons.framework import (
    Choice,
    Ellipsoid,
    Lesson,
    Question,
    Readout,
    already_shown,
    fmt,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.colors import BLUE, PURPLE
from jacobian_tutor.lessons.framework.formatting import fmt_number
from jacobian_tutor.lessons.topics.manipulability_measures.measures import (
    ellipsoid_axes,
    measures,
    split,
    weakest_combination,
)
from jacobian_tutor.lessons.topics.manipulability_measures.predictions import (
    SENTENCE,
    SENTENCE_CHOICE,
    judge_mu1,
)

SHOW = ("linear (J_v, m/s)", "angular (J_ω, rad/s)", "both")
LINEAR_DRAW, ANGULAR_DRAW = 0.25, 0.1  # m drawn per m/s, per rad/s


class ManipulabilityMeasures(Lesson):
    """μ1, μ2, μ3 of J_v J_vᵀ and J_ω J_ωᵀ; v_min as a combination of joints."""

    id = "manipulability-measures"
    title = "μ1, μ2, μ3: linear and angular"
    goal = "Read three manipulability measures off two ellipsoids, and see what σᵢ belongs to."
    robots = ("ur5", "panda")
    prerequisites = ("manipulability", "screw-axes")  # a spatial J's v and ω rows
    panel_shows = ("rank",)  # the lesson shows σ, μ and κ per part itself
    hand = True  # drag the hand to pose the arm: both ellipsoids follow
    text = rf"""
A spatial arm's J (6×n) stacks the hand's linear velocity rows J_v (m/s) over its angular
velocity rows J_ω (rad/s). One ellipsoid for both would mix units, so there are two: the
**linear** one (blue, {LINEAR_DRAW:g} m per m/s) and the **angular** one (purple,
{ANGULAR_DRAW:g} m per rad/s), each {{Jθ̇ : ‖θ̇‖ ≤ 1}} for its part.

Modern Robotics measures each with A = J Jᵀ and its eigenvalues λᵢ = σᵢ²:
**μ1 = √(λmax/λmin)** and **μ2 = λmax/λmin** (1 when the ellipsoid is a ball, large when
long and thin), and **μ3 = √det A** (proportional to its volume). Drag the hand, or bend
the elbow and wrist: the two ellipsoids change differently.

**Predict, then verify.** From σ of J_v in the panel, predict μ1 of the linear ellipsoid.
Then judge this sentence, often read in notes on σ: {SENTENCE}
"""

    show = Choice("ellipsoid", SHOW, SHOW[2], group="ellipsoids")
    mu1 = Question(
        "predict μ1 (linear)", "Check μ1", "predicted μ1 of the linear ellipsoid",
        placeholder="a number ≥ 1", key=lambda self: tuple(self.q.tolist()),
        shown=already_shown("μ1", "posture"), judge=lambda self: self.judge_mu1(),
        unit=NO_UNIT, expected=lambda self: self.mu1_right(),
        answer=lambda self: f"μ1 = {fmt(self.mu1_right())}",
        inputs=("sigma_linear",), formula=lambda self, sigma: sigma.max() / sigma.min(),
    )  # fmt: skip
    sentence = Question(
        "the sentence is…", "Check", "corrected the sentence about singular values",
        choice=SENTENCE_CHOICE,
    )  # fmt: skip

    # -- the predictions ------------------------------------------------------------------
    def mu1_right(self) -> float:
        """μ1 = σmax/σmin of J_v (∞ where J_v is singular)."""
        s = measures(split(self.robot.jacobian(self.q))[0]).sigma
        return float(s[0] / s[-1]) if s[-1] >= 1e-9 else float("inf")

    def judge_mu1(self) -> Verdict:
        s = measures(split(self.robot.jacobian(self.q))[0]).sigma
        if s[-1] < 1e-9:
            return Verdict("invalid", "J_v is singular here (μ1 = ∞): move off it.")
        return judge_mu1(self.mu1.answer, float(s[0]), float(s[-1]))

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """The chosen ellipsoid(s) at the hand."""
        J_v, J_w = split(self.robot.jacobian(self.q))
        p = self.robot.task_point(self.q)
        out: list[Drawn] = []
        if self.show != SHOW[1]:
            out.append(Ellipsoid("linear", p, LINEAR_DRAW * ellipsoid_axes(J_v), BLUE, 0.4))
        if self.show != SHOW[0]:
            out.append(Ellipsoid("angular", p, ANGULAR_DRAW * ellipsoid_axes(J_w), PURPLE, 0.4))
        return tuple(out)

    def readouts(self) -> tuple[Read, ...]:
        """σ of each part; once predicted, μ1, μ2, μ3 of each; v_min of J_v."""
        parts = dict(zip(("linear", "angular"), split(self.robot.jacobian(self.q)), strict=True))
        out: list[Read] = []
        for name, J_part in parts.items():
            m = measures(J_part)
            unit = "m/s" if name == "linear" else "rad/s"
            label = f"σ of J_{'v' if name == 'linear' else 'ω'}"
            text = ", ".join(fmt(x) for x in m.sigma) + f" {unit}"
            out.append(Readout(f"sigma_{name}", label, float(m.sigma[-1]), text))
        if self.mu1.revealed:
            for name, J_part in parts.items():
                m = measures(J_part)
                text = f"μ1 = {fmt(m.mu1)}, μ2 = {fmt(m.mu2)}, μ3 = {fmt(m.mu3)}"
                out.append(Readout(f"mu_{name}", f"measures, {name}", m.mu1, text))
        s_min, v_min = weakest_combination(parts["linear"])
        moving = int(np.sum(np.abs(v_min) > 0.1))
        shown = ", ".join(fmt_number(x, "+.2f") for x in v_min)  # never "-0.00"
        text = f"{shown} ({moving} joints move)"
        out.append(Readout("v_min", "v_min of J_v (the weakest joint motion)", s_min, text))
        return tuple(out)


LESSON = ManipulabilityMeasures
