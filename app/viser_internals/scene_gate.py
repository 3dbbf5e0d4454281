"""The shared scene reaches a connection only once it is admitted to the class.

viser 1.1.1 keeps every persistent message of the shared scene (``server.scene``: the
grid and every loaded robot's meshes, 4 MB with Panda and UR5) in its broadcast buffer
(``viser.infra._infra.WebsockServer._broadcast_buffer``, an ``AsyncMessageBuffer`` with
``persistent_messages=True``). Each new websocket gets a producer task that calls
``window_generator(client_id, backlog_done_message=ReplayDoneMessage())`` on that buffer
and sends what it yields: first the whole backlog (replayed from message id 0), then
``ReplayDoneMessage``, then live broadcasts. So a visitor who never types a class code
still got the whole scene serialised and queued for their socket.

:class:`SceneGate` replaces that buffer's ``window_generator`` (an attribute of the one
instance; viser's class is untouched). A client that is not admitted when its producer
starts gets only the ``ReplayDoneMessage`` (the browser ends its reconnect phase) and then
waits; :meth:`SceneGate.open` (on admission) starts viser's own generator for it, which
replays the buffer as it is at that moment, marker included, and goes on live; once the
replay is handed to the socket, the admission goes on (the student's lesson is built), so a
client gets the scene before its lesson, in the order it always had. A waiting
client registers no consumption cursor (``generator_cursors``), so it holds back nothing
of viser's garbage collection. What the join form's page needs from the broadcast buffer
(theme, panel placement) the server sends to that client itself
(``app.server``).
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import AsyncGenerator, Callable, Sequence
from typing import Any

log = logging.getLogger(__name__)


class SceneGate:
    """Holds the shared scene back from every connection not yet admitted.

    Args:
        server: The ``viser.ViserServer`` (started: its broadcast buffer exists).
        admitted: Whether the client with this id is admitted already (asked when its
            producer starts; a local tutor's one student is, so nothing waits).

    Raises:
        RuntimeError: viser's server has no broadcast buffer with a ``window_generator``
            (another viser release): the gate would silently gate nothing.
    """

    def __init__(self, server: Any, admitted: Callable[[int], bool]) -> None:
        websock = getattr(server, "_websock_server", None)
        buffer: Any = getattr(websock, "_broadcast_buffer", None)
        loop = getattr(websock, "_background_event_loop", None)
        real = getattr(buffer, "window_generator", None)
        if not callable(real) or loop is None:
            raise RuntimeError(
                "viser's broadcast buffer is not where app/viser_internals/scene_gate.py "
                "expects it (tested with viser 1.1.1): the shared scene cannot be gated"
            )
        self._loop, self._real = loop, real
        self._admitted = admitted
        self._doors: dict[int, _Door] = {}  # client id -> its admission (loop thread only)
        self.waiting = 0  # producers waiting for admission now (tests, benchmarks)
        buffer.window_generator = self._window_generator

    def open(self, client_id: int, then: Callable[[], None] | None = None) -> None:
        """Send the shared scene to this client from now on (any thread; idempotent), and
        call ``then`` (on viser's event-loop thread) once its replay has been handed to the
        socket: what is built for the client after that reaches it after the scene, as
        when the scene came at connect (a slow client's lesson waits for its scene)."""
        try:
            self._loop.call_soon_threadsafe(self._set, client_id, then)
        except RuntimeError:  # the server's event loop is closed: nothing to send
            pass

    def forget(self, client_id: int) -> None:
        """The client is gone (any thread): drop what the gate kept for it."""
        try:
            self._loop.call_soon_threadsafe(self._doors.pop, client_id, None)
        except RuntimeError:
            pass

    def _set(self, client_id: int, then: Callable[[], None] | None) -> None:
        door = self._doors.setdefault(client_id, _Door())
        if then is not None:
            door.then.append(then)
        door.event.set()

    def _window_generator(
        self, client_id: int, backlog_done_message: Any = None
    ) -> AsyncGenerator[Sequence[Any], None]:
        """viser's call for a new client's producer (on its event-loop thread)."""
        if client_id not in self._doors and self._admitted(client_id):
            return self._real(client_id, backlog_done_message=backlog_done_message)
        return self._gated(client_id, backlog_done_message)

    async def _gated(self, client_id: int, marker: Any) -> AsyncGenerator[Sequence[Any], None]:
        door = self._doors.setdefault(client_id, _Door())
        real: AsyncGenerator[Sequence[Any], None] | None = None
        try:
            if not door.event.is_set():
                if marker is not None:  # nothing to replay yet: the reconnect phase ends
                    yield [marker]
                self.waiting += 1
                try:
                    await door.event.wait()
                finally:
                    self.waiting -= 1
            if marker is None:  # no end-of-replay marker to wait for (not viser 1.1.1)
                door.run()
            real = self._real(client_id, backlog_done_message=marker)
            async for window in real:
                yield window  # viser sends it; back here once it is handed to the socket
                if door.then and any(m is marker for m in window):
                    door.run()  # the replay is out: what follows comes after it
        finally:
            self._doors.pop(client_id, None)
            if real is not None:
                await real.aclose()


class _Door:
    """One client's admission: set when it is admitted, what to run after its replay."""

    def __init__(self) -> None:
        self.event = asyncio.Event()
        self.then: list[Callable[[], None]] = []

    def run(self) -> None:
        calls, self.then = self.then, []
        for call in calls:
            try:
                call()
            except Exception:  # noqa: BLE001 -- never lose the connection's sender
                log.exception("after the shared scene's replay")
