"""Frames per second of the page in headless Chromium (software WebGL), idle and while the
mouse drags the target gizmo, and the latency from a mouse move to the frame that shows
its result: ``python bench/browser_fps.py [lesson/robot ...]``.

The page counts its own ``requestAnimationFrame`` callbacks (one per frame the browser
paints); the drag moves the mouse back and forth along the gizmo's x arrow for 6 s.

Latency, one mouse move at a time (the press held on the gizmo, 12 moves of 6 px): the
page stamps each ``pointermove`` event (``event.timeStamp``: when the browser created it,
so waiting in the page's queue counts); the tutor's state is polled here until the move
changed it (the arm's q, or a controller's goal); Playwright reports the first websocket
frame the page received after that (viser's socket lives in a Web Worker, out of the page
script's reach), and the page the first animation frame that started after the frame
arrived: the earliest frame that can show the result. The latency is that frame's time
minus the event's (all on the epoch clock: the page's ``performance.timeOrigin + now()``
and this process' ``time.time()``, one machine). A move whose result never arrives in
10 s counts as 10 s.

One in-process tutor on 127.0.0.1 (a free port), Debian's Chromium as tests/test_browser.py
starts it. Prints one line per case; writes nothing (the mesh cache goes to a temp dir
unless ``JACOBIAN_TUTOR_CACHE`` is set). ``JACOBIAN_TUTOR_DISPLAY_TRIANGLES=0`` draws the
meshes as their files hold them (the "before" of an A/B).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
os.environ.setdefault("JACOBIAN_TUTOR_CACHE", tempfile.mkdtemp(prefix="jacobian-tutor-cache-"))

from test_browser import shots  # noqa: E402

from jacobian_tutor.app.framing import project  # noqa: E402
from jacobian_tutor.app.server import TutorServer  # noqa: E402

# Installed before the page's own scripts: the frame counter and the pointer moves.
PROBES = """(() => {
  const now = () => performance.timeOrigin + performance.now();
  window.__frames = 0; window.__frameTimes = []; window.__moves = [];
  const f = () => { window.__frames += 1; window.__frameTimes.push(now());
    if (window.__frameTimes.length > 4000) window.__frameTimes.splice(0, 2000);
    requestAnimationFrame(f); };
  requestAnimationFrame(f);
  window.addEventListener("pointermove",
    (e) => window.__moves.push(performance.timeOrigin + e.timeStamp), true);
})();"""
# The first animation frame that started after epoch-ms ``t`` (null: none yet).
FRAME_AFTER = """(t) => { const f = window.__frameTimes.find((x) => x > t);
  return f === undefined ? null : f; }"""
CASES = (
    "jacobian-2dof/planar2",
    "nullspace/panda",
    "manipulability/panda",
    "manipulability/ur5",
)


def fps(page, seconds: float, act=None) -> tuple[float, int]:
    """Frames per second over ``seconds`` (``act(k)`` called in a loop meanwhile)."""
    f0, t0, k = page.evaluate("window.__frames"), time.monotonic(), 0
    while time.monotonic() - t0 < seconds:
        k += 1
        act(k) if act is not None else time.sleep(0.1)
    return (page.evaluate("window.__frames") - f0) / (time.monotonic() - t0), k


def open_case(page, server, lesson_id: str, robot: str, wait: float = 300.0):
    """Pick the lesson and the robot in the page (as tests/test_browser_view.py does, with
    the long waits of a loaded machine); return the student's session."""
    entry = next(e for e in shots.lesson_entries() if e.id == lesson_id)
    (session,) = server.sessions.values()
    if session.lesson_id != lesson_id:
        shots.pick(page, 0, entry.label)
        page.get_by_role("heading", name=entry.title).first.wait_for(timeout=wait * 1000)
    if session.robot_name != robot:
        shots.pick(page, 1, robot)
    deadline = time.monotonic() + wait
    while (session.lesson_id, session.robot_name) != (lesson_id, robot):
        if time.monotonic() > deadline:
            raise RuntimeError(f"the switch to {lesson_id}/{robot} did not happen")
        time.sleep(0.1)
    page.get_by_text(f"q{session.lesson.robot.nq} [°]").first.wait_for(timeout=wait * 1000)
    shots.dismiss_notifications(page)
    return session


def to_pixels(page, session, points: np.ndarray) -> np.ndarray:
    """Page pixels of world points through the camera the browser reported (the scene
    canvas found and measured in one call: the panel adds canvases meanwhile)."""
    box = page.evaluate(
        """() => { const rs = Array.from(document.querySelectorAll('canvas'))
        .map((c) => c.getBoundingClientRect());
        const r = rs.reduce((a, b) => (b.width * b.height > a.width * a.height ? b : a));
        return {x: r.x, y: r.y, width: r.width, height: r.height}; }"""
    )
    cam = session.client.camera
    uv = project(points, np.asarray(cam.position), np.asarray(cam.look_at), cam.fov, cam.aspect)
    return np.stack(
        [
            box["x"] + (uv[:, 0] + 1) / 2 * box["width"],
            box["y"] + (uv[:, 1] + 1) / 2 * box["height"],
        ],
        axis=1,
    )


def _state(session) -> np.ndarray:
    """What a drag changes: the arm's q (a hand) or the goal (a controller)."""
    lesson = session.lesson
    return lesson.q.copy() if lesson.hand else np.asarray(lesson.target()).copy()


def latencies(
    page, session, received: list[float], grab, d, moves: int = 12, timeout: float = 10.0
) -> list[float]:
    """Seconds from each mouse move's event to the first frame after its result arrived
    (``received``: the epoch times of the websocket frames the page received)."""
    out = []
    for k in range(1, moves + 1):
        before = _state(session)
        n_moves = page.evaluate("window.__moves.length")
        page.mouse.move(*(grab - d * 6 * k))
        deadline = time.monotonic() + timeout
        while np.allclose(_state(session), before) and time.monotonic() < deadline:
            page.wait_for_timeout(5)  # not time.sleep: Playwright reports frames meanwhile
        changed_at = time.time()
        arrived = None
        while arrived is None and time.monotonic() < deadline:
            arrived = min((t for t in received if t >= changed_at), default=None)
            if arrived is None:
                page.wait_for_timeout(5)
        frame = None
        while arrived is not None and frame is None and time.monotonic() < deadline:
            frame = page.evaluate(FRAME_AFTER, arrived * 1000)
            if frame is None:
                page.wait_for_timeout(10)
        moved = page.evaluate(f"window.__moves.slice({n_moves})")
        t_event = moved[0] if moved else changed_at * 1000
        out.append(timeout if frame is None else (frame - t_event) / 1000)
    return out


def main(cases: list[str]) -> None:
    from playwright.sync_api import sync_playwright

    server = TutorServer("127.0.0.1", 0, workers=1)
    server.start()
    try:
        with sync_playwright() as p:
            browser = shots.launch(p)
            page = browser.new_page(viewport=shots.VIEWPORT)
            page.set_default_timeout(180_000)  # a loaded machine: clicks wait for slow frames
            page.add_init_script(PROBES)
            received: list[float] = []
            page.on(
                "websocket",
                lambda ws: ws.on("framereceived", lambda _payload: received.append(time.time())),
            )
            page.goto(f"http://127.0.0.1:{server.port}/")
            page.get_by_text("Connected").first.wait_for()
            page.get_by_role("slider").first.wait_for()
            for case in cases:
                lesson_id, robot = case.split("/")
                session = open_case(page, server, lesson_id, robot)
                time.sleep(4)
                idle, _ = fps(page, 5.0)
                T, gizmo = session.lesson.target(), session.renderer.scene.target
                along = 0.55 if gizmo.translate_only else 0.85
                p0 = T[:3, 3]
                ends = to_pixels(page, session, np.array([p0, p0 + along * gizmo.scale * T[:3, 0]]))
                grab, d = ends[1], (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
                q0 = session.lesson.q.copy()
                page.mouse.move(*grab)
                page.mouse.down()

                def drag(k: int, grab: np.ndarray = grab, d: np.ndarray = d) -> None:
                    page.mouse.move(*(grab - d * 40 * np.sin(0.15 * k)))
                    time.sleep(0.02)

                dragging, moves = fps(page, 6.0, drag)
                moved = not np.allclose(session.lesson.q, q0)
                page.mouse.move(*grab)
                time.sleep(0.5)
                lat = np.array(latencies(page, session, received, grab, d))
                page.mouse.up()
                print(
                    f"{case}: idle {idle:.1f} fps, dragging {dragging:.1f} fps "
                    f"({moves} mouse moves in 6 s; the arm moved: {moved}); "
                    f"move->frame median {np.median(lat) * 1000:.0f} ms, "
                    f"max {lat.max() * 1000:.0f} ms over {len(lat)} moves",
                    flush=True,
                )
            browser.close()
    finally:
        server.stop()


if __name__ == "__main__":
    main(sys.argv[1:] or list(CASES))
