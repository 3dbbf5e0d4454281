"""Students' progress in SQLite (standard library), written as it happens.

One row per attempt: (student, lesson, exercise, passed, time). A student is identified by
(display name, class code) and gets a random token the browser may keep; a returning student
— same name and code, or the same token — gets their progress back, across page reloads and
server restarts. Several tutor processes may share one database file (a rollback journal, short
transactions, a busy timeout).

For a class served by several processes (backends) the file also carries what one process
cannot see of the others: ``presence`` (who is connected where, in which lesson: each
backend rewrites its own rows every couple of seconds, and a row not refreshed for a while
counts as gone) and ``commands`` (the instructor's "send everyone to this lesson": every
backend polls for ids above the last one it applied).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import hmac
import io
import logging
import secrets
import sqlite3
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from app.names import clean_name, csv_cell

BUSY_TIMEOUT = 5.0  # seconds a write waits for another process's lock, then fails
READ_TIMEOUT = 0.25  # seconds a query waits (queries run on students' workers)
JOURNAL_MODE = "TRUNCATE"  # a rollback journal: no -wal/-shm files (see ProgressStore)
RETRY_FIRST, RETRY_MAX = 0.05, 2.0  # the writer's back-off between two tries, seconds
LAG_NOTICE = 2.0  # seconds an attempt waits before its student hears that saving lags

log = logging.getLogger(__name__)

SCHEMA = """
CREATE TABLE IF NOT EXISTS students (
    token TEXT PRIMARY KEY,
    name TEXT NOT NULL,
    class_code TEXT NOT NULL,
    created REAL NOT NULL,
    pin_hash TEXT,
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
    session INTEGER NOT NULL DEFAULT 0,
    PRIMARY KEY (backend, token, session)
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


class Attempt(NamedTuple):
    """One exercise check to store; ``notice`` hears when its write lags (False) and when
    it is stored after lagging (True)."""

    token: str
    lesson: str
    exercise: str
    passed: bool
    time: float
    notice: Callable[[bool], None] | None = None


class ProgressStore:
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
            _migrate(db)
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


class ProgressWriter:
    """The one thread that stores attempts: a queue, and retries with back-off.

    An attempt leaves the queue only once its transaction has committed, so nothing is
    counted as stored before it is and nothing is lost while the database is locked or
    unwritable: the writer keeps trying (every :data:`RETRY_MAX` seconds at most). When
    an attempt has waited :data:`LAG_NOTICE` seconds its ``notice(False)`` is called once,
    and ``notice(True)`` once it is stored. Errors are logged, never raised to callers.
    """

    def __init__(self, store: ProgressStore) -> None:
        self.store = store
        self.stored = 0  # attempts committed
        self.failures = 0  # failed tries
        self.last_error: str | None = None
        self._queue: deque[Attempt] = deque()
        self._lagging: set[int] = set()  # id() of queued attempts told they lag
        self._cv = threading.Condition()
        self._stopping = False
        self._thread: threading.Thread | None = None

    def submit(self, attempt: Attempt) -> None:
        with self._cv:
            self._queue.append(attempt)
            if self._thread is None or not self._thread.is_alive():
                self._stopping = False
                self._thread = threading.Thread(
                    target=self._run, name="progress-writer", daemon=True
                )
                self._thread.start()
            self._cv.notify_all()

    def pending(self, token: str | None = None) -> list[Attempt]:
        """Attempts not stored yet (of one student, or all), oldest first."""
        with self._cv:
            return [a for a in self._queue if token is None or a.token == token]

    def lag(self, now: float | None = None) -> float:
        """Seconds the oldest queued attempt has waited (0: none waiting)."""
        with self._cv:
            if not self._queue:
                return 0.0
            return max(0.0, (time.time() if now is None else now) - self._queue[0].time)

    def flush(self, timeout: float = 5.0) -> bool:
        deadline = time.monotonic() + timeout
        with self._cv:
            while self._queue:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._cv.wait(left)
        return True

    def stop(self, timeout: float = 5.0) -> list[Attempt]:
        """Store what is queued within ``timeout``, end the thread; returns (and logs) the
        attempts that could not be stored."""
        self.flush(timeout)
        with self._cv:
            self._stopping = True
            self._cv.notify_all()
            left = list(self._queue)
        if self._thread is not None:
            self._thread.join(timeout=RETRY_MAX + 1.0)
        for a in left:
            log.error(
                "progress NOT stored (database: %s): token=%s lesson=%s exercise=%s passed=%s"
                " time=%.3f",
                self.last_error, a.token, a.lesson, a.exercise, a.passed, a.time,
            )  # fmt: skip
        return left

    def _run(self) -> None:
        delay = RETRY_FIRST
        while True:
            with self._cv:
                while not self._queue and not self._stopping:
                    self._cv.wait()
                if not self._queue:
                    return
                batch = list(self._queue)
            try:
                self.store.record_many(batch)
            except (sqlite3.Error, OSError) as exc:
                self.failures += 1
                if self.last_error is None:
                    log.warning("cannot store progress yet (will retry): %s", exc)
                self.last_error = f"{type(exc).__name__}: {exc}"
                self._tell_lagging()
                with self._cv:
                    if self._stopping:
                        return
                    self._cv.wait(delay)
                delay = min(delay * 2, RETRY_MAX)
                continue
            if self.last_error is not None:
                log.warning("progress stored again after %d failed tries", self.failures)
            self.last_error, delay = None, RETRY_FIRST
            with self._cv:
                for _ in batch:
                    self._queue.popleft()
                self.stored += len(batch)
                told = [a for a in batch if id(a) in self._lagging]
                self._lagging -= {id(a) for a in batch}
                self._cv.notify_all()
            for a in told:
                _call(a.notice, True)

    def _tell_lagging(self) -> None:
        now = time.time()
        with self._cv:
            late = [
                a for a in self._queue if now - a.time >= LAG_NOTICE and id(a) not in self._lagging
            ]
            self._lagging |= {id(a) for a in late}
        for a in late:
            _call(a.notice, False)


def _call(notice: Callable[[bool], None] | None, saved: bool) -> None:
    if notice is not None:
        try:
            notice(saved)
        except Exception:  # a student's page went away: their notice does not matter
            log.exception("progress notice failed")


class WrongPin(ValueError):
    """A returning student's name with another PIN."""


PIN_ROUNDS = 20_000  # PBKDF2-SHA256 iterations (a few ms): a stolen file is not a list of PINs


def clean_pin(pin: object) -> str:
    """A PIN: 4 to 8 digits (spaces ignored); ``ValueError`` otherwise."""
    if not isinstance(pin, str) or len(pin) > 64:
        raise ValueError("choose a PIN of 4 to 8 digits")
    digits = "".join(pin.split())
    if not (digits.isascii() and digits.isdigit() and 4 <= len(digits) <= 8):
        raise ValueError("choose a PIN of 4 to 8 digits (you will need it to come back)")
    return digits


def hash_pin(pin: str, salt: bytes | None = None) -> str:
    salt = secrets.token_bytes(16) if salt is None else salt
    digest = hashlib.pbkdf2_hmac("sha256", pin.encode(), salt, PIN_ROUNDS)
    return f"{salt.hex()}${digest.hex()}"


def pin_matches(pin: str, stored: str) -> bool:
    salt, _, _ = stored.partition("$")
    return hmac.compare_digest(hash_pin(pin, bytes.fromhex(salt)), stored)


def _migrate(db: sqlite3.Connection) -> None:
    """Bring a file from an older version up to :data:`SCHEMA` (nothing is lost)."""
    columns = {r[1] for r in db.execute("PRAGMA table_info(students)")}
    if columns and "pin_hash" not in columns:
        db.execute("ALTER TABLE students ADD COLUMN pin_hash TEXT")
    presence = {r[1] for r in db.execute("PRAGMA table_info(presence)")}
    if presence and "session" not in presence:  # rows live seconds: rebuild the table
        db.execute("DROP TABLE presence")
