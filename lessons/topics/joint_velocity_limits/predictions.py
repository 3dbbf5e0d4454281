"""Verdicts on the two predictions of ``joint-velocity-limits``, diagnosing the usual
mistakes. Each returns a :class:`~lessons.exercises.Verdict`."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.exercises import Mistake, MultipleChoice, Verdict
from jacobian_tutor.lessons.exercises.typed_number import check_number
from jacobian_tutor.lessons.framework.formatting import fmt
from jacobian_tutor.lessons.topics.joint_velocity_limits.limits import scale_factor

RTOL, ATOL = 0.01, 0.002
COURSE_OPTIONS = ("(choose one)", "scale the whole θ̇", "clip each joint", "the QP (DAQP)")
ON_LINE = 0.005  # m: a run this close to the commanded line stays on it


def course_choice(off: Mapping[str, float]) -> MultipleChoice:
    """ "Which method leaves the line?" with feedback that states each run's largest distance
    from the commanded line (``off``: method → m), as its readout shows it."""
    at = {m: f"{fmt(d)} m" for m, d in off.items()}
    if off["qp"] <= ON_LINE:
        qp = (
            "The QP minimises ‖Jθ̇ − ν‖ within the limits; here some θ̇ inside them gives ν "
            "exactly (the third joint makes up for joint 1), and it finds it: the green hand "
            f"stays on the line at full speed (at most {at['qp']} off)."
        )
    else:
        qp = (
            "The QP minimises ‖Jθ̇ − ν‖ within the limits, but here no θ̇ inside them gives "
            "ν: it gives the closest tip velocity the box allows, which points off ν too, so "
            f"the green hand leaves the line as well ({at['qp']} off; clip: {at['clip']})."
        )
    feedback = (
        "Pick an answer first.",
        "Scaling multiplies every joint by the same s ≤ 1, so Jθ̇ = s·ν points along ν: the "
        f"blue hand stays on the line, only slower (at most {at['scale']} off; see 'progress "
        "along ν').",
        "Clipping changes the joints by different factors, so they no longer move in the "
        "ratio J⁺ν needs, and Jθ̇ points off ν: the red hand leaves the line "
        f"({at['clip']} off; see 'distance from the commanded line'). This is why a "
        "controller must not clip the pseudoinverse's output.",
        qp,
    )
    return MultipleChoice(COURSE_OPTIONS, feedback, right=2)  # "clip each joint"


def judge_scale(
    text: str, qdot: ArrayLike, limits: ArrayLike, progress: float | None = None
) -> Verdict:
    """the typed answer against s = min(1, minᵢ limitᵢ/|θ̇ᵢ|) for θ̇ = J⁺ν; ``progress``: the
    blue run's progress over the commanded (its verify text states it as measured).

    Usual mistakes: the largest ratio (max instead of min), the inverse ratio |θ̇ᵢ|/limitᵢ,
    a limit over ‖θ̇‖ (the norm instead of each joint), and a ratio above 1 (no cap).
    """
    q, lim = np.abs(np.asarray(qdot, dtype=float)), np.asarray(limits, dtype=float)
    ratios = lim / np.maximum(q, 1e-12)
    i = int(np.argmin(ratios))
    right = scale_factor(q, lim)
    verify = f"Verify: the readout s (scale) is {right:.3f}"
    if progress is None or f"{progress:.3f}" == f"{right:.3f}":
        verify += f" and the blue run's progress is {right:.3f} of the commanded."
    else:  # open loop: J, hence J⁺ν and s, change along the run
        verify += (
            f"; the blue run's progress is {progress:.3f} of the commanded, not exactly s: "
            "s is J⁺ν's at the start, and J changes as the arm moves."
        )
    praise = (
        "s = 1: J⁺ν is within every limit, nothing to slow down."
        if right >= 1.0
        else f"s = limit{i + 1}/|θ̇{i + 1}| = {lim[i]:.3g}/{q[i]:.3g} = {right:.3f}: the joint "
        "that runs out first sets it, and every joint is slowed by it."
    )
    uncapped = "s never exceeds 1: scaling only slows the arm down, it never speeds it up."
    mistakes = (
        *([Mistake(float(ratios.min()), uncapped)] if ratios.min() > 1 else []),
        Mistake(float(ratios.max()), "That is the largest ratio: the joint with the most room. "
             "Scaled by it, the other joints would still exceed their limits; take the "
             "smallest."),
        Mistake(float(1.0 / ratios[i]), "Inverted: s = limit/|θ̇ᵢ| (≤ 1 for a joint over its "
             "limit), not |θ̇ᵢ|/limit."),
        Mistake(float(lim[i] / np.linalg.norm(q)), "The limits are per joint: compare each |θ̇ᵢ| "
             "with its own limit, not ‖θ̇‖."),
    )  # fmt: skip

    def otherwise(value: float) -> str:
        return f"You gave {value:.3g}. Which joint runs out of speed first?"

    return check_number(
        text,
        right,
        praise=praise,
        mistakes=mistakes,
        otherwise=otherwise,
        verify=verify,
        rtol=RTOL,
        atol=ATOL,
    )
