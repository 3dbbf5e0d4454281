"""Which inbound messages viser handles for the tutor.

viser registers server-wide handlers the tutor never uses (form dirty/submit — re-broadcast
to every client —, file uploads, button hold, command trigger, scene click/drag/pointer,
the share-link tunnel). A class server is reachable by anyone on the network, so every
handler but :data:`ALLOWED` is removed, on the server and on each client's connection
(viser has no public API for either). viser's handler for the one GUI message the tutor
takes asserts that every updated property exists and casts the value to the stored type:
a visitor's message with an unknown property or an uncastable value raised inside viser,
logging a 673-byte traceback each time; and it sets any attribute of the handle's state
that a message names. :func:`restrict` puts a check in front of it: only ``value``, of a
type viser can cast, passes; anything else is dropped with one log line (rate-limited by
:class:`~app.limits.RepeatFilter`).
"""

from __future__ import annotations

import functools
import inspect
import logging
from collections.abc import Callable
from typing import Any

import viser
from viser import _messages

log = logging.getLogger(__name__)

# Inbound messages the tutor handles; viser's handlers for every other type are removed.
ALLOWED: frozenset[type[_messages.Message]] = frozenset(
    {
        _messages.ViewerCameraMessage,  # the first message of every client
        _messages.GuiUpdateMessage,  # sliders, text fields, buttons, dropdowns
        _messages.TransformControlsUpdateMessage,  # the draggable target
        _messages.TransformControlsDragStartMessage,
        _messages.TransformControlsDragEndMessage,
    }
)


def restrict(handlers: Any) -> list[str]:
    """Remove every handler but :data:`ALLOWED` from a viser message handler (the server's
    ``_websock_server`` or a client's ``_websock_connection``); returns the removed types."""
    removed = []
    for message_cls in list(handlers._incoming_handlers):
        if message_cls not in ALLOWED:
            handlers.unregister_handler(message_cls)
            removed.append(message_cls.__name__)
    callbacks = handlers._incoming_handlers.get(_messages.GuiUpdateMessage, [])
    callbacks[:] = [_checked(cb) for cb in callbacks]
    return removed


def _checked(callback: Callable[..., Any]) -> Callable[..., Any]:
    """viser's GUI update handler ``callback``, called only for messages it can apply."""
    if getattr(callback, "_tutor_checked", False):
        return callback
    gui = getattr(callback, "__self__", None)
    handles = getattr(gui, "_gui_input_handle_from_uuid", None)
    if not isinstance(handles, dict) or not inspect.iscoroutinefunction(callback):
        return callback  # another viser: left as it is

    @functools.wraps(callback)
    async def checked(client_id: Any, message: _messages.GuiUpdateMessage) -> None:
        handle = handles.get(message.uuid)
        why = _unusable(handle, message.updates) if handle is not None else None
        if why is not None:
            log.warning("dropped a GUI update from client %s: %s", client_id, why)
            return
        await callback(client_id, message)

    checked._tutor_checked = True  # type: ignore[attr-defined]
    return checked


def _unusable(handle: Any, updates: Any) -> str | None:
    """Why viser should not apply ``updates`` to ``handle`` (None: it may). viser's page
    only ever sends ``{"value": ...}`` (viser 1.1.1's client: Generated.tsx, Button.tsx,
    ButtonGroup.tsx); viser itself would ``setattr`` any attribute of the handle's state a
    visitor names (``update_cb``, ``removed``, ``uuid``, ...)."""
    state = getattr(handle, "_impl", None)
    if state is None or not isinstance(updates, dict) or set(updates) != {"value"}:
        return "a property other than value"
    current, value = state.value, updates["value"]
    try:
        if isinstance(current, tuple):
            if not isinstance(value, list | tuple):
                return "a value of the wrong shape"
            for item in value if current else ():
                type(current[0])(item)
        else:
            type(current)(value)
    except (TypeError, ValueError, OverflowError):
        return "a value of the wrong type"
    return None


def restrict_server(server: viser.ViserServer) -> list[str]:
    """:func:`restrict` the server's handlers (the share tunnel's go too)."""
    return restrict(server._websock_server)


def restrict_client(client: viser.ClientHandle) -> list[str]:
    """:func:`restrict` one client connection's handlers."""
    return restrict(client._websock_connection)
