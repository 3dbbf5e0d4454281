"""The view in Chromium, for every lesson × robot it offers: no console errors, the arm and
the target inside the canvas the panels leave uncovered, and the hand (or the goal) dragged
with the mouse moves the arm (its joint values and its pixels) and not the camera; the
gizmo's arrows are at least 60 px on screen.

One in-process tutor and one browser page for the whole module: each case picks the lesson
and the robot in the page's own pickers, as a student does.
"""

from __future__ import annotations

import io
import time

import numpy as np
import pytest
from browser_support import only_session, shots

from jacobian_tutor.app.framing import project

pytestmark = [pytest.mark.browser, pytest.mark.timeout(600)]

CASES = [(e.id, r) for e in shots.lesson_entries() for r in e.robots]
# Screenshots of the software renderer cost seconds each on a busy machine: the picture is
# compared before/after the drag for one planar and one spatial case; every case checks the
# joint values, the boxes and the console.
PIXEL_CASES = {("jacobian-2dof", "planar2"), ("manipulability", "panda")}
MIN_GIZMO_PX = 60  # the target gizmo's arrows on screen at the first view (issue 13)


@pytest.fixture(scope="module")
def server(tutor):
    """The module's page is on the in-process tutor (the tests read its session)."""
    return tutor.port


def _open(page, tutor, lesson_id: str, robot: str):
    """Pick the lesson, then the robot, in the page; wait until the server built them."""
    entry = next(e for e in shots.lesson_entries() if e.id == lesson_id)
    session = only_session(tutor)
    if session.lesson_id != lesson_id:
        shots.pick(page, 0, entry.label)
        page.get_by_role("heading", name=entry.title).first.wait_for(timeout=30_000)
    if session.robot_name != robot:
        shots.pick(page, 1, robot)
    deadline = time.monotonic() + 60
    while (session.lesson_id, session.robot_name) != (lesson_id, robot):
        assert time.monotonic() < deadline, "the lesson/robot switch did not happen"
        time.sleep(0.1)
    nq = session.lesson.robot.nq
    page.get_by_text(f"q{nq} [°]").first.wait_for(timeout=60_000)
    shots.dismiss_notifications(page)
    return session


def _to_pixels(page, session, points: np.ndarray) -> tuple[np.ndarray, dict]:
    """Page pixels of world points, through the camera the browser reported."""
    cam = session.client.camera
    box = shots.scene_canvas(page).bounding_box()
    uv = project(points, np.asarray(cam.position), np.asarray(cam.look_at), cam.fov, cam.aspect)
    px = np.stack(
        [
            box["x"] + (uv[:, 0] + 1) / 2 * box["width"],
            box["y"] + (uv[:, 1] + 1) / 2 * box["height"],
        ],
        axis=1,
    )
    return px, box


def _canvas_rgb(page, wait: float = 0.8) -> np.ndarray:
    """One screenshot of the scene canvas after ``wait`` seconds (no settle loop: each
    screenshot of the software renderer costs about a second)."""
    from PIL import Image

    time.sleep(wait)
    png = page.screenshot(clip=shots.scene_canvas(page).bounding_box())
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_lesson_view_in_the_browser(page, tutor, lesson_id, robot):
    """No console errors; arm and target inside the uncovered canvas; dragging the gizmo
    with the mouse changes the joint values (and the picture, in PIXEL_CASES)."""
    page.console_errors.clear()
    session = _open(page, tutor, lesson_id, robot)
    pixels = (lesson_id, robot) in PIXEL_CASES
    before_rgb = _canvas_rgb(page) if pixels else None
    lesson = session.lesson
    robot_model = lesson.robot

    # The canvas is the part the panels leave: no panel overlaps it.
    panels = page.evaluate(
        """() => Array.from(document.querySelectorAll('.mantine-Paper-root'))
        .map(e => e.getBoundingClientRect()).filter(r => r.width > 200 && r.height > 400)
        .map(r => [r.left, r.right])"""
    )
    q = lesson.q.copy()
    joints = np.array([T[:3, 3] for T in robot_model.joint_poses(q)] + [robot_model.fk(q)[:3, 3]])
    target = lesson.target()
    points = joints if target is None else np.vstack([joints, target[:3, 3]])
    px, box = _to_pixels(page, session, points)
    x0, x1 = box["x"], box["x"] + box["width"]
    y0, y1 = box["y"], box["y"] + box["height"]
    assert np.all((px[:, 0] > x0) & (px[:, 0] < x1) & (px[:, 1] > y0) & (px[:, 1] < y1)), px
    for left, right in panels:
        assert right <= x0 + 2 or left >= x1 - 2, (panels, box)

    # Drag the gizmo's x arrow 60 px along its own screen direction.
    assert target is not None, "every lesson has a draggable gizmo"
    scale = session.renderer.scene.target.scale
    p = target[:3, 3]
    # on a full-pose gizmo the rotation rings cross the shaft near its middle: grab further out
    along = 0.55 if session.renderer.scene.target.translate_only else 0.85
    x_axis = target[:3, 0]  # the gizmo's own x axis (a full-pose target is rotated)
    ends, _ = _to_pixels(page, session, np.array([p, p + along * scale * x_axis]))
    grab = ends[1]
    direction = (ends[1] - ends[0]) / max(np.linalg.norm(ends[1] - ends[0]), 1e-9)
    # The gizmo's size on screen: its arrows (drawn ``scale`` m long) projected with the
    # camera the browser reported; at least two of the three are 60 px or longer.
    tips, _ = _to_pixels(page, session, np.vstack([p, p + scale * target[:3, :3].T]))
    arrows = np.sort(np.linalg.norm(tips[1:] - tips[0], axis=1))
    print(f"\n{lesson_id}/{robot}: gizmo arrows {np.round(arrows, 1)} px")
    assert arrows[1] >= MIN_GIZMO_PX, f"the gizmo's arrows are {arrows} px: too small to grab"
    camera_before = np.asarray(session.client.camera.position).copy()
    page.mouse.move(*grab)
    page.mouse.down()
    for k in range(1, 13):
        page.mouse.move(*(grab - direction * 5 * k))
        time.sleep(0.03)
    page.mouse.up()
    deadline = time.monotonic() + 10
    moved = lambda: not np.allclose(session.lesson.q, q)  # noqa: E731
    if not lesson.hand:  # a controller's goal: the goal moves (the arm when it runs)
        moved = lambda: not np.allclose(session.lesson.target(), target)  # noqa: E731
    while not moved() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert moved(), "dragging the gizmo moved neither the arm (hand) nor the goal"
    # the press was on the gizmo: it grabbed the gizmo, the camera did not orbit
    time.sleep(0.3)  # a camera message of an orbit would have arrived by now
    camera_after = np.asarray(session.client.camera.position)
    assert np.allclose(camera_after, camera_before, atol=1e-6), (camera_before, camera_after)
    if before_rgb is not None:
        after_rgb = _canvas_rgb(page)
        changed = np.any(np.abs(after_rgb - before_rgb) > 30, axis=2).mean()
        assert changed > 0.001, f"only {changed:.3%} of the canvas changed"
    else:
        time.sleep(0.3)  # console errors of the drag's updates arrive
    assert not page.console_errors, page.console_errors
