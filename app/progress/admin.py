"""The instructor's hooks on a class's database, from a shell:

    python -m jacobian_tutor.app.progress.admin --db DB reset-pin NAME [--class CODE]
    python -m jacobian_tutor.app.progress.admin --db DB locked [--class CODE]

``reset-pin``: the student's next PIN becomes theirs (a forgotten PIN, or an account kept
before PINs were asked, which nobody can claim otherwise) and the name's wrong-PIN wait is
cleared. ``locked``: the names past their free wrong PINs. ``--class`` defaults to the class
code the last ``serve`` kept in the database. Exit code 2 with one line on bad input.
"""

from __future__ import annotations

import argparse
import sqlite3
import sys
from collections.abc import Sequence

from jacobian_tutor.app.progress.errors import DB_ERRORS, BadDatabase
from jacobian_tutor.app.progress.location import open_store

PROG = "jacobian-tutor-admin"


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog=PROG, description="A class database's instructor hooks.")
    p.add_argument("--db", required=True, metavar="PATH|URL", help="the class's database")
    sub = p.add_subparsers(dest="command", required=True)
    reset = sub.add_parser("reset-pin", help="let a student choose a new PIN")
    reset.add_argument("name")
    reset.add_argument("--class", dest="class_code", metavar="CODE")
    locked = sub.add_parser("locked", help="names locked by wrong PINs")
    locked.add_argument("--class", dest="class_code", metavar="CODE")
    args = p.parse_args(argv)
    try:
        store = open_store(args.db)
    except (BadDatabase, OSError, sqlite3.Error) as exc:
        return _fail(f"--db {exc}")
    try:
        class_code = args.class_code or store.class_codes()[0]
        if class_code is None:
            return _fail("no class code kept in this database: give --class CODE")
        if args.command == "reset-pin":
            if not store.reset_pin(class_code, args.name):
                return _fail(f"no student {args.name!r} in class {class_code}")
            print(f"{PROG}: {args.name}'s next PIN in class {class_code} becomes theirs")
        else:
            for name, failures, wait in store.locked_names(class_code):
                print(f"{name}\t{failures} wrong PINs\twaits {wait:.0f} s")
        return 0
    except ValueError as exc:
        return _fail(str(exc))
    except DB_ERRORS as exc:
        return _fail(f"the database did not answer: {exc}")
    finally:
        store.close()


def _fail(message: str) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
