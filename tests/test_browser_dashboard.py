"""The instructor's dashboard in Chromium with two students: the masked PIN, the hidden
resume field and a reload that returns the student to their lesson (in Chromium), then the
dashboard with a stuck student, the class's questions and the concept check's gain
(screenshot in tmp_path). The two students on the dashboard are websocket clients
(tests/wsclient.py): three software-rendered 3-D pages at once are too slow on a loaded
2-core machine."""

from __future__ import annotations

import asyncio
import threading

import pytest
from browser_support import SentFrames, shots
from test_classroom import has_lesson
from test_classroom import join as ws_join

from jacobian_tutor.app.classroom.concept import POST, PRE, load_check
from jacobian_tutor.app.progress import ProgressStore

pytestmark = [pytest.mark.browser, pytest.mark.timeout(900)]

CODE, TEACHER, PIN = "K7Q2MX", "TEACH2026", "2468"
WAIT_MS = 180_000
TALL = {"width": 1400, "height": 1300}


def join(browser, port: int, code: str, name: str = ""):
    page = browser.new_page(viewport=TALL)
    page.set_default_timeout(WAIT_MS)
    sent = SentFrames(page)
    page.goto(f"http://127.0.0.1:{port}/")
    page.get_by_text("Connected").first.wait_for()
    page.get_by_role("button", name="Join").wait_for()
    boxes = page.get_by_role("textbox")
    sent.fill(boxes.nth(0), code)
    if name:
        sent.fill(boxes.nth(1), name)
        sent.fill(page.locator("input[type=password]"), PIN)  # masked
    page.get_by_role("button", name="Join").click()
    return page


class Students:
    """Websocket students kept connected by a loop in a thread."""

    def __init__(self) -> None:
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self.thread.start()
        self.clients: list = []

    def run(self, coro, timeout: float = 180.0):
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(timeout)

    def join(self, port: int, name: str):
        """Join as ``name`` and wait until the lesson is built (the student is in)."""
        client = self.run(ws_join(port, CODE, name))
        self.clients.append(client)
        try:
            self.run(client.wait_for(has_lesson, timeout=120))
        except TimeoutError:
            raise AssertionError(f"{name} did not get in: {client.markdown()}") from None
        return client

    def close(self) -> None:
        for c in self.clients:
            self.run(c.close())
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(timeout=10)


def test_dashboard_with_two_students_in_chromium(browser, tmp_path):
    """In Chromium the PIN input is a password field and the resume field is hidden; a
    joined student who reloads is back in the lesson with no form. With two students (one
    with three wrong answers, one right at the first try, both through the concept check)
    the dashboard shows STUCK, the question's 50 % right at the first try and ⟨g⟩, and no
    internal id."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout
    from playwright.sync_api import expect

    db = tmp_path / "progress.sqlite3"
    proc, port = shots.start_server(
        "--code", CODE, "--instructor-code", TEACHER, "--db", str(db), "--concept-check",
        base=("serve", "--workers", "1", "--host", "127.0.0.1", "--port", "0"),
    )  # fmt: skip
    check = load_check()
    students = Students()
    try:
        ada = browser.new_page(viewport=TALL)
        ada.set_default_timeout(WAIT_MS)
        ada.goto(f"http://127.0.0.1:{port}/")
        ada.get_by_role("button", name="Join").wait_for()
        ada.locator("input[type=password]").wait_for()  # the PIN, masked by the page script
        # code, name and PIN (Playwright counts a password input as a textbox): the resume
        # field is hidden
        expect(ada.get_by_role("textbox")).to_have_count(3)
        ada.close()
        ada = join(browser, port, CODE, "Ada Lovelace")
        ada.get_by_text("Concept check (before the lessons)").first.wait_for()
        ada.get_by_role("button", name="Join").wait_for(state="detached")
        ada.reload()  # the tab keeps its resume key: back in the lesson, no form
        ada.get_by_text("Concept check (before the lessons)").first.wait_for()
        ada.get_by_role("slider").first.wait_for()  # the lesson is built
        assert ada.get_by_role("button", name="Join").count() == 0
        ada.close()

        students.join(port, "Ada Lovelace")
        students.join(port, "Bob")
        store = ProgressStore(db)  # their answers, as their sessions would store them
        tokens = {n: store.student(n, CODE).token for n in ("Ada Lovelace", "Bob")}
        for _ in range(3):
            store.record(tokens["Bob"], "jacobian-2dof", "jacobian", False)
        store.record(tokens["Ada Lovelace"], "jacobian-2dof", "jacobian", True)
        for name, token in tokens.items():
            for j, item in enumerate(check.items):
                store.record(token, PRE, item.id, j % 3 == 0)
                store.record(token, POST, item.id, j % 3 != 1 or name == "Bob")
        store.close()

        teacher = join(browser, port, TEACHER)
        teacher.get_by_text("Instructor dashboard").first.wait_for()
        try:
            teacher.get_by_text("STUCK").first.wait_for()
        except PlaywrightTimeout:
            teacher.screenshot(path=str(tmp_path / "dashboard-not-stuck.png"))
            raise
        body = teacher.inner_text("body")
        assert "2 student(s) connected" in body and "1 stuck" in body
        assert "3 wrong in a row on jacobian" in body and "50 % (1)" in body
        assert "Normalized gain ⟨g⟩" in body and "backend" not in body
        shots.settle(teacher)
        shot = tmp_path / "dashboard.png"
        teacher.screenshot(path=str(shot))
        assert shot.stat().st_size > 40_000
        teacher.close()
    finally:
        students.close()
        shots.stop_server(proc)
