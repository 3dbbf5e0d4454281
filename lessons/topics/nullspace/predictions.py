"""Verdicts on the predictions of ``nullspace``: why the tip does not move under the
null-space jog (a choice), a null direction n of a given 2×3 J (typed, J n = 0), and, on
the 3-link arm, the joint rates that hold the hand still at a pose the student sees
(:func:`check_still`: J is not given, its columns come from the joint positions); on the
Panda, how many independent joint motions keep a task of its 6×7 J (:func:`null_size_choice`:
the whole pose, 1; the position, 4; position and pointing direction, 2; the pointing
direction, 5).

Each typed question's numbers come from its round
(:class:`~lessons.framework.question.Prediction` counts them), drawn from the student's
generator of that round: reproducible for one student, different between students;
consecutive rounds draw from disjoint halves of the cases, so a new round is always another
one. Every case tells the diagnosed mistakes apart from the answer. The lesson's
:class:`~lessons.framework.question.Question` commits the :class:`~lessons.exercises.Verdict`
and its reveal shows what was hidden (:func:`null_revealed`).
"""

from __future__ import annotations

import functools
import itertools
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.exercises import Mistake, MultipleChoice, Verdict, check_null_vector
from jacobian_tutor.lessons.framework.question import short
from jacobian_tutor.lessons.types import Array

T = TypeVar("T")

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
    "Nothing is limited; ‖J N θ̇₀‖ stays ~1e-16 whatever the jog speed.",
    "J is not square and J⁺J ≠ I; were it I, N would be 0 and nothing would move.",
    "The objective keeps changing (see its plot), and the jog needs no objective.",
)
WHY_CHOICE = MultipleChoice(WHY, WHY_FEEDBACK, right=1)  # "projected onto the null space"
NULL_ENTRIES = (-2, -1, 0, 1, 2)  # the entries of the null-direction prediction's J


def _parallel(a: Array, b: Array) -> bool:
    """Whether two 3-vectors are parallel (either sign; a zero vector counts)."""
    return bool(np.linalg.norm(np.cross(a, b)) < 1e-9)


def tells_apart(J: ArrayLike, wrong: tuple[ArrayLike, ...]) -> bool:
    """Whether J (2, 3) has rank 2 and every ``wrong`` answer and the middle component's sign
    slip of n = r1 × r2 is told apart from n (not a multiple of it, not in the null space)."""
    J = np.asarray(J, dtype=float)
    n = np.cross(J[0], J[1])
    if np.linalg.norm(n) < 1e-9:
        return False
    slip = n * np.array([1.0, -1.0, 1.0])
    vectors = [np.asarray(w, dtype=float) for w in wrong] + [slip]
    return all(not _parallel(w, n) and np.linalg.norm(J @ w) > 1e-9 for w in vectors)


def _whole_case(a: tuple[int, ...], b: tuple[int, ...]) -> bool:
    """:func:`tells_apart` for rows of whole numbers with the rows as the mistakes, in exact
    arithmetic: n = a × b ≠ 0 with its middle and an outer component nonzero (a row is never
    a multiple of n nor in the null space: it is perpendicular to n, and J·a = (|a|², a·b))."""
    n = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    return n[1] != 0 and (n[0] != 0 or n[2] != 0)


@functools.cache
def null_cases() -> tuple[tuple[tuple[float, ...], ...], ...]:
    """Every 2×3 J of small whole numbers (:data:`NULL_ENTRIES`) the null-direction rounds
    may draw: rank 2, each row with at least two nonzero entries, the diagnosed mistakes
    (a row, the sign slip) told apart from the answer."""
    rows = [r for r in itertools.product(NULL_ENTRIES, repeat=3) if sum(x != 0 for x in r) >= 2]
    return tuple(
        (tuple(map(float, a)), tuple(map(float, b)))
        for a in rows
        for b in rows
        if _whole_case(a, b)
    )


def draw_half(cases: tuple[T, ...], round_: int, rng: np.random.Generator) -> T:
    """A case for round ``round_`` drawn from ``rng`` among ``cases[round_ % 2 :: 2]``: two
    consecutive rounds draw from disjoint halves, so they differ."""
    half = cases[round_ % 2 :: 2]
    return half[int(rng.integers(len(half)))]


def null_case(round_: int, rng: np.random.Generator) -> Array:
    """Round ``round_``'s 2×3 J (2, 3) of the null-direction prediction, drawn from ``rng``
    (the student's generator of the round) among :func:`null_cases`."""
    return np.array(draw_half(null_cases(), round_, rng))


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


# Joint angles (deg) of the hold-the-hand poses: multiples of 90°, so the joints of the
# 3-link arm (1.0, 0.8, 0.6 m) sit at round coordinates.
STILL_ANGLES = ((-90.0, 0.0, 90.0, 180.0), (-90.0, 0.0, 90.0), (-90.0, 0.0, 90.0))


@functools.cache
def still_poses(lengths: tuple[float, ...]) -> tuple[tuple[float, ...], ...]:
    """Every pose (deg) the hold-the-hand rounds may draw for an arm of ``lengths``: its J
    from the joint positions has rank 2 and tells the diagnosed mistakes (joint 1 alone, a
    row of J, the sign slip) apart from the answer."""
    out = []
    for pose in itertools.product(*STILL_ANGLES):
        J = columns_from_points(joint_points(lengths, np.radians(pose)))
        if tells_apart(J, ((1.0, 0.0, 0.0), J[0], J[1])):
            out.append(tuple(float(a) for a in pose))
    return tuple(out)


def still_pose(round_: int, rng: np.random.Generator, lengths: tuple[float, ...]) -> Array:
    """Round ``round_``'s pose (3,) in radians of the hold-the-hand prediction, drawn from
    ``rng`` (the student's generator of the round) among :func:`still_poses`."""
    return np.radians(draw_half(still_poses(tuple(lengths)), round_, rng))


def joint_points(lengths: ArrayLike, q: ArrayLike) -> Array:
    """The joints' and the hand's positions (n + 1, 2) of a planar arm: joint 1 at the base."""
    angles = np.cumsum(np.asarray(q, dtype=float))  # (n,) absolute link angles
    steps = np.asarray(lengths, dtype=float)[:, None] * np.column_stack(
        [np.cos(angles), np.sin(angles)]
    )
    return np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])


def points_text(points: ArrayLike) -> str:
    """``joint 1 (0, 0), joint 2 (1, 0), joint 3 (1, 0.8), hand (1.6, 0.8)`` (m)."""
    p = np.round(np.asarray(points, dtype=float), 6) + 0.0  # no −0
    names = [f"joint {i + 1}" for i in range(len(p) - 1)] + ["hand"]
    return ", ".join(f"{name} ({x:g}, {y:g})" for name, (x, y) in zip(names, p, strict=True))


def columns_from_points(points: ArrayLike) -> Array:
    r"""The planar J (2, n) from the joint positions: column i is
    :math:`\hat z \times (p_{hand} - p_i) = (-(y_h - y_i),\ x_h - x_i)`, the hand's velocity
    when joint i alone turns at 1 rad/s."""
    p = np.asarray(points, dtype=float)
    lever = p[-1] - p[:-1]  # (n, 2)
    return np.vstack([-lever[:, 1], lever[:, 0]])


def check_still(answer: str, points: ArrayLike) -> Verdict:
    """Typed joint rates (θ̇1, θ̇2, θ̇3) that leave the hand still at the pose whose joint
    positions are ``points``: right if J θ̇ = 0 (any nonzero multiple). Wrong: the tutor
    says J·(answer), the hand velocity those rates make; joint 1 alone (it sits at the
    base), a row of J, and the middle component's sign are diagnosed."""
    J = columns_from_points(points)  # (2, 3)
    n = np.cross(J[0], J[1])  # (3,)
    mistakes = (
        Mistake((1.0, 0.0, 0.0), "Joint 1 sits at the base, but turning it swings the whole "
                "arm: the hand moves at ‖p_hand‖ per rad/s. Column i of J is ẑ × (p_hand − "
                "p_i), the lever from joint i to the hand."),
        Mistake(n * np.array([1.0, -1.0, 1.0]), "Check the middle component of r1 × r2 "
                "(the rows of J): it is a3·b1 − a1·b3."),
        Mistake(J[0], "That is the x row of J (how much each joint moves the hand in x): the "
                "rates must cancel in x and in y, perpendicular to both rows."),
        Mistake(J[1], "That is the y row of J: the rates must cancel in x and in y."),
    )  # fmt: skip
    verdict = check_null_vector(answer, J, mistakes=mistakes)
    if verdict.status == "wrong":
        speed = float(np.linalg.norm(J @ verdict.given)) if verdict.given is not None else 0.0
        return Verdict("wrong", f"{verdict.message} The hand would move at {speed:.3g} m/s "
                       "for those rates (rad/s).", verdict.given,
                       mistakes=verdict.mistakes)  # fmt: skip
    return verdict


def still_revealed(points: ArrayLike) -> str:
    """What committing the hold-the-hand prediction shows: J from the levers and n."""
    J = columns_from_points(points)
    n = np.cross(J[0], J[1])
    return (
        f" Column i of J is ẑ × (p_hand − p_i): J = {matrix_text(np.round(J, 6) + 0.0)}, "
        f"n ∥ r1 × r2 = {short(n)}. The arm is now in that pose: move the null-space jog "
        "and the hand stays where it is."
    )


# The Panda's prediction: how many independent joint motions keep what the hand must keep.
# Each round names a task by the rows of the Panda's local J [v; ω] (end-effector frame) it
# constrains; round 0 is the lesson's own task, the whole pose (6 rows: one direction).
PANDA_TASKS = (
    ("its whole pose, position and orientation (the task this lesson runs)", (0, 1, 2, 3, 4, 5)),
    ("its position only (it may turn freely)", (0, 1, 2)),
    ("its position and the direction its gripper points (it may roll about that axis)",
     (0, 1, 2, 3, 4)),
    ("only the direction its gripper points (it may move and roll)", (3, 4)),
)  # fmt: skip
ROW_NAMES = ("vx", "vy", "vz", "ωx", "ωy", "ωz")
NULL_SIZES = (
    "(choose one)",
    "none: only θ̇ = 0 keeps it",
    "1 direction (n and its multiples)",
    *(f"{k} independent directions" for k in range(2, 7)),
    "7: every joint motion keeps it",
)  # option 1 + k is k directions


def panda_task(round_: int) -> tuple[str, tuple[int, ...]]:
    """Round ``round_``'s task of the null-size prediction: its words and its rows of J."""
    return PANDA_TASKS[round_ % len(PANDA_TASKS)]


def null_size(J: ArrayLike, rows: tuple[int, ...]) -> tuple[int, Array]:
    """``(dim null, σ)``: the size of the null space of ``J``'s ``rows`` (n − rank, rank by
    :func:`lessons.analysis.analyze`'s tolerance) and their singular values."""
    a = analyze(np.asarray(J, dtype=float)[list(rows)])
    return np.asarray(J).shape[1] - a.rank, a.singular_values


def null_size_choice(J: ArrayLike, round_: int) -> MultipleChoice:
    """The null-size question on the Panda's local J (6, 7) at its pose: right is
    7 − rank of the round's rows; the joint count, the row count and "none" are named."""
    words, rows = panda_task(round_)
    n, m = np.asarray(J).shape[1], len(rows)
    dim, s = null_size(J, rows)
    rank = n - dim
    names = ", ".join(ROW_NAMES[i] for i in rows)
    right = (
        f"Right: keeping {words} holds {m} rows of J ({names}) at zero; at this pose they are "
        f"independent down to σmin = {s[-1]:.3g} (rank {rank}), so {n} − {rank} = {dim} "
        f"independent joint motion{'s' if dim != 1 else ''} keep{'s' if dim == 1 else ''} it."
    )
    said = {
        n: f"That counts the joints: each independent row of J that must stay zero removes "
        f"one direction, so the count is {n} − rank J.",
        m: f"That is the number of rows the task holds ({m}); the null space is what they "
        f"leave of the {n} joint motions: {n} − rank J.",
        0: f"J here is {m}×{n}: more columns than rows, so J θ̇ = 0 has solutions θ̇ ≠ 0 "
        "(the null-space jog is one).",
        dim: right,  # last: the right one wins
    }
    other = (
        f"Not that many: an {m}×{n} J of rank r leaves {n} − r independent joint motions "
        "that J sends to zero."
    )
    feedback = ("Pick an answer first.", *(said.get(k, other) for k in range(n + 1)))
    return MultipleChoice(NULL_SIZES, feedback, right=1 + dim)
