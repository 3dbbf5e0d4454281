"""Typed numbers land whole, in Chromium, typed key by key as a student does: "-0.2" typed
over the selected value of joint 1's number box gives -0.2° (viser 1.1.1 alone gave 0.2),
nothing reaches the lesson before Enter, and a number past the slider's end is set to the
end with a note under the box (app/viser_internals/number_typing.py)."""

from __future__ import annotations

import math
import time

import pytest
from browser_support import only_session

pytestmark = [pytest.mark.browser, pytest.mark.timeout(400)]


@pytest.fixture(scope="module")
def server(tutor):
    """The module's page is on the in-process tutor (the tests read its session)."""
    return tutor.port


@pytest.fixture(scope="module")
def page(browser, server):
    """The module's page, with long waits: on a loaded machine a frame takes seconds."""
    from browser_support import record_console_errors, shots

    def prepare(p):
        record_console_errors(p)
        p.set_default_timeout(180_000)

    p = shots.open_page(browser, server, prepare=prepare)
    yield p
    p.close()


def _q1(session) -> float:
    return math.degrees(float(session.lesson.q[0]))


def _box(page):
    """Joint 1's number box (beside its slider)."""
    thumb = page.get_by_role("slider").first
    box = thumb.locator(
        "xpath=ancestor::div[.//input[not(@type='hidden')]][1]//input[not(@type='hidden')]"
    ).first
    assert "NumberInput" in (box.get_attribute("class") or "")
    return box


def _type_over_selection(page, box, session, text: str) -> list[float]:
    """Select the box's text and type ``text`` key by key; q1 (degrees) after each key."""
    box.click()
    box.select_text()
    seen = []
    for ch in text:
        page.keyboard.type(ch)
        time.sleep(0.12)
        seen.append(_q1(session))
    return seen


def _wait_q1(session, value: float, timeout: float = 30.0) -> float:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if abs(_q1(session) - value) < 1e-6:
            return _q1(session)
        time.sleep(0.05)
    return _q1(session)


def test_a_minus_typed_over_a_selection_is_kept_and_nothing_lands_before_enter(page, tutor):
    """Typing "-0.2" over joint 1's value: q1 does not move while typing, then is -0.2°."""
    session = only_session(tutor)
    assert page.evaluate("window.__jacobianTutorNumbers === true")
    box = _box(page)
    before = _q1(session)
    seen = _type_over_selection(page, box, session, "-0.2")
    time.sleep(0.3)
    assert all(abs(q - before) < 1e-9 for q in seen + [_q1(session)]), (before, seen)
    page.keyboard.press("Enter")
    assert _wait_q1(session, -0.2) == pytest.approx(-0.2, abs=1e-6)
    assert box.input_value() == "-0.2"


def test_a_typed_number_lands_whole_after_a_pause(page, tutor):
    """Typing "0.5": no keystroke's value ("0", "0.") reaches the lesson; a pause commits 0.5."""
    session = only_session(tutor)
    box = _box(page)
    before = _q1(session)
    seen = _type_over_selection(page, box, session, "0.5")
    assert all(abs(q - before) < 1e-9 for q in seen), (before, seen)
    assert _wait_q1(session, 0.5) == pytest.approx(0.5, abs=1e-6)  # the pause committed it


def test_a_number_past_the_end_is_set_to_the_end_with_a_note(page, tutor):
    """Typing 500 in a box whose slider ends below it: the slider's end, and a visible note
    (never "Input rejected")."""
    session = only_session(tutor)
    box = _box(page)
    thumb = page.get_by_role("slider").first
    hi = float(thumb.get_attribute("aria-valuemax"))
    assert hi < 500
    _type_over_selection(page, box, session, "500")
    page.keyboard.press("Enter")
    text = page.wait_for_function(  # read at once: the note goes after a few seconds
        "() => { const n = document.querySelector('[data-jt-note]'); return n && n.textContent; }"
    ).json_value()
    assert "500 is outside" in text and f"set to {hi:g}" in text, text
    assert _wait_q1(session, hi) == pytest.approx(hi, abs=1e-6)
    assert page.get_by_text("Input rejected").count() == 0
