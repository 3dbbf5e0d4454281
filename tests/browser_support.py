"""What every browser test module shares: the screenshot script's helpers (``shots``: start a
tutor, launch Chromium, open and settle a page) and the rule for a missing browser.

The module-scoped ``server`` (or in-process ``tutor``), ``browser`` and ``page`` fixtures
built on them are in ``tests/conftest.py``.
"""

from __future__ import annotations

import importlib.util
import os
import time
from pathlib import Path
from typing import Any

import pytest
from script_module import load_script

shots = load_script("scripts/screenshots.py")


def require_browser() -> None:
    """Skip (with the reason) without Chromium or Playwright; fail instead under ``CI``."""
    reason = None
    if not Path(shots.CHROMIUM).exists():
        reason = f"{shots.CHROMIUM} not found (apt-get install chromium)"
    elif importlib.util.find_spec("playwright") is None:
        reason = "playwright is not installed (pip install -e '.[test]')"
    if reason is not None:
        if os.environ.get("CI"):
            pytest.fail(f"browser tests need a browser under CI: {reason}")
        pytest.skip(reason)


def record_console_errors(page: Any) -> None:
    """Collect the page's console errors and uncaught exceptions in ``page.console_errors``."""
    errors: list[str] = []
    page.console_errors = errors
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))


def only_session(tutor: Any) -> Any:
    """The in-process tutor's one session (the module's one page)."""
    (session,) = tutor.sessions.values()
    return session


def retype(page: Any, box: Any, text: str, tries: int = 3) -> None:
    """Select all in the field ``box`` and type ``text`` key by key, until the field
    holds exactly ``text`` (on a loaded machine the page can drop a keystroke while the panel
    echoes an earlier value: typed again, as a student would, never filled in by script).

    The text is selected through the locator, not with Control+A: a key pressed while the
    panel re-renders the field lands on the body, where viser's camera takes W/A/S/D/Q/E
    and the arrows (Control+A there moved the camera 1.2 m)."""
    from playwright.sync_api import Error

    for _ in range(tries):
        try:
            box.click()
            box.select_text()  # not Control+A: on the body, viser's camera takes the A
        except Error as exc:  # the field was replaced: select in the new one
            if "not attached" not in str(exc):
                raise
            continue
        page.keyboard.press("Backspace")
        page.keyboard.type(text, delay=15)
        page.wait_for_timeout(300)
        if box.input_value() == text:
            return
    raise AssertionError(f"the field holds {box.input_value()!r} after typing {text!r}")


class SentFrames:
    """The websocket frames a page sent (attach before ``page.goto``).

    viser's panel sends every input's changes through one throttled sender with a single
    slot for the latest message: when the page's timers run late (a loaded machine, a
    frame of software WebGL), a second input's value replaces the first's before it is
    sent, and the server never sees it. A test that types into several inputs waits until
    each value left the browser before the next one (:meth:`fill`).
    """

    def __init__(self, page: Any) -> None:
        self.frames: list[bytes] = []
        page.on("websocket", lambda ws: ws.on("framesent", self._sent))

    def _sent(self, payload: str | bytes) -> None:
        self.frames.append(payload.encode() if isinstance(payload, str) else payload)

    def fill(self, box: Any, text: str, timeout: float = 120.0) -> None:
        """Fill ``box`` with ``text``; return once a frame sent afterwards carries it."""
        start, needle = len(self.frames), text.encode()
        box.fill(text)
        deadline = time.monotonic() + timeout
        while not any(needle in f for f in self.frames[start:]):
            if time.monotonic() > deadline:
                raise AssertionError(f"the page never sent {text!r} within {timeout:g} s")
            box.page.wait_for_timeout(50)
