"""A class on one server: access code, names, instructor dashboard, progress across restarts."""

from __future__ import annotations

import asyncio
import csv
import io
import re
import time

import pytest
from wsclient import TutorClient

from jacobian_tutor.app.classroom import (
    ClassConfig,
    ClassSync,
    ProgressRecorder,
    same_code,
)
from jacobian_tutor.app.cli import class_config, parser
from jacobian_tutor.app.progress import ProgressStore, Student
from jacobian_tutor.app.server import TutorServer
from jacobian_tutor.lessons.catalog import Registry
from jacobian_tutor.lessons.errors import InputError

pytestmark = pytest.mark.timeout(120)

CODE, TEACHER = "K7Q2MX", "TEACH2026"
PIN = "2468"  # every test student's PIN
ANSWER = {
    "J[1,1] = ∂x/∂θ1": "-l1*sin(t1) - l2*sin(t1+t2)",
    "J[1,2] = ∂x/∂θ2": "-l2*sin(t1+t2)",
    "J[2,1] = ∂y/∂θ1": "l1*cos(t1) + l2*cos(t1+t2)",
    "J[2,2] = ∂y/∂θ2": "l2*cos(t1+t2)",
}


def start(db, code: str | None = CODE) -> TutorServer:
    config = ClassConfig(ProgressStore(db), code, TEACHER, ask_name=True)
    server = TutorServer("127.0.0.1", 0, "jacobian-2dof", "planar2", config=config)
    server.start()
    return server


@pytest.fixture
def classroom(tmp_path):
    server = start(tmp_path / "progress.sqlite3")
    yield server
    server.stop()


ONE_PASSED = re.compile(r"\b1 of \d+ checks passed")  # whatever checks the lesson has


async def join(port: int, code: str, name: str) -> TutorClient:
    """A client that fills in the join form."""
    client = await TutorClient.connect(port)
    await client.wait_for(lambda c: c.find_gui("Join") is not None)
    box = client.find_gui("Class code") or client.find_gui("Instructor code (instructors only)")
    if box is not None and box.label is not None:
        await client.set_value(box.label, code)
    await client.set_value("Your name", name)
    if client.find_gui("PIN (4 to 8 digits)") is not None:  # chosen at first join
        await client.set_value("PIN (4 to 8 digits)", PIN)
    await client.click("Join")
    return client


def one_passed(c: TutorClient) -> bool:
    """The panel says one check of the lesson is passed (however many it has)."""
    return ONE_PASSED.search(c.markdown()) is not None


def has_lesson(c: TutorClient) -> bool:
    return c.find_gui("q1 [°]") is not None


async def pass_jacobian(client: TutorClient) -> None:
    """Type the right Jacobian (each edit reaches the lesson) and press the lesson's check."""
    await client.wait_for(lambda c: c.find_gui("Check my Jacobian") is not None, timeout=30)
    for label, text in ANSWER.items():
        await client.set_value(label, text)
    await client.click("Check my Jacobian")
    await client.wait_for(one_passed, timeout=10)


def test_wrong_code_builds_nothing(classroom):
    """A wrong code gets a clear message and no lesson is built for that connection."""

    async def scenario():
        client = await join(classroom.port, "WRONG1", "Eve")
        await client.wait_for(lambda c: "not right" in c.markdown())
        await asyncio.sleep(0.5)
        assert not has_lesson(client)
        (session,) = classroom.sessions.values()
        assert session.lesson is None and not session.admitted
        await client.close()

    asyncio.run(scenario())


def test_right_code_and_name_join(classroom):
    """The right code (any case) and a name build the lesson; a blank name is refused."""

    async def scenario():
        nameless = await join(classroom.port, CODE, "   ")
        await nameless.wait_for(lambda c: "name" in c.markdown() and "✗" in c.markdown())
        assert not has_lesson(nameless)
        client = await join(classroom.port, CODE.lower(), "Ada")
        await client.wait_for(has_lesson, timeout=30)
        assert [s.display_name for s in classroom.students()] == ["Ada"]
        await client.close()
        await nameless.close()

    asyncio.run(scenario())


def test_progress_survives_restart(tmp_path):
    """A check passed before a server restart is passed again when the student rejoins."""
    db = tmp_path / "progress.sqlite3"

    async def first(port: int) -> None:
        client = await join(port, CODE, "Ada")
        await pass_jacobian(client)
        await client.close()

    async def second(port: int) -> str:
        client = await join(port, CODE, "Ada")
        await client.wait_for(one_passed, timeout=30)
        text = client.markdown()
        await client.close()
        return text

    server = start(db)
    try:
        asyncio.run(first(server.port))
    finally:
        server.stop()
    rows = list(csv.DictReader(io.StringIO(ProgressStore(db).export_csv(CODE))))
    assert {
        "name": "Ada",
        "lesson": "jacobian-2dof",
        "exercise": "jacobian",
        "passed": "True",
    }.items() <= rows[-1].items()
    server = start(db)  # a new process would open the same file the same way
    try:
        assert "On an earlier visit." in asyncio.run(second(server.port))
    finally:
        server.stop()


def test_instructor_dashboard(classroom):
    """The instructor code opens the dashboard: it lists students and sends them to a lesson."""

    async def scenario():
        ada = await join(classroom.port, CODE, "Ada")
        await ada.wait_for(has_lesson, timeout=30)
        teacher = await join(classroom.port, TEACHER, "")
        await teacher.wait_for(lambda c: "Ada" in c.markdown() and "jacobian-2dof" in c.markdown())
        assert not has_lesson(teacher)
        assert classroom.students() == [
            s for s in classroom.sessions.values() if s.display_name == "Ada"
        ]
        await teacher.set_value("Lesson", "manipulability")
        await teacher.click("Send everyone to this lesson")
        await ada.wait_for(lambda c: "Singular values and the ellipse" in c.markdown(), timeout=30)
        await teacher.wait_for(lambda c: "manipulability" in c.markdown(), timeout=10)
        await ada.close()
        await teacher.close()

    asyncio.run(scenario())


def test_codes_compare_safely():
    """Codes match ignoring case and spaces; non-text and huge input never match."""
    assert same_code(" k7q2 mx ", CODE)
    assert not same_code("K7Q2M", CODE)
    assert not same_code(None, CODE) and not same_code("K" * 10_000, CODE)


def test_cli_class_flags(tmp_path):
    """serve generates codes; --no-code and --code exclude each other; bad codes are refused."""
    db = str(tmp_path / "p.sqlite3")
    cfg = class_config(parser().parse_args(["--db", db]), serve=True)
    assert (
        cfg.ask_name
        and cfg.class_code
        and cfg.instructor_code
        and cfg.class_code != cfg.instructor_code
    )
    local = class_config(parser().parse_args(["--db", db]), serve=False)
    assert not local.ask_name and local.class_code is None and local.instructor_code is None
    open_class = class_config(parser().parse_args(["--db", db, "--no-code"]), serve=True)
    assert open_class.ask_name and open_class.class_code is None
    for bad in (["--code", "AB"], ["--code", "AB CD"], ["--code", "ABCD", "--no-code"]):
        with pytest.raises(InputError):
            class_config(parser().parse_args(["--db", db, *bad]), serve=True)


class FakeStudent:
    """What :class:`ClassSync` reads of a session, and the lesson switches it asks for."""

    def __init__(self, student: Student, lesson_id: str) -> None:
        self.progress = ProgressRecorder(None, student)
        self.display_name, self.lesson_id, self.lesson = student.name, lesson_id, None
        self.config, self.registry, self.client = ClassConfig(), Registry(), None
        self.sent: list[str] = []
        self.notes: list[str] = []

    def pick_lesson(self, lesson_id: str) -> None:
        self.sent.append(lesson_id)

    def notify(self, title: str, body: str, color: str) -> None:
        self.notes.append(body)


def test_class_sync_across_backends(tmp_path):
    """Two backends on one file: each sees both in ``present``; a command sent from one is
    applied by both, once; a restarted backend does not replay it; stop removes its rows."""
    path = tmp_path / "p.sqlite3"
    store_a, store_b = ProgressStore(path), ProgressStore(path)  # as two processes
    ada = FakeStudent(store_a.student("Ada", CODE), "jacobian-2dof")
    bob = FakeStudent(store_b.student("Bob", CODE), "manipulability")
    a = ClassSync(store_a, CODE, lambda: [ada])
    b = ClassSync(store_b, CODE, lambda: [bob])
    assert a.backend != b.backend
    a.beat(), b.beat()
    present = a.present()
    assert [(p.name, p.lesson, p.backend) for p in present] == [
        ("Ada", "jacobian-2dof", a.backend),
        ("Bob", "manipulability", b.backend),
    ]

    a.send("nullspace")
    assert (a.beat(), b.beat()) == (1, 1)
    assert ada.sent == bob.sent == ["nullspace"]
    title = Registry().get("nullspace").title
    assert ada.notes == bob.notes == [f"Your instructor moved the class to {title}."]
    assert (a.beat(), b.beat()) == (0, 0)  # applied once
    restarted = ClassSync(ProgressStore(path), CODE, lambda: [bob])
    assert restarted.beat() == 0 and bob.sent == ["nullspace"]
    restarted.stop()  # never started: only removes its rows

    a.start()  # the thread: beats at once, and again when woken by a send
    try:
        b.send("screw-axes")
        deadline = time.monotonic() + 5
        while ada.sent[-1:] != ["screw-axes"] and time.monotonic() < deadline:
            time.sleep(0.02)
        assert ada.sent == ["nullspace", "screw-axes"]
    finally:
        a.stop()
    assert [p.name for p in b.present()] == ["Bob"]  # A left cleanly: its rows are gone


def test_a_student_who_leaves_between_beats_returns_to_their_last_lesson(tmp_path):
    """A student moved to another lesson and closed the page before the next beat (CI hit
    it: a return on the other worker opened the old lesson): where they were when they
    left is recorded at once, and is where their resume key and a name+PIN return land."""
    store = ProgressStore(tmp_path / "p.sqlite3")
    ada = FakeStudent(store.student("Ada", CODE), "jacobian-2dof")
    token = ada.progress.student.token
    store.new_resume(token, "jacobian-2dof")
    here = [ada]
    sync = ClassSync(store, CODE, lambda: list(here))
    sync.beat()
    assert store.last_place(token) == "jacobian-2dof"
    ada.lesson_id = "manipulability"  # switched after that beat, then left
    here.clear()
    sync.left(token, "manipulability")
    sync.beat()
    assert store.last_place(token) == "manipulability"
    store.close()


def test_tests_use_a_temporary_data_directory():
    """Every store and server this test run starts defaults to a temporary data directory,
    in this process and in the subprocesses it spawns; the real one is never the default."""
    import subprocess
    import sys

    from conftest import REAL_DATA_DIR, TEST_DATA_HOME

    from jacobian_tutor.app.cli import default_db

    assert default_db().is_relative_to(TEST_DATA_HOME)
    assert not default_db().is_relative_to(REAL_DATA_DIR)
    spawned = subprocess.run(
        [sys.executable, "-c", "from app.cli import default_db; print(default_db())"],
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    ).stdout.strip()
    assert spawned == str(default_db())


def test_classroom_never_imports_the_session():
    """``app.classroom`` sees a session only through its :class:`Member` protocol: no module
    of the package imports ``app.session`` (which imports the classroom)."""
    import ast
    from pathlib import Path

    folder = Path(__file__).resolve().parents[1] / "app" / "classroom"
    modules = sorted(folder.glob("*.py"))
    assert len(modules) >= 6  # config, join, recorder, dashboard, sync, member (+ __init__)
    for path in modules:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                assert node.module != "jacobian_tutor.app.session", path.name
            elif isinstance(node, ast.Import):
                assert all(a.name != "jacobian_tutor.app.session" for a in node.names), path.name
