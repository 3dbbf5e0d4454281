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
replays the buffer as it is at that moment, marker included, and goes on live. A waiting
client registers no consumption cursor (``generator_cursors``), so it holds back nothing
of viser's garbage collection. What the join form's page needs from the broadcast buffer
(theme, panel placement) the server sends to that client itself
(``app.server``); the browser ranks a client's own scene node above a shared one of the
same name whatever arrives first, so the replay after the student's own nodes is harmless.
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
        self._open: dict[int, asyncio.Event] = {}  # client id -> set on admission (loop thread)
        self.waiting = 0  # producers waiting for admission now (tests, benchmarks)
        buffer.window_generator = self._window_generator

    def open(self, client_id: int) -> None:
        """Send the shared scene to this client from now on (any thread; idempotent)."""
        try:
            self._loop.call_soon_threadsafe(self._set, client_id)
        except RuntimeError:  # the server's event loop is closed: nothing to send
            pass

    def forget(self, client_id: int) -> None:
        """The client is gone (any thread): drop what the gate kept for it."""
        try:
            self._loop.call_soon_threadsafe(self._open.pop, client_id, None)
        except RuntimeError:
            pass

    def _set(self, client_id: int) -> None:
        self._open.setdefault(client_id, asyncio.Event()).set()

    def _window_generator(
        self, client_id: int, backlog_done_message: Any = None
    ) -> AsyncGenerator[Sequence[Any], None]:
        """viser's call for a new client's producer (on its event-loop thread)."""
        if self._admitted(client_id):
            return self._real(client_id, backlog_done_message=backlog_done_message)
        return self._gated(client_id, backlog_done_message)

    async def _gated(self, client_id: int, marker: Any) -> AsyncGenerator[Sequence[Any], None]:
        event = self._open.setdefault(client_id, asyncio.Event())
        real: AsyncGenerator[Sequence[Any], None] | None = None
        try:
            if not event.is_set():
                if marker is not None:  # nothing to replay yet: the reconnect phase ends
                    yield [marker]
                self.waiting += 1
                try:
                    await event.wait()
                finally:
                    self.waiting -= 1
            real = self._real(client_id, backlog_done_message=marker)
            async for window in real:
                yield window
        finally:
            self._open.pop(client_id, None)
            if real is not None:
                await real.aclose()
