"""The generic lesson properties, run over every catalog lesson × every robot it offers.

The pairs come from :mod:`lessons.catalog` at collection time, so a lesson added to the
catalog is tested here with no edit to this file (the toy lesson below shows it).
"""

from __future__ import annotations

import pathlib
import re
import sys
import types
from typing import Any

import numpy as np
import pytest
from lesson_checks import PROPERTIES, catalog_pairs, planar_target

from jacobian_tutor.lessons import catalog
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import HIDDEN, Lesson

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


# -- the minimal lesson of lessons/README.md: one module plus one catalog entry ----------

LESSONS_README = pathlib.Path(__file__).resolve().parents[1] / "lessons" / "README.md"


def readme_lesson() -> types.ModuleType:
    """The module "Writing a lesson" in lessons/README.md shows, as written (our own
    documentation, run as the module an author would save)."""
    text = LESSONS_README.read_text()
    section = text[text.index("## Writing a lesson") :]
    code = re.findall(r"```python\n(.*?)```", section, flags=re.S)[0]
    module = types.ModuleType("readme_lesson")
    exec(compile(code, str(LESSONS_README), "exec"), module.__dict__)  # noqa: S102
    return module


def _register(monkeypatch: pytest.MonkeyPatch, cls: type[Lesson]) -> None:
    """What an author does: a module defining LESSON, and one catalog entry."""
    module = types.ModuleType(f"toy_lessons_{cls.id.replace('-', '_')}")
    module.LESSON = cls  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, module.__name__, module)
    monkeypatch.setitem(catalog._MODULES, cls.id, module.__name__)


def test_the_readme_lesson_gets_every_property_from_one_catalog_entry(monkeypatch) -> None:
    """Registered in the catalog, the lesson of lessons/README.md is offered by the app's
    registry with its robots and passes every generic property for each of them; a right
    prediction passes its check once, and its answer is hidden until then."""
    from jacobian_tutor.lessons.catalog import Registry

    cls = readme_lesson().LESSON
    _register(monkeypatch, cls)
    pairs = [p for p in catalog_pairs() if p[0] == cls.id]
    assert pairs == [(cls.id, "planar2"), (cls.id, "planar3")]
    assert Registry().get(cls.id).robots == ("planar2", "planar3")
    for lesson_id, robot in pairs:
        for check in PROPERTIES:
            check(lesson_id, robot)
    lesson = catalog.create(cls.id)
    assert lesson.view().readouts[-1].text == HIDDEN and not lesson.view().overlays[1:]
    lesson.set_control("predict_v", ", ".join(f"{x:.5f}" for x in lesson.velocity()))
    lesson.press("check_v")
    (check,) = lesson.view().checks
    assert check.passed and lesson.view().readouts[-1].text != HIDDEN
    assert [o.name for o in lesson.view().overlays][-1] == "v"


def test_the_properties_catch_a_lesson_that_takes_bad_input(monkeypatch) -> None:
    """A lesson that takes any target, unchecked, fails the generic bad-input property."""
    base = readme_lesson().LESSON

    class Sloppy(base):  # type: ignore[misc, valid-type]
        id = "sloppy-toy"

        def set_target(self, T_world_target: Any) -> None:
            self.set_joints(np.zeros(self.robot.nq) + float(np.asarray(T_world_target).flat[3]))

    _register(monkeypatch, Sloppy)
    from lesson_checks import bad_input_changes_nothing

    with pytest.raises(AssertionError, match="accepted"):
        bad_input_changes_nothing("sloppy-toy", "planar2")


def test_a_broken_catalog_module_is_left_out_of_the_registry(monkeypatch) -> None:
    """A catalog entry whose module fails to import (or defines no LESSON) is logged and
    left out; the other lessons are still offered."""
    from jacobian_tutor.lessons.catalog import Registry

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


@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_a_view_without_readouts_draws_what_the_full_view_draws(lesson_id: str, robot: str) -> None:
    """``view(readouts=False)`` (a frame whose panel texts are not due; the framework's
    panel then builds its ellipsoid only) has exactly the arms, overlays, messages, checks
    and target of the full view, and no readouts or plots — before and after ticking."""
    from lesson_checks import make, same

    lesson = make(lesson_id, robot)
    for _ in range(3):
        full, partial = lesson.view(), lesson.view(readouts=False)
        assert partial.readouts == () and partial.plots == ()
        for part in ("arms", "overlays", "messages", "checks", "target"):
            assert same(getattr(full, part), getattr(partial, part)), part
        lesson.tick(0.05)
