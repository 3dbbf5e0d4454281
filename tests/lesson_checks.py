"""Helpers shared by the headless lesson tests: frozen-clock lessons, NaN walks, deep equality."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from typing import Any

import numpy as np

from lessons import catalog
from lessons.framework.view import Button, Choice, Slider, TextField, Toggle, View


def make(lesson_id: str, robot: str | None = None) -> Any:
    """A lesson with a frozen clock, so two views of the same state are equal."""
    return catalog.create(lesson_id, robot, clock=lambda: 0.0)


def arrays(obj: Any) -> Iterator[np.ndarray]:
    """Every numpy array (and float, as a 0-d array) inside a view, recursively."""
    if isinstance(obj, np.ndarray):
        yield obj
    elif isinstance(obj, float):
        yield np.array(obj)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from arrays(getattr(obj, f.name))
    elif isinstance(obj, list | tuple):
        for x in obj:
            yield from arrays(x)


def assert_finite(view: View) -> None:
    """No NaN/inf in any array of the view; readout values never NaN (κ may be ∞)."""
    for a in arrays(dataclasses.replace(view, readouts=())):
        assert a.dtype.kind not in "fc" or np.all(np.isfinite(a)), a
    assert all(not math.isnan(r.value) for r in view.readouts)


def same(a: Any, b: Any) -> bool:
    """Deep equality of two views (arrays compared exactly)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and np.array_equal(a, b)
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(
            same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a)
        )
    if isinstance(a, list | tuple):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


def exercise_every_control(lesson: Any) -> None:
    """Set every declared control to its extremes and options, press every button; the view
    stays finite after each input."""
    for c in lesson.controls():
        if isinstance(c, Slider):
            for v in (c.min, c.max, c.value):
                lesson.set_control(c.name, v)
        elif isinstance(c, Toggle):
            lesson.set_control(c.name, not c.value)
            lesson.set_control(c.name, c.value)
        elif isinstance(c, Choice):
            for option in c.options:
                lesson.set_control(c.name, option)
        elif isinstance(c, TextField):
            lesson.set_control(c.name, "3")
        assert_finite(lesson.view())
    for c in lesson.controls():
        if isinstance(c, Button):
            lesson.press(c.name)
            assert_finite(lesson.view())


BAD_VALUES = [float("nan"), float("inf"), -float("inf"), "abc", None, [1.0], {"a": 1}]


def bad_control_values(lesson: Any) -> list[tuple[str, tuple[Any, ...]]]:
    """``("set_control", (name, value))`` attempts that every declared control must refuse."""
    attempts: list[tuple[str, tuple[Any, ...]]] = []
    for c in lesson.controls():
        if isinstance(c, Slider):
            bad = [*BAD_VALUES, c.min - 1.0, c.max + 1.0, True]
        elif isinstance(c, Toggle):
            bad = [*BAD_VALUES, 1, "on"]
        elif isinstance(c, Choice):
            bad = [*BAD_VALUES, "no such option", 0]
        elif isinstance(c, TextField):
            bad = [None, 3.0, ["3"], "9" * 5000]
        else:
            bad = [True, 1.0]  # a button takes no value
        attempts += [("set_control", (c.name, v)) for v in bad]
    return attempts
