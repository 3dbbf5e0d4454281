"""How students get in and where their progress goes: class codes and :class:`ClassConfig`."""

from __future__ import annotations

import hmac
import secrets
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from app.guard import Budget
from app.progress import ProgressStore

if TYPE_CHECKING:
    from app.classroom.sync import ClassSync

CODE_ALPHABET = "ABCDEFGHJKLMNPQRSTUVWXYZ23456789"  # no 0/O, 1/I: easy to read aloud
LOCAL_STUDENT = ("you", "local")  # the one student of a local, code-less tutor


def new_code(length: int = 6) -> str:
    """A random class code such as ``K7Q2MX``."""
    return "".join(secrets.choice(CODE_ALPHABET) for _ in range(length))


def same_code(typed: object, code: str) -> bool:
    """Whether a typed code matches (case-insensitive, spaces ignored, constant time)."""
    if not isinstance(typed, str) or len(typed) > 64:
        return False
    cleaned = "".join(typed.split()).upper()
    return hmac.compare_digest(cleaned.encode(), code.upper().encode())


@dataclass
class ClassConfig:
    """How students get in and where their progress goes.

    Attributes:
        store: The progress database (None: progress is not kept).
        class_code: Code a student must type (None: no code).
        instructor_code: Code that opens the instructor dashboard (None: no dashboard).
        ask_name: Show the join form (False: a local tutor for one person, no form).
        budget: What a connection may send before it has joined (then it is closed).
        sync: This process's presence/command job (set by the server of a class with a
            store; None: the dashboard sees only this process's students).
    """

    store: ProgressStore | None = None
    class_code: str | None = None
    instructor_code: str | None = None
    ask_name: bool = False
    budget: Budget = field(default_factory=Budget)
    sync: ClassSync | None = field(default=None, repr=False, compare=False)

    @property
    def class_key(self) -> str:
        """The class a student's progress is filed under."""
        return self.class_code or LOCAL_STUDENT[1]
