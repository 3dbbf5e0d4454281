"""Controls a lesson declares (:meth:`lessons.framework.base.Lesson.controls`), plain data:
the app turns each into a GUI element and sends its values back through
:meth:`~lessons.framework.base.Lesson.set_control` and
:meth:`~lessons.framework.base.Lesson.press`.

House style: ``group=`` and ``hint=`` (and ``Button``'s ``check=``, a value control's
``store=``) are keywords; the classes make them keyword-only, so a positional group is a
``TypeError``.

A value control (slider, toggle, choice, text field) whose value is only kept declares the
attribute it is kept in: ``Slider("noise", "noise ε", …, store="noise_percent")``. The base
:meth:`~lessons.framework.base.Lesson.setters` then stores each validated value in
``lesson.noise_percent`` (``Lesson.assign``); the lesson writes a setter of its own only for a
control that does more (a control with ``store=`` has none). ``store`` is a string, the
name of an attribute the lesson sets in ``__init__`` (a missing one is an ``AttributeError``
when the setters are built).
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
class _Value(_Declared):
    """What every value control adds: ``store`` (keyword), the lesson attribute its
    validated value is kept in ("": the lesson's own setter handles it)."""

    store: str = field(default="", kw_only=True)


@dataclass(frozen=True)
class Slider(_Value):
    """A number in ``[min, max]``; ``unit`` is shown next to it ("deg", "m", "1/s", …)."""

    min: float
    max: float
    step: float
    value: float
    unit: str = ""


@dataclass(frozen=True)
class Toggle(_Value):
    """An on/off switch."""

    value: bool


@dataclass(frozen=True)
class Choice(_Value):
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
class TextField(_Value):
    """A line of text the student types (an answer); its value arrives as a string."""

    value: str = ""
    placeholder: str = ""


Control = Slider | Toggle | Choice | Button | TextField
ValueControl = Slider | Toggle | Choice | TextField  # the controls that carry a value


@dataclass(frozen=True)
class TargetSpec:
    """A draggable end-effector target. ``planar``: translation only, locked to z = 0;
    ``rotations``: a spatial gizmo also rotates; ``hint``: one line beside the joints saying
    what dragging does ("" for the app's default)."""

    planar: bool
    scale: float = 0.2
    rotations: bool = True
    hint: str = ""
