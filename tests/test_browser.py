"""The app in a real browser: Debian's Chromium, headless, driven by Playwright.

Skipped (with the reason) when ``/usr/bin/chromium`` or Playwright is missing, unless the
environment variable ``CI`` is set: then a missing browser fails the run.
"""

from __future__ import annotations

import io
import math
import time
from pathlib import Path

import numpy as np
import pytest
from browser_support import SentFrames, require_browser, retype, shots

ROOT = Path(__file__).resolve().parents[1]
pytestmark = [pytest.mark.browser, pytest.mark.timeout(240)]
# server, browser, page: one of each for this module (tests/conftest.py)

# Page waits on a loaded 2-core machine: a join, a dashboard refresh (every 2 s) and the
# first render can each take tens of seconds there (a quiet machine: about one).
WAIT_MS = 120_000

_require_browser = require_browser  # the name test_security imports
__all__ = ["_require_browser", "shots"]


def canvas_rgb(page) -> np.ndarray:
    """The rendered 3-D canvas, once it stopped changing, as an (h, w, 3) array."""
    from PIL import Image

    png = shots.settle(page)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


TRIAD_PX = 90  # viser's axes triad in the canvas' bottom-left corner


def link_pixels(rgb: np.ndarray) -> np.ndarray:
    """(k, 2) pixel coordinates (x, y) of the planar arm's orange links: the lit body of
    each link (about (243, 208, 132), ~1200 px for the home arm), eroded by one pixel so
    the thin arrows and anti-aliased edges of other orange-ish things drop out. (The mask
    once took only the links' darker edge, g < 185: ~330 px whose count moved by 30 % with
    a one-pixel shift of the camera, which failed the l1 round trip 2 runs in 3.)"""
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    mask = (r > 200) & (g > 150) & (g < 225) & (b < 160) & (r - b > 80)
    h = mask.shape[0]
    mask[h - TRIAD_PX :, :TRIAD_PX] = False  # the axes triad's yellow centre is "orange" too
    core = np.zeros_like(mask)
    core[1:-1, 1:-1] = (
        mask[1:-1, 1:-1] & mask[:-2, 1:-1] & mask[2:, 1:-1] & mask[1:-1, :-2] & mask[1:-1, 2:]
    )
    ys, xs = np.nonzero(core)
    return np.stack([xs, ys], axis=1)


def move_first_joint(page, key: str) -> None:
    """Press ``key`` (End: max, Home: min) on the first joint slider."""
    slider = page.get_by_role("slider").first
    slider.focus()
    slider.press(key)


def test_page_connects_and_lists_every_lesson(page):
    """The page shows "Connected", and its picker lists every lesson of the catalog."""
    from jacobian_tutor.lessons.catalog import lesson_ids

    assert page.get_by_text("Connected").first.is_visible()
    page.get_by_text("All lessons").first.click()
    offered = [e.id for e in shots.lesson_entries()]
    try:  # the folder's content is rendered a moment after the click (seen in CI)
        page.wait_for_function(
            "ids => ids.every((id) => document.body.innerText.includes(id))",
            arg=offered,
            timeout=WAIT_MS,
        )
    except Exception:  # noqa: BLE001 -- the assertions below say what is missing
        pass
    text = page.inner_text("body")
    assert offered == lesson_ids()  # every catalog lesson imports and is offered
    for lesson_id in offered:
        assert lesson_id in text
    page.get_by_role("combobox").first.click()
    options = page.get_by_role("option").all_inner_texts()
    assert len(options) == len(offered)
    page.keyboard.press("Escape")
    page.get_by_text("All lessons").first.click()  # collapse it again (screenshots)


def test_moving_a_joint_slider_changes_the_picture(page):
    """Moving q1 to its limit changes the rendered arm."""
    before = canvas_rgb(page)
    move_first_joint(page, "End")
    after = canvas_rgb(page)
    changed = np.any(np.abs(after - before) > 30, axis=2).mean()
    assert changed > 0.005, f"only {changed:.2%} of the canvas changed"


def test_each_student_sees_their_own_arm(browser, server, page):
    """Shared meshes under per-client joint frames: two pages, two arms.

    The links are shared mesh nodes; each page overrides only the joint frames. Page A at
    q1 = 180° and a fresh page B at home must show different arms, and moving B's slider
    must move B's links only.
    """
    a = page
    move_first_joint(a, "End")  # q1 = 180°: the first link points along -x
    b = shots.open_page(browser, server)  # home: q1 = 22.9°, the first link along +x
    try:
        a0, b0 = link_pixels(canvas_rgb(a)), link_pixels(canvas_rgb(b))
        assert len(a0) > 200 and len(b0) > 200, "the arm's links are not visible"
        assert a0[:, 0].mean() < b0[:, 0].mean() - 40, "both pages show the same arm"
        move_first_joint(b, "Home")  # B: q1 = -180°
        b1, a1 = link_pixels(canvas_rgb(b)), link_pixels(canvas_rgb(a))
    finally:
        b.close()
    assert b1[:, 0].mean() < b0[:, 0].mean() - 40, "page B's links did not move"
    assert abs(a1[:, 0].mean() - a0[:, 0].mean()) < 3, "page A's links moved with B's slider"


def _wait_for_value(slider, value: str, what: str, timeout: float = WAIT_MS / 1000) -> None:
    """Wait until ``slider`` shows ``value`` (the server's answer can be seconds late)."""
    deadline = time.monotonic() + timeout
    while slider.get_attribute("aria-valuenow") != value and time.monotonic() < deadline:
        time.sleep(0.2)
    assert slider.get_attribute("aria-valuenow") == value, what


def _links_until(page, done, timeout: float = WAIT_MS / 1000) -> np.ndarray:
    """The arm's link pixels, captured again until ``done(pixels)`` or the deadline (a
    redraw sent by the server can reach a loaded renderer seconds later)."""
    px = link_pixels(canvas_rgb(page))
    deadline = time.monotonic() + timeout
    while not done(px) and time.monotonic() < deadline:
        px = link_pixels(canvas_rgb(page))
    return px


def test_a_longer_link_is_drawn_longer(page):
    """jacobian-2dof's l1 slider (keyboard: End = 1.5 m; then 1 typed into its number box)
    redraws the arm: more orange link pixels reaching further out, and back at 1.0 m the
    same picture of the shared meshes as before (tests/test_arm_geometry.py checks the
    numbers on the wire). The way back is typed (one Enter, not five arrow presses)."""
    from jacobian_tutor.lessons.catalog import create

    lengths = [
        s for s in page.get_by_role("slider").all() if s.get_attribute("aria-valuemax") == "1.5"
    ]
    assert len(lengths) == 2, "no l1, l2 sliders (0.2 … 1.5 m)"
    l1 = lengths[0]
    # Earlier tests on this shared page may leave q1 at ±180° (the arm half out of the
    # frame): Reset, and wait until q1 shows the lesson's home value (the server has reset
    # the lesson; one render batch carries the slider and the joint frames). Until then a
    # settled canvas may still be the old arm (seen in CI: 381 link pixels "before", 249).
    q1 = page.get_by_role("slider").first
    home = f"{round(math.degrees(create('jacobian-2dof', 'planar2').q[0]), 1):g}"
    page.get_by_role("button", name="Reset").first.click()
    _wait_for_value(q1, home, "Reset did not bring q1 home")
    assert l1.get_attribute("aria-valuenow") == "1", "l1 does not start at 1 m"
    before = link_pixels(canvas_rgb(page))
    l1.focus()
    l1.press("End")
    _wait_for_value(l1, "1.5", "End did not move l1 to 1.5 m")
    longer = _links_until(page, lambda px: len(px) > 1.2 * len(before))
    box = l1.locator("xpath=ancestor::*[4]").locator("input.mantine-NumberInput-input").first
    retype(page, box, "1")  # a keystroke dropped on a loaded page is typed again
    box.press("Enter")
    _wait_for_value(l1, "1", "the typed 1 did not move l1 back to 1 m")
    back = _links_until(page, lambda px: abs(len(px) - len(before)) < 0.05 * len(before))
    assert len(longer) > 1.2 * len(before), (len(before), len(longer))
    span = lambda px: float(np.ptp(px[:, 0]) + np.ptp(px[:, 1]))  # noqa: E731
    assert span(longer) > span(before) + 20, "the drawn arm did not get longer"
    assert abs(len(back) - len(before)) < 0.05 * len(before), (len(before), len(back))


@pytest.mark.timeout(900)  # 16 pages to render and settle in software WebGL
def test_screenshots_of_every_lesson_and_the_panda(page, tmp_path):
    """scripts/screenshots.py's capture writes one screenshot per lesson and the Panda (here
    into a temporary folder; ``python scripts/screenshots.py`` refreshes docs/screenshots/)."""
    out = tmp_path
    page.get_by_role("button", name="Reset").first.click()  # the first lesson as it starts
    shots.capture(page, out, shots.lesson_entries())
    for entry in shots.lesson_entries():
        path = out / f"{entry.id}.png"
        assert path.stat().st_size > 20_000, path
    assert (out / "panda.png").stat().st_size > 20_000


def _start_classroom(db: Path):
    """``jacobian-tutor serve`` on 127.0.0.1 with known codes; returns (process, port)."""
    return shots.start_server(
        "--code", "K7Q2MX", "--instructor-code", "TEACH2026", "--db", str(db),
        base=("serve", "--workers", "1", "--host", "127.0.0.1", "--port", "0"),
    )  # fmt: skip


def _join(browser, port: int, code: str, name: str):
    """Open the page and join; each typed value has left the browser before the next input
    (see :class:`browser_support.SentFrames`: a name lost that way fails the join)."""
    page = browser.new_page(viewport=shots.VIEWPORT)
    page.set_default_timeout(WAIT_MS)
    sent = SentFrames(page)
    page.goto(f"http://127.0.0.1:{port}/")
    page.get_by_text("Connected").first.wait_for()
    page.get_by_role("button", name="Join").wait_for()
    boxes = page.get_by_role("textbox")
    sent.fill(boxes.nth(0), code)
    if name:  # a student types a name and chooses a PIN at first join (not the instructor)
        sent.fill(boxes.nth(1), name)
        # the PIN input is type=password (the page script masks it): no textbox role
        sent.fill(page.locator("input[type=password]"), "2468")
    page.get_by_role("button", name="Join").click()
    return page


@pytest.mark.timeout(480)  # a class server started for this test, three pages
def test_access_code_and_instructor_dashboard(browser, tmp_path):
    """In Chromium: a wrong code is refused, the right one opens the lesson, and the
    instructor code shows a dashboard listing the student."""
    proc, port = _start_classroom(tmp_path / "progress.sqlite3")
    try:
        wrong = _join(browser, port, "NOPE00", "Eve")
        wrong.get_by_text("That class code is not right").wait_for()
        assert wrong.get_by_role("slider").count() == 0  # no lesson was built
        wrong.close()
        student = _join(browser, port, "k7q2mx", "Ada Lovelace")
        student.get_by_role("slider").first.wait_for()
        teacher = _join(browser, port, "TEACH2026", "")
        teacher.get_by_text("Instructor dashboard").first.wait_for()
        teacher.get_by_text("Ada Lovelace").first.wait_for()
        assert "1 student(s) connected" in teacher.inner_text("body")
        # The student's page closes first: two pages of software WebGL at once made the
        # teacher's screenshots take minutes on CI's loaded machine (the test timed out).
        student.close()
        shot = tmp_path / "dashboard.png"
        shots.settle(teacher)  # the grid drawn (a loaded renderer is seconds behind)
        teacher.screenshot(path=str(shot))
        assert shot.stat().st_size > 20_000
        teacher.close()
    finally:
        shots.stop_server(proc)
