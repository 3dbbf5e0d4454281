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


@dataclasses.dataclass
class _Orientation(_messages.SetOrientationMessage):
    def redundancy_key(self) -> str:
        return f"scene:{self.name}:update:SetOrientationMessage"

    def as_serializable_dict(self, binary_buffers: Any = None) -> dict[str, Any]:
        return {
            "name": self.name,
            "wxyz": self.wxyz,
            "owner": self.owner,
            "type": "SetOrientationMessage",
        }


@dataclasses.dataclass
class _Position(_messages.SetPositionMessage):
    def redundancy_key(self) -> str:
        return f"scene:{self.name}:update:SetPositionMessage"

    def as_serializable_dict(self, binary_buffers: Any = None) -> dict[str, Any]:
        return {
            "name": self.name,
            "position": self.position,
            "owner": self.owner,
            "type": "SetPositionMessage",
        }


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
    w, x, y, z = wxyz
    queue(_Orientation(impl.name, (float(w), float(x), float(y), float(z))))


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
    x, y, z = position
    queue(_Position(impl.name, (float(x), float(y), float(z))))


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
