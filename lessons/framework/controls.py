"""Controls a lesson declares (:meth:`lessons.framework.base.Lesson.controls`), plain data:
the app turns each into a GUI element and sends its values back through
:meth:`~lessons.framework.base.Lesson.set_control` and
:meth:`~lessons.framework.base.Lesson.press`.

House style: ``group=`` and ``hint=`` (and ``Button``'s ``check=``) are keywords; the classes
make them keyword-only, so a positional group is a ``TypeError``.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class _Declared:
    """What every control has: a ``name`` (the key of :meth:`Lesson.set_control` or
    :meth:`Lesson.press`), a ``label``, and, as keywords, a ``group`` (a folder in the GUI)
    and a ``hint`` (shown on hover)."""

    name: str
    label: str
    group: str = field(default="", kw_only=True)
    hint: str = field(default="", kw_only=True)


@dataclass(frozen=True)
class Slider(_Declared):
    """A number in ``[min, max]``; ``unit`` is shown next to it ("deg", "m", "1/s", …)."""

    min: float
    max: float
    step: float
    value: float
    unit: str = ""


@dataclass(frozen=True)
class Toggle(_Declared):
    """An on/off switch."""

    value: bool


@dataclass(frozen=True)
class Choice(_Declared):
    """One of several strings."""

    options: tuple[str, ...]
    value: str


@dataclass(frozen=True)
class Button(_Declared):
    """A push button: :meth:`Lesson.press` is called with its name.

    ``check`` (keyword): the exercise check this button submits (a name from
    :meth:`Lesson.check_names`); the app shows that check's verdict and explanation right
    below the button, inside its group. One such button per exercise: every field of the
    group reaches the lesson as it is typed, so the one button sees them all.
    """

    check: str = field(default="", kw_only=True)


@dataclass(frozen=True)
class LessonLink(Button):
    """A button that takes the student to another lesson, ``lesson`` (its id): the guided
    path's "Next lesson" step (:meth:`lessons.catalog.Registry.path`). The app switches the
    student's lesson as the picker does; :meth:`Lesson.press` is never called with it."""

    lesson: str = field(default="", kw_only=True)


@dataclass(frozen=True)
class TextField(_Declared):
    """A line of text the student types (an answer); its value arrives as a string."""

    value: str = ""
    placeholder: str = ""


Control = Slider | Toggle | Choice | Button | TextField


@dataclass(frozen=True)
class TargetSpec:
    """A draggable end-effector target. ``planar``: translation only, locked to z = 0;
    ``rotations``: a spatial gizmo also rotates; ``hint``: one line beside the joints saying
    what dragging does ("" for the app's default)."""

    planar: bool
    scale: float = 0.2
    rotations: bool = True
    hint: str = ""
