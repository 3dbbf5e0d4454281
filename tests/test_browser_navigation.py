"""Navigation keeps the student's place, in headless Chromium (issue 23, item 3): "Next
lesson" (at the panel's end) opens the new lesson with its title and "What to do" in view;
a reload of the local tutor's page returns to the lesson and robot it was in; "All lessons"
marks the lessons whose checks were passed. One server and one page for the module, which
its tests use in order, as one student does.

Skipped (with the reason) without Chromium or Playwright, unless ``CI`` is set (then it
fails). Screenshots go to a temporary directory (``JT_SHOTS`` to keep them elsewhere).
"""

from __future__ import annotations

import os
import re
import tempfile
import time
from pathlib import Path
from typing import Any

import pytest
from browser_support import retype, shots

from jacobian_tutor.app.viser_internals.navigation import PLACE_KEY, PLACE_LABEL
from jacobian_tutor.lessons.catalog import Registry

pytestmark = [pytest.mark.browser, pytest.mark.timeout(600)]  # a loaded 2-core machine

SHOTS = Path(os.environ.get("JT_SHOTS") or tempfile.mkdtemp(prefix="jt-navigation-shots-"))
FIRST = "jacobian-2dof"  # the page opens here (the guided path's first lesson)
JACOBIAN = {
    "J[1,1] = ∂x/∂θ1": "-l1*sin(t1) - l2*sin(t1+t2)",
    "J[1,2] = ∂x/∂θ2": "-l2*sin(t1+t2)",
    "J[2,1] = ∂y/∂θ1": "l1*cos(t1) + l2*cos(t1+t2)",
    "J[2,2] = ∂y/∂θ2": "l2*cos(t1+t2)",
}


@pytest.fixture(scope="module")
def page(browser, server):
    """The module's one page on ``server`` (conftest's ``server`` and ``browser``), opened
    at the first lesson. Not ``shots.open_page``: these tests read the panel, not the
    scene, and its wait for the canvas to settle timed out twice on the loaded machine
    (the page's main thread was busy 20-27 s after the first slider showed)."""
    from browser_support import record_console_errors

    p = browser.new_page(viewport=shots.VIEWPORT)
    record_console_errors(p)
    p.goto(f"http://127.0.0.1:{server}/")
    p.get_by_text("Connected").first.wait_for(timeout=60_000)
    heading(p, FIRST).wait_for(timeout=120_000)
    p.get_by_role("slider").first.wait_for(timeout=120_000)
    shots.dismiss_notifications(p)
    yield p
    p.close()


def field(page: Any, label: str) -> Any:
    """The text input whose label reads ``label``."""
    xpath = (
        f'//label[normalize-space(.)="{label}"]'
        '/ancestor::div[contains(@class, "mantine-Flex-root")][1]//input'
    )
    return page.locator(f"xpath={xpath}").first


def heading(page: Any, lesson_id: str) -> Any:
    title = Registry().get(lesson_id).title
    return page.get_by_role("heading", name=title, exact=True).first


def in_view(page: Any, locator: Any, timeout: float = 30.0) -> dict[str, float]:
    """``locator``'s box once it lies inside the viewport (the page script scrolls the
    panel a moment after the heading mounts); fails with a screenshot if it never does."""
    deadline = time.monotonic() + timeout
    height = page.viewport_size["height"]
    while True:
        box = locator.bounding_box()
        if box is not None and box["y"] >= 0 and box["y"] + box["height"] <= height:
            return box
        if time.monotonic() > deadline:
            page.screenshot(path=str(SHOTS / "failed-not-in-view.png"))
            raise AssertionError(f"not in the viewport (height {height}): {box}")
        page.wait_for_timeout(200)


def pick(page: Any, which: int, option: str) -> None:
    """Choose ``option`` in the ``which``-th dropdown (0: lesson, 1: robot) and wait until
    it shows it (the page's main thread may be busy for seconds drawing a new lesson)."""
    box = page.get_by_role("combobox").nth(which)
    box.click(timeout=120_000, no_wait_after=True)
    page.get_by_role("option", name=option, exact=True).click(timeout=120_000)
    deadline = time.monotonic() + 60
    while box.input_value() != option:
        assert time.monotonic() < deadline, f"{option!r} was not picked"
        page.wait_for_timeout(200)


def test_next_lesson_opens_the_new_lesson_at_its_top(page):
    """Pass a check (typed, as a student does), scroll down to "Next lesson" at the panel's
    end, press it: the next lesson's heading and its "What to do" are in the viewport."""
    heading(page, FIRST).wait_for(timeout=60_000)
    for label, text in JACOBIAN.items():
        box = field(page, label)
        box.scroll_into_view_if_needed(timeout=120_000)  # the page may still be laying out
        box.click(timeout=120_000)
        retype(page, box, text)
    check = page.get_by_role("button", name="Check my Jacobian", exact=True).first
    check.scroll_into_view_if_needed(timeout=120_000)
    check.click(timeout=120_000)
    verdict = page.locator("p", has_text=re.compile(r"^\s*✓.*Right")).first
    verdict.wait_for(timeout=30_000)
    step = Registry().path(FIRST)
    assert step.next is not None
    (link,) = step.controls()
    button = page.get_by_role("button", name=link.label, exact=True).first
    button.scroll_into_view_if_needed(timeout=120_000)
    assert heading(page, FIRST).bounding_box()["y"] < 0  # scrolled down: the title is gone
    button.click(timeout=120_000)
    title = heading(page, step.next.id)
    title.wait_for(timeout=60_000)
    box = in_view(page, title)
    what = page.get_by_text("What to do", exact=True).first
    in_view(page, what)
    shots.dismiss_notifications(page)
    page.screenshot(path=str(SHOTS / "next-lesson-top.png"))
    assert box["y"] < page.viewport_size["height"] / 2, box  # near the top, not at the end
    assert not [e for e in page.console_errors if "non-existent" in e]


def test_all_lessons_marks_the_passed_check(page):
    """ "All lessons" in the picker: the lesson whose Jacobian check passed reads "✓ 1/5"
    (jacobian-2dof has five checks), the lessons not tried have no mark."""
    folder = page.get_by_text("All lessons", exact=True).first
    folder.scroll_into_view_if_needed()
    folder.click()
    line = page.locator("li", has_text=FIRST).first
    line.wait_for(timeout=30_000)
    deadline = time.monotonic() + 30
    while "✓ 1/5" not in line.inner_text():
        assert time.monotonic() < deadline, line.inner_text()
        page.wait_for_timeout(200)
    assert "✓" not in page.locator("li", has_text="velocity-control").first.inner_text()
    page.screenshot(path=str(SHOTS / "all-lessons-marks.png"))
    folder.click()  # closed again: the panel as it was


def test_a_reload_returns_to_the_lesson_and_robot(page):
    """Pick velocity-control on planar3 (not its first robot), reload the page: it opens
    in velocity-control on planar3, not in the first lesson, and the marks are back."""
    entry = Registry().get("velocity-control")
    pick(page, 0, entry.label)
    heading(page, entry.id).wait_for(timeout=60_000)
    pick(page, 1, "planar3")
    kept = f"{entry.id} planar3"  # what the page keeps (app.viser_internals.navigation)
    page.wait_for_function(
        f"window.sessionStorage.getItem({PLACE_KEY!r}) === {kept!r}", timeout=60_000
    )
    page.reload()
    page.get_by_text("Connected").first.wait_for(timeout=60_000)
    heading(page, entry.id).wait_for(timeout=60_000)
    deadline = time.monotonic() + 60
    while page.get_by_role("combobox").nth(1).input_value() != "planar3":
        assert time.monotonic() < deadline, "the reload did not return to planar3"
        page.wait_for_timeout(200)
    assert page.get_by_role("combobox").nth(0).input_value() == entry.label
    in_view(page, heading(page, entry.id))
    assert heading(page, FIRST).count() == 0
    assert not page.get_by_text(PLACE_LABEL).first.is_visible()  # the hidden input
    shots.dismiss_notifications(page)
    page.screenshot(path=str(SHOTS / "reload-same-place.png"))
    folder = page.get_by_text("All lessons", exact=True).first
    folder.click()
    line = page.locator("li", has_text=FIRST).first
    line.wait_for(timeout=30_000)
    assert "✓" in line.inner_text()  # from the local tutor's progress store
