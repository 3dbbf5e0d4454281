"""The two readers of typed numbers (lessons.expr.parse_vector, plain numbers; and
lessons.exercises.read_numbers, arithmetic too) share one gate: numbers_text."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises import read_numbers
from jacobian_tutor.lessons.expr import MAX_LENGTH, numbers_text, parse_vector
from jacobian_tutor.lessons.topics.typed_number import Slip, diagnose_number

READERS: tuple[Callable[[str, int], np.ndarray], ...] = (parse_vector, read_numbers)


def test_numbers_text_reads_the_typographic_minus() -> None:
    """The minus sign a phone or a word processor types (−) is read as -."""
    assert numbers_text("  −0.5, 1 ") == "-0.5, 1"


@pytest.mark.parametrize("reader", READERS)
def test_both_readers_take_the_typographic_minus(reader: Callable[[str, int], np.ndarray]) -> None:
    """ "−0.5, −1" reads as (-0.5, -1) in both readers."""
    assert reader("−0.5, −1", 2).tolist() == [-0.5, -1.0]


@pytest.mark.parametrize("reader", READERS)
@pytest.mark.parametrize("bad", [None, 3, ["1", "2"], "1," * MAX_LENGTH])
def test_both_readers_refuse_what_is_not_short_text(
    reader: Callable[[str, int], np.ndarray], bad: object
) -> None:
    """Not text, or longer than MAX_LENGTH: the same InputError from both readers."""
    with pytest.raises(InputError, match="as text"):
        reader(bad, 2)  # type: ignore[arg-type]


def test_diagnose_number_praises_the_right_value_within_its_tolerance() -> None:
    """Within max(rtol·|right|, atol) of the right value: right, the praise, then verify."""
    assert diagnose_number(0.51, 0.5, "Yes.", (), "No.", "See the plot.", 0.05) == (
        True,
        "Yes. See the plot.",
    )


def test_diagnose_number_names_the_first_mistake_it_matches() -> None:
    """A wrong value close to several usual mistakes is told the first one's reason."""
    slips = (Slip(2.0, "Doubled."), Slip(2.01, "Also near."))
    ok, text = diagnose_number(2.0, 0.5, "Yes.", slips, "No.", "See.", 0.05)
    assert not ok and text == "Doubled. See."


def test_a_slip_may_carry_its_own_tolerance() -> None:
    """A 0 mistake with atol catches small answers the question's relative tolerance cannot."""
    slips = (Slip(0.0, "Not zero.", atol=1e-3),)
    assert diagnose_number(5e-4, 0.5, "Yes.", slips, "No.", "See.", 0.05)[1] == "Not zero. See."
    assert diagnose_number(5e-4, 0.5, "Yes.", (Slip(0.0, "Not zero."),), "No.", "See.", 0.05)[
        1
    ] == ("No. See.")
