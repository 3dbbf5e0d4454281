"""How students get in and where their progress goes: class codes and :class:`ClassConfig`."""

from __future__ import annotations

import hmac
import secrets
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from jacobian_tutor.app.classroom.throttle import Throttle
from jacobian_tutor.app.progress import StoreBase
from jacobian_tutor.app.viser_internals.guard import Budget

if TYPE_CHECKING:
    from jacobian_tutor.app.classroom.concept import ConceptCheck
    from jacobian_tutor.app.classroom.sync import ClassSync

CODE_ALPHABET = "ABCDEFGHJKLMNPQRSTUVWXYZ23456789"  # no 0/O, 1/I: easy to read aloud
LOCAL_STUDENT = ("you", "local")  # the one student of a local, code-less tutor
OPEN_CLASS = "open"  # the class key of a classroom without a code (--no-code)


MIN_CODE = 6  # characters of a class or instructor code
COMMON_WORDS = frozenset(
    """password passwort letmein welcome admin qwerty azerty secret teacher student class
    classroom school robot robots robotics jacobian tutor monkey dragon test guest login
    master hello iloveyou football sunshine princess abc abcdef code""".split()
)


def new_code(length: int = MIN_CODE) -> str:
    """A random code such as ``K7Q2MX`` (32 symbols: 5 bits per character)."""
    return "".join(secrets.choice(CODE_ALPHABET) for _ in range(length))


def check_code(code: str, what: str = "the code") -> str:
    """``code`` if it is strong enough to hand out, else ``ValueError`` saying why: 6 to
    32 letters or digits, at least 4 different ones, not a run (``ABCDEF``, ``123456``),
    not only digits, not a common word with digits around it."""
    if not (code.isascii() and code.isalnum() and MIN_CODE <= len(code) <= 32):
        raise ValueError(f"{what} must be {MIN_CODE} to 32 letters or digits")
    upper = code.upper()
    steps = {ord(b) - ord(a) for a, b in zip(upper, upper[1:], strict=False)}
    word = upper.strip("0123456789").lower()
    if len(set(upper)) < 4 or steps <= {1} or steps <= {-1} or not word or word in COMMON_WORDS:
        raise ValueError(f"{what} is too easy to guess: use a random one (leave it out)")
    return code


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
        throttle: Back-off for wrong codes and PINs (shared by every connection).
        sync: This process's presence/command job (set by the server of a class with a
            store; None: the dashboard sees only this process's students).
        concept: The concept check asked before and after the lessons (None: none).
    """

    store: StoreBase | None = None
    class_code: str | None = None
    instructor_code: str | None = None
    ask_name: bool = False
    budget: Budget = field(default_factory=Budget)
    throttle: Throttle = field(default_factory=Throttle, repr=False, compare=False)
    sync: ClassSync | None = field(default=None, repr=False, compare=False)
    concept: ConceptCheck | None = field(default=None, repr=False, compare=False)

    @property
    def class_key(self) -> str:
        """The class a student's progress is filed under: its code; a class without one
        is "open" (never the local single-user tutor's "local")."""
        if self.class_code:
            return self.class_code
        return OPEN_CLASS if self.ask_name else LOCAL_STUDENT[1]
