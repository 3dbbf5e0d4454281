"""Progress store, on each backend (SQLite file, PostgreSQL server: the ``db`` fixture):
survives restarts, identifies returning students, exports CSV, presence and commands."""

from __future__ import annotations

import csv
import io
import sqlite3
import threading
import time

import pytest

from jacobian_tutor.app.progress import Command, Here, Present, key_hash, open_store


def test_progress_survives_restart(db):
    """A new store on the same file (a server restart) returns the same student and passes."""
    store = open_store(db)
    ada = store.student("Ada", "K7Q2")
    store.record(ada.token, "jacobian-2dof", "entries", False)
    store.record(ada.token, "jacobian-2dof", "entries", True)
    store.close()
    again = open_store(db)
    back = again.student("Ada", "K7Q2")
    assert back.token == ada.token
    assert again.passed(back.token) == {("jacobian-2dof", "entries")}
    assert again.student("", "K7Q2", token=ada.token).name == "Ada"  # by stored token


def test_same_name_other_class_is_another_student(db):
    """Name + class code identify a student; a token from another class is not accepted."""
    store = open_store(db)
    a = store.student("Sam", "A")
    b = store.student("Sam", "B")
    assert a.token != b.token
    assert store.student("Sam", "B", token=a.token).token == b.token


@pytest.mark.parametrize("bad", ["", "   ", "x" * 41, "\x00evil", None, 3])
def test_bad_names_rejected(db, bad):
    """Empty, too long, non-printable or non-text names are rejected with a message."""
    store = open_store(db)
    with pytest.raises(ValueError, match="name"):
        store.student(bad, "A")


def test_export_csv_and_summary(db):
    """CSV has one row per attempt with a header; summary counts distinct passes."""
    store = open_store(db)
    a, b = store.student("Ada", "C"), store.student("Bob", "C")
    store.record(a.token, "nullspace", "why", True)
    store.record(a.token, "nullspace", "why", True)
    store.record(b.token, "nullspace", "why", False)
    rows = list(csv.reader(io.StringIO(store.export_csv("C"))))
    assert rows[0] == ["name", "class_code", "lesson", "exercise", "passed", "time"]
    assert [r[0] for r in rows[1:]] == ["Ada", "Ada", "Bob"]
    assert rows[3][4] == "False"
    assert store.summary("C") == [("Ada", 1, 2), ("Bob", 0, 1)]


def test_concurrent_writes(db):
    """Threads writing at once lose nothing."""
    store = open_store(db)
    tokens = [store.student(f"s{i}", "C").token for i in range(8)]

    def write(tok):
        for j in range(25):
            store.record(tok, "l", f"e{j}", True)

    threads = [threading.Thread(target=write, args=(t,)) for t in tokens]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(len(store.passed(t)) == 25 for t in tokens)


def test_presence_fresh_stale_and_replaced(db):
    """Each backend's heartbeat replaces its own rows; rows not refreshed count as gone,
    and a later heartbeat (of any backend) deletes them; ``leave`` removes a backend's."""
    store = open_store(db)
    ada, bob, cyd = (store.student(n, "C") for n in ("Ada", "Bob", "Cyd"))
    store.record(ada.token, "nullspace", "why", True)
    store.record(ada.token, "nullspace", "held", False)
    store.record(ada.token, "manipulability", "kappa", True)
    t = 1000.0
    store.heartbeat("A", "C", [Here(ada.token, "Ada", "nullspace", 3)], 0, now=t)
    store.heartbeat("B", "C", [Here(bob.token, "Bob", "manipulability", 2)], 0, now=t + 1)
    store.heartbeat("X", "OTHER", [Here(cyd.token, "Cyd", "nullspace", 3)], 0, now=t + 1)
    assert store.present("C", fresh_after=t - 6) == [
        Present("A", ada.token, "Ada", "nullspace", 3, 1, 2, t),
        Present("B", bob.token, "Bob", "manipulability", 2, 0, 0, t + 1),
    ]
    assert [p.name for p in store.present("C", fresh_after=t + 0.5)] == ["Bob"]  # A is stale
    # A's next heartbeat without Ada (she left): her row is gone at once.
    store.heartbeat("A", "C", [], 0, now=t + 2)
    assert [p.name for p in store.present("C", fresh_after=0)] == ["Bob"]
    # B died (no more heartbeats): once older than ``stale``, anyone's heartbeat drops it.
    store.heartbeat("A", "C", [Here(ada.token, "Ada", "manipulability", 2)], 0, now=t + 8)
    assert [(p.backend, p.name) for p in store.present("C", fresh_after=0)] == [("A", "Ada")]
    # The same session reported twice is one row; two live sessions (two tabs) are two.
    twice = [Here(ada.token, "Ada", "nullspace", 3), Here(ada.token, "Ada", "nullspace", 3)]
    store.heartbeat("A", "C", twice, 0, now=t + 9)
    assert len(store.present("C", fresh_after=0)) == 1
    tabs = [Here(ada.token, "Ada", "nullspace", 3, 1), Here(ada.token, "Ada", "nullspace", 3, 2)]
    store.heartbeat("A", "C", tabs, 0, now=t + 9)
    assert [p.session for p in store.present("C", fresh_after=0)] == [1, 2]
    store.leave("A")
    assert store.present("C", fresh_after=0) == []


def test_commands_are_polled_once_and_not_replayed_after_restart(db):
    """Heartbeats return the class's commands above the id given; a new process starts
    from the highest id so far, so commands sent before it started are never applied."""
    store = open_store(db)
    assert store.last_command_id() == 0
    first = store.send_command("C", "goto", "nullspace")
    store.send_command("OTHER", "goto", "screw-axes")  # another class sharing the file
    second = store.send_command("C", "goto", "manipulability")
    assert store.heartbeat("A", "C", [], 0) == [
        Command(first, "goto", "nullspace"),
        Command(second, "goto", "manipulability"),
    ]
    assert store.heartbeat("A", "C", [], second) == []
    store.close()
    again = open_store(db)  # a backend (re)started now
    start = again.last_command_id()
    assert start >= second
    assert again.heartbeat("B", "C", [], start) == []
    third = again.send_command("C", "goto", "jacobian-2dof")
    assert again.heartbeat("B", "C", [], start) == [Command(third, "goto", "jacobian-2dof")]


def test_heartbeat_of_100_students_is_one_short_transaction(db):
    """The periodic job's cost per backend: one transaction for 100 students, and the
    dashboard's read of the class (presence joined with passed counts)."""
    store = open_store(db)
    here = []
    for i in range(100):
        s = store.student(f"s{i:03d}", "C")
        for j in range(10):
            store.record(s.token, "nullspace", f"e{j % 3}", j % 2 == 0)
        here.append(Here(s.token, s.name, "nullspace", 3))
    beats, reads = [], []
    for _ in range(20):
        t0 = time.perf_counter()
        store.heartbeat("A", "C", here, 0)
        t1 = time.perf_counter()
        present = store.present("C", fresh_after=time.time() - 6)
        t2 = time.perf_counter()
        beats.append(t1 - t0)
        reads.append(t2 - t1)
    assert len(present) == 100 and all(p.passed_here == 3 for p in present)
    beat, read = sorted(beats)[10], sorted(reads)[10]
    print(f"100 students: heartbeat {beat * 1e3:.2f} ms, dashboard read {read * 1e3:.2f} ms")
    assert beat < 0.5 and read < 0.5  # generous: a slow disk, a busy CI machine


def test_history_in_order_with_names_and_one_student(db):
    """``history`` lists a class's attempts oldest first with each student's name; with a
    token only that student's; another class's attempts never appear."""
    store = open_store(db)
    a, b, other = store.student("Ada", "C"), store.student("Bob", "C"), store.student("Cy", "D")
    store.record(a.token, "l", "e1", False)
    store.record(b.token, "l", "e1", True)
    store.record(a.token, "l", "e1", True)
    store.record(other.token, "l", "e1", True)
    rows = store.history("C")
    assert [(r.name, r.exercise, r.passed) for r in rows] == [
        ("Ada", "e1", False),
        ("Bob", "e1", True),
        ("Ada", "e1", True),
    ]
    assert [r.time for r in rows] == sorted(r.time for r in rows)
    assert [r.passed for r in store.history("C", a.token)] == [False, True]


def test_last_command_of_a_kind(db):
    """``last_command`` is the class's newest command of that kind (None before any)."""
    store = open_store(db)
    assert store.last_command("C", "goto") is None
    store.send_command("C", "goto", "nullspace")
    newest = store.send_command("C", "goto", "statics")
    store.send_command("D", "goto", "other-class")
    store.send_command("C", "check", "post")
    last = store.last_command("C", "goto")
    assert last is not None and last[:3] == Command(newest, "goto", "statics")[:3]
    assert abs(last.time - time.time()) < 60  # when it was sent (a return compares it)


def test_resume_keys_hashed_expiring_per_class(tmp_path):
    """A resume key opens its student at their last place; only its SHA-256 is stored; it
    expires ``ttl`` after its last use (each use slides it), and fails in another class
    or once forgotten; junk never matches. (SQLite: the test reads the file itself.)"""
    path = tmp_path / "p.sqlite3"
    store = open_store(str(path))
    ada = store.student("Ada", "C")
    key = store.new_resume(ada.token, "jacobian-2dof", ttl=100.0, now=1000.0)
    assert store.resume(key, "C", now=1050.0) == (ada, "jacobian-2dof")
    store.keep_places({ada.token: "nullspace"}, ttl=100.0, now=1090.0)
    assert store.resume(key, "C", now=1150.0) == (ada, "nullspace")  # slid to 1190
    assert store.last_place(ada.token) == "nullspace"
    assert store.resume(key, "C", now=1191.0) is None  # expired
    assert store.resume(key, "OTHER", now=1050.0) is None
    for junk in (None, 3, "", "x" * 500, key[:-1] + ("A" if key[-1] != "A" else "B")):
        assert store.resume(junk, "C", now=1050.0) is None
    with sqlite3.connect(path) as db:
        stored = [r[0] for r in db.execute("SELECT key_hash FROM resume")]
    assert stored == [key_hash(key)] and key not in open(path, "rb").read().decode("latin-1")
    store.forget_resume(key)
    assert store.resume(key, "C", now=1050.0) is None
    fresh = store.new_resume(ada.token, "statics", ttl=10.0, now=5000.0)  # deletes expired
    with sqlite3.connect(path) as db:
        assert db.execute("SELECT COUNT(*) FROM resume").fetchone() == (1,)
    assert store.resume(fresh, "C", now=5001.0) == (ada, "statics")
