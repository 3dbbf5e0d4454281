"""The store's errors, one family for both backends (no driver import needed to catch them)."""

from __future__ import annotations

import sqlite3


class StoreError(Exception):
    """A database server could not be reached or refused a statement (PostgreSQL: the
    driver's error is the ``__cause__``). Like a locked SQLite file, it is temporary to
    the writer (which retries) and to readers (which degrade)."""


class BadDatabase(ValueError):
    """A ``--db`` value that names no database this tutor can open (an unknown scheme, a
    server that cannot be reached or refuses the credentials, a missing driver)."""


# What a caller catches around any store call, whichever backend it is.
DB_ERRORS: tuple[type[Exception], ...] = (sqlite3.Error, StoreError)
