"""What the progress file holds: its tables, and how an older file is brought up to date."""

from __future__ import annotations

import sqlite3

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
CREATE TABLE IF NOT EXISTS resume (
    key_hash TEXT PRIMARY KEY,
    token TEXT NOT NULL REFERENCES students(token),
    lesson TEXT NOT NULL,
    expires REAL NOT NULL,
    updated REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS resume_by_student ON resume (token, updated);
"""


def migrate(db: sqlite3.Connection) -> None:
    """Bring a file from an older version up to :data:`SCHEMA` (nothing is lost)."""
    columns = {r[1] for r in db.execute("PRAGMA table_info(students)")}
    if columns and "pin_hash" not in columns:
        db.execute("ALTER TABLE students ADD COLUMN pin_hash TEXT")
    presence = {r[1] for r in db.execute("PRAGMA table_info(presence)")}
    if presence and "session" not in presence:  # rows live seconds: rebuild the table
        db.execute("DROP TABLE presence")
