r"""Checking a typed prediction — a few numbers or a direction — and diagnosing the usual
mistake.

A prediction is typed before the tutor shows the answer. Each item is read by
:mod:`lessons.expr` (never ``eval``), so ``0.5, -sqrt(3)/2``, ``(0.5; -0.866)`` and
``[1 2 3]`` are all fine. A wrong answer is compared with the values the usual mistakes
give (:class:`Mistake`), and the first one it matches names the mistake.

- :func:`check_numbers` — numbers, within an absolute plus relative tolerance.
- :func:`check_direction` — a direction: any nonzero multiple, either sign, counts.
- :func:`check_null_vector` — a nonzero x with :math:`Jx = 0`; when wrong, says what
  :math:`Jx` is.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.expr import ExpressionError, numbers_text, parse
from jacobian_tutor.lessons.types import Array

Status = Literal["correct", "wrong", "invalid"]
_ITEM_SPLIT = re.compile(r"[,;]")
_BRACKETS = "()[]{}"


@dataclass(frozen=True)
class Mistake:
    """A usual mistake: the ``value`` it gives and the ``message`` that explains it;
    ``atol`` replaces the answer's absolute tolerance for this mistake (e.g. for a 0)."""

    value: ArrayLike
    message: str
    atol: float | None = None


@dataclass(frozen=True)
class Verdict:
    """The verdict on one answer, the one type from a judge to the panel: ``status``
    (``"invalid"``: unreadable, or not counted), the ``message`` the student reads,
    ``given`` (the answer as read, None if unreadable), ``details`` (one line per part
    of a several-part answer, e.g. each entry of a typed Jacobian) and ``mistakes`` (the
    usual mistakes the judge knew for this round, whatever the answer: what tells a round's
    mistakes apart from its right answer, ``tests/prediction_checks.py``)."""

    status: Status
    message: str
    given: Array | None = None
    details: tuple[str, ...] = ()
    mistakes: tuple[Mistake, ...] = field(default=(), compare=False, repr=False)

    @property
    def correct(self) -> bool:
        """Whether the prediction is right."""
        return self.status == "correct"


OFF_BY = "Off by up to"  # check_values' verdict when no listed mistake matches


def vector_text(v: ArrayLike, digits: int = 3) -> str:
    """``(0.5, -0.866)``: a vector for a person, no ``-0``."""
    x = np.atleast_1d(np.asarray(v, dtype=float))
    x = np.where(np.abs(x) < 1e-9 * max(1.0, float(np.max(np.abs(x)))), 0.0, x)
    return "(" + ", ".join(f"{float(a) + 0.0:.{digits}g}" for a in x) + ")"


def half_unit(v: ArrayLike, digits: int = 3) -> Array:
    """Half a unit in the last digit each value of ``v`` shows with ``digits`` significant
    digits (as :func:`vector_text` shows it): how far the number on screen may be from the
    one behind it (0 for a 0).

    Example: ``half_unit([14.142, 0.0123])`` is ``(0.05, 0.00005)``.
    """
    x = np.abs(np.atleast_1d(np.asarray(v, dtype=float)))
    with np.errstate(divide="ignore"):
        exponent = np.floor(np.log10(np.where(x > 0, x, 1.0)))
    return np.where(x > 0, 0.5 * 10.0 ** (exponent - (digits - 1)), 0.0)


def read_numbers(text: str, n: int) -> Array:
    """Read ``n`` numbers from typed text, e.g. ``"0.5, -sqrt(3)/2"`` or ``"[1 2 3]"``.

    Items are separated by commas or semicolons (or, if there is neither and ``n > 1``, by
    spaces); each is a number or an expression without variables (``pi``, ``sqrt``, ``sin``
    … allowed).

    Returns:
        The numbers, shape ``(n,)``.

    Raises:
        InputError: With a plain-language reason.
    """
    body = numbers_text(text)
    while body and body[0] in _BRACKETS and body[-1] in _BRACKETS:
        body = body[1:-1].strip()
    if _ITEM_SPLIT.search(body):
        items = _ITEM_SPLIT.split(body)
    else:  # one expression, or numbers separated by spaces
        items = [body] if n == 1 else body.split()
    items = [i.strip() for i in items]
    if not any(items):
        raise InputError(f"type {n} number{'s' * (n > 1)}")
    if "" in items:
        raise InputError("an item between two commas is empty")
    if len(items) != n:
        raise InputError(f"expected {n} numbers, got {len(items)}")
    values = []
    for item in items:
        try:
            value = float(parse(item, variables={}).evaluate({}))
        except ExpressionError as err:
            raise InputError(f"could not read '{item}': {err}") from None
        if not math.isfinite(value):
            raise InputError(f"'{item}' is not a finite number")
        values.append(value)
    return np.array(values)


def _read(text: str, n: int) -> tuple[Array | None, Verdict | None]:
    try:
        return read_numbers(text, n), None
    except InputError as err:
        reason = str(err)
        return None, Verdict("invalid", f"Could not read your answer: {reason}.")


def check_numbers(
    text: str,
    expected: ArrayLike,
    *,
    atol: float,
    rtol: float = 0.0,
    mistakes: Sequence[Mistake] = (),
) -> Verdict:
    r"""Check typed numbers against ``expected``: right if every
    :math:`|g_i - e_i| \le atol + rtol\,|e_i|`.

    Args:
        text: The typed answer (untrusted).
        expected: The right values, shape ``(n,)``.
        atol: Absolute tolerance (the answer's unit).
        rtol: Relative tolerance, of each expected value.
        mistakes: Usual mistakes; a wrong answer within the same tolerance of one of them
            gets its message (a mistake that gives the right value is never reported).

    Returns:
        The :class:`Verdict`.
    """
    e = np.atleast_1d(np.asarray(expected, dtype=float))  # (n,)
    g, bad = _read(text, e.size)
    if g is None:
        assert bad is not None
        return replace(bad, mistakes=tuple(mistakes))
    return check_values(g, e, atol=atol, rtol=rtol, mistakes=mistakes)


def check_values(
    given: ArrayLike,
    expected: ArrayLike,
    *,
    atol: float,
    rtol: float = 0.0,
    mistakes: Sequence[Mistake] = (),
) -> Verdict:
    r"""Check numbers already read (a grader's: a function's return value) against
    ``expected`` as :func:`check_numbers` checks typed ones, with the same mistakes rule.

    Args:
        given: The numbers, the shape of ``expected``.
        expected: The right values.
        atol: Absolute tolerance.
        rtol: Relative tolerance, of each expected value.
        mistakes: Usual mistakes (values of the same shape as ``expected``).

    Returns:
        The :class:`Verdict`.
    """
    g = np.atleast_1d(np.asarray(given, dtype=float))
    e = np.atleast_1d(np.asarray(expected, dtype=float))
    known = tuple(mistakes)
    if g.shape != e.shape:
        return Verdict("invalid", f"Expected {e.size} numbers, got {g.size}.", g, mistakes=known)

    def near(a: Array, b: Array) -> bool:
        return bool(np.all(np.abs(a - b) <= atol + rtol * np.abs(b)))

    if near(g, e):
        return Verdict("correct", "", g, mistakes=known)  # the caller says what it shows
    for m in known:
        w = np.atleast_1d(np.asarray(m.value, dtype=float))
        if w.shape == e.shape and np.all(np.isfinite(w)) and not near(w, e) and near(g, w):
            return Verdict("wrong", m.message, g, mistakes=known)
    gap = float(np.max(np.abs(g - e)))
    return Verdict("wrong", f"{OFF_BY} {gap:.3g}.", g, mistakes=known)


def told_apart(
    expected: ArrayLike, mistakes: Sequence[Mistake], *, atol: float, rtol: float = 0.0
) -> bool:
    r"""Whether no usual mistake gives ``expected`` within :func:`check_values`' tolerance,
    :math:`|w_i - e_i| \le atol + rtol\,|e_i|`: a round generator draws again when one does
    (then typing that mistake would pass, and the right answer would be told it).

    Example: ``told_apart(0.5, [Mistake(0.5, "Kp·Δt")], atol=0.01)`` is False.
    """
    e = np.atleast_1d(np.asarray(expected, dtype=float))
    for m in mistakes:
        w = np.atleast_1d(np.asarray(m.value, dtype=float))
        if w.shape == e.shape and np.all(np.abs(w - e) <= atol + rtol * np.abs(e)):
            return False
    return True


def _angle_deg(a: Array, b: Array) -> float:
    """The angle between two lines (directions of either sign), degrees in [0, 90]."""
    c = abs(float(a @ b)) / (float(np.linalg.norm(a)) * float(np.linalg.norm(b)))
    return math.degrees(math.acos(min(1.0, c)))


def check_direction(
    text: str,
    expected: ArrayLike,
    *,
    tol_deg: float,
    mistakes: Sequence[Mistake] = (),
) -> Verdict:
    """Check a typed direction: any nonzero multiple of ``expected``, of either sign, within
    ``tol_deg`` degrees, is right.

    Args:
        text: The typed answer (untrusted), ``n`` numbers.
        expected: A nonzero vector along the right direction, shape ``(n,)``.
        tol_deg: Angular tolerance, degrees.
        mistakes: Directions the usual mistakes give, checked with the same tolerance.

    Returns:
        The :class:`Verdict`.
    """
    e = np.atleast_1d(np.asarray(expected, dtype=float))
    if float(np.linalg.norm(e)) == 0.0:
        raise ValueError("expected direction must be nonzero")
    known = tuple(mistakes)
    g, bad = _read(text, e.size)
    if g is None:
        assert bad is not None
        return replace(bad, mistakes=known)
    if float(np.linalg.norm(g)) < 1e-12:
        zero = "The zero vector has no direction: type a nonzero vector."
        return Verdict("invalid", zero, g, mistakes=known)
    angle = _angle_deg(g, e)
    if angle <= tol_deg:
        right = f"Right: within {angle:.1f}° of the right direction."
        if angle < 0.05:  # "Within 0.0°" reads as a rounding slip
            right = "Right: the right direction (within 0.1°)."
        return Verdict("correct", right, g, mistakes=known)
    for m in known:
        w = np.atleast_1d(np.asarray(m.value, dtype=float))
        ok = w.shape == e.shape and float(np.linalg.norm(w)) > 0
        if ok and _angle_deg(w, e) > tol_deg and _angle_deg(g, w) <= tol_deg:
            return Verdict("wrong", m.message, g, mistakes=known)
    return Verdict("wrong", f"That direction is {angle:.0f}° off.", g, mistakes=known)


def check_null_vector(
    text: str, J: ArrayLike, *, rtol: float = 0.02, mistakes: Sequence[Mistake] = ()
) -> Verdict:
    r"""Check a typed null-space vector of ``J`` (m, n): right if x ≠ 0 and
    :math:`\|Jx\| \le rtol\,\|J\|_2\,\|x\|` (scale-free: any nonzero multiple counts).

    A wrong answer is told :math:`J x`, so the student sees what their vector does.

    Args:
        text: The typed answer (untrusted), n numbers.
        J: The matrix, shape (m, n).
        rtol: Relative tolerance.
        mistakes: Usual wrong vectors (matched as directions within 2°).

    Returns:
        The :class:`Verdict`.
    """
    J = np.asarray(J, dtype=float)  # (m, n)
    known = tuple(mistakes)
    g, bad = _read(text, J.shape[1])
    if g is None:
        assert bad is not None
        return replace(bad, mistakes=known)
    size = float(np.linalg.norm(g))
    if size < 1e-12:
        zero = "J·0 = 0, but the zero vector moves no joint: type a nonzero vector."
        return Verdict("invalid", zero, g, mistakes=known)
    Jx = J @ g  # (m,)
    if float(np.linalg.norm(Jx)) <= rtol * float(np.linalg.norm(J, 2)) * size:
        return Verdict("correct", f"J·{vector_text(g)} = {vector_text(Jx)} ≈ 0.", g, mistakes=known)
    said = f"J·{vector_text(g)} = {vector_text(Jx)}, not 0"
    for m in known:
        w = np.atleast_1d(np.asarray(m.value, dtype=float))
        if w.shape == g.shape and float(np.linalg.norm(w)) > 0 and _angle_deg(g, w) <= 2.0:
            return Verdict("wrong", f"{said}. {m.message}", g, mistakes=known)
    return Verdict("wrong", f"{said}: the tip would move.", g, mistakes=known)
