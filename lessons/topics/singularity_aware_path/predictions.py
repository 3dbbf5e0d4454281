"""Verdicts on the two predictions of ``singularity-aware-path``, diagnosing the usual
mistakes. Each returns a :class:`~lessons.exercises.Verdict`; within 2 % (or 0.01
absolute) is right."""

from __future__ import annotations

import math

from jacobian_tutor.lessons.exercises import Mistake, MultipleChoice, Verdict
from jacobian_tutor.lessons.exercises.typed_number import check_number
from jacobian_tutor.lessons.framework import fmt

RTOL, ATOL = 0.02, 0.01


PEAK_AT_BASE = 0.02  # m: a peak of |θ̇1| this close to x = 0 is "where the path passes the base"


def judge_peak(
    text: str, v: float, d: float, l1: float, l2: float, peak: tuple[float, float] | None = None
) -> Verdict:
    """the typed answer (rad/s) against |θ̇1| = v/d where the path passes the base.

    ``peak`` is ``(x, |θ̇1|)`` of the path's largest needed |θ̇1| (the plot's), when known:
    for a wide path it lies off the base, and the verify text says so.

    Usual mistakes: v·d, d/v, deg/s, v/l1 or v/(l1 + l2) (a fixed radius instead of the
    hand's distance d), and 0 (the elbow rate, which is 0 there, for joint 1's).
    """
    right = v / d
    if peak is None or abs(peak[0]) < PEAK_AT_BASE:
        verify = (
            f"Verify: the plot 'required |θ̇ᵢ| along the path' peaks at {fmt(right)} rad/s "
            "(joint 1) just where the path passes the base."
        )
    else:
        verify = (
            f"Verify: the plot 'required |θ̇ᵢ| along the path' shows |θ̇1| = {fmt(right)} "
            f"rad/s at x = 0; for a path this far from the base its peak, {fmt(peak[1])} "
            f"rad/s, lies off the base, at x = {peak[0]:+.2f} m."
        )
    praise = (
        f"v/d = {fmt(v)}/{fmt(d)} = {fmt(right)} rad/s. Passing the base at distance d, "
        "the hand's bearing turns at v/d and its distance from the base stops changing, "
        "so the elbow stands still and joint 1 turns the whole arm at v/d. Closer to the "
        "base it grows without bound: at d → 0 no joint rate is enough."
    )
    radius = (
        "The hand is not at a fixed radius l1 or l1 + l2 from the base: where the path "
        "passes the base it is only d away, and turning about the base at rate ω moves it "
        "at ω·d."
    )
    mistakes = (
        Mistake(v * d, "v·d: an angular rate is a speed divided by a distance, v/d."),
        Mistake(d / v, "d/v is a time (s), not a rate: the bearing turns at v/d."),
        Mistake(math.degrees(right), "That is v/d in deg/s; the answer is in rad/s: "
                f"{fmt(right)}."),
        Mistake(v / l1, radius),
        Mistake(v / (l1 + l2), radius),
        Mistake(0.0, "The elbow's rate is 0 there (the distance from the base is at its minimum), "
             "but joint 1 must still turn the arm as the hand sweeps past the base."),
    )  # fmt: skip

    def otherwise(value: float) -> str:
        return f"You gave {fmt(value)} rad/s. How fast does the hand's bearing from the base turn?"

    return check_number(
        text,
        right,
        praise=praise,
        mistakes=mistakes,
        otherwise=otherwise,
        verify=verify,
        rtol=RTOL,
        atol=ATOL,
        units="rad/s",
    )


def judge_speed(
    text: str, v: float, d: float, limit: float, slowest: tuple[float, float] | None = None
) -> Verdict:
    """the typed answer (m/s) against the fastest hand speed within the limits at the base, ω_max·d.

    ``slowest`` is ``(x, speed)`` of the time-scaled plan's slowest point (its readout's),
    when known: its verify and praise state it (for a wide path it lies off the base, and
    the plan may slow down even where ω_max·d ≥ v).

    Usual mistakes: ω_max/d (inverted), v (no slowing down, when v/d is over ω_max), ω_max
    itself (a rate for a speed), and v·d/ω_max.
    """
    right = limit * d
    x_dip, v_dip = (0.0, min(right, v)) if slowest is None else slowest
    where = (
        "where the path passes the base"
        if abs(x_dip) < PEAK_AT_BASE
        else f"at x = {x_dip:+.3f} m, off the base (for a path this far from it the slowest "
        "point lies off the base)"
    )
    verify = f"Verify: the plot 'hand speed along the path' dips to {fmt(v_dip)} m/s {where}."
    slow = (
        f"The plan slows the hand from {fmt(v)} to {fmt(v_dip)} m/s {where} and keeps every "
        "joint within its limit: it stays on the path, and arrives a little later."
        if fmt(v_dip) != fmt(v)
        else f"Here v = {fmt(v)} m/s is already slow enough: the plan need not slow down."
    )
    praise = (
        f"ω_max·d = {fmt(limit)}·{fmt(d)} = {fmt(right)} m/s: |θ̇1| = v/d ≤ ω_max there, "
        f"and θ̇2 = 0. {slow}"
    )
    mistakes = (
        Mistake(limit / d, "Inverted: |θ̇1| = v/d ≤ ω_max gives v ≤ ω_max·d (a speed: rad/s "
             "times m)."),
        *([Mistake(v, f"At {fmt(v)} m/s joint 1 would need v/d = {fmt(v / d)} rad/s, over "
             f"its limit {fmt(limit)}: the hand must slow down where the path passes the "
             "base.")] if v / d > limit else []),
        Mistake(limit, "ω_max is in rad/s; the hand's speed is ω_max times its distance from the "
             "base."),
        Mistake(v * d / limit, "Solve v/d ≤ ω_max for v: v ≤ ω_max·d."),
    )  # fmt: skip

    def otherwise(value: float) -> str:
        return f"You gave {fmt(value)} m/s. Joint 1 turns at v/d there: what v keeps it ≤ ω_max?"

    return check_number(
        text,
        right,
        praise=praise,
        mistakes=mistakes,
        otherwise=otherwise,
        verify=verify,
        rtol=RTOL,
        atol=ATOL,
        units="m/s",
    )


GHOST_OPTIONS = (
    "(choose one)",
    "falls behind where it should be and leaves the line (by 1 cm or more)",
    "falls behind but stays on the line (within 1 cm)",
    "keeps up, on the line (within 1 cm)",
    "runs ahead of where it should be",
)
ON_LINE = 0.01  # m: "on the line" and "keeps up" within this (the options say 1 cm)


def ghost_right(behind: float, off: float) -> int:
    """The option the clipped run's measures make right: ``behind`` (m, its largest distance
    from where the schedule wants the hand) and ``off`` (m, from the line)."""
    if behind < ON_LINE:
        return 3
    return 1 if off >= ON_LINE else 2


def ghost_choice(behind: float, off: float, needed: float, limit: float) -> MultipleChoice:
    """ "At constant speed with clipped joints, near the base the red ghost's hand…": right
    as the clipped run shows it (:func:`ghost_right`); ``needed`` (rad/s) is the largest
    joint rate the path needs at constant speed, ``limit`` ω_max."""
    run = f"here it is up to {fmt(behind)} m from where it should be and {fmt(off)} m off the line"
    over = f"the path needs up to {fmt(needed)} rad/s of a joint, against ω_max = {fmt(limit)}"
    why = {
        1: f"near the base {over}, so the clipped joints cannot keep up and the hand falls "
        "behind; and clipping slows each joint by its own factor, so the joints no longer "
        f"turn in the ratio J⁺ν needs and the hand's velocity points off the path: {run}. "
        "The time-scaled plan slows down instead and stays on the line.",
        2: f"near the base {over}: the clipped joints fall behind, but the feedback keeps the "
        f"hand near the line: {run}.",
        3: f"{over}: "
        + ("nothing is clipped" if needed <= limit else "the clipping is brief")
        + f", and the hand follows the schedule: {run}.",
    }
    wrong = {
        1: "Not at these settings:",
        2: "Clipping changes the joints' ratio, not only their speed:",
        3: "The joints cannot turn as fast as the path asks:",
        4: "A clipped joint only turns slower than asked, never faster: the hand can lag, "
        "not run ahead;",
    }
    right = ghost_right(behind, off)
    if right == 3:
        wrong[2] = "It does not fall behind here:"
    feedback = tuple(
        f"Right: {why[right]}" if k == right else f"{wrong[k]} {why[right]}" for k in (1, 2, 3, 4)
    )
    return MultipleChoice(GHOST_OPTIONS, ("Pick an answer first.", *feedback), right=right)
