"""Verdicts on the two predictions of ``analytic-vs-geometric`` (choices)."""

from __future__ import annotations

from jacobian_tutor.lessons.exercises import MultipleChoice

LOOP_OPTIONS = (
    "(choose one)",
    "zero: the arm is back where it started",
    "not zero: ω is not the rate of any angles",
    "zero for roll-pitch-yaw, not for other angles",
)
_LOOP_FEEDBACK = (
    "Pick an answer first.",
    "The hand's orientation is back, yes, and so is any set of angles computed from it "
    "(the readout 'change of (r, p, y)' is 0). But ∮ J_ω dθ is not: about δ²·(ω_a × ω_b). "
    "So J_ω is not ∂α/∂θ of any angles α(θ), or the loop would give ∮ dα = 0.",
    "Turning about ω_a, then ω_b, then back about each does not cancel: rotations do not "
    "commute, and the leftover is δ²·(ω_a × ω_b). Any angles α(θ) would return to their "
    "start (∮ dα = 0), so no angle set has J_ω as its Jacobian: J_ω is the geometric "
    "Jacobian, J_a = E⁻¹J_ω the analytic one.",
    "No angles at all: roll-pitch-yaw, like every function of θ, gives ∮ dα = 0 (readout: "
    "0), while ∮ J_ω dθ does not vanish.",
)
LOCK_OPTIONS = (
    "(choose one)",
    "at pitch ±90°, whatever the arm does",
    "only where the arm itself is singular",
    "never: E is a rotation",
)
_LOCK_FEEDBACK = (
    "Pick an answer first.",
    "ω = E(r, p, y)·(ṙ, ṗ, ẏ) with det E = cos p: at p = ±90° roll and yaw turn about the same "
    "axis (gimbal lock) and E cannot be inverted. J_a = E⁻¹J_ω blows up there even where "
    "J_ω is fine: a singularity of the angles, not of the arm.",
    "J_a = E⁻¹J_ω fails also where E does, at p = ±90° (det E = cos p), whatever the arm's "
    "own J is. Verify: the readout det E.",
    "E's columns are the three rotation axes (x̂ turned twice, ŷ turned once, ẑ); they "
    "are not orthogonal, and at p = ±90° two of them coincide (det E = cos p = 0).",
)


LOOP_CHOICE = MultipleChoice(LOOP_OPTIONS, _LOOP_FEEDBACK, right=2)  # "not zero"


LOCK_CHOICE = MultipleChoice(LOCK_OPTIONS, _LOCK_FEEDBACK, right=1)  # "at pitch ±90°"
