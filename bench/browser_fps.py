"""Frames per second of the page in headless Chromium (software WebGL), idle and while the
mouse drags the target gizmo: ``python bench/browser_fps.py [lesson/robot ...]``.

The page counts its own ``requestAnimationFrame`` callbacks (one per frame the browser
paints); the drag moves the mouse back and forth along the gizmo's x arrow for 6 s. One
in-process tutor on 127.0.0.1 (a free port), Debian's Chromium as tests/test_browser.py
starts it. Prints one line per case; writes nothing.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import test_browser_view as view  # noqa: E402  (tests/: the page helpers)
from test_browser import shots  # noqa: E402

from jacobian_tutor.app.server import TutorServer  # noqa: E402

COUNTER = """() => { window.__frames = 0;
  const f = () => { window.__frames += 1; requestAnimationFrame(f); };
  requestAnimationFrame(f); }"""
CASES = ("jacobian-2dof/planar2", "nullspace/panda", "manipulability/panda")


def fps(page, seconds: float, act=None) -> tuple[float, int]:
    """Frames per second over ``seconds`` (``act(k)`` called in a loop meanwhile)."""
    f0, t0, k = page.evaluate("window.__frames"), time.monotonic(), 0
    while time.monotonic() - t0 < seconds:
        k += 1
        act(k) if act is not None else time.sleep(0.1)
    return (page.evaluate("window.__frames") - f0) / (time.monotonic() - t0), k


def main(cases: list[str]) -> None:
    from playwright.sync_api import sync_playwright

    server = TutorServer("127.0.0.1", 0, workers=1)
    server.start()
    try:
        with sync_playwright() as p:
            browser = shots.launch(p)
            page = browser.new_page(viewport=shots.VIEWPORT)
            page.goto(f"http://127.0.0.1:{server.port}/")
            page.get_by_text("Connected").first.wait_for(timeout=60_000)
            page.get_by_role("slider").first.wait_for(timeout=60_000)
            page.evaluate(COUNTER)
            for case in cases:
                lesson_id, robot = case.split("/")
                session = view._open(page, server, lesson_id, robot)
                time.sleep(4)
                idle, _ = fps(page, 5.0)
                T, gizmo = session.lesson.target(), session.renderer.scene.target
                along = 0.55 if gizmo.translate_only else 0.85
                p0 = T[:3, 3]
                ends, _ = view._to_pixels(
                    page, session, np.array([p0, p0 + along * gizmo.scale * T[:3, 0]])
                )
                grab, d = ends[1], (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
                q0 = session.lesson.q.copy()
                page.mouse.move(*grab)
                page.mouse.down()

                def drag(k: int, grab: np.ndarray = grab, d: np.ndarray = d) -> None:
                    page.mouse.move(*(grab - d * 40 * np.sin(0.15 * k)))
                    time.sleep(0.02)

                dragging, moves = fps(page, 6.0, drag)
                page.mouse.up()
                moved = not np.allclose(session.lesson.q, q0)
                print(
                    f"{case}: idle {idle:.1f} fps, dragging {dragging:.1f} fps "
                    f"({moves} mouse moves in 6 s; the arm moved: {moved})",
                    flush=True,
                )
            browser.close()
    finally:
        server.stop()


if __name__ == "__main__":
    main(sys.argv[1:] or list(CASES))
