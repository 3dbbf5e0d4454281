"""What a browser connection may send the tutor, and how much before it has joined.

A class server is reachable by anyone on the network, so :class:`Guard` caps every inbound
frame at :data:`MAX_FRAME` bytes (viser's own limit: 50 MB), refuses requests whose ``Host``
is not a name of this server (DNS rebinding) and websockets whose ``Origin`` names another
host, holds at most :attr:`Budget.per_address` websockets per address, and gives a
connection that has not joined the class a small :class:`Budget` (messages, bytes, seconds,
idle seconds), closing it beyond that. Near the open-file limit it says so in the log. It
also takes an admitted client's gizmo drags off the socket before viser dispatches them
(:func:`drag_message`).

viser has no option for any of this: the guard's two hooks are given to the websockets
``serve`` call viser's server thread makes, through the one patch point in
:mod:`~jacobian_tutor.app.viser_internals.serve`; :meth:`Guard.check` verifies that it took
effect, so a viser release that starts its server differently fails loudly at start, not
silently (``tests/test_security.py`` covers it). The message handlers viser registers and
the tutor never uses are removed by :mod:`~jacobian_tutor.app.viser_internals.handlers`.
"""

from __future__ import annotations

import asyncio
import ipaddress
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlsplit

import msgspec

from jacobian_tutor.app.limits import LOCAL_NAMES, host_allowed, open_files

log = logging.getLogger(__name__)

MAX_FRAME = 64 * 1024  # bytes of one inbound websocket message (viser's own: 50 MB)
CLOSE_POLICY = 1008  # websocket close code "policy violation"
DRAG_TYPE = "TransformControlsUpdateMessage"
_DRAG_BYTES = DRAG_TYPE.encode()

# A drag message's parts for the fast path: (name, owner, wxyz, position).
Drag = tuple[str, str, tuple[float, ...], tuple[float, ...]]
DragHandler = Callable[[int, Drag], bool]


class _DragMessage(msgspec.Struct):
    """The fields of a ``TransformControlsUpdateMessage`` the fast path reads (msgspec
    checks their types in C: ints pass as floats, bools and strings do not)."""

    type: str
    name: str
    owner: str
    wxyz: tuple[float, float, float, float]
    position: tuple[float, float, float]


_drag_decoder = msgspec.msgpack.Decoder(_DragMessage)


def drag_message(data: Any) -> Drag | None:
    """The parts of a well-formed ``TransformControlsUpdateMessage`` frame, or None (any
    other message, or a malformed one: viser then handles it as it always does).

    The browser sends one of these per gizmo move (20 Hz while a student drags), the bulk
    of a class's inbound messages; decoding it here is a fraction of viser's generic path
    (typed deserialisation, two event-loop tasks, owner-scoped dispatch, an event object).
    NaN passes (viser's handler stores it too; the gizmo refuses it).
    """
    if not isinstance(data, bytes) or _DRAG_BYTES not in data:
        return None
    try:
        m = _drag_decoder.decode(data)
    except (msgspec.DecodeError, msgspec.ValidationError, ValueError):
        return None
    if m.type != DRAG_TYPE:
        return None
    return m.name, m.owner, m.wxyz, m.position


@dataclass(frozen=True)
class Budget:
    """What a connection that has not joined the class may send before it is closed.

    A student types a code and a name (a message per edit) and may turn the camera (a
    message per frame while dragging): a few hundred small messages in a few minutes.
    """

    messages: int = 2000
    bytes: int = 1024 * 1024
    seconds: float = 900.0
    # Closed after this long without a message before joining (a browser's page sends a
    # camera message on load; viser's client reconnects by itself when closed).
    idle: float = 60.0
    # Websockets one address may hold at once, joined or not (raise it for a class behind
    # one NAT address; behind nginx the address is the student's, X-Forwarded-For).
    per_address: int = 16


def client_address(connection: Any, request: Any = None) -> str:
    """The address a connection comes from: the peer, or — when the peer is this machine
    (nginx in front) — the last ``X-Forwarded-For`` hop, which nginx appends."""
    peer = str((connection.remote_address or ("?",))[0])
    try:
        loopback = ipaddress.ip_address(peer).is_loopback
    except ValueError:
        loopback = False
    request = request if request is not None else getattr(connection, "request", None)
    forwarded = request.headers.get("X-Forwarded-For") if request is not None else None
    if loopback and forwarded:
        return forwarded.split(",")[-1].strip() or peer
    return peer


def origin_allowed(origin: str | None, host: str | None) -> bool:
    """Whether a websocket's ``Origin`` names the host the browser asked for (``Host``).

    No ``Origin`` (not a browser) passes: the check protects browsers from pages of other
    sites opening a socket to the class; the class code protects against the rest.
    """
    if origin is None:
        return True
    origin_host = urlsplit(origin).hostname
    asked = urlsplit(f"//{host}").hostname if host else None
    return origin_host is not None and asked is not None and origin_host == asked


class _Connection:
    """Counters of one websocket connection."""

    def __init__(self, address: str) -> None:
        self.address = address
        self.messages = 0
        self.bytes = 0
        self.last = time.monotonic()  # when the last message came
        self.client_id: int | None = None
        self.admitted = False
        self.idle_timer: asyncio.TimerHandle | None = None


class Guard:
    """The frame limit, the Origin check and the budget of one tutor server.

    Args:
        admitted: Whether the client with this id has joined (or is the instructor).
        budget: What a connection may send before that.
        max_frame: Largest inbound message in bytes.
        drag: The fast path for an admitted client's gizmo drags: called with the client
            id and the :func:`drag_message`; True if it took the message (viser never sees
            it), False to hand it to viser as usual.
        hosts: The names this server is reached by (:func:`~app.limits.host_names`);
            a request with another ``Host`` (not an IP address) is refused.
    """

    def __init__(
        self,
        admitted: Callable[[int], bool],
        budget: Budget | None = None,
        max_frame: int = MAX_FRAME,
        drag: DragHandler | None = None,
        hosts: frozenset[str] = LOCAL_NAMES,
    ) -> None:
        self.admitted, self.budget, self.max_frame = admitted, budget or Budget(), max_frame
        self.drag, self.hosts = drag, hosts
        self.fast_drags = 0  # drag messages taken by the fast path (tests, benchmarks)
        self.installed = False
        self.closed_over_budget = 0
        self.refused_origins = 0
        self.refused_hosts = 0
        self.refused_crowds = 0  # websockets refused: their address held per_address already
        self.open_files: int | None = None  # the limit to warn near (None: the process's)
        self._warned = -1e9
        self._live: Any = None  # viser's client id -> connection map, once serving
        self._connections: dict[Any, _Connection] = {}
        self._closing: set[asyncio.Future[None]] = set()  # close tasks (kept referenced)

    def check(self, server: Any) -> None:
        """Stop ``server`` and raise ``RuntimeError`` if viser did not start its websocket
        server through the patch point (a viser release that starts it differently)."""
        if not self.installed:
            server.stop()
            raise RuntimeError(
                "viser did not start its websocket server through the patched serve(): "
                "the tutor cannot limit frames (see app/viser_internals/serve.py; "
                "tested with viser 1.1.1)"
            )

    def address(self, client_id: int) -> str | None:
        """Where the client with this id connects from (None: not connected)."""
        for state in list(self._connections.values()):
            if state.client_id == client_id:
                return state.address
        return None

    # -- the two hooks given to websockets' serve() ---------------------------------------
    def wrap_request(self, inner: Callable[..., Any] | None) -> Callable[..., Any]:
        def process_request(connection: Any, request: Any) -> Any:
            headers = request.headers
            host, origin = headers.get_all("Host"), headers.get_all("Origin")
            if len(host) != 1 or len(origin) > 1:
                return connection.respond(400, "One Host header, at most one Origin.\n")
            if not host_allowed(host[0], self.hosts):
                self.refused_hosts += 1
                return connection.respond(421, "This server is not reached by that name.\n")
            if headers.get("Upgrade", "").lower() == "websocket":
                if not origin_allowed(origin[0] if origin else None, host[0]):
                    self.refused_origins += 1
                    return connection.respond(403, "This page's origin may not connect.\n")
                address = client_address(connection, request)
                held = sum(1 for s in list(self._connections.values()) if s.address == address)
                if held >= self.budget.per_address:
                    self.refused_crowds += 1
                    log.warning("refusing a websocket: %s holds %d already", address, held)
                    return connection.respond(429, "Too many connections from this address.\n")
            return inner(connection, request) if inner is not None else None

        return process_request

    def wrap_handler(self, handler: Callable[[Any], Any], live: Any) -> Callable[[Any], Any]:
        self._live = live

        async def guarded(connection: Any) -> None:
            state = _Connection(client_address(connection))
            self._connections[connection] = state
            self._watch_files()
            receive = connection.recv

            async def recv(*args: Any, **kwargs: Any) -> Any:
                while True:
                    data = await receive(*args, **kwargs)
                    if not state.admitted:
                        state.last = time.monotonic()
                        state.messages += 1
                        state.bytes += len(data)
                        if not self._check(connection, state) and (
                            state.messages > self.budget.messages or state.bytes > self.budget.bytes
                        ):
                            why = "too much before joining the class"
                            self._closing.add(asyncio.ensure_future(self._close(connection, why)))
                            # Drop what is still queued: reading on lets the peer's close
                            # reply in (a full queue pauses reading); ends in ConnectionClosed.
                            while True:
                                await receive(*args, **kwargs)
                    if state.admitted and self._fast_drag(state, data):
                        continue  # taken: read the next message
                    return data

            connection.recv = recv
            loop = asyncio.get_running_loop()
            timer = loop.call_later(self.budget.seconds, self._expire, connection, state)
            idle = loop.call_later(self.budget.idle, self._idle, connection, state)
            state.idle_timer = idle
            try:
                await handler(connection)
            finally:
                timer.cancel()
                if state.idle_timer is not None:
                    state.idle_timer.cancel()
                self._connections.pop(connection, None)

        return guarded

    # -- internals --------------------------------------------------------------------------
    def _fast_drag(self, state: _Connection, data: Any) -> bool:
        """Give a drag message to :attr:`drag` (True: taken, viser never sees it)."""
        if self.drag is None or state.client_id is None:
            return False
        drag = drag_message(data)
        if drag is None:
            return False
        try:
            taken = self.drag(state.client_id, drag)
        except Exception:  # noqa: BLE001 -- never lose the connection: viser's path instead
            log.exception("the fast drag path failed; handing the message to viser")
            return False
        if not taken:
            return False
        self.fast_drags += 1
        return True

    def _check(self, connection: Any, state: _Connection) -> bool:
        """Whether the connection has joined (its client id found in viser's map first)."""
        if state.client_id is None and self._live is not None:
            for client_id, live in list(self._live.items()):
                if live is connection:
                    state.client_id = int(client_id)
                    break
        if state.client_id is not None and self.admitted(state.client_id):
            state.admitted = True
        return state.admitted

    def _idle(self, connection: Any, state: _Connection) -> None:
        """Close a connection that has not joined and sent nothing for ``budget.idle``
        seconds (checked again when the last message is younger)."""
        if self._check(connection, state) or connection not in self._connections:
            return
        quiet = time.monotonic() - state.last
        if quiet >= self.budget.idle:
            self._closing.add(asyncio.ensure_future(self._close(connection, "idle before joining")))
            return
        loop = asyncio.get_running_loop()
        state.idle_timer = loop.call_later(self.budget.idle - quiet, self._idle, connection, state)

    def _watch_files(self) -> None:
        """A clear log line (at most one a minute) once the open files pass 80 % of the
        limit: beyond it no student can join (EMFILE)."""
        if self.open_files is None:
            self.open_files = open_files()[1]
        limit = self.open_files
        if len(self._connections) < limit // 2:  # far from the limit: no system call
            return
        used = open_files()[0]
        now = time.monotonic()
        if used >= 0.8 * limit and now - self._warned > 60.0:
            self._warned = now
            log.warning(
                "%d of %d open files in use (%d websockets): near the limit, new students "
                "will fail to connect; raise the limit (ulimit -n) or add workers",
                used,
                limit,
                len(self._connections),
            )

    def _expire(self, connection: Any, state: _Connection) -> None:
        if not self._check(connection, state):
            self._closing.add(asyncio.ensure_future(self._close(connection, "join in time")))

    async def _close(self, connection: Any, why: str) -> None:
        self._closing = {t for t in self._closing if not t.done()}
        self.closed_over_budget += 1
        log.info("closing %s: %s", self._connections.get(connection, _Connection("?")).address, why)
        await connection.close(CLOSE_POLICY, why)
