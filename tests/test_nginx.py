"""Several tutor processes behind nginx (``deploy/``): sticky routing, isolated students,
one shared progress database.

Two backends are started as an instructor would (``python -m jacobian_tutor serve``, one class code,
one ``--db`` file), each in a different lesson so a client can tell from its panel which
backend it reached; nginx is started from ``deploy/nginx.conf.template`` in ``tmp_path``. Clients connect through nginx
from different loopback source addresses (127.0.0.2, 127.0.0.3, …: Linux routes all of
127.0.0.0/8 to ``lo``), which is what students on different laptops look like to nginx.

Needs Debian's ``nginx`` (``apt-get install -y nginx``); without it these tests skip with
the reason, and fail when the environment variable ``CI`` is set.
"""

from __future__ import annotations

import asyncio
import contextlib
import http.client
import os
import queue
import re
import shutil
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import pytest
import viser
import websockets
from script_module import load_script
from websockets.typing import Subprotocol
from wsclient import CAMERA, TutorClient

from jacobian_tutor.app.classroom import STALE_AFTER
from jacobian_tutor.app.progress import ProgressStore
from jacobian_tutor.lessons.catalog import lesson_class

pytestmark = [pytest.mark.timeout(240), pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[1]
ARM = "/robots/planar2"
LESSONS = ("jacobian-2dof", "manipulability")  # backend A, backend B
TITLES = {lesson: lesson_class(lesson).title for lesson in LESSONS}
SOURCES = [f"127.0.0.{k}" for k in range(2, 40)]  # stand-ins for the lab's laptops
CLASS_CODE, INSTRUCTOR_CODE = "TESTCLASS", "TESTTEACH"
SHARED_DB = "shared.sqlite3"
EXERCISES = {  # lesson -> (answers typed, button pressed): a pass and a fail
    "jacobian-2dof": (
        {
            "J[1,1] = ∂x/∂θ1": "-l1*sin(t1) - l2*sin(t1+t2)",
            "J[1,2] = ∂x/∂θ2": "-l2*sin(t1+t2)",
            "J[2,1] = ∂y/∂θ1": "l1*cos(t1) + l2*cos(t1+t2)",
            "J[2,2] = ∂y/∂θ2": "l2*cos(t1+t2)",
        },
        "Check my Jacobian",
    ),
    "manipulability": ({}, "Check κ"),
}


render_nginx_conf = load_script("deploy/render_nginx_conf.py")


def nginx_binary() -> str:
    """The nginx executable, or skip (fail under ``CI``) with the reason."""
    found = shutil.which("nginx") or next(
        (p for p in ("/usr/sbin/nginx", "/usr/local/sbin/nginx") if os.access(p, os.X_OK)), None
    )
    if found is None:
        reason = "nginx is not installed (apt-get install -y nginx)"
        if os.environ.get("CI"):
            pytest.fail(f"the nginx tests need nginx under CI: {reason}")
        pytest.skip(reason)
    return found


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


# -- processes -------------------------------------------------------------------------


@dataclass
class Backend:
    lesson: str
    proc: subprocess.Popen[str]
    port: int
    output: list[str]


def _drain(proc: subprocess.Popen[str], lines: queue.Queue[str], keep: list[str]) -> None:
    assert proc.stdout is not None
    for line in proc.stdout:  # keep reading so a chatty backend never blocks on its pipe
        keep.append(line)
        lines.put(line)


def spawn(
    args: list[str], env: dict[str, str] | None = None
) -> tuple[subprocess.Popen[str], queue.Queue[str], list[str]]:
    """Start ``args`` in the repository (``env``: None inherits ours) with stdout and stderr
    merged into one pipe that a thread keeps reading: each line goes to the queue (for a
    caller waiting on one line) and to the list (the whole output, for messages)."""
    proc = subprocess.Popen(
        args, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    lines: queue.Queue[str] = queue.Queue()
    keep: list[str] = []
    threading.Thread(target=_drain, args=(proc, lines, keep), daemon=True).start()
    return proc, lines, keep


def start_backend(lesson: str, db: Path, timeout: float = 90.0) -> Backend:
    """``python -m jacobian_tutor serve --host 127.0.0.1 --port 0 --lesson LESSON --db DB`` (the
    classroom mode, with the class code), as ``deploy/run_class.sh`` starts each backend;
    waits for its URL line."""
    proc, lines, keep = spawn(
        [sys.executable, "-m", "jacobian_tutor", "serve", "--workers", "1"]
        + ["--host", "127.0.0.1", "--port", "0"]
        + ["--lesson", lesson, "--robot", "planar2", "--db", str(db)]
        + ["--code", CLASS_CODE, "--instructor-code", INSTRUCTOR_CODE]
    )
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            line = lines.get(timeout=0.5)
        except queue.Empty:
            if proc.poll() is not None:
                break
            continue
        match = re.search(r"serving at http://127\.0\.0\.1:(\d+)/", line)
        if match:
            return Backend(lesson, proc, int(match.group(1)), keep)
    stop(proc)
    raise AssertionError(f"backend {lesson} did not print its URL:\n{''.join(keep)}")


def stop(proc: subprocess.Popen[str], timeout: float = 15.0) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=timeout)


@dataclass
class Nginx:
    proc: subprocess.Popen[str]
    port: int
    prefix: Path

    def access_log(self) -> list[tuple[str, str, str]]:
        """``(remote address, request line, upstream address)`` of each logged request."""
        path = self.prefix / "access.log"
        text = path.read_text(encoding="utf-8") if path.exists() else ""
        pattern = r'^(\S+) \[[^\]]*\] "([^"]*)" \d+ upstream=(\S+)'
        return [(m[1], m[2], m[3]) for m in re.finditer(pattern, text, re.M)]


STICKY = "hash $remote_addr consistent;"


def start_nginx(binary: str, prefix: Path, backends: list[Backend], balance: str = STICKY) -> Nginx:
    """nginx in the foreground with the rendered template, listening on 127.0.0.1
    (``balance`` replaces the template's balancing directive, for comparisons)."""
    error_log = prefix / "error.log"
    for _ in range(3):  # the free port may be taken between probing and binding
        port = free_port()
        conf = prefix / "nginx.conf"
        text = render_nginx_conf.render(
            f"127.0.0.1:{port}", [f"127.0.0.1:{b.port}" for b in backends]
        )
        assert STICKY in text
        conf.write_text(text.replace(STICKY, balance), encoding="utf-8")
        proc = subprocess.Popen(
            [binary, "-c", str(conf), "-p", f"{prefix}/", "-e", str(error_log)]
            + ["-g", "daemon off;"],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and proc.poll() is None:
            with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 0.5):
                return Nginx(proc, port, prefix)
            time.sleep(0.05)
        stop(proc)
    log = error_log.read_text(encoding="utf-8") if error_log.exists() else ""
    out = proc.stdout.read() if proc.stdout is not None else ""
    raise AssertionError(f"nginx did not start:\n{out}\n{log}")


@pytest.fixture
def nginx_binary_path() -> str:
    return nginx_binary()


@pytest.fixture
def classroom(
    request: pytest.FixtureRequest, tmp_path: Path, nginx_binary_path: str
) -> Iterator[tuple[Nginx, list[Backend]]]:
    """Two backends sharing one progress database, nginx in front; all stopped after.
    Parametrize indirectly with another balancing directive to compare."""
    balance = getattr(request, "param", STICKY)
    backends: list[Backend] = []
    nginx: Nginx | None = None
    try:
        for lesson in LESSONS:
            backends.append(start_backend(lesson, tmp_path / SHARED_DB))
        nginx = start_nginx(nginx_binary_path, tmp_path, backends, balance)
        yield nginx, backends
    finally:
        if nginx is not None:
            stop(nginx.proc)
        for b in backends:
            stop(b.proc)


# -- clients ---------------------------------------------------------------------------


async def connect_from(source: str, port: int) -> TutorClient:
    """A raw viser client whose TCP connection comes from ``source`` (a 127.x address)."""
    ws = await websockets.connect(
        f"ws://127.0.0.1:{port}",
        subprotocols=[Subprotocol(f"viser-v{viser.__version__}")],
        max_size=None,
        open_timeout=10,
        local_addr=(source, 0),  # passed on to loop.create_connection
    )
    client = TutorClient(ws)
    await client.send(CAMERA)
    return client


def lesson_of(client: TutorClient) -> str | None:
    """Which backend the client reached: the lesson whose header its panel shows."""
    text = client.markdown()
    found = [lesson for lesson, title in TITLES.items() if f"## {title}" in text]
    return found[0] if len(found) == 1 else None


def arm_poses(client: TutorClient) -> dict[str, tuple[tuple[float, ...], tuple[float, ...]]]:
    return {k: v for k, v in client.poses(ARM).items() if k.count("/") <= 4}


def _ready(c: TutorClient) -> bool:
    node = c.node(f"{ARM}/j1/j2")
    return (
        lesson_of(c) is not None
        and c.find_gui("q1 [°]") is not None
        and node is not None
        and node.owner != ""
    )


def student_name(source: str) -> str:
    return "student " + source.rsplit(".", 1)[1]


async def land(source: str, port: int) -> tuple[TutorClient, str]:
    """Connect from ``source`` and join the class (code + name, as a student does);
    returns the client once its lesson panel and arm arrived, and the lesson."""
    client = await connect_from(source, port)
    try:
        await client.wait_for(lambda c: c.find_gui("Join") is not None, timeout=30)
        await client.set_value("Class code", CLASS_CODE)
        await client.set_value("Your name", student_name(source))
        await client.set_value("PIN (4 to 8 digits)", "2468")
        await client.click("Join")
        await client.wait_for(_ready, timeout=30)
    except (TimeoutError, asyncio.TimeoutError, ConnectionError) as exc:
        await client.close()
        raise AssertionError(
            f"{source}: no lesson panel and arm after joining (close code"
            f" {client.close_code}, {client.stats.frames} frames,"
            f" markdown {client.markdown()[:300]!r})"
        ) from exc
    lesson = lesson_of(client)
    assert lesson is not None
    return client, lesson


async def one_student_per_backend(
    sources: Iterator[str], port: int
) -> tuple[tuple[str, TutorClient], tuple[str, TutorClient], dict[str, str]]:
    """Students join from ``sources`` in turn until one is open on each backend; one who
    lands where a student already is leaves again (the rest of ``sources`` stays unused).
    Returns ``(source, client)`` on the backend of ``LESSONS[0]``, the same for
    ``LESSONS[1]``, and, for each source it used, the lesson (= backend) reached."""
    seen: dict[str, str] = {}  # source address -> lesson (= backend) it reached
    first: dict[str, tuple[str, TutorClient]] = {}  # lesson -> (source, open client)
    for source in sources:
        client, lesson = await land(source, port)
        seen[source] = lesson
        if lesson in first:
            await client.close()
        else:
            first[lesson] = (source, client)
        if len(first) == len(LESSONS):
            break
    assert len(first) == len(LESSONS), f"every address landed on one backend: {seen}"
    return first[LESSONS[0]], first[LESSONS[1]], seen


def get_page(source: str, port: int) -> tuple[int, bytes]:
    """``GET /`` through nginx from ``source``: (status, body)."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10, source_address=(source, 0))
    try:
        conn.request("GET", "/")
        response = conn.getresponse()
        return response.status, response.read()
    finally:
        conn.close()


# -- tests -----------------------------------------------------------------------------


def test_render_fills_every_placeholder_and_checks_addresses():
    """The template renders to a config with the listen address and one line per backend."""
    text = render_nginx_conf.render("0.0.0.0:8080", ["127.0.0.1:8101", "127.0.0.1:8102"])
    assert "{{" not in text and "listen 0.0.0.0:8080;" in text
    assert "server 127.0.0.1:8101;" in text and "server 127.0.0.1:8102;" in text
    assert "hash $remote_addr consistent;" in text and "ip_hash" not in text.split("#")[0]
    assert "proxy_set_header Connection $connection_upgrade;" in text
    assert "proxy_buffering off;" in text and "proxy_read_timeout 120s;" in text
    for bad in ("8080", "127.0.0.1:0", "127.0.0.1:70000", "host:port", "a b:80"):
        with pytest.raises(ValueError):
            render_nginx_conf.render(bad, ["127.0.0.1:8101"])
        with pytest.raises(ValueError):
            render_nginx_conf.render("127.0.0.1:8080", [bad])
    with pytest.raises(ValueError):
        render_nginx_conf.render("127.0.0.1:8080", [])


def test_rendered_config_passes_nginx_t(tmp_path, nginx_binary_path):
    """``nginx -t`` accepts the rendered config without any file from /etc/nginx."""
    conf = tmp_path / "nginx.conf"
    assert render_nginx_conf.main(["--backend", "127.0.0.1:8101", "-o", str(conf)]) == 0
    out = subprocess.run(
        [nginx_binary_path, "-t", "-c", str(conf), "-p", f"{tmp_path}/"]
        + ["-e", str(tmp_path / "error.log")],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert out.returncode == 0, out.stderr
    assert "test is successful" in out.stderr


def test_two_backends_behind_nginx_sticky_and_isolated(classroom):
    """Students from different addresses land on both backends; each address always
    reaches the same backend (page, websocket, reconnects); each student's arm keeps
    its own state."""
    nginx, backends = classroom
    port = nginx.port
    upstream_lesson = {f"127.0.0.1:{b.port}": b.lesson for b in backends}

    async def scenario() -> tuple[dict[str, str], tuple[str, str]]:
        (src_a, a), (src_b, b), seen = await one_student_per_backend(iter(SOURCES), port)

        # Each student moves their own arm; the other's does not move.
        a0, b0 = arm_poses(a), arm_poses(b)
        await a.set_slider("q1 [°]", 80.0)
        await a.wait_for(lambda c: arm_poses(c)[f"{ARM}/j1"] != a0[f"{ARM}/j1"])
        await asyncio.sleep(0.8)
        a1 = arm_poses(a)
        assert arm_poses(b) == b0
        await b.set_slider("q2 [°]", -45.0)
        await b.wait_for(lambda c: arm_poses(c)[f"{ARM}/j1/j2"] != b0[f"{ARM}/j1/j2"])
        await asyncio.sleep(0.8)
        b1 = arm_poses(b)
        assert arm_poses(a) == a1 and a1 != a0 and b1 != b0
        assert b1[f"{ARM}/j1"] == b0[f"{ARM}/j1"]  # B moved q2 only

        # Each tries their lesson's exercise: attempts on both backends, for one database.
        for client, lesson in ((a, LESSONS[0]), (b, LESSONS[1])):
            answers, button = EXERCISES[lesson]
            for label, answer in answers.items():
                await client.set_value(label, answer)  # each edit reaches the lesson
            await client.click(button)

        # Sticky: every address, on reconnecting, reaches the backend it reached before
        # (twice for the two students, once for the others), while A and B stay open.
        for source, lesson in [*seen.items(), (src_a, LESSONS[0]), (src_b, LESSONS[1])]:
            again, lesson_again = await land(source, port)
            await again.close()
            assert lesson_again == lesson, f"{source} moved from {lesson} to {lesson_again}"

        # A and B kept their state through the other connections to their backends.
        await asyncio.sleep(0.5)
        assert arm_poses(a) == a1 and arm_poses(b) == b1
        assert not a.closed.is_set() and not b.closed.is_set()
        await a.close()
        await b.close()
        print(f"addresses tried until both backends were reached: {seen}")
        return seen, (src_a, src_b)

    seen, students = asyncio.run(scenario())

    # The page itself (plain HTTP) is served through nginx, by the same backend.
    for source in seen:
        status, body = get_page(source, port)
        assert status == 200 and b"<html" in body.lower()

    # nginx's own record: one upstream per client address, the one its panel showed.
    deadline = time.monotonic() + 10  # websocket lines are written when they close
    while time.monotonic() < deadline:
        log = nginx.access_log()
        # per address: its first websocket, a reconnect, the page; A and B reconnected twice
        if sum(1 for _, request, _ in log if request.startswith("GET / ")) >= 3 * len(seen) + 2:
            break
        time.sleep(0.1)
    by_source: dict[str, set[str]] = {}
    for remote, _, upstream in log:
        by_source.setdefault(remote, set()).add(upstream)
    assert set(by_source) == set(seen), log
    for source, lesson in seen.items():
        (upstream,) = by_source[source]
        assert upstream_lesson[upstream] == lesson, (source, upstream, lesson)

    # One progress file for the class: everyone who joined, on either backend, is in it,
    # with the attempts made on both backends — the export needs no merge.
    store = ProgressStore(nginx.prefix / SHARED_DB)
    try:
        name_a, name_b = (student_name(s) for s in students)
        deadline = time.monotonic() + 10
        while True:
            summary = {name: (passed, n) for name, passed, n in store.summary(CLASS_CODE)}
            done = summary.get(name_a, (0, 0))[0] >= 1 and summary.get(name_b, (0, 0))[1] >= 1
            if done or time.monotonic() > deadline:
                break
            time.sleep(0.1)
        assert set(summary) == {student_name(s) for s in seen}
        assert summary[name_a][0] >= 1, summary  # the right Jacobian passed, on backend A
        assert summary[name_b] == (0, 1), summary  # κ checked (too high), on backend B
        rows = store.export_csv(CLASS_CODE).splitlines()[1:]
        assert {row.split(",")[2] for row in rows} == set(LESSONS)
    finally:
        store.close()


GOTO = "nullspace"  # where the instructor sends the class: neither backend's start lesson


def test_dashboard_sees_and_sends_students_on_every_backend(classroom):
    """The instructor's dashboard, on whichever backend nginx gave it, lists the students
    of both backends (through the shared database's presence rows), and "Send everyone to
    this lesson" moves the students of both backends, the other one included."""
    nginx, backends = classroom
    port = nginx.port

    async def scenario() -> tuple[str, str, str]:
        sources = iter(SOURCES)
        (src_a, a), (src_b, b), _ = await one_student_per_backend(sources, port)
        name_a, name_b = student_name(src_a), student_name(src_b)

        teacher_source = next(sources)  # a laptop of its own: it lands on either backend
        teacher = await connect_from(teacher_source, port)
        await teacher.wait_for(lambda c: c.find_gui("Join") is not None, timeout=30)
        await teacher.set_value("Class code", INSTRUCTOR_CODE)
        await teacher.click("Join")

        def both_listed(c: TutorClient) -> bool:
            text = c.markdown()
            return (
                f"| {name_a} | {LESSONS[0]} |" in text
                and f"| {name_b} | {LESSONS[1]} |" in text
                and "on 2 backends" in text
            )

        t0 = time.monotonic()
        await teacher.wait_for(both_listed, timeout=15)
        seen_after = time.monotonic() - t0
        table = teacher.markdown()

        await teacher.set_value("Lesson", GOTO)
        t0 = time.monotonic()
        await teacher.click("Send everyone to this lesson")
        title = f"## {lesson_class(GOTO).title}"
        await a.wait_for(lambda c: title in c.markdown(), timeout=20)
        await b.wait_for(lambda c: title in c.markdown(), timeout=20)
        moved_after = time.monotonic() - t0
        await teacher.wait_for(
            lambda c: (
                f"| {name_a} | {GOTO} |" in c.markdown()
                and f"| {name_b} | {GOTO} |" in c.markdown()
            ),
            timeout=15,
        )
        print(
            f"dashboard listed both backends' students after {seen_after:.1f} s;"
            f" both moved {moved_after:.2f} s after the click\n{table}"
        )

        # A student who leaves drops out at their backend's next heartbeat; a backend
        # stopped cleanly (SIGTERM, as run_class.sh does) removes its rows at once.
        await a.close()
        await teacher.close()
        store = ProgressStore(nginx.prefix / SHARED_DB)
        try:
            deadline = time.monotonic() + 10
            while [p.name for p in store.present(CLASS_CODE, 0)] != [name_b]:
                assert time.monotonic() < deadline, store.present(CLASS_CODE, 0)
                await asyncio.sleep(0.1)
            (row,) = store.present(CLASS_CODE, 0)
            # B's backend (started in LESSONS[1]); in a thread: b must answer the close.
            await asyncio.to_thread(stop, backends[1].proc)
            assert store.present(CLASS_CODE, 0) == []
            assert time.time() - row.last_seen < STALE_AFTER  # removed, not gone stale
        finally:
            store.close()
        await b.close()
        return teacher_source, name_a, table

    teacher_source, name_a, table = asyncio.run(scenario())
    rows = [line for line in table.splitlines() if line.startswith(f"| {name_a} ")]
    # seven cells (name, lesson, passed, attempts, first tries, wrong in a row, flags): the
    # backends are counted in the heading, never shown by id
    assert len(rows) == 1 and rows[0].count("|") == 8, table
    assert "on 2 backends" in table and "backend |" not in table
    upstreams = {up for remote, _, up in nginx.access_log() if remote == teacher_source}
    print(f"the instructor's connection reached {upstreams}")


@pytest.mark.parametrize("classroom", ["ip_hash;"], indirect=True)
def test_ip_hash_would_put_a_whole_subnet_on_one_backend(classroom):
    """Why the template does not use ``ip_hash``: it keys on the first three octets of an
    IPv4 address, so every laptop of one /24 lab network reaches the same backend."""
    nginx, _ = classroom

    async def scenario() -> dict[str, str]:
        reached: dict[str, str] = {}
        for source in SOURCES[:8]:
            client, reached[source] = await land(source, nginx.port)
            await client.close()
        return reached

    reached = asyncio.run(scenario())
    assert len(set(reached.values())) == 1, reached


def test_run_class_script_serves_a_class_and_stops_cleanly(tmp_path, nginx_binary_path):
    """``deploy/run_class.sh`` as documented: two backends and nginx come up, a student
    joins through nginx, progress lands in the class directory's database, and SIGTERM
    (Ctrl-C) stops nginx and every backend."""
    import psutil

    port = free_port()
    env = {
        **os.environ,
        "BACKENDS": "2",
        "LISTEN": f"127.0.0.1:{port}",
        "CLASS_DIR": str(tmp_path / "class"),
        "CLASS_CODE": CLASS_CODE,
        "INSTRUCTOR_CODE": INSTRUCTOR_CODE,
        "TUTOR": f"{sys.executable} -m app",
        "PYTHON": sys.executable,
        "NGINX": nginx_binary_path,
    }
    script, _, keep = spawn(
        ["bash", str(ROOT / "deploy" / "run_class.sh"), "--"]
        + ["--lesson", LESSONS[1], "--robot", "planar2"],
        env=env,
    )
    children: list[psutil.Process] = []
    try:
        deadline = time.monotonic() + 90
        while not any("students open" in line for line in keep):
            assert time.monotonic() < deadline and script.poll() is None, "".join(keep)
            time.sleep(0.1)
        children = psutil.Process(script.pid).children(recursive=True)
        assert len(children) >= 3, children  # two backends and nginx (master + worker)
        assert f"class code: {CLASS_CODE}" in "".join(keep)

        async def scenario() -> str:
            client, lesson = await land(SOURCES[0], port)
            await client.click("Check κ")
            feedback = re.compile(r"κ = \S+ (is \S+ above the target|< \S+: the ellipse)")
            await client.wait_for(lambda c: feedback.search(c.markdown()) is not None)
            await client.close()
            return lesson

        assert asyncio.run(scenario()) == LESSONS[1]
        assert get_page(SOURCES[1], port)[0] == 200
        store = ProgressStore(tmp_path / "class" / "progress.sqlite3")
        try:
            expected = [(student_name(SOURCES[0]), 0, 1)]
            deadline = time.monotonic() + 10
            while store.summary(CLASS_CODE) != expected and time.monotonic() < deadline:
                time.sleep(0.1)
            assert store.summary(CLASS_CODE) == expected
        finally:
            store.close()
    finally:
        script.terminate()  # what Ctrl-C does: the script's trap stops its processes
        try:
            script.wait(timeout=30)
        finally:
            for child in children:  # only if the trap failed: leave nothing running
                with contextlib.suppress(psutil.NoSuchProcess):
                    child.kill()
    assert not [c for c in children if c.is_running() and c.status() != "zombie"]


_WRITER = """
import sys
from jacobian_tutor.app.classroom import STALE_AFTER
from jacobian_tutor.app.progress import ProgressStore
path, who, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
store = ProgressStore(path)
token = store.student(who, "CLASS").token
for j in range(n):
    store.record(token, "manipulability", f"e{j}", j % 2 == 0)
store.close()
"""


def test_two_processes_share_one_progress_database(tmp_path):
    """The shared-database choice: two processes (as two backends) write attempts into one
    SQLite file at the same time; nothing is lost and one export sees everyone."""
    db = tmp_path / "shared.sqlite3"
    ProgressStore(db).close()  # create the schema once, as the first backend does
    n, writers = 200, ("ada", "bob", "cyd", "dan")
    t0 = time.perf_counter()
    procs = [
        subprocess.Popen([sys.executable, "-c", _WRITER, str(db), who, str(n)], cwd=ROOT)
        for who in writers
    ]
    for p in procs:
        assert p.wait(timeout=120) == 0
    elapsed = time.perf_counter() - t0
    store = ProgressStore(db)
    try:
        csv_rows = store.export_csv("CLASS").strip().splitlines()
        assert len(csv_rows) == 1 + n * len(writers)
        assert store.summary("CLASS") == [(who, n // 2, n) for who in writers]
    finally:
        store.close()
    print(f"{len(writers)} processes x {n} attempts into one SQLite file: {elapsed:.2f} s")


def test_one_address_cannot_fill_nginx_and_other_origins_are_refused(classroom):
    """Issue 12, attack 8: 60 idle websockets from one address get at most the template's
    per-address limit (the rest 503), so a student from another address still joins;
    a websocket whose Origin is another site is refused (403), one from the class's own
    page is not. The template sizes worker_connections for a class."""
    nginx, _ = classroom
    text = render_nginx_conf.render("127.0.0.1:8080", ["127.0.0.1:8101"])
    limit = int(re.search(r"limit_conn per_address (\d+);", text)[1])  # type: ignore[index]
    assert int(re.search(r"worker_connections (\d+);", text)[1]) >= 4096  # type: ignore[index]
    url = f"ws://127.0.0.1:{nginx.port}"
    protocol = [Subprotocol(f"viser-v{viser.__version__}")]

    async def scenario() -> None:
        opened, refused = [], 0
        for _ in range(60):
            try:
                opened.append(
                    await websockets.connect(
                        url, subprotocols=protocol, open_timeout=10, local_addr=("127.0.0.40", 0)
                    )
                )
            except websockets.exceptions.InvalidStatus as exc:
                assert exc.response.status_code == 503
                refused += 1
        assert len(opened) <= limit and refused >= 60 - limit
        client, _lesson = await land(SOURCES[0], nginx.port)  # another laptop joins
        await client.close()
        with pytest.raises(websockets.exceptions.InvalidStatus) as other_site:
            await websockets.connect(
                url, subprotocols=protocol, origin="http://203.0.113.9", local_addr=(SOURCES[1], 0)
            )
        assert other_site.value.response.status_code == 403
        own = await websockets.connect(
            url,
            subprotocols=protocol,
            origin=f"http://127.0.0.1:{nginx.port}",
            local_addr=(SOURCES[2], 0),
        )
        await own.close()
        for ws in opened:
            await ws.close()

    asyncio.run(scenario())


def test_nginx_answers_only_its_names_and_forbids_framing(tmp_path, nginx_binary_path):
    """Issue 20: a request naming another host (DNS rebinding) gets no answer (444); every
    answer forbids framing by another site and names no nginx version; requests per
    address are rate-limited and idle clients time out."""
    text = render_nginx_conf.render(
        "127.0.0.1:8080", ["127.0.0.1:8101"], server_names=["class.example"]
    )
    for directive in (
        "server_tokens off;",
        "limit_req zone=requests",
        "return 444;",
        "server_name localhost class.example",
        "add_header X-Frame-Options DENY always;",
        "frame-ancestors 'none'",
        "client_header_timeout 10s;",
        "proxy_read_timeout 120s;",
    ):
        assert directive in text, directive
    with pytest.raises(ValueError):
        render_nginx_conf.render("127.0.0.1:8080", ["127.0.0.1:8101"], server_names=["a b;"])
    nginx = start_nginx(nginx_binary_path, tmp_path, [SimpleNamespace(port=free_port())])  # type: ignore[list-item]

    def get(host: str) -> tuple[int, dict[str, str]]:
        conn = http.client.HTTPConnection("127.0.0.1", nginx.port, timeout=10)
        try:
            conn.request("GET", "/", headers={"Host": host})
            response = conn.getresponse()
            return response.status, dict(response.getheaders())
        finally:
            conn.close()

    try:
        with pytest.raises(http.client.RemoteDisconnected):
            get("evil.example")
        for host in (f"127.0.0.1:{nginx.port}", f"localhost:{nginx.port}"):
            status, headers = get(host)
            assert status == 502  # no backend behind this nginx: its own answer
            assert headers["X-Frame-Options"] == "DENY"
            assert "frame-ancestors 'none'" in headers["Content-Security-Policy"]
            assert headers["Server"] == "nginx"  # no version
    finally:
        stop(nginx.proc)
