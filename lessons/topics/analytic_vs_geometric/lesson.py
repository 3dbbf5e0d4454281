r"""Lesson ``analytic-vs-geometric``: a closed loop in joint space shows that the ω rows of
the geometric Jacobian are not the derivative of any orientation angles.

Seed 000 defines J = ∂f/∂θ "for position and orientation": for the orientation that holds
only for the *analytic* Jacobian of some angle set, J_a = E⁻¹J_ω; the geometric J_ω (what
every other lesson uses) is not the derivative of anything (:mod:`.angles`).
"""

from __future__ import annotations

import math

import numpy as np

from jacobian_tutor.lessons.framework import Arrow, Lesson, Message, Question, Readout, Slider
from jacobian_tutor.lessons.framework.base import Drawn
from jacobian_tutor.lessons.framework.colors import ORANGE, PURPLE
from jacobian_tutor.lessons.topics.analytic_vs_geometric.angles import (
    analytic_jacobian,
    angular_jacobian,
    curl,
    loop_integral,
    rate_map,
    rpy,
)
from jacobian_tutor.lessons.topics.analytic_vs_geometric.predictions import LOCK_CHOICE, LOOP_CHOICE


class AnalyticVsGeometric(Lesson):
    """∮ J_ω dθ ≠ 0 round a closed joint loop; J_a = E⁻¹J_ω and gimbal lock."""

    id = "analytic-vs-geometric"
    title = "Geometric vs analytic Jacobian"
    goal = "See why the ω rows of J are not the derivative of any angles, and what J_a is."
    robots = ("ur5", "panda")
    prerequisites = ("screw-axes",)  # the ω rows of the space/body Jacobians
    panel_shows = ("rank",)
    hand = True  # drag the hand to pose the arm: the loop starts there
    text = r"""
For position, J_v = ∂p/∂θ. For orientation, the rows J_ω give the angular velocity
ω = J_ω θ̇, and it is tempting to read them as the derivative of "the orientation angles".
They are not, for any angles.

**Do.** Pick two joints a and b and a loop size δ: the loop turns joint a by +δ, then b by
+δ, then a by −δ, then b by −δ. The arm ends exactly where it started, and so do its
roll-pitch-yaw angles. Integrate J_ω dθ along the way, as you would integrate the
derivative of an angle: would any function α(θ) with J_ω as its Jacobian give ∮ dα = 0?
The loop's readouts appear once you predict.

Real angles have the **analytic Jacobian** J_a = ∂(r, p, y)/∂θ = E⁻¹J_ω, with ω = E·(ṙ, ṗ,
ẏ): E maps the angles' rates to ω. Once you have predicted the loop, compare the "curl"
readouts of J_a and J_ω; det E is shown once you predict where J_a blows up.

**Predict, then verify.** What is ∮ J_ω dθ round the loop? Where does J_a blow up?
"""

    joint_a = Slider("joint a", 1, lambda self: self.robot.nq, 1, 1.0, group="loop")
    joint_b = Slider("joint b", 1, lambda self: self.robot.nq, 1, 2.0, group="loop")
    delta = Slider("loop size δ", 1, 30, 1, 10.0, "deg", group="loop")
    loop = Question(
        "∮ J_ω dθ round the loop is…", "Check the loop",
        "predicted ∮ J_ω dθ round a closed loop", choice=LOOP_CHOICE,
        hides=("loop", "guess", "rpy_change", "curl_w", "curl_a"),
    )  # fmt: skip
    lock = Question(
        "J_a = E⁻¹J_ω blows up…", "Check", "predicted where the analytic Jacobian blows up",
        choice=LOCK_CHOICE, hides=("det_e",),  # its label and value: det E = cos p
    )  # fmt: skip

    # -- the math -------------------------------------------------------------------------
    def joints(self) -> tuple[int, int]:
        """(a, b), 0-based."""
        return int(round(self.joint_a)) - 1, int(round(self.joint_b)) - 1

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """ω_a and ω_b (unit joint axes) at the hand; two different joints are needed."""
        a, b = self.joints()
        J_w = angular_jacobian(self.robot, self.q)
        p = self.robot.task_point(self.q)
        arrows = (
            Arrow("omega_a", p, 0.2 * J_w[:, a], ORANGE, "ω_a"),
            Arrow("omega_b", p, 0.2 * J_w[:, b], PURPLE, "ω_b"),
        )
        if a == b:
            return (*arrows, Message("warning", "Pick two different joints a and b for the loop."))
        return arrows

    def readouts(self) -> tuple[Readout, ...]:
        """The hand's (r, p, y) and det E (once the lock is predicted); the loop and the two
        curls (once the loop is)."""
        angles = rpy(self.robot, self.q)
        det_e = float(np.linalg.det(rate_map(angles)))
        deg = ", ".join(f"{round(math.degrees(x), 1) + 0.0:.1f}" for x in angles)  # no -0.0
        out = [
            Readout("rpy", "(roll, pitch, yaw)", float(angles[1]), f"({deg})°"),
            Readout("det_e", "det E = cos(pitch)", det_e, f"{det_e:.3f}"),
        ]
        a, b = self.joints()
        if a == b or not self.loop.revealed:  # no loop, or hidden (hides=): not computed
            return tuple(out)
        d = math.radians(self.delta)
        J_w = angular_jacobian(self.robot, self.q)
        loop = loop_integral(self.robot, self.q, a, b, d)
        guess = d * d * np.cross(J_w[:, a], J_w[:, b])
        lo, hi = min(a, b), max(a, b)
        c_w = curl(angular_jacobian, self.robot, self.q, lo, hi)
        out += [
            Readout("loop", "∮ J_ω dθ", float(np.linalg.norm(loop)), _vec(loop) + " rad"),
            Readout("guess", "δ²·(ω_a × ω_b)", float(np.linalg.norm(guess)), _vec(guess) + " rad"),
            Readout("rpy_change", "change of (r, p, y) round the loop", 0.0, "0 (same θ)"),
            Readout("curl_w", "curl of J_ω (joints a<b)", float(np.linalg.norm(c_w)), _vec(c_w)),
        ]
        if abs(det_e) > 1e-3:
            c_a = curl(analytic_jacobian, self.robot, self.q, lo, hi)
            out.append(Readout("curl_a", "curl of J_a", float(np.linalg.norm(c_a)), _vec(c_a)))
        return tuple(out)


def _vec(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{x:+.4f}" for x in v) + ")"


LESSON = AnalyticVsGeometric
