"""Verdicts on the two predictions of ``minimum-norm``, each diagnosing the usual mistakes.

Each returns a :class:`~lessons.exercises.Verdict`. A prediction within 1 % (or 0.002
absolute) is right.
"""

from __future__ import annotations

import math

from jacobian_tutor.lessons.exercises import Mistake, Verdict
from jacobian_tutor.lessons.exercises.typed_number import check_number
from jacobian_tutor.lessons.framework import fmt

UNITS = r"rad/s|m/s"  # what a typed answer may end with
RTOL, ATOL = 0.01, 0.002


def judge_norm(text: str, a: float, s: float) -> Verdict:
    """the typed answer against ‖J⁺ν + s·n‖ = √(a² + s²), a = ‖J⁺ν‖, n a unit null direction.

    Usual mistakes: a + s (parallel), a (null motion costs nothing), |a − s| (cancels),
    √(a² + s) (s not squared).
    """
    right = math.hypot(a, s)
    verify = f"Verify: set s = {s:g} and read ‖θ̇‖ = {fmt(right)} rad/s in the panel."
    praise = (
        f"√({fmt(a)}² + {s:g}²) = {fmt(right)}. J⁺ν = Jᵀ(JJᵀ)⁻¹ν lies in the row "
        "space of J, n in its null space: they are orthogonal, so the lengths add like the "
        "sides of a right triangle, and s = 0 is the shortest."
    )
    mistakes = (
        Mistake(a + s, "You added the lengths, as if J⁺ν and n pointed the same way. They are "
             "orthogonal (J⁺ν is in the row space of J, n in its null space): Pythagoras "
             "instead."),
        Mistake(a, "Null-space motion leaves the tip still, but the joints do move: it adds to "
             "‖θ̇‖. By how much, if n is orthogonal to J⁺ν?"),
        Mistake(abs(a - s), "A null-space motion cannot shorten J⁺ν: the two are orthogonal, "
             "nothing cancels."),
        Mistake(math.sqrt(a * a + s), "Square s as well: √(‖J⁺ν‖² + s²)."),
    )  # fmt: skip

    def otherwise(value: float) -> str:
        return f"You gave {fmt(value)} rad/s. Is n orthogonal to J⁺ν?"

    return check_number(
        text,
        right,
        praise=praise,
        mistakes=mistakes,
        otherwise=otherwise,
        verify=verify,
        rtol=RTOL,
        atol=ATOL,
        units=UNITS,
    )


def judge_residual(text: str, lost: float, kept: float) -> Verdict:
    """the typed answer against min ‖Jθ̇ − ν‖ = ``lost`` = |u_minᵀν| at a rank-deficient posture;
    ``kept`` is the size of the part of ν that J can still produce.

    Usual mistakes: 0 (J⁺ always reaches ν), ‖ν‖ (all of ν is lost), ``kept`` (swapped).
    """
    verify = (
        f"Verify: stretched (press 'stretch the arm' if it is not), the readout 'smallest "
        f"‖Jθ̇ − ν‖ of any θ̇' is {fmt(lost)} m/s; try θ̇ itself (any 3 numbers) and see that "
        "none gets closer."
    )
    praise = (
        f"{fmt(lost)} m/s: the part of ν along the arm (|u_minᵀν|), which no joint "
        "motion can produce; J⁺ν delivers the rest exactly."
    )
    mistakes = (
        Mistake(0.0, "J⁺ν reaches ν only when ν lies in the range of J. Stretched, the tip "
             "cannot move along the arm: that part of ν is lost whatever θ̇ is."),
        Mistake(math.hypot(lost, kept), "Not all of ν is lost: only its part along the arm. The "
             "part across the arm is still reachable, and J⁺ν produces it."),
        Mistake(kept, "That is the part of ν the arm can still produce (across the arm); the "
             "error is the other part, along the arm."),
    )  # fmt: skip

    def otherwise(value: float) -> str:
        return f"You gave {fmt(value)} m/s. Which part of ν can a stretched arm not make?"

    return check_number(
        text,
        lost,
        praise=praise,
        mistakes=mistakes,
        otherwise=otherwise,
        verify=verify,
        rtol=RTOL,
        atol=ATOL,
        units=UNITS,
    )
