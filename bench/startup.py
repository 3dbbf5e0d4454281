"""Startup and per-student costs of the tutor, measured on 127.0.0.1 only.

Measures, for ``python -m jacobian_tutor --no-browser --port 0 --lesson task-space-control``
(the Panda):

- process start → first HTTP 200 on ``/``;
- a new raw websocket client (``tests/wsclient.py``) → its first Panda joint poses, and →
  all of the Panda's meshes; the first client (cold) and later ones (warm);
- a new browser page (Chromium, headless, when present) → the Panda's q7 slider shown and
  the canvas settled;
- server RSS with 0, 1 and N connected clients: the memory each additional student costs.

Run: ``python bench/startup.py [--clients 20] [--no-browser]``; prints a markdown table.
"""

from __future__ import annotations

import argparse
import asyncio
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
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "scripts"))

from wsclient import TutorClient  # noqa: E402

LESSON = "task-space-control"
ARM = "/robots/panda"


def start(lesson: str) -> tuple[subprocess.Popen, int, float, float]:
    """Start the app; return it, its port, seconds to the printed URL and to HTTP 200."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "jacobian_tutor", "--no-browser", "--port", "0", "--lesson", lesson],
        cwd=ROOT,
        env={**os.environ, "XDG_DATA_HOME": tempfile.mkdtemp(prefix="jacobian-tutor-data-")},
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


def main() -> int:
    parser = argparse.ArgumentParser(description="Startup and per-student costs.")
    parser.add_argument("--clients", type=int, default=20, help="raw clients to connect")
    parser.add_argument("--no-browser", action="store_true", help="skip the Chromium part")
    args = parser.parse_args()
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
