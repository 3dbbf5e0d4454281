"""Checking a multiple-choice answer: one right option, a feedback for every option.

The first option is the placeholder a :class:`~lessons.framework.controls.Choice` starts on
("(choose one)"); choosing it is never right, and its feedback asks the student to pick.
"""

from __future__ import annotations

from dataclasses import dataclass

from jacobian_tutor.lessons.exercises.predict import Status, Verdict


@dataclass(frozen=True)
class MultipleChoice:
    """A question answered by picking one of ``options``.

    Attributes:
        options: What the student can choose; ``options[0]`` is the placeholder.
        feedback: What each option is told, ``feedback[i]`` for ``options[i]``: why the
            right one is right, what each wrong one misses.
        right: The index of the right option (never the placeholder).
    """

    options: tuple[str, ...]
    feedback: tuple[str, ...]
    right: int

    def __post_init__(self) -> None:
        if len(self.feedback) != len(self.options):
            raise ValueError(
                f"{len(self.options)} options need as many feedbacks, got {len(self.feedback)}"
            )
        if not 0 < self.right < len(self.options):
            raise ValueError(
                f"the right option must be 1..{len(self.options) - 1}, not {self.right}"
            )

    def diagnose(self, answer: str) -> tuple[bool, str]:
        """``(right, feedback)`` of the chosen option.

        Raises:
            ValueError: ``answer`` is not one of the options (the lesson's ``Choice``
                refuses such a value before it reaches here).
        """
        i = self.options.index(answer)
        return i == self.right, self.feedback[i]

    def verdict(self, answer: str) -> Verdict:
        """The :class:`~lessons.exercises.predict.Verdict` on the chosen option: ``"invalid"``
        for the placeholder (nothing chosen yet), else right or wrong with its feedback."""
        i = self.options.index(answer)
        status: Status = "invalid" if i == 0 else "correct" if i == self.right else "wrong"
        return Verdict(status, self.feedback[i])
