"""A reloaded student returns to where they were (the tab's resume key, never the PIN);
the PIN field is masked by the page script; a moved student is told where to."""

from __future__ import annotations

import asyncio
import json
import re
import sqlite3

import pytest
from test_classroom import CODE, PIN, TEACHER, has_lesson, join
from test_dashboard import start
from wsclient import TutorClient

from jacobian_tutor.app.classroom.page import (
    PIN_LABEL,
    RESUME_LABEL,
    STORAGE_KEY,
    join_script,
    keep_key_script,
)
from jacobian_tutor.app.progress import key_hash
from jacobian_tutor.lessons.catalog import Registry

pytestmark = pytest.mark.timeout(180)

KEPT = re.compile(r"sessionStorage\.setItem\(\"" + STORAGE_KEY + r"\", \"([A-Za-z0-9_-]+)\"\)")


def kept_key(client: TutorClient) -> str | None:
    """The resume key the server asked this tab to keep (the latest), if any."""
    found = [m.group(1) for s in client.scripts if (m := KEPT.search(s))]
    return found[-1] if found else None


async def reload_with(port: int, key: str) -> TutorClient:
    """A reloaded tab: a new connection whose page script types the kept key."""
    client = await TutorClient.connect(port)
    await client.wait_for(lambda c: c.find_gui(RESUME_LABEL) is not None)
    assert join_script() in client.scripts  # the page script came with the form
    await client.set_value(RESUME_LABEL, key)
    return client


async def placed(server, name: str, lesson: str, timeout: float = 30.0) -> None:
    """Wait until the store has ``name``'s place as ``lesson`` (a class-sync beat wrote it)."""
    store = server.config.store
    token = store.student(name, CODE, pin=PIN).token
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout
    while store.last_place(token) != lesson:
        assert loop.time() < deadline, f"{name}'s place is {store.last_place(token)!r}"
        await asyncio.sleep(0.2)


def test_page_script_masks_the_pin_and_keeps_the_key_in_the_tab():
    """The join script makes the PIN input a password field and types the tab's key into
    the (hidden) resume field; the key lives in sessionStorage (the tab), never localStorage."""
    js = join_script()
    assert json.dumps(PIN_LABEL) in js and 'pin.type = "password"' in js
    assert json.dumps(RESUME_LABEL) in js and "sessionStorage.getItem" in js
    assert "localStorage" not in js and "localStorage" not in keep_key_script("k")
    assert keep_key_script(None) == f'window.sessionStorage.removeItem("{STORAGE_KEY}");'


def test_reload_returns_to_the_lesson_where_the_student_was(tmp_path):
    """After a join the tab keeps a key (not the PIN; the file holds only its hash); the
    class is sent to another lesson, the student is told its title; a reload with the key
    lands in that lesson with no form and the student's progress; a wrong key changes
    nothing, is forgotten by the tab, and shows the form."""
    server = start(tmp_path)
    title = Registry().get("manipulability").title

    async def scenario() -> str:
        ada = await join(server.port, CODE, "Ada")
        await ada.wait_for(has_lesson, timeout=30)
        await ada.wait_for(lambda c: kept_key(c) is not None)
        key = kept_key(ada)
        assert key is not None and PIN not in key
        teacher = await join(server.port, TEACHER, "")
        await teacher.wait_for(lambda c: "Ada" in c.markdown(), timeout=15)
        await teacher.set_value("Lesson", "manipulability")
        await teacher.click("Send everyone to this lesson")
        note = f"Your instructor moved the class to {title}."
        await ada.wait_for(lambda c: any(n.get("body") == note for n in c.all_notifications))
        await ada.wait_for(lambda c: f"## {title}" in c.markdown(), timeout=30)
        await placed(server, "Ada", "manipulability")  # a class-sync beat records it
        await ada.close()

        back = await reload_with(server.port, key)
        await back.wait_for(lambda c: f"## {title}" in c.markdown(), timeout=30)
        assert back.find_gui("Join") is None and back.find_gui(PIN_LABEL) is None
        (session,) = [s for s in server.students() if s.display_name == "Ada"]
        assert session.lesson_id == "manipulability"

        stranger = await reload_with(server.port, key[:-2] + ("AA" if key[-2:] != "AA" else "BB"))
        await stranger.wait_for(lambda c: any("removeItem" in s for s in c.scripts))
        await asyncio.sleep(0.3)
        assert stranger.find_gui("Join") is not None and not has_lesson(stranger)
        assert [s.display_name for s in server.students()] == ["Ada"]
        for c in (back, stranger, teacher):
            await c.close()
        return key

    try:
        key = asyncio.run(scenario())
    finally:
        server.stop()
    with sqlite3.connect(tmp_path / "p.sqlite3") as db:
        stored = db.execute("SELECT key_hash, lesson FROM resume").fetchall()
    assert len(stored) == 1 and stored[0][1] == "manipulability"
    assert stored[0][0] == key_hash(key) != key


def test_a_returning_student_lands_where_they_last_were(tmp_path):
    """Name and PIN in a new tab (no key) land the student in their last lesson, not in
    the server's first one."""
    server = start(tmp_path)

    async def scenario() -> None:
        ada = await join(server.port, CODE, "Ada")
        await ada.wait_for(has_lesson, timeout=30)
        (session,) = server.students()
        session.pick_lesson("nullspace")
        await placed(server, "Ada", "nullspace")  # a beat records the place
        await ada.close()
        again = await join(server.port, CODE, "Ada")
        await again.wait_for(
            lambda c: any(s.lesson_id == "nullspace" for s in server.students()), timeout=30
        )
        await again.close()

    try:
        asyncio.run(scenario())
    finally:
        server.stop()


def test_resume_key_is_hashed(tmp_path):
    """The key the tab keeps is not what the file stores (SHA-256 of it)."""
    assert key_hash("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
