"""What the progress store does, in SQL both backends run: attempts, summaries, CSV export,
presence and commands; students, PINs and the class's codes come from
:class:`app.progress.students.StudentsMixin`, history and resume keys from
:class:`app.progress.places.PlacesMixin`.

:class:`StoreBase` holds the queries (``?`` placeholders); a backend gives it connections
(:meth:`StoreBase._tx`, :meth:`StoreBase._read`): SQLite in :mod:`app.progress.store`,
PostgreSQL in :mod:`app.progress.postgres`.
"""

from __future__ import annotations

import contextlib
import csv
import io
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any, Protocol

from jacobian_tutor.app.names import csv_cell
from jacobian_tutor.app.progress.errors import StoreError
from jacobian_tutor.app.progress.places import PlacesMixin
from jacobian_tutor.app.progress.records import Attempt, Command, Here, Present
from jacobian_tutor.app.progress.students import StudentsMixin
from jacobian_tutor.app.progress.writer import ProgressWriter


class Cursor(Protocol):
    """A query's result (sqlite3's and psycopg's cursors both fit)."""

    @property
    def rowcount(self) -> int: ...

    def fetchone(self) -> Any: ...

    def fetchall(self) -> list[Any]: ...

    def __iter__(self) -> Iterator[Any]: ...


class Db(Protocol):
    """The connection a backend hands to the queries (sqlite3's face)."""

    def execute(self, sql: str, args: Any = ..., /) -> Cursor: ...

    def executemany(self, sql: str, rows: Any, /) -> Any: ...


class StoreBase(StudentsMixin, PlacesMixin):
    """The progress store's queries on a backend's connections.

    Attempts go through :attr:`writer` (one thread per process, a queue, retries).
    Subclasses set :attr:`path` (what was opened), :attr:`where` (the same, safe to print)
    and implement :meth:`_tx` (a transaction) and :meth:`_read` (a query that gives up
    quickly), and may implement :meth:`listen` (push, where the backend has it).
    """

    path: str
    writer: ProgressWriter

    @property
    def where(self) -> str:
        """Where the progress is kept, safe to print (no password)."""
        return self.path

    @contextlib.contextmanager
    def _tx(self) -> Iterator[Db]:
        raise NotImplementedError
        yield

    @contextlib.contextmanager
    def _read(self) -> Iterator[Db]:
        raise NotImplementedError
        yield

    def close(self) -> None:
        """Store what is queued (a few seconds at most), then close the connections."""
        raise NotImplementedError

    def _notify(self, db: Db, class_code: str) -> None:
        """Tell the other processes a command was queued (committed with ``db``)."""

    def listen(self, class_code: str, wake: Callable[[], None]) -> Callable[[], None]:
        """Call ``wake`` when a command for the class is queued by any process, if the
        backend can push (PostgreSQL's LISTEN); returns what stops listening. Without
        push (SQLite) the class sync's periodic poll is all there is."""
        return lambda: None

    def clock(self) -> float:
        """The class's clock for presence rows (``time.time()`` seconds): this machine's
        for a file; a server's own for a server (machines whose clocks differ by more than
        the stale time would otherwise drop each other's students)."""
        return time.time()

    def submit(self, attempt: Attempt) -> None:
        """Queue an attempt for the writer thread (returns at once)."""
        self.writer.submit(attempt)

    def flush(self, timeout: float = 5.0) -> bool:
        """Wait until every queued attempt is stored; False if some are still waiting."""
        return self.writer.flush(timeout)

    # -- attempts ---------------------------------------------------------------------------
    def record(
        self, token: str, lesson: str, exercise: str, passed: bool, timeout: float = 60.0
    ) -> None:
        """Store one attempt before returning (through the writer, which retries while the
        database is locked or away); :class:`StoreError` if it is still not stored after
        ``timeout`` seconds. The app queues attempts instead: :meth:`submit`."""
        self.submit(Attempt(token, lesson, exercise, bool(passed), time.time()))
        if not self.flush(timeout):
            raise StoreError(f"attempt not stored within {timeout:g} s ({self.writer.last_error})")

    def record_many(self, attempts: Sequence[Attempt]) -> None:
        """Store attempts in one transaction (all or none); an attempt whose ``uid`` is
        stored already is skipped (a retry after a commit whose answer was lost)."""
        with self._tx() as db:
            db.executemany(
                "INSERT INTO attempts (token, lesson, exercise, passed, time, uid)"
                " VALUES (?, ?, ?, ?, ?, ?) ON CONFLICT (uid) DO NOTHING",
                [
                    (a.token, a.lesson, a.exercise, int(bool(a.passed)), a.time, a.uid)
                    for a in attempts
                ],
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
        ``after_command``, oldest first. ``now`` defaults to :meth:`clock`."""
        now = self.clock() if now is None else now
        rows = {  # the same session reported twice is one row
            (backend, h.token, h.session): (
                backend, h.token, h.name, class_code, h.lesson, h.checks, now, h.session
            )
            for h in here
        }  # fmt: skip
        with self._tx() as db:
            db.execute(
                "DELETE FROM presence WHERE backend = ? OR last_seen < ?", (backend, now - stale)
            )
            if rows:
                db.executemany(
                    "INSERT INTO presence"
                    " (backend, token, name, class_code, lesson, checks, last_seen, session)"
                    " VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                    list(rows.values()),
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
                   ORDER BY p.name, p.backend, p.session""",
                (class_code, fresh_after),
            ).fetchall()
        return [
            Present(str(b), str(t), str(n), str(lesson), int(c), int(h), int(a), float(s), int(k))
            for b, t, n, lesson, c, h, a, s, k in rows
        ]

    def send_command(self, class_code: str, kind: str, lesson: str) -> int:
        """Queue a command for every backend of the class; returns its id."""
        with self._tx() as db:
            (command,) = db.execute(
                "INSERT INTO commands (class_code, kind, lesson, time) VALUES (?, ?, ?, ?)"
                " RETURNING id",
                (class_code, kind, lesson, time.time()),
            ).fetchone()
            self._notify(db, class_code)
        return int(command)

    def last_command_id(self) -> int:
        """The highest command id so far (0: none): a new backend applies only later ones."""
        with self._read() as db:
            (last,) = db.execute("SELECT COALESCE(MAX(id), 0) FROM commands").fetchone()
        return int(last)
