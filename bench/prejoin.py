"""What never-joined, never-reading websockets cost a class server (issue 20).

Starts ``jacobian-tutor serve --workers 1`` (a Panda class, so the shared scene is big) in
a subprocess, opens ``--sockets`` websockets from as many loopback source addresses
(127.0.1.1, 127.0.1.2, ...) that complete the handshake and then never read or send, and
prints the server's resident memory and open file descriptors: before, ``--hold``
seconds after opening, and ``--after`` seconds later (an idle pre-join socket is closed
after ``Budget.idle``, 60 s, since issue 20).

Run: ``python bench/prejoin.py [--sockets 40] [--hold 10] [--after 70]`` (from the
checkout to measure: the server subprocess runs that tree).
"""

from __future__ import annotations

import argparse
import base64
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import viser


def rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def fds(pid: int) -> int:
    return len(os.listdir(f"/proc/{pid}/fd"))


def state(pid: int) -> str:
    return f"{rss_mib(pid):.0f} MiB, {fds(pid)} fds"


def silent_socket(port: int, source: str) -> socket.socket:
    """A websocket handshake from ``source``, then nothing: never reads, never sends."""
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.bind((source, 0))
    sock.connect(("127.0.0.1", port))
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall(
        (
            f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
            f"Sec-WebSocket-Protocol: viser-v{viser.__version__}\r\n\r\n"
        ).encode()
    )
    return sock


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sockets", type=int, default=40)
    p.add_argument("--hold", type=float, default=10.0)
    p.add_argument("--after", type=float, default=70.0)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        port_probe = socket.socket()
        port_probe.bind(("127.0.0.1", 0))
        port = port_probe.getsockname()[1]
        port_probe.close()
        cmd = [sys.executable, "-m", "jacobian_tutor", "serve", "--workers", "1"]
        cmd += ["--host", "127.0.0.1", "--port", str(port), "--db", f"{tmp}/p.sqlite3"]
        cmd += ["--lesson", "nullspace", "--robot", "panda"]
        server = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            assert server.stdout is not None
            for line in server.stdout:
                if "serving at" in line:
                    break
            time.sleep(20.0)  # the preload of the start lesson's robots
            print(
                f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; {a.sockets} silent sockets"
            )
            print(f"before: {rss_mib(server.pid):.0f} MiB, {fds(server.pid)} fds")
            socks = [silent_socket(port, f"127.0.1.{i + 1}") for i in range(a.sockets)]
            time.sleep(a.hold)
            print(f"after {a.hold:.0f} s: {state(server.pid)}")
            time.sleep(a.after)
            print(f"after {a.hold + a.after:.0f} s: {state(server.pid)}")
            for s in socks:
                s.close()
            time.sleep(5.0)
            print(f"5 s after the client closed them: {state(server.pid)}")
        finally:
            server.terminate()
            server.wait(30)
    return 0


if __name__ == "__main__":
    sys.exit(main())
