"""The progress store on each backend (issue 22) and the classroom's store-backed guards
(issue 20): ``--db`` URLs and paths, the class codes kept, PIN back-off per name, PIN-less
accounts claimable only after the instructor's reset, a 0600 file, schema migrations.

The ``db`` fixture (conftest) runs a test on an SQLite file and on a throwaway PostgreSQL
server; the PostgreSQL half skips without PostgreSQL locally and fails under CI.
"""

from __future__ import annotations

import os
import sqlite3
import stat
import threading
import time

import pytest

from jacobian_tutor.app import cli
from jacobian_tutor.app.progress import (
    BadDatabase,
    NameLocked,
    WrongPin,
    admin,
    is_url,
    open_store,
    schema,
)
from jacobian_tutor.app.progress.pins import NAME_FREE_TRIES, hash_pin


def test_a_url_is_a_database_server_and_anything_else_a_path(tmp_path, monkeypatch):
    """An unknown scheme is refused with a message; a path with a colon stays a path."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(BadDatabase, match="unknown database scheme mysql://"):
        open_store("mysql://u@127.0.0.1/db")
    assert is_url("postgresql://u@h/db") and is_url("postgres://h/db")
    assert not is_url("postgresql:/u@h/db") and not is_url("c:progress.sqlite3")
    store = open_store("odd:name.sqlite3")
    store.close()
    assert (tmp_path / "odd:name.sqlite3").is_file()


@pytest.mark.parametrize(
    "url, says",
    [
        ("postgresql://u@127.0.0.1:1/db", "cannot connect to PostgreSQL"),
        ("mysql://u@127.0.0.1/db", "unknown database scheme"),
    ],
)
def test_serve_with_a_database_it_cannot_use_exits_2_and_writes_nothing(
    tmp_path, monkeypatch, capsys, url, says
):
    """Issue 22: ``serve --db postgresql://u@127.0.0.1:1/db`` wrote an SQLite file in a folder
    named ``postgresql:``; now one line and exit code 2, nothing written."""
    pytest.importorskip("psycopg")
    monkeypatch.chdir(tmp_path)
    assert cli.main(["serve", "--port", "0", "--workers", "1", "--db", url]) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1, err
    assert list(tmp_path.iterdir()) == []


def test_a_server_that_refuses_the_credentials_is_a_clear_message(postgres, capsys):
    """A role the server does not know, a database it does not have: exit 2, the reason,
    never the password."""
    bad_user = postgres.url("postgres", user="nobody:s3cret")
    assert cli.main(["serve", "--port", "0", "--workers", "1", "--db", bad_user]) == 2
    err = capsys.readouterr().err
    assert 'role "nobody" does not exist' in err and "s3cret" not in err and "***" in err
    assert cli.main(["serve", "--port", "0", "--workers", "1", "--db", postgres.url("nodb")]) == 2
    assert 'database "nodb" does not exist' in capsys.readouterr().err


def test_a_restart_without_code_reuses_the_kept_codes(db):
    """Issue 20 item 6: a restart printed a new random code and returning students got 0
    checks back. Now the codes are kept in the database (and a given code replaces them)."""
    first = cli.class_config(cli.parser().parse_args(["--db", db]), serve=True)
    assert first.class_code and first.instructor_code and first.store is not None
    ada = first.store.student("Ada", first.class_key, pin="2468")
    first.store.record(ada.token, "jacobian-2dof", "entries", True)
    first.store.close()
    again = cli.class_config(cli.parser().parse_args(["--db", db]), serve=True)
    assert (again.class_code, again.instructor_code) == (first.class_code, first.instructor_code)
    assert again.store is not None
    back = again.store.student("Ada", again.class_key, pin="2468")
    assert again.store.passed(back.token) == {("jacobian-2dof", "entries")}
    again.store.close()
    given = cli.class_config(cli.parser().parse_args(["--db", db, "--code", "QX7RVM"]), True)
    assert given.class_code == "QX7RVM" and given.instructor_code == first.instructor_code
    assert given.store is not None
    given.store.close()
    local = cli.class_config(cli.parser().parse_args(["--db", db]), serve=False)
    assert local.class_code is None  # the local tutor has no class
    assert local.store is not None
    local.store.close()


def test_wrong_pins_for_one_name_wait_from_every_address_and_process(db):
    """Issue 20 item 3: 40 addresses x 5 guesses found a 4-digit PIN in ~2 s. The back-off
    is per name in the database: two stores (two processes, two machines) share it; while a
    name waits no PIN is checked, not even the right one; the instructor sees the name."""
    one, two = open_store(db), open_store(db)
    one.student("Ada", "C", pin="2468")
    checked, refused = 0, 0
    t0 = time.monotonic()
    for guess in range(200):  # as fast as the stores answer, alternating "processes"
        try:
            (one if guess % 2 else two).student("Ada", "C", pin=f"{1000 + guess:04d}")
        except NameLocked:
            refused += 1
        except WrongPin:
            checked += 1
    elapsed = time.monotonic() - t0
    print(f"200 guesses in {elapsed:.2f} s: {checked} checked, {refused} refused unchecked")
    assert checked <= NAME_FREE_TRIES + 1 + int(elapsed)  # 1 s, 2 s, 4 s ... between checks
    with pytest.raises(NameLocked, match="wait"):
        one.student("Ada", "C", pin="2468")  # the right PIN, unchecked while waiting
    ((name, failures, wait),) = two.locked_names("C")
    assert name == "Ada" and failures == checked and 0 < wait <= 60
    assert one.locked_names("OTHER") == []
    time.sleep(wait + 0.05)
    assert two.student("Ada", "C", pin="2468").name == "Ada"  # checked again, and cleared
    assert one.locked_names("C") == []
    one.close()
    two.close()


def test_a_pinless_account_is_claimed_only_after_the_instructors_reset(db, capsys):
    """Issue 20 item 9: a student stored before PINs existed was taken by whoever first
    typed the name with any PIN. Now the instructor's reset (store method, admin command)
    lets the next PIN claim it; a forgotten PIN is reset the same way."""
    store = open_store(db)
    legacy = store.student("Ada", "C")  # stored without a PIN (before PINs were asked)
    with pytest.raises(WrongPin, match="ask your instructor"):
        store.student("Ada", "C", pin="1357")
    store.keep_class_codes("C", None)
    assert admin.main(["--db", db, "reset-pin", "Ada"]) == 0
    assert "Ada's next PIN" in capsys.readouterr().out
    assert store.student("Ada", "C", pin="8642").token == legacy.token  # hers now
    with pytest.raises(WrongPin):
        store.student("Ada", "C", pin="1357")
    assert admin.main(["--db", db, "reset-pin", "Nobody", "--class", "C"]) == 2
    assert store.reset_pin("C", "Ada")  # forgotten: the next PIN becomes hers
    assert store.student("Ada", "C", pin="9753").token == legacy.token
    store.close()


def test_a_new_database_file_and_its_journal_are_its_owners_alone(tmp_path):
    """Issue 20: the database was created 0644 (names, PIN hashes, codes); now 0600, and
    SQLite gives its rollback journal the same mode."""
    old = os.umask(0o022)
    try:
        path = tmp_path / "class" / "progress.sqlite3"
        store = open_store(str(path))
        store.student("Ada", "C", pin="2468")
        store.close()
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    journal = path.with_name(path.name + "-journal")
    assert journal.exists() and stat.S_IMODE(journal.stat().st_mode) == 0o600


def test_an_existing_database_readable_by_others_is_made_its_owners_alone(tmp_path, caplog):
    """Issue 20: a database (and its journal) made before files were created 0600, or
    copied in with mode 0644, is made 0600 when the store opens it; its content stays."""
    path = tmp_path / "progress.sqlite3"
    store = open_store(str(path))
    token = store.student("Ada", "C", pin="2468").token
    store.close()
    journal = path.with_name(path.name + "-journal")
    for name in (path, journal):
        os.chmod(name, 0o644)
    with caplog.at_level("INFO", logger="jacobian_tutor.app.progress.store"):
        store = open_store(str(path))
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert stat.S_IMODE(journal.stat().st_mode) == 0o600
    assert "now 0600" in caplog.text
    assert store.student("Ada", "C", pin="2468").token == token
    store.close()


def test_a_file_of_version_1_migrates_without_loss(tmp_path):
    """A file from before this version (no schema version, no pin_reset, no kept codes):
    its students and PINs still work, and the new tables are there."""
    path = tmp_path / "old.sqlite3"
    with sqlite3.connect(path) as old:
        for statement in schema.V1.format(**schema.TYPES["sqlite"]).split(";"):
            old.execute(statement)
        old.execute("INSERT INTO students VALUES ('tok', 'Ada', 'C', 0.0, ?)", (hash_pin("2468"),))
        old.execute("INSERT INTO attempts (token, lesson, exercise, passed, time)"
                    " VALUES ('tok', 'l', 'e', 1, 1.0)")  # fmt: skip
    store = open_store(str(path))
    assert store.student("Ada", "C", pin="2468").token == "tok"
    assert store.passed("tok") == {("l", "e")}
    assert store.class_codes() == (None, None)
    store.close()
    with sqlite3.connect(path) as db:
        assert db.execute("PRAGMA user_version").fetchone() == (schema.VERSION,)


def test_processes_starting_at_once_migrate_one_after_another(db):
    """Four workers opening a new database at once: one creates the tables, the others
    find them (no "already exists" / duplicate column error)."""
    stores, errors = [], []

    def open_one() -> None:
        try:
            stores.append(open_store(db))
        except Exception as exc:  # noqa: BLE001 - any failure is the test's finding
            errors.append(exc)

    threads = [threading.Thread(target=open_one) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [] and len(stores) == 4
    for store in stores:
        store.close()


def test_a_batch_retried_after_a_lost_commit_answer_is_stored_once(db):
    """PostgreSQL stopped mid-commit can commit a batch and lose the answer: the writer
    retries it (measured: 6 of 2,248 attempts doubled). Each attempt's writer-given id
    makes the second insert a no-op."""
    from jacobian_tutor.app.progress import Attempt

    store = open_store(db)
    ada = store.student("Ada", "C")
    batch = [
        Attempt(ada.token, "l", "e", True, 1.0, uid="u1"),
        Attempt(ada.token, "l", "f", False, 2.0, uid="u2"),
    ]
    store.record_many(batch)
    store.record_many(batch)  # the retry
    assert store.summary("C") == [("Ada", 1, 2)]
    store.close()


def test_the_dashboard_lists_the_locked_names(db):
    """The instructor sees which names are past their free wrong PINs (someone may be
    guessing), escaped like every name, and nothing when none is."""
    from types import SimpleNamespace

    from jacobian_tutor.app.classroom import ClassConfig
    from jacobian_tutor.app.classroom.dashboard import Dashboard

    store = open_store(db)
    config = ClassConfig(store, "C", "TEACHER", ask_name=True)
    panel = SimpleNamespace(config=config)
    assert Dashboard.locked(panel) == ""  # type: ignore[arg-type]
    store.student("Ada", "C", pin="2468")
    for guess in range(NAME_FREE_TRIES + 1):
        with pytest.raises(WrongPin):
            store.student("Ada", "C", pin=f"{1000 + guess}")
    text = Dashboard.locked(panel)  # type: ignore[arg-type]
    assert "**Locked names**" in text and f"Ada ({NAME_FREE_TRIES + 1} wrong PINs" in text
    store.close()


def test_the_names_of_a_class_for_the_pin_reset(db):
    """The dashboard's PIN reset offers every student kept in the class (connected or
    not), by name, and no other class's."""
    store = open_store(db)
    assert store.names("C") == []
    for name, class_code in (("Bob", "C"), ("Ada", "C"), ("Eve", "OTHER")):
        store.student(name, class_code, pin="2468")
    assert store.names("C") == ["Ada", "Bob"]
    store.close()


def test_a_return_by_name_lands_where_the_class_was_sent_while_away(db):
    """A student who left before the instructor sent the class elsewhere returns (name and
    PIN) to where the class is; one who moved on after the send returns where they were;
    with no place and no send, nowhere in particular (the class's first lesson)."""
    store = open_store(db)
    ada = store.student("Ada", "C", pin="2468")
    assert store.arrival(ada.token, "C") is None
    store.new_resume(ada.token, "jacobian-2dof", now=time.time() - 60)  # left a minute ago
    assert store.arrival(ada.token, "C") == "jacobian-2dof"
    store.send_command("C", "goto", "manipulability")  # sent while Ada was away
    store.send_command("OTHER", "goto", "nullspace")  # another class's send is not hers
    assert store.arrival(ada.token, "C") == "manipulability"
    store.keep_places({ada.token: "screw-axes"}, now=time.time() + 5)  # back, moved on
    assert store.arrival(ada.token, "C") == "screw-axes"
    store.close()
