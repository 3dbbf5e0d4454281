"""What the classroom reads back beyond passes: every attempt in order, the instructor's
last command, and resume keys (a reloaded page returns to the student and lesson it had).

A mixin of :class:`app.progress.queries.StoreBase` (it uses the store's ``_tx`` and
``_read``: SQL both backends run). A resume key is a random string the browser keeps for
its tab; the file holds only its SHA-256 (the key is 128 random bits: no salt or slow
hash is needed), the student it opens, where they were and when it expires. Each use
slides the expiry.
"""

from __future__ import annotations

import contextlib
import hashlib
import secrets
import time
from collections.abc import Callable
from typing import Any

from jacobian_tutor.app.progress.records import Command, Student, Tried

RESUME_TTL = 8 * 3600.0  # seconds a resume key stays valid after its last use


def key_hash(key: str) -> str:
    """The stored form of a resume key (SHA-256, hex)."""
    return hashlib.sha256(key.encode("utf-8", "replace")).hexdigest()


class PlacesMixin:
    """Attempt history, last commands and resume keys (see the module docstring)."""

    # The store's transaction and query contexts (ProgressStore defines them).
    _tx: Callable[[], contextlib.AbstractContextManager[Any]]
    _read: Callable[[], contextlib.AbstractContextManager[Any]]

    def history(self, class_code: str, token: str | None = None) -> list[Tried]:
        """Every attempt of a class (or of one student in it), oldest first, with names."""
        query = """SELECT a.token, s.name, a.lesson, a.exercise, a.passed, a.time
                   FROM attempts a JOIN students s ON s.token = a.token
                   WHERE s.class_code = ?"""
        args: tuple[str, ...] = (class_code,)
        if token is not None:
            query += " AND a.token = ?"
            args = (class_code, token)
        with self._read() as db:
            rows = db.execute(query + " ORDER BY a.time, a.id", args).fetchall()
        return [
            Tried(str(t), str(n), str(a), str(b), bool(p), float(w)) for t, n, a, b, p, w in rows
        ]

    def last_command(self, class_code: str, kind: str) -> Command | None:
        """The class's newest command of this kind (None: there is none)."""
        with self._read() as db:
            row = db.execute(
                "SELECT id, kind, lesson, time FROM commands WHERE class_code = ? AND kind = ?"
                " ORDER BY id DESC LIMIT 1",
                (class_code, kind),
            ).fetchone()
        return Command(int(row[0]), str(row[1]), str(row[2]), float(row[3])) if row else None

    def new_resume(
        self, token: str, lesson: str, ttl: float = RESUME_TTL, now: float | None = None
    ) -> str:
        """A new resume key for this student, at ``lesson``; returns the key (only its
        hash is stored). Expired keys of every student are deleted on the way."""
        now = time.time() if now is None else now
        key = secrets.token_urlsafe(16)
        with self._tx() as db:
            db.execute("DELETE FROM resume WHERE expires < ?", (now,))
            db.execute(
                "INSERT INTO resume (key_hash, token, lesson, expires, updated)"
                " VALUES (?, ?, ?, ?, ?)",
                (key_hash(key), token, lesson, now + ttl, now),
            )
        return key

    def resume(
        self, key: object, class_code: str, now: float | None = None
    ) -> tuple[Student, str] | None:
        """The student a resume key opens in this class and the lesson they were in (None:
        unknown, expired, another class, or not a key at all)."""
        if not isinstance(key, str) or not 8 <= len(key) <= 64:
            return None
        now = time.time() if now is None else now
        with self._read() as db:
            row = db.execute(
                """SELECT s.token, s.name, s.class_code, r.lesson FROM resume r
                   JOIN students s ON s.token = r.token
                   WHERE r.key_hash = ? AND r.expires >= ? AND s.class_code = ?""",
                (key_hash(key), now, class_code),
            ).fetchone()
        return (Student(*row[:3]), str(row[3])) if row else None

    def keep_places(
        self, places: dict[str, str], ttl: float = RESUME_TTL, now: float | None = None
    ) -> None:
        """Record where these connected students are now (``{student token: lesson}``) in
        their unexpired resume keys and slide those keys' expiry; one transaction."""
        if not places:
            return
        now = time.time() if now is None else now
        with self._tx() as db:
            db.executemany(
                "UPDATE resume SET lesson = ?, expires = ?, updated = ?"
                " WHERE token = ? AND expires >= ?",
                [(lesson, now + ttl, now, token, now) for token, lesson in places.items()],
            )

    def last_place(self, token: str) -> str | None:
        """The lesson this student was last in (their most recently updated resume key)."""
        place = self._place(token)
        return place[0] if place else None

    def _place(self, token: str) -> tuple[str, float] | None:
        with self._read() as db:
            row = db.execute(
                "SELECT lesson, updated FROM resume WHERE token = ? ORDER BY updated DESC LIMIT 1",
                (token,),
            ).fetchone()
        return (str(row[0]), float(row[1])) if row else None

    def arrival(self, token: str, class_code: str) -> str | None:
        """The lesson a student returning by name and PIN opens: where the instructor last
        sent the class, if that was after the student was last seen (they were away), else
        where they last were; None if neither is known."""
        place = self._place(token)
        sent = self.last_command(class_code, "goto")
        if sent is not None and (place is None or sent.time > place[1]):
            return sent.lesson
        return place[0] if place and place[0] else None

    def forget_resume(self, key: str) -> None:
        """Delete one resume key (the student left on purpose)."""
        with self._tx() as db:
            db.execute("DELETE FROM resume WHERE key_hash = ?", (key_hash(key),))
