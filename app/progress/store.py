"""The progress database: one SQLite file (standard library) several processes share.

Each thread has its own connection; attempts are written by :mod:`app.progress.writer`;
the tables are in :mod:`app.progress.schema` and PINs are hashed by :mod:`app.progress.pins`.
"""

from __future__ import annotations

import contextlib
import csv
import io
import secrets
import sqlite3
import threading
import time
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

from jacobian_tutor.app.names import clean_name, csv_cell
from jacobian_tutor.app.progress.pins import WrongPin, clean_pin, hash_pin, pin_matches
from jacobian_tutor.app.progress.places import PlacesMixin
from jacobian_tutor.app.progress.records import Attempt, Command, Here, Present, Student
from jacobian_tutor.app.progress.schema import SCHEMA, migrate
from jacobian_tutor.app.progress.writer import ProgressWriter

BUSY_TIMEOUT = 5.0  # seconds a write waits for another process's lock, then fails
READ_TIMEOUT = 0.25  # seconds a query waits (queries run on students' workers)
JOURNAL_MODE = "TRUNCATE"  # a rollback journal: no -wal/-shm files (see ProgressStore)


class ProgressStore(PlacesMixin):
    """Access to the progress database at ``path`` (``":memory:"`` for tests).

    Every thread has its own connection and no Python lock is held while SQLite waits for
    a file lock, so one slow statement never holds up another thread. Attempts go through
    :attr:`writer` (one thread, a queue, retries). The file uses a rollback journal, not
    WAL: WAL maps a ``-shm`` file into memory, and a truncated ``-shm`` kills the process
    with SIGBUS; a rollback journal has no mapping, and a lost or unwritable journal only
    fails a write, which the writer retries.
    """

    def __init__(self, path: str | Path, timeout: float = BUSY_TIMEOUT) -> None:
        self.path, self.timeout = str(path), timeout
        self._local = threading.local()
        self._connections: list[sqlite3.Connection] = []
        self._connections_lock = threading.Lock()
        # ":memory:" is one database per connection: share one, behind a lock.
        self._lock: threading.RLock | contextlib.nullcontext[None] = (
            threading.RLock() if self.path == ":memory:" else contextlib.nullcontext()
        )
        self._shared: sqlite3.Connection | None = None
        db = self._connection()
        db.execute(f"PRAGMA journal_mode={JOURNAL_MODE}")
        with db:
            migrate(db)
            db.executescript(SCHEMA)
        self.writer = ProgressWriter(self)

    def _connection(self) -> sqlite3.Connection:
        """This thread's connection (opened on first use)."""
        if self.path == ":memory:":
            if self._shared is None:
                self._shared = sqlite3.connect(self.path, check_same_thread=False)
                self._shared.execute("PRAGMA foreign_keys=ON")
            return self._shared
        db: sqlite3.Connection | None = getattr(self._local, "db", None)
        if db is None:
            # IMMEDIATE: a write transaction takes the write lock first (waiting up to the
            # busy timeout), never upgrades a read lock (which fails at once when contended).
            db = sqlite3.connect(
                self.path,
                timeout=self.timeout,
                check_same_thread=False,
                isolation_level="IMMEDIATE",
            )
            db.execute("PRAGMA foreign_keys=ON")
            self._local.db = db
            with self._connections_lock:
                self._connections.append(db)
        return db

    @contextlib.contextmanager
    def _tx(self) -> Iterator[sqlite3.Connection]:
        """A transaction on this thread's connection (committed, or rolled back on error)."""
        with self._lock:
            db = self._connection()
            with db:
                yield db

    @contextlib.contextmanager
    def _read(self) -> Iterator[sqlite3.Connection]:
        """This thread's connection, for a query: it waits at most :data:`READ_TIMEOUT`
        for a lock (a reader on a student's worker gives up quickly; callers degrade)."""
        with self._lock:
            db = self._connection()
            db.execute(f"PRAGMA busy_timeout = {int(READ_TIMEOUT * 1000)}")
            try:
                yield db
            finally:
                db.execute(f"PRAGMA busy_timeout = {int(self.timeout * 1000)}")

    def submit(self, attempt: Attempt) -> None:
        """Queue an attempt for the writer thread (returns at once)."""
        self.writer.submit(attempt)

    def flush(self, timeout: float = 5.0) -> bool:
        """Wait until every queued attempt is stored; False if some are still waiting."""
        return self.writer.flush(timeout)

    def close(self) -> None:
        """Store what is queued (a few seconds at most), then close every connection."""
        self.writer.stop()
        with self._connections_lock:
            for db in self._connections:
                db.close()
            self._connections.clear()
        if self._shared is not None:
            self._shared.close()

    @staticmethod
    def clean_name(name: object) -> str:
        """A display name (:func:`app.names.clean_name`); ``ValueError`` otherwise."""
        return clean_name(name)

    def student(
        self, name: str, class_code: str, token: str | None = None, pin: str | None = None
    ) -> Student:
        """The student with this token, or with this name in this class (created if new).

        With ``pin`` (a class's join form): a new student keeps it (hashed); a returning
        one must type the same, else :class:`WrongPin`. A student stored before PINs were
        asked takes the first PIN typed. ``pin=None`` (the local tutor) checks nothing.
        """
        if pin is not None:
            pin = clean_pin(pin)
        with self._tx() as db:
            if token:
                row = db.execute(
                    "SELECT token, name, class_code FROM students"
                    " WHERE token = ? AND class_code = ?",
                    (token, class_code),
                ).fetchone()
                if row:
                    return Student(*row)
            cleaned = self.clean_name(name)
            row = db.execute(
                "SELECT token, name, class_code, pin_hash FROM students"
                " WHERE name = ? AND class_code = ?",
                (cleaned, class_code),
            ).fetchone()
            if row:
                if pin is not None:
                    if row[3] is None:
                        db.execute(
                            "UPDATE students SET pin_hash = ? WHERE token = ?",
                            (hash_pin(pin), row[0]),
                        )
                    elif not pin_matches(pin, row[3]):
                        raise WrongPin(
                            "that name is taken in this class: type its PIN, or another name"
                        )
                return Student(*row[:3])
            new = Student(secrets.token_urlsafe(16), cleaned, class_code)
            db.execute(
                "INSERT INTO students (token, name, class_code, created, pin_hash)"
                " VALUES (?, ?, ?, ?, ?)",
                (
                    new.token,
                    new.name,
                    new.class_code,
                    time.time(),
                    None if pin is None else hash_pin(pin),
                ),
            )
            return new

    def record(
        self, token: str, lesson: str, exercise: str, passed: bool, timeout: float = 60.0
    ) -> None:
        """Store one attempt before returning (through the writer, which retries while the
        file is locked); ``sqlite3.OperationalError`` if it is still not stored after
        ``timeout`` seconds. The app queues attempts instead: :meth:`submit`."""
        self.submit(Attempt(token, lesson, exercise, bool(passed), time.time()))
        if not self.flush(timeout):
            raise sqlite3.OperationalError(
                f"attempt not stored within {timeout:g} s ({self.writer.last_error})"
            )

    def record_many(self, attempts: Sequence[Attempt]) -> None:
        """Store attempts in one transaction (all or none)."""
        with self._tx() as db:
            db.executemany(
                "INSERT INTO attempts (token, lesson, exercise, passed, time)"
                " VALUES (?, ?, ?, ?, ?)",
                [(a.token, a.lesson, a.exercise, int(bool(a.passed)), a.time) for a in attempts],
            )

    def passed(self, token: str, lesson: str | None = None) -> set[tuple[str, str]]:
        """``(lesson, exercise)`` pairs this student has passed at least once."""
        query = "SELECT DISTINCT lesson, exercise FROM attempts WHERE token = ? AND passed = 1"
        args: tuple[str, ...] = (token,)
        if lesson is not None:
            query += " AND lesson = ?"
            args = (token, lesson)
        with self._read() as db:
            return {(str(a), str(b)) for a, b in db.execute(query, args)}

    def summary(self, class_code: str) -> list[tuple[str, int, int]]:
        """Per student of a class: (name, exercises passed, attempts), by name."""
        with self._read() as db:
            rows = db.execute(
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
        with self._read() as db:
            rows = db.execute(query, args).fetchall()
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
        rows = [
            (backend, h.token, h.name, class_code, h.lesson, h.checks, now, h.session) for h in here
        ]
        with self._tx() as db:
            db.execute(
                "DELETE FROM presence WHERE backend = ? OR last_seen < ?", (backend, now - stale)
            )
            db.executemany(
                "INSERT OR REPLACE INTO presence"
                " (backend, token, name, class_code, lesson, checks, last_seen, session)"
                " VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                rows,
            )
            found = db.execute(
                "SELECT id, kind, lesson FROM commands WHERE id > ? AND class_code = ? ORDER BY id",
                (after_command, class_code),
            ).fetchall()
        return [Command(int(i), str(k), str(lesson)) for i, k, lesson in found]

    def leave(self, backend: str) -> None:
        """Remove this backend's presence rows (it is shutting down)."""
        with self._tx() as db:
            db.execute("DELETE FROM presence WHERE backend = ?", (backend,))

    def present(self, class_code: str, fresh_after: float) -> list[Present]:
        """Students of a class seen on any backend since ``fresh_after`` (``time.time()``
        seconds), with their passed counts, by name."""
        with self._read() as db:
            rows = db.execute(
                """SELECT p.backend, p.token, p.name, p.lesson, p.checks,
                          (SELECT COUNT(DISTINCT a.exercise) FROM attempts a
                           WHERE a.token = p.token AND a.lesson = p.lesson AND a.passed = 1),
                          (SELECT COUNT(DISTINCT a.lesson || '/' || a.exercise) FROM attempts a
                           WHERE a.token = p.token AND a.passed = 1),
                          p.last_seen, p.session
                   FROM presence p WHERE p.class_code = ? AND p.last_seen >= ?
                   ORDER BY p.name, p.backend""",
                (class_code, fresh_after),
            ).fetchall()
        return [
            Present(str(b), str(t), str(n), str(lesson), int(c), int(h), int(a), float(s), int(k))
            for b, t, n, lesson, c, h, a, s, k in rows
        ]

    def send_command(self, class_code: str, kind: str, lesson: str) -> int:
        """Queue a command for every backend of the class; returns its id."""
        with self._tx() as db:
            cursor = db.execute(
                "INSERT INTO commands (class_code, kind, lesson, time) VALUES (?, ?, ?, ?)",
                (class_code, kind, lesson, time.time()),
            )
        assert cursor.lastrowid is not None
        return int(cursor.lastrowid)

    def last_command_id(self) -> int:
        """The highest command id so far (0: none): a new backend applies only later ones."""
        with self._read() as db:
            (last,) = db.execute("SELECT COALESCE(MAX(id), 0) FROM commands").fetchone()
        return int(last)
