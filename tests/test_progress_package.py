"""The progress package keeps its jobs apart: store, writer, PINs, records, schema.

Everyone imports from ``jacobian_tutor.app.progress``; these tests keep that face and the split honest.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import jacobian_tutor.app.progress
from jacobian_tutor.app.progress import (
    errors,
    location,
    pins,
    places,
    queries,
    records,
    schema,
    store,
    writer,
)

# What jacobian_tutor.app.progress offered as one module, before the split (every name still works).
PUBLIC = {
    "BUSY_TIMEOUT": store,
    "JOURNAL_MODE": store,
    "READ_TIMEOUT": store,
    "ProgressStore": store,
    "LAG_NOTICE": writer,
    "RETRY_FIRST": writer,
    "RETRY_MAX": writer,
    "ProgressWriter": writer,
    "PIN_ROUNDS": pins,
    "WrongPin": pins,
    "clean_pin": pins,
    "hash_pin": pins,
    "pin_matches": pins,
    "Attempt": records,
    "Command": records,
    "Here": records,
    "Present": records,
    "Student": records,
    "SCHEMA": schema,
    "Tried": records,
    "RESUME_TTL": places,
    "key_hash": places,
    # Since the PostgreSQL backend (issue 22) and the per-name PIN back-off (issue 20).
    "DB_ERRORS": errors,
    "BadDatabase": errors,
    "StoreError": errors,
    "NameLocked": pins,
    "StoreBase": queries,
    "is_url": location,
    "open_store": location,
}


def _imported_after(module: str) -> set[str]:
    code = f"import sys, {module}; print(' '.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return set(out.stdout.split())


def test_package_face_is_the_submodules_objects():
    """Each public name of jacobian_tutor.app.progress is the very object its submodule defines."""
    assert set(jacobian_tutor.app.progress.__all__) == set(PUBLIC)
    for name, module in PUBLIC.items():
        assert getattr(jacobian_tutor.app.progress, name) is getattr(module, name), name


def test_progress_needs_no_viser_numpy_or_lessons():
    """The store runs on the standard library (and jacobian_tutor.app.names): a CLI or script can open a
    class's database without the 3-D front end."""
    loaded = _imported_after("jacobian_tutor.app.progress")
    heavy = {
        m
        for m in loaded
        if m.split(".")[0] in {"viser", "numpy", "pinocchio"}
        or m.startswith("jacobian_tutor.lessons")
        or m.split(".")[0] == "psycopg"
    }
    assert not heavy, sorted(heavy)
    assert {m for m in loaded if m.startswith("jacobian_tutor.app.")} <= {
        "jacobian_tutor.app.names",
        "jacobian_tutor.app.progress",
        *(
            f"jacobian_tutor.app.progress.{m}"
            for m in (
                "errors",
                "location",
                "pins",
                "places",
                "queries",
                "records",
                "schema",
                "store",
                "students",
                "writer",
            )
        ),
    }


def test_writer_pins_and_records_do_not_import_the_store():
    """The writer stores through the AttemptSink protocol; PINs, records and errors stand alone."""
    for module in (writer, pins, records, schema, errors):
        tree = ast.parse(Path(str(module.__file__)).read_text())
        imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert "jacobian_tutor.app.progress.store" not in imported, module.__name__
        assert not {m for m in imported if m and m.startswith("jacobian_tutor.app.")} - {
            "jacobian_tutor.app.progress.records",
            "jacobian_tutor.app.progress.errors",
        }, module.__name__


def test_writer_stores_into_any_sink():
    """ProgressWriter needs only ``record_many``: a list-backed sink receives the attempt."""
    got: list[records.Attempt] = []

    class Sink:
        def record_many(self, attempts):
            got.extend(attempts)

    w = writer.ProgressWriter(Sink())
    a = records.Attempt("tok", "jacobian-2dof", "J", True, 1.0)
    w.submit(a)
    assert w.flush(5.0)
    (stored,) = got  # the writer gave it an id (a retried batch is stored once)
    assert stored == a._replace(uid=stored.uid) and stored.uid and w.stored == 1
    assert w.pending() == []
    assert w.stop() == []


def test_a_waiting_student_is_told_saving_is_delayed_on_time_between_tries():
    """ "Saving is delayed" reaches a student when their attempt has waited LAG_NOTICE, even
    when that falls between two backed-off tries: with tries at 0, 0.05, 0.15, 0.35, 0.75,
    1.55 and 3.15 s the notice came only at 3.15 s (CI: a 3 s PostgreSQL restart on a fast
    machine told no student at all). Then "saved" once it is stored."""
    import threading
    import time

    import pytest

    down_until = time.monotonic() + 3.4
    told: list[tuple[bool, float]] = []
    saved = threading.Event()

    class Sink:
        def record_many(self, attempts):
            if time.monotonic() < down_until:
                raise OSError("the database is away")

    def notice(ok: bool) -> None:
        told.append((ok, time.monotonic()))
        if ok:
            saved.set()

    w = writer.ProgressWriter(Sink())
    t0 = time.monotonic()
    w.submit(records.Attempt("tok", "jacobian-2dof", "J", True, time.time(), notice))
    assert saved.wait(15.0)
    (late, when_late), (ok, when_saved) = told
    assert not late and ok
    assert when_late - t0 == pytest.approx(writer.LAG_NOTICE, abs=0.5), told
    assert when_saved >= down_until and w.stored == 1
    assert w.stop() == []
