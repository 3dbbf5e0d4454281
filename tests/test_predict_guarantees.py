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


def _passes(lesson, attr: str, value) -> bool:
    """Whether ``value`` typed into the question ``attr`` and checked passes."""
    q = getattr(type(lesson), attr)
    lesson.set_control(q.field, ", ".join(repr(float(x)) for x in np.ravel(value)))
    lesson.press(q.button)
    return bool(lesson.passed.get(q.check))


def _new_rounds(lesson, attr: str, n: int):
    for _ in range(n):
        lesson.press(getattr(type(lesson), attr).new_button)
    return lesson


def _swapped_rates(lesson):
    (_, rates), (_, J, _) = lesson.predict_case(), lesson.predict_answer()
    return J @ np.radians(rates[::-1])


def _all_of_nu(lesson):
    return math.hypot(lesson.vx, lesson.vy)


def _j_f(lesson):
    return lesson.jacobian() @ lesson.force()


def _absolute_gain(lesson):
    return lesson.noise_percent / float(lesson.current_analysis().singular_values[-1])


@pytest.mark.parametrize(
    ("lesson_id", "attr", "rounds", "mistake"),
    [
        # θ = (30°, 90°), θ̇ = (10, 10) deg/s: θ̇1 paired with column 2 gave J·θ̇ itself
        ("jacobian-2dof", "prediction", 0, _swapped_rates),
        # home, ν = (0.3, 0.1): ‖ν‖ = 0.316 passed for the smallest error 0.315
        ("minimum-norm", "least_error", 0, _all_of_nu),
        # J·F = (-7.81, 6.59) passed for τ = Jᵀ F = (-7.86, 6.58)
        ("statics", "tau", 10, _j_f),
        # ε/σmin = 8.80 % passed for κ·ε = 8.79 % (σmax ≈ 1)
        ("error-amplification", "worst_error", 21, _absolute_gain),
        # v = 0.4 m/s ("no slowing down") passed for ω_max·d = 0.396 m/s
        ("singularity-aware-path", "safe_speed", 17, lambda lesson: lesson.speed),
    ],
)
def test_a_round_tells_its_usual_mistake_apart(lesson_id, attr, rounds, mistake) -> None:
    """Rounds tell mistakes apart (issue 19): the round that made a usual mistake's value
    pass now judges it wrong (the generator draws again)."""
    from lesson_checks import make

    lesson = _new_rounds(make(lesson_id), attr, rounds)
    assert not _passes(lesson, attr, mistake(lesson))


def test_task_space_control_lists_no_mistake_equal_to_the_factor() -> None:
    """|1 − Kp·Δt| is a usual mistake only when the factor is negative: for a positive one
    (Kp·Δt = 0.4) it was listed though it is the right 0.6."""
    from lesson_checks import make

    lesson = make("task-space-control")
    positive = 0
    for _ in range(6):
        factor = 1 - math.prod(lesson.factor_case())
        positive += factor > 0
        assert all(not math.isclose(float(m.value), factor) for m in lesson.factor_mistakes())
        lesson.press("new_step_factor")
    assert positive
