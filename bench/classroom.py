"""Classroom capacity: K raw-websocket students dragging their targets at once (127.0.0.1).

For each case (``--cases``: ``lesson:robot`` pairs, default every lesson with a target
and every robot it offers, plus ``mixed``) and each K (``--ks``) a fresh server is
started as a subprocess, either one process (``--workers 0``, the default)::

    python -m jacobian_tutor --no-browser --port 0 --lesson LESSON --robot ROBOT

or a class over N worker processes on one port (``--workers N``; students then join with a
name, no code)::

    python -m jacobian_tutor serve --workers N --no-code --host 127.0.0.1 --port 0 --lesson ...

or, with ``--machines N``, N such ``serve`` groups on 127.0.0.2, 127.0.0.3, … (N "machines"
on one, ``--workers`` each) sharing a throwaway PostgreSQL cluster (tests/postgres_support.py),
nginx in front (``deploy/``, sticky per student address), as docs/classroom.md deploys a class
over several machines;

and K students (``tests/wsclient.py``, no browser) connect, staggered, each waiting until it
has its own robot's joint poses and its target gizmo. In ``mixed`` student i picks the
i-th of the single cases (round robin) with the Lesson and Robot dropdowns first. In
``task-space-control`` each switches its **Run** toggle on (so the closed loop drives the
arm to wherever the target is) and waits for the arm to settle. Then every student drags
its target at 20 Hz for ``--seconds`` (one drag start, a small circle around the target's
initial position, one drag end), the browser's own gizmo rate. Measured per K:

- input-to-update latency p50 / p99: from sending a drag update to receiving that
  student's next frame with new joint poses of its robot (each student keeps its unanswered
  send times; a frame with joint poses answers all of them, latency = now − oldest);
- delivered pose updates per student per second (frames with joint poses; min / median);
- students that received no update at all;
- server CPU per delivered update (ms): the cost of one student's update, whatever the
  machine's other jobs left the server (the capacity of a core at 15 updates/s each is
  about 1000 / (15 × that) students);
- server CPU (``cpu_times`` delta / wall, % of one core; with workers, summed over them)
  and RSS; the client processes' CPU (this machine has 2 cores: client load steals from
  the server).

A last run connects ``--idle`` students (default 200) that do nothing: server CPU while
idle, and memory per connected student ((RSS with K) − (RSS with 1)) / (K − 1).

Clients run in ``--procs`` worker processes (default 1). The first ``--warmup`` seconds of
each drag run are not counted. Prints a markdown table and saves it to
``bench/classroom-latest.md``.

Run: ``python bench/classroom.py [--cases velocity-control:planar2,mixed] [--ks 1,10,50]
[--workers 2] [--idle 200] [--seconds 9]``; ``--profile DIR`` also records a cProfile of
every thread of the server with yappi (``bench/profiled_app.py``); ``--split`` (one process)
times the server's session steps part by part at full speed (``bench/split_app.py``) and adds
a table: server CPU per delivered update in the inputs, the lesson's tick and view, the
render, the rest of a step, and outside the steps (viser's network loop and the kernel).
``TUTOR_ROOT=/other/checkout`` benchmarks another tree (before/after comparisons). This
machine is shared: the "other CPU" column says how much the rest of it took meanwhile.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import math
import multiprocessing as mp
import os
import re
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import psutil
import zstandard

ROOT = Path(os.environ.get("TUTOR_ROOT", Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(ROOT / "tests"))

import viser  # noqa: E402
import websockets  # noqa: E402
from wsclient import CAMERA, TutorClient, decode_frame  # noqa: E402

PYTHON = sys.executable
CASES = (  # every lesson with a target, every robot it offers
    "velocity-control:planar2",
    "velocity-control:planar3",
    "nullspace:planar3",
    "nullspace:panda",
    "task-space-control:panda",
    "task-space-control:ur5",
)
LABELS = {  # the Lesson dropdown's labels (mixed class)
    "velocity-control": "velocity-control — Inverse vs pseudoinverse vs damped least squares",
    "nullspace": "nullspace — Redundancy and null-space motion",
    "task-space-control": "task-space-control — Closed-loop control to a pose",
}
RATE = 20.0  # Hz: a browser sends gizmo drags at most every 50 ms
RADIUS = 0.04  # m: the circle each student drags its target around
PERIOD = 2.0  # s: one turn of the circle
READY_TIMEOUT = 600.0  # a starved server builds 100 students' lessons slowly
LATEST = ROOT / "bench" / "classroom-latest.md"


# -- the server ---------------------------------------------------------------------------
def start_server(
    lesson: str, robot: str, log: Path, workers: int = 0, profile: str = "", split: str = ""
) -> tuple[subprocess.Popen, int]:
    """Start the app on a free port of 127.0.0.1; return the process and its port.

    ``workers`` 0: one process, no class; N: ``serve --workers N --no-code``. Its progress
    database is a temporary file (the benchmark's students are not kept).
    """
    out = log.open("w")
    db = ["--db", str(log.with_name("progress.sqlite3"))]
    where = ["--lesson", lesson, "--robot", robot]
    if workers:
        command = ["serve", "--workers", str(workers), "--no-code", "--host", "127.0.0.1"]
    else:
        command = ["--no-browser"]
    env = dict(os.environ)
    app = ["-m", "jacobian_tutor"]
    if profile:
        Path(profile).parent.mkdir(parents=True, exist_ok=True)
        env["TUTOR_PROFILE"] = profile
        env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
        app = [str(ROOT / "bench" / "profiled_app.py")]
    elif split:
        env["TUTOR_SPLIT"] = split
        env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
        app = [str(ROOT / "bench" / "split_app.py")]
    proc = subprocess.Popen(
        [PYTHON, *app, *command, "--port", "0", *where, *db],
        cwd=ROOT,
        env=env,
        stdout=out,
        stderr=subprocess.STDOUT,
        text=True,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        match = re.search(r"serving at http://127\.0\.0\.1:(\d+)/", log.read_text())
        if match:
            return proc, int(match.group(1))
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    proc.kill()
    raise RuntimeError(f"the app did not print its URL:\n{log.read_text()[-2000:]}")


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def start_nginx_class(
    lesson: str,
    robot: str,
    tmp: Path,
    backends: int,
    hosts: tuple[str, ...] = (),
    workers: int = 1,
    db: str = "",
) -> tuple[list[subprocess.Popen], int, subprocess.Popen]:
    """``backends`` × ``serve --workers WORKERS`` on one database (an SQLite file in ``tmp``,
    or ``db``), backend i on ``hosts[i]`` (default 127.0.0.1: "machines" are loopback
    addresses), nginx in front (the tested ``deploy/`` template, sticky by client address);
    returns (backends, port, nginx)."""
    sys.path.insert(0, str(ROOT / "deploy"))
    import render_nginx_conf  # noqa: PLC0415

    procs, ports = [], []
    hosts = hosts or ("127.0.0.1",) * backends
    for i in range(backends):
        log = tmp / f"backend-{i}.log"
        out = log.open("w")
        procs.append(
            subprocess.Popen(
                [PYTHON, "-m", "jacobian_tutor", "serve", "--workers", str(workers), "--no-code"]
                + ["--host", hosts[i], "--port", "0", "--lesson", lesson, "--robot", robot]
                + ["--db", db or str(tmp / "progress.sqlite3")],
                cwd=ROOT,
                stdout=out,
                stderr=subprocess.STDOUT,
                text=True,
            )
        )
        deadline = time.monotonic() + 120
        served = rf"serving at http://{re.escape(hosts[i])}:(\d+)/"
        while not (m := re.search(served, log.read_text())):
            if time.monotonic() > deadline or procs[-1].poll() is not None:
                raise RuntimeError(f"backend {i} did not start:\n{log.read_text()[-2000:]}")
            time.sleep(0.05)
        ports.append(int(m.group(1)))
    port = free_port()
    conf = tmp / "nginx.conf"
    upstreams = [f"{h}:{p}" for h, p in zip(hosts, ports, strict=True)]
    conf.write_text(render_nginx_conf.render(f"127.0.0.1:{port}", upstreams))
    nginx = shutil.which("nginx") or "/usr/sbin/nginx"
    proxy = subprocess.Popen(
        [nginx, "-c", str(conf), "-p", f"{tmp}/", "-e", str(tmp / "error.log")]
        + ["-g", "daemon off;"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.STDOUT,
    )
    deadline = time.monotonic() + 15
    while True:
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 0.5):
            break
        if time.monotonic() > deadline or proxy.poll() is not None:
            raise RuntimeError("nginx did not start")
        time.sleep(0.05)
    return procs, port, proxy


def stop_server(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=5)


# -- one student --------------------------------------------------------------------------
class Student(TutorClient):
    """A raw client that, in lean mode, only looks for its robot's joint poses in frames.

    Before the drag it keeps the whole client state (``TutorClient``); during it, it
    decompresses each frame and looks for joint node names (no msgpack decode, so one
    client process can carry a whole class).
    """

    def __init__(self, websocket: Any) -> None:
        self.robot = ""
        self.mark = b""  # joint node names in a frame's (decompressed) msgpack
        self.lean = False
        self.unanswered: list[float] = []
        self.latencies: list[tuple[float, float]] = []  # (send time, latency)
        self.update_times: list[float] = []
        self._zstd = zstandard.ZstdDecompressor()
        super().__init__(websocket)

    async def _read(self) -> None:
        try:
            async for frame in self.ws:
                if isinstance(frame, str):
                    continue
                if self.lean:
                    self._lean_frame(frame)
                    continue
                self.stats.frames += 1
                self.stats.bytes += len(frame)
                for message in decode_frame(frame):
                    self._apply(message)
                async with self._changed:
                    self._changed.notify_all()
        except Exception:  # noqa: BLE001 -- a dropped student is counted, not fatal
            pass
        finally:
            self.close_code = self.ws.close_code
            self.closed.set()
            async with self._changed:
                self._changed.notify_all()

    def _lean_frame(self, frame: bytes) -> None:
        now = time.perf_counter()
        inner_len = int.from_bytes(frame[0:8], "little")
        n = int.from_bytes(frame[8:16], "little")
        inner = self._zstd.decompress(frame[16 : 16 + n], max_output_size=inner_len)
        self.stats.frames += 1
        if self.mark in inner:
            self.update_times.append(now)
            if self.unanswered:
                self.latencies.append((self.unanswered[0], now - self.unanswered[0]))
                self.unanswered.clear()

    def for_robot(self, robot: str) -> None:
        self.robot = robot
        self.mark = f"/robots/{robot}/j".encode()

    def ready(self) -> bool:
        """Its own robot's joint poses and its target have arrived."""
        joint, target = self.node(f"/robots/{self.robot}/j1"), self.node("/target")
        return joint is not None and joint.owner != "" and target is not None

    async def drag(self, t_start: float, t_end: float, phase: float) -> None:
        """Drag the target around a small circle at ``RATE`` from ``t_start`` to ``t_end``."""
        target = self.node("/target")
        assert target is not None
        owner, center, wxyz = target.owner, tuple(target.position), tuple(target.wxyz)
        await asyncio.sleep(max(0.0, t_start + phase / RATE - time.perf_counter()))
        name = "/target"
        await self.send({"type": "TransformControlsDragStartMessage", "name": name, "owner": owner})
        k = 0
        while True:
            t = t_start + (k + phase) / RATE
            if t >= t_end:
                break
            delay = t - time.perf_counter()
            if delay > 0:
                await asyncio.sleep(delay)
            angle = 2 * math.pi * (t - t_start) / PERIOD + 2 * math.pi * phase
            position = (
                center[0] + RADIUS * (math.cos(angle) - math.cos(2 * math.pi * phase)),
                center[1] + RADIUS * (math.sin(angle) - math.sin(2 * math.pi * phase)),
                center[2],
            )
            self.unanswered.append(time.perf_counter())
            await self.send(
                {
                    "type": "TransformControlsUpdateMessage",
                    "name": name,
                    "wxyz": wxyz,
                    "position": position,
                    "owner": owner,
                }
            )
            k += 1
        await self.send({"type": "TransformControlsDragEndMessage", "name": name, "owner": owner})


async def connect_student(
    port: int, case: str, run: bool, join: bool, index: int, switch: bool, source: str = ""
) -> Student:
    """A student whose arm and target have arrived; ``run``: switch the closed loop on.

    ``join``: type a name in the join form first (a class); ``switch``: pick the case's
    lesson and robot with the dropdowns (a mixed class).
    """
    lesson, robot = case.split(":")
    if source:  # its own 127.x address (nginx routes by client address)
        ws = await websockets.connect(
            f"ws://127.0.0.1:{port}",
            subprotocols=[f"viser-v{viser.__version__}"],  # type: ignore[list-item]
            max_size=None,
            local_addr=(source, 0),
        )
        student = Student(ws)
        await student.send(CAMERA)
    else:
        student = await Student.connect(port)
    assert isinstance(student, Student)
    student.for_robot(robot)
    if join:
        await student.wait_for(lambda c: c.find_gui("Join") is not None, timeout=READY_TIMEOUT)
        await student.set_value("Your name", f"student{index}")
        if student.find_gui("PIN (4 to 8 digits)") is not None:  # chosen at first join
            await student.set_value("PIN (4 to 8 digits)", "2468")
        await student.click("Join")
    if switch:
        await student.wait_for(lambda c: c.find_gui("Lesson") is not None, timeout=READY_TIMEOUT)
        if student.gui_by_label("Lesson").value != LABELS[lesson]:
            await student.set_value("Lesson", LABELS[lesson])
            await student.wait_for(
                lambda c: f"{LABELS[lesson].split(' — ')[1]}" in c.markdown(),
                timeout=READY_TIMEOUT,
            )
        await student.wait_for(lambda c: c.find_gui("Robot") is not None, timeout=READY_TIMEOUT)
        if student.gui_by_label("Robot").value != robot:
            await student.set_value("Robot", robot)
    await student.wait_for(Student.ready, timeout=READY_TIMEOUT)
    if run and lesson == "task-space-control":
        await student.wait_for(lambda c: c.find_gui("Run") is not None, timeout=READY_TIMEOUT)
        await student.set_value("Run", True)
    return student


# -- a worker process of students ---------------------------------------------------------
@dataclass
class Result:
    """What one worker measured (times in seconds, perf_counter)."""

    latencies: list[float] = field(default_factory=list)
    updates: list[int] = field(default_factory=list)  # per student, in the window
    dropped: int = 0  # students whose connection closed
    cpu: float = 0.0  # this worker's CPU seconds during the window


@dataclass(frozen=True)
class Job:
    """What one client worker process does: ``cases[i]`` is its i-th student's case."""

    port: int
    cases: tuple[str, ...]
    first: bool
    batch: int
    run: bool
    join: bool
    switch: bool
    offset: int  # index of its first student in the class (names)
    sources: bool = False  # each student from its own 127.x address (the guard admits
    # at most 16 websockets per address, and nginx routes by client address)


def worker(conn: Any, job: Job) -> None:
    """Connect the job's students, then follow the orders that arrive on ``conn``."""
    asyncio.run(_worker(conn, job))


async def _worker(conn: Any, job: Job) -> None:
    n = len(job.cases)

    def connect(i: int) -> Any:
        k = job.offset + i
        source = f"127.0.{1 + k // 250}.{1 + k % 250}" if job.sources else ""
        return connect_student(job.port, job.cases[i], job.run, job.join, k, job.switch, source)

    loop = asyncio.get_running_loop()

    async def order() -> Any:
        return await loop.run_in_executor(None, conn.recv)

    students: list[Student] = []
    try:
        if job.first:  # one student alone: the RSS baseline
            students.append(await connect(0))
            conn.send(("first", 1))
            await order()
        while len(students) < n:
            k = min(job.batch, n - len(students))
            students += await asyncio.gather(*[connect(len(students) + j) for j in range(k)])
            await asyncio.sleep(0.05)
        conn.send(("ready", len(students)))
        mode, t_start, t_end, t_count = await order()
        me = psutil.Process()
        for s in students:
            s.lean = True
        cpu0 = await _cpu_at(me, t_count)
        if mode == "drag":
            m = len(students)
            await asyncio.gather(
                *[s.drag(t_start, t_end, (i + 0.5) / m) for i, s in enumerate(students)]
            )
        await asyncio.sleep(max(0.0, t_end - time.perf_counter()))
        cpu1 = sum(me.cpu_times()[:2])
        await asyncio.sleep(0.5)
        result = Result(cpu=cpu1 - cpu0)
        for s in students:
            result.updates.append(sum(1 for t in s.update_times if t_count <= t <= t_end))
            result.latencies += [lat for sent, lat in s.latencies if sent >= t_count]
            result.dropped += s.closed.is_set()
        conn.send(("result", result))
        await order()
    finally:
        for s in students:
            with contextlib.suppress(Exception):
                await asyncio.wait_for(s.close(), 5)


async def _cpu_at(proc: psutil.Process, t: float) -> float:
    await asyncio.sleep(max(0.0, t - time.perf_counter()))
    return sum(proc.cpu_times()[:2])


# -- one run ------------------------------------------------------------------------------
@dataclass
class Row:
    case: str
    label: str
    k: int
    lat_p50: float = math.nan
    lat_p99: float = math.nan
    ups_min: float = math.nan
    ups_median: float = math.nan
    none: int = 0
    dropped: int = 0
    server_cpu: float = math.nan
    client_cpu: float = math.nan
    other_cpu: float = math.nan  # everything else on the machine (other users' jobs)
    rss: float = math.nan
    per_student: float = math.nan
    proxy_cpu: float = math.nan  # nginx (with --nginx)
    ms_per_update: float = math.nan  # server CPU per delivered update (all students)
    split: dict[str, float] = field(default_factory=dict)  # --split: ms per update by part
    cpu_seconds: float = math.nan  # server CPU in the window
    delivered: float = math.nan  # updates delivered in the window (all students)


SPLIT_PARTS = ("apply", "tick", "view", "render", "flush")


def _read_split(path: Path, row: Row) -> dict[str, float]:
    """The split of a run's server CPU, in ms per delivered update (``bench/split_app.py``)."""
    deadline = time.monotonic() + 10
    while not path.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    if not path.exists() or not row.delivered or math.isnan(row.delivered):
        return {}
    data = json.loads(path.read_text())
    cpu, steps = data["cpu"], data["cpu"].get("step", 0.0)
    per = 1e3 / row.delivered
    out = {part: cpu.get(part, 0.0) * per for part in SPLIT_PARTS}
    out["rest of the step"] = (steps - sum(cpu.get(p, 0.0) for p in SPLIT_PARTS)) * per
    out["outside the steps"] = (row.cpu_seconds - steps) * per
    out["of which drags"] = cpu.get("drag (network thread)", 0.0) * per
    calls = data["calls"]
    frames = calls.get("frame", calls.get("step", 0))  # a tree without back-pressure: all
    out["steps per update"] = frames / row.delivered
    out["held per update"] = (calls.get("step", 0) - frames) / row.delivered
    return out


def percentile(values: list[float], p: float) -> float:
    if not values:
        return math.nan
    v = sorted(values)
    return v[min(len(v) - 1, max(0, math.ceil(p / 100 * len(v)) - 1))]


def run(case: str, k: int, mode: str, args: argparse.Namespace) -> Row:
    """Start a server, connect ``k`` students, drag (or idle), measure, stop."""
    first = CASES[0] if case == "mixed" else case
    lesson, robot = first.split(":")
    with tempfile.TemporaryDirectory() as tmp:
        if args.machines or args.nginx:
            if args.machines:  # "machines" on loopback addresses, one PostgreSQL, nginx
                hosts = tuple(f"127.0.0.{2 + i}" for i in range(args.machines))
                procs, port, proxy = start_nginx_class(
                    lesson, robot, Path(tmp), args.machines, hosts, max(1, args.workers),
                    args.pg.new_database(),
                )  # fmt: skip
            else:
                procs, port, proxy = start_nginx_class(lesson, robot, Path(tmp), args.nginx)
            try:
                return _measure(procs, port, case, k, mode, args, proxy)
            finally:
                for p in [proxy, *procs]:
                    stop_server(p)
        profile = str(Path(args.profile).resolve() / f"{case}-{k}") if args.profile else ""
        split = str(Path(tmp) / "split.json") if args.split and not args.workers else ""
        log = Path(tmp) / "server.log"
        proc, port = start_server(lesson, robot, log, args.workers, profile, split)
        try:
            row = _measure([proc], port, case, k, mode, args)
            if split:
                row.split = _read_split(Path(split), row)
            return row
        finally:
            stop_server(proc)


class _Server:
    """The server's processes (one, or the parent and its workers): CPU and memory."""

    def __init__(self, pids: list[int]) -> None:
        self.roots = [psutil.Process(pid) for pid in pids]

    def procs(self) -> list[psutil.Process]:
        return [p for r in self.roots for p in (r, *r.children(recursive=True))]

    def cpu(self) -> float:
        total = 0.0
        for p in self.procs():
            with contextlib.suppress(psutil.Error):
                total += sum(p.cpu_times()[:2])
        return total

    def rss(self) -> float:
        total = 0.0
        for p in self.procs():
            with contextlib.suppress(psutil.Error):
                total += p.memory_info().rss
        return total


def _measure(
    servers: list[subprocess.Popen],
    port: int,
    case: str,
    k: int,
    mode: str,
    a: argparse.Namespace,
    proxy: subprocess.Popen | None = None,
) -> Row:
    proc = servers[0]
    server = _Server([p.pid for p in servers])
    nginx = _Server([proxy.pid] if proxy is not None else [])
    procs = max(1, min(a.procs, k))
    shares = [k // procs + (1 if i < k % procs else 0) for i in range(procs)]
    ctx = mp.get_context("spawn")
    pipes, workers = [], []
    offset = 0
    for i, n in enumerate(shares):
        mine, theirs = ctx.Pipe()
        cases = tuple(
            CASES[(offset + j) % len(CASES)] if case == "mixed" else case for j in range(n)
        )
        join = a.workers > 0 or a.nginx > 0 or a.machines > 0
        drag, mixed = mode == "drag", case == "mixed"
        job = Job(port, cases, i == 0, a.batch, drag, join, mixed, offset, True)
        offset += n
        w = ctx.Process(target=worker, args=(theirs, job))
        w.start()
        pipes.append(mine)
        workers.append(w)
    try:
        t0 = time.perf_counter()
        assert _expect(pipes[0], "first", workers) == 1
        time.sleep(a.settle)
        rss1 = server.rss()
        pipes[0].send("go")
        connected = sum(_expect(p, "ready", workers) for p in pipes)
        t_connect = time.perf_counter() - t0
        time.sleep(a.settle)  # connection traffic drains; Run toggles settle the arms
        t_start = time.perf_counter() + 0.5
        t_count = t_start + (a.warmup if mode == "drag" else 0.0)
        t_end = t_start + a.seconds
        for p in pipes:
            p.send((mode, t_start, t_end, t_count))
        time.sleep(max(0.0, t_count - time.perf_counter()))
        cpu0, w0, all0, proxy0 = server.cpu(), time.perf_counter(), _busy(), nginx.cpu()
        if a.profile or a.split:
            os.kill(proc.pid, signal.SIGUSR1)
        time.sleep(max(0.0, t_end - time.perf_counter()))
        cpu1, w1, all1, proxy1 = server.cpu(), time.perf_counter(), _busy(), nginx.cpu()
        if a.profile or a.split:
            os.kill(proc.pid, signal.SIGUSR2)
        rss = server.rss()
        results: list[Result] = [_expect(p, "result", workers) for p in pipes]
        for p in pipes:
            p.send("close")
    finally:
        for w in workers:
            w.join(30)
            if w.is_alive():
                w.kill()
    window = t_end - t_count
    updates = [u / window for r in results for u in r.updates]
    latencies = [x for r in results for x in r.latencies]
    row = Row(
        case=case,
        label=f"{k} dragging" if mode == "drag" else f"{k} idle",
        k=connected,
        none=sum(1 for r in results for u in r.updates if u == 0) if mode == "drag" else 0,
        dropped=sum(r.dropped for r in results),
        server_cpu=100 * (cpu1 - cpu0) / (w1 - w0),
        client_cpu=100 * sum(r.cpu for r in results) / window,
        other_cpu=100
        * ((all1 - all0) - (cpu1 - cpu0) - (proxy1 - proxy0) - sum(r.cpu for r in results))
        / (w1 - w0),
        proxy_cpu=100 * (proxy1 - proxy0) / (w1 - w0) if proxy is not None else math.nan,
        rss=rss / 2**20,
        per_student=(rss - rss1) / 2**20 / (connected - 1) if connected > 1 else math.nan,
    )
    if mode == "drag":
        row.lat_p50, row.lat_p99 = 1e3 * percentile(latencies, 50), 1e3 * percentile(latencies, 99)
        row.ups_min, row.ups_median = min(updates), statistics.median(updates)
        delivered = sum(updates)  # updates per second, the whole class
        row.cpu_seconds, row.delivered = cpu1 - cpu0, delivered * window
        if delivered > 0:
            row.ms_per_update = 1e3 * (cpu1 - cpu0) / (w1 - w0) / delivered
    print(f"  {row.label}: connected in {t_connect:.1f} s", file=sys.stderr, flush=True)
    return row


def _busy() -> float:
    """CPU seconds the whole machine has been busy (all cores)."""
    t = psutil.cpu_times()
    return float(t.user + t.nice + t.system + getattr(t, "irq", 0.0) + getattr(t, "softirq", 0.0))


def _expect(pipe: Any, kind: str, workers: list) -> Any:
    while not pipe.poll(1.0):
        if not all(w.is_alive() for w in workers):
            raise RuntimeError(f"a client worker died before {kind!r}")
    got, value = pipe.recv()
    if got != kind:
        raise RuntimeError(f"expected {kind!r} from a worker, got {got!r}")
    return value


# -- the table ----------------------------------------------------------------------------
def table(rows: list[Row], args: argparse.Namespace) -> str:
    def f(x: float, digits: int = 0) -> str:
        return "—" if math.isnan(x) else f"{x:.{digits}f}"

    head = (
        "| case | students | p50 latency [ms] | p99 latency [ms] | updates/s min "
        "| updates/s median | got none | server CPU [%] | CPU ms / update "
        "| server RSS [MiB] | MiB / student "
        "| client CPU [%] | nginx CPU [%] "
        "| other CPU [%] |\n|:--|:--|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|"
    )
    served = f"`serve --workers {args.workers}`" if args.workers else "one process"
    if args.nginx:
        served = f"nginx in front of {args.nginx} × `serve --workers 1`"
    if args.machines:
        served = (
            f"{args.machines} machines (127.0.0.2…, each `serve --workers "
            f"{max(1, args.workers)}`) sharing one PostgreSQL, nginx in front"
        )
    lines = [
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; server: {served}; "
        f"drags at {RATE:g} Hz for {args.seconds:g} s "
        f"({args.warmup:g} s warm-up not counted); {os.cpu_count()} cores, "
        f"{args.procs} client process(es). CPU in % of one core; other CPU: the rest of "
        "the machine during the run (other jobs steal from the server).",
        "",
        head,
    ]
    for r in rows:
        got_none = f"{r.none}" + (f" ({r.dropped} dropped)" if r.dropped else "")
        lines.append(
            f"| {r.case} | {r.label} | {f(r.lat_p50)} | {f(r.lat_p99)} | {f(r.ups_min, 1)} "
            f"| {f(r.ups_median, 1)} | {got_none} | {f(r.server_cpu)} "
            f"| {f(r.ms_per_update, 2)} | {f(r.rss)} "
            f"| {f(r.per_student, 2)} | {f(r.client_cpu)} | {f(r.proxy_cpu)} "
            f"| {f(r.other_cpu)} |"
        )
    split = [r for r in rows if r.split]
    if split:
        parts = [*SPLIT_PARTS, "rest of the step", "outside the steps", "of which drags"]
        lines += [
            "",
            "Where the server's CPU per delivered update goes (ms; `--split`, thread CPU of "
            "the session steps; outside = the process's CPU minus the steps': viser's network "
            "loop, serialisation, compression, the kernel):",
            "",
            "| case | students | " + " | ".join(parts) + " | total | steps / update "
            "| held / update |",
            "|:--|:--|" + "--:|" * (len(parts) + 3),
        ]
        for r in split:
            cells = " | ".join(f(r.split.get(x, math.nan), 2) for x in parts)
            lines.append(
                f"| {r.case} | {r.label} | {cells} | {f(r.ms_per_update, 2)} "
                f"| {f(r.split.get('steps per update', math.nan), 2)} "
                f"| {f(r.split.get('held per update', math.nan), 2)} |"
            )
    return "\n".join(lines)


def main() -> int:
    p = argparse.ArgumentParser(description="Classroom capacity of the tutor (127.0.0.1 only).")
    p.add_argument("--ks", default="1,10,50,100,200", help="students dragging, comma-separated")
    p.add_argument("--idle", type=int, default=200, help="students in the idle run (0: none)")
    p.add_argument(
        "--cases",
        default=",".join([*CASES, "mixed"]),
        help="lesson:robot pairs (lessons with a target) and/or 'mixed', comma-separated",
    )
    p.add_argument("--workers", type=int, default=0, help="0: one process; N: serve --workers N")
    p.add_argument(
        "--nginx", type=int, default=0, help="N: nginx (deploy/) in front of N serve backends"
    )
    p.add_argument(
        "--machines",
        type=int,
        default=0,
        help="N: N serve groups on 127.0.0.2, .3, … (--workers each) sharing a throwaway "
        "PostgreSQL cluster, nginx in front (issue 22's several machines, simulated)",
    )
    p.add_argument("--seconds", type=float, default=9.0, help="length of each run")
    p.add_argument("--warmup", type=float, default=1.0, help="first seconds not counted")
    p.add_argument("--settle", type=float, default=2.0, help="pause after connecting")
    p.add_argument("--procs", type=int, default=1, help="client worker processes")
    p.add_argument("--batch", type=int, default=10, help="students connecting at once")
    p.add_argument("--profile", default="", help="folder for yappi profiles of the server")
    p.add_argument(
        "--split", action="store_true", help="one process: time the session steps part by part"
    )
    p.add_argument("--out", default=str(LATEST), help="where to save the table ('' = nowhere)")
    args = p.parse_args()
    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    for c in cases:
        if c != "mixed" and c not in CASES:
            p.error(f"unknown case {c!r}; choose from {', '.join(CASES)}, mixed")
    args.pg = None
    if args.machines:
        from postgres_support import Cluster, find_bindir  # noqa: PLC0415 (tests/)

        bindir = find_bindir()
        if bindir is None:
            p.error("--machines needs PostgreSQL (apt-get install postgresql)")
        args.pg = Cluster(bindir)
    try:
        return _run_all(args, cases)
    finally:
        if args.pg is not None:
            args.pg.destroy()


def _run_all(args: argparse.Namespace, cases: list[str]) -> int:
    rows = []
    for case in cases:
        for k in [int(x) for x in args.ks.split(",") if x.strip()]:
            print(f"{case}: {k} students dragging…", file=sys.stderr, flush=True)
            try:
                rows.append(run(case, k, "drag", args))
            except RuntimeError as exc:  # e.g. students not ready in time: say so, go on
                print(f"{case}: {k} students: FAILED: {exc}", file=sys.stderr, flush=True)
                rows.append(Row(case=case, label=f"{k} dragging (failed: {exc})", k=0))
                continue
            print(table(rows[-1:], args).splitlines()[-1], file=sys.stderr, flush=True)
    if args.idle:
        print(f"{args.idle} students idle…", file=sys.stderr, flush=True)
        rows.append(run(cases[0], args.idle, "idle", args))
    text = table(rows, args)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
