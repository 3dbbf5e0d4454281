"""Cheap writes of values the renderer has already diffed: the per-frame hot path.

viser's public setters cast every value, compare it with the stored one (a pose setter
spends half of its 50–60 µs in ``np.allclose``) and then queue one message. The renderer
keeps what it sent and only writes what changed, so those checks are repeated work; under
a class of students dragging at once they were a large share of the server's time. These
helpers store the value on the handle and queue the same message viser would, nothing else.
Values must already have viser's types (tuples of floats; float64 / uint8 arrays that the
caller never mutates afterwards). Should viser's internals differ from what is expected
here, they fall back to the public setter. :func:`frame_queued` reads viser's per-client
buffer the same way (for the sessions' back-pressure).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from viser import _messages


# viser turns every outgoing message into a dict by walking its dataclass fields and their
# type hints (``Message.as_serializable_dict``): ~20 µs for a pose message, a frame of a
# dragged arm sends ~10 of them per student. These subclasses build the same dict
# directly (their fields are plain floats already); viser skips "_"-named subclasses when
# it maps type names to classes, and the redundancy key is the parent's, so a newer pose
# still replaces an unsent older one whichever way it was queued.
def keep_shared(handle: Any, **arrays: np.ndarray) -> None:
    """Point a new handle's stored props at ``arrays`` instead of the private copies viser
    made of them (``AssignablePropsBase.__init__`` copies every array of every node). For
    a per-client mesh of shared geometry (a ghost arm, an ellipsoid's sphere) that copy is
    the largest part of a student's memory. Only read-only arrays equal to the copy are
    swapped in; viser replaces prop arrays on assignment, it never writes into them."""
    props = getattr(getattr(handle, "_impl", None), "props", None)
    for name, array in arrays.items():
        held = getattr(props, name, None)
        if (
            isinstance(held, np.ndarray)
            and isinstance(array, np.ndarray)
            and not array.flags.writeable
            and held.dtype == array.dtype
            and np.array_equal(held, array)
        ):
            setattr(props, name, array)


def kind(message: Any) -> str:
    """The viser type name of a queued message (a private subclass here: its parent's)."""
    cls = type(message)
    while cls.__name__.startswith("_") and cls.__base__ is not None:
        cls = cls.__base__
    return cls.__name__


def _direct(parent: type, field: str) -> Any:
    """A private dataclass subclass of viser's pose message ``parent`` (one tuple field
    ``field``) whose dict and redundancy key are built directly, as viser builds them."""
    type_name = parent.__name__

    def redundancy_key(self: Any) -> str:
        return f"scene:{self.name}:update:{type_name}"

    def as_serializable_dict(self: Any, binary_buffers: Any = None) -> dict[str, Any]:
        return {
            "name": self.name,
            field: getattr(self, field),
            "owner": self.owner,
            "type": type_name,
        }

    body = {"redundancy_key": redundancy_key, "as_serializable_dict": as_serializable_dict}
    return dataclasses.dataclass(type(f"_{type_name}", (parent,), body))


_Orientation = _direct(_messages.SetOrientationMessage, "wxyz")
_Position = _direct(_messages.SetPositionMessage, "position")


def _set_pose(handle: Any, field: str, value: tuple[float, ...], message: Any) -> None:
    """``setattr(handle, field, value)`` through ``message`` (:func:`set_wxyz`)."""
    try:
        impl = handle._impl
        queue = impl.api._queue_scene_message
        if impl.removed:
            raise AttributeError("removed")  # the public setter raises the proper error
        getattr(impl, field)[:] = value
    except AttributeError:
        setattr(handle, field, value)
        return
    queue(message(impl.name, tuple([float(v) for v in value])))


def set_wxyz(handle: Any, wxyz: tuple[float, float, float, float]) -> None:
    """``handle.wxyz = wxyz`` for a scene node whose orientation is known to have changed."""
    _set_pose(handle, "wxyz", wxyz, _Orientation)


def set_position(handle: Any, position: tuple[float, float, float]) -> None:
    """``handle.position = position`` for a scene node known to have moved."""
    _set_pose(handle, "position", position, _Position)


def set_prop(handle: Any, name: str, value: Any) -> None:
    """``setattr(handle, name, value)`` for a prop known to have changed (scene or GUI)."""
    try:
        impl = handle._impl
        props = impl.props
        if impl.removed or name not in handle._prop_hints:
            raise AttributeError(name)
        queue_update = handle._queue_update
        on_assigned = handle._on_prop_assigned
    except AttributeError:
        setattr(handle, name, value)
        return
    setattr(props, name, value)
    queue_update(name, value)
    on_assigned(name)


def frame_queued(client: Any) -> bool:
    """Whether a message queued for ``client`` still waits in viser's per-client buffer:
    its event-loop thread has not taken it into a frame yet (viser 1.1.1: the buffer's
    ``message_counter`` is past this connection's ``generator_cursors`` entry). These are
    viser's private attributes: a client without them (a test's fake, another viser
    version, a connection whose sender has not started) is never held back."""
    connection = getattr(client, "_websock_connection", None)
    get_buffer = getattr(connection, "get_message_buffer", None)
    if not callable(get_buffer):
        return False
    try:
        buffer = get_buffer()
    except Exception:  # noqa: BLE001 -- a private API: anything unexpected means "no"
        return False
    cursors = getattr(buffer, "generator_cursors", None)
    counter = getattr(buffer, "message_counter", None)
    if not isinstance(cursors, dict) or not isinstance(counter, int):
        return False
    cursor = cursors.get(getattr(connection, "client_id", None))
    return isinstance(cursor, int) and counter - 1 > cursor
