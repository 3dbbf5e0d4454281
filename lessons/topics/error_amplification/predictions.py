"""Verdicts on the two predictions of ``error-amplification``, diagnosing the usual mistakes.

Each returns a :class:`~lessons.exercises.Verdict`.
"""

from __future__ import annotations

from jacobian_tutor.lessons.exercises import Mistake, MultipleChoice, Verdict
from jacobian_tutor.lessons.exercises.typed_number import check_number
from jacobian_tutor.lessons.framework import fmt

RTOL = 0.02  # a predicted error within 2 % (relative) of κ·ε is right
DIRECTION_OPTIONS = (
    "(choose one)",
    "along u_min",
    "along u_max",
    "along ν",
    "every direction the same",
)
_DIRECTION_FEEDBACK = (
    "Pick an answer first.",
    "J⁺δν = Σ (u_iᵀδν / σ_i) v_i divides each part of δν by its σ_i, so the part "
    "along u_min, divided by the smallest σ, grows the most. Verify: the red cloud is "
    "longest along v_min, the joint motion that makes u_min.",
    "Along u_max J⁺ divides by the largest σ, the gentlest direction. Verify: the red "
    "cloud is short across v_min.",
    "‖J⁺δν‖ does not depend on ν at all, only on how δν lines up with the u_i. Verify: "
    "switch ν between u_max and u_min; the cloud keeps its shape.",
    "Only for κ = 1 (a round ellipse). Verify: fold the elbow, and the red cloud becomes a "
    "long ellipse.",
)


def judge_error(text: str, eps: float, s_max: float, s_min: float, along: str = "u_max") -> Verdict:
    """the typed answer (%) against the worst relative joint-rate error for ν ``along``
    "u_max" (κ·ε) or "u_min" (ε: ‖θ̇‖ = ‖ν‖/σmin is as large as the error's gain).

    Usual mistakes: ε (no amplification), ε/κ (inverted), ε/σ_min (the absolute gain), κ²·ε
    (the condition number of JᵀJ); along u_min, κ·ε (the worst case of ν along u_max).
    """
    kappa = s_max / s_min
    right = kappa * eps if along == "u_max" else eps
    verify = (
        f"Verify: the readout 'worst case' is {right:.3g} %, and the worst of the random "
        "draws comes close below it."
    )
    gain = "1/σmin is the gain of the absolute error, ‖δθ̇‖/‖δν‖. The relative error also "
    mistakes: tuple[Mistake, ...]
    if along == "u_max":
        praise = (
            f"κ·ε = {fmt(kappa)}·{eps:.3g} % = {right:.3g} %. ‖θ̇‖ = ‖ν‖/σmax "
            f"(ν along u_max) while ‖δθ̇‖ can reach ‖δν‖/σmin: the ratio is σmax/σmin = κ."
        )
        mistakes = (
            Mistake(eps, "That is the noise itself: with ν along u_max, J⁻¹ passes it through "
                    "unchanged only when κ = 1."),
            Mistake(eps / kappa, "Inverted: κ ≥ 1 multiplies the relative error; it never "
                    "shrinks it."),
            Mistake(eps / s_min, gain + "divides by ‖θ̇‖ = ‖ν‖/σmax, which brings in σmax: "
                    "σmax/σmin = κ."),
            Mistake(kappa * kappa * eps, "κ² is the condition number of JᵀJ (the normal "
                    "equations); J⁻¹ itself gives κ."),
        )  # fmt: skip
    else:
        praise = (
            f"ε = {eps:.3g} %. With ν along u_min, ‖θ̇‖ = ‖ν‖/σmin is itself large, and "
            "‖δθ̇‖ reaches at most ‖δν‖/σmin: the ratio stays ε. The relative error is "
            "amplified only when ν lies along the strong direction."
        )
        mistakes = (
            Mistake(kappa * eps, "κ·ε is the worst case with ν along u_max. Here ν is along "
                    "u_min: ‖θ̇‖ = ‖ν‖/σmin, the same 1/σmin that sets ‖δθ̇‖."),
            Mistake(eps / s_min, gain + "divides by ‖θ̇‖ = ‖ν‖/σmin: the two cancel."),
        )  # fmt: skip

    def otherwise(value: float) -> str:
        return f"You gave {value:.3g} %. Which σ sets ‖θ̇‖, and which sets ‖δθ̇‖?"

    return check_number(
        text,
        right,
        praise=praise,
        mistakes=mistakes,
        otherwise=otherwise,
        verify=verify,
        rtol=RTOL,
        units="%",
    )


DIRECTION_CHOICE = MultipleChoice(DIRECTION_OPTIONS, _DIRECTION_FEEDBACK, right=1)  # "along u_min"
