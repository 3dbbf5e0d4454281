"""The tutor's web server: one viser server, one :class:`~app.session.Session` per browser.

Shared (``server.scene``): the floor grid and every robot's meshes (loaded once). Per client
(``client.scene`` / ``client.gui``): that student's joint poses, overlays, target and panel.
In a class the shared scene reaches a connection only once its code is accepted
(:class:`~app.viser_internals.scene_gate.SceneGate`): before that it has the join form
only. The share-link tunnel is off: its button is hidden and its request handlers removed.
"""

from __future__ import annotations

import contextlib
import io
import logging
import threading

import viser

from jacobian_tutor.app.arms import SharedRobots
from jacobian_tutor.app.classroom import ClassConfig, ClassSync
from jacobian_tutor.app.limits import host_names
from jacobian_tutor.app.scheduler import Scheduler
from jacobian_tutor.app.session import Session
from jacobian_tutor.app.viser_internals import serve
from jacobian_tutor.app.viser_internals.guard import Drag, Guard
from jacobian_tutor.app.viser_internals.handlers import restrict_client, restrict_server
from jacobian_tutor.app.viser_internals.keys import keep_slider_keys_off_the_camera
from jacobian_tutor.app.viser_internals.number_typing import hold_typed_numbers
from jacobian_tutor.app.viser_internals.scene_gate import SceneGate
from jacobian_tutor.lessons.catalog import Registry
from jacobian_tutor.lessons.errors import InputError

log = logging.getLogger(__name__)


def disable_share_tunnel(gui: viser.GuiApi) -> None:
    """Hide the share button (the server's ``gui``, or one client's: a connection waiting
    at the join form has none of the server's); its requests (and every other message the
    tutor does not use) lose their handlers in :func:`restrict_server`."""
    gui.configure_theme(show_share_button=False, control_width="large")
    gui.main_panel.dock_right()


class TutorServer:
    """The classroom server.

    Args:
        host: Interface to bind (127.0.0.1: this machine only).
        port: TCP port; 0 picks a free one (read :attr:`port` after :meth:`start`).
        lesson_id: Lesson every new student starts in (default: the first that offers
            ``robot``, or the first offered).
        robot: Robot to start with (default: the lesson's first).
        registry: Lessons offered (default: the catalog's importable lessons).
        workers: Scheduler worker threads.
        config: Class code, instructor code and progress store (default: a local tutor
            for one person, no code, progress not kept).
        reuse_port: Listen with ``SO_REUSEPORT`` (several worker processes on one port,
            :mod:`app.workers`; set through :mod:`app.viser_internals.serve`); the port must
            then be free to share, never moved on from.
        public_names: Host names students reach the server by, besides ``host`` and
            ``localhost`` (a request naming any other host is refused; IP addresses pass).

    Raises:
        InputError: No lesson could be loaded, or ``lesson_id`` / ``robot`` is unknown.
        OSError: (from :meth:`start`) a nonzero ``port`` is taken.
    """

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 0,
        lesson_id: str | None = None,
        robot: str | None = None,
        registry: Registry | None = None,
        workers: int = 2,
        config: ClassConfig | None = None,
        reuse_port: bool = False,
        public_names: tuple[str, ...] = (),
    ) -> None:
        self.registry = registry if registry is not None else Registry()
        if not self.registry.entries:
            broken = "; ".join(f"{k}: {v}" for k, v in self.registry.broken.items())
            raise InputError(f"no lesson could be loaded ({broken or 'the catalog is empty'})")
        self.lesson_id = self.registry.start_lesson(lesson_id, robot)
        self.robot = self.registry.check_robot(self.lesson_id, robot)
        self.host, self._port = host, port
        self.reuse_port = reuse_port
        self.hosts = host_names(host, public_names)  # the names requests may carry
        self.config = config if config is not None else ClassConfig()
        self.scheduler = Scheduler(workers=workers)
        self.sessions: dict[int, Session] = {}
        self._lock = threading.Lock()
        self.server: viser.ViserServer | None = None
        self.shared: SharedRobots | None = None
        self.guard: Guard | None = None
        self.gate: SceneGate | None = None

    @property
    def port(self) -> int:
        """The port actually bound (the one asked for, or a free one for port 0)."""
        assert self.server is not None, "start() first"
        return self.server.get_port()

    @property
    def url(self) -> str:
        """The page's URL (on this machine when listening on every interface)."""
        host = "127.0.0.1" if self.host in ("", "0.0.0.0", "::") else self.host
        return f"http://{host}:{self.port}/"

    def start(self) -> None:
        """Start serving; robots of the start lesson are preloaded in the background."""
        self.guard = guard = Guard(
            self._admitted, self.config.budget, drag=self._drag, hosts=self.hosts
        )
        quiet = contextlib.redirect_stdout(io.StringIO())  # viser's banner: we print the URL
        # frame limit, Origin check, budget before joining; a shared port for --workers N
        with quiet, serve.starting(guard, reuse_port=self.reuse_port):
            server = viser.ViserServer(host=self.host, port=self._port, verbose=False)
        if self._port and server.get_port() != self._port:  # viser moved on silently
            bound = server.get_port()
            with contextlib.redirect_stdout(io.StringIO()):
                server.stop()
            if self.reuse_port:
                raise OSError(f"port {self._port} cannot be shared (viser bound {bound})")
            raise OSError(f"port {self._port} is already in use")
        guard.check(server)  # viser started its websockets through the patch point
        self.server = server
        disable_share_tunnel(server.gui)
        if self.config.ask_name:  # a class: the shared scene only after the code passed
            self.gate = SceneGate(server, self._admitted)
        restrict_server(server)  # only the messages the tutor uses
        server.scene.add_grid(
            "/grid", width=6.0, height=6.0, cell_size=0.1, section_size=0.5, plane="xy"
        )
        self.shared = SharedRobots(server.scene)
        self.scheduler.start()
        cfg = self.config
        if cfg.store is not None and cfg.ask_name:  # a class: share presence and commands
            cfg.sync = ClassSync(cfg.store, cfg.class_key, self.students)
            cfg.sync.start()
        server.on_client_connect(self._connect)
        server.on_client_disconnect(self._disconnect)
        threading.Thread(target=self._preload, name="tutor-preload", daemon=True).start()

    def _preload(self) -> None:
        assert self.shared is not None
        for robot in [self.robot, *self.registry.get(self.lesson_id).robots]:
            self.shared.ensure(robot)

    async def _connect(self, client: viser.ClientHandle) -> None:
        assert self.shared is not None
        restrict_client(client)
        keep_slider_keys_off_the_camera(client)
        hold_typed_numbers(client)
        gate, entered = self.gate, None
        if gate is not None:  # the join form's page: the theme the others get shared
            disable_share_tunnel(client.gui)
            entered = lambda then: gate.open(client.client_id, then)  # noqa: E731
        session = Session(
            client,
            self.registry,
            self.shared,
            self.scheduler,
            self.lesson_id,
            self.robot,
            config=self.config,
            roster=self.students,
            entered=entered,
        )
        if session.join_form is not None and self.guard is not None:  # for the code back-off
            session.join_form.address = self.guard.address(client.client_id)
        with self._lock:
            self.sessions[client.client_id] = session
        log.info("student %d connected (%d sessions)", client.client_id, len(self.sessions))

    async def _disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            session = self.sessions.pop(client.client_id, None)
        if self.gate is not None:
            self.gate.forget(client.client_id)
        if session is not None:
            sync, student = self.config.sync, session.progress.student
            if sync is not None and student is not None and session.lesson is not None:
                sync.left(student.token, session.lesson_id)  # where a return lands them
            session.close()
        log.info("student %d left (%d sessions)", client.client_id, len(self.sessions))

    def _drag(self, client_id: int, drag: Drag) -> bool:
        """The guard's fast path for a gizmo drag: True if the client's session took it."""
        session = self.sessions.get(client_id)
        return session is not None and session.drag(client_id, drag)

    def _admitted(self, client_id: int) -> bool:
        """Whether this connection has joined the class (or opened the dashboard)."""
        session = self.sessions.get(client_id)
        return session is not None and (session.admitted or session.dashboard is not None)

    def students(self) -> list[Session]:
        """Sessions of students who have joined (not the instructor's, not the join form's)."""
        with self._lock:
            return [s for s in self.sessions.values() if s.admitted and s.dashboard is None]

    def session_count(self) -> int:
        """Number of connected students."""
        with self._lock:
            return len(self.sessions)

    def stop(self) -> None:
        """Stop the class sync (its presence rows go), the scheduler and the viser server."""
        if self.config.sync is not None:
            self.config.sync.stop()
            self.config.sync = None
        self.scheduler.stop()
        if self.config.store is not None:  # store what is queued (logged if it cannot)
            self.config.store.writer.stop()
        for session in list(self.sessions.values()):
            session.close()
        self.sessions.clear()
        if self.server is not None:
            with contextlib.redirect_stdout(io.StringIO()):  # viser's "Server stopped"
                self.server.stop()
