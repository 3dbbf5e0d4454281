"""A class over several machines, simulated on one (issue 22 item 3): two ``serve`` groups,
each with its workers, on 127.0.0.2 and 127.0.0.3 (two "machines"), behind one nginx
(``deploy/nginx.conf.template``, sticky per student), sharing one PostgreSQL server.

The first machine is started with the class's codes, the second without: it takes them from
the database (docs/classroom.md's one command per machine). Students join through nginx from
their own loopback addresses; the instructor's dashboard, on either machine, lists everyone;
"Send everyone" moves the students of both; a student whose machine is gone joins the other
and gets their progress back.

Needs nginx and PostgreSQL: skips without them locally, fails under ``CI``.
"""

from __future__ import annotations

import asyncio
import queue
import re
import sys
import time
from dataclasses import dataclass, field

import pytest
from test_nginx import (
    CLASS_CODE,
    EXERCISES,
    INSTRUCTOR_CODE,
    LESSONS,
    SOURCES,
    Nginx,
    TutorClient,
    connect_from,
    land,
    render_nginx_conf,
    spawn,
    stop,
    student_name,
)

from jacobian_tutor.app.progress import open_store
from jacobian_tutor.lessons.catalog import lesson_class

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow]

MACHINES = ("127.0.0.2", "127.0.0.3")  # machine A serves LESSONS[0], machine B LESSONS[1]
GOTO = "nullspace"


@dataclass
class Machine:
    host: str
    lesson: str
    proc: object
    port: int
    codes: tuple[str, str]
    output: list[str] = field(repr=False)


def start_machine(host: str, lesson: str, db: str, codes: bool, workers: int = 2) -> Machine:
    """``serve --host HOST --port 0 --workers 2 --db postgresql://…`` (with the class's
    codes, or none: then the database's), as docs/classroom.md gives it per machine."""
    given = ["--code", CLASS_CODE, "--instructor-code", INSTRUCTOR_CODE] if codes else []
    proc, lines, keep = spawn(
        [sys.executable, "-m", "jacobian_tutor", "serve", "--workers", str(workers)]
        + ["--host", host, "--port", "0", "--lesson", lesson, "--robot", "planar2"]
        + ["--db", db, *given]
    )
    port, found = None, None
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (port is None or found is None):
        try:
            line = lines.get(timeout=0.5)
        except queue.Empty:
            if proc.poll() is not None:
                break
            continue
        if m := re.search(rf"serving at http://{re.escape(host)}:(\d+)/", line):
            port = int(m.group(1))
        if m := re.search(r"class code: (\S+)\s+instructor code: (\S+)", line):
            found = (m.group(1), m.group(2))
    if port is None or found is None:
        stop(proc)
        raise AssertionError(f"machine {host} did not start:\n{''.join(keep)}")
    return Machine(host, lesson, proc, port, found, keep)


def start_nginx(prefix, machines: list[Machine]) -> Nginx:
    from test_nginx import free_port, nginx_binary

    binary = nginx_binary()
    port = free_port()
    conf = prefix / "nginx.conf"
    conf.write_text(
        render_nginx_conf.render(f"127.0.0.1:{port}", [f"{m.host}:{m.port}" for m in machines])
    )
    proc, lines, keep = spawn(
        [binary, "-c", str(conf), "-p", f"{prefix}/", "-e", str(prefix / "error.log")]
        + ["-g", "daemon off;"]
    )
    import socket

    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            socket.create_connection(("127.0.0.1", port), 0.5).close()
            return Nginx(proc, port, prefix)
        except OSError:
            time.sleep(0.05)
    stop(proc)
    raise AssertionError(f"nginx did not start: {''.join(keep)}")


@pytest.fixture
def two_machines(tmp_path, postgres):
    from test_nginx import nginx_binary

    nginx_binary()  # skip (fail under CI) before starting anything
    db = postgres.new_database()
    machines: list[Machine] = []
    nginx = None
    try:
        machines.append(start_machine(MACHINES[0], LESSONS[0], db, codes=True))
        machines.append(start_machine(MACHINES[1], LESSONS[1], db, codes=False))
        nginx = start_nginx(tmp_path, machines)
        yield nginx, machines, db
    finally:
        if nginx is not None:
            stop(nginx.proc)
        for m in machines:
            stop(m.proc)


async def connect_to(source: str, host: str, port: int) -> TutorClient:
    """A raw viser client from ``source`` straight to one machine (not through nginx)."""
    import viser
    import websockets
    from websockets.typing import Subprotocol
    from wsclient import CAMERA

    ws = await websockets.connect(
        f"ws://{host}:{port}",
        subprotocols=[Subprotocol(f"viser-v{viser.__version__}")],
        max_size=None,
        open_timeout=10,
        local_addr=(source, 0),
    )
    client = TutorClient(ws)
    await client.send(CAMERA)
    return client


def lesson_title(lesson: str) -> str:
    return f"## {lesson_class(lesson).title}"


def test_two_machines_share_one_class_through_postgres(two_machines):
    """The second machine takes the class's codes from the database; the dashboard on
    either lists the students of both; "Send everyone" moves both; a student whose machine
    stopped joins the other one and finds their pass there."""
    nginx, (a_machine, b_machine), db = two_machines
    # The second machine took the class's codes from the database.
    assert a_machine.codes == b_machine.codes == (CLASS_CODE, INSTRUCTOR_CODE)

    async def scenario() -> dict[str, float]:
        on: dict[str, tuple[str, TutorClient]] = {}  # lesson (= machine) -> (source, client)
        sources = iter(SOURCES)
        for source in sources:
            client, lesson = await land(source, nginx.port)
            if lesson in on:
                await client.close()
            else:
                on[lesson] = (source, client)
            if len(on) == 2:
                break
        assert len(on) == 2, "every address landed on one machine"
        (src_a, a), (src_b, b) = on[LESSONS[0]], on[LESSONS[1]]
        name_a, name_b = student_name(src_a), student_name(src_b)

        # A passes machine A's exercise (stored in PostgreSQL by A's worker).
        answers, button = EXERCISES[LESSONS[0]]
        for label, answer in answers.items():
            await a.set_value(label, answer)
        await a.click(button)
        store = open_store(db)
        try:
            deadline = time.monotonic() + 15
            while dict((n, p) for n, p, _ in store.summary(CLASS_CODE)).get(name_a, 0) < 1:
                assert time.monotonic() < deadline, store.summary(CLASS_CODE)
                await asyncio.sleep(0.1)
        finally:
            store.close()

        # The instructor, on whichever machine nginx gives them, sees both students.
        teacher = await connect_from(next(sources), nginx.port)
        await teacher.wait_for(lambda c: c.find_gui("Join") is not None, timeout=30)
        await teacher.set_value("Class code", INSTRUCTOR_CODE)
        await teacher.click("Join")
        t0 = time.monotonic()
        await teacher.wait_for(
            lambda c: (
                f"| {name_a} | {LESSONS[0]} |" in c.markdown()
                and f"| {name_b} | {LESSONS[1]} |" in c.markdown()
            ),
            timeout=20,
        )
        listed = time.monotonic() - t0

        # "Send everyone" reaches the students of both machines.
        await teacher.set_value("Lesson", GOTO)
        t0 = time.monotonic()
        await teacher.click("Send everyone to this lesson")
        await a.wait_for(lambda c: lesson_title(GOTO) in c.markdown(), timeout=20)
        await b.wait_for(lambda c: lesson_title(GOTO) in c.markdown(), timeout=20)
        moved = time.monotonic() - t0
        await teacher.close()
        await b.close()
        await a.close()

        # Machine A goes away; its student joins on machine B and gets their pass back.
        await asyncio.to_thread(stop, a_machine.proc)
        back = await connect_to(src_a, b_machine.host, b_machine.port)
        await back.wait_for(lambda c: c.find_gui("Join") is not None, timeout=30)
        await back.set_value("Class code", CLASS_CODE)
        await back.set_value("Your name", name_a)
        await back.set_value("PIN (4 to 8 digits)", "2468")
        await back.click("Join")
        await back.wait_for(lambda c: c.find_gui("Lesson") is not None, timeout=30)
        await back.set_value("Lesson", LESSONS[0])
        await back.wait_for(lambda c: lesson_title(LESSONS[0]) in c.markdown(), timeout=30)
        await back.wait_for(lambda c: "✓ **Passed.**" in c.markdown(), timeout=15)
        await back.close()
        return {"listed": listed, "moved": moved}

    try:
        timings = asyncio.run(scenario())
    except (AssertionError, TimeoutError, asyncio.TimeoutError) as exc:  # say where it stood
        tails = {m.host: "".join(m.output[-30:]) for m in (a_machine, b_machine)}
        raise AssertionError(f"{type(exc).__name__}: {exc}\nmachine output: {tails}") from exc
    print(
        f"dashboard listed both machines' students after {timings['listed']:.2f} s;"
        f" send everyone moved both after {timings['moved']:.2f} s"
    )
