"""Verdicts on the two predictions of ``minimum-norm``, each diagnosing the usual mistakes.

Each returns ``(right, feedback)``. A prediction within 1 % (or 0.002 absolute) is right.
"""

from __future__ import annotations

import math

from jacobian_tutor.lessons.framework.legacy import fmt
from jacobian_tutor.lessons.topics.typed_number import Slip, diagnose_number

RTOL, ATOL = 0.01, 0.002


def diagnose_norm(value: float, a: float, s: float) -> tuple[bool, str]:
    """``value`` against ‖J⁺ν + s·n‖ = √(a² + s²), a = ‖J⁺ν‖, n a unit null direction.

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
    slips = (
        Slip(a + s, "You added the lengths, as if J⁺ν and n pointed the same way. They are "
             "orthogonal (J⁺ν is in the row space of J, n in its null space): Pythagoras "
             "instead."),
        Slip(a, "Null-space motion leaves the tip still, but the joints do move: it adds to "
             "‖θ̇‖. By how much, if n is orthogonal to J⁺ν?"),
        Slip(abs(a - s), "A null-space motion cannot shorten J⁺ν: the two are orthogonal, "
             "nothing cancels."),
        Slip(math.sqrt(a * a + s), "Square s as well: √(‖J⁺ν‖² + s²)."),
    )  # fmt: skip
    otherwise = f"Not quite ({fmt(value)} rad/s). Is n orthogonal to J⁺ν?"
    return diagnose_number(value, right, praise, slips, otherwise, verify, RTOL, ATOL)


def diagnose_residual(value: float, lost: float, kept: float) -> tuple[bool, str]:
    """``value`` against min ‖Jθ̇ − ν‖ = ``lost`` = |u_minᵀν| at a rank-deficient posture;
    ``kept`` is the size of the part of ν that J can still produce.

    Usual mistakes: 0 (J⁺ always reaches ν), ‖ν‖ (all of ν is lost), ``kept`` (swapped).
    """
    verify = (
        f"Verify: the readout 'smallest ‖Jθ̇ − ν‖' is {fmt(lost)} m/s; try θ̇ itself (any 3 "
        "numbers) and see that none gets closer."
    )
    praise = (
        f"{fmt(lost)} m/s: the part of ν along the arm (|u_minᵀν|), which no joint "
        "motion can produce; J⁺ν delivers the rest exactly."
    )
    slips = (
        Slip(0.0, "J⁺ν reaches ν only when ν lies in the range of J. Stretched, the tip "
             "cannot move along the arm: that part of ν is lost whatever θ̇ is."),
        Slip(math.hypot(lost, kept), "Not all of ν is lost: only its part along the arm. The "
             "part across the arm is still reachable, and J⁺ν produces it."),
        Slip(kept, "That is the part of ν the arm can still produce (across the arm); the "
             "error is the other part, along the arm."),
    )  # fmt: skip
    otherwise = f"Not quite ({fmt(value)} m/s). Which part of ν can a stretched arm not make?"
    return diagnose_number(value, lost, praise, slips, otherwise, verify, RTOL, ATOL)
