"""Students' progress in SQLite (standard library) or PostgreSQL, written as it happens.

One row per attempt: (student, lesson, exercise, passed, time). A student is identified by
(display name, class code) and gets a random token the browser may keep; a returning student
— same name and code, or the same token — gets their progress back, across page reloads and
server restarts. Several tutor processes may share one database file (a rollback journal, short
transactions, a busy timeout); several machines share one PostgreSQL server (``--db
postgresql://…``, psycopg 3: the ``postgres`` extra).

For a class served by several processes (backends) the file also carries what one process
cannot see of the others: ``presence`` (who is connected where, in which lesson: each
backend rewrites its own rows every couple of seconds, and a row not refreshed for a while
counts as gone) and ``commands`` (the instructor's "send everyone to this lesson": every
backend polls for ids above the last one it applied).

The package, by job (import from ``app.progress``; every name below is re-exported):

- :mod:`app.progress.location`: :func:`open_store`, the store a ``--db`` value names.
- :mod:`app.progress.queries`: :class:`StoreBase`, what a store does, in SQL both backends
  run (attempts, summaries, CSV export, presence and commands).
- :mod:`app.progress.students`: students, PINs and their back-off per name, the
  instructor's PIN reset, the class's kept codes (mixed into the store).
- :mod:`app.progress.store`: :class:`ProgressStore`, the SQLite file (connections).
- :mod:`app.progress.postgres`: ``PostgresStore``, the PostgreSQL server (imported only
  when a URL asks for it: psycopg is optional).
- :mod:`app.progress.errors`: :class:`StoreError`, :class:`BadDatabase`, :data:`DB_ERRORS`.
- :mod:`app.progress.writer`: :class:`ProgressWriter`, the one thread that stores attempts
  (a queue, retries with back-off, lag notices).
- :mod:`app.progress.pins`: PIN checking and hashing (:func:`clean_pin`, :func:`hash_pin`,
  :func:`pin_matches`, :class:`WrongPin`, :class:`NameLocked`).
- :mod:`app.progress.records`: the plain records (:class:`Student`, :class:`Attempt`,
  :class:`Here`, :class:`Present`, :class:`Command`, :class:`Tried`).
- :mod:`app.progress.places`: the attempt history, the last command of a kind, and resume
  keys (a reloaded page returns to its student and lesson), mixed into the store.
- :mod:`app.progress.schema`: the tables (:data:`SCHEMA`), versioned, and their migrations.
"""

from jacobian_tutor.app.progress.errors import DB_ERRORS, BadDatabase, StoreError
from jacobian_tutor.app.progress.location import is_url, open_store
from jacobian_tutor.app.progress.pins import (
    PIN_ROUNDS,
    NameLocked,
    WrongPin,
    clean_pin,
    hash_pin,
    pin_matches,
)
from jacobian_tutor.app.progress.places import RESUME_TTL, key_hash
from jacobian_tutor.app.progress.queries import StoreBase
from jacobian_tutor.app.progress.records import Attempt, Command, Here, Present, Student, Tried
from jacobian_tutor.app.progress.schema import SCHEMA
from jacobian_tutor.app.progress.store import (
    BUSY_TIMEOUT,
    JOURNAL_MODE,
    READ_TIMEOUT,
    ProgressStore,
)
from jacobian_tutor.app.progress.writer import LAG_NOTICE, RETRY_FIRST, RETRY_MAX, ProgressWriter

__all__ = [
    "BUSY_TIMEOUT",
    "DB_ERRORS",
    "BadDatabase",
    "NameLocked",
    "StoreBase",
    "StoreError",
    "is_url",
    "open_store",
    "JOURNAL_MODE",
    "LAG_NOTICE",
    "PIN_ROUNDS",
    "READ_TIMEOUT",
    "RESUME_TTL",
    "RETRY_FIRST",
    "RETRY_MAX",
    "SCHEMA",
    "Attempt",
    "Command",
    "Here",
    "Present",
    "ProgressStore",
    "ProgressWriter",
    "Student",
    "Tried",
    "WrongPin",
    "clean_pin",
    "hash_pin",
    "key_hash",
    "pin_matches",
]
