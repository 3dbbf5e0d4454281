"""Cheap writes of values the renderer has already diffed: the per-frame hot path.

viser's public setters cast every value, compare it with the stored one (a pose setter
spends half of its 50–60 µs in ``np.allclose``) and then queue one message. The renderer
keeps what it sent and only writes what changed, so those checks are repeated work; under
a class of students dragging at once they were a large share of the server's time. These
helpers store the value on the handle and queue the same message viser would, nothing else.
Values must already have viser's types (tuples of floats; float64 / uint8 arrays that the
caller never mutates afterwards). Should viser's internals differ from what is expected
here, they fall back to the public setter.
"""

from __future__ import annotations

from typing import Any

from viser import _messages


def set_wxyz(handle: Any, wxyz: tuple[float, float, float, float]) -> None:
    """``handle.wxyz = wxyz`` for a scene node whose orientation is known to have changed."""
    try:
        impl = handle._impl
        queue = impl.api._queue_scene_message
        if impl.removed:
            raise AttributeError("removed")  # the public setter raises the proper error
        impl.wxyz[:] = wxyz
    except AttributeError:
        handle.wxyz = wxyz
        return
    queue(_messages.SetOrientationMessage(impl.name, wxyz))


def set_position(handle: Any, position: tuple[float, float, float]) -> None:
    """``handle.position = position`` for a scene node known to have moved."""
    try:
        impl = handle._impl
        queue = impl.api._queue_scene_message
        if impl.removed:
            raise AttributeError("removed")
        impl.position[:] = position
    except AttributeError:
        handle.position = position
        return
    queue(_messages.SetPositionMessage(impl.name, position))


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
