"""``jacobian-tutor serve --workers N``: one class served by N full tutor processes on one port.

One process holds one GIL, so it uses about one core. ``serve`` therefore starts N worker
processes (default: one per core), each a complete :class:`~app.server.TutorServer` (its
own viser server, scheduler and sessions), all listening on the same port with
``SO_REUSEPORT``: the kernel hands each new connection (page or websocket) to one of them.
No proxy process sits between the students and the workers (nginx in front measured the
same capacity and costs its own CPU per frame; see ``bench/RESULTS.md``).

The class stays one class: every worker gets the same codes and the same SQLite file, so
the shared presence rows and commands of :class:`~app.classroom.ClassSync` make the
instructor's dashboard list everyone and "send everyone to a lesson" reach every worker,
and a student who reconnects to another worker gets their progress back from the file.

The parent process only reserves the port (a bound, never-listening ``SO_REUSEPORT``
socket: with ``--port 0`` this is how all workers agree on one port), starts the workers,
restarts one that dies, and stops them all on Ctrl-C / SIGTERM. A port some other program
listens on is refused, even one that shares it (another ``serve --workers``: the kernel
would split new students between two classes). The workers die with the parent, even a
parent killed with SIGKILL (``PR_SET_PDEATHSIG``, and a check of the parent's pid).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import multiprocessing as mp
import os
import queue
import signal
import socket
import threading
import time
from dataclasses import dataclass
from typing import Any

log = logging.getLogger(__name__)

RESTART_LIMIT = 5  # a worker that died this many times within RESTART_WINDOW is not restarted
RESTART_WINDOW = 60.0


def default_workers() -> int:
    """The number of cores this process may run on (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def reuse_port_supported() -> bool:
    return hasattr(socket, "SO_REUSEPORT")


def reserve_port(host: str, port: int) -> socket.socket:
    """Bind (never listen) a ``SO_REUSEPORT`` socket to ``host:port``; port 0 picks one.

    While it is open no other program can take the port, yet the workers can listen on it.

    Raises:
        OSError: The port is taken (by anything: a listener that shares it too).
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    if port:
        _check_free(family, host, port)
    sock = socket.socket(family, socket.SOCK_STREAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        sock.bind((host, port))
    except OSError:
        sock.close()
        raise
    return sock


def _check_free(family: socket.AddressFamily, host: str, port: int) -> None:
    """Raise ``OSError`` (EADDRINUSE) if anything listens on ``host:port``: a bind without
    ``SO_REUSEPORT`` fails then, even where another tutor's workers share the port."""
    probe = socket.socket(family, socket.SOCK_STREAM)
    try:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # TIME_WAIT is free
        probe.bind((host, port))
    finally:
        probe.close()


PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int) -> None:
    """Have the kernel send this process SIGTERM when its parent dies (Linux), and exit
    now if the parent ``parent`` is already gone (it died before the call)."""
    path = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(path, use_errno=True) if path else None
        if libc is not None:
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: the parent pid check below remains
        log.warning("cannot ask to die with the parent process (prctl)")
    if os.getppid() != parent:
        raise SystemExit(0)  # the parent died before the call: serve no one


@dataclass(frozen=True)
class WorkerSettings:
    """Everything a worker needs to build its server (sent to it by the parent)."""

    host: str
    port: int
    lesson: str | None
    robot: str | None
    lesson_modules: tuple[str, ...]
    class_code: str | None
    instructor_code: str | None
    db: str
    verbose: bool
    # The instructor's own arm (--urdf): register_urdf's (path, ee_frame, package_dirs, name).
    urdf: tuple[str, str, tuple[str, ...], str | None] | None = None
    public_names: tuple[str, ...] = ()
    per_address: int = 16
    concept: Any = None  # the class's ConceptCheck (app.classroom.concept), or None


def worker_main(settings: WorkerSettings, index: int, ready: Any, parent: int) -> None:
    """A worker process: serve until SIGTERM / SIGINT (or the death of the ``parent``
    process); report ``(index, port)`` on ``ready``."""
    die_with_parent(parent)
    from dataclasses import replace

    from jacobian_tutor.app.classroom import ClassConfig
    from jacobian_tutor.app.limits import quiet_repeats, raise_open_files
    from jacobian_tutor.app.progress import open_store
    from jacobian_tutor.app.server import TutorServer
    from jacobian_tutor.lessons.catalog import Registry

    logging.basicConfig(
        level=logging.INFO if settings.verbose else logging.WARNING,
        format=f"%(asctime)s %(levelname)s worker-{index} %(name)s: %(message)s",
    )
    quiet_repeats()
    raise_open_files()
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    if settings.urdf is not None:  # checked by the parent already
        from jacobian_tutor.lessons.robots import register_urdf

        register_urdf(*settings.urdf)
    store = open_store(settings.db)
    config = ClassConfig(store, settings.class_code, settings.instructor_code, ask_name=True)
    config.budget = replace(config.budget, per_address=settings.per_address)
    config.concept = settings.concept
    tutor = TutorServer(
        settings.host,
        settings.port,
        settings.lesson,
        settings.robot,
        Registry(extra_modules=list(settings.lesson_modules)),
        config=config,
        reuse_port=True,
        public_names=settings.public_names,
    )
    try:
        tutor.start()
        ready.put((index, tutor.port))
        while not stop.wait(1.0):
            pass
    finally:
        tutor.stop()


class WorkerPool:
    """N worker processes serving one class on one port (see the module docstring).

    Args:
        settings: What every worker builds (``settings.port`` may be 0).
        count: Number of worker processes.
    """

    def __init__(self, settings: WorkerSettings, count: int) -> None:
        self.count = count
        self._reservation = reserve_port(settings.host, settings.port)
        self.port: int = self._reservation.getsockname()[1]
        self.settings = WorkerSettings(**{**settings.__dict__, "port": self.port})
        self._ctx = mp.get_context("spawn")  # a fresh interpreter: no threads, no sockets
        self._ready = self._ctx.Queue()
        self.procs: list[Any] = [None] * count
        self._deaths: list[list[float]] = [[] for _ in range(count)]

    def _spawn(self, index: int) -> None:
        proc = self._ctx.Process(
            target=worker_main,
            args=(self.settings, index, self._ready, os.getpid()),
            name=f"tutor-worker-{index}",
            daemon=False,
        )
        proc.start()
        self.procs[index] = proc

    def start(self, timeout: float = 180.0) -> None:
        """Start every worker and wait until each listens on :attr:`port`.

        Raises:
            RuntimeError: A worker died while starting, bound another port, or timed out.
        """
        for i in range(self.count):
            self._spawn(i)
        waiting = set(range(self.count))
        deadline = time.monotonic() + timeout
        while waiting:
            try:
                index, port = self._ready.get(timeout=0.5)
            except queue.Empty:
                dead = [i for i in waiting if not self.procs[i].is_alive()]
                if dead or time.monotonic() > deadline:
                    self.stop()
                    what = "died while starting" if dead else "did not start in time"
                    raise RuntimeError(
                        f"tutor worker {(dead or sorted(waiting))[0]} {what}"
                    ) from None
                continue
            if port != self.port:
                self.stop()
                raise RuntimeError(f"worker {index} listens on {port}, not {self.port}")
            waiting.discard(index)

    def watch(self, stop: threading.Event, poll: float = 1.0) -> None:
        """Until ``stop`` is set: restart a worker that died (unless it keeps dying)."""
        while not stop.wait(poll):
            for i, proc in enumerate(self.procs):
                if proc is None or proc.is_alive():
                    continue
                now = time.monotonic()
                recent = [t for t in self._deaths[i] if now - t < RESTART_WINDOW] + [now]
                self._deaths[i] = recent
                if len(recent) >= RESTART_LIMIT:
                    log.error("worker %d keeps dying (exit %s); not restarted", i, proc.exitcode)
                    self.procs[i] = None
                    continue
                log.warning("worker %d exited with %s; restarting it", i, proc.exitcode)
                self._spawn(i)
            if all(p is None for p in self.procs):
                return

    def alive(self) -> int:
        return sum(1 for p in self.procs if p is not None and p.is_alive())

    def stop(self, timeout: float = 15.0) -> None:
        """Stop every worker (SIGTERM, then SIGKILL after ``timeout``); free the port."""
        procs = [p for p in self.procs if p is not None]
        for p in procs:
            if p.is_alive():
                p.terminate()
        deadline = time.monotonic() + timeout
        for p in procs:
            p.join(max(0.1, deadline - time.monotonic()))
            if p.is_alive():
                p.kill()
                p.join(5)
        self.procs = [None] * self.count
        self._reservation.close()
