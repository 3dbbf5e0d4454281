"""Verdicts on the two predictions of ``trajectory-tracking``, diagnosing the usual
mistakes. Each returns a :class:`~lessons.exercises.Verdict`."""

from __future__ import annotations

import math

from jacobian_tutor.lessons.exercises import Mistake, MultipleChoice, Verdict
from jacobian_tutor.lessons.exercises.typed_number import check_number
from jacobian_tutor.lessons.framework import fmt

RTOL = 0.06  # rω/k_p (the first-order answer, ω ≪ k_p) passes at the default settings
FEEDFORWARD_OPTIONS = (
    "(choose one)",
    "goes to zero (up to the step size)",
    "halves",
    "stays: feedback does all the work",
    "grows: the two terms fight",
)
_FF_FEEDBACK = (
    "Pick an answer first.",
    "With ν = ν_d + Kp·e the error obeys ė = −Kp·e: nothing drives it, so it decays as "
    "e^(−Kp t) and only the step size leaves a trace. Verify: the green curve in the plots "
    "stays near zero, the red one settles at the lag.",
    "Feedforward supplies exactly the velocity the target moves with; what is left for "
    "feedback is only the error, which then decays to zero, not to half.",
    "Feedback alone needs an error to command any velocity; feedforward commands ν_d "
    "without one. Verify: the green error stays near zero.",
    "The two terms add: ν_d moves the hand with the target, Kp·e removes what is left. "
    "Verify: the green error is the smaller one throughout.",
)


def judge_lag(
    text: str, radius: float, omega: float, kp: float, settled: float, dt: float = 0.02
) -> Verdict:
    """The typed answer (m) against the settled lag rω/√(k_p² + ω²) of feedback alone;
    ``settled`` is what the simulation (steps of ``dt`` s) measured once settled: the verify
    text states both and, when they differ by more than 1 %, why.

    Usual mistakes: 0 (feedback removes every error), rω (the speed, not the lag), r (the
    radius), rω/k_p² (squared gain).
    """
    right = radius * omega / math.hypot(kp, omega)
    verify = (
        f"Verify: the red curve settles at {fmt(settled)} m (the readout shows "
        f"rω/√(k_p² + ω²) = {fmt(right)} m)."
    )
    gap = abs(settled - right) / right
    if gap > 0.01:
        verify += (
            f" The run is {fmt(100 * gap, 1)} % off the formula: it advances in steps of "
            f"Δt = {fmt(dt, 2)} s, each a straight step of the joints, while the formula is the "
            "continuous-time limit (the gap shrinks with Δt)."
        )
    praise = (
        f"The hand must move at rω = {fmt(radius * omega)} m/s, and feedback alone "
        f"commands k_p·e: it needs an error of about rω/k_p (exactly rω/√(k_p² + ω²) = "
        f"{fmt(right)} m, since the error turns with the circle)."
    )
    mistakes = (
        Mistake(0.0, "Feedback commands k_p·e: with no error it commands no motion, but the "
             "target keeps moving. A moving target needs an error to be followed at all.",
             atol=1e-3),
        Mistake(radius * omega, "That is the speed rω (m/s); the lag is the error that makes "
             "k_p·e that fast."),
        Mistake(radius, "That is the radius; the lag depends on how fast the target moves and "
             "on k_p."),
        Mistake(radius * omega / kp**2, "k_p once: the commanded speed is k_p·e, so e ≈ rω/k_p."),
    )  # fmt: skip

    def otherwise(value: float) -> str:
        return f"You gave {fmt(value)} m. How large must e be for k_p·e to equal rω?"

    return check_number(
        text,
        right,
        praise=praise,
        mistakes=mistakes,
        otherwise=otherwise,
        verify=verify,
        rtol=RTOL,
        units="m",
    )


FEEDFORWARD_CHOICE = MultipleChoice(FEEDFORWARD_OPTIONS, _FF_FEEDBACK, right=1)  # "goes to zero"
