"""Where the progress goes: ``--db`` is a file path (SQLite) or a ``postgresql://`` URL."""

from __future__ import annotations

import re
from pathlib import Path

from jacobian_tutor.app.progress.errors import BadDatabase
from jacobian_tutor.app.progress.queries import StoreBase
from jacobian_tutor.app.progress.store import ProgressStore

URL = re.compile(r"^([A-Za-z][A-Za-z0-9+.-]*)://")
POSTGRES_SCHEMES = ("postgresql", "postgres")


def is_url(db: str | Path) -> bool:
    """Whether ``db`` is a URL (``scheme://…``) rather than a path."""
    return isinstance(db, str) and URL.match(db) is not None


def open_store(db: str | Path) -> StoreBase:
    """The store ``db`` names: a PostgreSQL server (``postgresql://user@host:port/name``,
    which must answer now) or an SQLite file (any other text is a path; its folder is
    created). :class:`BadDatabase` for a URL of another scheme or a server that cannot be
    reached or refuses the credentials; ``OSError`` / ``sqlite3.Error`` for a file that
    cannot be opened."""
    if isinstance(db, str) and (match := URL.match(db)):
        scheme = match.group(1).lower()
        if scheme not in POSTGRES_SCHEMES:
            raise BadDatabase(
                f"unknown database scheme {scheme}://: give a file path (SQLite) or a"
                " postgresql://user@host:port/dbname URL"
            )
        from jacobian_tutor.app.progress.postgres import PostgresStore

        return PostgresStore(db)
    path = Path(db)
    if str(path) != ":memory:":
        path.parent.mkdir(parents=True, exist_ok=True)
    return ProgressStore(path)
