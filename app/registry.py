"""The lessons this server offers: the catalog, minus lessons that fail to import, plus
lesson modules named on the command line (``--lesson-module``).

A lesson module that fails to import is logged and left out of the picker; the server
starts anyway.
"""

from __future__ import annotations

import importlib
import logging
from collections.abc import Iterable
from dataclasses import dataclass

from lessons import catalog
from lessons.errors import InputError
from lessons.framework import Lesson
from lessons.robots import available

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Entry:
    """One lesson in the picker."""

    id: str
    title: str
    goal: str
    robots: tuple[str, ...]
    cls: type[Lesson]

    @property
    def label(self) -> str:
        """The picker's text for this lesson."""
        return f"{self.id} — {self.title}" if self.title else self.id


class Registry:
    """Lessons by id, in syllabus order (catalog first, then extra modules).

    Args:
        extra_modules: Importable module names, each defining ``LESSON`` (a lesson class)
            or ``LESSONS`` (a sequence of them).
        extra_classes: Lesson classes to offer as well (tests, embedding).
    """

    def __init__(
        self, extra_modules: Iterable[str] = (), extra_classes: Iterable[type[Lesson]] = ()
    ) -> None:
        self.entries: dict[str, Entry] = {}
        self.broken: dict[str, str] = {}
        for lesson_id in catalog.lesson_ids():
            self._add_catalog(lesson_id)
        for module in extra_modules:
            self._add_module(module)
        for cls in extra_classes:
            self._add(cls)

    def _add_catalog(self, lesson_id: str) -> None:
        try:
            cls = catalog.lesson_class(lesson_id)
        except Exception as exc:  # noqa: BLE001 -- lesson code: a broken module is skipped
            log.exception("lesson %r failed to import; leaving it out of the picker", lesson_id)
            self.broken[lesson_id] = f"{type(exc).__name__}: {exc}"
            return
        self._add(cls)

    def _add_module(self, name: str) -> None:
        """Import an extra lesson module; ImportError propagates (a bad command line)."""
        module = importlib.import_module(name)
        classes = getattr(module, "LESSONS", None) or [getattr(module, "LESSON", None)]
        for cls in classes:
            if not (isinstance(cls, type) and issubclass(cls, Lesson)):
                raise ImportError(f"module {name!r} defines no LESSON (a Lesson subclass)")
            self._add(cls)

    def _add(self, cls: type[Lesson]) -> None:
        robots = tuple(r for r in cls.robots if r in available())
        if not cls.id or not robots:
            log.error("lesson class %s has no id or no known robot; skipped", cls.__name__)
            self.broken[cls.id or cls.__name__] = "no id or no known robot"
            return
        self.entries[cls.id] = Entry(cls.id, cls.title, cls.goal, robots, cls)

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
