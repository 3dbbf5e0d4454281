"""The generic lesson properties, run over every catalog lesson × every robot it offers.

The pairs come from :mod:`lessons.catalog` at collection time, so a lesson added to the
catalog is tested here with no edit to this file (the toy lesson below shows it).
"""

from __future__ import annotations

import sys
import types
from typing import Any

import numpy as np
import pytest
from lesson_checks import PROPERTIES, catalog_pairs, planar_target

from jacobian_tutor.lessons import catalog
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import (
    Arrow,
    Button,
    Choice,
    Lesson,
    Slider,
    TargetSpec,
    Toggle,
)
from jacobian_tutor.lessons.framework.inputs import as_transform

PAIRS = catalog_pairs()


def test_every_catalog_lesson_and_robot_is_covered() -> None:
    """The pairs are every catalog id with every robot its class offers."""
    assert [e.id for e in catalog.entries()] == catalog.lesson_ids()
    assert {i for i, _ in PAIRS} == set(catalog.lesson_ids())
    for e in catalog.entries():
        assert [r for i, r in PAIRS if i == e.id] == list(e.cls.robots)


@pytest.mark.parametrize("check", PROPERTIES, ids=lambda f: f.__name__)
@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_lesson_property(lesson_id: str, robot: str, check: Any) -> None:
    check(lesson_id, robot)


def test_lessons_refuse_a_target_far_outside_the_workspace() -> None:
    """Lessons with a planar target refuse one 50 m away (the view stays as it was)."""
    from lesson_checks import make, same

    for lesson_id, robot in PAIRS:
        lesson = make(lesson_id, robot)
        spec = lesson.target_spec()
        if spec is None:
            continue
        before = lesson.view()
        with pytest.raises(InputError):
            lesson.set_target(planar_target(50.0, 0.0))
        assert same(lesson.view(), before), lesson_id


# -- a toy lesson: one module plus one catalog entry -------------------------------------


class ToyLesson(Lesson):
    """A lesson as an author writes one: a slider, a toggle, a choice, a button, a target."""

    id = "toy"
    title = "Toy lesson"
    goal = "Only for the catalog test."
    text = "Drag the target; scale the arrow."
    robots = ("planar2", "planar3", "no-such-robot")

    def __init__(self, robot: str | None = None, **kwargs: Any) -> None:
        super().__init__(robot, **kwargs)
        self.scale, self.show, self.color = 1.0, True, "red"
        self.T_target = self.robot.fk(self.q)

    def controls(self):
        return (
            Slider("scale", "arrow scale", 0.1, 3.0, 0.1, self.scale),
            Toggle("show", "show the arrow", self.show),
            Choice("color", "colour", ("red", "blue"), self.color),
            Button("home", "target home"),
        )

    def setters(self):
        return {name: self.assign(name) for name in ("scale", "show", "color")}

    def actions(self):
        return {"home": self.home}

    def check_names(self):
        return ()

    def home(self) -> None:
        self.T_target = self.robot.fk(self.robot.neutral())

    def target_spec(self) -> TargetSpec:
        return TargetSpec(planar=True)

    def set_target(self, T_world_target: Any) -> None:
        self.T_target = as_transform("target", T_world_target, 2 * sum(self.robot.link_lengths))

    def target(self) -> np.ndarray:
        return self.T_target.copy()

    def overlays(self):
        tip = self.robot.task_point(self.q)
        if not self.show:
            return ()
        c = (0.9, 0.1, 0.1) if self.color == "red" else (0.1, 0.1, 0.9)
        return (Arrow("to_target", tip, self.scale * (self.T_target[:3, 3] - tip), c),)


class SloppyToy(ToyLesson):
    """Takes any target, unchecked: the generic properties must catch it."""

    id = "sloppy-toy"

    def set_target(self, T_world_target: Any) -> None:
        self.T_target = np.array(T_world_target, dtype=float).reshape(4, 4)


def _register(monkeypatch: pytest.MonkeyPatch, cls: type[Lesson]) -> None:
    """What an author does: a module defining LESSON, and one catalog entry."""
    module = types.ModuleType(f"toy_lessons_{cls.id.replace('-', '_')}")
    module.LESSON = cls  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, module.__name__, module)
    monkeypatch.setitem(catalog._MODULES, cls.id, module.__name__)


def test_a_toy_lesson_gets_every_property_from_one_catalog_entry(monkeypatch) -> None:
    """Registered in the catalog, the toy is offered by the app's registry with the robots
    that exist, and is covered by every generic property for each of them."""
    from jacobian_tutor.app.registry import Registry

    _register(monkeypatch, ToyLesson)
    pairs = [p for p in catalog_pairs() if p[0] == "toy"]
    assert pairs == [("toy", "planar2"), ("toy", "planar3")]
    assert Registry().get("toy").robots == ("planar2", "planar3")
    for lesson_id, robot in pairs:
        for check in PROPERTIES:
            check(lesson_id, robot)


def test_the_properties_catch_a_lesson_that_takes_bad_input(monkeypatch) -> None:
    _register(monkeypatch, SloppyToy)
    from lesson_checks import bad_input_changes_nothing

    with pytest.raises(AssertionError, match="accepted"):
        bad_input_changes_nothing("sloppy-toy", "planar2")


def test_a_broken_catalog_module_is_left_out_of_the_registry(monkeypatch) -> None:
    """A catalog entry whose module fails to import (or defines no LESSON) is logged and
    left out; the other lessons are still offered."""
    from jacobian_tutor.app.registry import Registry

    monkeypatch.setitem(catalog._MODULES, "ghost", "jacobian_tutor.lessons.topics.no_such_module")
    empty = types.ModuleType("toy_empty")
    monkeypatch.setitem(sys.modules, "toy_empty", empty)
    monkeypatch.setitem(catalog._MODULES, "empty", "toy_empty")
    registry = Registry()
    assert set(registry.broken) == {"ghost", "empty"}
    assert "ModuleNotFoundError" in registry.broken["ghost"]
    assert "defines no LESSON" in registry.broken["empty"]
    assert "ghost" not in registry.ids() and "jacobian-2dof" in registry.ids()
    with pytest.raises(ImportError):
        catalog.entries()


@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_every_prediction_is_held_as_a_prediction(lesson_id: str, robot: str) -> None:
    """Every lesson has a prediction; every check named ``predict…`` is a ``Prediction`` the
    lesson holds (so ``Lesson.press`` keeps the once-per-round rule for it), and each
    prediction is one of the lesson's checks."""
    from lesson_checks import make

    lesson = make(lesson_id, robot)
    held = {p.name for p in lesson.predictions()}
    names = {n for n, _ in lesson.check_names()}
    assert held, f"{lesson_id} has no predict-then-verify exercise"
    assert held <= names, held - names
    assert {n for n in names if n.startswith("predict")} <= held


def test_catalog_lessons_have_their_id_and_text() -> None:
    """Each catalog lesson is registered under its own id with a title, goal and text."""
    for lesson_id in catalog.lesson_ids():
        cls = catalog.lesson_class(lesson_id)
        assert cls.id == lesson_id and cls.title and cls.goal and len(cls.text) > 200
