"""Multiple-choice answers (lessons.exercises.choice): one right option, every option told why."""

from __future__ import annotations

import pytest

from jacobian_tutor.lessons.exercises import MultipleChoice

QUESTION = MultipleChoice(
    ("(choose one)", "along the arm", "across the arm"),
    ("Pick an answer first.", "Right: the links carry it.", "No: that needs torque."),
    right=1,
)


@pytest.mark.parametrize(
    ("answer", "ok", "feedback"),
    [("(choose one)", False, "Pick"), ("along the arm", True, "Right"), ("across the arm", False, "No")],
)  # fmt: skip
def test_diagnose_tells_each_option_its_own_feedback(answer: str, ok: bool, feedback: str) -> None:
    """Only the right option is right; each option gets the feedback at its index."""
    right, text = QUESTION.diagnose(answer)
    assert right is ok and text.startswith(feedback)


def test_an_unknown_option_is_refused() -> None:
    """An answer that is not an option raises (the lesson's Choice refuses it earlier)."""
    with pytest.raises(ValueError):
        QUESTION.diagnose("sideways")


@pytest.mark.parametrize("right", [0, 3, -1])
def test_the_right_option_is_a_real_option(right: int) -> None:
    """The placeholder (index 0) or an index outside the options cannot be the right one."""
    with pytest.raises(ValueError, match="right option"):
        MultipleChoice(QUESTION.options, QUESTION.feedback, right)


def test_every_option_needs_a_feedback() -> None:
    """Options and feedbacks pair up one to one."""
    with pytest.raises(ValueError, match="feedbacks"):
        MultipleChoice(QUESTION.options, QUESTION.feedback[:2], 1)
