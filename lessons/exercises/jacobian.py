"""Checking a student's typed 2-DOF Jacobian.

A typed Jacobian is read by :mod:`lessons.expr` (never ``eval``) and compared numerically
with the closed-form reference of :mod:`lessons.planar2` at random configurations, so any
equivalent spelling (expanded, factored, with ``^`` or ``θ1``) is accepted.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.expr import ExpressionError, parse

Status = Literal["correct", "wrong", "invalid"]
# MEANING[row][col]: what entry J[row+1, col+1] is, for messages.
MEANING = (("∂x/∂θ1", "∂x/∂θ2"), ("∂y/∂θ1", "∂y/∂θ2"))
RTOL = 1e-6
ATOL = 1e-9


@dataclass(frozen=True)
class EntryVerdict:
    """The verdict on one typed entry ``J[row, col]`` (0-based here, 1-based in messages)."""

    row: int
    col: int
    status: Status
    message: str


@dataclass(frozen=True)
class Counterexample:
    """A configuration at which an entry is wrong (angles in radians and degrees)."""

    row: int
    col: int
    theta1: float
    theta2: float
    theta1_deg: float
    theta2_deg: float
    expected: float
    given: float


@dataclass(frozen=True)
class Feedback:
    """The verdict on a whole typed Jacobian; ``message`` is plain language for the student."""

    correct: bool
    entries: tuple[tuple[EntryVerdict, EntryVerdict], tuple[EntryVerdict, EntryVerdict]]
    counterexample: Counterexample | None
    message: str
    hint: str | None = None


def _label(row: int, col: int) -> str:
    return f"J[{row + 1},{col + 1}] ({MEANING[row][col]})"


def _fmt(expected: float, given: float) -> tuple[str, str]:
    """Formats two numbers with just enough digits to tell them apart."""
    for digits in range(3, 13):
        a, b = f"{expected:.{digits}g}", f"{given:.{digits}g}"
        if a != b:
            break
    return a, b


def _shape_ok(entries: Any) -> bool:
    rows = entries if isinstance(entries, list | tuple) else None
    return (
        rows is not None
        and len(rows) == 2
        and all(isinstance(r, list | tuple) and len(r) == 2 for r in rows)
    )


def check_jacobian_answer(
    entries: Sequence[Sequence[str]], l1: float, l2: float, trials: int = 20, seed: int = 0
) -> Feedback:
    """Checks a typed Jacobian of the 2-DOF planar arm against :func:`lessons.planar2.jacobian`.

    Each entry is evaluated at ``trials`` random configurations in [-180°, 180°]² (drawn on a
    0.1° grid so a reported counterexample can be retyped exactly) and compared with
    tolerance ``RTOL`` relative plus ``ATOL·(l1 + l2)`` absolute.

    Args:
        entries: 2 rows (x, y) of 2 strings (columns θ1, θ2), as typed.
        l1: Length of link 1, positive and finite.
        l2: Length of link 2, positive and finite.
        trials: Number of random configurations.
        seed: Seed of ``np.random.default_rng``.

    Returns:
        The :class:`Feedback`; badly shaped or unreadable entries are reported in it.

    Raises:
        ValueError: ``l1``, ``l2`` or ``trials`` is not valid (a programming error).
    """
    for name, value in (("l1", l1), ("l2", l2)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ValueError(f"{name} must be a number, got {value!r}")
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be positive and finite, got {value!r}")
    l1, l2 = float(l1), float(l2)
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials must be a positive integer, got {trials!r}")
    if not _shape_ok(entries):
        text = "The answer must be 2 rows of 2 entries: [[∂x/∂θ1, ∂x/∂θ2], [∂y/∂θ1, ∂y/∂θ2]]."
        bad = [[EntryVerdict(r, c, "invalid", text) for c in range(2)] for r in range(2)]
        return Feedback(False, ((bad[0][0], bad[0][1]), (bad[1][0], bad[1][1])), None, text)

    rng = np.random.default_rng(seed)
    q_deg = np.round(rng.uniform(-180.0, 180.0, size=(trials, 2)), 1)
    q = np.deg2rad(q_deg)
    reference = planar2.jacobian(q, l1, l2)
    env: dict[str, NDArray[np.float64] | float] = {
        "theta1": q[:, 0],
        "theta2": q[:, 1],
        "l1": l1,
        "l2": l2,
    }
    verdicts: list[list[EntryVerdict]] = [[], []]
    counterexample: Counterexample | None = None
    hint: str | None = None
    for row in range(2):
        for col in range(2):
            text = entries[row][col]
            try:
                expression = parse(text)
            except ExpressionError as err:
                verdicts[row].append(
                    EntryVerdict(row, col, "invalid", f"{_label(row, col)}: {err}")
                )
                continue
            given = np.broadcast_to(expression.evaluate(env), (trials,))
            expected = reference[:, row, col]
            ok = np.isfinite(given) & (
                np.abs(given - expected) <= ATOL * (l1 + l2) + RTOL * np.abs(expected)
            )
            if ok.all():
                verdicts[row].append(
                    EntryVerdict(row, col, "correct", f"{_label(row, col)} is right")
                )
                continue
            verdicts[row].append(EntryVerdict(row, col, "wrong", f"{_label(row, col)} is wrong"))
            if counterexample is None:
                i = int(np.argmin(ok))
                counterexample = Counterexample(
                    row, col, float(q[i, 0]), float(q[i, 1]), float(q_deg[i, 0]),
                    float(q_deg[i, 1]), float(expected[i]), float(given[i]),
                )  # fmt: skip
                hint = _hint(row, col, expression.names, given, expected)
    grid = ((verdicts[0][0], verdicts[0][1]), (verdicts[1][0], verdicts[1][1]))
    flat = [v for r in grid for v in r]
    n_right = sum(v.status == "correct" for v in flat)
    if n_right == 4:
        fixed = _lengths_frozen(entries, rng, trials)
        if fixed is not None:
            return Feedback(False, grid, None, fixed, "Keep l1 and l2 as letters.")
        return Feedback(True, grid, None, "All 4 entries are right: that is the Jacobian.")
    parts = [f"{n_right} of 4 entries are right."]
    parts += [f"{v.message}." for v in flat if v.status == "invalid"]
    if counterexample is not None:
        c = counterexample
        expected_s, given_s = _fmt(c.expected, c.given)
        if not math.isfinite(c.given):
            given_s = "no number (it divides by zero or leaves the domain of a function)"
        parts.append(
            f"J[{c.row + 1},{c.col + 1}] = {MEANING[c.row][c.col]} is wrong: at "
            f"θ1 = {c.theta1_deg:.1f}°, θ2 = {c.theta2_deg:.1f}° (l1 = {l1:g}, l2 = {l2:g}) it "
            f"should be {expected_s} but your expression gives {given_s}."
        )
        others = [_label(v.row, v.col) for v in flat if v.status == "wrong"][1:]
        if others:
            parts.append(f"Also wrong: {', '.join(others)}.")
    return Feedback(False, grid, counterexample, " ".join(parts), hint)


def _lengths_frozen(
    entries: Sequence[Sequence[str]], rng: np.random.Generator, trials: int
) -> str | None:
    """Why entries right at today's lengths are not J: they fail at other link lengths
    (e.g. ``0.8`` typed for ``l2``); None when they hold for every length tried."""
    q = np.deg2rad(np.round(rng.uniform(-180.0, 180.0, size=(trials, 2)), 1))
    lengths = np.round(rng.uniform(0.2, 2.0, size=(trials, 2)), 2)
    reference = np.stack([planar2.jacobian(qi, *li) for qi, li in zip(q, lengths, strict=True)])
    env = {"theta1": q[:, 0], "theta2": q[:, 1], "l1": lengths[:, 0], "l2": lengths[:, 1]}
    for row in range(2):
        for col in range(2):
            expected = reference[:, row, col]
            given = np.broadcast_to(parse(entries[row][col]).evaluate(env), (trials,))
            tol = ATOL * lengths.sum(axis=1) + RTOL * np.abs(expected)
            bad = ~(np.isfinite(given) & (np.abs(given - expected) <= tol))
            if bad.any():
                i = int(np.argmax(bad))
                expected_s, given_s = _fmt(float(expected[i]), float(given[i]))
                return (
                    f"{_label(row, col)} is right only for today's link lengths: with "
                    f"l1 = {lengths[i, 0]:g}, l2 = {lengths[i, 1]:g} it should be {expected_s} "
                    f"but gives {given_s}. J must hold for any lengths: write l1 and l2, "
                    "not their current values."
                )
    return None


def _hint(
    row: int,
    col: int,
    names: frozenset[str],
    given: NDArray[np.float64],
    expected: NDArray[np.float64],
) -> str:
    """A nudge for the first wrong entry."""
    if np.allclose(given, -expected, rtol=1e-6, atol=1e-9):
        return "Only the sign is off: differentiate cos to -sin and sin to +cos."
    if col == 1 and "l1" in names:
        return "θ2 only moves link 2, so l1 cannot appear in the θ2 column."
    coordinate = ("x = l1 cos θ1 + l2 cos(θ1+θ2)", "y = l1 sin θ1 + l2 sin(θ1+θ2)")[row]
    return f"Differentiate {coordinate} with respect to θ{col + 1}, holding the other angle fixed."
