"""The progress database in one SQLite file (standard library) several processes share.

Each thread has its own connection; the queries are :class:`app.progress.queries.StoreBase`'s;
attempts are written by :mod:`app.progress.writer`; the tables are in
:mod:`app.progress.schema`. PostgreSQL, for a class over several machines, is
:mod:`app.progress.postgres`; :func:`app.progress.open_store` picks one from ``--db``.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sqlite3
import threading
from collections.abc import Iterator
from pathlib import Path

from jacobian_tutor.app.progress.queries import Db, StoreBase
from jacobian_tutor.app.progress.schema import migrate_sqlite
from jacobian_tutor.app.progress.writer import ProgressWriter

log = logging.getLogger(__name__)

BUSY_TIMEOUT = 5.0  # seconds a write waits for another process's lock, then fails
READ_TIMEOUT = 0.25  # seconds a query waits (queries run on students' workers)
JOURNAL_MODE = "TRUNCATE"  # a rollback journal: no -wal/-shm files (see ProgressStore)
FILE_MODE = 0o600  # a new database file is its owner's alone (names, PIN hashes, codes)


def _keep_private(path: str) -> None:
    """Make an existing file ``path`` its owner's alone (mode 0600); a file this process
    may not change (another user's) is logged, not fatal: the class still runs."""
    try:
        mode = os.stat(path).st_mode & 0o777
    except FileNotFoundError:
        return
    if mode & ~FILE_MODE == 0:
        return
    try:
        os.chmod(path, FILE_MODE)
    except PermissionError as exc:
        log.warning("%s is mode %o and cannot be made 0600: %s", path, mode, exc)
        return
    log.info("%s was mode %o: now 0600 (names, PIN hashes, codes)", path, mode)


class ProgressStore(StoreBase):
    """Access to the progress database at ``path`` (``":memory:"`` for tests).

    Every thread has its own connection and no Python lock is held while SQLite waits for
    a file lock, so one slow statement never holds up another thread. Attempts go through
    :attr:`writer` (one thread, a queue, retries). The file uses a rollback journal, not
    WAL: WAL maps a ``-shm`` file into memory, and a truncated ``-shm`` kills the process
    with SIGBUS; a rollback journal has no mapping, and a lost or unwritable journal only
    fails a write, which the writer retries. A new file is created mode 0600 (SQLite
    gives its journal the file's mode); an existing file and journal readable by others
    (made before issue 20, or copied in) are made 0600 when the store opens them.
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
        if self.path != ":memory:":
            if not os.path.exists(self.path):
                os.close(os.open(self.path, os.O_WRONLY | os.O_CREAT, FILE_MODE))
            for name in (self.path, f"{self.path}-journal"):
                _keep_private(name)
        db = self._connection()
        db.execute(f"PRAGMA journal_mode={JOURNAL_MODE}")
        db.execute("BEGIN IMMEDIATE")  # workers starting at once migrate one after another
        try:
            migrate_sqlite(db)
        except BaseException:
            db.rollback()
            raise
        db.commit()
        self.writer = ProgressWriter(self)

    def _connection(self) -> sqlite3.Connection:
        """This thread's connection (opened on first use)."""
        if self.path == ":memory:":
            if self._shared is None:
                self._shared = sqlite3.connect(
                    self.path, check_same_thread=False, isolation_level="IMMEDIATE"
                )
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
    def _tx(self) -> Iterator[Db]:
        """A transaction on this thread's connection (committed, or rolled back on error)."""
        with self._lock:
            db = self._connection()
            with db:
                yield db

    @contextlib.contextmanager
    def _read(self) -> Iterator[Db]:
        """This thread's connection, for a query: it waits at most :data:`READ_TIMEOUT`
        for a lock (a reader on a student's worker gives up quickly; callers degrade)."""
        with self._lock:
            db = self._connection()
            db.execute(f"PRAGMA busy_timeout = {int(READ_TIMEOUT * 1000)}")
            try:
                yield db
            finally:
                db.execute(f"PRAGMA busy_timeout = {int(self.timeout * 1000)}")

    def close(self) -> None:
        """Store what is queued (a few seconds at most), then close every connection."""
        self.writer.stop()
        with self._connections_lock:
            for db in self._connections:
                db.close()
            self._connections.clear()
        if self._shared is not None:
            self._shared.close()
