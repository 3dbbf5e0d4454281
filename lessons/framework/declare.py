"""What a lesson declares, once, as class attributes in display order (the idea of param's
typed attributes): its controls, the checks it grades itself, and its link-length sliders.

The attribute is the value: ``f_angle = Slider("F direction", -180, 180, 1, 90.0, "deg")``
declares the slider ``f_angle`` (the attribute's name is the control's name), and
``self.f_angle`` reads its current value (90.0 until the student moves it). What a control
does besides keeping its value is a function of the lesson given as ``then=``:
``Button("stretch", then=lambda self: self.set_joints([self.q[0], 0.0]))``,
``Slider(…, then=lambda self: self.restart())``.

The app never sees these declarations: :meth:`lessons.framework.base.Lesson.controls`
turns them into the plain data of :mod:`lessons.framework.controls` with the lesson's
current values, once per input.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import controls as wire
from jacobian_tutor.lessons.robots import planar_arm

if TYPE_CHECKING:
    from jacobian_tutor.lessons.framework.base import Lesson

#: What ``then=`` takes: a function of the lesson (``lambda self: self.restart()``).
Then = Callable[[Any], None]
#: A label, or a function of the lesson that gives it now (one that states the round).
Label = str | Callable[[Any], str]
#: What ``when=`` takes: whether a lesson has the declaration (``lambda self: self.robot.planar``).
When = Callable[[Any], bool]

LENGTH_RANGE = (0.2, 1.5)  # m, each link
LENGTH_STEP = 0.05  # m


def label_of(label: Label, lesson: Lesson) -> str:
    """``label``, or what the function gives for ``lesson`` now."""
    return label(lesson) if callable(label) else label


class Declared:
    """A declaration in a lesson class: its attribute name (``__set_name__``) and what the
    lesson base asks of every declaration, in declared order: the controls, setters,
    actions and checks it contributes (each may be empty)."""

    attr: str = ""
    name: str = ""
    #: ``when(lesson)``: whether this lesson has the declaration (None: every lesson), e.g.
    #: a control offered on planar arms only; a function of the robot, which is fixed.
    when: When | None = None

    def __set_name__(self, owner: type, attr: str) -> None:
        self.attr = attr
        self.name = self.name or attr

    def offered(self, lesson: Lesson) -> bool:
        """Whether ``lesson`` has this declaration (``when=``)."""
        return self.when is None or bool(self.when(lesson))

    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        """The plain-data controls it shows now."""
        return ()

    def setters_of(self, lesson: Lesson) -> Mapping[str, Callable[[Any], None]]:
        """``{control name: setter}`` of its value controls."""
        return {}

    def actions_of(self, lesson: Lesson) -> Mapping[str, Callable[[], None]]:
        """``{button name: action}`` of its buttons."""
        return {}

    def checks_of(self, lesson: Lesson) -> tuple[tuple[str, str], ...]:
        """``(check name, description)`` of the checks it feeds."""
        return ()


class _Value(Declared):
    """A control that carries a value kept in the lesson (its attribute)."""

    def __init__(
        self,
        label: Label,
        value: Any,
        *,
        group: str = "",
        hint: str = "",
        name: str = "",
        then: Then | None = None,
        when: When | None = None,
    ) -> None:
        self.label, self.value, self.group, self.hint = label, value, group, hint
        self.name, self.then, self.when = name, then, when

    def __get__(self, lesson: Any, owner: type | None = None) -> Any:
        if lesson is None:
            return self
        return lesson.__dict__.get(self.attr, self.value)

    def __set__(self, lesson: Any, value: Any) -> None:
        lesson.__dict__[self.attr] = value
        lesson.__dict__.pop("_controls", None)  # the declared values changed

    def setters_of(self, lesson: Lesson) -> Mapping[str, Callable[[Any], None]]:
        def store(value: Any) -> None:
            setattr(lesson, self.attr, value)
            if self.then is not None:
                self.then(lesson)

        return {self.name: store}

    def _common(self, lesson: Lesson) -> dict[str, Any]:
        return {"group": self.group, "hint": self.hint}


class Slider(_Value):
    """A number in ``[min, max]`` by ``step``; ``unit`` is shown next to it ("deg", "m",
    "1/s", …; a "deg" slider is shown and set in degrees: the lesson keeps what is shown).
    ``min`` and ``max`` may be functions of the lesson (a joint number up to ``robot.nq``,
    a range set by the robot)."""

    def __init__(
        self,
        label: Label,
        min: float | Callable[[Any], float],
        max: float | Callable[[Any], float],
        step: float,
        value: float,
        unit: str = "",
        **kw: Any,
    ) -> None:
        super().__init__(label, float(value), **kw)
        self.step, self.unit = float(step), unit
        self.min, self.max = min, max

    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        value = float(getattr(lesson, self.attr))
        bottom = float(self.min(lesson) if callable(self.min) else self.min)
        top = float(self.max(lesson) if callable(self.max) else self.max)
        return (
            wire.Slider(
                self.name,
                label_of(self.label, lesson),
                bottom,
                top,
                self.step,
                value,
                self.unit,
                **self._common(lesson),
            ),
        )


class Toggle(_Value):
    """An on/off switch."""

    def __init__(self, label: Label, value: bool = False, **kw: Any) -> None:
        super().__init__(label, bool(value), **kw)

    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        value = bool(getattr(lesson, self.attr))
        return (
            wire.Toggle(self.name, label_of(self.label, lesson), value, **self._common(lesson)),
        )


class Choice(_Value):
    """One of several strings (the first until the student picks)."""

    def __init__(self, label: Label, options: tuple[str, ...], value: str = "", **kw: Any) -> None:
        super().__init__(label, value or options[0], **kw)
        self.options = tuple(options)

    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        value = str(getattr(lesson, self.attr))
        label = label_of(self.label, lesson)
        return (wire.Choice(self.name, label, self.options, value, **self._common(lesson)),)


class TextField(_Value):
    """A line of text the student types; its value is a string."""

    def __init__(self, label: Label, value: str = "", placeholder: str = "", **kw: Any) -> None:
        super().__init__(label, str(value), **kw)
        self.placeholder = placeholder

    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        value = str(getattr(lesson, self.attr))
        label = label_of(self.label, lesson)
        return (wire.TextField(self.name, label, value, self.placeholder, **self._common(lesson)),)


class Button(Declared):
    """A push button: pressing it runs ``then(lesson)``. ``check``: the name of the check it
    submits (its verdict is shown right below it)."""

    def __init__(
        self,
        label: Label,
        *,
        then: Then,
        group: str = "",
        hint: str = "",
        check: str = "",
        name: str = "",
        when: When | None = None,
    ) -> None:
        self.label, self.then, self.group, self.hint = label, then, group, hint
        self.check, self.name, self.when = check, name, when

    def __get__(self, lesson: Any, owner: type | None = None) -> Any:
        return self if lesson is None else partial(self.then, lesson)

    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        label = label_of(self.label, lesson)
        return (wire.Button(self.name, label, group=self.group, hint=self.hint, check=self.check),)

    def actions_of(self, lesson: Lesson) -> Mapping[str, Callable[[], None]]:
        return {self.name: partial(self.then, lesson)}


class Task(Declared):
    """A check the lesson grades itself (``self.pass_check(name, ok, feedback)``), listed
    as ``description`` (or a function of the lesson: one that states its target);
    ``self.<attr>`` is whether it has been passed."""

    def __init__(self, description: Label, *, name: str = "", when: When | None = None) -> None:
        self.description, self.name, self.when = description, name, when

    def __get__(self, lesson: Any, owner: type | None = None) -> Any:
        return self if lesson is None else bool(lesson.passed.get(self.name, False))

    def checks_of(self, lesson: Lesson) -> tuple[tuple[str, str], ...]:
        return ((self.name, label_of(self.description, lesson)),)


class LinkLengths(Declared):
    """The link-length sliders ``l1``, ``l2``, … of a planar arm (``LENGTH_RANGE`` m): each
    *replaces* ``lesson.robot`` with ``planar_arm(lengths, name)`` (same name, new lengths;
    the view's arm carries the geometry and the app redraws it), then runs ``then(lesson)``.
    ``self.<attr>`` is the lengths now (a tuple, m)."""

    def __init__(self, group: str = "Arm", *, then: Then | None = None) -> None:
        self.group, self.then = group, then

    def __get__(self, lesson: Any, owner: type | None = None) -> Any:
        return self if lesson is None else tuple(float(x) for x in lesson.robot.link_lengths)

    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        lo, hi = LENGTH_RANGE
        return tuple(
            wire.Slider(
                f"l{i}", f"Link {i} length l{i}", lo, hi, LENGTH_STEP, x, "m", group=self.group
            )
            for i, x in enumerate(lesson.robot.link_lengths, start=1)
        )

    def setters_of(self, lesson: Lesson) -> Mapping[str, Callable[[Any], None]]:
        n = len(lesson.robot.link_lengths)
        return {f"l{i}": partial(self.set_length, lesson, i - 1) for i in range(1, n + 1)}

    def set_length(self, lesson: Lesson, index: int, value: float) -> None:
        """Rebuild ``lesson``'s arm with link ``index`` at ``value`` m (validated against
        its slider), sample the σ/μ history at the new arm, then run ``then``."""
        lengths = list(lesson.robot.link_lengths)
        if not 0 <= index < len(lengths):
            raise InputError(f"unknown link length l{index + 1}")
        lengths[index] = float(value)
        lesson.robot = planar_arm(lengths, lesson.robot.name)
        lesson._record()  # the framework samples the σ/μ history at the new arm
        if self.then is not None:
            self.then(lesson)


class ReplayState:
    """One lesson's replay: ``playing`` and the shown time ``t`` (s)."""

    def __init__(self, replay: Replay, lesson: Any) -> None:
        self.replay, self.lesson = replay, lesson
        self.playing, self.t = False, 0.0

    def duration(self) -> float:
        """The run's length (s), > 0."""
        return float(self.replay.duration(self.lesson))

    def percent(self) -> float:
        """``t`` in percent of the run, within [0, 100]."""
        return float(np.clip(100.0 * self.t / self.duration(), 0.0, 100.0))

    def show(self, t: float) -> None:
        """Show the run at ``t`` (s): the lesson's ``then`` poses what is drawn then."""
        self.t = t
        self.replay.then(self.lesson)

    def advance(self, dt: float) -> bool:
        """While playing: ``t`` advanced by ``dt``, looping at the end of the run; returns
        whether it moved (what :meth:`Lesson.step` returns)."""
        if not self.playing:
            return False
        self.show((self.t + dt) % self.duration())
        return True


class Replay(Declared):
    """**Play** (the toggle ``play``) and a time slider (``name``, 0–100 % of the run) over
    runs a lesson computes ahead: ``self.<attr>`` is its :class:`ReplayState` (``.t``, the
    shown time in s; ``.playing``; ``.advance(dt)`` for the lesson's ``step``). After each
    change of the time ``then(lesson)`` poses what is drawn at ``self.<attr>.t``;
    ``duration(lesson)`` is the run's length (s)."""

    def __init__(
        self,
        label: str,
        *,
        duration: Callable[[Any], float],
        then: Then,
        group: str = "run",
        name: str = "time",
    ) -> None:
        self.label, self.duration, self.then, self.group, self.name = (
            label,
            duration,
            then,
            group,
            name,
        )

    def __get__(self, lesson: Any, owner: type | None = None) -> Any:
        if lesson is None:
            return self
        state = lesson.__dict__.get(self.attr)
        if state is None:
            state = lesson.__dict__[self.attr] = ReplayState(self, lesson)
        return state

    def controls_of(self, lesson: Lesson) -> tuple[wire.Control, ...]:
        state: ReplayState = self.__get__(lesson)
        return (
            wire.Toggle("play", "Play", state.playing, group=self.group),
            wire.Slider(
                self.name, self.label, 0.0, 100.0, 1.0, state.percent(), "%", group=self.group
            ),
        )

    def setters_of(self, lesson: Lesson) -> Mapping[str, Callable[[Any], None]]:
        state: ReplayState = self.__get__(lesson)

        def play(on: bool) -> None:
            state.playing = bool(on)

        def percent(value: float) -> None:
            state.show(float(value) / 100.0 * state.duration())

        return {"play": play, self.name: percent}
