"""The progress database on a PostgreSQL server (psycopg 3), for a class over several
machines: the same queries as the SQLite file (:class:`app.progress.queries.StoreBase`).

Connections are autocommit and pooled per process (a few idle ones kept; one broken by a
server restart is dropped with every idle one, and the next use reconnects). Every
statement runs in a transaction that commits or raises :class:`StoreError`, which the
writer retries as it does a locked SQLite file: nothing is lost while the server
restarts. "Send everyone" is pushed to every process at once with NOTIFY (each class sync
LISTENs on its own connection); presence rows and the periodic poll stay the fallback.
"""

from __future__ import annotations

import contextlib
import logging
import re
import threading
import urllib.parse
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

from jacobian_tutor.app.progress.errors import BadDatabase, StoreError
from jacobian_tutor.app.progress.queries import StoreBase
from jacobian_tutor.app.progress.schema import VERSION, statements
from jacobian_tutor.app.progress.writer import ProgressWriter

CONNECT_TIMEOUT = 3  # seconds to reach the server (psycopg's minimum is 2)
STATEMENT_TIMEOUT_MS = 10_000  # a statement running longer is cancelled (and retried)
MAX_IDLE = 4  # idle connections a process keeps
CHANNEL = "jacobian_tutor_commands"  # NOTIFY channel; the payload is the class code
MIGRATION_LOCK = 0x4A7_1A0  # advisory lock key: processes starting at once migrate in turn

log = logging.getLogger(__name__)


def _driver() -> Any:
    try:
        import psycopg
    except ImportError as exc:
        raise BadDatabase(
            "PostgreSQL needs the psycopg driver: pip install 'jacobian-tutor[postgres]'"
        ) from exc
    return psycopg


def redact(url: str) -> str:
    """``url`` with any password replaced by ``***`` (safe to print or log)."""
    parts = urllib.parse.urlsplit(url)
    netloc = parts.netloc
    if parts.password is not None:
        user, _, host = netloc.rpartition("@")
        netloc = f"{user.partition(':')[0]}:***@{host}"
    query = re.sub(r"(?i)(password=)[^&]*", r"\1***", parts.query)
    return urllib.parse.urlunsplit((parts.scheme, netloc, parts.path, query, parts.fragment))


class _Db:
    """A psycopg connection with sqlite3's face: ``?`` placeholders."""

    def __init__(self, conn: Any) -> None:
        self.conn = conn

    def execute(self, sql: str, args: Sequence[Any] = ()) -> Any:
        return self.conn.execute(sql.replace("?", "%s"), tuple(args) or None)

    def executemany(self, sql: str, rows: Iterable[Sequence[Any]]) -> Any:
        cursor = self.conn.cursor()
        cursor.executemany(sql.replace("?", "%s"), list(rows))
        return cursor


class PostgresStore(StoreBase):
    """The progress store on the PostgreSQL server at ``url`` (``postgresql://…``).

    Raises :class:`BadDatabase` at once if the server cannot be reached, refuses the
    credentials or has no such database; brings its tables to :data:`schema.VERSION`.
    """

    def __init__(self, url: str) -> None:
        self._psycopg = _driver()
        self.path = url
        self._idle: list[Any] = []
        self._lock = threading.Lock()
        self._closed = False
        try:
            conn = self._connect()
        except self._psycopg.Error as exc:
            reason = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
            raise BadDatabase(f"{self.where}: cannot connect to PostgreSQL: {reason}") from exc
        try:
            self._migrate(conn)
        except self._psycopg.Error as exc:
            conn.close()
            raise BadDatabase(f"{self.where}: cannot create the tables: {exc}") from exc
        self._give(conn)
        self.writer = ProgressWriter(self)

    @property
    def where(self) -> str:
        return redact(self.path)

    def _connect(self) -> Any:
        conn = self._psycopg.connect(
            self.path,
            autocommit=True,
            connect_timeout=CONNECT_TIMEOUT,
            application_name="jacobian-tutor",
        )
        conn.execute(f"SET statement_timeout = {STATEMENT_TIMEOUT_MS}")
        return conn

    def _migrate(self, conn: Any) -> None:
        with conn.transaction():
            conn.execute("SELECT pg_advisory_xact_lock(%s)", (MIGRATION_LOCK,))
            conn.execute("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL)")
            row = conn.execute("SELECT version FROM schema_version").fetchone()
            version = int(row[0]) if row else 0
            for statement in statements(version, "postgres"):
                conn.execute(statement)
            if row is None:
                conn.execute("INSERT INTO schema_version (version) VALUES (%s)", (VERSION,))
            elif version != VERSION:
                conn.execute("UPDATE schema_version SET version = %s", (VERSION,))

    def _take(self) -> Any:
        with self._lock:
            if self._idle:
                return self._idle.pop()
        try:
            return self._connect()
        except self._psycopg.Error as exc:
            raise StoreError(f"PostgreSQL at {self.where}: {exc}") from exc

    def _give(self, conn: Any) -> None:
        if conn.closed or conn.broken:  # the server went away: the idle ones went with it
            with self._lock:
                idle, self._idle = self._idle, []
            for c in [conn, *idle]:
                c.close()
            return
        with self._lock:
            if not self._closed and len(self._idle) < MAX_IDLE:
                self._idle.append(conn)
                return
        conn.close()

    @contextlib.contextmanager
    def _tx(self) -> Iterator[_Db]:
        """A transaction on a pooled connection (committed, or rolled back on error)."""
        conn = self._take()
        try:
            with conn.transaction():
                yield _Db(conn)
        except self._psycopg.Error as exc:
            raise StoreError(f"PostgreSQL at {self.where}: {exc}") from exc
        finally:
            self._give(conn)

    _read = _tx  # a snapshot for a query (MVCC: readers never wait for the writer)

    def clock(self) -> float:
        """The server's clock (one round trip), so every machine stamps presence alike."""
        with self._read() as db:
            (now,) = db.execute("SELECT EXTRACT(EPOCH FROM clock_timestamp())").fetchone()
        return float(now)

    def _notify(self, db: Any, class_code: str) -> None:
        db.execute("SELECT pg_notify(?, ?)", (CHANNEL, class_code))

    def listen(self, class_code: str, wake: Callable[[], None]) -> Callable[[], None]:
        """A thread LISTENing on its own connection (reconnecting after a restart, and
        waking once then, for commands sent while it was away)."""
        stop = threading.Event()
        psycopg = self._psycopg

        def run() -> None:
            delay = 0.25
            while not stop.is_set():
                try:
                    with psycopg.connect(
                        self.path, autocommit=True, connect_timeout=CONNECT_TIMEOUT
                    ) as conn:
                        conn.execute(f"LISTEN {CHANNEL}")
                        wake()
                        delay = 0.25
                        while not stop.is_set():
                            for note in conn.notifies(timeout=0.5):
                                if note.payload == class_code:
                                    wake()
                except psycopg.Error as exc:
                    log.warning("LISTEN for class commands lost (%s): reconnecting", exc)
                    stop.wait(delay)
                    delay = min(delay * 2, 5.0)

        thread = threading.Thread(target=run, name="class-listen", daemon=True)
        thread.start()

        def end() -> None:
            stop.set()
            thread.join(timeout=3.0)

        return end

    def close(self) -> None:
        """Store what is queued (a few seconds at most), then close every connection."""
        self.writer.stop()
        with self._lock:
            self._closed = True
            idle, self._idle = self._idle, []
        for conn in idle:
            conn.close()
