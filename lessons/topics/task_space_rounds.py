"""The rounds of task-space-control's two predictions about the loop's per-step factor
1 − Kp·Δt: the typed factor (its ``(Kp, Δt)`` cases, drawn per student, told apart from the
usual mistakes) and the error's trend (its cases and the choice with its explanations)."""

from __future__ import annotations

import functools
import math

import numpy as np

from jacobian_tutor.lessons.exercises import MultipleChoice

# The per-step factor's rounds cycle through three regimes of Kp·Δt (round 0: the error
# shrinks; 1: it flips sign and shrinks; 2: the loop diverges); each round draws its Kp (a
# whole number up to the slider's 60 1/s) and Δt from the student's generator, among the
# cases whose answer 1 − Kp·Δt is at least FACTOR_APART from every usual mistake (at
# Kp·Δt = 0.5, 1 − Kp·Δt = Kp·Δt; at Kp·Δt = 0.1, e^(−Kp·Δt) is within 0.005 of it).
FACTOR_REGIMES = ((0.55, 0.9), (1.1, 1.9), (2.2, 3.0))  # Kp·Δt of each regime
FACTOR_DTS = (0.02, 0.05)  # s
FACTOR_KP_MAX = 60  # 1/s: the Kp slider's top
FACTOR_APART = 0.07
FACTOR_ATOL = 0.01
# The trend question's rounds take four regimes of Kp·Δt in turn: the error shrinks keeping
# its sign, shrinks flipping it, keeps its size (the edge, Kp·Δt = 2), grows.
TREND_REGIMES = ((0.3, 0.9), (1.1, 1.9), (2.0, 2.0), (2.2, 3.0))
TREND_DTS = (0.02, 0.04, 0.05)  # s: Kp·Δt = 2 needs a whole Kp ≤ 60 (50 at 0.04, 40 at 0.05)
TREND_OPTIONS = (
    "(choose one)",
    "shrinks, keeping its sign",
    "shrinks, flipping its sign every step",
    "keeps its size, flipping its sign every step",
    "grows: the loop diverges",
)


def factor_mistake_values(kp: float, dt: float) -> tuple[float, ...]:
    """What the usual wrong factors give at ``(kp, dt)``: −(1 − Kp·Δt), |1 − Kp·Δt|,
    e^(−Kp·Δt), Kp·Δt, 1 + Kp·Δt (the order of :meth:`TaskSpaceControl.factor_mistakes`)."""
    x = kp * dt
    return (-(1 - x), abs(1 - x), math.exp(-x), x, 1 + x)


def factor_apart(kp: float, dt: float) -> float:
    """How far the answer 1 − Kp·Δt is from the nearest usual mistake that differs from it."""
    factor = 1 - kp * dt
    wrong = [abs(m - factor) for m in factor_mistake_values(kp, dt) if abs(m - factor) > 1e-9]
    return min(wrong)


@functools.cache
def factor_cases(regime: int) -> tuple[tuple[float, float], ...]:
    """Every ``(Kp, Δt)`` a round of ``regime`` (an index of :data:`FACTOR_REGIMES`) may
    draw: Kp whole 1/s up to :data:`FACTOR_KP_MAX`, Δt in :data:`FACTOR_DTS`, Kp·Δt in the
    regime's range and the answer :data:`FACTOR_APART` from every mistake."""
    lo, hi = FACTOR_REGIMES[regime]
    return tuple(
        (float(kp), dt)
        for dt in FACTOR_DTS
        for kp in range(1, FACTOR_KP_MAX + 1)
        if lo <= kp * dt <= hi and factor_apart(kp, dt) >= FACTOR_APART
    )


def draw_factor_case(rng: np.random.Generator, round_: int) -> tuple[float, float]:
    """Round ``round_``'s ``(Kp, Δt)``: its regime by the round number (the three in turn),
    the case drawn from ``rng`` (the student's generator of that round)."""
    cases = factor_cases(round_ % len(FACTOR_REGIMES))
    return cases[int(rng.integers(len(cases)))]


@functools.cache
def trend_cases(regime: int) -> tuple[tuple[float, float], ...]:
    """Every ``(Kp, Δt)`` a round of the trend question's ``regime`` (an index of
    :data:`TREND_REGIMES`) may draw: Kp whole 1/s up to :data:`FACTOR_KP_MAX`, Δt in
    :data:`TREND_DTS`."""
    lo, hi = TREND_REGIMES[regime]
    return tuple(
        (float(kp), dt)
        for dt in TREND_DTS
        for kp in range(1, FACTOR_KP_MAX + 1)
        if lo - 1e-9 <= kp * dt <= hi + 1e-9
    )


def trend_choice(kp: float, dt: float) -> MultipleChoice:
    """ "Near the goal, the error from step to step…" at ``(kp, dt)``: right by the factor
    1 − Kp·Δt (positive: shrinks keeping its sign; in (−1, 0): shrinks flipping it; −1:
    keeps its size; below −1: grows)."""
    x = kp * dt
    factor = 1 - x
    right = 1 if x < 1 else 2 if x < 2 - 1e-9 else 3 if x <= 2 + 1e-9 else 4
    step = f"One step e ← e − Kp·Δt·e multiplies e by 1 − Kp·Δt = 1 − {x:.3g} = {factor:.3g}"
    fate = {
        1: "positive and below 1: each step stops short of the goal, so e keeps its sign "
        "and shrinks to that fraction of itself",
        2: "between −1 and 0: each step overshoots the goal, so e flips its sign, but its "
        "size shrinks",
        3: "exactly −1: each step overshoots by as much as the error was, so e flips its "
        "sign and keeps its size: the edge of stability, never converging",
        4: "below −1: each step overshoots by more than the error was, so e flips its sign "
        "and grows: the loop diverges (the joint limits stop the arm)",
    }
    why = f"{step}, {fate[right]}."
    wrong = {
        1: "Not here: Kp·Δt > 1, so a step goes past the goal.",
        2: "The sign flips only when Kp·Δt > 1, and the size shrinks only when Kp·Δt < 2."
        if right != 1
        else "Kp·Δt < 1: a step stops short of the goal, so nothing flips.",
        3: "The size stays only at Kp·Δt = 2 exactly.",
        4: "The loop diverges only when Kp·Δt > 2.",
    }
    feedback = tuple(f"Right: {why}" if k == right else f"{wrong[k]} {why}" for k in (1, 2, 3, 4))
    return MultipleChoice(TREND_OPTIONS, ("Pick an answer first.", *feedback), right=right)
