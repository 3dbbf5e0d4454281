"""Arrow keys on a joint slider, in Chromium: one press moves the joint by one step (1°),
and the 3-D camera stays. viser 1.1.1 turns its camera on the arrow keys (and W/A/S/D/Q/E)
wherever they are pressed, except in a text-entry element (``client/src/CameraControls.tsx``:
the key listener sits on ``document`` and skips only INPUT/TEXTAREA/SELECT/contentEditable
targets). The slider's bar is a ``div role="slider"``; app/viser_internals/keys.py stops its key events
before they reach ``document``. The number box beside it is an INPUT, where ↑/↓ step too.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from browser_support import only_session

pytestmark = [pytest.mark.browser, pytest.mark.timeout(300)]


@pytest.fixture(scope="module")
def server(tutor):
    """The module's page is on the in-process tutor (the tests read its session)."""
    return tutor.port


def _camera(session) -> np.ndarray:
    cam = session.client.camera
    return np.concatenate([np.asarray(cam.position), np.asarray(cam.look_at)])


def _still_camera(session, quiet: float = 1.0, timeout: float = 30.0) -> np.ndarray:
    """The camera once the browser reported no change for ``quiet`` seconds (the first
    view is refitted while the page settles)."""
    last, since = _camera(session), time.monotonic()
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        time.sleep(0.1)
        now = _camera(session)
        if not np.allclose(now, last, atol=1e-6):
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return now
    raise AssertionError("the camera never settled")


def _press_and_wait(page, session, key: str, q_before: float, timeout: float = 15.0) -> float:
    """Press ``key`` once; the joint 1 value (degrees) the server got from it."""
    page.keyboard.press(key)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        q = math.degrees(float(session.lesson.q[0]))
        if abs(q - q_before) > 1e-6:
            time.sleep(0.3)  # a second (wrong) update would arrive within this
            return math.degrees(float(session.lesson.q[0]))
        time.sleep(0.05)
    raise AssertionError(f"{key} did not move joint 1")


def test_up_arrow_in_the_number_box_steps_one_degree_and_keeps_the_view(page, tutor):
    session = only_session(tutor)
    thumb = page.get_by_role("slider").first
    box = thumb.locator(
        "xpath=ancestor::div[.//input[not(@type='hidden')]][1]//input[not(@type='hidden')]"
    ).first
    assert "NumberInput" in (box.get_attribute("class") or "")
    camera = _still_camera(session)
    box.focus()
    for key, sign in (("ArrowUp", 1.0), ("ArrowUp", 1.0), ("ArrowDown", -1.0)):
        q0 = math.degrees(float(session.lesson.q[0]))
        q1 = _press_and_wait(page, session, key, q0)
        # one step from the value the box shows (a tenth of a degree)
        assert q1 - round(q0, 1) == pytest.approx(sign * 1.0, abs=1e-6), (key, q0, q1)
    time.sleep(0.5)  # a camera message from the presses would have arrived
    after = _camera(session)
    assert np.allclose(after, camera, atol=1e-4), (camera, after)


def test_right_arrow_on_the_slider_bar_steps_one_degree_and_keeps_the_view(page, tutor):
    """The bar's step is 1° per press; holding → on it for a second leaves the camera where
    it was (before app/viser_internals/keys.py it moved the camera 0.34 m)."""
    session = only_session(tutor)
    thumb = page.get_by_role("slider").first
    camera = _still_camera(session)
    thumb.focus()
    q0 = math.degrees(float(session.lesson.q[0]))
    q1 = _press_and_wait(page, session, "ArrowRight", q0)
    assert q1 - round(q0, 1) == pytest.approx(1.0, abs=1e-6), (q0, q1)
    page.keyboard.down("ArrowRight")  # held: viser's camera moves while a key is down
    time.sleep(1.0)
    page.keyboard.up("ArrowRight")
    time.sleep(0.5)  # a camera message from the key would have arrived
    after = _camera(session)
    assert np.allclose(after, camera, atol=1e-4), (camera, after)
    assert page.evaluate("window.__jacobianTutorSliderKeys === true")
