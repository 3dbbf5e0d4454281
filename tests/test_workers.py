"""``serve --workers N``: several tutor processes on one port (SO_REUSEPORT), one class.

The smoke test starts ``python -m jacobian_tutor serve --workers 2`` as an instructor would, lets
students join until two of them are on different workers (the shared database's presence
rows say which worker holds whom); one passes an exercise, leaves, and comes back until
the kernel hands them to the other worker, where their progress is back; then the
instructor's dashboard lists everyone and "Send everyone to this lesson" moves students of
both workers. No timing assertions.
"""

from __future__ import annotations

import asyncio
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_classroom import ONE_PASSED, pass_jacobian
from wsclient import TutorClient

from jacobian_tutor.app.progress import ProgressStore
from jacobian_tutor.app.server import TutorServer
from jacobian_tutor.app.workers import reserve_port
from jacobian_tutor.lessons.catalog import Registry, lesson_class

pytestmark = [pytest.mark.slow, pytest.mark.timeout(240)]  # several server processes

ROOT = Path(__file__).resolve().parents[1]
CODE, TEACHER = "W0RKRS", "TEACHW2"
GOTO = "manipulability"


def test_two_servers_share_one_port_and_a_taken_port_is_refused():
    """The reuse-port start of :class:`TutorServer`: two servers listen on one port
    (both answer the page); a port held without SO_REUSEPORT is an error, never another
    port chosen silently."""
    reservation = reserve_port("127.0.0.1", 0)
    port = reservation.getsockname()[1]
    servers = [TutorServer("127.0.0.1", port, "jacobian-2dof", reuse_port=True) for _ in "ab"]
    try:
        for s in servers:
            s.start()
        assert [s.port for s in servers] == [port, port]
    finally:
        for s in servers:
            s.stop()
        reservation.close()
    plain = socket.socket()
    plain.bind(("127.0.0.1", 0))
    plain.listen()
    try:
        taken = TutorServer("127.0.0.1", plain.getsockname()[1], "jacobian-2dof", reuse_port=True)
        with pytest.raises(OSError, match="cannot be shared"):
            taken.start()
        with pytest.raises(OSError):
            reserve_port("127.0.0.1", plain.getsockname()[1])
    finally:
        plain.close()


def test_serve_workers_on_a_taken_port_is_a_clear_error():
    plain = socket.socket()
    plain.bind(("127.0.0.1", 0))
    plain.listen()
    try:
        port = str(plain.getsockname()[1])
        out = subprocess.run(
            [sys.executable, "-m", "jacobian_tutor", "serve", "--workers", "2"]
            + ["--host", "127.0.0.1", "--port", port],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=60,
        )
    finally:
        plain.close()
    assert out.returncode == 2, out.stdout + out.stderr
    assert f"cannot serve on 127.0.0.1:{port}" in out.stderr
    assert "Traceback" not in out.stderr


def test_workers_flag_is_checked():
    for argv, message in (
        (["--workers", "2"], "--workers is for serve"),
        (["serve", "--workers", "0"], "--workers must be in 1..256"),
    ):
        out = subprocess.run(
            [sys.executable, "-m", "jacobian_tutor", *argv, "--host", "127.0.0.1", "--port", "0"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert out.returncode == 2 and message in out.stderr, out.stderr


async def join(port: int, code: str, name: str) -> TutorClient:
    client = await TutorClient.connect(port)
    await client.wait_for(lambda c: c.find_gui("Join") is not None, timeout=60)
    if c := client.find_gui("Class code"):
        await client.set_value(c.label, code)  # type: ignore[arg-type]
    if name:
        await client.set_value("Your name", name)
        if client.find_gui("PIN (4 to 8 digits)") is not None:  # chosen at first join
            await client.set_value("PIN (4 to 8 digits)", "2468")
    await client.click("Join")
    return client


def test_serve_with_two_workers_is_one_class(tmp_path):
    db = tmp_path / "class.sqlite3"
    proc = subprocess.Popen(
        [sys.executable, "-m", "jacobian_tutor", "serve", "--host", "127.0.0.1", "--port", "0"]
        + ["--workers", "2", "--lesson", "jacobian-2dof", "--db", str(db)]
        + ["--code", CODE, "--instructor-code", TEACHER],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    output: list[str] = []
    try:
        assert proc.stdout is not None
        port = None
        for line in proc.stdout:
            output.append(line)
            if match := re.search(r"serving at http://127\.0\.0\.1:(\d+)/", line):
                port = int(match.group(1))
                break
        assert port is not None, "".join(output)
        assert any("2 worker processes" in line for line in output), "".join(output)
        asyncio.run(_class_over_two_workers(port, db))
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
    assert proc.returncode == 0, "".join(output) + (proc.stdout.read() if proc.stdout else "")


async def _class_over_two_workers(port: int, db: Path) -> None:
    store = ProgressStore(db)
    students: dict[str, TutorClient] = {}
    worker_of: dict[str, str] = {}  # student name -> backend id (one per worker process)
    try:
        for k in range(16):  # each connection lands on either worker: 2 differ soon
            name = f"student{k}"
            students[name] = await join(port, CODE, name)
            deadline = time.monotonic() + 30
            while name not in worker_of:
                assert time.monotonic() < deadline, f"{name} never appeared in presence"
                await asyncio.sleep(0.2)
                worker_of.update({p.name: p.backend for p in store.present(CODE, 0)})
            if len(set(worker_of.values())) == 2:
                break
        assert len(set(worker_of.values())) == 2, f"every student on one worker: {worker_of}"
        a = next(iter(worker_of))
        b = next(n for n in worker_of if worker_of[n] != worker_of[a])

        await pass_jacobian(students[a])  # on a's worker

        teacher = await join(port, TEACHER, "")
        every = set(worker_of)

        def lists_everyone(c: TutorClient) -> bool:
            text = c.markdown()
            return "on 2 backends" in text and all(f"| {n} |" in text for n in every)

        try:
            await teacher.wait_for(lists_everyone, timeout=30)
        except TimeoutError:
            raise AssertionError(f"dashboard: {teacher.markdown()}\nworkers: {worker_of}") from None
        await teacher.set_value("Lesson", GOTO)
        await teacher.click("Send everyone to this lesson")
        title = f"## {lesson_class(GOTO).title}"
        for name in (a, b):
            await students[name].wait_for(lambda c: title in c.markdown(), timeout=30)
        await teacher.close()

        # Progress follows a student to the other worker (through the shared file): a comes
        # back until the kernel hands them to b's worker.
        first = worker_of[a]
        for _ in range(16):
            await students.pop(a).close()
            while any(p.name == a for p in store.present(CODE, 0)):  # gone at the next beat
                await asyncio.sleep(0.2)
            students[a] = await join(port, CODE, a)
            rows: list = []
            while not rows:
                await asyncio.sleep(0.2)
                rows = [p for p in store.present(CODE, 0) if p.name == a]
            if rows[0].backend != first:
                break
        assert rows[0].backend != first, "16 reconnections all reached the same worker"
        # The other worker lands a where they last were (GOTO, from the shared file's resume
        # key); back in the first lesson, their pass from the first worker is there.
        try:
            await students[a].wait_for(lambda c: title in c.markdown(), timeout=30)
        except TimeoutError:
            places = store.history(CODE)
            raise AssertionError(f"{a} not back in {GOTO}: {rows} {places[-3:]}") from None
        entry = next(e for e in Registry().entries.values() if e.id == "jacobian-2dof")
        first_title = f"## {lesson_class('jacobian-2dof').title}"
        for attempt in range(2):  # picked again once, as a student would, if nothing happened
            await students[a].set_value("Lesson", entry.label)
            try:
                await students[a].wait_for(lambda c: first_title in c.markdown(), timeout=30)
                break
            except TimeoutError:
                if attempt == 1:
                    raise AssertionError(f"{a} never reopened jacobian-2dof") from None
        try:
            await students[a].wait_for(
                lambda c: ONE_PASSED.search(c.markdown()) is not None, timeout=60
            )
        except TimeoutError:
            raise AssertionError(f"no pass shown: {students[a].markdown()[-600:]}") from None
    finally:
        for client in students.values():
            await client.close()
        store.close()
