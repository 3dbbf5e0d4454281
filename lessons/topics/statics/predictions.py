"""Verdicts on the two predictions of ``statics``, diagnosing the usual mistakes."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.exercises import MultipleChoice
from jacobian_tutor.lessons.exercises.predict import (
    Mistake,
    Verdict,
    check_numbers,
    half_unit,
    told_apart,
    vector_text,
)

ATOL = 0.02  # N·m: the slack of a careful hand computation
J_HALF_UNIT = 0.0005  # J is shown with three decimals (Readout.matrix ".3f")
ZERO_OPTIONS = (
    "(choose one)",
    "along the arm",
    "across the arm",
    "none: every force needs some torque",
    "every direction",
)
_ZERO_FEEDBACK = (
    "Pick an answer first.",
    "Stretched, both columns of J are across the arm, so Jᵀ F takes only F's component "
    "across it: a force along the arm gives τ = Jᵀ F = 0. The links carry it in tension or "
    "compression, like a rope or a pillar. Verify: point F along the arm (the readout of τ "
    "drops to 0).",
    "Across the arm every joint has a lever arm (l1 + l2, then l2): that is the direction "
    "that needs the most torque. Verify: point F across the arm.",
    "Not at a singularity: there Jᵀ has a null space, the lost direction u_min, and a force "
    "along it needs no torque. Verify: point F along the stretched arm.",
    "Jᵀ still has rank 1 stretched; only one direction is free.",
)


def torque_tolerance(J: ArrayLike, F: ArrayLike) -> float:
    """How far a τ computed from J and F *as displayed* (J to three decimals, F and τ to
    three significant digits) may be from Jᵀ F, in N·m: :data:`ATOL` plus what the
    displayed roundings carry through τ = Jᵀ F, plus τ's own rounding."""
    J, F = np.asarray(J, dtype=float), np.asarray(F, dtype=float)
    dF = half_unit(F)  # (2,)
    carried = J_HALF_UNIT * np.abs(F).sum() + np.abs(J).T @ dF  # (2,) per τᵢ
    return ATOL + float(np.max(carried + half_unit(J.T @ F)))


def torque_mistakes(J: ArrayLike, F: ArrayLike) -> tuple[Mistake, ...]:
    """The usual mistakes of τ = Jᵀ F: J F (no transpose), −Jᵀ F (the torque of the load
    instead of the push), and swapped joints."""
    J, F = np.asarray(J, dtype=float), np.asarray(F, dtype=float)
    tau = J.T @ F
    return (
        Mistake(J @ F, "That is J·F: torques come from Jᵀ (τ = Jᵀ F), the dual of v = Jθ̇."),
        Mistake(
            -tau,
            "The sign: τ = Jᵀ F is what the motors apply to push with F on the "
            "load; −Jᵀ F is what the load does to the arm.",
        ),  # fmt: skip
        Mistake(
            tau[::-1],
            "The joints are swapped: τ1 is the first row of Jᵀ F (column 1 of J dotted with F).",
        ),  # fmt: skip
    )


def distinct_torques(J: ArrayLike, F: ArrayLike) -> bool:
    """Whether τ = Jᵀ F is told apart from every usual mistake (:func:`torque_mistakes`)
    within :func:`torque_tolerance`: what a new round is drawn to meet."""
    tau = np.asarray(J, dtype=float).T @ np.asarray(F, dtype=float)
    return told_apart(tau, torque_mistakes(J, F), atol=torque_tolerance(J, F))


def check_torques(text: str, J: ArrayLike, F: ArrayLike) -> Verdict:
    """Typed τ (2 numbers) against Jᵀ F within :func:`torque_tolerance` (the precision of
    the numbers on screen), diagnosing :func:`torque_mistakes`."""
    J, F = np.asarray(J, dtype=float), np.asarray(F, dtype=float)
    tau = J.T @ F
    verdict = check_numbers(text, tau, atol=torque_tolerance(J, F), mistakes=torque_mistakes(J, F))
    if verdict.correct:
        return Verdict(
            "correct",
            f"τ = Jᵀ F = {vector_text(tau)} N·m: each τᵢ is column i of J (the hand's "
            "velocity from joint i) dotted with F, the power balance τᵀθ̇ = Fᵀv.",
            verdict.given,
            mistakes=verdict.mistakes,
        )
    return verdict


ZERO_CHOICE = MultipleChoice(ZERO_OPTIONS, _ZERO_FEEDBACK, right=1)  # "along the arm"
