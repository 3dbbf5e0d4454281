"""Attacks on a class server (issue 12), each a bounded regression test on 127.0.0.1.

Every test here was run against the code before its fix and failed there.
"""

from __future__ import annotations

import asyncio
import csv
import html
import io
import re
import sqlite3

import pytest
from test_classroom import CODE, TEACHER, has_lesson, join, one_passed, start
from wsclient import TutorClient

from jacobian_tutor.app.classroom import ClassConfig
from jacobian_tutor.app.progress import ProgressStore, Tried
from jacobian_tutor.app.server import TutorServer

clean_name = ProgressStore.clean_name  # the store's check is the boundary's

pytestmark = pytest.mark.timeout(120)

# Names that ran script in, blanked, or made the dashboard fetch outside URLs (attack 1),
# formula names (attack 2) and look-alike / invisible names (attack 7).
HOSTILE_NAMES = (
    '<iframe srcdoc="<svg onload=top.X=1>">',
    "<style>*{display:none}</style>",
    "![x](http://203.0.113.9/x.png)",
    "[click](javascript:alert(1))",
    '=HYPERLINK("http://203.0.113.9")',
    "+1+2",
    "-2+3",
    "@SUM(A1)",
    "Аda",  # Cyrillic А, Latin da
    "\u3164",  # Hangul filler: looks blank
    "Ada\u200b",  # zero-width space
    "A\u202eadA",  # right-to-left override
    "x" * 41,
)
MARKUP = re.compile(r"[<>\[\]()!*_`|{}\\=+@]")


@pytest.fixture
def classroom(tmp_path):
    server = start(tmp_path / "progress.sqlite3")
    yield server
    server.stop()


@pytest.mark.parametrize("name", HOSTILE_NAMES, ids=range(len(HOSTILE_NAMES)))
def test_hostile_names_are_refused(name):
    with pytest.raises(ValueError):
        clean_name(name)


def test_real_names_are_kept():
    """Accents, other alphabets, apostrophes and hyphens are names, kept as typed (NFKC)."""
    for name in ("Ada", "José María", "Nguyễn Thị", "李小龙", "山田 たろう", "김민준", "O'Brien"):
        assert clean_name(name) == name
    assert clean_name("  Ｍａｘ   Planck ") == "Max Planck"  # fullwidth folded, spaces collapsed
    assert clean_name("Anne-Marie") == "Anne-Marie"


def test_a_huge_name_is_refused_before_any_processing():
    """The length is checked first: an 8 MB name is refused without being split or normalised."""
    with pytest.raises(ValueError):
        clean_name("a " * 4_000_000)
    with pytest.raises(ValueError):
        clean_name(None)


def test_the_join_form_refuses_a_script_name(classroom):
    """Attack 1 over the websocket: the iframe name gets a message and no seat in the class."""

    async def scenario():
        client = await join(classroom.port, CODE, HOSTILE_NAMES[0])
        await client.wait_for(lambda c: "✗" in c.markdown())
        assert not has_lesson(client)
        assert classroom.students() == []
        await client.close()

    asyncio.run(scenario())


def _cells(table: str) -> list[str]:
    return [c for line in table.splitlines() for c in line.split("|")[1:-1]]


def test_the_dashboard_escapes_every_name():
    """Names stored before the rules (or from any backend) render as plain text: no tag,
    link, image or cell boundary survives in the dashboard's markdown."""
    from jacobian_tutor.app.classroom import stats, tables

    recs = stats.records(
        Tried(f"t{k}", name, "jacobian-2dof", name, False, float(k))
        for k, name in enumerate(HOSTILE_NAMES)
    )
    rows_in = [
        tables.Row(name, "jacobian-2dof", 1, 3, recs[f"t{k}"], f"1 wrong in a row on {name}")
        for k, name in enumerate(HOSTILE_NAMES)
    ]
    rows = tables.students_table(rows_in).splitlines()[4:]
    assert len(rows) == len(HOSTILE_NAMES)
    for row in rows:
        assert row.count("|") == 8  # seven cells: no extra cell boundary from a name
        shown = re.sub(r"&#\d+;", "", row.split("|")[7].replace(tables.STUCK_MARK, ""))
        assert not MARKUP.search(shown), row
    for line in [
        *tables.detail_table(list(recs.values())).splitlines()[2:],
        *tables.questions_table(stats.class_questions(recs.values())).splitlines()[2:],
    ]:
        assert line.count("|") == 7  # fmt: skip
        shown = re.sub(r"&#\d+;", "", "".join(line.split("|")[1:3]))
        assert not MARKUP.search(shown), line
    from jacobian_tutor.app.names import markdown_text

    for name in HOSTILE_NAMES:  # shown as typed (line breaks aside), just never as markup
        shown = html.unescape(markdown_text(name)).replace("\u200b", "")
        assert shown == " ".join(name.split()).replace("\u200b", "")


def test_csv_export_neutralises_formulas(tmp_path):
    """Attack 2: a name that starts like a formula (stored by an older version) is exported
    with a leading apostrophe, so a spreadsheet shows it as text."""
    path = tmp_path / "p.sqlite3"
    store = ProgressStore(path)
    with sqlite3.connect(path) as db:  # as rows written before names were checked
        for k, name in enumerate(("=1+1", "+1", "-1", "@A1", "\t=1")):
            db.execute(
                "INSERT INTO students (token, name, class_code, created) VALUES (?, ?, ?, 0)",
                (f"t{k}", name, CODE),
            )
            db.execute(
                "INSERT INTO attempts (token, lesson, exercise, passed, time)"
                " VALUES (?, 'jacobian-2dof', 'jacobian', 1, 0)",
                (f"t{k}",),
            )
    rows = list(csv.DictReader(io.StringIO(store.export_csv(CODE))))
    assert [r["name"] for r in rows] == ["'=1+1", "'+1", "'-1", "'@A1", "'\t=1"]
    assert all(r["lesson"] == "jacobian-2dof" for r in rows)


@pytest.mark.browser
@pytest.mark.timeout(300)
def test_in_chromium_hostile_names_stay_text(tmp_path):
    """Attack 1 in a real browser: presence rows with script, style, image and link names
    (as another backend or an older version could write) render as literal text in the
    instructor's dashboard: no script runs, nothing is hidden or fetched, nothing links."""
    import threading
    import time

    from test_browser import _require_browser, shots

    _require_browser()
    from playwright.sync_api import sync_playwright

    db = tmp_path / "progress.sqlite3"
    proc, port = shots.start_server(
        "--code", CODE, "--instructor-code", "TEACH2026", "--db", str(db),
        base=("serve", "--host", "127.0.0.1", "--port", "0"),
    )  # fmt: skip
    names = ['<img src=x onerror="top.PWNED=1">', "<style>*{display:none}</style>",
             "![x](http://203.0.113.9/x.png)", "www.example.com"]  # fmt: skip
    done = threading.Event()

    def rows_from_another_backend() -> None:
        with sqlite3.connect(db, timeout=10) as con:
            while not done.is_set():
                with con:
                    for k, name in enumerate(names):
                        con.execute(
                            "INSERT OR REPLACE INTO presence (backend, token, name,"
                            " class_code, lesson, checks, last_seen)"
                            " VALUES ('other', ?, ?, ?, 'jacobian-2dof', 3, ?)",
                            (f"t{k}", name, CODE, time.time()),
                        )
                done.wait(0.5)

    writer = threading.Thread(target=rows_from_another_backend, daemon=True)
    writer.start()
    try:
        with sync_playwright() as p:
            browser = shots.launch(p)
            page = browser.new_page(viewport=shots.VIEWPORT)
            urls: list[str] = []
            page.on("request", lambda r: urls.append(r.url))
            page.goto(f"http://127.0.0.1:{port}/")
            page.get_by_role("button", name="Join").wait_for(timeout=60_000)
            page.get_by_role("textbox").nth(0).fill("TEACH2026")
            page.get_by_role("button", name="Join").click()
            page.get_by_text(f"{len(names)} student(s) connected").first.wait_for(timeout=30_000)
            body = page.inner_text("body").replace("\u200b", "")
            for name in names:
                assert name in body
            assert page.evaluate("window.PWNED") is None
            assert page.locator("iframe, img[src='x'], a[href*='example']").count() == 0
            assert page.get_by_text("Download progress (CSV)").is_visible()
            here = (f"http://127.0.0.1:{port}", f"blob:http://127.0.0.1:{port}")
            assert all(u.startswith(here) for u in urls), urls
            browser.close()
    finally:
        done.set()
        writer.join(timeout=5)
        shots.stop_server(proc)


# -- attacks 3 and 4: what a connection may send, and how much before it joins ----------------
async def _stranger(port: int) -> TutorClient:
    """A connection that shows the join form and never joins."""
    client = await TutorClient.connect(port)
    await client.wait_for(lambda c: c.find_gui("Your name") is not None, timeout=30)
    return client


async def _alive(student: TutorClient, value: float) -> None:
    """The student's slider still answers (their session is unaffected)."""
    await student.set_slider("q1 [°]", value)
    await student.wait_for(
        lambda c: abs(float(c.gui_by_label("q1 [°]").value) - value) < 1e-6, timeout=10
    )


def test_only_the_messages_the_tutor_uses_are_handled(classroom):
    """viser's handlers for form dirty/submit, file upload, button hold, command trigger and
    scene click/drag/pointer are removed, server-wide and per client."""
    from jacobian_tutor.app.viser_internals.handlers import ALLOWED

    async def scenario():
        client = await _stranger(classroom.port)
        handled = set(classroom.server._websock_server._incoming_handlers)
        for handle in classroom.server.get_clients().values():
            handled |= set(handle._websock_connection._incoming_handlers)
        assert handled == ALLOWED
        assert {m.__name__ for m in ALLOWED} == {
            "ViewerCameraMessage",
            "GuiUpdateMessage",
            "TransformControlsUpdateMessage",
            "TransformControlsDragStartMessage",
            "TransformControlsDragEndMessage",
        }
        await client.close()

    asyncio.run(scenario())


def test_a_stranger_cannot_broadcast_or_park_an_upload(classroom):
    """Attack 3: 505 form-dirty messages from a client that never joined reach no student;
    attack 4: a file upload into the name field buffers nothing."""

    async def scenario():
        ada = await join(classroom.port, CODE, "Ada")
        await ada.wait_for(has_lesson, timeout=30)
        eve = await _stranger(classroom.port)
        name_field = eve.gui_by_label("Your name").uuid
        for k in range(505):
            await eve.send({"type": "GuiFormDirtyMessage", "uuid": f"x{k}"})
        await eve.send(
            {
                "type": "FileTransferStartUpload",
                "source_component_uuid": name_field,
                "transfer_uuid": "t1",
                "filename": "a.bin",
                "mime_type": "application/octet-stream",
                "part_count": 100,
                "size_bytes": 100 * 60_000,
            }
        )
        for k in range(10):
            await eve.send(
                {
                    "type": "FileTransferPart",
                    "source_component_uuid": name_field,
                    "transfer_uuid": "t1",
                    "part_index": k,
                    "content": b"\0" * 60_000,
                }
            )
        await _alive(ada, 20.0)
        await asyncio.sleep(0.5)
        assert ada.stats.by_type.get("GuiFormDirtyMessage", 0) == 0
        later = await _stranger(classroom.port)  # nothing is replayed to a later visitor
        await asyncio.sleep(0.5)
        assert later.stats.by_type.get("GuiFormDirtyMessage", 0) == 0
        for handle in classroom.server.get_clients().values():
            assert not handle.gui._current_file_upload_states
        assert not classroom.server.gui._current_file_upload_states
        for c in (ada, eve, later):
            await c.close()

    asyncio.run(scenario())


def test_a_big_frame_closes_only_its_sender(classroom):
    """Attack 4: a 1 MB name (or camera message) is refused at the frame limit (64 KiB):
    the sender is closed with 1009 before anything is parsed; another student goes on."""

    async def scenario():
        ada = await join(classroom.port, CODE, "Ada")
        await ada.wait_for(has_lesson, timeout=30)
        eve = await _stranger(classroom.port)
        await eve.set_value("Your name", "x" * 1_000_000)
        await asyncio.wait_for(eve.closed.wait(), 10)
        assert eve.close_code == 1009
        mallory = await _stranger(classroom.port)
        camera = {"type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0)}
        await mallory.send({**camera, "position": [0.0] * 200_000})
        await asyncio.wait_for(mallory.closed.wait(), 10)
        assert mallory.close_code == 1009
        await _alive(ada, 25.0)
        await ada.close()

    asyncio.run(scenario())


def test_a_stranger_is_closed_beyond_its_budget(classroom):
    """Attack 4: a client that never joins is closed (1008) after its message budget; one
    that joined may send far more."""
    from jacobian_tutor.app.viser_internals.guard import Budget

    budget = Budget()

    async def scenario():
        eve = await _stranger(classroom.port)
        field = eve.gui_by_label("Your name").uuid
        for _ in range(budget.messages + 10):
            if eve.closed.is_set():
                break
            await eve.send({"type": "GuiUpdateMessage", "uuid": field, "updates": {"value": "E"}})
        await asyncio.wait_for(eve.closed.wait(), 10)
        assert eve.close_code == 1008
        ada = await join(classroom.port, CODE, "Ada")
        await ada.wait_for(has_lesson, timeout=30)
        for k in range(budget.messages + 10):
            await ada.set_slider("q1 [°]", float(k % 90))
        await _alive(ada, 30.0)
        await ada.close()

    asyncio.run(scenario())


def test_a_stranger_is_closed_after_its_time(tmp_path):
    """Attack 4: a connection that has not joined after the budget's seconds is closed;
    a student who joined in time stays."""
    from jacobian_tutor.app.viser_internals.guard import Budget

    config = ClassConfig(ProgressStore(tmp_path / "p.sqlite3"), CODE, TEACHER, ask_name=True)
    config.budget = Budget(seconds=3.0)
    server = TutorServer("127.0.0.1", 0, "jacobian-2dof", "planar2", config=config)
    server.start()

    async def scenario():
        eve = await _stranger(server.port)
        ada = await join(server.port, CODE, "Ada")
        await ada.wait_for(has_lesson, timeout=30)
        await asyncio.wait_for(eve.closed.wait(), 30)
        assert eve.close_code == 1008
        await asyncio.sleep(1.0)
        assert not ada.closed.is_set()
        await _alive(ada, 10.0)
        await ada.close()

    try:
        asyncio.run(scenario())
    finally:
        server.stop()


def test_websockets_from_another_origin_are_refused(classroom):
    """Attack 8 (in the app): a page of another site cannot open a socket to the class."""
    import viser
    import websockets

    protocol = [f"viser-v{viser.__version__}"]
    url = f"ws://127.0.0.1:{classroom.port}"

    async def scenario():
        with pytest.raises(websockets.exceptions.InvalidStatus) as refused:
            await websockets.connect(url, subprotocols=protocol, origin="http://203.0.113.9")
        assert refused.value.response.status_code == 403
        same = await websockets.connect(
            url, subprotocols=protocol, origin=f"http://127.0.0.1:{classroom.port}"
        )
        await same.close()

    asyncio.run(scenario())


def test_the_patch_point_fails_loudly_if_viser_changes(monkeypatch):
    """If viser stops starting its websockets server the way app/viser_internals/serve.py wraps, the tutor
    refuses to start instead of serving without its frame limit."""
    import jacobian_tutor.app.viser_internals.serve

    monkeypatch.setattr(
        jacobian_tutor.app.viser_internals.serve, "_server_of", lambda handler: None
    )
    server = TutorServer("127.0.0.1", 0, "jacobian-2dof", "planar2")
    with pytest.raises(RuntimeError, match="did not start its websocket server"):
        server.start()
    assert server.server is None  # and the viser server it started was stopped


# -- attack 5: a pass is never lost, a stuck write never freezes anyone ----------------------
def _raw_errors(client: TutorClient) -> list[str]:
    return [
        str(n.get("body", "")) + str(n.get("title", ""))
        for n in client.all_notifications
        if "Error" in str(n.get("body", "")) + str(n.get("title", ""))
    ]


def test_a_locked_database_loses_no_pass_and_freezes_no_one(tmp_path):
    """Attack 5: another process holds the class database locked for longer than SQLite's
    busy timeout. Ada's pass shows and she is told saving is delayed (no raw error); Bob's
    slider answers while the lock is held; once it is released the pass is stored, Ada is
    told, and after rejoining she still has it."""
    from jacobian_tutor.app.progress import BUSY_TIMEOUT

    db = tmp_path / "progress.sqlite3"
    server = start(db)
    locker = sqlite3.connect(db, timeout=1.0, check_same_thread=False)

    async def scenario():
        ada = await join(server.port, CODE, "Ada")
        bob = await join(server.port, CODE, "Bob")
        teacher = await join(server.port, TEACHER, "")
        await bob.wait_for(has_lesson, timeout=30)
        await ada.wait_for(has_lesson, timeout=30)
        await teacher.wait_for(lambda c: "| Bob |" in c.markdown(), timeout=15)
        locker.execute("BEGIN EXCLUSIVE")  # every other connection now waits, then fails
        try:
            from test_classroom import pass_jacobian

            await pass_jacobian(ada)  # the pass shows at once
            await _alive(bob, 33.0)  # Bob is not frozen by Ada's stuck write
            await ada.wait_for(
                lambda c: any("delayed" in str(n.get("title")) for n in c.all_notifications),
                timeout=BUSY_TIMEOUT + 10,
            )
            await _alive(bob, 34.0)
            assert not _raw_errors(ada) and not _raw_errors(bob)
            await teacher.wait_for(lambda c: "database is busy" in c.markdown(), timeout=15)
            assert "Error" not in teacher.markdown()
        finally:
            locker.rollback()
        await ada.wait_for(
            lambda c: any("saved" in str(n.get("title")) for n in c.all_notifications),
            timeout=15,
        )
        await ada.close()
        again = await join(server.port, CODE, "Ada")
        await again.wait_for(one_passed, timeout=30)
        await again.close()
        await bob.close()
        await teacher.close()

    try:
        asyncio.run(scenario())
    finally:
        server.stop()
        locker.close()
    rows = list(csv.DictReader(io.StringIO(ProgressStore(db).export_csv(CODE))))
    assert any(
        r["name"] == "Ada" and r["exercise"] == "jacobian" and r["passed"] == "True" for r in rows
    )


SHM_ATTACK = """
import sys
from jacobian_tutor.app.progress import ProgressStore
path = sys.argv[1]
store = ProgressStore(path)
ada = store.student("Ada", "K7Q2MX")
store.record(ada.token, "jacobian-2dof", "jacobian", True)
open(path + "-shm", "w").close()  # the -shm file lost (truncated) under a running server
store.record(ada.token, "jacobian-2dof", "entries", True)
print(sorted(e for _, e in store.passed(ada.token)))
"""


def test_a_lost_shm_file_does_not_kill_the_server(tmp_path):
    """Attack 5: truncating ``-shm`` under a WAL database kills the process (SIGBUS); the
    store has no ``-shm`` to lose (rollback journal), so both passes are stored."""
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", SHM_ATTACK, str(tmp_path / "p.sqlite3")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, (done.returncode, done.stderr[-500:])
    assert done.stdout.split("\n")[-2] == "['entries', 'jacobian']"


def test_an_unwritable_journal_delays_a_pass_but_never_loses_it(tmp_path):
    """Attack 5: while the journal cannot be created the writer keeps the attempt queued
    (the student still sees it passed) and retries; it is stored once the file system
    lets it, and only then counted as stored."""
    import os
    import time

    from jacobian_tutor.app.classroom import ProgressRecorder
    from jacobian_tutor.app.progress import Attempt

    path = tmp_path / "p.sqlite3"
    store = ProgressStore(path)
    ada = store.student("Ada", CODE)
    recorder = ProgressRecorder(store, ada)
    journal = f"{path}-journal"
    if os.path.exists(journal):
        os.remove(journal)
    os.mkdir(journal)  # the journal lost, and it cannot be created again: writes fail
    try:
        store.submit(Attempt(ada.token, "jacobian-2dof", "jacobian", True, time.time()))
        deadline = time.monotonic() + 10
        while store.writer.failures == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert store.writer.failures > 0 and store.writer.stored == 0
        assert recorder.passed() == {("jacobian-2dof", "jacobian")}  # kept, not yet stored
    finally:
        os.rmdir(journal)
    assert store.flush(timeout=10)
    assert store.writer.stored == 1
    assert ProgressStore(path).passed(ada.token) == {("jacobian-2dof", "jacobian")}


# -- attack 6: guessing the code ---------------------------------------------------------------
def test_wrong_codes_make_the_next_try_wait(classroom):
    """Attack 6: after a few wrong codes a connection's tries are not even checked for a
    while (the right code too), and a new connection from the same address waits too."""
    from test_classroom import PIN

    async def scenario():
        eve = await join(classroom.port, "WRONG0", "Eve")
        await eve.wait_for(lambda c: "not right" in c.markdown())
        for k in range(1, 8):
            await eve.set_value("Class code", f"WRONG{k}")
            await eve.click("Join")
        await eve.wait_for(lambda c: "Too many wrong tries" in c.markdown(), timeout=10)
        await eve.set_value("Class code", CODE)
        await eve.set_value("PIN (4 to 8 digits)", PIN)
        await eve.click("Join")
        await asyncio.sleep(0.5)
        assert not has_lesson(eve) and "Too many wrong tries" in eve.markdown()
        again = await join(classroom.port, CODE, "Eve")  # same address, new connection
        await again.wait_for(lambda c: "Too many wrong tries" in c.markdown(), timeout=10)
        assert not has_lesson(again) and classroom.students() == []
        await eve.close()
        await again.close()

    asyncio.run(scenario())


@pytest.mark.parametrize("weak", ["ABCD", "abcdef", "123456", "password1", "AAAAAA", "robot2026"])
def test_weak_codes_are_refused(tmp_path, weak):
    """Attack 6: --code and --instructor-code refuse short, run, repeated and word codes."""
    from jacobian_tutor.app.cli import class_config, parser
    from jacobian_tutor.lessons.errors import InputError

    db = str(tmp_path / "p.sqlite3")
    for flag in ("--code", "--instructor-code"):
        with pytest.raises(InputError, match="letters or digits|easy to guess"):
            class_config(parser().parse_args(["--db", db, flag, weak]), serve=True)


def test_codes_from_a_file_or_the_environment(tmp_path, monkeypatch):
    """Attack 6: codes need not be on the command line (the process list); generated codes
    are 6 (class) and 10 (instructor) random characters."""
    from jacobian_tutor.app.cli import class_config, parser

    db = str(tmp_path / "p.sqlite3")
    (tmp_path / "teacher.txt").write_text("Q8ZK3WTR7P\n")
    monkeypatch.setenv("JACOBIAN_TUTOR_CODE", "M4X9KQ")
    args = ["--db", db, "--instructor-code-file", str(tmp_path / "teacher.txt")]
    cfg = class_config(parser().parse_args(args), serve=True)
    assert (cfg.class_code, cfg.instructor_code) == ("M4X9KQ", "Q8ZK3WTR7P")
    monkeypatch.delenv("JACOBIAN_TUTOR_CODE")
    cfg = class_config(parser().parse_args(["--db", db]), serve=True)
    assert cfg.class_code is not None and len(cfg.class_code) >= 6
    assert cfg.instructor_code is not None and len(cfg.instructor_code) >= 10


# -- attack 7: identity ------------------------------------------------------------------------
def test_a_name_is_not_enough_to_take_a_students_progress(classroom):
    """Attack 7: a second browser typing Ada's name and the class code, without her PIN,
    does not get in; Ada herself (the PIN) does, from anywhere."""
    from test_classroom import PIN, pass_jacobian

    async def scenario():
        ada = await join(classroom.port, CODE, "Ada")
        await pass_jacobian(ada)
        await ada.close()
        eve = await TutorClient.connect(classroom.port)
        await eve.wait_for(lambda c: c.find_gui("Join") is not None, timeout=30)
        await eve.set_value("Class code", CODE)
        await eve.set_value("Your name", "Ada")
        await eve.set_value("PIN (4 to 8 digits)", "1357")
        await eve.click("Join")
        await eve.wait_for(lambda c: "that name is taken" in c.markdown(), timeout=10)
        assert not has_lesson(eve) and classroom.students() == []
        back = await join(classroom.port, CODE, "Ada")  # her PIN
        await back.wait_for(one_passed, timeout=30)
        assert PIN not in classroom.config.store.export_csv(CODE)
        await eve.close()
        await back.close()

    asyncio.run(scenario())


def test_two_live_sessions_with_one_name_are_both_listed(classroom):
    """Attack 7: Ada on two laptops shows as two rows on the dashboard, not one."""

    async def scenario():
        one = await join(classroom.port, CODE, "Ada")
        two = await join(classroom.port, CODE, "Ada")
        await one.wait_for(has_lesson, timeout=30)
        await two.wait_for(has_lesson, timeout=30)
        teacher = await join(classroom.port, TEACHER, "")
        await teacher.wait_for(lambda c: "2 student(s) connected" in c.markdown(), timeout=15)
        rows = [line for line in teacher.markdown().splitlines() if line.startswith("| Ada")]
        assert len(rows) == 2 and all(r.startswith("| Ada (open 2 times) |") for r in rows)
        for c in (one, two, teacher):
            await c.close()

    asyncio.run(scenario())


def test_an_open_class_is_kept_apart_from_the_local_tutor_and_has_a_dashboard(tmp_path):
    """Attack 7: in a --no-code class a student named "you" does not share the local
    single-user's progress in the same database, and the instructor code opens the
    dashboard (the code field is there for instructors)."""
    from jacobian_tutor.app.classroom import LOCAL_STUDENT

    db = tmp_path / "progress.sqlite3"
    store = ProgressStore(db)
    local = store.student(*LOCAL_STUDENT)
    store.record(local.token, "jacobian-2dof", "jacobian", True)
    config = ClassConfig(store, None, TEACHER, ask_name=True)
    server = TutorServer("127.0.0.1", 0, "jacobian-2dof", "planar2", config=config)
    server.start()

    async def scenario():
        you = await join(server.port, "", "you")
        await you.wait_for(
            lambda c: re.search(r"\b0 of \d+ checks passed", c.markdown()) is not None, timeout=30
        )
        (session,) = server.students()
        assert session.progress.student is not None
        assert session.progress.student.token != local.token
        teacher = await join(server.port, TEACHER, "")
        await teacher.wait_for(lambda c: "| you |" in c.markdown(), timeout=15)
        await you.close()
        await teacher.close()

    try:
        asyncio.run(scenario())
    finally:
        server.stop()
