"""What every browser test module shares: the screenshot script's helpers (``shots``: start a
tutor, launch Chromium, open and settle a page) and the rule for a missing browser.

The module-scoped ``server``, ``browser`` and ``page`` fixtures built on them are in
``tests/conftest.py``.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load_screenshots() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "screenshots", ROOT / "scripts" / "screenshots.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


shots = _load_screenshots()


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


def retype(page: Any, box: Any, text: str, tries: int = 3) -> None:
    """Select all in the focused field ``box`` and type ``text`` key by key, until the field
    holds exactly ``text`` (on a loaded machine the page can drop a keystroke while the panel
    echoes an earlier value: typed again, as a student would, never filled in by script)."""
    for _ in range(tries):
        box.click()
        page.keyboard.press("Control+A")
        page.keyboard.press("Backspace")
        page.keyboard.type(text, delay=15)
        page.wait_for_timeout(300)
        if box.input_value() == text:
            return
    raise AssertionError(f"the field holds {box.input_value()!r} after typing {text!r}")
