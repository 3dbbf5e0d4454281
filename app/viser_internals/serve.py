"""The one patch of viser's websockets ``serve`` call, applied once.

viser 1.1.1 starts its websocket server with ``websockets.asyncio.server.serve(handler,
host, port, max_size=..., process_request=...)`` on its server thread
(``viser.infra._infra``) and has no option for what the tutor needs there: its
:class:`~jacobian_tutor.app.viser_internals.guard.Guard` (frame limit, Origin check, the
budget before joining, the drag fast path) and, for ``serve --workers N``, ``SO_REUSEPORT``
(several processes listening on one port). Both go through :func:`starting`: around the
construction of a ``ViserServer`` it sets what the next ``serve`` call gets, and the call
(:func:`_serve`) applies it. The patch itself only points ``viser.infra._infra``'s name
``websockets`` at a view whose ``asyncio.server.serve`` is :func:`_serve`; the real
package is untouched, and a ``serve`` outside :func:`starting` is passed through unchanged.
"""

from __future__ import annotations

import threading
import types
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import viser.infra._infra as _infra
import websockets
import websockets.asyncio.server

from jacobian_tutor.app.viser_internals.guard import Guard


@dataclass(frozen=True)
class _Start:
    """What the websockets server of the ``ViserServer`` being built gets."""

    guard: Guard | None
    reuse_port: bool


_lock = threading.Lock()  # one server starts at a time (the pending settings are global)
_pending: _Start | None = None


@contextmanager
def starting(guard: Guard | None = None, reuse_port: bool = False) -> Iterator[None]:
    """Around the construction of one ``ViserServer``: its websockets server is started
    with ``guard``'s hooks (then call :meth:`Guard.check`) and, if ``reuse_port``, with
    ``SO_REUSEPORT`` (``tests/test_workers.py`` checks two servers then share a port)."""
    global _pending
    with _lock:
        _patch()
        _pending = _Start(guard, reuse_port)
        try:
            yield
        finally:
            _pending = None


def _serve(handler: Any, *args: Any, **kwargs: Any) -> Any:
    """viser's call to ``websockets.asyncio.server.serve``, with what :func:`starting` set."""
    start = _pending
    if start is None:  # no tutor server is starting
        return websockets.asyncio.server.serve(handler, *args, **kwargs)
    if start.reuse_port:  # serve()'s extra keywords go to loop.create_server
        kwargs["reuse_port"] = True
    guard = start.guard
    if guard is None or "max_size" not in kwargs:  # viser changed its call: do not guess
        return websockets.asyncio.server.serve(handler, *args, **kwargs)
    kwargs["max_size"] = guard.max_frame
    kwargs["process_request"] = guard.wrap_request(kwargs.get("process_request"))
    live = _server_of(handler)
    guard.installed = live is not None
    return websockets.asyncio.server.serve(guard.wrap_handler(handler, live), *args, **kwargs)


def _server_of(handler: Any) -> Any:
    """viser's ``client id -> connection`` map, from the server whose handler this is."""
    for cell in getattr(handler, "__closure__", None) or ():
        owner = cell.cell_contents
        if isinstance(owner, _infra.WebsockServer):
            return owner._live_connections
    return None


def _patch() -> None:
    """Point ``viser.infra._infra``'s ``websockets`` at a view whose ``asyncio.server.serve``
    is :func:`_serve` (once: a second call finds the view in place)."""
    if isinstance(_infra.websockets, _View):
        return
    server = _View(websockets.asyncio.server, serve=_serve)
    _infra.websockets = _View(websockets, asyncio=_View(websockets.asyncio, server=server))  # type: ignore[assignment]


class _View:
    """A module as one other module sees it: the real attributes, a few replaced."""

    def __init__(self, real: types.ModuleType, **replaced: Any) -> None:
        self._real = real
        self.__dict__.update(replaced)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._real, name)
