"""Every interactive lesson, by id, in syllabus order.

Each lesson module defines ``LESSON``, a :class:`lessons.base.Lesson` subclass.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from lessons.base import Lesson, LessonInfo
from lessons.errors import InputError

_MODULES: dict[str, str] = {
    "jacobian-2dof": "lessons.jacobian_2dof",
    "singularity-lock": "lessons.singularity_lock",
    "velocity-control": "lessons.velocity_control",
    "nullspace": "lessons.nullspace",
    "manipulability": "lessons.manipulability",
    "task-space-control": "lessons.task_space_control",
    "screw-axes": "lessons.screw_axes",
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
