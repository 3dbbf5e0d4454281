"""The framework's question helpers (lessons.framework.predict): the answer control and its
Check button, declared once for every lesson that asks a question."""

from __future__ import annotations

from collections.abc import Mapping

import pytest

from lessons.errors import InputError
from lessons.framework import Lesson, Question, answer_controls
from lessons.framework.controls import Button, Choice, Control, TextField
from lessons.framework.inputs import control_value
from lessons.types import Action, Setter


def test_answer_controls_of_a_typed_answer_follow_the_naming_convention() -> None:
    """Without options: TextField predict_<name> and Button check_<name> submitting it."""
    field, button = answer_controls("tau", "predict τ", "1, 2", "Check τ", placeholder="in N·m")
    assert field == TextField("predict_tau", "predict τ", "1, 2", "in N·m", group="exercises")
    assert button == Button("check_tau", "Check τ", group="exercises", check="predict_tau")


def test_answer_controls_of_a_choice_offer_exactly_the_options() -> None:
    """With options: a Choice whose value must be one of them (anything else is refused)."""
    options = ("(choose one)", "yes", "no")
    field, button = answer_controls("zero", "which?", options[0], "Check", options=options)
    assert field == Choice("predict_zero", "which?", options, options[0], group="exercises")
    assert button.check == "predict_zero" and button.name == "check_zero"
    assert control_value((field, button), "predict_zero", "no") == "no"
    with pytest.raises(InputError):
        control_value((field, button), "predict_zero", "maybe")


def test_answer_controls_take_other_names_and_group() -> None:
    """field=, check= and group= replace the defaults (lessons older than the convention)."""
    field, button = answer_controls(
        "kp", "largest Kp", "", "Check", field="kp_answer", check="kp_max", group="quiz"
    )
    assert (field.name, field.group) == ("kp_answer", "quiz")
    assert (button.name, button.check, button.group) == ("check_kp", "kp_max", "quiz")


def test_a_question_starts_on_its_first_option_and_shows_what_was_chosen() -> None:
    """A choice question starts on the placeholder; its control shows the stored answer."""
    q = Question("zero", "which?", "Check", "predicted it", options=("(choose one)", "a", "b"))
    assert q.answer == "(choose one)" and q.controls()[0].value == "(choose one)"
    q.setters()["predict_zero"]("b")
    assert q.answer == "b" and q.controls()[0].value == "b"
    assert q.check_name() == ("predict_zero", "predicted it")


class _Asker(Lesson):
    """A toy lesson with one typed question, judged by its own action."""

    def __init__(self) -> None:
        super().__init__()
        self.tau = Question("tau", "predict τ", "Check τ", "predicted τ", placeholder="N·m")
        self.judged: list[str] = []

    def controls(self) -> tuple[Control, ...]:
        return self.tau.controls()

    def setters(self) -> Mapping[str, Setter]:
        return self.tau.setters()

    def actions(self) -> Mapping[str, Action]:
        return self.tau.actions(lambda: self.judged.append(self.tau.answer))

    def check_names(self) -> tuple[tuple[str, str], ...]:
        return (self.tau.check_name(),)


def test_a_question_reaches_its_judge_through_the_lesson_contract() -> None:
    """Typed into predict_<name>, pressed check_<name>: the judge sees the typed answer; the
    Check button submits the check the lesson lists."""
    lesson = _Asker()
    lesson.set_control("predict_tau", "1, 2")
    lesson.press("check_tau")
    assert lesson.judged == ["1, 2"]
    button = next(c for c in lesson.controls() if isinstance(c, Button))
    assert button.check in {name for name, _ in lesson.check_names()}
    with pytest.raises(InputError):
        lesson.set_control("predict_tau", 3)  # a text field takes text only
    assert lesson.tau.answer == "1, 2"
