"""Tests of lessons.expr (safe reading of typed math) and lessons.exercises (answer checking)."""

from __future__ import annotations

import math
import os
import time
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.exercises import check_jacobian_answer
from jacobian_tutor.lessons.exercises.angles import check_angle_answer
from jacobian_tutor.lessons.expr import ExpressionError, parse

L1, L2 = 1.0, 0.8
REFERENCE = [
    ["-l1*sin(theta1) - l2*sin(theta1+theta2)", "-l2*sin(theta1+theta2)"],
    ["l1*cos(theta1) + l2*cos(theta1+theta2)", "l2*cos(theta1+theta2)"],
]
# Equivalent spellings of each entry.
SPELLINGS = {
    (0, 0): [
        "-(l1*sin(t1)+l2*sin(t1+t2))",
        "-l2*sin(theta1)*cos(theta2) - l2*cos(theta1)*sin(theta2) - l1*sin(theta1)",
        "−l1·sin(θ1) − l2·sin(θ1+θ2)",
        "-l1*sin(θ₁) - l2*sin(θ₁ + θ₂)",
        "-l1 * sin(th1) - l2 * sin(th1 + th2)",
        "-l1*sin(q1) - l2*(sin(q1)*cos(q2) + cos(q1)*sin(q2))",
    ],
    (0, 1): ["-l2*sin(q1+q2)", "(-1)*l2*sin(t2+t1)", "-l2*cos(t1 + t2 - pi/2)"],
    (1, 0): [
        "l1*cos(t1) + l2*cos(t1+t2)",
        "l1*cos(θ1) + l2*(cos(θ1)*cos(θ2) - sin(θ1)*sin(θ2))",
        "l1*(1 - 2*sin(t1/2)^2) + l2*cos(t1+t2)",
        "l1*cos(t1) + l2*cos(t1+t2)*(sin(t2)^2 + cos(t2)^2)",
    ],
    (1, 1): ["l2*cos(q1+q2)", "l2 × cos(θ1+θ2)", "l2*sin(t1 + t2 + π/2)"],
}
# One wrong spelling per entry (sign flipped, sin/cos swapped, a term lost, wrong link).
WRONG = {
    (0, 0): ["l1*sin(t1) + l2*sin(t1+t2)", "-l1*cos(t1) - l2*cos(t1+t2)", "-l1*sin(t1)"],
    (0, 1): ["l2*sin(t1+t2)", "-l2*cos(t1+t2)", "-l1*sin(t1+t2)", "-l2*sin(t2)"],
    (1, 0): ["-l1*cos(t1) - l2*cos(t1+t2)", "l1*sin(t1) + l2*sin(t1+t2)", "l2*cos(t1+t2)"],
    (1, 1): ["-l2*cos(t1+t2)", "l2*sin(t1+t2)", "l2*cos(t2)", "l1*cos(t1+t2)"],
}
MEANINGS = {(0, 0): "∂x/∂θ1", (0, 1): "∂x/∂θ2", (1, 0): "∂y/∂θ1", (1, 1): "∂y/∂θ2"}
PWNED = "/tmp/pwned"
# Hostile text and a word its message must contain.
HOSTILE = [
    (f"__import__('os').system('touch {PWNED}')", "not allowed"),
    ("open('x')", "unknown function 'open'"),
    ("().__class__.__bases__[0].__subclasses__()", "not allowed"),
    ("lambda: 1", "not allowed"),
    ("[x for x in ()]", "not allowed"),
    ("9**9**9", "exponent"),
    ("9^9^9", "exponent"),
    ("10**400", "exponent"),
    ("(" * 10000 + "1" + ")" * 10000, "too long"),
    ("-" * 100000 + "1", "too long"),
    ("sin(" * 1000, "too long"),
    ("a" * 10**6, "too long"),
    ("(" * 100 + "1" + ")" * 100, "nested"),
    ("sin(" * 30 + "t1" + ")" * 30, "nested"),
    ("-" * 60 + "1", "nested"),
    ("-" * 499 + "1", "too big"),
    ("sin.__globals__", "not allowed"),
    ('"a"*10**6', "not allowed"),
    ("1 if 1 else 2", "not allowed"),
    ("theta1; import os", "could not read"),
    ("x", "unknown name 'x'"),
    ("sinn(theta1)", "unknown function 'sinn'"),
    ("sin()", "exactly one"),
    ("sin(theta1, theta2)", "exactly one"),
    ("sin(theta1=1)", "keyword"),
    ("", "empty"),
    ("   ", "empty"),
    ("1e309", "too large"),
    ("9" * 400, "too large"),
    ("sin", "function"),
    ("1j", "not allowed"),
    ("True", "not allowed"),
    ("t1 % 2", "operator"),
    ("t1 // 2", "operator"),
    ("(t1 := 3)", "not allowed"),
    ("f'{t1}'", "not allowed"),
    ("t1, t2", "not allowed"),
    ("t1 < t2", "not allowed"),
    ("\x00", "not allowed"),
    ("2sin(t1)", "could not read"),
    ("sin(t1", "could not read"),
    (None, "text"),
    (3, "text"),
    (b"t1", "text"),
]


def with_entry(row: int, col: int, text: object) -> list[list[object]]:
    """The reference answer with one entry replaced."""
    entries: list[list[object]] = [list(r) for r in REFERENCE]
    entries[row][col] = text
    return entries


def test_reference_passes() -> None:
    """The exact reference expressions are accepted with all four verdicts correct."""
    feedback = check_jacobian_answer(REFERENCE, L1, L2)
    assert feedback.correct
    assert feedback.counterexample is None
    assert all(v.status == "correct" for row in feedback.entries for v in row)
    assert "4" in feedback.message


@pytest.mark.parametrize(
    ("row", "col", "text"), [(r, c, t) for (r, c), texts in SPELLINGS.items() for t in texts]
)
def test_equivalent_spellings_pass(row: int, col: int, text: str) -> None:
    """An equivalent spelling of one entry (factored, expanded, ^, θ, aliases) is accepted."""
    feedback = check_jacobian_answer(with_entry(row, col, text), L1, L2)  # type: ignore[arg-type]
    assert feedback.correct, feedback.message


def test_all_alias_spellings_together() -> None:
    """A whole answer in aliases and unicode (t, q, θ, ^, ·) is accepted."""
    entries = [
        ["-(l1*sin(t1)+l2*sin(t1+t2))", "−l2·sin(θ₁+θ₂)"],
        ["l1*cos(q1) + l2*cos(q1+q2)", "l2*cos(q1+q2)*(sin(t1)^2+cos(t1)^2)"],
    ]
    assert check_jacobian_answer(entries, 2.0, 0.5, trials=50, seed=3).correct


@pytest.mark.parametrize(
    ("row", "col", "text"), [(r, c, t) for (r, c), texts in WRONG.items() for t in texts]
)
def test_single_wrong_entry_is_caught_and_named(row: int, col: int, text: str) -> None:
    """One wrong entry gets a 'wrong' verdict, the others stay correct, and it is named."""
    feedback = check_jacobian_answer(with_entry(row, col, text), L1, L2)  # type: ignore[arg-type]
    assert not feedback.correct
    for r in range(2):
        for c in range(2):
            verdict = feedback.entries[r][c]
            assert (verdict.row, verdict.col) == (r, c)
            assert verdict.status == ("wrong" if (r, c) == (row, col) else "correct")
    ce = feedback.counterexample
    assert ce is not None
    assert (ce.row, ce.col) == (row, col)
    assert math.isclose(ce.theta1_deg, math.degrees(ce.theta1))
    assert math.isclose(ce.theta2_deg, math.degrees(ce.theta2))
    expected = planar2.jacobian(np.array([ce.theta1, ce.theta2]), L1, L2)[row, col]
    assert math.isclose(ce.expected, expected, rel_tol=1e-12, abs_tol=1e-12)
    env = {"theta1": ce.theta1, "theta2": ce.theta2, "l1": L1, "l2": L2}
    assert math.isclose(ce.given, float(parse(text).evaluate(env)), rel_tol=1e-12)
    assert not math.isclose(ce.given, ce.expected, rel_tol=1e-6)
    label = f"J[{row + 1},{col + 1}]"
    assert label in feedback.message and MEANINGS[(row, col)] in feedback.message
    assert "3 of 4" in feedback.message
    assert f"{ce.theta1_deg:.1f}°" in feedback.message
    assert feedback.hint


def test_sign_flip_gets_sign_hint() -> None:
    """A sign-flipped entry gets a hint about the sign."""
    feedback = check_jacobian_answer(with_entry(0, 1, "l2*sin(t1+t2)"), L1, L2)  # type: ignore[arg-type]
    assert feedback.hint is not None and "sign" in feedback.hint


def test_several_wrong_entries_all_reported() -> None:
    """With two wrong entries both verdicts are wrong and the message names both."""
    entries = with_entry(0, 0, "0")
    entries[1][1] = "1/0"
    feedback = check_jacobian_answer(entries, L1, L2)  # type: ignore[arg-type]
    assert [v.status for row in feedback.entries for v in row] == [
        "wrong",
        "correct",
        "correct",
        "wrong",
    ]
    assert feedback.counterexample is not None and feedback.counterexample.row == 0
    assert "2 of 4" in feedback.message and "J[2,2]" in feedback.message


@pytest.mark.parametrize(("text", "word"), HOSTILE, ids=lambda x: repr(x)[:30])
def test_hostile_entry_rejected_safely(text: object, word: str, tmp_path) -> None:
    """Hostile text gives an 'invalid' verdict with a clear message, fast, with no effects."""
    marker = tmp_path / "pwned"
    if isinstance(text, str):
        text = text.replace(PWNED, str(marker))
    existed = os.path.exists(PWNED)
    for row, col in [(0, 0), (1, 1)]:
        start = time.perf_counter()
        feedback = check_jacobian_answer(with_entry(row, col, text), L1, L2)  # type: ignore[arg-type]
        assert time.perf_counter() - start < 1.0
        assert not feedback.correct
        verdict = feedback.entries[row][col]
        assert verdict.status == "invalid"
        assert word in verdict.message, verdict.message
        assert f"J[{row + 1},{col + 1}]" in verdict.message
        assert word in feedback.message
        assert len(feedback.message) < 1000
        others = [v for r in feedback.entries for v in r if (v.row, v.col) != (row, col)]
        assert all(v.status == "correct" for v in others)
    assert not marker.exists()
    assert os.path.exists(PWNED) == existed


@pytest.mark.parametrize(
    "entries",
    [
        None,
        "abc",
        3,
        [],
        [["0", "0"]],
        [["0", "0"], ["0", "0"], ["0", "0"]],
        [["0", "0", "0"], ["0", "0"]],
        [["0", "0"], "00"],
        [["0", "0"], None],
        {"a": 1, "b": 2},
    ],
    ids=repr,
)
def test_wrong_shape_gives_feedback_not_exception(entries: object) -> None:
    """A badly shaped answer gives four 'invalid' verdicts and a message, not an exception."""
    feedback = check_jacobian_answer(entries, L1, L2)  # type: ignore[arg-type]
    assert not feedback.correct
    assert all(v.status == "invalid" for row in feedback.entries for v in row)
    assert "2 rows of 2" in feedback.message


@pytest.mark.parametrize(
    ("l1", "l2"), [(0.0, 1.0), (-1.0, 1.0), (1.0, math.inf), (math.nan, 1.0), (True, 1.0), ("1", 1)]
)
def test_bad_link_lengths_raise(l1: object, l2: object) -> None:
    """Non-positive, non-finite or non-numeric link lengths are a ValueError."""
    with pytest.raises(ValueError):
        check_jacobian_answer(REFERENCE, l1, l2)  # type: ignore[arg-type]


@settings(max_examples=60, deadline=None)
@given(
    l1=st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False),
    l2=st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False),
    seed=st.integers(0, 2**32 - 1),
)
def test_reference_passes_for_any_links(l1: float, l2: float, seed: int) -> None:
    """For any finite l1, l2 > 0 and any seed the exact reference expressions pass."""
    assert check_jacobian_answer(REFERENCE, l1, l2, seed=seed).correct


@settings(max_examples=60, deadline=None)
@given(
    l1=st.floats(1e-2, 1e2),
    l2=st.floats(1e-2, 1e2),
    row=st.integers(0, 1),
    col=st.integers(0, 1),
)
def test_sign_flip_is_caught_for_any_links(l1: float, l2: float, row: int, col: int) -> None:
    """For any link lengths, negating one reference entry makes exactly that entry wrong."""
    entries = with_entry(row, col, f"-({REFERENCE[row][col]})")
    feedback = check_jacobian_answer(entries, l1, l2)  # type: ignore[arg-type]
    assert not feedback.correct and feedback.entries[row][col].status == "wrong"


def test_expr_worked_example() -> None:
    """l1*cos(t1) evaluates like numpy, vectorised, and records its canonical names."""
    expression = parse("l1*cos(t1) + th2^2/2")
    assert expression.names == {"l1", "theta1", "theta2"}
    theta1 = np.array([0.0, np.pi / 3, -2.0])
    value = expression.evaluate({"l1": 1.5, "theta1": theta1, "theta2": 0.5})
    np.testing.assert_allclose(value, 1.5 * np.cos(theta1) + 0.125, rtol=1e-15)
    assert value.shape == (3,) and value.dtype == np.float64
    assert float(parse("2*pi - π").evaluate({})) == pytest.approx(np.pi)
    assert float(parse("sqrt(16) + abs(-2) + exp(0) + tan(0)").evaluate({})) == 7.0


def test_expr_domain_errors_give_nan_not_crash() -> None:
    """Division by zero and sqrt of a negative give inf/nan, never an exception."""
    value = parse("1/(t1 - t1) + sqrt(-l1)").evaluate({"theta1": np.ones(2), "l1": 1.0})
    assert not np.isfinite(value).any()


def test_expr_missing_value_is_key_error() -> None:
    """Evaluating without a value for a used variable is a KeyError (a programming error)."""
    with pytest.raises(KeyError):
        parse("l1*t1").evaluate({"l1": 1.0})


def test_expr_custom_variables() -> None:
    """A custom variable mapping restricts the names and lists them in the error."""
    assert parse("a + pi", variables={"a": "alpha"}).names == {"alpha"}
    with pytest.raises(ExpressionError, match="unknown name 't1'; use alpha, pi"):
        parse("t1", variables={"a": "alpha"})


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="t1l2()+-*/^. sincoqrpexaθπ_[]',:=λ9e", max_size=80) | st.text(max_size=80))
def test_expr_never_fails_other_than_expression_error(text: str) -> None:
    """Any text is either accepted or rejected with ExpressionError, never another exception."""
    try:
        expression = parse(text)
    except ExpressionError as err:
        assert str(err)
    else:
        env: dict[str, Any] = {"theta1": np.zeros(3), "theta2": np.ones(3), "l1": 1.0, "l2": 2.0}
        assert expression.evaluate(env).dtype == np.float64


@pytest.mark.parametrize(
    "text",
    [
        "0, 180",
        "0 and pi",
        "0°, ±180°",
        "pi, 0",
        "0, -180",
        "0, ±π",
        "θ2 = 0 or θ2 = π",
        "0 rad, 180 deg",
        "0, 180, -180",
        "360, 180 degrees",
        "0; 3.1416",
    ],
)
def test_angle_answer_right(text: str) -> None:
    """All singular angles of det J = l1 l2 sin θ2, in degrees or radians, are accepted."""
    feedback = check_angle_answer(text, [0.0, math.pi])
    assert feedback.correct, feedback.message


@pytest.mark.parametrize(
    ("text", "word"),
    [
        ("90", "not a solution"),
        ("0", "only 1"),
        ("0, 90, 180", "90° is not a solution"),
        ("pi/2, -pi/2", "not a solution"),
        ("180", "only 1"),
    ],
)
def test_angle_answer_wrong(text: str, word: str) -> None:
    """A missing or extra angle is rejected with a message saying which problem it is."""
    feedback = check_angle_answer(text, [0.0, math.pi])
    assert not feedback.correct
    assert word in feedback.message


@pytest.mark.parametrize(
    "text",
    [
        "",
        "hello",
        "0, __import__('os').system('touch /tmp/pwned')",
        "0, 9**9**9",
        "0, 1e309",
        "0 ± 180",
        "x" * 10**5,
        None,
    ],
)
def test_angle_answer_garbage(text: str) -> None:
    """Unreadable angle answers give a message, not an exception, and run nothing."""
    existed = os.path.exists(PWNED)
    feedback = check_angle_answer(text, [0.0, math.pi])
    assert not feedback.correct and feedback.message
    assert os.path.exists(PWNED) == existed


def test_angle_answer_tolerance() -> None:
    """An angle within tol_deg of a solution is accepted, one just outside is not."""
    assert check_angle_answer("0.5, 180", [0.0, math.pi]).correct
    assert not check_angle_answer("1.5, 180", [0.0, math.pi]).correct
    assert check_angle_answer("1.5, 180", [0.0, math.pi], tol_deg=2.0).correct
