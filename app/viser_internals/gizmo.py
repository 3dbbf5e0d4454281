"""What the draggable target needs of viser's transform-controls handle beyond its public API.

The guard's fast path (:mod:`~jacobian_tutor.app.viser_internals.guard`) takes a drag
message off the socket before viser dispatches it; these helpers do for such a message what
viser's own handler does (check the node and its client scope, store the pose where viser's
drag-end event reads it, stamp the update time), and stop viser echoing a client-scoped
gizmo's drags to "the other clients" (it has none). viser 1.1.1's private ``_impl`` /
``_impl_aux`` / ``_owner_id``; every access is guarded so another viser only loses speed.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np


def drop_echo(handle: Any, scene: Any) -> None:
    """A client-scoped gizmo has no other viewer: viser's echo of every drag event to the
    other clients would only queue two messages that are then filtered out."""
    aux = getattr(handle, "_impl_aux", None)
    if aux is not None and getattr(scene, "_owner_id", "") != "":
        aux.sync_cb = None


def owns(handle: Any, name: str, owner: str) -> bool:
    """Whether a drag message naming ``name`` with viser's ``owner`` stamp is for this
    handle (a client-scoped one, not removed): what viser's owner-scoped handler checks."""
    impl = getattr(handle, "_impl", None)
    if impl is None or impl.removed or name != impl.name:
        return False
    scope = getattr(impl.api, "_owner_id", "")
    return scope != "" and owner == scope


def store_pose(handle: Any, wxyz: Sequence[float], position: Sequence[float]) -> None:
    """Store a dragged pose where viser's handler stores it (its drag-end event and
    ``handle.wxyz`` / ``handle.position`` read it)."""
    impl = handle._impl
    impl.wxyz = np.array(wxyz, dtype=float)
    impl.position = np.array(position, dtype=float)


def touch(handle: Any) -> None:
    """Stamp the handle's last update time, as viser's handler does for each drag."""
    aux = getattr(handle, "_impl_aux", None)
    if aux is not None:
        aux.last_updated = time.time()
