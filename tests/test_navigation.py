"""Navigation keeps the student's place (issue 23, item 3), without a browser: a new lesson
opens at its top, a reload of a local tutor's page returns to the lesson and robot it was
in, the picker's "All lessons" marks the lessons with passed checks.

(In Chromium, as a student does it: ``tests/test_browser_navigation.py``.)
"""

from __future__ import annotations

from typing import Any

import pytest
import viser
from app_fixtures import FixtureLesson
from test_renderer import FakeClient, ManualScheduler, fire

from jacobian_tutor.app.arms import SharedRobots
from jacobian_tutor.app.classroom import ClassConfig
from jacobian_tutor.app.gui import catalog_markdown
from jacobian_tutor.app.place import parse_place
from jacobian_tutor.app.progress import ProgressStore
from jacobian_tutor.app.session import Session
from jacobian_tutor.app.viser_internals.navigation import (
    NO_PLACE,
    PLACE_KEY,
    PLACE_LABEL,
    keep_place_script,
    offer_place_script,
    top_script,
)
from jacobian_tutor.lessons.catalog import Registry

pytestmark = pytest.mark.timeout(120)

OTHER = "jacobian-2dof"  # a real lesson beside the fixture (planar2 only)


@pytest.fixture
def client():
    c = FakeClient()
    yield c
    c.server.stop()


@pytest.fixture(scope="module")
def shared():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield SharedRobots(server.scene)
    server.stop()


@pytest.fixture(scope="module")
def registry():
    return Registry(extra_classes=[FixtureLesson])


def session_on(client: Any, registry: Registry, shared: Any, **kw: Any) -> tuple[Session, Any]:
    scheduler = ManualScheduler()
    session = Session(client, registry, shared, scheduler, FixtureLesson.id, "planar2", **kw)
    scheduler.run(session)  # the picker, the first lesson, its first render
    return session, scheduler


def scripts(client: Any) -> list[str]:
    """The page scripts queued since the last call (RunJavascriptMessage sources)."""
    return [m.source for m in client.take() if type(m).__name__ == "RunJavascriptMessage"]


def pass_the_fixture_check(session: Session, scheduler: Any) -> None:
    session.control("answer", "2")  # the planar 2-link arm's J has rank 2
    session.press("check_rank")
    scheduler.run(session)
    assert session.lesson.passed.get("rank"), session.lesson.feedback


def test_a_new_lesson_opens_at_its_top_a_robot_switch_does_not_scroll(client, registry, shared):
    """Next lesson, the picker and the instructor's "send everyone" all switch through
    ``pick_lesson``: each sends the page the script scrolling to the new lesson's heading.
    The first lesson (the page is at its top) and a robot switch (the student is at the
    picker) send none."""
    session, scheduler = session_on(client, registry, shared)
    assert not any("__jacobianTutorTop" in s for s in scripts(client))
    session.pick_lesson(OTHER)
    scheduler.run(session)
    title = registry.get(OTHER).title
    assert session.lesson_id == OTHER
    assert top_script(title) in scripts(client)
    session.pick_lesson(FixtureLesson.id)
    scheduler.run(session)
    assert top_script(FixtureLesson.title) in scripts(client)
    session.pick_robot("panda")
    scheduler.run(session)
    assert session.robot_name == "panda"
    assert not any("__jacobianTutorTop" in s for s in scripts(client))


def test_the_top_script_names_the_title_as_a_json_string():
    """The title reaches the page as data: quotes and a closing tag cannot end the string."""
    script = top_script('Why "this" </script> works')
    assert '"Why \\"this\\" </script> works"' in script
    assert "scrollTop = 0" in script and "getClientRects" in script


def test_a_reload_returns_a_local_student_to_their_lesson_and_robot(client, registry, shared):
    """The page keeps ``lesson robot`` after each switch; the next page (a new client, a
    new session) types it into the hidden input, and the session goes there."""
    first, scheduler = session_on(client, registry, shared)
    first.pick_lesson(FixtureLesson.id)
    first.pick_robot("panda")
    scheduler.run(first)
    kept = scripts(client)
    assert keep_place_script(FixtureLesson.id, "panda") in kept
    assert PLACE_KEY in keep_place_script(FixtureLesson.id, "panda")
    first.close()

    reload, scheduler = session_on(client, registry, shared)  # starts where the server says
    assert (reload.lesson_id, reload.robot_name) == (FixtureLesson.id, "planar2")
    assert reload.place is not None and reload.place.gui_place.label == PLACE_LABEL
    assert offer_place_script() in [m.source for m in client.messages if hasattr(m, "source")]
    handle = reload.place.gui_place
    fire(handle, f"{FixtureLesson.id} panda")
    scheduler.run(reload)
    assert (reload.lesson_id, reload.robot_name) == (FixtureLesson.id, "panda")
    assert handle.visible is False  # one answer per page
    fire(handle, f"{OTHER} planar2")  # a second answer changes nothing
    scheduler.run(reload)
    assert reload.lesson_id == FixtureLesson.id


@pytest.mark.parametrize(
    "text",
    [NO_PLACE, "", "nope planar2", f"{FixtureLesson.id} ur99", f"{OTHER} panda", "a b c", 42,
     f"{OTHER} planar2" + " " * 300],
)  # fmt: skip
def test_a_place_the_server_does_not_offer_is_ignored(client, registry, shared, text):
    """No place kept, an unknown lesson or robot, a robot the lesson lacks, junk: the
    student stays in the first lesson and the input is hidden."""
    session, scheduler = session_on(client, registry, shared)
    handle = session.place.gui_place
    fire(handle, text)
    scheduler.run(session)
    assert (session.lesson_id, session.robot_name) == (FixtureLesson.id, "planar2")
    assert handle.visible is False and session.place.offered is None


def test_the_offer_reads_the_kept_place_before_the_first_lesson_keeps_its_own():
    """The first lesson's keep-place script runs right after the offer script: the offer
    must read ``sessionStorage`` when it runs, not when the hidden input shows (measured in
    Chromium: read late, a reload typed "jacobian-2dof planar2" and stayed in lesson 1)."""
    script = offer_place_script()
    assert script.index("sessionStorage.getItem") < script.index("new MutationObserver")
    assert script.count("sessionStorage.getItem") == 1


def test_parse_place_checks_lesson_and_robot(registry):
    assert parse_place(f"{OTHER} planar2", registry) == (OTHER, "planar2")
    assert parse_place(f"  {OTHER}   planar2 ", registry) == (OTHER, "planar2")
    assert parse_place(f"{OTHER} planar3", registry) is None
    assert parse_place(None, registry) is None


def test_a_class_keeps_no_place_in_the_page(client, registry, shared):
    """A class student's place is kept by the class (the join form's resume key): no hidden
    input, no place script."""
    scheduler = ManualScheduler()
    config = ClassConfig(class_code="K7Q2MX", ask_name=True)
    session = Session(client, registry, shared, scheduler, FixtureLesson.id, config=config)
    assert session.place is None
    assert not any(PLACE_KEY in s for s in scripts(client))


def catalog_line(session: Session, lesson_id: str) -> str:
    text = session.state.picker.gui_catalog.content
    (line,) = [ln for ln in text.splitlines() if f"**{lesson_id}**" in ln]
    return line


def test_the_picker_marks_lessons_with_passed_checks_in_memory(client, registry, shared):
    """A local student without a progress store: the catalog marks the lesson as soon as a
    check passes ("✓ 1/1": the fixture has one check), and keeps the mark in other lessons."""
    session, scheduler = session_on(client, registry, shared)
    assert "✓" not in session.state.picker.gui_catalog.content
    pass_the_fixture_check(session, scheduler)
    assert "**✓ 1/1** **app-fixture**" in catalog_line(session, FixtureLesson.id)
    session.pick_lesson(OTHER)
    scheduler.run(session)
    assert "✓ 1/1" in catalog_line(session, FixtureLesson.id)
    assert "✓" not in catalog_line(session, OTHER)


def test_the_picker_marks_what_the_store_holds_after_a_reload(client, registry, shared, tmp_path):
    """With a progress store (the local tutor's default), a new page (a reload) marks the
    lessons passed before, read from the store, before any check is passed again."""
    store = ProgressStore(tmp_path / "progress.sqlite3")
    try:
        first, scheduler = session_on(client, registry, shared, config=ClassConfig(store))
        pass_the_fixture_check(first, scheduler)
        first.close()
        assert store.flush(timeout=10)
        reload, scheduler = session_on(client, registry, shared, config=ClassConfig(store))
        reload.pick_lesson(OTHER)  # another lesson: the mark comes from the store
        scheduler.run(reload)
        assert "✓ 1/1" in catalog_line(reload, FixtureLesson.id)
    finally:
        store.close()


def test_catalog_markdown_without_marks_is_unchanged(registry):
    plain = catalog_markdown(registry)
    assert catalog_markdown(registry, {}) == plain and "✓" not in plain
    marked = catalog_markdown(registry, {OTHER: "✓ 2"})
    assert f"**✓ 2** **{OTHER}**" in marked
