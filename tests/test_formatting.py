"""lessons.framework.formatting: the one place numbers, vectors and matrices are written."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lessons.framework import LinkLengthsLesson, fmt, fmt_matrix, fmt_number, fmt_vector, pad3
from lessons.framework.links import LENGTH_RANGE


def test_fmt_fixed_scientific_and_special_values() -> None:
    assert fmt(0.12345) == "0.123"
    assert fmt(1.5e-5) == "1.50e-05"
    assert fmt(123456.0) == "1.23e+05"
    assert fmt(math.inf) == "∞"
    assert fmt(math.nan) == "—"


def test_vector_and_matrix_never_show_a_negative_zero() -> None:
    assert fmt_vector([0.2144, -0.0004, 0.8], ".3f") == "(0.214, 0.000, 0.800)"
    assert fmt_vector([-0.001, 0.5], "+.2f") == "(+0.00, +0.50)"
    assert fmt_vector([-0.25, -0.0]) == "(-0.250, 0.000)"
    assert fmt_number(-1.5e-5, ".1e") == "-1.5e-05"  # small but not zero: keeps its sign
    assert fmt_number(-math.inf, ".3f") == "-inf"
    assert fmt_matrix(np.array([[1.0, -0.0001], [-2.0, 0.5]])) == "[+1.000 +0.000; -2.000 +0.500]"


def test_pad3_puts_a_planar_vector_at_z_zero() -> None:
    assert np.array_equal(pad3(np.array([1.0, 2.0])), [1.0, 2.0, 0.0])
    assert np.array_equal(pad3(np.array([1.0, 2.0, 3.0])), [1.0, 2.0, 3.0])


@pytest.mark.parametrize("lesson_id", ["jacobian-2dof", "singularity-lock"])
def test_link_length_lessons_share_the_helper(lesson_id: str) -> None:
    """Both lessons with l1, l2 sliders use the one helper: same sliders, same rebuild."""
    from lessons.catalog import create

    lesson = create(lesson_id)
    assert isinstance(lesson, LinkLengthsLesson)
    sliders = {c.name: c for c in lesson.controls() if c.name in ("l1", "l2")}
    assert {(s.min, s.max) for s in sliders.values()} == {LENGTH_RANGE}
    lesson.set_control("l1", 1.5)
    assert lesson.robot.link_lengths == (1.5, 0.8) and (lesson.l1, lesson.l2) == (1.5, 0.8)
    assert lesson.robot.name == "planar2"
    tip = lesson.robot.task_point(np.zeros(2))
    assert np.allclose(tip, [2.3, 0.0, 0.0])
