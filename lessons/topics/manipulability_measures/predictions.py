"""Verdicts on the two predictions of ``manipulability-measures``."""

from __future__ import annotations

import math

from jacobian_tutor.lessons.exercises import Mistake, MultipleChoice, Verdict
from jacobian_tutor.lessons.exercises.typed_number import check_number
from jacobian_tutor.lessons.framework import fmt

RTOL = 0.01
SENTENCE = (
    "“Each singular value is a measure of how strongly the corresponding joint motion contributes.”"
)
SENTENCE_OPTIONS = (
    "(choose one)",
    "wrong: σᵢ belongs to a combination of joints, vᵢ",
    "right: σᵢ is joint i's contribution",
    "right, but only for the Panda",
)
_SENTENCE_FEEDBACK = (
    "Pick an answer first.",
    "J = Σ σᵢ uᵢ vᵢᵀ: σᵢ is how far the hand moves (along uᵢ) per unit of the joint motion "
    "vᵢ, a column of V that in general moves several joints at once. There are only m "
    "singular values (3 here) for n joints (6 or 7), and none is 'joint i's'. Verify: the "
    "readout v_min lists how much each joint takes part in the weakest motion.",
    "There are 3 singular values of J_v for 6 or 7 joints, so they cannot be one per "
    "joint; each belongs to a joint combination vᵢ (see the readout v_min: several joints "
    "move). A joint's own contribution is its column of J, Jᵢ.",
    "On every arm σᵢ belongs to vᵢ, a combination of joints (the readout v_min on the "
    "UR5 moves several joints too).",
)


def judge_mu1(text: str, s_max: float, s_min: float) -> Verdict:
    """The typed ``text`` against μ1 = σmax/σmin of the linear ellipsoid.

    Usual mistakes: μ2 = (σmax/σmin)² (λ for σ), σmin/σmax (inverted), √(σmax/σmin) (the
    square root taken of σ instead of λ), σmax·σmin (a product, like μ3).
    """
    right = s_max / s_min
    verify = f"Verify: the readout 'measures, linear' shows μ1 = {fmt(right)}."
    praise = (
        f"μ1 = √(λmax/λmin) with λᵢ = σᵢ² the eigenvalues of A = J_v J_vᵀ, so "
        f"μ1 = σmax/σmin = {fmt(right)} (the condition number of J_v)."
    )
    mistakes = (
        Mistake(right * right, "That is μ2 = λmax/λmin: λᵢ = σᵢ², and μ1 takes the square root "
             "of the ratio."),
        Mistake(1.0 / right, "Inverted: μ1 ≥ 1, the long axis over the short one."),
        Mistake(math.sqrt(right), "The square root is of λmax/λmin = (σmax/σmin)², which gives "
             "σmax/σmin."),
        Mistake(s_max * s_min, "A product measures size (like μ3); μ1 measures shape: a ratio."),
    )  # fmt: skip

    def otherwise(value: float) -> str:
        return f"You gave {fmt(value)}. λᵢ of A = J_v J_vᵀ are σᵢ²."

    return check_number(
        text, right, praise=praise, mistakes=mistakes, otherwise=otherwise, verify=verify, rtol=RTOL
    )


# right: "wrong: a combination of joints"
SENTENCE_CHOICE = MultipleChoice(SENTENCE_OPTIONS, _SENTENCE_FEEDBACK, right=1)
