"""Issue 19 guarantees beyond the generic properties: unit slips named
(lessons.exercises.units), the displayed precision, rounds seeded per student."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jacobian_tutor.lessons.exercises.predict import half_unit
from jacobian_tutor.lessons.exercises.units import FRACTION, NO_UNIT, other_units, unit_slip


@pytest.mark.parametrize(
    ("unit", "given", "expected", "other"),
    [
        ("%", 0.0431, 4.31, "a fraction"),  # issue 19: error-amplification's 0.0431 for 4.31 %
        (FRACTION, 4.31, 0.0431, "%"),
        ("m", 28.6, 0.286, "cm"),  # trajectory-tracking's lag typed in cm
        ("m", 286.0, 0.286, "mm"),
        ("rad", 90.0, math.pi / 2, "deg"),
        ("deg", math.pi / 2, 90.0, "rad"),
        ("s", 59600.0, 59.6, "ms"),
        ("ms", 0.0596, 59.6, "s"),
        ("m/s", (12.0, -30.0), (0.12, -0.3), "cm/s"),
    ],
)
def test_a_value_in_another_unit_is_named(unit: str, given, expected, other: str) -> None:
    message = unit_slip(given, expected, unit)
    assert message is not None and message.startswith(f"That is in {other}; the field asks")


@pytest.mark.parametrize(
    ("unit", "given", "expected"),
    [
        ("%", 4.31, 4.31),  # right
        ("%", 8.62, 4.31),  # a concept mistake (2×), not a unit
        ("m", 0.0, 0.0),  # 0 is 0 in every unit
        ("m", (28.6, 1.0), (0.286, 0.5)),  # one part only
        ("N·m", 1000.0, 1.0),  # no other unit listed
        (NO_UNIT, 431.0, 4.31),  # a ratio (κ, μ1) has no percent
    ],
)
def test_other_answers_are_no_unit_slip(unit: str, given, expected) -> None:
    assert unit_slip(given, expected, unit) is None


def test_every_listed_unit_round_trips() -> None:
    """A value typed in each listed other unit is named, for random right values."""
    rng = np.random.default_rng(0)
    for unit in ("m", "cm", "m/s", "rad", "rad/s", "deg", "°", "deg/s", "s", "ms", "%", FRACTION):
        for other, factor in other_units(unit):
            e = rng.uniform(-5, 5, size=2)
            assert other in (unit_slip(e * factor, e, unit) or ""), (unit, other)


def test_half_unit_follows_three_significant_digits() -> None:
    assert np.allclose(half_unit([14.142, 0.0123, 0.0, -250.0]), [0.05, 0.00005, 0.0, 0.5])


def test_rounds_are_seeded_per_student() -> None:
    """Numbers per student: the same student gets the same rounds, another student others
    (jacobian-2dof's rounds and statics' new situations)."""
    from lesson_checks import make

    def rounds(lesson_id: str, student: str, what) -> list:
        lesson = make(lesson_id)
        lesson.set_student(student)
        out = []
        for _ in range(3):
            out.append(what(lesson))
            lesson.press("new_predict_v" if lesson_id == "jacobian-2dof" else "new_tau")
        return out

    cases = {
        "jacobian-2dof": lambda lesson: lesson.predict_task(),
        "statics": lambda lesson: lesson.settings(),
    }
    for lesson_id, what in cases.items():
        a = rounds(lesson_id, "token-a", what)
        assert a == rounds(lesson_id, "token-a", what), lesson_id
        assert a != rounds(lesson_id, "token-b", what), lesson_id


def test_error_amplification_names_a_fraction_typed_for_percent() -> None:
    """Issue 19: 0.0431 typed for 4.31 % got the concept hint "Which σ sets ‖θ̇‖…"; now it
    is told the unit and nothing is counted, so 4.31 then passes; the field shows "%"."""
    from lesson_checks import make

    lesson = make("error-amplification")
    right = lesson.kappa_eps()
    lesson.set_control("predict_error", repr(right / 100))
    lesson.press("check_error")
    feedback = lesson.feedback["predict_error"]
    assert "That is in a fraction; the field asks %" in feedback and "Which σ" not in feedback
    assert not lesson.worst_error.revealed
    lesson.set_control("predict_error", f"{right:.3g}")
    lesson.press("check_error")
    assert lesson.passed["predict_error"]
    labels = {c.name: c.label for c in lesson.controls()}
    assert "%" in labels["predict_error"]
