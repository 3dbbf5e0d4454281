"""A student's inputs between viser's threads and their session's step: typed events.

viser's callbacks (and the guard's drag fast path) only :meth:`Mailbox.post` an event; the
scheduler's worker :meth:`Mailbox.take` s them all at the start of a step and applies them
in arrival order. Events of one :attr:`~Event.slot` replace each other (a burst of slider
moves keeps the last) and a press never replaces another. A drag (:class:`TargetDragged`)
posted while one waits wakes nobody: a wake was made for that one, no step has taken it
yet, and the step takes the newest pose from the gizmo.
"""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

if TYPE_CHECKING:
    from jacobian_tutor.app.scene import TargetGizmo
    from jacobian_tutor.lessons.framework import Lesson


@dataclass(frozen=True, slots=True)
class Event:
    """One input for the student's lesson."""

    # Posted while an equal event waits, it only moves to the back (no second wake).
    coalesce: ClassVar[bool] = False

    @property
    def slot(self) -> Hashable:
        """Events of one slot replace each other while waiting (the newest is applied)."""
        return type(self).__name__

    def apply(self, lesson: Lesson) -> None:
        """Give the input to the lesson (:class:`~lessons.errors.InputError` if rejected)."""
        raise NotImplementedError


@dataclass(frozen=True, slots=True)
class JointSet(Event):
    """A joint slider moved (``value`` in radians or metres)."""

    index: int
    value: float

    @property
    def slot(self) -> Hashable:
        return (JointSet, self.index)

    def apply(self, lesson: Lesson) -> None:
        lesson.set_joint(self.index, self.value)


@dataclass(frozen=True, slots=True)
class ControlSet(Event):
    """A control's widget changed (slider, toggle, choice, text field)."""

    name: str
    value: Any

    @property
    def slot(self) -> Hashable:
        return (ControlSet, self.name)

    def apply(self, lesson: Lesson) -> None:
        lesson.set_control(self.name, self.value)


_presses = itertools.count()


@dataclass(frozen=True, slots=True)
class Pressed(Event):
    """A button was pressed (every press counts: each has its own ``serial``)."""

    name: str
    serial: int = -1

    @classmethod
    def new(cls, name: str) -> Pressed:
        return cls(name, next(_presses))

    @property
    def slot(self) -> Hashable:
        return (Pressed, self.name, self.serial)

    def apply(self, lesson: Lesson) -> None:
        lesson.press(self.name)


@dataclass(frozen=True, slots=True)
class Reset(Event):
    """The student reset the lesson."""

    def apply(self, lesson: Lesson) -> None:
        lesson.reset()


@dataclass(frozen=True, slots=True)
class Refresh(Event):
    """Draw the lesson again: code outside the browser changed it (a notebook)."""

    def apply(self, lesson: Lesson) -> None:
        pass


@dataclass(frozen=True, slots=True)
class TargetDragged(Event):
    """The target gizmo holds a newer drag pose (the step takes the newest from it)."""

    gizmo: TargetGizmo
    coalesce: ClassVar[bool] = True

    def apply(self, lesson: Lesson) -> None:
        T = self.gizmo.take()
        if T is not None:
            lesson.set_target(T)


@dataclass(frozen=True, slots=True)
class Switch(Event):
    """Build another lesson or robot (not applied to a lesson: the session builds it)."""


@dataclass(frozen=True, slots=True)
class LessonPicked(Switch):
    lesson_id: str


@dataclass(frozen=True, slots=True)
class RobotPicked(Switch):
    robot: str | None


class Mailbox:
    """The events posted and not yet taken, newest per slot, in arrival order.

    Args:
        wake: Called (on the posting thread) when an event needs a step.
    """

    def __init__(self, wake: Callable[[], None]) -> None:
        self._wake = wake
        self._lock = threading.Lock()
        self._waiting: dict[Hashable, Event] = {}

    def post(self, event: Event) -> None:
        """Keep ``event`` (replacing a waiting one of its slot) and wake the step (not for
        a :attr:`~Event.coalesce` event equal to the one waiting)."""
        slot = event.slot
        with self._lock:
            waiting = self._waiting.pop(slot, None)  # re-insert: inputs apply in arrival order
            self._waiting[slot] = event
        if not (event.coalesce and waiting == event):
            self._wake()

    def take(self) -> list[Event]:
        """Every waiting event, oldest first; the mailbox is then empty."""
        with self._lock:
            waiting, self._waiting = self._waiting, {}
        return list(waiting.values())

    def waiting(self) -> list[Event]:
        """The events posted and not yet taken (a copy)."""
        with self._lock:
            return list(self._waiting.values())

    def clear(self) -> None:
        with self._lock:
            self._waiting.clear()
