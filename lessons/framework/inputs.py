"""Validation of what the browser sends: control values, joint angles, dragged poses.

Every value from the app is untrusted. These functions either return a clean value or raise
:class:`~lessons.errors.InputError` with a plain-language reason; they never change state,
so a lesson that validates first changes nothing on a bad value.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework.controls import Choice, Control, Slider, TextField, Toggle

TEXT_MAX_LENGTH = 1000
"""Longest text a :class:`TextField` accepts (longer input is rejected, not truncated)."""


def as_float(name: str, value: Any, lo: float, hi: float) -> float:
    """Validate a control value from the browser: a finite number in ``[lo, hi]``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise InputError(f"{name}: expected a number, got {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{name}: expected a finite number, got {value!r}")
    if not lo <= v <= hi:
        raise InputError(f"{name}: {v:g} is outside [{lo:g}, {hi:g}]")
    return v


_LAST_ROW_FLOATS = (0.0, 0.0, 0.0, 1.0)


def _near_row(a: Sequence[float], b: Sequence[float], atol: float) -> bool:
    """``np.allclose(a, b, atol=atol)`` for finite floats (rtol 1e-5), without numpy."""
    return all(abs(u - v) <= atol + 1e-5 * abs(v) for u, v in zip(a, b, strict=True))


def as_transform(name: str, value: Any, max_distance: float) -> NDArray[np.float64]:
    """Validate a pose from the browser (a dragged target): a finite (4, 4) rigid transform.

    The rotation must be orthonormal with det +1 (to 1e-6) and the last row ``0 0 0 1``; the
    origin within ``max_distance`` metres of the world origin.

    Returns:
        A new (4, 4) array with the rotation re-orthonormalised (``R = U Vᵀ`` of its SVD).

    Raises:
        InputError: Anything else.
    """
    try:
        T = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected a 4×4 matrix of numbers ({exc})") from exc
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise InputError(f"{name}: expected a finite 4×4 matrix, got shape {T.shape}")
    # The checks in plain floats (a drag per frame: numpy's per-call cost on 3×3 and 4-vectors
    # was most of this function); the same tolerances as np.allclose (rtol 1e-5).
    (a, b, c, x), (d, e, f, y), (g, h, i, z), last = T.tolist()
    columns = ((a, d, g), (b, e, h), (c, f, i))
    gram_ok = all(
        abs(sum(u * v for u, v in zip(cu, cv, strict=True)) - float(j == k))
        <= 1e-6 + 1e-5 * float(j == k)
        for j, cu in enumerate(columns)
        for k, cv in enumerate(columns)
    )
    if not _near_row(last, _LAST_ROW_FLOATS, 1e-8) or not gram_ok:
        raise InputError(f"{name}: not a rigid transform (orthonormal R, last row 0 0 0 1)")
    if a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) < 0:
        raise InputError(f"{name}: the rotation is a reflection (det R < 0)")
    if not math.sqrt(x * x + y * y + z * z) <= max_distance:
        raise InputError(f"{name}: more than {max_distance:g} m from the base")
    R = T[:3, :3]
    U, _, Vt = np.linalg.svd(R)
    T[:3, :3] = U @ Vt
    return T


def control_value(controls: Sequence[Control], name: Any, value: Any) -> float | bool | str:
    """Validate ``value`` for the declared control called ``name``; nothing is changed.

    A :class:`Slider` takes a finite number in ``[min, max]`` (see :func:`as_float`), a
    :class:`Toggle` a bool, a :class:`Choice` one of its options, a :class:`TextField` a str
    of at most :data:`TEXT_MAX_LENGTH` characters. A :class:`Button` takes no value (use
    :meth:`lessons.framework.base.Lesson.press`).

    Returns:
        The validated value (``float`` for sliders).

    Raises:
        InputError: ``name`` is not a declared control, or ``value`` does not fit it.
    """
    control = next((c for c in controls if isinstance(name, str) and c.name == name), None)
    if control is None:
        raise InputError(f"unknown control {name!r}")
    if isinstance(control, Slider):
        return as_float(control.label or name, value, control.min, control.max)
    if isinstance(control, Toggle):
        if not isinstance(value, bool | np.bool_):
            raise InputError(f"{control.label}: expected on/off, got {value!r}")
        return bool(value)
    if isinstance(control, Choice):
        if not isinstance(value, str) or value not in control.options:
            raise InputError(
                f"{control.label}: {value!r} is not one of: {', '.join(control.options)}"
            )
        return value
    if isinstance(control, TextField):
        if not isinstance(value, str):
            raise InputError(f"{control.label}: expected text, got {type(value).__name__}")
        if len(value) > TEXT_MAX_LENGTH:
            raise InputError(f"{control.label}: too long (over {TEXT_MAX_LENGTH} characters)")
        return value
    raise InputError(f"{name!r} is a button: press it instead of setting a value")
