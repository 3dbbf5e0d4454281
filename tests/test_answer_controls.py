"""The framework's question helpers (lessons.framework.predict): the answer control and its
Check button, declared once for every lesson that asks a question."""

from __future__ import annotations

import pytest

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises.predict import Verdict
from jacobian_tutor.lessons.framework.controls import Button, Choice, Control, TextField
from jacobian_tutor.lessons.framework.inputs import control_value
from jacobian_tutor.lessons.framework.legacy import Judgement, Lesson, Question, answer_controls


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
    q = Question(
        "zero", "which?", "Check", "predicted it", options=("(choose one)", "a", "b"),
        judge=lambda: (True, "yes"),
    )  # fmt: skip
    assert q.answer == "(choose one)" and q.controls()[0].value == "(choose one)"
    q.setters()["predict_zero"]("b")
    assert q.answer == "b" and q.controls()[0].value == "b"
    assert q.check_name() == ("predict_zero", "predicted it") and q.button == "check_zero"


def test_a_question_needs_its_judge() -> None:
    """The judge is given at construction, by keyword: a question without one is refused."""
    with pytest.raises(TypeError, match="judge"):
        Question("tau", "predict τ", "Check τ", "predicted τ")  # type: ignore[call-arg]


class _Asker(Lesson):
    """A toy lesson that only asks: one typed question (right when it reads "1, 2") and one
    choice. It declares nothing but ``controls()``; the base does the rest."""

    def __init__(self) -> None:
        super().__init__()
        self.judged: list[str] = []
        self.tau = Question(
            "tau", "predict τ", "Check τ", "predicted τ", placeholder="N·m", judge=self._tau
        )
        self.pick = Question(
            "pick", "which?", "Check it", "picked", options=("(choose one)", "a", "b"),
            judge=lambda: (self.pick.answer == "a", f"you chose {self.pick.answer}"),
        )  # fmt: skip

    def controls(self) -> tuple[Control, ...]:
        return super().controls()

    def _tau(self) -> Judgement:
        self.judged.append(self.tau.answer)
        if self.tau.answer == "later":
            self.pass_check("predict_tau", False, "not now")
            return None  # the judge said why: nothing is committed
        if self.tau.answer == "x":
            return Verdict("invalid", "could not read x")
        return self.tau.answer == "1, 2", "τ is (1, 2)"


def test_a_question_reaches_its_judge_through_the_lesson_contract() -> None:
    """Typed into predict_<name>, pressed check_<name>: the judge sees the typed answer; the
    Check button submits the check the lesson lists."""
    lesson = _Asker()
    lesson.set_control("predict_tau", "1, 2")
    lesson.press("check_tau")
    assert lesson.judged == ["1, 2"]
    assert lesson.passed["predict_tau"] and lesson.tau.revealed
    button = next(c for c in lesson.controls() if isinstance(c, Button))
    assert button.check in {name for name, _ in lesson.check_names()}
    with pytest.raises(InputError):
        lesson.set_control("predict_tau", 3)  # a text field takes text only
    assert lesson.tau.answer == "1, 2"


def test_the_base_declares_the_questions_in_order() -> None:
    """Controls, setters, Check actions and checks of the questions, in declaration order."""
    lesson = _Asker()
    assert [c.name for c in lesson.controls()] == [
        "predict_tau", "check_tau", "predict_pick", "check_pick"
    ]  # fmt: skip
    assert list(lesson.setters()) == ["predict_tau", "predict_pick"]
    assert list(lesson.actions()) == ["check_tau", "check_pick"]
    assert lesson.check_names() == (("predict_tau", "predicted τ"), ("predict_pick", "picked"))
    assert lesson.questions() == (lesson.tau, lesson.pick)
    assert {p.name for p in lesson.predictions()} == {"predict_tau", "predict_pick"}


def test_only_a_readable_answer_is_committed() -> None:
    """None from the judge commits nothing (its own reason stays), an invalid Verdict fails
    without revealing, and a choice still on "(choose one)" reveals nothing whatever the
    judge says; the first readable answer reveals, and a Check after it is refused before
    the judge runs."""
    lesson = _Asker()
    lesson.set_control("predict_tau", "later")
    lesson.press("check_tau")
    assert lesson.feedback["predict_tau"] == "not now" and not lesson.tau.revealed
    lesson.set_control("predict_tau", "x")
    lesson.press("check_tau")
    assert lesson.feedback["predict_tau"] == "could not read x" and not lesson.tau.revealed
    lesson.set_control("predict_tau", "3, 4")
    lesson.press("check_tau")
    assert not lesson.passed["predict_tau"] and lesson.tau.revealed
    lesson.set_control("predict_tau", "1, 2")
    lesson.press("check_tau")  # revealed: refused, the judge does not run
    assert lesson.judged == ["later", "x", "3, 4"] and not lesson.passed["predict_tau"]
    lesson.press("check_pick")  # "(choose one)": the judge's (False, …) commits nothing
    assert not lesson.pick.revealed and not lesson.passed["predict_pick"]
    lesson.set_control("predict_pick", "a")
    lesson.press("check_pick")
    assert lesson.passed["predict_pick"] and lesson.feedback["predict_pick"] == "you chose a"
