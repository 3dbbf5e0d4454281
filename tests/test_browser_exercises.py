"""Exercises typed like a student in headless Chromium: click the field, type with the
keyboard, press the exercise's one Check button, read the verdict in the page right below
that button. One server and one browser for the module; one page switching lessons.

Skipped (with the reason) without Chromium or Playwright, unless ``CI`` is set (then it
fails). Screenshots go to a temporary directory (``JT_SHOTS`` to keep them elsewhere).
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from browser_support import retype, shots

pytestmark = [pytest.mark.browser, pytest.mark.timeout(600)]  # a loaded 2-core machine

SHOTS = Path(os.environ.get("JT_SHOTS") or tempfile.mkdtemp(prefix="jt-exercise-shots-"))


def open_lesson(page: Any, lesson_id: str, robot: str | None = None) -> None:
    """Pick the lesson (and robot) in the page's own picker, as a student does."""
    entry = next(e for e in shots.lesson_entries() if e.id == lesson_id)
    shots.pick(page, 0, entry.label)
    page.get_by_role("heading", name=entry.title).first.wait_for(timeout=30_000)
    if robot is not None:
        shots.pick(page, 1, robot)
        page.wait_for_timeout(1500)
    shots.dismiss_notifications(page)


def field(page: Any, label: str) -> Any:
    """The text input whose label reads ``label`` (viser puts the label beside it)."""
    xpath = (
        f'//label[normalize-space(.)="{label}"]'
        '/ancestor::div[contains(@class, "mantine-Flex-root")][1]//input'
    )
    return page.locator(f"xpath={xpath}").first


def type_into(page: Any, label: str, text: str) -> None:
    """Click the field, select what is there, and type ``text`` key by key."""
    for attempt in range(3):  # the panel may rebuild its group (a new round's label)
        try:
            box = field(page, label)
            box.scroll_into_view_if_needed()
            box.click()
            break
        except Exception:
            if attempt == 2:
                raise
            page.wait_for_timeout(1000)
    retype(page, box, text)


def press_check(page: Any, label: str) -> Any:
    """Click the exercise's Check button; return its locator."""
    button = page.get_by_role("button", name=label, exact=True).first
    button.scroll_into_view_if_needed()  # already in view below its field: no scroll
    button.click()
    return button


def verdict_below(page: Any, button: Any, expect: str, timeout: float = 15.0) -> str:
    """The verdict paragraph right below ``button`` once it reads ``expect`` (e.g.
    "Right."): it must start below the button, within a few lines of it, and lie inside
    the viewport (visible without scrolling). Returns its text."""
    import time

    deadline = time.monotonic() + timeout
    b = button.bounding_box()
    bottom = b["y"] + b["height"]
    while True:
        boxes = []
        for p in page.locator("p", has_text=re.compile(r"^\s*[✓✗]")).all():
            box = p.bounding_box()
            if box is not None and box["y"] >= bottom - 1:
                boxes.append((box["y"], box, p))
        if boxes:
            top, box, p = min(boxes, key=lambda t: t[0])
            text = p.inner_text()
            if expect in text:
                assert top - bottom < 60, f"the verdict is {top - bottom:.0f} px below its button"
                if box["y"] + box["height"] > page.viewport_size["height"]:
                    page.screenshot(path=str(SHOTS / "failed-verdict.png"))
                    raise AssertionError(f"the verdict is off-screen: {box}")
                return text
        if time.monotonic() > deadline:
            page.screenshot(path=str(SHOTS / "failed-verdict.png"))
            found = [p.inner_text()[:80] for _, _, p in boxes]
            raise AssertionError(f"no verdict {expect!r} below the button; saw {found}")
        page.wait_for_timeout(200)


def test_jacobian_typed_entry_by_entry_reaches_the_one_check(page):
    """The issue: four typed entries, one press, "the expression is empty" for three of
    them. Now a wrong entry is named, and the right J passes — all below the button."""
    open_lesson(page, "jacobian-2dof")
    assert page.get_by_role("button", name=re.compile(r"^Check: ")).count() == 0
    answer = {
        "J[1,1] = ∂x/∂θ1": "-l1*sin(t1) - l2*sin(t1+t2)",
        "J[1,2] = ∂x/∂θ2": "-l2*sin(t1+t2)",
        "J[2,1] = ∂y/∂θ1": "l1*cos(t1) + l2*cos(t1+t2)",
        "J[2,2] = ∂y/∂θ2": "l2*cos(t2)",  # wrong: the angle of link 2 is θ1 + θ2
    }
    for label, text in answer.items():
        type_into(page, label, text)
    button = press_check(page, "Check my Jacobian")
    text = verdict_below(page, button, "Not yet")
    assert "3 of 4 entries are right" in text and "empty" not in text
    assert "J[2,2]" in text
    page.screenshot(path=str(SHOTS / "jacobian-wrong.png"))
    type_into(page, "J[2,2] = ∂y/∂θ2", "l2*cos(t1+t2)")
    button = press_check(page, "Check my Jacobian")
    text = verdict_below(page, button, "Right")
    assert "All 4 entries are right" in text
    page.screenshot(path=str(SHOTS / "jacobian-right.png"))
    assert "1 of 5 checks passed" in page.inner_text("body")


def test_screenshots_are_kept(page):
    """The screenshots the tests above took exist (to look at them: ``JT_SHOTS=dir``)."""
    assert (SHOTS / "jacobian-right.png").stat().st_size > 10_000


def readout_numbers(page: Any, label: str) -> list[float]:
    """The numbers of the readout row labelled ``label`` in the live panel, as a student
    reads them."""
    row = page.locator("tr", has=page.locator("td", has_text=label)).first
    row.wait_for(timeout=30_000)
    value = row.locator("td").nth(1).inner_text()
    return [
        float(x) for x in re.findall(r"[-−+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", value.replace("−", "-"))
    ]


def matrix_numbers(page: Any, label: str) -> np.ndarray:
    """The matrix the live panel shows as a table under the bold label ``label``, read
    row by row as a student reads it (row labels such as vx carry no number)."""
    table = page.locator(f"xpath=//strong[normalize-space()='{label}']/following::table[1]")
    table.wait_for(timeout=30_000)
    rows = []
    for tr in table.locator("tbody tr").all():
        text = " ".join(tr.locator("td").all_inner_texts()).replace("−", "-")
        rows.append([float(x) for x in re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text)])
    return np.array(rows)


def test_singularity_lock_angles_typed(page):
    """det J = 0: a half answer ("0") is told it is not yet; the next round's question
    (|det J| largest) answered "90°, -90°" passes."""
    open_lesson(page, "singularity-lock")
    type_into(page, "For which θ2 is det J = 0? [deg or rad]", "0")
    button = press_check(page, "Check the angles")
    verdict_below(page, button, "Not yet")
    page.get_by_role("button", name="New question", exact=True).first.click()  # a new round
    type_into(page, "For which θ2 is |det J| largest? [deg or rad]", "90°, -90°")
    button = press_check(page, "Check the angles")
    verdict_below(page, button, "Right")
    page.screenshot(path=str(SHOTS / "singularity-lock.png"))


def test_task_space_largest_stable_kp_typed(page):
    """Kp = 44 (factor 1.20) is "Too large"; 2/dt is the edge (the error keeps its size);
    0.99*2/dt is right."""
    open_lesson(page, "task-space-control")
    type_into(page, "largest stable Kp", "44")
    button = press_check(page, "Check")
    text = verdict_below(page, button, "Too large")
    assert "1.200" in text
    type_into(page, "largest stable Kp", "2/dt")
    button = press_check(page, "Check")
    text = verdict_below(page, button, "That is the edge")
    type_into(page, "largest stable Kp", "0.99*2/dt")
    button = press_check(page, "Check")
    text = verdict_below(page, button, "Right")
    assert "near the goal" in text
    page.screenshot(path=str(SHOTS / "task-space-control.png"))


def test_nullspace_hold_still_typed(page):
    """The 3-link arm at a pose named by its joint positions: joint 1 alone is told the hand
    velocity it makes and that joint 1 swings the whole arm; r1 × r2 of the levers passes
    and the arm goes to that pose."""
    from lesson_checks import make

    from jacobian_tutor.lessons.topics.nullspace.predictions import columns_from_points

    open_lesson(page, "nullspace")
    lesson = make("nullspace")  # the page's first round (a local tutor is not seeded)
    label = next(c.label for c in lesson.controls() if c.name == "hold_still_answer")
    J0 = columns_from_points(lesson.still_points())
    type_into(page, label, "1, 0, 0")
    button = press_check(page, "Check the rates")
    text = verdict_below(page, button, "Not yet")
    assert "J·(1, 0, 0) = (" in text and "sits at the base" in text, text
    shown = text.split("J·(1, 0, 0) = (", 1)[1].split(")", 1)[0]  # J's first column
    assert np.allclose([float(x) for x in shown.split(",")], J0[:, 0], atol=0.06), shown
    page.screenshot(path=str(SHOTS / "nullspace-hold-still-wrong.png"))
    lesson.press("new_hold_still")  # the next round's pose, as New pose gives on the page
    page.get_by_role("button", name="New pose", exact=True).first.click()
    label = next(c.label for c in lesson.controls() if c.name == "hold_still_answer")
    J = columns_from_points(lesson.still_points())
    type_into(page, label, ", ".join(f"{x:.4f}" for x in np.cross(J[0], J[1])))
    button = press_check(page, "Check the rates")
    text = verdict_below(page, button, "Right")
    assert "≈ 0" in text and "now in that pose" in text
    page.screenshot(path=str(SHOTS / "nullspace.png"))


def test_screw_axes_rank_typed(page):
    """The rank of J_s at the UR5's wrist singularity: 6 is wrong there, 5 is right (once
    the axes prediction, which it would answer, is committed)."""
    from jacobian_tutor.lessons.topics.screw_axes import ALIGN_OPTIONS, align_choice

    open_lesson(page, "screw-axes")
    boxes = page.get_by_role("combobox")  # the axes prediction: the one showing its placeholder
    box = next(
        boxes.nth(i) for i in range(boxes.count()) if boxes.nth(i).input_value() == ALIGN_OPTIONS[0]
    )
    box.click()
    page.get_by_role("option", name=align_choice(6).options[1], exact=True).click()
    box.locator("xpath=following::button[normalize-space(.)='Check my prediction'][1]").click()
    page.get_by_text("Right: at the singular posture").first.wait_for(timeout=30_000)
    page.get_by_role("button", name="go to a singular posture").first.click()
    page.wait_for_timeout(500)
    type_into(page, "rank of J_s here?", "6")
    button = press_check(page, "Check rank")
    verdict_below(page, button, "Not yet")
    type_into(page, "rank of J_s here?", "5")
    button = press_check(page, "Check rank")
    text = verdict_below(page, button, "Yes")
    assert "1 of them lost" in text
    page.screenshot(path=str(SHOTS / "screw-axes.png"))
