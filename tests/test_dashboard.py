"""The instructor's dashboard: attempts, first tries, who is stuck, which questions failed,
the CSV download, and no internal ids (derived from stored attempts; no browser)."""

from __future__ import annotations

import asyncio
import csv
import io
import re

import pytest
from test_classroom import CODE, TEACHER, has_lesson, join, one_passed, pass_jacobian
from wsclient import TutorClient

from jacobian_tutor.app.classroom import ClassConfig, stats, tables
from jacobian_tutor.app.classroom.export import class_csv
from jacobian_tutor.app.progress import ProgressStore, Tried, WrongPin
from jacobian_tutor.app.progress.pins import NAME_FREE_TRIES
from jacobian_tutor.app.server import TutorServer

pytestmark = pytest.mark.timeout(180)

WRONG = {
    "J[1,1] = ∂x/∂θ1": "l1*cos(t1)",
    "J[1,2] = ∂x/∂θ2": "0",
    "J[2,1] = ∂y/∂θ1": "0",
    "J[2,2] = ∂y/∂θ2": "0",
}


def tried(name: str, lesson: str, exercise: str, passed: bool, t: float) -> Tried:
    return Tried(f"tok-{name}", name, lesson, exercise, passed, t)


ROWS = [
    tried("Ada", "l1", "q1", True, 1.0),  # right at the first try
    tried("Bob", "l1", "q1", False, 2.0),
    tried("Bob", "l1", "q1", False, 3.0),
    tried("Bob", "l1", "q1", True, 4.0),  # third try
    tried("Bob", "l1", "q2", False, 5.0),
    tried("Bob", "l1", "q2", False, 6.0),
    tried("Bob", "l2", "q3", False, 7.0),  # three wrong in a row since the last pass
    tried("Ada", "concept-check/pre", "item-a", False, 8.0),  # not an exercise
]


def test_records_attempts_first_try_and_wrong_in_a_row():
    """Per student and question: attempts (rows), first try right or wrong, passed; the
    wrong rows since the last pass; concept-check answers are not exercises."""
    recs = stats.records(ROWS)
    ada, bob = recs["tok-Ada"], recs["tok-Bob"]
    assert list(ada.questions) == [("l1", "q1")]
    assert (ada.attempts, ada.first_right, ada.first_wrong, ada.wrong_in_a_row) == (1, 1, 0, 0)
    q1 = bob.questions[("l1", "q1")]
    assert (q1.attempts, q1.first_right, q1.passed) == (3, False, True)
    assert (bob.attempts, bob.first_right, bob.first_wrong) == (6, 0, 3)
    assert (bob.wrong_in_a_row, bob.last_wrong, bob.last_pass) == (3, ("l2", "q3"), 4.0)


def test_stuck_by_wrong_answers_or_by_time():
    """Stuck: STUCK_WRONG wrong in a row, or STUCK_IDLE seconds in a lesson without a pass
    (counted from the later of the last pass and the moment seen in this lesson)."""
    recs = stats.records(ROWS)
    assert stats.stuck_reason(recs["tok-Bob"], since=0.0, now=10.0) == "3 wrong in a row on q3"
    ada = recs["tok-Ada"]
    assert stats.stuck_reason(ada, since=0.0, now=10.0) is None
    late = 1.0 + stats.STUCK_IDLE
    assert stats.stuck_reason(ada, since=0.0, now=late - 0.5) is None
    assert stats.stuck_reason(ada, since=0.0, now=late + 60) == "no progress for 6 min"
    assert stats.stuck_reason(ada, since=late, now=late + 60) is None  # just moved lesson
    assert stats.stuck_reason(None, since=0.0, now=late) is not None  # never answered


def test_class_questions_share_right_at_first_try_sortable():
    """Per question: students who tried, the share right at the first try; the default
    order puts the ideas that failed first, and every sort is offered."""
    qs = stats.class_questions(stats.records(ROWS).values())
    assert [(q.exercise, q.students, q.first_right, round(q.share)) for q in qs] == [
        ("q2", 1, 0, 0),
        ("q3", 1, 0, 0),
        ("q1", 2, 1, 50),
    ]
    by_attempts = stats.class_questions(
        stats.records(ROWS).values(), "attempts per student (most first)"
    )
    # q2: 2 attempts by 1 student, q1: 4 by 2 (a tie at 2.0: the lower share first), q3: 1
    assert [q.exercise for q in by_attempts] == ["q2", "q1", "q3"]
    assert [
        q.exercise
        for q in stats.class_questions(stats.records(ROWS).values(), "lesson and question")
    ] == ["q1", "q2", "q3"]


def test_tables_show_no_internal_ids_and_highlight_the_stuck():
    """The students' table lists the stuck first with a highlighted STUCK and the reason,
    merges a student's tabs, escapes names, and never shows a token or backend id."""
    recs = stats.records(ROWS)
    rows = [
        tables.Row("Ada", "l1", 1, 2, recs["tok-Ada"], None),
        tables.Row("Bob <b>", "l2", 0, 1, recs["tok-Bob"], "3 wrong in a row on q3", tabs=2),
    ]
    md = tables.students_table(rows)
    assert md.index("Bob") < md.index("Ada") and "**1 stuck**" in md
    assert (
        tables.STUCK_MARK in md
        and "3 wrong in a row on q3" in md
        and "Bob &#60;b&#62; (open 2 times)" in md
    )
    assert "<b>" not in md and "tok-" not in md and "backend" not in md
    assert "**2 student(s) connected on 3 backends**" in tables.students_table(rows, backends=3)
    assert "| 6 | 0 / 3 | 3 |" in md  # Bob: attempts, first try right / wrong, wrong in a row
    detail = tables.detail_table(list(recs.values()))
    assert detail.count("\n") == 2 + 3  # header, rule, Ada q1, Bob q1..q3 (one line each)
    assert "tok-" not in tables.questions_table(stats.class_questions(recs.values()))


def test_csv_has_attempts_first_tries_and_every_attempt():
    """The CSV holds per student and question the attempts and first try, per question the
    share right at the first try, and every attempt with its time; names are safe cells."""
    rows = [*ROWS, tried("=cmd", "l1", "q1", True, 9.0)]
    text = class_csv(rows)
    blocks = {
        b.splitlines()[0]: list(csv.reader(io.StringIO(b))) for b in text.strip().split("\r\n\r\n")
    }
    per = blocks["# Students and questions"]
    assert per[1] == ["name", "lesson", "question", "attempts", "first_try_right", "passed"]
    assert ["Bob", "l1", "q1", "3", "False", "True"] in per and [
        "'=cmd",
        "l1",
        "q1",
        "1",
        "True",
        "True",
    ] in per
    across = blocks["# Questions across the class"]
    assert ["l1", "q1", "3", "2", "66.7", "5", "3"] in across
    attempts = blocks["# Attempts"]
    assert len(attempts) == 2 + len(rows) and attempts[2][:4] == ["Ada", "l1", "q1", "True"]
    assert "tok-" not in text


def start(tmp_path, **config) -> TutorServer:
    cfg = ClassConfig(ProgressStore(tmp_path / "p.sqlite3"), CODE, TEACHER, ask_name=True, **config)
    server = TutorServer("127.0.0.1", 0, "jacobian-2dof", "planar2", config=cfg)
    server.start()
    return server


async def answer_wrong(client: TutorClient, times: int) -> None:
    """Check ``times`` different wrong Jacobians (each a new verdict: a stored attempt)."""
    await client.wait_for(lambda c: c.find_gui("Check my Jacobian") is not None, timeout=30)
    for k in range(times):
        for label, value in WRONG.items():
            await client.set_value(label, f"{value} + {k + 1}")
        await client.click("Check my Jacobian")
        await asyncio.sleep(0.4)


def test_dashboard_live_stuck_first_tries_download_and_no_ids(tmp_path):
    """Two students in Chromium's place: one right at the first try, one wrong three times;
    the dashboard flags the second STUCK, shows the question's 50 % right at first try, and
    Download sends the CSV to save at once; a reloaded student or dashboard adds no id column."""
    server = start(tmp_path)

    async def scenario() -> None:
        ada = await join(server.port, CODE, "Ada")
        bob = await join(server.port, CODE, "Bob")
        teacher = await join(server.port, TEACHER, "")
        await pass_jacobian(ada)
        await answer_wrong(bob, 3)
        await teacher.wait_for(lambda c: tables.STUCK_MARK in c.markdown(), timeout=15)
        md = teacher.markdown()
        assert "3 wrong in a row on jacobian" in md and "**1 stuck**" in md
        assert md.index("Bob") < md.index("Ada")  # the stuck first
        await pass_jacobian(bob)  # passes at last: no longer stuck
        await teacher.wait_for(lambda c: tables.STUCK_MARK not in c.markdown(), timeout=15)
        md = teacher.markdown()
        assert "| jacobian-2dof | jacobian | 2 | 50 % (1) |" in md
        assert re.search(r"\| Bob \| jacobian-2dof \| 1 of \d+ \| 4 \| 0 / 1 \| 0 \|", md), md
        await bob.close()
        bob = await join(server.port, CODE, "Bob")  # a reload: a new connection
        await bob.wait_for(has_lesson, timeout=30)
        teacher2 = await join(server.port, TEACHER, "")  # a reloaded dashboard
        await teacher2.wait_for(lambda c: "Bob" in c.markdown(), timeout=15)
        await asyncio.sleep(2.5)  # a refresh after the old connection's row went
        for md in (teacher.markdown(), teacher2.markdown()):
            assert "backend" not in md and not re.search(r"[0-9a-f]{8}-\d+", md)
            assert "tok" not in md and "open 2 times" not in md
        await teacher.click("Download progress (CSV)")
        await teacher.wait_for(
            lambda c: any(d["content"] for d in c.downloads.values()), timeout=10
        )
        (download,) = teacher.downloads.values()
        assert download["save_immediately"] and download["filename"].endswith(".csv")
        assert download["mime_type"] == "text/csv"
        text = download["content"].decode()
        assert (
            "# Students and questions" in text and "Bob,jacobian-2dof,jacobian,4,False,True" in text
        )
        await teacher.wait_for(lambda c: "Downloaded progress-" in c.markdown(), timeout=10)
        for c in (ada, bob, teacher, teacher2):
            await c.close()

    try:
        asyncio.run(scenario())
    finally:
        server.stop()


async def join_with_pin(port: int, name: str, pin: str) -> TutorClient:
    """A student's join with their own PIN (``join`` types every test student's PIN)."""
    client = await TutorClient.connect(port)
    await client.wait_for(lambda c: c.find_gui("Join") is not None, timeout=30)
    await client.set_value("Class code", CODE)
    await client.set_value("Your name", name)
    await client.set_value("PIN (4 to 8 digits)", pin)
    await client.click("Join")
    return client


def test_the_instructor_resets_a_forgotten_pin(tmp_path):
    """Ada forgets her PIN: a wrong one is refused; the instructor picks her on the
    dashboard and presses Reset PIN; her next join's PIN becomes hers, with her progress;
    the old PIN no longer opens it, and only the class's names are offered. Her name,
    locked by wrong PINs, is listed on the dashboard until the reset clears the wait."""
    server = start(tmp_path)
    store = server.config.store
    assert store is not None
    store.student("Zed", "OTHER-CLASS", pin="1111")  # another class's name is not offered

    async def scenario() -> None:
        ada = await join(server.port, CODE, "Ada")  # PIN 2468
        await pass_jacobian(ada)
        await ada.close()
        again = await join_with_pin(server.port, "Ada", "1357")  # forgotten
        await again.wait_for(lambda c: "that name is taken" in c.markdown(), timeout=15)
        assert not has_lesson(again)
        await again.close()
        for guess in range(NAME_FREE_TRIES):  # she keeps guessing: the name is locked
            with pytest.raises(WrongPin):
                store.student("Ada", CODE, pin=f"{3000 + guess}")

        teacher = await join(server.port, TEACHER, "")
        await teacher.wait_for(
            lambda c: "Ada" in getattr(c.find_gui("Student"), "props", {}).get("options", ()), 15
        )
        assert teacher.gui_by_label("Student").props["options"] == ["(choose a student)", "Ada"]
        await teacher.click("Reset PIN")  # nobody picked: nothing happens
        await teacher.wait_for(lambda c: "Choose a student first." in c.markdown(), timeout=10)
        await teacher.set_value("Student", "Ada")
        locked = f"Ada ({NAME_FREE_TRIES + 1} wrong PINs"
        assert "**Locked names**" in teacher.markdown() and locked in teacher.markdown()
        await teacher.click("Reset PIN")
        await teacher.wait_for(lambda c: "Ada's PIN is reset" in c.markdown(), timeout=10)
        await teacher.wait_for(lambda c: "Locked names" not in c.markdown(), timeout=10)

        back = await join_with_pin(server.port, "Ada", "1357")
        await back.wait_for(has_lesson, timeout=30)
        await back.wait_for(one_passed, timeout=15)  # her pass is still hers
        await back.close()
        await teacher.close()

    try:
        asyncio.run(scenario())
        assert store.student("Ada", CODE, pin="1357").name == "Ada"
        with pytest.raises(WrongPin):
            store.student("Ada", CODE, pin="2468")  # the old PIN opens it no more
    finally:
        server.stop()
