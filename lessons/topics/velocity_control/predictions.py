"""The qualitative prediction of ``velocity-control``: what the commanded ‖θ̇‖ does as the
arm stretches into the singularity (σmin → 0), under the undamped inverses and under DLS.

Along a direction of singular value σ, J⁻¹ and J⁺ apply 1/σ, which grows without bound as
σ → 0; damped least squares applies σ/(σ² + λ²) ≤ 1/(2λ), so ‖θ̇‖ ≤ ‖ν‖/(2λ).
"""

from __future__ import annotations

from jacobian_tutor.lessons.exercises import MultipleChoice


def near_options(inverse: str) -> tuple[str, ...]:
    """The options, ``inverse`` naming the undamped ghosts ("J⁻¹ and J⁺", or "J⁺" alone on
    an arm with no inverse)."""
    return (
        "(choose one)",
        f"{inverse}: grows without bound; DLS: stays bounded",
        "both grow without bound",
        "both stay bounded",
        f"DLS: grows without bound; {inverse}: stays bounded",
    )


def near_choice(square: bool) -> MultipleChoice:
    """ "Near the singularity, what does the commanded ‖θ̇‖ do?" (``square``: the arm has
    an inverse ghost, J⁻¹, besides J⁺)."""
    inverse = "J⁻¹ and J⁺" if square else "J⁺"
    apply = "apply" if square else "applies"
    frozen = " (the red ghost freezes once σmin < 0.02)" if square else ""
    bounded = (
        "DLS applies σ/(σ² + λ²), at most 1/(2λ) (at σ = λ) and going to 0 as σ → 0, so its "
        "‖θ̇‖ stays at most ‖ν‖/(2λ) and the arm stops at the rim"
    )
    feedback = (
        "Pick an answer first.",
        f"Right: along u_min {inverse} {apply} 1/σmin, and stretched toward a target out of "
        f"reach σmin → 0 while ν = Kp·e stays finite, so their ‖θ̇‖ grows without "
        f"bound{frozen}. {bounded}. See the ‖θ̇‖ plot.",
        f"Only the undamped {'ones do' if square else 'one does'}: {inverse} {apply} 1/σmin, "
        f"unbounded as σmin → 0. {bounded}.",
        f"{inverse} {apply} 1/σmin along u_min, and stretched σmin → 0 while the target keeps "
        f"pulling (ν = Kp·e stays finite): their commanded ‖θ̇‖ grows without bound{frozen}. "
        "Only damping bounds it.",
        f"Reversed. {inverse} {apply} 1/σmin along u_min, unbounded as σmin → 0; {bounded}.",
    )
    return MultipleChoice(near_options(inverse), feedback, right=1)
