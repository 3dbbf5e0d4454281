"""Verdicts on the two predictions of ``nullspace``: why the tip does not move under the
null-space jog (a choice), and a null direction n of a given 2×3 J (typed, J n = 0).

The null-direction question's J comes from its round
(:class:`~lessons.framework.predict.Prediction` counts them); the lesson commits the
:class:`~lessons.exercises.Verdict` and shows what it hid (:func:`null_revealed`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from lessons.exercises import Mistake, MultipleChoice, Verdict, check_null_vector
from lessons.framework import short
from lessons.types import Array

WHY = (
    "(choose one)",
    "because θ̇₀ is projected onto the null space of J, so J(I−J⁺J)θ̇₀ = 0",
    "because the joint-speed limit is too low to move the tip",
    "because J⁺ is the exact inverse of J, so J⁺J = I",
    "because the secondary objective is already at its optimum",
)
WHY_FEEDBACK = (
    "Pick an answer first.",
    "Right: N = I − J⁺J maps any θ̇₀ into the null space, and JN = J − JJ⁺J = 0.",
    "No: nothing is limited; ‖J N θ̇₀‖ stays ~1e-16 whatever the jog speed.",
    "No: J is not square and J⁺J ≠ I; were it I, N would be 0 and nothing would move.",
    "No: the objective keeps changing (see its plot), and the jog needs no objective.",
)
WHY_CHOICE = MultipleChoice(WHY, WHY_FEEDBACK, right=1)  # "projected onto the null space"
# The 2×3 Jacobians of the null-direction prediction (rows r1, r2; n ∥ r1 × r2).
NULL_CASES = (
    ((1.0, 0.0, 1.0), (0.0, 1.0, 1.0)),
    ((1.0, 2.0, 1.0), (0.0, 1.0, 1.0)),
    ((2.0, 1.0, 0.0), (1.0, 1.0, 1.0)),
    ((1.0, 1.0, 0.0), (0.0, 1.0, 2.0)),
    ((-1.0, 2.0, 1.0), (1.0, 0.0, 1.0)),
)


def null_case(round_: int) -> Array:
    """Round ``round_``'s 2×3 J (2, 3) of the null-direction prediction (the cases repeat)."""
    return np.array(NULL_CASES[round_ % len(NULL_CASES)])


def matrix_text(J: ArrayLike) -> str:
    """``[1 0 1; 0 1 1]``: a small matrix of round numbers, rows separated by ``;``."""
    return "[" + "; ".join(" ".join(f"{x:g}" for x in row) for row in np.asarray(J)) + "]"


def check_null(answer: str, J: ArrayLike) -> Verdict:
    """A typed n with J n = 0 (any nonzero multiple); row 1, row 2 and r1 × r2 with the
    middle component's sign forgotten are each diagnosed, and a wrong n is told J·n."""
    r1, r2 = np.asarray(J, dtype=float)
    n = np.cross(r1, r2)  # (3,)
    slip = n * np.array([1.0, -1.0, 1.0])  # the middle component's sign forgotten
    mistakes = (
        Mistake(r1, "That is row 1 of J, the direction J measures: n must be "
                "perpendicular to both rows (try r1 × r2)."),
        Mistake(r2, "That is row 2 of J: n must be perpendicular to both rows (r1 × r2)."),
        Mistake(slip, "Check the middle component of r1 × r2: it is a3·b1 − a1·b3."),
    )  # fmt: skip
    return check_null_vector(answer, J, mistakes=mistakes)


def null_revealed(J: ArrayLike) -> str:
    """What committing the null-direction prediction shows: n ∥ r1 × r2, and what it means."""
    n = np.cross(*np.asarray(J, dtype=float))
    return (
        f" n ∥ r1 × r2 = {short(n)}: J n = 0, so θ̇ = J⁺ν + s·n gives the "
        "same tip velocity for every s — the null-space jog moves the arm along such an n."
    )
