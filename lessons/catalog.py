"""Every interactive lesson, by id, in syllabus order: the one registry.

Adding a lesson is one module defining ``LESSON`` (a
:class:`lessons.framework.base.Lesson` subclass) plus one line in ``_MODULES`` below; the
app's picker and the generic lesson tests (``tests/test_lesson_properties.py``: bad input
changes nothing, no NaN on a random walk, every control exercised, for every robot the
lesson offers) then pick it up with no other edit.

:func:`entries` is the catalog as :class:`Entry` values; :class:`Registry` is what a
server offers: the catalog minus lessons that fail to import (logged and left out, the
server starts anyway), plus lesson modules named on the command line
(``--lesson-module``) or classes given by a test.
"""

from __future__ import annotations

import importlib
import logging
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import Lesson
from jacobian_tutor.lessons.framework.controls import LessonLink
from jacobian_tutor.lessons.robots import available, spatial_extras

log = logging.getLogger(__name__)

# The order is the guided path: each lesson's prerequisites come before it, and its "Next
# lesson" step leads to the one below it (Registry.path).
_MODULES: dict[str, str] = {
    "jacobian-2dof": "jacobian_tutor.lessons.topics.jacobian_2dof",
    "singularity-lock": "jacobian_tutor.lessons.topics.singularity_lock",
    "manipulability": "jacobian_tutor.lessons.topics.manipulability",
    "screw-axes": "jacobian_tutor.lessons.topics.screw_axes",
    "velocity-control": "jacobian_tutor.lessons.topics.velocity_control",
    "nullspace": "jacobian_tutor.lessons.topics.nullspace",
    "minimum-norm": "jacobian_tutor.lessons.topics.minimum_norm",
    "joint-velocity-limits": "jacobian_tutor.lessons.topics.joint_velocity_limits",
    "singularity-aware-path": "jacobian_tutor.lessons.topics.singularity_aware_path",
    "error-amplification": "jacobian_tutor.lessons.topics.error_amplification",
    "statics": "jacobian_tutor.lessons.topics.statics",
    "manipulability-measures": "jacobian_tutor.lessons.topics.manipulability_measures",
    "task-space-control": "jacobian_tutor.lessons.topics.task_space_control",
    "trajectory-tracking": "jacobian_tutor.lessons.topics.trajectory_tracking",
    "analytic-vs-geometric": "jacobian_tutor.lessons.topics.analytic_vs_geometric",
}


@dataclass(frozen=True)
class Entry:
    """One lesson: its id, title, goal, the robots it offers (first: the default), class."""

    id: str
    title: str
    goal: str
    robots: tuple[str, ...]
    cls: type[Lesson]

    @property
    def label(self) -> str:
        """The picker's text for this lesson."""
        return f"{self.id} — {self.title}" if self.title else self.id

    @classmethod
    def of(cls, lesson: type[Lesson]) -> Entry:
        """The entry of a lesson class (its robots limited to those :func:`available`).

        Raises:
            ValueError: The class has no id or offers no known robot.
        """
        robots = tuple(r for r in lesson.robots if r in available())
        robots += spatial_extras(robots, lesson.own_arm)  # the instructor's own arm (--urdf)
        if not lesson.id or not robots:
            raise ValueError(f"lesson class {lesson.__name__} has no id or no known robot")
        return cls(lesson.id, lesson.title, lesson.goal, robots, lesson)


@dataclass(frozen=True)
class PathStep:
    """Where a lesson sits on the guided path: step ``step`` of ``total``, the lessons to do
    first, the next one, the page's note and the "Next lesson" control."""

    step: int
    total: int
    prerequisites: tuple[Entry, ...]
    next: Entry | None

    @property
    def note(self) -> str:
        """One markdown line for the lesson's header."""
        first = ", ".join(f"**{e.title}** (`{e.id}`)" for e in self.prerequisites)
        before = f"Builds on: {first}." if first else "Start here: it needs nothing before it."
        return f"_Guided path, lesson {self.step} of {self.total}._ {before}"

    def controls(self) -> tuple[LessonLink, ...]:
        """The "Next lesson" button (none after the last lesson)."""
        if self.next is None:
            return ()
        label = f"Next lesson: {self.next.title} →"
        hint = f"Go on to {self.next.id} (your progress here is kept)"
        return (LessonLink("next_lesson", label, lesson=self.next.id, group="Next", hint=hint),)


def lesson_ids() -> list[str]:
    """Lesson ids in syllabus order."""
    return list(_MODULES)


def lesson_class(lesson_id: str) -> type[Lesson]:
    """The lesson class for ``lesson_id``; :class:`InputError` listing the ids otherwise.

    Raises:
        ImportError: The module does not define ``LESSON`` as a lesson class with that id
            (or fails to import).
    """
    if not isinstance(lesson_id, str) or lesson_id not in _MODULES:
        raise InputError(f"unknown lesson {lesson_id!r}; choose one of: {', '.join(_MODULES)}")
    module = _MODULES[lesson_id]
    cls = getattr(importlib.import_module(module), "LESSON", None)
    if not (isinstance(cls, type) and issubclass(cls, Lesson)) or cls.id != lesson_id:
        raise ImportError(f"module {module!r} defines no LESSON with id {lesson_id!r}")
    return cls


def entries() -> list[Entry]:
    """Every catalog lesson as an :class:`Entry`, in order (an import error propagates)."""
    return [Entry.of(lesson_class(lesson_id)) for lesson_id in _MODULES]


def create(lesson_id: str, robot: str | None = None, **kwargs: Callable[[], float]) -> Lesson:
    """A new lesson instance (one per student) with ``robot`` or the lesson's default."""
    return lesson_class(lesson_id)(robot, **kwargs)


class Registry:
    """The lessons a server offers, by id, in syllabus order (catalog first, then extras).

    Args:
        extra_modules: Importable module names, each defining ``LESSON`` (a lesson class)
            or ``LESSONS`` (a sequence of them); an ImportError propagates (a bad command
            line).
        extra_classes: Lesson classes to offer as well (tests, embedding).

    Attributes:
        entries: Offered lessons by id.
        broken: Lessons left out, by id (or class name), with the reason.
    """

    def __init__(
        self, extra_modules: Iterable[str] = (), extra_classes: Iterable[type[Lesson]] = ()
    ) -> None:
        self.entries: dict[str, Entry] = {}
        self.broken: dict[str, str] = {}
        for lesson_id in lesson_ids():
            try:
                cls = lesson_class(lesson_id)
            except Exception as exc:  # noqa: BLE001 -- lesson code: a broken module is skipped
                log.exception("lesson %r failed to import; leaving it out of the picker", lesson_id)
                self.broken[lesson_id] = f"{type(exc).__name__}: {exc}"
                continue
            self._add(cls)
        for module in extra_modules:
            self._add_module(module)
        for cls in extra_classes:
            self._add(cls)

    def _add_module(self, name: str) -> None:
        module = importlib.import_module(name)
        classes = getattr(module, "LESSONS", None) or [getattr(module, "LESSON", None)]
        for cls in classes:
            if not (isinstance(cls, type) and issubclass(cls, Lesson)):
                raise ImportError(f"module {name!r} defines no LESSON (a Lesson subclass)")
            self._add(cls)

    def _add(self, cls: type[Lesson]) -> None:
        try:
            entry = Entry.of(cls)
        except ValueError as exc:
            log.error("%s; skipped", exc)
            self.broken[cls.id or cls.__name__] = "no id or no known robot"
            return
        self.entries[entry.id] = entry

    def ids(self) -> list[str]:
        """Lesson ids offered, in order."""
        return list(self.entries)

    def get(self, lesson_id: str) -> Entry:
        """The entry for ``lesson_id``; :class:`InputError` naming the valid ids otherwise."""
        if not isinstance(lesson_id, str) or lesson_id not in self.entries:
            raise InputError(
                f"unknown lesson {lesson_id!r}; choose one of: {', '.join(self.entries)}"
            )
        return self.entries[lesson_id]

    def path(self, lesson_id: str) -> PathStep:
        """The guided path at ``lesson_id``: its place in the order offered, its prerequisites
        (declared by the lesson; by default the lesson before it) and the next lesson.

        Raises:
            InputError: ``lesson_id`` is not offered.
        """
        self.get(lesson_id)
        ids = self.ids()
        i = ids.index(lesson_id)
        declared = self.entries[lesson_id].cls.prerequisites
        before = tuple(ids[i - 1 : i]) if declared is None else declared
        prerequisites = tuple(self.entries[p] for p in before if p in self.entries)
        after = self.entries[ids[i + 1]] if i + 1 < len(ids) else None
        return PathStep(i + 1, len(ids), prerequisites, after)

    def offering(self, robot: str) -> list[str]:
        """Ids of the lessons that offer ``robot``, in order."""
        return [e.id for e in self.entries.values() if robot in e.robots]

    def robots(self) -> list[str]:
        """Every robot some lesson offers, in the order the lessons first name them."""
        return list(dict.fromkeys(r for e in self.entries.values() for r in e.robots))

    def start_lesson(self, lesson_id: str | None, robot: str | None) -> str:
        """The lesson to start in: ``lesson_id``, else the first that offers ``robot``, else
        the first lesson.

        Raises:
            InputError: ``lesson_id`` is unknown, or no lesson offers ``robot``.
        """
        if lesson_id is not None:
            self.get(lesson_id)
            return lesson_id
        if robot is None:
            return self.ids()[0]
        offering = self.offering(robot)
        if not offering:
            raise InputError(
                f"no lesson offers robot {robot!r}; robots offered: {', '.join(self.robots())}"
            )
        return offering[0]

    def check_robot(self, lesson_id: str, robot: str | None) -> str:
        """The robot to use for ``lesson_id`` (its default when ``robot`` is None).

        Raises:
            InputError: The lesson does not offer ``robot``.
        """
        entry = self.get(lesson_id)
        if robot is None:
            return entry.robots[0]
        if robot not in entry.robots:
            others = ", ".join(self.offering(robot)) or "none"
            raise InputError(
                f"lesson {lesson_id!r} offers robots {', '.join(entry.robots)}, not {robot!r}"
                f" (lessons offering {robot!r}: {others})"
            )
        return robot

    def create(self, lesson_id: str, robot: str | None = None) -> Lesson:
        """A new lesson instance (one per student)."""
        return self.get(lesson_id).cls(self.check_robot(lesson_id, robot))
