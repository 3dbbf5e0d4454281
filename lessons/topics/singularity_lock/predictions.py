"""Verdicts on the three predictions of ``singularity-lock``: where det J vanishes (or
peaks), θ̇ = J⁻¹v by hand, and the direction lost when the arm is stretched or folded.

Each question's numbers come from its round (:class:`~lessons.framework.question.Prediction`
counts them), drawn from the student's generator of that round (``rng``): reproducible for
one student, different between students; consecutive rounds draw from disjoint sets, so a
new round is always another situation. The lesson commits the
:class:`~lessons.exercises.Verdict` and shows what the prediction hid, explained by the
``*_revealed`` texts here.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.exercises import Mistake, Verdict, check_direction, check_numbers
from jacobian_tutor.lessons.exercises.angles import check_angle_answer
from jacobian_tutor.lessons.exercises.predict import Status
from jacobian_tutor.lessons.framework.question import short
from jacobian_tutor.lessons.types import Array

# The det J question of each round: (question, θ2 answers in rad, the usual wrong answer
# in rad and what it means).
SIN_ZERO = "At 0 and 180° det J = 0: the arm is stretched or folded."
DET_QUESTIONS: tuple[tuple[str, tuple[float, ...], tuple[float, ...], str], ...] = (
    ("For which θ2 is det J = 0?", (0.0, math.pi), (math.pi / 2, -math.pi / 2),
     "At ±90° |det J| is largest (sin θ2 = ±1), the arm at a right angle; det J = "
     "l1 l2 sin θ2 vanishes where sin θ2 = 0."),
    ("For which θ2 is |det J| largest?", (math.pi / 2, -math.pi / 2), (0.0, math.pi),
     f"{SIN_ZERO} |det J| = l1 l2 |sin θ2| is largest where |sin θ2| = 1."),
)  # fmt: skip
# From round 2 on: det J = k·l1·l2, k drawn (alternating between the two sets, so a new
# round asks another k); its usual wrong answer solves cos θ2 = k. Written as shown.
DET_VALUES = (
    (("1/2", 0.5), ("−√3/2", -math.sqrt(3) / 2)),
    (("−1/2", -0.5), ("√3/2", math.sqrt(3) / 2)),
)
DET_REVEALED = (
    " det J = l1 l2 sin θ2: the map beside the arm is now shown, its black lines "
    "are det J = 0 (θ2 = 0 and ±180°, for every θ1)."
)
# |θ2| (deg) of the θ̇ = J⁻¹v rounds, θ1 = 0: round r draws from band r % 4, closer to the
# singularity each round (then again from the first); the sign of θ2 is drawn too.
RATE_BANDS = ((60.0, 75.0, 90.0), (20.0, 25.0, 30.0, 35.0, 40.0), (10.0, 15.0), (4.0, 5.0, 6.0))
RATE_V = np.array([0.1, 0.0])  # m/s, the commanded tip velocity of those rounds
# θ1 (deg) of the lost-direction rounds: round r draws a multiple of 15° from band r % 3.
LOST_BANDS = (
    tuple(float(a) for a in range(-165, -59, 15)),
    tuple(float(a) for a in range(-45, 46, 15)),
    tuple(float(a) for a in range(60, 181, 15)),
)
LOST_FIELDS = (("lost_stretched", 0.0), ("lost_folded", math.pi))  # answer field, θ2


DetQuestion = tuple[str, tuple[float, ...], tuple[float, ...], str]


def _wrapped(a: float) -> float:
    """``a`` (rad) in (−π, π]."""
    return -((-a + math.pi) % (2 * math.pi) - math.pi)


def det_question(round_: int, rng: np.random.Generator | None = None) -> DetQuestion:
    """The det J question of round ``round_``: det J = 0 (round 0), |det J| largest
    (round 1), then det J = k·l1·l2 with k drawn from ``rng`` (the student's generator of
    the round; None: the first k of the round's set)."""
    if round_ < len(DET_QUESTIONS):
        return DET_QUESTIONS[round_]
    values = DET_VALUES[round_ % 2]
    shown, k = values[0 if rng is None else int(rng.integers(len(values)))]
    s = math.asin(k)
    expected = (s, _wrapped(math.pi - s))
    c = math.acos(k)
    usual = (c, -c)
    why = (
        f"Those make cos θ2 = {shown}: det J = l1 l2 sin θ2, so you need sin θ2 = {shown} "
        "(two angles)."
    )
    return f"For which θ2 is det J = {shown}·l1·l2?", expected, usual, why


def check_det(answer: str, question: DetQuestion) -> Verdict:
    """The typed θ2 angles against the round's ``question`` (:func:`det_question`): every
    solution, none extra, within 1°; a wrong answer made only of the usual mistake's angles
    is told what they mean."""
    _, expected, usual, why = question
    fb = check_angle_answer(answer, expected, tol_deg=1.0)
    wrong = not fb.correct and fb.readable  # else unreadable: nothing committed
    status: Status = "correct" if fb.correct else "wrong" if wrong else "invalid"
    message = fb.message
    near = check_angle_answer(answer, usual, tol_deg=1.0)  # only usual-mistake angles?
    if status == "wrong" and (near.correct or "not a solution" not in near.message):
        message = f"{fb.message} {why}"
    return Verdict(status, message, mistakes=(Mistake(np.degrees(usual), why),))


def rate_case(round_: int, rng: np.random.Generator) -> tuple[float, float]:
    """Round ``round_``'s pose ``(θ1, θ2)`` in degrees (θ1 = 0) of the θ̇ = J⁻¹v question:
    |θ2| from band ``round_ % 4`` of :data:`RATE_BANDS`, its sign too, drawn from ``rng``."""
    band = RATE_BANDS[round_ % len(RATE_BANDS)]
    t2 = band[int(rng.integers(len(band)))] * (1.0 if rng.integers(2) else -1.0)
    return 0.0, t2


def _adjugate(J: Array) -> Array:
    """adj J (2, 2): J⁻¹ = adj J / det J."""
    return np.array([[J[1, 1], -J[0, 1]], [-J[1, 0], J[0, 0]]])


def rates(q: ArrayLike, l1: float, l2: float) -> Array:
    """θ̇ = J⁻¹v (2,) rad/s for v = :data:`RATE_V` at ``q``, computed as adj(J)·v/det J."""
    J = planar2.jacobian(q, l1, l2)  # (2, 2)
    return _adjugate(J) @ RATE_V / float(np.linalg.det(J))


def check_rates(answer: str, q: ArrayLike, l1: float, l2: float) -> Verdict:
    """Typed θ̇ against J⁻¹v at ``q``; J·v, adj(J)·v (no division), Jᵀv/det J, deg/s and
    both signs flipped are each diagnosed."""
    J = planar2.jacobian(q, l1, l2)  # (2, 2)
    det = float(np.linalg.det(J))
    adj = _adjugate(J)
    qdot = rates(q, l1, l2)
    mistakes = (
        Mistake(J @ RATE_V, "That is J·v: θ̇ needs the inverse, θ̇ = J⁻¹v."),
        Mistake(adj @ RATE_V, f"You forgot to divide by det J = {det:.3g}: "
                "J⁻¹ = adj(J)/det J."),
        Mistake(J.T @ RATE_V / det, "Jᵀ/det J is not J⁻¹: for [[a, b], [c, d]] the "
                "inverse is [[d, −b], [−c, a]]/(ad − bc): swap the diagonal, negate the rest."),
        Mistake(np.degrees(qdot), "Those are deg/s: type rad/s."),
        Mistake(-qdot, "Both signs are flipped: check the sign of det J."),
    )  # fmt: skip
    return check_numbers(answer, qdot, atol=0.005, rtol=0.02, mistakes=mistakes)


def rates_revealed(q: ArrayLike, l1: float, l2: float) -> str:
    """What committing the θ̇ prediction shows: θ̇ here against θ2 = 90°, and why."""
    qdot = rates(q, l1, l2)
    det = float(np.linalg.det(planar2.jacobian(q, l1, l2)))
    q90 = np.array([0.0, math.pi / 2])
    base = float(np.linalg.norm(np.linalg.solve(planar2.jacobian(q90, l1, l2), RATE_V)))
    now = float(np.linalg.norm(qdot))
    return (
        f" θ̇ = {short(qdot)} rad/s, ‖θ̇‖ = {now:.3g}; at θ2 = 90° the same v "
        f"needs {base:.3g} rad/s. det J = l1 l2 sin θ2 = {det:.3g} divides: as det J "
        "→ 0 the rates grow like 1/sin θ2. The arm is at that pose now; try a New "
        "numbers round closer to θ2 = 0."
    )


def lost_theta1(round_: int, rng: np.random.Generator) -> float:
    """Round ``round_``'s θ1 (deg) of the lost-direction question, drawn from ``rng`` in band
    ``round_ % 3`` of :data:`LOST_BANDS`."""
    band = LOST_BANDS[round_ % len(LOST_BANDS)]
    return band[int(rng.integers(len(band)))]


def check_lost(answers: dict[str, str], theta1: float, l1: float, l2: float) -> Verdict:
    """The typed lost directions, stretched and folded at θ1 = ``theta1`` (rad), against
    u_min (either sign, within 5°); u_max, the direction still possible, is diagnosed.
    ``answers`` maps each field of :data:`LOST_FIELDS` to its text."""
    verdicts = []
    for name, t2 in LOST_FIELDS:
        a = analyze(planar2.jacobian([theta1, t2], l1, l2))
        u_min, u_max = a.U[:, -1], a.U[:, 0]
        why = (
            "That direction is still possible (u_max): the tip swings sideways. Both "
            "columns of J are ẑ × (tip − joint), perpendicular to the arm, so motion "
            "along the arm is lost."
        )
        verdicts.append(
            check_direction(answers[name], u_min, tol_deg=5.0, mistakes=(Mistake(u_max, why),))
        )
    which = ("Stretched", "Folded")
    if any(v.status == "invalid" for v in verdicts):
        bad = next(i for i, v in enumerate(verdicts) if v.status == "invalid")
        return Verdict("invalid", f"{which[bad]}: {verdicts[bad].message}")
    status: Status = "correct" if all(v.correct for v in verdicts) else "wrong"
    text = " ".join(f"{w}: {v.message}" for w, v in zip(which, verdicts, strict=True))
    both = (  # the usual mistake in both fields (u_max stretched, u_max folded)
        Mistake(np.concatenate([np.ravel(v.mistakes[0].value) for v in verdicts]), "u_max"),
    )
    return Verdict(status, text, mistakes=both)


def lost_revealed(theta1: float) -> str:
    """What committing the lost-direction prediction shows (θ1 in rad)."""
    radial = np.array([math.cos(theta1), math.sin(theta1)])
    return (
        f" Both times it is along the arm, ±{short(radial)}: the arm is now "
        "stretched with u_min (red, lost) and u_max (green, still possible) drawn."
    )
