"""Every interactive lesson, by id, in syllabus order.

Each lesson module defines ``LESSON``, a :class:`lessons.framework.base.Lesson` subclass.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from lessons.errors import InputError
from lessons.framework import Lesson, LessonInfo

_MODULES: dict[str, str] = {
    "jacobian-2dof": "lessons.topics.jacobian_2dof",
    "singularity-lock": "lessons.topics.singularity_lock",
    "velocity-control": "lessons.topics.velocity_control",
    "nullspace": "lessons.topics.nullspace",
    "manipulability": "lessons.topics.manipulability",
    "task-space-control": "lessons.topics.task_space_control",
    "screw-axes": "lessons.topics.screw_axes",
}


def lesson_ids() -> list[str]:
    """Lesson ids in syllabus order."""
    return list(_MODULES)


def lesson_class(lesson_id: str) -> type[Lesson]:
    """The lesson class for ``lesson_id``; :class:`InputError` listing the ids otherwise."""
    if not isinstance(lesson_id, str) or lesson_id not in _MODULES:
        raise InputError(f"unknown lesson {lesson_id!r}; choose one of: {', '.join(_MODULES)}")
    cls: type[Lesson] = importlib.import_module(_MODULES[lesson_id]).LESSON
    return cls


def create(lesson_id: str, robot: str | None = None, **kwargs: Callable[[], float]) -> Lesson:
    """A new lesson instance (one per student) with ``robot`` or the lesson's default."""
    return lesson_class(lesson_id)(robot, **kwargs)


def infos() -> list[LessonInfo]:
    """Picker entries for every lesson."""
    out = []
    for lesson_id in _MODULES:
        cls = lesson_class(lesson_id)
        out.append(LessonInfo(cls.id, cls.title, cls.goal, cls.robots))
    return out
