"""Reliability under load: connect/disconnect cycles, a client that stops reading, bad names."""

from __future__ import annotations

import asyncio
import re
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
from wsclient import TutorClient

pytestmark = [pytest.mark.slow, pytest.mark.timeout(300)]

ROOT = Path(__file__).resolve().parents[1]
ARM = "/robots/planar2"


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """A tutor process of its own (so its RSS is the server's alone)."""
    db = tmp_path_factory.mktemp("db") / "progress.sqlite3"
    proc = subprocess.Popen(
        [sys.executable, "-m", "jacobian_tutor", "--no-browser", "--port", "0", "--db", str(db),
         "--lesson", "velocity-control"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    port = None
    for line in proc.stdout:
        if m := re.search(r"serving at http://127\.0\.0\.1:(\d+)/", line):
            port = int(m.group(1))
            break
    assert port is not None, "the tutor did not print its URL"
    yield proc, port
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()


async def ready(port: int) -> TutorClient:
    client = await TutorClient.connect(port)
    await client.wait_for(
        lambda c: c.find_gui("q1 [°]") is not None and c.node(f"{ARM}/j1/j2") is not None,
        timeout=30,
    )
    return client


def rss_mb(proc: subprocess.Popen) -> float:
    return psutil.Process(proc.pid).memory_info().rss / 2**20


def test_500_connect_disconnect_cycles_free_their_state(server):
    """After 500 students came and went, the server's RSS is within 20 MB of its start."""
    proc, port = server

    async def cycles(n: int) -> None:
        for _ in range(n):
            client = await ready(port)
            await client.close()

    # Warm up: caches, the first lesson build, viser's thread pool and malloc arenas. Measured:
    # +11.7 MB over the first 100 cycles, then about +0.4 MB per further 100 (no per-student leak).
    asyncio.run(cycles(100))
    time.sleep(1.0)
    before = rss_mb(proc)
    asyncio.run(cycles(500))
    time.sleep(2.0)  # let disconnect handlers run
    after = rss_mb(proc)
    assert proc.poll() is None, "the server died"
    print(f"RSS before {before:.1f} MB, after 500 cycles {after:.1f} MB")
    assert after - before < 20.0, f"RSS grew {after - before:.1f} MB over 500 cycles"


def test_a_client_that_stops_reading_does_not_slow_the_others(server):
    """One student stops reading its socket while dragging; another keeps getting updates."""
    _, port = server

    async def scenario() -> tuple[int, int]:
        stuck, other = await ready(port), await ready(port)
        stuck._reader.cancel()  # stop reading: the TCP window fills, the server must not wait
        for k in range(40):  # the stuck student keeps dragging (its updates pile up server-side)
            await stuck.drag_target((0.3 + 0.01 * k, 1.0, 0.0))
        received = 0
        start = other.stats.frames
        for k in range(20):
            await other.set_slider("q1 [°]", float(-60 + 5 * k))
            await asyncio.sleep(0.05)
        await other.wait_for(lambda c: c.stats.frames > start, timeout=5)
        try:  # frames still on their way count (a loaded CI machine delivered 8 in time)
            await other.wait_for(lambda c: c.stats.frames - start >= 10, timeout=3)
        except TimeoutError:
            pass  # the assertion below says how many arrived
        received = other.stats.frames - start
        j1 = other.pose(f"{ARM}/j1")
        await other.set_slider("q1 [°]", 45.0)
        await other.wait_for(lambda c: c.pose(f"{ARM}/j1") != j1, timeout=5)
        await other.close()
        await stuck.ws.close()
        return received, 20

    received, sent = asyncio.run(scenario())
    assert received >= sent // 2, f"only {received} frames for {sent} slider moves"


def test_unknown_lesson_or_robot_names_are_rejected_for_that_student(server):
    """A forged picker value (unknown lesson or robot) is refused for its sender only."""
    _, port = server

    async def scenario() -> None:
        a, b = await ready(port), await ready(port)
        for label, value in (("Lesson", "no-such-lesson"), ("Robot", "r2d2"), ("Lesson", 3)):
            element = a.find_gui(label)
            assert element is not None, label
            await a.send(
                {"type": "GuiUpdateMessage", "uuid": element.uuid, "updates": {"value": value}}
            )
        await asyncio.sleep(0.5)
        assert a.find_gui("q1 [°]") is not None  # A still has its lesson
        b0 = b.pose(f"{ARM}/j1")
        await b.set_slider("q1 [°]", 33.0)
        await b.wait_for(lambda c: c.pose(f"{ARM}/j1") != b0, timeout=5)
        j1 = a.pose(f"{ARM}/j1")
        await a.set_slider("q1 [°]", -33.0)  # and A is still served
        await a.wait_for(lambda c: c.pose(f"{ARM}/j1") != j1, timeout=5)
        await a.close()
        await b.close()

    asyncio.run(scenario())
