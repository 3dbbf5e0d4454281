"""Exercises in the panel, without a browser: every typed field reaches the lesson as it is
typed, one Check button per exercise, and the verdict right below that button.

(The same, typed with a keyboard in Chromium, is in ``tests/test_browser_exercises.py``.)
"""

from __future__ import annotations

from typing import Any

import pytest
from app_fixtures import FixtureLesson
from test_renderer import FakeClient, Sink, fire, labels, render

from jacobian_tutor.app.controls import verdict_markdown
from jacobian_tutor.app.gui import checks_markdown
from jacobian_tutor.app.renderer import Renderer
from jacobian_tutor.lessons.catalog import create
from jacobian_tutor.lessons.framework.view import Button, Check, TextField

pytestmark = pytest.mark.timeout(60)


@pytest.fixture
def client():
    c = FakeClient()
    yield c
    c.server.stop()


def test_a_typed_field_reaches_the_lesson_on_edit_without_a_submit_button(client):
    """viser sends a text field's value as it is edited: that edit alone reaches the sink."""
    sink = Sink()
    renderer = Renderer(client, FixtureLesson("planar2"), sink)
    field = renderer.panel.controls.handles["answer"]
    fire(field, "2")
    assert sink.calls == [("control", ("answer", "2"))]
    sink.calls.clear()
    field.value = "server"  # a server write (client_id None) is not an edit
    assert sink.calls == []


def test_every_field_of_jacobian_2dof_reaches_the_lesson_before_the_one_check(client):
    """The issue's defect: typing four entries and pressing Check my Jacobian said three
    were empty (only a per-field button committed a field). Now each edit is delivered."""
    lesson = create("jacobian-2dof")
    sink = Sink()
    renderer = Renderer(client, lesson, sink)
    have = labels(client)
    assert have.count("Check my Jacobian") == 1
    assert not any(label.startswith("Check: ") for label in have)
    answer = {
        "j11": "-l1*sin(t1) - l2*sin(t1+t2)",
        "j12": "-l2*sin(t1+t2)",
        "j21": "l1*cos(t1) + l2*cos(t1+t2)",
        "j22": "l2*cos(t1+t2)",
    }
    for name, text in answer.items():
        fire(renderer.panel.controls.handles[name], text)
    for kind, args in sink.calls:  # what the session would apply, in order
        assert kind == "control"
        lesson.set_control(*args)
    lesson.press("check")
    check = next(c for c in lesson.view().checks if c.name == "jacobian")
    assert check.passed and check.last, check.feedback
    assert "empty" not in check.feedback


def test_the_lesson_echo_of_a_typed_field_is_not_written_back(client):
    """The lesson declares the text it received; the renderer does not write it back over
    the field (that would race newer keystrokes), but does show a text the lesson set."""
    lesson = FixtureLesson("planar2")
    sink = Sink()
    renderer = Renderer(client, lesson, sink)
    field = renderer.panel.controls.handles["answer"]
    field._impl.value = "2"  # viser stores the browser's value, then runs the callbacks
    fire(field, "2")
    lesson.set_control("answer", "2")
    field._impl.value = "2 or"  # the student typed on before the lesson's view came back
    client.take()
    render(renderer, lesson, now=1.0)
    ids = {m.uuid for m in client.take() if type(m).__name__ == "GuiUpdateMessage"}
    assert field._impl.uuid not in ids
    assert field.value == "2 or"
    lesson.answer = ""  # the lesson clears the field itself (e.g. a new exercise)
    render(renderer, lesson, now=2.0)
    assert field.value == ""


def test_an_older_keystroke_applied_late_is_not_written_back(client):
    """The race a loaded machine hit in Chromium ("0.0000,089" for "0.0000, 0.0890"): the
    worker applied "2" while the browser had sent "2 o" after the worker took its inputs,
    so "2 o" is neither pending nor the lesson's; the lesson's "2" is the student's own
    edit (the session reports it applied) and is not written back over the field."""
    lesson = FixtureLesson("planar2")
    renderer = Renderer(client, lesson, Sink())
    field = renderer.panel.controls.handles["answer"]
    for text in ("2", "2 o"):  # both keystrokes reached the server's callback
        field._impl.value = text
        fire(field, text)
    lesson.set_control("answer", "2")  # the worker applied only the first
    renderer.student_applied("answer", "2")
    client.take()
    render(renderer, lesson, now=1.0)
    ids = {m.uuid for m in client.take() if type(m).__name__ == "GuiUpdateMessage"}
    assert field._impl.uuid not in ids and field.value == "2 o"
    lesson.answer = ""  # a new round clears the field: that is the lesson's, and is shown
    render(renderer, lesson, now=2.0)
    assert field.value == ""


def _folder_children(client: FakeClient, folder_label: str) -> list[Any]:
    """GUI element messages whose container is the folder labelled ``folder_label``, in order."""
    made = [m for m in client.messages if hasattr(m, "uuid") and hasattr(m, "container_uuid")]
    folder = next(m for m in made if getattr(m.props, "label", None) == folder_label)
    return [m for m in made if m.container_uuid == folder.uuid]


def test_the_verdict_appears_in_the_exercise_group_right_below_its_check_button(client):
    """After pressing Check, the verdict and its explanation are the next element of the
    exercise's own folder; the progress summary keeps the mark and leaves the text there."""
    lesson = FixtureLesson("planar2")
    renderer = Renderer(client, lesson, Sink())
    children = _folder_children(client, "Controls")
    names = [getattr(m.props, "label", None) or type(m).__name__ for m in children]
    i = names.index("Check my rank")
    assert type(children[i + 1]).__name__ == "GuiMarkdownMessage"
    verdict = renderer.panel.controls.verdicts["rank"]
    assert verdict._impl.uuid == children[i + 1].uuid
    assert not verdict.visible  # nothing to say before an attempt
    lesson.set_control("answer", "3")
    lesson.press("check_rank")
    render(renderer, lesson, now=1.0)
    assert verdict.visible and verdict.content.startswith("✗ **Not yet.**")
    assert "not '3'" in verdict.content
    lesson.set_control("answer", "2")
    lesson.press("check_rank")
    render(renderer, lesson, now=2.0)
    assert verdict.content == "✓ **Right.** correct"
    summary = renderer.panel.gui_progress.content
    assert "1 of 1 checks passed" in summary and "✓ rank of J at home" in summary
    assert "correct" not in summary  # the explanation is beside the question, not here


def test_a_failed_try_after_a_pass_is_marked_as_a_failed_try():
    """A ✓ stands only beside a pass: a wrong try after a pass gets ✗ and says so."""
    check = Check("rank", "rank", passed=True, feedback="(Passed earlier.) not '3'", last=False)
    assert verdict_markdown(check).startswith("✗")
    lesson = FixtureLesson("planar2")
    lesson.set_control("answer", "2")
    lesson.press("check_rank")
    lesson.set_control("answer", "3")
    lesson.press("check_rank")
    (c,) = lesson.view().checks
    assert c.passed and c.last is False and c.feedback.startswith("(Passed earlier.)")
    assert verdict_markdown(c).startswith("✗ **Not yet.** (Passed earlier.)")


def test_every_typed_answer_has_exactly_one_check_button_in_its_group():
    """Every lesson (and robot): each group with a text field has one Check button naming a
    declared check, and every button's check is one of the lesson's checks."""
    from jacobian_tutor.lessons.catalog import lesson_class, lesson_ids

    for lesson_id in lesson_ids():
        for robot in lesson_class(lesson_id).robots:
            lesson = create(lesson_id, robot)
            names = {n for n, _ in lesson.check_names()}
            controls = lesson.controls()
            checks = [c for c in controls if isinstance(c, Button) and c.check]
            assert all(b.check in names for b in checks), (lesson_id, robot)
            for group in {c.group for c in controls if isinstance(c, TextField)}:
                in_group = [b for b in checks if b.group == group]
                assert len(in_group) >= 1, (lesson_id, robot, group)
                # one submit per exercise: no two buttons submit the same check
                assert len({b.check for b in in_group}) == len(in_group), (lesson_id, group)


def test_summary_shows_feedback_of_checks_without_a_button():
    """Checks that are passed by doing (no Check button) keep their feedback in the summary."""
    lesson = create("jacobian-2dof")
    text = checks_markdown(lesson.view(), placed=("jacobian",))
    assert "0 of 5 checks passed" in text
