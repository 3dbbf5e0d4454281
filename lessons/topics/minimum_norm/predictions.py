"""Verdicts on the two predictions of ``minimum-norm``, each diagnosing the usual mistakes.

Each returns a :class:`~lessons.exercises.Verdict`. A prediction within 1 % (or 0.002
absolute) is right.
"""

from __future__ import annotations

import math

from jacobian_tutor.lessons.exercises import Mistake, MultipleChoice, Verdict
from jacobian_tutor.lessons.exercises.typed_number import check_number
from jacobian_tutor.lessons.framework import fmt

UNITS = r"rad/s|m/s"  # what a typed answer may end with
SHAPE_OPTIONS = (
    "(choose one)",
    "is smallest at s = 0 and grows the same way on both sides",
    "stays the same for every s: the tip velocity does not change",
    "grows steadily from s = −1 to s = 1",
    "is largest at s = 0",
)
SHAPE_FEEDBACK = (
    "Pick an answer first.",
    "Right: J⁺ν = Jᵀ(JJᵀ)⁻¹ν lies in the row space of J and n in its null space, so they "
    "are orthogonal and ‖J⁺ν + s·n‖ = √(‖J⁺ν‖² + s²): a curve symmetric in s with its "
    "minimum ‖J⁺ν‖ at s = 0. Move s and watch the ‖θ̇‖ readout and the plot over s.",
    "The tip velocity Jθ̇ stays ν, but the joints move more: the null part s·n adds to θ̇ "
    "itself. J⁺ν and n are orthogonal, so ‖θ̇‖ = √(‖J⁺ν‖² + s²), smallest at s = 0.",
    "That would be true if n pointed along J⁺ν. It is orthogonal to it (n is in the null "
    "space of J, J⁺ν in its row space), so ±s add the same: √(‖J⁺ν‖² + s²), least at s = 0.",
    "Upside down: ‖J⁺ν + s·n‖ = √(‖J⁺ν‖² + s²) is least at s = 0. That is the "
    "pseudoinverse's promise: J⁺ν is the shortest θ̇ giving ν.",
)
#: "How does ‖θ̇‖ change with s?" (one answer: J⁺ν ⟂ n).
SHAPE_CHOICE = MultipleChoice(SHAPE_OPTIONS, SHAPE_FEEDBACK, right=1)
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
        "sides of a right triangle."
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
