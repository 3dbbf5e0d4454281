"""The framework's question helpers (lessons.framework.predict): the answer control and its
Check button, declared once for every lesson that asks a question."""

from __future__ import annotations

import pytest

from lessons.errors import InputError
from lessons.framework import answer_controls
from lessons.framework.controls import Button, Choice, TextField
from lessons.framework.inputs import control_value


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
