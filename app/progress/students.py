"""Students in the store: who they are (name and class, or a token), their PINs and the
PIN back-off per name, the instructor's PIN reset, and the class's kept codes.

A mixin of :class:`app.progress.queries.StoreBase` (it uses the store's ``_tx`` and
``_read``: SQL both backends run). The back-off lives in the database (``pin_failures``),
so it holds across addresses, worker processes and machines.
"""

from __future__ import annotations

import contextlib
import secrets
import time
from collections.abc import Callable
from typing import Any

from jacobian_tutor.app.names import clean_name
from jacobian_tutor.app.progress.errors import StoreError
from jacobian_tutor.app.progress.pins import (
    NAME_FORGET_AFTER,
    NAME_FREE_TRIES,
    NameLocked,
    WrongPin,
    clean_pin,
    hash_pin,
    name_delay,
    pin_matches,
)
from jacobian_tutor.app.progress.records import Student

LEGACY_PIN = (
    "that name was kept before PINs were asked: ask your instructor to reset its PIN"
    " (or choose another name)"
)


class StudentsMixin:
    """Students, PINs, PIN back-off per name and the class's codes (module docstring)."""

    # The store's transaction and query contexts (StoreBase's backends define them).
    _tx: Callable[[], contextlib.AbstractContextManager[Any]]
    _read: Callable[[], contextlib.AbstractContextManager[Any]]

    @staticmethod
    def clean_name(name: object) -> str:
        """A display name (:func:`app.names.clean_name`); ``ValueError`` otherwise."""
        return clean_name(name)

    def student(
        self, name: str, class_code: str, token: str | None = None, pin: str | None = None
    ) -> Student:
        """The student with this token, or with this name in this class (created if new).

        With ``pin`` (a class's join form): a new student keeps it (hashed); a returning
        one must type the same, else :class:`WrongPin`; after a few wrong PINs for a name
        (from anywhere) it must wait (:class:`NameLocked`, the PIN is not checked). A
        student stored before PINs were asked gets one only after the instructor's
        :meth:`reset_pin`. ``pin=None`` (the local tutor) checks nothing.
        """
        if pin is not None:
            pin = clean_pin(pin)
        for _ in range(3):  # another process may create the same name between our steps
            with self._tx() as db:
                found = self._student(db, name, class_code, token, pin)
            if isinstance(found, WrongPin):
                raise found
            if found is not None:
                return found
        raise StoreError(f"could not create the student {name!r}: try again")

    def _student(
        self, db: Any, name: str, class_code: str, token: str | None, pin: str | None
    ) -> Student | WrongPin | None:
        if token:
            row = db.execute(
                "SELECT token, name, class_code FROM students WHERE token = ? AND class_code = ?",
                (token, class_code),
            ).fetchone()
            if row:
                return Student(*row)
        cleaned = self.clean_name(name)
        row = db.execute(
            "SELECT token, name, class_code, pin_hash, pin_reset FROM students"
            " WHERE name = ? AND class_code = ?",
            (cleaned, class_code),
        ).fetchone()
        if row:
            found = Student(*row[:3])
            return found if pin is None else self._check_pin(db, found, row[3], row[4], pin)
        new = Student(secrets.token_urlsafe(16), cleaned, class_code)
        created = db.execute(
            "INSERT INTO students (token, name, class_code, created, pin_hash)"
            " VALUES (?, ?, ?, ?, ?) ON CONFLICT (name, class_code) DO NOTHING RETURNING token",
            (
                new.token,
                new.name,
                new.class_code,
                time.time(),
                None if pin is None else hash_pin(pin),
            ),
        ).fetchone()
        return new if created else None

    def _check_pin(
        self, db: Any, found: Student, stored: str | None, reset: int, pin: str
    ) -> Student | WrongPin:
        now = time.time()
        key = (found.class_code, found.name)
        fail = db.execute(
            "SELECT failures, wait_until, last FROM pin_failures WHERE class_code = ? AND name = ?",
            key,
        ).fetchone()
        if fail and fail[1] > now:  # not even checked: a wait cannot be used to guess
            return NameLocked(fail[1] - now)
        if stored is None:
            if not reset:
                return WrongPin(LEGACY_PIN)
            db.execute(
                "UPDATE students SET pin_hash = ?, pin_reset = 0 WHERE token = ?",
                (hash_pin(pin), found.token),
            )
            return found
        if pin_matches(pin, stored):
            if fail:
                db.execute("DELETE FROM pin_failures WHERE class_code = ? AND name = ?", key)
            return found
        failures = 1 + (fail[0] if fail and now - fail[2] < NAME_FORGET_AFTER else 0)
        db.execute(
            "INSERT INTO pin_failures (class_code, name, failures, wait_until, last)"
            " VALUES (?, ?, ?, ?, ?) ON CONFLICT (class_code, name) DO UPDATE SET"
            " failures = excluded.failures, wait_until = excluded.wait_until,"
            " last = excluded.last",
            (*key, failures, now + name_delay(failures), now),
        )
        return WrongPin("that name is taken in this class: type its PIN, or another name")

    def reset_pin(self, class_code: str, name: str) -> bool:
        """The instructor's reset: the student's next PIN becomes theirs (a forgotten PIN,
        or an account kept before PINs were asked), and the name's back-off is cleared.
        False if the class has no such name."""
        cleaned = self.clean_name(name)
        with self._tx() as db:
            changed = db.execute(
                "UPDATE students SET pin_hash = NULL, pin_reset = 1"
                " WHERE name = ? AND class_code = ?",
                (cleaned, class_code),
            ).rowcount
            db.execute(
                "DELETE FROM pin_failures WHERE class_code = ? AND name = ?", (class_code, cleaned)
            )
        return changed > 0

    def names(self, class_code: str) -> list[str]:
        """Every student name kept in the class, by name (the dashboard's PIN reset)."""
        with self._read() as db:
            rows = db.execute(
                "SELECT name FROM students WHERE class_code = ? ORDER BY name", (class_code,)
            ).fetchall()
        return [str(n) for (n,) in rows]

    def locked_names(
        self, class_code: str, now: float | None = None
    ) -> list[tuple[str, int, float]]:
        """Names of the class past their free wrong PINs: (name, wrong PINs in a row,
        seconds still to wait), by name: what the instructor's dashboard shows."""
        now = time.time() if now is None else now
        with self._read() as db:
            rows = db.execute(
                "SELECT name, failures, wait_until FROM pin_failures"
                " WHERE class_code = ? AND failures > ? AND last >= ? ORDER BY name",
                (class_code, NAME_FREE_TRIES, now - NAME_FORGET_AFTER),
            ).fetchall()
        return [(str(n), int(f), max(0.0, float(w) - now)) for n, f, w in rows]

    # -- the class's codes ------------------------------------------------------------------
    def class_codes(self) -> tuple[str | None, str | None]:
        """The class code and instructor code kept by the last ``serve`` (None: none)."""
        with self._tx() as db:
            rows = dict(
                db.execute(
                    "SELECT key, value FROM class_settings"
                    " WHERE key IN ('class_code', 'instructor_code')"
                ).fetchall()
            )
        return rows.get("class_code"), rows.get("instructor_code")

    def keep_class_codes(self, class_code: str | None, instructor_code: str | None) -> None:
        """Keep the codes a class is served with (a restart, or another machine, reuses
        them); None leaves a kept code as it is."""
        for key, value in (("class_code", class_code), ("instructor_code", instructor_code)):
            if value is not None:
                self.keep_code(key, value)

    def keep_code(self, key: str, value: str, replace: bool = True) -> str:
        """Keep ``value`` as the class's ``key`` ("class_code", "instructor_code");
        ``replace=False`` keeps it only if none is kept yet (machines started at once with
        fresh random codes agree on the first one kept). Returns the code kept now."""
        action = "UPDATE SET value = excluded.value" if replace else "NOTHING"
        with self._tx() as db:
            db.execute(
                "INSERT INTO class_settings (key, value) VALUES (?, ?)"
                f" ON CONFLICT (key) DO {action}",
                (key, value),
            )
            (kept,) = db.execute(
                "SELECT value FROM class_settings WHERE key = ?", (key,)
            ).fetchone()
        return str(kept)
