"""Which inbound messages viser handles for the tutor.

viser registers server-wide handlers the tutor never uses (form dirty/submit — re-broadcast
to every client —, file uploads, button hold, command trigger, scene click/drag/pointer,
the share-link tunnel). A class server is reachable by anyone on the network, so every
handler but :data:`ALLOWED` is removed, on the server and on each client's connection
(viser has no public API for either).
"""

from __future__ import annotations

from typing import Any

import viser
from viser import _messages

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
    return removed


def restrict_server(server: viser.ViserServer) -> list[str]:
    """:func:`restrict` the server's handlers (the share tunnel's go too)."""
    return restrict(server._websock_server)


def restrict_client(client: viser.ClientHandle) -> list[str]:
    """:func:`restrict` one client connection's handlers."""
    return restrict(client._websock_connection)
