"""Helpers shared by the headless lesson tests: frozen-clock lessons, NaN walks, deep equality."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from typing import Any

import numpy as np
from prediction_checks import GUARANTEES

from jacobian_tutor.lessons import catalog
from jacobian_tutor.lessons.framework.view import Button, Choice, Slider, TextField, Toggle, View
from jacobian_tutor.lessons.robots import spatial_extras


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


def readout(lesson: Any, name: str) -> Any:
    """The readout called ``name`` in the lesson's current view, or None if it shows none."""
    return next((r for r in lesson.view().readouts if r.name == name), None)


def choose_option(lesson: Any, attr: str, right: bool = True) -> str:
    """Commit the choice question ``attr`` with its right option (or another one) as shown;
    returns the option chosen."""
    q = getattr(type(lesson), attr)
    choice = q.choice_of(lesson)
    good = choice.options[choice.right]
    option = good if right else next(o for o in choice.options[1:] if o != good)
    lesson.set_control(q.field, option)
    lesson.press(q.button)
    return str(option)


def predict_near(lesson: Any) -> None:
    """velocity-control: commit "near the singularity" rightly (its rates, notes and the
    "bounded" verdict wait for it)."""
    choose_option(lesson, "near" if lesson.robot.nq == 2 else "near_pinv")


def answer(lesson: Any, name: str, value: Any) -> tuple[bool | None, str]:
    """Give prediction ``name`` the answer ``value`` (its field ``predict_<name>``) and press
    ``check_<name>``: its verdict (None: not judged) and its feedback."""
    key = f"predict_{name}"
    lesson.set_control(key, value)
    lesson.press(f"check_{name}")
    return lesson.passed.get(key), lesson.feedback[key]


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


# -- the generic lesson properties, for any catalog lesson and robot ----------------------
# tests/test_lesson_properties.py runs each of PROPERTIES over catalog_pairs(): every catalog
# id × every robot the lesson offers, picked up from lessons.catalog with no other edit.


def catalog_pairs() -> list[tuple[str, str]]:
    """``(lesson id, robot)`` for every catalog lesson and every robot it offers."""
    return [(e.id, robot) for e in catalog.entries() for robot in e.robots]


def planar_target(x: float, y: float) -> np.ndarray:
    T = np.eye(4)
    T[:2, 3] = x, y
    return T


def every_control_and_tick(lesson_id: str, robot: str) -> None:
    """The lesson opens with the robot, has its catalog text, takes every declared control
    and button (sliders at both ends, every option), ticks with every toggle on, resets;
    every view stays finite."""
    lesson = make(lesson_id, robot)
    assert lesson.id == lesson_id and lesson.title and lesson.goal and lesson.text.strip()
    offered = (*lesson.robots, *spatial_extras(lesson.robots, lesson.own_arm))  # --urdf arms
    assert robot in offered and lesson.robot.name == robot
    assert_finite(lesson.view())
    exercise_every_control(lesson)
    for _ in range(5):
        lesson.tick(0.05)
        assert_finite(lesson.view())
    for c in lesson.controls():
        if isinstance(c, Toggle):
            lesson.set_control(c.name, True)
    for _ in range(5):
        lesson.tick(0.05)
        assert_finite(lesson.view())
    lesson.reset()
    assert_finite(lesson.view())


def nan_walk(lesson_id: str, robot: str, steps: int = 40) -> None:
    """Seeded random valid inputs (controls, postures incl. the joint limits, targets,
    ticks) never put NaN or inf into a view."""
    lesson = make(lesson_id, robot)
    rng = np.random.default_rng(11)
    reach = sum(lesson.robot.link_lengths) if lesson.robot.planar else 0.8
    controls = [c for c in lesson.controls() if not isinstance(c, Button | TextField)]
    for step in range(steps):
        if controls:
            c = controls[int(rng.integers(len(controls)))]
            if isinstance(c, Slider):
                lesson.set_control(c.name, float(rng.uniform(c.min, c.max)))
            elif isinstance(c, Toggle):
                lesson.set_control(c.name, bool(rng.integers(2)))
            elif isinstance(c, Choice):
                lesson.set_control(c.name, c.options[int(rng.integers(len(c.options)))])
        if step % 7 == 0:
            bounds = [lesson.robot.lower, lesson.robot.upper]
            lesson.set_joints(bounds[step % 2] if step % 14 == 0 else rng.uniform(*bounds))
        spec = lesson.target_spec()
        if spec is not None and step % 5 == 0:
            T = np.array(lesson.target(), dtype=float)
            if lesson.robot.planar:  # the link lengths may have changed since
                reach = sum(lesson.robot.link_lengths)
            p = rng.uniform(-1.5 * reach, 1.5 * reach, 3) * ([1, 1, 0] if spec.planar else 1)
            # a valid target lies within 1.5 reaches of the base (a corner of the cube does not)
            T[:3, 3] = p * min(1.0, 1.5 * reach / max(float(np.linalg.norm(p)), 1e-12))
            lesson.set_target(T)
        lesson.tick(1 / 30)
        assert_finite(lesson.view())


def random_postures(lesson_id: str, robot: str) -> None:
    """Views at the joint limits and at random postures contain no NaN or inf."""
    lesson = make(lesson_id, robot)
    rng = np.random.default_rng(7)
    for q in [lesson.robot.lower, lesson.robot.upper] + [
        lesson.robot.random_configuration(rng) for _ in range(5)
    ]:
        lesson.set_joints(q)
        assert_finite(lesson.view())


def bad_input_changes_nothing(lesson_id: str, robot: str) -> None:
    """NaN, inf, strings, out-of-range values, unknown names and non-rigid targets raise
    InputError and leave the view exactly as it was; a bad ``tick`` (the app's call, never
    the student's) raises InputError or changes nothing."""
    from jacobian_tutor.lessons.errors import InputError

    lesson = make(lesson_id, robot)
    lesson.tick(0.05)
    before = lesson.view()
    nq = lesson.robot.nq
    attempts = bad_control_values(lesson)
    attempts += [
        ("set_control", ("no_such_control", 1.0)),
        ("set_control", (3, 1.0)),
        ("press", ("no_such_button",)),
        ("press", (None,)),
        ("set_joint", (0, float("nan"))),
        ("set_joint", (0, "1.0")),
        ("set_joint", (99, 0.0)),
        ("set_joint", (-1, 0.0)),
        ("set_joints", (np.full(nq, np.nan),)),
        ("set_joints", (np.zeros(nq + 1),)),
        ("set_joints", ("abc",)),
        ("set_target", (np.full((4, 4), np.nan),)),
        ("set_target", (np.eye(3),)),
        ("set_target", ("abc",)),
        ("set_target", (np.diag([2.0, 1.0, 1.0, 1.0]),)),  # not a rotation
        ("set_target", (np.diag([-1.0, -1.0, -1.0, 1.0]),)),  # a reflection
    ]
    for method, args in attempts:
        try:
            getattr(lesson, method)(*args)
        except InputError as exc:
            assert str(exc), (method, args)  # a message for the student
        else:
            raise AssertionError(f"{lesson_id}/{robot}: {method}{args!r} was accepted")
        assert same(lesson.view(), before), (method, args)
    for dt in (float("nan"), float("inf"), -1.0, "0.1"):
        try:
            lesson.tick(dt)  # type: ignore[arg-type]
        except InputError:
            pass
        assert same(lesson.view(), before), ("tick", dt)


def arms_carry_the_robot(lesson_id: str, robot: str) -> None:
    """The view's arms name a geometry the app can rebuild; the student's arm is the
    lesson's robot (same tip), also after every slider has moved."""
    from jacobian_tutor.lessons.robots import from_geometry

    lesson = make(lesson_id, robot)
    for step in range(2):
        if step:
            exercise_every_control(lesson)
        view = lesson.view()
        names = [a.name for a in view.arms]
        assert names.count("robot") == 1 and len(set(names)) == len(names), names
        for arm in view.arms:
            drawn = from_geometry(*arm.geometry)
            assert drawn.nq == len(arm.q)
        (mine,) = [a for a in view.arms if a.name == "robot"]
        assert mine.geometry == (lesson.robot.name, lesson.robot.link_lengths)
        tip = from_geometry(*mine.geometry).fk(mine.q)
        assert np.allclose(tip, lesson.robot.fk(lesson.q), atol=1e-9)


def revealed_predictions_grant_nothing(lesson_id: str, robot: str) -> None:
    """Once a prediction's round is revealed, its Check button grants nothing: the check
    fails with the prediction's "already shown" feedback whatever is typed or chosen (the
    rule is kept by ``Lesson.press`` for every ``Prediction`` a lesson holds)."""
    lesson = make(lesson_id, robot)
    for p in lesson.predictions():
        buttons = [c for c in lesson.controls() if isinstance(c, Button) and c.check == p.name]
        assert buttons, f"{lesson_id}: prediction {p.name!r} has no Check button"
        for c in lesson.controls():  # something readable-looking in every answer control
            if isinstance(c, TextField):
                lesson.set_control(c.name, "1")
            elif isinstance(c, Choice) and c.name.startswith("predict"):
                lesson.set_control(c.name, c.options[-1])
        p.reveal()
        for b in buttons:
            lesson.press(b.name)
            (check,) = [c for c in lesson.view().checks if c.name == p.name]
            assert not check.passed and check.last is False, (lesson_id, p.name)
            assert check.feedback == p.over(), (lesson_id, p.name, check.feedback)
        assert_finite(lesson.view())


def time_plots_fill_their_windows(lesson_id: str, robot: str, seconds: float = 15.0) -> None:
    """A student reads the text for a minute, then turns every toggle on (Play, Run, …) and
    watches for 15 s: every time plot's data then spans at least a third of the x window
    the app draws it in. The app gives plots that share an x label one window, so a plot
    over another clock (a replayed run, the lesson's simulated time, beside the live σ
    history's seconds since the lesson opened) needs its own label; a live history keeps
    only its last LIVE_SPAN seconds; and the window is never logarithmic."""
    from jacobian_tutor.app.plots import x_windows

    now = [0.0]
    lesson = catalog.create(lesson_id, robot, clock=lambda: now[0])
    now[0] = 60.0
    for c in lesson.controls():
        if isinstance(c, Toggle):
            lesson.set_control(c.name, True)
    for _ in range(round(seconds * 30)):
        now[0] += 1 / 30
        lesson.tick(1 / 30)
    plots = lesson.view().plots
    windows = x_windows(plots)
    for plot in plots:
        x = np.asarray(plot.x, dtype=float)
        if not plot.x_label.endswith("[s]") or x.size < 2 or np.ptp(x) == 0.0:
            continue
        lo, hi = windows[plot.x_label]
        assert np.ptp(x) >= (hi - lo) / 3, (plot.name, plot.x_label, x.min(), x.max(), lo, hi)


PROPERTIES = (
    every_control_and_tick,
    time_plots_fill_their_windows,
    nan_walk,
    random_postures,
    bad_input_changes_nothing,
    arms_carry_the_robot,
    revealed_predictions_grant_nothing,
    *GUARANTEES,
)
