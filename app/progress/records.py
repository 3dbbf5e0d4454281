"""The plain records the progress store takes and returns (no SQL, no threads)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple


@dataclass(frozen=True)
class Student:
    """A student known to the store."""

    token: str
    name: str
    class_code: str


class Here(NamedTuple):
    """One connected student, as a backend reports them: who, and in which lesson."""

    token: str
    name: str
    lesson: str
    checks: int  # exercise checks the lesson has
    session: int = 0  # which of the student's live sessions (two tabs: two rows)


class Present(NamedTuple):
    """A connected student as the dashboard shows them (any backend)."""

    backend: str
    token: str
    name: str
    lesson: str
    checks: int
    passed_here: int  # distinct exercises passed in ``lesson``
    passed_all: int  # distinct exercises passed in every lesson
    last_seen: float
    session: int = 0


class Command(NamedTuple):
    """An instructor's command to every backend of a class (``kind`` "goto": a lesson)."""

    id: int
    kind: str
    lesson: str
    time: float = 0.0  # when the instructor sent it (seconds since the epoch)


class Attempt(NamedTuple):
    """One exercise check to store; ``notice`` hears when its write lags (False) and when
    it is stored after lagging (True). ``uid`` (set by the writer when queued) makes a
    retried insert harmless: a commit whose answer was lost (the server went away just
    after it) is not stored twice."""

    token: str
    lesson: str
    exercise: str
    passed: bool
    time: float
    notice: Callable[[bool], None] | None = None
    uid: str | None = None


class Tried(NamedTuple):
    """One stored attempt with its student's name (the classroom derives its statistics
    from these: attempts, first try, wrong in a row, last progress)."""

    token: str
    name: str
    lesson: str
    exercise: str
    passed: bool
    time: float
