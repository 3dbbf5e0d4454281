"""Startup and per-student costs of the tutor, measured on 127.0.0.1 only.

Measures, for ``python -m jacobian_tutor --no-browser --port 0 --lesson task-space-control``
(the Panda):

- process start → first HTTP 200 on ``/``;
- a new raw websocket client (``tests/wsclient.py``) → its first Panda joint poses, and →
  all of the Panda's meshes; the first client (cold) and later ones (warm);
- a new browser page (Chromium, headless, when present) → the Panda's q7 slider shown and
  the canvas settled;
- server RSS with 0, 1 and N connected clients: the memory each additional student costs;
- a lesson switch in the browser (``--switch``, Chromium): press "Next lesson" or pick a
  lesson in the picker, and time until the new lesson is on screen, against a full reload
  of the page in the same run (see :func:`switches`).

Run: ``python bench/startup.py [--clients 20] [--no-browser]``; prints a markdown table.
``python bench/startup.py --switch [--rounds 3] [--tree DIR]`` times only the switches, with
the tutor started from the checkout ``DIR`` (default: this one), for an A/B of two trees
with this same bench.
"""

from __future__ import annotations

import argparse
import asyncio
import functools
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import psutil

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests"), str(ROOT / "scripts")]

from wsclient import TutorClient  # noqa: E402

LESSON = "task-space-control"
ARM = "/robots/panda"


def start(lesson: str, tree: Path = ROOT) -> tuple[subprocess.Popen, int, float, float]:
    """Start the app (from the checkout ``tree``); return it, its port, seconds to the
    printed URL and to HTTP 200."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "jacobian_tutor", "--no-browser", "--port", "0", "--lesson", lesson],
        cwd=tree,
        env={
            **os.environ,
            "PYTHONPATH": str(tree),
            "XDG_DATA_HOME": tempfile.mkdtemp(prefix="jacobian-tutor-data-"),
        },
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    assert proc.stdout is not None
    port = None
    for line in proc.stdout:
        match = re.search(r"serving at http://127\.0\.0\.1:(\d+)/", line)
        if match:
            port = int(match.group(1))
            break
    if port is None:
        raise RuntimeError("the app did not print its URL")
    t_url = time.perf_counter() - t0
    while True:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5) as r:
                if r.status == 200:
                    break
        except OSError:
            time.sleep(0.01)
    return proc, port, t_url, time.perf_counter() - t0


def panda_ready(c: TutorClient) -> bool:
    node = c.node(f"{ARM}/j1")
    return node is not None and node.owner != ""


def meshes_in(c: TutorClient) -> int:
    return sum(
        1
        for (owner, name), n in c.nodes.items()
        if name.startswith(ARM) and n.type == "MeshMessage"
    )


async def one_client(port: int, n_meshes: int | None) -> tuple[TutorClient, float, float]:
    """Connect; return the client, seconds to its first Panda poses and to all meshes."""
    t0 = time.perf_counter()
    c = await TutorClient.connect(port)
    await c.wait_for(panda_ready, timeout=120)
    t_poses = time.perf_counter() - t0
    if n_meshes is None:
        await asyncio.sleep(1.0)  # the cold client: learn how many meshes there are
    else:
        await c.wait_for(lambda c: meshes_in(c) >= n_meshes, timeout=120)
    return c, t_poses, time.perf_counter() - t0


async def clients(port: int, pid: int, n: int) -> dict[str, float]:
    proc = psutil.Process(pid)
    cold, cold_poses, _ = await one_client(port, None)  # right after start: meshes loading
    n_meshes = meshes_in(cold)
    sent = cold.stats.bytes
    await cold.close()
    await asyncio.sleep(1.0)
    rss0 = proc.memory_info().rss
    first = await one_client(port, n_meshes)
    await asyncio.sleep(0.5)
    rss1 = proc.memory_info().rss
    warm = [first, *[await one_client(port, n_meshes) for _ in range(n - 1)]]
    await asyncio.sleep(1.0)
    rssn = proc.memory_info().rss
    poses = sorted(t for _, t, _ in warm)
    meshes = sorted(t for _, _, t in warm)
    for c, _, _ in warm:
        await c.close()
    return {
        "meshes": n_meshes,
        "cold_poses": cold_poses,
        "warm_poses": poses[len(poses) // 2],
        "warm_meshes": meshes[len(meshes) // 2],
        "rss0": rss0 / 2**20,
        "rss1": rss1 / 2**20,
        "rssn": rssn / 2**20,
        "per_client": (rssn - rss1) / 2**20 / max(1, n - 1),
        "bytes": sent / 2**20,
    }


def browser(port: int) -> dict[str, float]:
    import screenshots as shots
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = shots.launch(p)
        t0 = time.perf_counter()
        page = b.new_page(viewport=shots.VIEWPORT)
        page.goto(f"http://127.0.0.1:{port}/")
        page.get_by_text("Connected").first.wait_for(timeout=120_000)
        t_connected = time.perf_counter() - t0
        page.get_by_text("q7 [°]").first.wait_for(timeout=120_000)
        t_slider = time.perf_counter() - t0
        shots.dismiss_notifications(page)
        shots.settle(page, timeout=30.0)
        t_settled = time.perf_counter() - t0
        b.close()
    return {"connected": t_connected, "slider": t_slider, "settled": t_settled}


# Lesson switches timed in the browser, in this order (the tutor starts in manipulability on
# planar2, so planar2, planar3, the Panda and the UR5 are all preloaded): (how, lesson, robot).
# "next": the lesson's "Next lesson" button; "pick": the picker's lesson dropdown; "reload":
# the page reloaded (a local tutor's page returns to the lesson it was in).
SWITCH_START = "manipulability"
SWITCHES = (
    ("pick", "jacobian-2dof", "planar2"),  # the robot stays
    ("next", "singularity-lock", "planar2"),  # the robot stays
    ("pick", "screw-axes", "ur5"),  # another robot (its meshes already in the page)
    ("pick", "manipulability-measures", "ur5"),  # the robot stays (the UR5)
    ("next", "task-space-control", "panda"),  # another robot
    ("reload", "task-space-control", "panda"),  # the whole page
    ("pick", SWITCH_START, "planar2"),  # back to the start, for the next round
)

# Installed before the page's own scripts (also after a reload): the time of every animation
# frame the page starts and of every click (the press released), on the epoch clock.
FRAME_PROBE = """(() => {
  window.__frameTimes = []; window.__clicks = [];
  window.addEventListener("pointerup",
    (e) => window.__clicks.push(performance.timeOrigin + e.timeStamp), true);
  const f = () => { window.__frameTimes.push(performance.timeOrigin + performance.now());
    if (window.__frameTimes.length > 4000) window.__frameTimes.splice(0, 2000);
    requestAnimationFrame(f); };
  requestAnimationFrame(f);
})();"""
# Resolves (epoch ms) at the first animation frame at which the lesson's heading and its last
# joint slider are shown and no other lesson heading is: the frame that paints them.
SHOWN = """([title, slider]) => new Promise((resolve) => {
  const shown = (el) => el.getClientRects().length > 0;
  const check = () => {
    const texts = (sel) => [...document.querySelectorAll(sel)].filter(shown)
      .map((e) => e.textContent.trim());
    const hs = texts("h2"), labels = texts("label");
    if (hs.includes(title) && hs.length === 1 && labels.includes(slider))
      resolve(performance.timeOrigin + performance.now());
    else requestAnimationFrame(check);
  };
  requestAnimationFrame(check);
})"""
FRAME_AFTER = """(t) => { const f = window.__frameTimes.find((x) => x > t);
  return f === undefined ? null : f; }"""


class ArmFrames:
    """Epoch times of the websocket frames the page received that brought a student's arm
    (the client's own ``/robots/<robot>`` root) or a lesson's heading, and how many mesh
    messages each frame had."""

    def __init__(self) -> None:
        self.arms: list[tuple[float, str]] = []  # (epoch s, robot)
        self.headings: list[tuple[float, str]] = []  # (epoch s, markdown)
        self.meshes: list[tuple[float, int]] = []  # (epoch s, mesh messages in the frame)
        self.sent: list[float] = []  # epoch s of every frame the page sent

    def attach(self, page) -> None:
        from wsclient import decode_frame

        def on_frame(payload: bytes | str) -> None:
            at = time.time()
            if isinstance(payload, str):
                return
            try:
                messages = decode_frame(payload)
            except Exception:  # noqa: BLE001 - not a viser frame
                return
            n = sum(1 for m in messages if m.get("type") == "MeshMessage")
            if n:
                self.meshes.append((at, n))
            for m in messages:
                text = str(m.get("props", {}).get("_markdown", ""))
                if m.get("type") == "GuiMarkdownMessage" and text.startswith("## "):
                    self.headings.append((at, text))
                name = str(m.get("name", ""))
                if (
                    m.get("type") == "FrameMessage"
                    and m.get("owner")
                    and name.startswith("/robots/")
                    and name.count("/") == 2
                ):
                    self.arms.append((at, name.split("/")[2]))

        def on_socket(ws) -> None:
            ws.on("framereceived", on_frame)
            ws.on("framesent", lambda _payload: self.sent.append(time.time()))

        page.on("websocket", on_socket)

    def arm_after(self, t: float, robot: str, title: str) -> float | None:
        """When the arm of the lesson titled ``title`` arrived after ``t``: with a new arm
        root, or (an arm kept from the last lesson) with the lesson's panel, whose batch
        brings the lesson's pose."""
        built = next((at for at, h in self.headings if at >= t and h[3:].startswith(title)), None)
        root = next((at for at, r in self.arms if at >= t and r == robot), None)
        if root is not None and (built is None or root <= built + 0.5):
            return root
        return built

    def meshes_after(self, t: float) -> int:
        return sum(n for at, n in self.meshes if at >= t)


@functools.cache
def _registry():
    from jacobian_tutor.lessons.catalog import Registry

    return Registry()


def switch_once(page, frames: ArmFrames, how: str, lesson_id: str, robot: str) -> dict:
    """Do one switch (or reload) as a student does; seconds until the new lesson's heading,
    its last joint slider and its arm are on screen."""
    import screenshots as shots

    registry = _registry()
    entry = registry.get(lesson_id)
    nq = registry.create(lesson_id, robot).robot.nq
    slider = f"q{nq} [°]"
    t0 = time.time()
    if how == "next":
        page.get_by_role("button", name=re.compile(r"^Next lesson")).first.click()
    elif how == "pick":
        shots.pick(page, 0, entry.label)
    else:
        page.reload()
    if how != "reload":  # from the student's click (the option's, in the picker)
        t0 = page.evaluate("window.__clicks[window.__clicks.length - 1]") / 1000
    shown_ms = page.evaluate(SHOWN, [entry.title, slider])
    deadline = time.monotonic() + 60
    page.wait_for_timeout(100)  # the frames Playwright has not reported yet
    arm = frames.arm_after(t0, robot, entry.title)
    while arm is None and time.monotonic() < deadline:
        page.wait_for_timeout(20)
        arm = frames.arm_after(t0, robot, entry.title)
    if arm is None:
        raise RuntimeError(f"{how} {lesson_id}/{robot}: its arm never arrived")
    # On screen: painted at the end of the frame that showed the text (the next frame's
    # start). The arm comes in the same batch as the panel, and the page draws a batch's
    # scene changes in the frame that applies it, before that batch's panel is shown; the
    # frame after the one that could first take the batch in is the arm's earliest.
    text = _frame_after(page, shown_ms, deadline)
    drawn = _frame_after(page, _frame_after(page, arm * 1000, deadline), deadline)
    page.wait_for_timeout(1500)  # let the page settle before the next switch
    return {
        "how": how,
        "case": f"{lesson_id}/{robot}",
        "text": text / 1000 - t0,
        "arm": drawn / 1000 - t0,
        "total": max(text, drawn) / 1000 - t0,  # (the text, in practice)
        "meshes": frames.meshes_after(t0),
        "sent": next((at for at in frames.sent if at >= t0), math.inf) - t0,
        "arrived": arm - t0,
        "t0": t0,
    }


def _frame_after(page, t_ms: float, deadline: float) -> float:
    """Epoch ms of the first animation frame the page started after ``t_ms`` (inf: none
    before ``deadline``)."""
    while time.monotonic() < deadline:
        frame = page.evaluate(FRAME_AFTER, t_ms)
        if frame is not None:
            return float(frame)
        page.wait_for_timeout(20)
    return math.inf


def switches(port: int, rounds: int) -> list[dict]:
    """Every switch of :data:`SWITCHES`, ``rounds`` times, in one Chromium page."""
    import screenshots as shots
    from playwright.sync_api import sync_playwright

    out = []
    with sync_playwright() as p:
        b = shots.launch(p)
        page = b.new_page(viewport=shots.VIEWPORT)
        page.set_default_timeout(120_000)
        page.add_init_script(FRAME_PROBE)
        frames = ArmFrames()
        frames.attach(page)
        errors: list[str] = []
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(f"http://127.0.0.1:{port}/")
        page.get_by_text("Connected").first.wait_for()
        page.get_by_text("q2 [°]").first.wait_for()
        shots.dismiss_notifications(page)
        shots.settle(page, timeout=30.0)
        for _ in range(rounds):
            for how, lesson_id, robot in SWITCHES:
                out.append(switch_once(page, frames, how, lesson_id, robot))
                out[-1]["errors"] = len(errors)
                print(json.dumps(out[-1]), file=sys.stderr, flush=True)
        b.close()
    if errors:
        print(f"{len(errors)} console errors, the first: {errors[0]}", file=sys.stderr)
    return out


def switch_table(results: list[dict]) -> str:
    """Median and range per switch, seconds from the student's click (the reload: from
    ``page.reload()``)."""
    lines = [
        "| switch | to | page sent it | new lesson's batch arrived | text and arm on screen "
        "(range) | mesh messages |",
        "|:--|:--|--:|--:|--:|--:|",
    ]
    seen: dict[tuple[str, str], list[dict]] = {}
    for r in results:
        seen.setdefault((r["how"], r["case"]), []).append(r)
    for (how, case), rs in seen.items():
        med = {k: sorted(r[k] for r in rs)[len(rs) // 2] for k in ("sent", "arrived", "total")}
        lo, hi = min(r["total"] for r in rs), max(r["total"] for r in rs)
        meshes = "/".join(str(r["meshes"]) for r in rs)
        lines.append(
            f"| {how} | {case} | {med['sent']:.2f} | {med['arrived']:.2f} | "
            f"{med['total']:.2f} ({lo:.2f}–{hi:.2f}) | {meshes} |"
        )
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description="Startup and per-student costs.")
    parser.add_argument("--clients", type=int, default=20, help="raw clients to connect")
    parser.add_argument("--no-browser", action="store_true", help="skip the Chromium part")
    parser.add_argument("--switch", action="store_true", help="time only lesson switches")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of switches")
    parser.add_argument("--tree", type=Path, default=ROOT, help="checkout the tutor runs from")
    args = parser.parse_args()
    if args.switch:
        proc, port, _, _ = start(SWITCH_START, args.tree.resolve())
        try:
            results = switches(port, args.rounds)
        finally:
            proc.terminate()
            proc.wait(timeout=15)
        print(switch_table(results))
        return 0
    proc, port, t_url, t_http = start(LESSON)
    try:
        r = asyncio.run(clients(port, proc.pid, args.clients))
        b = None if args.no_browser or not Path("/usr/bin/chromium").exists() else browser(port)
    finally:
        proc.terminate()
        proc.wait(timeout=15)
    rows = [
        ("start → URL printed", f"{t_url:.2f} s"),
        ("start → first HTTP 200 on /", f"{t_http:.2f} s"),
        ("HTTP 200 → first raw client's Panda poses (cold)", f"{r['cold_poses'] * 1e3:.0f} ms"),
        ("later raw client → its Panda poses (median)", f"{r['warm_poses'] * 1e3:.0f} ms"),
        (f"later raw client → all {r['meshes']} Panda meshes", f"{r['warm_meshes'] * 1e3:.0f} ms"),
        ("data sent to one new client", f"{r['bytes']:.1f} MiB"),
        ("server RSS, no client / 1 client", f"{r['rss0']:.0f} / {r['rss1']:.0f} MiB"),
        (f"server RSS, {args.clients} clients", f"{r['rssn']:.0f} MiB"),
        ("RSS per additional client", f"{r['per_client']:.2f} MiB"),
    ]
    if b is not None:
        rows += [
            ('browser page → "Connected"', f"{b['connected']:.2f} s"),
            ("browser page → Panda panel (q7 slider)", f"{b['slider']:.2f} s"),
            ("browser page → canvas settled (Panda drawn)", f"{b['settled']:.2f} s"),
        ]
    print("| measure | value |\n|:--|--:|")
    for name, value in rows:
        print(f"| {name} | {value} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
