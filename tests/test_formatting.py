"""jacobian_tutor.lessons.framework.formatting: the one place numbers, vectors and matrices are written."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jacobian_tutor.lessons.framework.declare import LENGTH_RANGE
from jacobian_tutor.lessons.framework.formatting import (
    fmt,
    fmt_matrix,
    fmt_number,
    fmt_vector,
    jacobian_labels,
    matrix_table,
)
from jacobian_tutor.lessons.framework.panel import pad3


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
    from jacobian_tutor.lessons.catalog import create
    from jacobian_tutor.lessons.framework import LinkLengths

    lesson = create(lesson_id)
    declared = any(isinstance(p, LinkLengths) for p in type(lesson).parts)
    assert declared
    sliders = {c.name: c for c in lesson.controls() if c.name in ("l1", "l2")}
    assert {(s.min, s.max) for s in sliders.values()} == {LENGTH_RANGE}
    lesson.set_control("l1", 1.5)
    assert lesson.robot.link_lengths == (1.5, 0.8) and (lesson.l1, lesson.l2) == (1.5, 0.8)
    assert lesson.robot.name == "planar2"
    tip = lesson.robot.task_point(np.zeros(2))
    assert np.allclose(tip, [2.3, 0.0, 0.0])


def test_matrix_table_one_line_per_row_right_aligned_and_labelled() -> None:
    J = np.array([[1.0, -0.0001, 2.5], [-2.0, 0.5, 1e-17]])
    assert matrix_table(J, ".2f").splitlines() == [
        "| 1 | 2 | 3 |",
        "|--:|--:|--:|",
        "| 1.00 | 0.00 | 2.50 |",
        "| -2.00 | 0.50 | 0.00 |",
    ]
    rows, cols = jacobian_labels(J)
    assert (rows, cols) == (("vx", "vy"), ("θ1", "θ2", "θ3"))
    lines = matrix_table(J, "+.3f", rows, cols, hidden_col=1).splitlines()
    assert lines[0] == "|  | θ1 | θ2 | θ3 |" and lines[1] == "|:--|--:|--:|--:|"
    assert lines[3] == "| vy | -2.000 | ? | +0.000 |"
    assert jacobian_labels(np.zeros((6, 7)))[0] == ("vx", "vy", "vz", "ωx", "ωy", "ωz")
    with pytest.raises(ValueError, match="2×3"):
        matrix_table(J, rows=("a",))


def test_a_matrix_readout_is_a_table_below_the_scalar_readouts() -> None:
    """The panel shows a matrix readout as its own table (one line per row), never as one
    long cell; its one-line text stays for headless readers."""
    from jacobian_tutor.app.gui import readouts_markdown
    from jacobian_tutor.lessons.framework.view import Readout

    M = np.arange(42.0).reshape(6, 7) / 10
    r = Readout.matrix("ex_J", "exercise J", M, ".2f", rows=jacobian_labels(M)[0])
    assert r.value == pytest.approx(4.1) and r.text.startswith("[0.00 0.10")
    md = readouts_markdown([Readout("mu", "μ", 0.5, "0.500"), r])
    table, matrix = md.split("\n\n**exercise J**\n\n")
    assert "exercise J" not in table and table.count("\n") == 2  # head, rule, μ
    lines = matrix.splitlines()
    assert (
        len(lines) == 2 + 6
        and lines[2] == "| vx | 0.00 | 0.10 | 0.20 | 0.30 | 0.40 | 0.50 | 0.60 |"
    )
