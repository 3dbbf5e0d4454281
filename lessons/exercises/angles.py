"""Checking a typed list of angles, e.g. ``"0, ±180°"`` or ``"0 and pi"``, modulo 360°.

Each angle is read by :mod:`lessons.expr` (never ``eval``); ``°``/``deg`` and ``rad`` mark
units, ``±`` stands for both signs, and ``θ2 = …`` prefixes are ignored.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from jacobian_tutor.lessons.expr import MAX_LENGTH, ExpressionError, parse


@dataclass(frozen=True)
class AnswerFeedback:
    """The verdict on a typed list of angles."""

    correct: bool
    message: str
    readable: bool = True  # False: not a list of angles (nothing to judge)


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
        return AnswerFeedback(False, f"The answer must be text. {usage}", readable=False)
    if len(text) > MAX_LENGTH:
        return AnswerFeedback(
            False, f"The answer is too long (over {MAX_LENGTH} characters).", readable=False
        )
    try:
        values = _read_angles(text)
    except ExpressionError as err:
        return AnswerFeedback(
            False, f"{str(err)[0].upper()}{str(err)[1:]}. {usage}", readable=False
        )
    if not values:
        return AnswerFeedback(False, f"Please enter at least one angle. {usage}", readable=False)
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
            return AnswerFeedback(True, f"Right: {listed} (angles count modulo 360°).")
        reports.append((extra, missing))
    extra, missing = reports[0]
    parts: list[str] = []  # the panel says "Not yet." (issue 23)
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
