"""The two readers of typed numbers (lessons.expr.parse_vector, plain numbers; and
lessons.exercises.read_numbers, arithmetic too) share one gate: numbers_text."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises import Mistake, read_numbers
from jacobian_tutor.lessons.exercises.typed_number import check_number
from jacobian_tutor.lessons.expr import MAX_LENGTH, numbers_text, parse_vector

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


def _check(text: str, mistakes: tuple[Mistake, ...] = ()) -> tuple[str, str]:
    verdict = check_number(
        text, 0.5, praise="Yes.", mistakes=mistakes, otherwise="No.", verify="See.", rtol=0.05
    )
    return verdict.status, verdict.message


def test_check_number_praises_the_right_value_within_its_tolerance() -> None:
    """Within max(rtol·|right|, atol) of the right value: right, the praise, then verify."""
    assert _check("0.51") == ("correct", "Yes. See.")
    assert _check("1/2") == ("correct", "Yes. See.")


def test_check_number_names_the_first_mistake_it_matches() -> None:
    """A wrong value close to several usual mistakes is told the first one's reason."""
    mistakes = (Mistake(2.0, "Doubled."), Mistake(2.01, "Also near."))
    assert _check("2.0", mistakes) == ("wrong", "Doubled. See.")


def test_a_mistake_may_carry_its_own_tolerance() -> None:
    """A 0 mistake with atol catches small answers the question's relative tolerance cannot."""
    assert _check("5e-4", (Mistake(0.0, "Not zero.", atol=1e-3),))[1] == "Not zero. See."
    assert _check("5e-4", (Mistake(0.0, "Not zero."),))[1] == "No. See."


def test_an_unreadable_number_is_invalid_with_the_reason() -> None:
    """Unreadable: "invalid" (nothing is committed), the reader's reason, never evaluated."""
    assert _check("") == ("invalid", "type a number first.")
    assert _check("__import__('os')")[0] == "invalid"
