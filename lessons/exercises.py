"""Checking a student's typed answers: the 2-DOF Jacobian and singular angles.

Answers are read by :mod:`lessons.expr` (never ``eval``) and compared numerically with the
closed-form reference of :mod:`lessons.planar2` at random configurations, so any
equivalent spelling (expanded, factored, with ``^`` or ``θ1``) is accepted.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from lessons import planar2
from lessons.expr import MAX_LENGTH, ExpressionError, parse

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


@dataclass(frozen=True)
class AnswerFeedback:
    """The verdict on a typed list of angles."""

    correct: bool
    message: str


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


_SPLIT = re.compile(r",|;|\band\b|\bor\b", re.IGNORECASE)
_UNIT = re.compile(r"\s*(°|º|˚|deg(?:rees?)?|rad(?:ians?)?)$", re.IGNORECASE)


def _read_angles(text: str) -> list[tuple[float, str | None]]:
    """Reads ``"0, ±180°"`` into ``[(value, unit)]`` with unit "deg", "rad" or None."""
    values: list[tuple[float, str | None]] = []
    for item in _SPLIT.split(text):
        item = item.rsplit("=", 1)[-1].strip()  # "θ2 = 0" -> "0"
        if not item:
            continue
        signs: tuple[float, ...] = (1.0,)
        for pm in ("±", "+/-", "+-"):
            if item.startswith(pm):
                item, signs = item[len(pm) :].strip(), (1.0, -1.0)
        unit: str | None = None
        match = _UNIT.search(item)
        if match:
            unit = "rad" if match.group(1).lower().startswith("rad") else "deg"
            item = item[: match.start()]
        try:
            expression = parse(item, variables={})
        except ExpressionError as err:
            raise ExpressionError(f"could not read '{item.strip()}': {err}") from None
        value = float(expression.evaluate({}))
        if not math.isfinite(value):
            raise ExpressionError(f"'{item.strip()}' is not a finite number")
        if unit is None and ("pi" in item or "π" in item):
            unit = "rad"
        values += [(sign * value, unit) for sign in signs]
    return values


def _angle_gap(a: float, b: float) -> float:
    """Distance between two angles in radians, modulo 2π."""
    return abs(math.remainder(a - b, 2 * math.pi))


def check_angle_answer(
    text: str, expected_rad: Sequence[float], tol_deg: float = 1.0
) -> AnswerFeedback:
    """Checks a typed list of angles, e.g. ``"0, ±180°"`` or ``"0 and pi"``, modulo 360°.

    Values marked ``°``/``deg`` are degrees, ``rad`` or values with ``pi`` radians. Unmarked
    numbers are all read in one unit: accepted if they are right in degrees or in radians.
    The answer must name every expected angle and no other one.

    Args:
        text: The typed answer (untrusted).
        expected_rad: Every solution in radians (duplicates modulo 2π are fine).
        tol_deg: Tolerance per angle, degrees.

    Returns:
        The :class:`AnswerFeedback`.
    """
    usage = "Write the angles separated by commas, e.g. 0, 90° or 0, pi/2."
    if not isinstance(text, str):
        return AnswerFeedback(False, f"The answer must be text. {usage}")
    if len(text) > MAX_LENGTH:
        return AnswerFeedback(False, f"The answer is too long (over {MAX_LENGTH} characters).")
    try:
        values = _read_angles(text)
    except ExpressionError as err:
        return AnswerFeedback(False, f"{str(err)[0].upper()}{str(err)[1:]}. {usage}")
    if not values:
        return AnswerFeedback(False, f"Please enter at least one angle. {usage}")
    tol = math.radians(tol_deg)
    expected = [float(e) for e in expected_rad]
    # Unmarked numbers: try both units; the first one is used to explain a wrong answer.
    units = {u for _, u in values if u}
    plain = [v for v, u in values if not u]
    looks_rad = all(abs(v) <= 2 * math.pi * 1.01 for v in plain) and any(v % 1 for v in plain)
    guesses = ["rad", "deg"] if units == {"rad"} or not units and looks_rad else ["deg", "rad"]
    reports = []
    for guess in guesses:
        rad = [v if (u or guess) == "rad" else math.radians(v) for v, u in values]
        extra = [
            v
            for v, r in zip(values, rad, strict=True)
            if min(_angle_gap(r, e) for e in expected) > tol
        ]
        missing = sum(all(_angle_gap(r, e) > tol for r in rad) for e in _unique(expected, tol))
        if not extra and not missing:
            shown = [
                f"{math.degrees(math.remainder(r, 2 * math.pi)):g}°" for r in _unique(rad, tol)
            ]
            listed = " and ".join([", ".join(shown[:-1]), shown[-1]] if len(shown) > 1 else shown)
            return AnswerFeedback(True, f"Correct: {listed} (angles count modulo 360°).")
        reports.append((extra, missing))
    extra, missing = reports[0]
    parts = ["Not quite."]
    if extra:
        listed = ", ".join(
            f"{v:g}{'°' if (u or guesses[0]) == 'deg' else ' rad'}" for v, u in extra
        )
        parts.append(f"{listed} {'is' if len(extra) == 1 else 'are'} not a solution.")
    if missing:
        n = len(_unique(expected, tol))
        found = "none" if missing == n else f"only {n - missing}"
        parts.append(f"There are {n} solutions in (-180°, 180°]; you listed {found}.")
    return AnswerFeedback(False, " ".join(parts))


def _unique(angles: Sequence[float], tol: float) -> list[float]:
    """The angles without repeats modulo 2π."""
    out: list[float] = []
    for a in angles:
        if all(_angle_gap(a, b) > tol for b in out):
            out.append(a)
    return out
