"""Regenerate the README screenshots: one per lesson, plus the Panda.

Starts ``python -m jacobian_tutor --no-browser --port 0`` (talking to 127.0.0.1 only), drives
Debian's Chromium headless with Playwright, picks each lesson in the page's own lesson picker and
saves ``docs/screenshots/<lesson-id>.png`` and ``docs/screenshots/panda.png``::

    python scripts/screenshots.py [--out docs/screenshots] [--lesson ID ...]

The helpers (``start_server``, ``launch``, ``open_page``, ``pick``) are reused by
``tests/test_browser.py``.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 1400, "height": 900}
SETTLE = 8.0  # at most this many seconds for the software renderer to settle


def start_server(
    *args: str,
    timeout: float = 60.0,
    base: Sequence[str] = ("--no-browser", "--port", "0"),
) -> tuple[subprocess.Popen, int]:
    """Start ``python -m jacobian_tutor <base> <args>``; return the process and the port it printed.

    Its default progress database is in a fresh temporary data directory (never the user's).
    """
    data_home = tempfile.mkdtemp(prefix="jacobian-tutor-data-")
    proc = subprocess.Popen(
        [sys.executable, "-m", "jacobian_tutor", *base, *args],
        cwd=ROOT,
        env={**os.environ, "XDG_DATA_HOME": data_home},
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    deadline = time.monotonic() + timeout
    assert proc.stdout is not None
    for line in proc.stdout:
        match = re.search(r"serving at http://127\.0\.0\.1:(\d+)/", line)
        if match:
            return proc, int(match.group(1))
        if time.monotonic() > deadline:
            break
    proc.kill()
    raise RuntimeError("the tutor did not print its URL")


def stop_server(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()


def launch(playwright: Any) -> Any:
    """Debian's Chromium, headless (Playwright's own browser download does not work here)."""
    return playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)


def open_page(browser: Any, port: int, prepare: Callable[[Any], None] | None = None) -> Any:
    """A page on the tutor, connected, with the lesson panel built (``prepare(page)`` runs
    before it loads: listeners for its console, say)."""
    page = browser.new_page(viewport=VIEWPORT)
    if prepare is not None:
        prepare(page)
    page.goto(f"http://127.0.0.1:{port}/")
    page.get_by_text("Connected").first.wait_for(timeout=60_000)
    page.get_by_role("slider").first.wait_for(timeout=60_000)
    dismiss_notifications(page)
    settle(page)
    return page


def settle(page: Any, timeout: float = SETTLE, pause: float = 0.25) -> bytes:
    """Wait until two canvas screenshots in a row are identical; return the last one."""
    time.sleep(pause)
    box = scene_canvas(page).bounding_box()
    last = page.screenshot(clip=box)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        time.sleep(pause)
        shot = page.screenshot(clip=box)
        if shot == last:
            return shot
        last = shot
    return last


def scene_canvas(page: Any) -> Any:
    """The 3-D scene's canvas: the largest one (plots and widgets have small canvases),
    marked in the page so the locator stays on it while the panel adds or replaces plot
    canvases (an index into all canvases could shift to a plot's between two calls)."""
    mark = """() => { const cs = Array.from(document.querySelectorAll('canvas'));
        const area = (c) => c.getBoundingClientRect().width * c.getBoundingClientRect().height;
        const big = cs.reduce((best, c) => (!best || area(c) > area(best) ? c : best), null);
        if (!big || area(big) <= 40000) return false;
        cs.forEach((c) => { if (c !== big) delete c.dataset.jtScene; });
        big.dataset.jtScene = "1";
        return true; }"""
    page.wait_for_function(f"({mark})()", timeout=60_000)
    return page.locator("canvas[data-jt-scene]").first


def dismiss_notifications(page: Any) -> None:
    """Close the "software WebGL" notice so it does not cover the scene."""
    page.evaluate(  # in the page: Playwright's click waits seconds for the animation
        "document.querySelectorAll('.mantine-Notification-closeButton').forEach((b) => b.click())"
    )


def pick(page: Any, which: int, option: str) -> None:
    """Choose ``option`` in the panel's ``which``-th dropdown (0: lesson, 1: robot)."""
    page.get_by_role("combobox").nth(which).click()
    page.get_by_role("option", name=option, exact=True).click()


def lesson_entries() -> list[Any]:
    """The lessons the app offers (those that import), in order."""
    sys.path.insert(0, str(ROOT))
    from jacobian_tutor.lessons.catalog import Registry

    return list(Registry().entries.values())


def shoot_lessons(page: Any, out: Path, entries: Sequence[Any]) -> list[Path]:
    """Pick each lesson in the page and save its screenshot; return the files written."""
    written = []
    for entry in entries:
        pick(page, 0, entry.label)
        page.get_by_role("heading", name=entry.title).first.wait_for(timeout=30_000)
        dismiss_notifications(page)
        settle(page)
        path = out / f"{entry.id}.png"
        page.screenshot(path=str(path))
        written.append(path)
    return written


def shoot_panda(page: Any, out: Path, entries: Sequence[Any]) -> Path | None:
    """The first lesson offering the Panda, with the Panda picked; None if none offers it."""
    entry = next((e for e in entries if "panda" in e.robots), None)
    if entry is None:
        return None
    pick(page, 0, entry.label)
    page.get_by_role("heading", name=entry.title).first.wait_for(timeout=30_000)
    if page.get_by_role("combobox").nth(1).input_value() != "panda":
        pick(page, 1, "panda")
    page.get_by_text("q7 [°]").first.wait_for(timeout=60_000)
    dismiss_notifications(page)
    settle(page)
    path = out / "panda.png"
    page.screenshot(path=str(path))
    return path


def capture(page: Any, out: Path, entries: Sequence[Any]) -> list[Path]:
    """Every screenshot (lessons, then the Panda) from one open page; return the files."""
    out.mkdir(parents=True, exist_ok=True)
    written = shoot_lessons(page, out, entries)
    panda = shoot_panda(page, out, entries)
    return [*written, *([panda] if panda else [])]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "screenshots")
    parser.add_argument("--lesson", action="append", help="only these lesson ids")
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    entries = [e for e in lesson_entries() if not args.lesson or e.id in args.lesson]
    proc, port = start_server()
    try:
        with sync_playwright() as p:
            browser = launch(p)
            written = capture(open_page(browser, port), args.out, entries)
            browser.close()
    finally:
        stop_server(proc)
    for path in written:
        print(path.relative_to(ROOT) if path.is_relative_to(ROOT) else path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
