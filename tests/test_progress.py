"""Progress store: survives restarts, identifies returning students, exports CSV."""

from __future__ import annotations

import csv
import io
import threading

import pytest

from app.progress import ProgressStore


def test_progress_survives_restart(tmp_path):
    """A new store on the same file (a server restart) returns the same student and passes."""
    path = tmp_path / "progress.sqlite3"
    store = ProgressStore(path)
    ada = store.student("Ada", "K7Q2")
    store.record(ada.token, "jacobian-2dof", "entries", False)
    store.record(ada.token, "jacobian-2dof", "entries", True)
    store.close()
    again = ProgressStore(path)
    back = again.student("Ada", "K7Q2")
    assert back.token == ada.token
    assert again.passed(back.token) == {("jacobian-2dof", "entries")}
    assert again.student("", "K7Q2", token=ada.token).name == "Ada"  # by stored token


def test_same_name_other_class_is_another_student(tmp_path):
    """Name + class code identify a student; a token from another class is not accepted."""
    store = ProgressStore(tmp_path / "p.sqlite3")
    a = store.student("Sam", "A")
    b = store.student("Sam", "B")
    assert a.token != b.token
    assert store.student("Sam", "B", token=a.token).token == b.token


@pytest.mark.parametrize("bad", ["", "   ", "x" * 41, "\x00evil", None, 3])
def test_bad_names_rejected(tmp_path, bad):
    """Empty, too long, non-printable or non-text names are rejected with a message."""
    store = ProgressStore(tmp_path / "p.sqlite3")
    with pytest.raises(ValueError, match="name"):
        store.student(bad, "A")


def test_export_csv_and_summary(tmp_path):
    """CSV has one row per attempt with a header; summary counts distinct passes."""
    store = ProgressStore(tmp_path / "p.sqlite3")
    a, b = store.student("Ada", "C"), store.student("Bob", "C")
    store.record(a.token, "nullspace", "why", True)
    store.record(a.token, "nullspace", "why", True)
    store.record(b.token, "nullspace", "why", False)
    rows = list(csv.reader(io.StringIO(store.export_csv("C"))))
    assert rows[0] == ["name", "class_code", "lesson", "exercise", "passed", "time"]
    assert [r[0] for r in rows[1:]] == ["Ada", "Ada", "Bob"]
    assert rows[3][4] == "False"
    assert store.summary("C") == [("Ada", 1, 2), ("Bob", 0, 1)]


def test_concurrent_writes(tmp_path):
    """Threads writing at once lose nothing."""
    store = ProgressStore(tmp_path / "p.sqlite3")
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
