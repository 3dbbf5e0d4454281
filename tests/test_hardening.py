"""The classroom's round-3 hardening (issue 20): what one visitor may take of the server.

Each test was run against the code before its fix and failed there: a request naming
another host (DNS rebinding), a crowd of sockets from one address, idle sockets before
joining, a flood of unknown GUI properties, a port another ``serve`` shares, workers left
behind by a killed parent, a world-readable database.
"""

from __future__ import annotations

import asyncio
import contextlib
import http.client
import logging
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import viser
import websockets
from test_classroom import CODE, TEACHER
from wsclient import CAMERA, TutorClient

from jacobian_tutor.app.classroom import ClassConfig
from jacobian_tutor.app.limits import RepeatFilter, host_allowed, host_names
from jacobian_tutor.app.progress import ProgressStore
from jacobian_tutor.app.server import TutorServer
from jacobian_tutor.app.viser_internals.guard import Budget

pytestmark = pytest.mark.timeout(240)
PROTOCOL = [f"viser-v{viser.__version__}"]


def serve_class(tmp_path: Path, public: tuple[str, ...] = (), **budget: float) -> TutorServer:
    config = ClassConfig(ProgressStore(tmp_path / "p.sqlite3"), CODE, TEACHER, ask_name=True)
    config.budget = Budget(**budget)  # type: ignore[arg-type]
    server = TutorServer(
        "127.0.0.1", 0, "jacobian-2dof", "planar2", config=config, public_names=public
    )
    server.start()
    return server


def status(port: int, host: str) -> int:
    """The HTTP status of ``GET /`` with this ``Host`` header."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        conn.request("GET", "/", headers={"Host": host})
        return conn.getresponse().status
    finally:
        conn.close()


async def raw_status(port: int, hosts: list[str]) -> int:
    """The status of a hand-written ``GET /`` with these ``Host`` headers."""
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    head = "".join(f"Host: {h}\r\n" for h in hosts)
    writer.write(f"GET / HTTP/1.1\r\n{head}Connection: close\r\n\r\n".encode())
    await writer.drain()
    line = await reader.readline()
    writer.close()
    return int(line.split()[1])


# -- Host names (DNS rebinding) ----------------------------------------------------------------
def test_host_names_and_addresses():
    names = host_names("0.0.0.0", ["Tutor.Example."])
    assert names == {"localhost", "tutor.example"}
    assert host_names("class.lan") == {"localhost", "class.lan"}
    for ok in ("127.0.0.1:8080", "10.1.2.3", "[::1]:80", "localhost:1", "TUTOR.example"):
        assert host_allowed(ok, names), ok
    for bad in (None, "", "evil.example", "evil.example:8080", "127.0.0.1.evil.example", "[x"):
        assert not host_allowed(bad, names), bad


def test_a_rebound_name_is_refused(tmp_path):
    """A page of evil.example whose name now points at the class server: its requests carry
    Host: evil.example (and a matching Origin, which the Origin check alone let pass)."""
    server = serve_class(tmp_path, public=("tutor.example",))
    try:
        port = server.port
        assert status(port, "evil.example") == 421
        assert status(port, f"evil.example:{port}") == 421
        for host in (f"127.0.0.1:{port}", f"localhost:{port}", "tutor.example"):
            assert status(port, host) == 200, host

        async def named(name: str) -> websockets.ClientConnection:
            """A websocket to this server from the page of ``name`` (its Host and Origin)."""
            sock = socket.create_connection(("127.0.0.1", port))
            return await websockets.connect(
                f"ws://{name}:{port}", subprotocols=PROTOCOL, origin=f"http://{name}", sock=sock
            )

        async def scenario():
            with pytest.raises(websockets.exceptions.InvalidStatus) as refused:
                await named("evil.example")
            assert refused.value.response.status_code == 421
            ok = await named("tutor.example")
            await ok.close()
            doubled = await asyncio.wait_for(raw_status(port, ["127.0.0.1", "evil.example"]), 30)
            assert doubled == 400  # two Host headers: refused, no traceback

        asyncio.run(scenario())
        assert server.guard is not None and server.guard.refused_hosts >= 3
    finally:
        server.stop()


# -- connections per address, idle sockets before joining, open files ---------------------------
def test_one_address_holds_at_most_its_share(tmp_path):
    """Websockets beyond ``per_address`` from one address are refused (429) while others'
    students still join; when one closes, a new one is let in."""
    server = serve_class(tmp_path, per_address=3)

    async def scenario():
        url = f"ws://127.0.0.1:{server.port}"
        held = [await websockets.connect(url, subprotocols=PROTOCOL) for _ in range(3)]
        for _ in range(3):
            with pytest.raises(websockets.exceptions.InvalidStatus) as refused:
                await websockets.connect(url, subprotocols=PROTOCOL)
            assert refused.value.response.status_code == 429
        await held.pop().close()
        await asyncio.sleep(0.5)
        held.append(await websockets.connect(url, subprotocols=PROTOCOL))
        for ws in held:
            await ws.close()

    try:
        asyncio.run(scenario())
        assert server.guard is not None and server.guard.refused_crowds == 3
    finally:
        server.stop()


def test_an_idle_socket_before_joining_is_closed(tmp_path):
    """A socket that sends nothing before joining is closed after ``idle`` seconds; one
    whose page keeps sending (a student turning the view) stays."""
    server = serve_class(tmp_path, idle=1.0)

    async def scenario():
        url = f"ws://127.0.0.1:{server.port}"
        silent = await websockets.connect(url, subprotocols=PROTOCOL, max_size=None)
        busy = await TutorClient.connect(server.port)
        start = time.monotonic()

        async def drain() -> None:
            with contextlib.suppress(websockets.exceptions.ConnectionClosed):
                async for _ in silent:
                    pass

        reader = asyncio.create_task(drain())
        for _ in range(12):  # 2.4 s of camera messages
            await busy.send(CAMERA)
            await asyncio.sleep(0.2)
        await asyncio.wait_for(reader, 30)
        assert silent.close_code == 1008
        assert time.monotonic() - start < 20
        assert not busy.closed.is_set()
        await busy.close()

    try:
        asyncio.run(scenario())
    finally:
        server.stop()


def test_a_clear_line_in_the_log_near_the_open_file_limit(tmp_path, caplog):
    server = serve_class(tmp_path)
    assert server.guard is not None
    server.guard.open_files = 8  # as if the limit were 8 files: 4 sockets is near it

    async def scenario():
        url = f"ws://127.0.0.1:{server.port}"
        held = [await websockets.connect(url, subprotocols=PROTOCOL) for _ in range(5)]
        await asyncio.sleep(0.5)
        for ws in held:
            await ws.close()

    try:
        with caplog.at_level(logging.WARNING):
            asyncio.run(scenario())
    finally:
        server.stop()
    near = [r.getMessage() for r in caplog.records if "open files in use" in r.getMessage()]
    assert len(near) == 1, near  # one line, not one per socket
    assert "of 8 open files" in near[0]


# -- log flooding ------------------------------------------------------------------------------


def test_unknown_gui_properties_are_dropped_without_a_traceback(tmp_path, caplog):
    """A visitor's GuiUpdateMessage naming a property other than ``value`` (or a value
    viser cannot cast) is dropped with one rate-limited line, no traceback; the field
    still takes a real value."""
    server = serve_class(tmp_path)

    async def scenario():
        eve = await TutorClient.connect(server.port)
        await eve.wait_for(lambda c: c.find_gui("Your name") is not None, timeout=30)
        field = eve.gui_by_label("Your name")
        for updates in ({"bogus": 1}, {"update_cb": "x"}, {"removed": True}, {}):
            for _ in range(50):
                await eve.send({"type": "GuiUpdateMessage", "uuid": field.uuid, "updates": updates})
        await eve.send(
            {"type": "GuiUpdateMessage", "uuid": field.uuid, "updates": {"value": "Eve"}}
        )
        await asyncio.sleep(1.5)
        await eve.close()

    try:
        with caplog.at_level(logging.WARNING):
            asyncio.run(scenario())
    finally:
        server.stop()
    text = "\n".join(r.getMessage() + (r.exc_text or "") for r in caplog.records)
    assert "Traceback" not in text and "AssertionError" not in text
    assert not [r for r in caplog.records if r.exc_info]
    dropped = [r for r in caplog.records if "dropped a GUI update" in r.getMessage()]
    assert dropped  # said, once per message here (the CLI's RepeatFilter limits the file)


def test_repeated_log_lines_are_limited():
    flt = RepeatFilter(burst=3, interval=0.2)

    def record(msg: str) -> logging.LogRecord:
        return logging.LogRecord("x", logging.WARNING, __file__, 1, msg, None, None)

    passed = [flt.filter(record("dropped %s")) for _ in range(1000)]
    assert sum(passed) == 3
    assert flt.filter(record("another line"))
    time.sleep(0.25)
    later = record("dropped %s")
    assert flt.filter(later) and "997 like this left out" in str(later.msg)


# -- the serve command: ports, workers, files ---------------------------------------------------
def cli(*args: str, **kwargs) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "jacobian_tutor", "serve", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        **kwargs,
    )


def wait_serving(proc: subprocess.Popen, timeout: float = 200.0) -> list[str]:
    lines: list[str] = []
    deadline = time.monotonic() + timeout
    assert proc.stdout is not None
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if "serving at" in line:
            return lines
    raise AssertionError(f"not serving: {lines}")


def children(pid: int) -> set[int]:
    """Every live descendant of ``pid`` (scanning /proc)."""
    parents: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if fields[0] != "Z":
                parents[int(entry)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parents.items() if pp in frontier} - found
        found |= frontier
    return found


@pytest.mark.slow  # two server processes
@pytest.mark.parametrize("workers", ["1", "2"])
def test_serve_refuses_a_port_another_server_shares(tmp_path, workers):
    """A port a listener holds with SO_REUSEPORT (as another ``serve --workers`` does) is
    refused: exit 2 and a message, in every worker mode."""
    other = socket.socket()
    other.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    other.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
    other.bind(("127.0.0.1", 0))
    other.listen()
    port = other.getsockname()[1]
    try:
        proc = cli(
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--workers",
            workers,
            "--db",
            str(tmp_path / "p.sqlite3"),
        )
        try:
            out, _ = proc.communicate(timeout=200)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
            raise AssertionError(f"serve started on a port in use: {out}") from None
        assert proc.returncode == 2, out
        assert f"cannot serve on 127.0.0.1:{port}" in out
    finally:
        other.close()


@pytest.mark.slow
def test_workers_die_with_their_parent(tmp_path):
    """kill -9 of ``serve --workers 2`` leaves no worker (nor any other child) behind."""
    proc = cli(
        "--host",
        "127.0.0.1",
        "--port",
        "0",
        "--workers",
        "2",
        "--db",
        str(tmp_path / "p.sqlite3"),
        start_new_session=True,
    )
    left: set[int] = set()
    try:
        wait_serving(proc)
        left = children(proc.pid)
        assert len(left) >= 2
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        deadline = time.monotonic() + 30
        while children_alive(left) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not children_alive(left)
    finally:
        for pid in children_alive(left | children(proc.pid)):  # orphans too
            os.kill(pid, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()


def children_alive(pids: set[int]) -> set[int]:
    alive = set()
    for pid in pids:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            alive.add(pid)
    return alive


def test_serve_keeps_its_files_private_and_raises_the_open_file_limit(tmp_path):
    """``serve`` runs with umask 077 (its journal, exports and logs are the owner's only;
    the database file itself is created 0600 by the store); the soft open-file limit is
    raised to the hard one at start (here from 1,024)."""
    import resource

    hard = resource.getrlimit(resource.RLIMIT_NOFILE)[1]
    low = min(1024, hard)

    def lower() -> None:
        resource.setrlimit(resource.RLIMIT_NOFILE, (low, hard))

    db = tmp_path / "p.sqlite3"
    proc = cli(
        "--host", "127.0.0.1", "--port", "0", "--workers", "1", "--db", str(db), preexec_fn=lower
    )
    try:
        wait_serving(proc)
        assert db.stat().st_mode & 0o777 == 0o600
        status = Path(f"/proc/{proc.pid}/status").read_text()
        assert "Umask:\t0077" in status, status
        limits = Path(f"/proc/{proc.pid}/limits").read_text()
        line = next(x for x in limits.splitlines() if x.startswith("Max open files"))
        assert line.split()[3] == str(hard), line
    finally:
        proc.terminate()
        proc.wait(30)
