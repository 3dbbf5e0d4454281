"""Students' progress in SQLite (standard library), written as it happens.

One row per attempt: (student, lesson, exercise, passed, time). A student is identified by
(display name, class code) and gets a random token the browser may keep; a returning student
— same name and code, or the same token — gets their progress back, across page reloads and
server restarts. Several tutor processes may share one database file (WAL mode, short
transactions, a busy timeout).

For a class served by several processes (backends) the file also carries what one process
cannot see of the others: ``presence`` (who is connected where, in which lesson: each
backend rewrites its own rows every couple of seconds, and a row not refreshed for a while
counts as gone) and ``commands`` (the instructor's "send everyone to this lesson": every
backend polls for ids above the last one it applied).
"""

from __future__ import annotations

import csv
import io
import secrets
import sqlite3
import threading
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from app.names import clean_name, csv_cell

SCHEMA = """
CREATE TABLE IF NOT EXISTS students (
    token TEXT PRIMARY KEY,
    name TEXT NOT NULL,
    class_code TEXT NOT NULL,
    created REAL NOT NULL,
    UNIQUE (name, class_code)
);
CREATE TABLE IF NOT EXISTS attempts (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    token TEXT NOT NULL REFERENCES students(token),
    lesson TEXT NOT NULL,
    exercise TEXT NOT NULL,
    passed INTEGER NOT NULL,
    time REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS attempts_by_student ON attempts (token, lesson);
CREATE TABLE IF NOT EXISTS presence (
    backend TEXT NOT NULL,
    token TEXT NOT NULL,
    name TEXT NOT NULL,
    class_code TEXT NOT NULL,
    lesson TEXT NOT NULL,
    checks INTEGER NOT NULL,
    last_seen REAL NOT NULL,
    PRIMARY KEY (backend, token)
);
CREATE INDEX IF NOT EXISTS presence_by_class ON presence (class_code, last_seen);
CREATE TABLE IF NOT EXISTS commands (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    class_code TEXT NOT NULL,
    kind TEXT NOT NULL,
    lesson TEXT NOT NULL,
    time REAL NOT NULL
);
"""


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


class Command(NamedTuple):
    """An instructor's command to every backend of a class (``kind`` "goto": a lesson)."""

    id: int
    kind: str
    lesson: str


class ProgressStore:
    """Thread-safe access to the progress database at ``path`` (``":memory:"`` for tests)."""

    def __init__(self, path: str | Path) -> None:
        self.path = str(path)
        self._lock = threading.Lock()
        self._db = sqlite3.connect(self.path, check_same_thread=False, timeout=10.0)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA foreign_keys=ON")
        with self._db:
            self._db.executescript(SCHEMA)

    def close(self) -> None:
        with self._lock:
            self._db.close()

    @staticmethod
    def clean_name(name: object) -> str:
        """A display name (:func:`app.names.clean_name`); ``ValueError`` otherwise."""
        return clean_name(name)

    def student(self, name: str, class_code: str, token: str | None = None) -> Student:
        """The student with this token, or with this name in this class (created if new)."""
        with self._lock, self._db:
            if token:
                row = self._db.execute(
                    "SELECT token, name, class_code FROM students"
                    " WHERE token = ? AND class_code = ?",
                    (token, class_code),
                ).fetchone()
                if row:
                    return Student(*row)
            cleaned = self.clean_name(name)
            row = self._db.execute(
                "SELECT token, name, class_code FROM students WHERE name = ? AND class_code = ?",
                (cleaned, class_code),
            ).fetchone()
            if row:
                return Student(*row)
            new = Student(secrets.token_urlsafe(16), cleaned, class_code)
            self._db.execute(
                "INSERT INTO students (token, name, class_code, created) VALUES (?, ?, ?, ?)",
                (new.token, new.name, new.class_code, time.time()),
            )
            return new

    def record(self, token: str, lesson: str, exercise: str, passed: bool) -> None:
        """Store one attempt now."""
        with self._lock, self._db:
            self._db.execute(
                "INSERT INTO attempts (token, lesson, exercise, passed, time)"
                " VALUES (?, ?, ?, ?, ?)",
                (token, lesson, exercise, int(bool(passed)), time.time()),
            )

    def passed(self, token: str, lesson: str | None = None) -> set[tuple[str, str]]:
        """``(lesson, exercise)`` pairs this student has passed at least once."""
        query = "SELECT DISTINCT lesson, exercise FROM attempts WHERE token = ? AND passed = 1"
        args: tuple[str, ...] = (token,)
        if lesson is not None:
            query += " AND lesson = ?"
            args = (token, lesson)
        with self._lock:
            return {(str(a), str(b)) for a, b in self._db.execute(query, args)}

    def summary(self, class_code: str) -> list[tuple[str, int, int]]:
        """Per student of a class: (name, exercises passed, attempts), by name."""
        with self._lock:
            rows = self._db.execute(
                """SELECT s.name,
                          COUNT(DISTINCT CASE WHEN a.passed = 1
                                THEN a.lesson || '/' || a.exercise END),
                          COUNT(a.id)
                   FROM students s LEFT JOIN attempts a ON a.token = s.token
                   WHERE s.class_code = ? GROUP BY s.token ORDER BY s.name""",
                (class_code,),
            ).fetchall()
        return [(str(n), int(p), int(c)) for n, p, c in rows]

    def export_csv(self, class_code: str | None = None) -> str:
        """Every attempt as CSV: name, class_code, lesson, exercise, passed, time (ISO 8601)."""
        query = """SELECT s.name, s.class_code, a.lesson, a.exercise, a.passed, a.time
                   FROM attempts a JOIN students s ON s.token = a.token"""
        args: tuple[str, ...] = ()
        if class_code is not None:
            query += " WHERE s.class_code = ?"
            args = (class_code,)
        query += " ORDER BY a.time, a.id"
        with self._lock:
            rows = self._db.execute(query, args).fetchall()
        out = io.StringIO()
        writer = csv.writer(out)
        writer.writerow(["name", "class_code", "lesson", "exercise", "passed", "time"])
        for name, code, lesson, exercise, passed, t in rows:
            stamp = (
                time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(t)) + f".{int(t % 1 * 1000):03d}Z"
            )
            row = [name, code, lesson, exercise, bool(passed), stamp]
            writer.writerow([csv_cell(value) for value in row])
        return out.getvalue()

    # -- presence and commands: one class over several backends ---------------------------
    def heartbeat(
        self,
        backend: str,
        class_code: str,
        here: Iterable[Here],
        after_command: int,
        now: float | None = None,
        stale: float = 6.0,
    ) -> list[Command]:
        """One short transaction per backend and period: replace this backend's presence
        rows with ``here`` (stamped ``now``), drop anyone's rows older than ``stale``
        seconds (a backend that died), and return the class's commands with an id above
        ``after_command``, oldest first."""
        now = time.time() if now is None else now
        rows = [(backend, h.token, h.name, class_code, h.lesson, h.checks, now) for h in here]
        with self._lock, self._db:
            self._db.execute(
                "DELETE FROM presence WHERE backend = ? OR last_seen < ?", (backend, now - stale)
            )
            self._db.executemany(
                "INSERT OR REPLACE INTO presence"
                " (backend, token, name, class_code, lesson, checks, last_seen)"
                " VALUES (?, ?, ?, ?, ?, ?, ?)",
                rows,
            )
            found = self._db.execute(
                "SELECT id, kind, lesson FROM commands WHERE id > ? AND class_code = ? ORDER BY id",
                (after_command, class_code),
            ).fetchall()
        return [Command(int(i), str(k), str(lesson)) for i, k, lesson in found]

    def leave(self, backend: str) -> None:
        """Remove this backend's presence rows (it is shutting down)."""
        with self._lock, self._db:
            self._db.execute("DELETE FROM presence WHERE backend = ?", (backend,))

    def present(self, class_code: str, fresh_after: float) -> list[Present]:
        """Students of a class seen on any backend since ``fresh_after`` (``time.time()``
        seconds), with their passed counts, by name."""
        with self._lock:
            rows = self._db.execute(
                """SELECT p.backend, p.token, p.name, p.lesson, p.checks,
                          (SELECT COUNT(DISTINCT a.exercise) FROM attempts a
                           WHERE a.token = p.token AND a.lesson = p.lesson AND a.passed = 1),
                          (SELECT COUNT(DISTINCT a.lesson || '/' || a.exercise) FROM attempts a
                           WHERE a.token = p.token AND a.passed = 1),
                          p.last_seen
                   FROM presence p WHERE p.class_code = ? AND p.last_seen >= ?
                   ORDER BY p.name, p.backend""",
                (class_code, fresh_after),
            ).fetchall()
        return [
            Present(str(b), str(t), str(n), str(lesson), int(c), int(h), int(a), float(s))
            for b, t, n, lesson, c, h, a, s in rows
        ]

    def send_command(self, class_code: str, kind: str, lesson: str) -> int:
        """Queue a command for every backend of the class; returns its id."""
        with self._lock, self._db:
            cursor = self._db.execute(
                "INSERT INTO commands (class_code, kind, lesson, time) VALUES (?, ?, ?, ?)",
                (class_code, kind, lesson, time.time()),
            )
        assert cursor.lastrowid is not None
        return int(cursor.lastrowid)

    def last_command_id(self) -> int:
        """The highest command id so far (0: none): a new backend applies only later ones."""
        with self._lock:
            (last,) = self._db.execute("SELECT COALESCE(MAX(id), 0) FROM commands").fetchone()
        return int(last)
