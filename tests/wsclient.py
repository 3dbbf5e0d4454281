"""A raw viser websocket client for tests and load benchmarks (no browser, asyncio).

Speaks viser's wire protocol directly (see ``viser/infra/_infra.py``):

- subprotocol ``viser-v<viser.__version__>`` (an exact match, else close code 1002);
- server → client frames: ``[u64 inner length][u64 compressed length]
  [zstd(msgpack {"messages": [...], "binaryBufferLengths": [...]})][padding][buffers]``,
  numpy arrays replaced by ``{"__binary_index": i, "dtype": ...}`` placeholders that point
  into the 8-byte-aligned binary buffers after the compressed part;
- client → server frames: one plain msgpack dict with a ``"type"``.

The first message must be a ``ViewerCameraMessage`` (the server registers the client only
then). Example::

    client = await TutorClient.connect(port)
    await client.wait_for(lambda c: c.find_gui("q1 [°]") is not None)
    await client.set_slider("q1 [°]", 30.0)
    await client.drag_target((0.5, 0.5, 0.0))
    await client.close()
"""

from __future__ import annotations

import asyncio
import contextlib
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import msgpack
import numpy as np
import viser
import websockets
import zstandard

CAMERA = {
    "type": "ViewerCameraMessage",
    "wxyz": (1.0, 0.0, 0.0, 0.0),
    "position": (2.0, -2.0, 2.0),
    "fov": 0.9,
    "near": 0.01,
    "far": 100.0,
    "image_height": 720,
    "image_width": 1280,
    "look_at": (0.0, 0.0, 0.0),
    "up_direction": (0.0, 0.0, 1.0),
}


@dataclass
class GuiElement:
    """A GUI element as the client knows it."""

    uuid: str
    type: str
    container: str
    props: dict[str, Any]
    value: Any = None

    @property
    def label(self) -> str | None:
        return self.props.get("label")


@dataclass
class SceneNode:
    """One scope's variant of a scene node (owner "" = shared)."""

    name: str
    owner: str
    type: str
    props: dict[str, Any]
    position: tuple[float, ...] = (0.0, 0.0, 0.0)
    wxyz: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0)
    visible: bool = True


@dataclass
class Stats:
    """Traffic counters."""

    frames: int = 0
    bytes: int = 0
    messages: int = 0
    by_type: dict[str, int] = field(default_factory=dict)
    first_frame_at: float | None = None


def decode_frame(frame: bytes) -> list[dict[str, Any]]:
    """The messages of one server → client frame, with numpy arrays resolved."""
    inner_len = int.from_bytes(frame[0:8], "little")
    compressed_len = int.from_bytes(frame[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(
        frame[16 : 16 + compressed_len], max_output_size=inner_len
    )
    payload = msgpack.unpackb(inner, raw=False, strict_map_key=False)
    buffers: list[memoryview] = []
    offset = 16 + compressed_len
    view = memoryview(frame)
    for length in payload.get("binaryBufferLengths", ()):
        offset += (8 - offset % 8) % 8
        buffers.append(view[offset : offset + length])
        offset += length
    return [_resolve(m, buffers) for m in payload["messages"]]


def _resolve(obj: Any, buffers: list[memoryview]) -> Any:
    if isinstance(obj, dict):
        if "__binary_index" in obj and "dtype" in obj:
            return np.frombuffer(buffers[obj["__binary_index"]], dtype=np.dtype(obj["dtype"]))
        return {k: _resolve(v, buffers) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_resolve(v, buffers) for v in obj]
    return obj


class TutorClient:
    """One simulated browser: keeps the GUI and scene state the server sent it."""

    def __init__(self, websocket: Any) -> None:
        self.ws = websocket
        self.gui: dict[str, GuiElement] = {}
        self.nodes: dict[tuple[str, str], SceneNode] = {}
        self.notifications: dict[str, dict[str, Any]] = {}
        self.all_notifications: list[dict[str, Any]] = []
        self.theme: dict[str, Any] = {}
        self.scripts: list[str] = []  # RunJavascriptMessage sources, in order
        self.downloads: dict[str, dict[str, Any]] = {}  # transfer uuid -> start + "content"
        self.stats = Stats()
        self.pose_updates: dict[str, int] = {}  # node name -> pose messages received
        self.closed = asyncio.Event()
        self.close_code: int | None = None
        self._changed = asyncio.Condition()
        self._reader = asyncio.create_task(self._read())
        self.connected_at = time.perf_counter()

    @classmethod
    async def connect(
        cls, port: int, host: str = "127.0.0.1", subprotocol: str | None = None
    ) -> TutorClient:
        """Open a websocket to ``ws://host:port`` and send the first camera message."""
        protocol = subprotocol or f"viser-v{viser.__version__}"
        ws = await websockets.connect(
            f"ws://{host}:{port}",
            subprotocols=[protocol],
            max_size=None,  # type: ignore[list-item]
        )
        client = cls(ws)
        await client.send(CAMERA)
        return client

    # -- sending ---------------------------------------------------------------------------
    async def send(self, message: dict[str, Any]) -> None:
        """Send one client → server message (a dict with a ``type``)."""
        await self.ws.send(msgpack.packb(message, use_bin_type=True))

    async def send_raw(self, data: bytes) -> None:
        """Send arbitrary bytes (for malformed-input tests)."""
        await self.ws.send(data)

    async def set_value(self, label: str, value: Any) -> None:
        """Set a GUI input by label, as the browser does when a student changes it."""
        element = self.gui_by_label(label)
        element.value = value
        await self.send(
            {"type": "GuiUpdateMessage", "uuid": element.uuid, "updates": {"value": value}}
        )

    async def set_slider(self, label: str, value: float) -> None:
        await self.set_value(label, float(value))

    async def click(self, label: str) -> None:
        """Click a button by label."""
        element = self.gui_by_label(label)
        await self.send(
            {"type": "GuiUpdateMessage", "uuid": element.uuid, "updates": {"value": True}}
        )

    async def drag_target(
        self,
        position: Sequence[float],
        wxyz: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
        name: str = "/target",
        steps: int = 1,
    ) -> None:
        """Drag a transform gizmo to a pose: drag start, ``steps`` updates, drag end."""
        node = self.node(name)
        owner = node.owner if node is not None else ""
        await self.send({"type": "TransformControlsDragStartMessage", "name": name, "owner": owner})
        start = np.asarray(node.position if node is not None else position, dtype=float)
        for k in range(1, steps + 1):
            p = start + (np.asarray(position, dtype=float) - start) * k / steps
            await self.send(
                {
                    "type": "TransformControlsUpdateMessage",
                    "name": name,
                    "wxyz": tuple(float(x) for x in wxyz),
                    "position": tuple(float(x) for x in p),
                    "owner": owner,
                }
            )
        await self.send({"type": "TransformControlsDragEndMessage", "name": name, "owner": owner})

    # -- reading state --------------------------------------------------------------------
    def find_gui(self, label: str, type: str | None = None) -> GuiElement | None:
        """The first GUI element with ``label`` (and message ``type``), or None."""
        for element in self.gui.values():
            if element.label == label and (type is None or element.type == type):
                return element
        return None

    def gui_by_label(self, label: str) -> GuiElement:
        element = self.find_gui(label)
        if element is None:
            labels = sorted(str(e.label) for e in self.gui.values() if e.label)
            raise KeyError(f"no GUI element {label!r}; have {labels}")
        return element

    def markdown(self) -> str:
        """All markdown text in the panel, joined."""
        return "\n".join(
            str(e.props.get("_markdown", ""))
            for e in self.gui.values()
            if e.type == "GuiMarkdownMessage"
        )

    def node(self, name: str) -> SceneNode | None:
        """The variant of ``name`` this client shows: its own if any, else the shared one."""
        own = [n for (owner, nm), n in self.nodes.items() if nm == name and owner != ""]
        return own[0] if own else self.nodes.get(("", name))

    def pose(self, name: str) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
        """``(position, wxyz)`` of the node this client shows under ``name``."""
        node = self.node(name)
        return None if node is None else (node.position, node.wxyz)

    def poses(self, prefix: str) -> dict[str, tuple[tuple[float, ...], tuple[float, ...]]]:
        """Effective poses of every node whose name starts with ``prefix``."""
        names = {nm for (_, nm) in self.nodes if nm.startswith(prefix)}
        return {nm: p for nm in sorted(names) if (p := self.pose(nm)) is not None}

    async def wait_for(
        self, predicate: Callable[[TutorClient], bool], timeout: float = 10.0
    ) -> None:
        """Wait until ``predicate(self)`` holds (checked after every frame)."""

        async def waiter() -> None:
            async with self._changed:
                await self._changed.wait_for(lambda: predicate(self) or self.closed.is_set())

        await asyncio.wait_for(waiter(), timeout)
        if not predicate(self):
            raise ConnectionError(f"connection closed (code {self.close_code}) before condition")

    async def close(self) -> None:
        """Close the websocket and stop reading."""
        await self.ws.close()
        self._reader.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await self._reader

    # -- receiving ------------------------------------------------------------------------
    async def _read(self) -> None:
        try:
            async for frame in self.ws:
                if isinstance(frame, str):
                    continue
                self.stats.frames += 1
                self.stats.bytes += len(frame)
                if self.stats.first_frame_at is None:
                    self.stats.first_frame_at = time.perf_counter()
                for message in decode_frame(frame):
                    self._apply(message)
                async with self._changed:
                    self._changed.notify_all()
        except websockets.ConnectionClosed:
            pass
        finally:
            self.close_code = self.ws.close_code
            self.closed.set()
            async with self._changed:
                self._changed.notify_all()

    def _apply(self, m: dict[str, Any]) -> None:
        kind = m.get("type", "")
        self.stats.messages += 1
        self.stats.by_type[kind] = self.stats.by_type.get(kind, 0) + 1
        handler = _HANDLERS.get(kind)
        if handler is not None:
            handler(self, m)
        elif "props" in m and "uuid" in m and kind.startswith("Gui"):
            self.gui[m["uuid"]] = GuiElement(
                m["uuid"], kind, m.get("container_uuid", ""), dict(m["props"]), m.get("value")
            )
        elif "props" in m and "name" in m:
            key = (m.get("owner", ""), m["name"])
            self.nodes[key] = SceneNode(m["name"], key[0], kind, dict(m["props"]))

    def _gui_update(self, m: dict[str, Any]) -> None:
        element = self.gui.get(m["uuid"])
        if element is None:
            return
        for k, v in m["updates"].items():
            if k == "value":
                element.value = v
            else:
                element.props[k] = v

    def _gui_remove(self, m: dict[str, Any]) -> None:
        gone = {m["uuid"]}
        while True:  # a removed container takes its children with it
            more = {u for u, e in self.gui.items() if e.container in gone and u not in gone}
            if not more:
                break
            gone |= more
        for uuid in gone:
            self.gui.pop(uuid, None)

    def _node_for(self, m: dict[str, Any]) -> SceneNode | None:
        return self.nodes.get((m.get("owner", ""), m["name"]))

    def _set_pose(self, m: dict[str, Any]) -> None:
        node = self._node_for(m)
        if node is None:
            return
        if "position" in m:
            node.position = tuple(m["position"])
        if "wxyz" in m:
            node.wxyz = tuple(m["wxyz"])
        self.pose_updates[m["name"]] = self.pose_updates.get(m["name"], 0) + 1

    def _node_update(self, m: dict[str, Any]) -> None:
        node = self._node_for(m)
        if node is not None:
            node.props.update(m["updates"])

    def _remove_node(self, m: dict[str, Any]) -> None:
        self.nodes.pop((m.get("owner", ""), m["name"]), None)

    def _visibility(self, m: dict[str, Any]) -> None:
        node = self._node_for(m)
        if node is not None:
            node.visible = bool(m["visible"])

    def _download(self, m: dict[str, Any]) -> None:
        if m["type"] == "FileTransferStartDownload":
            self.downloads[m["transfer_uuid"]] = {**m, "content": b""}
        elif m["transfer_uuid"] in self.downloads:
            self.downloads[m["transfer_uuid"]]["content"] += bytes(m["content"])

    def _notification(self, m: dict[str, Any]) -> None:
        self.notifications[m["uuid"]] = dict(m["props"])
        self.all_notifications.append(dict(m["props"]))


_HANDLERS: dict[str, Callable[[TutorClient, dict[str, Any]], None]] = {
    "GuiUpdateMessage": TutorClient._gui_update,
    "GuiRemoveMessage": TutorClient._gui_remove,
    "SetPositionMessage": TutorClient._set_pose,
    "SetOrientationMessage": TutorClient._set_pose,
    "SceneNodeUpdateMessage": TutorClient._node_update,
    "RemoveSceneNodeMessage": TutorClient._remove_node,
    "SetSceneNodeVisibilityMessage": TutorClient._visibility,
    "NotificationShowMessage": TutorClient._notification,
    "NotificationUpdateMessage": TutorClient._notification,
    "RemoveNotificationMessage": lambda c, m: c.notifications.pop(m["uuid"], None),  # type: ignore[dict-item]
    "ThemeConfigurationMessage": lambda c, m: c.theme.update(m),  # type: ignore[dict-item]
    "RunJavascriptMessage": lambda c, m: c.scripts.append(m["source"]),  # type: ignore[dict-item]
    "FileTransferStartDownload": TutorClient._download,
    "FileTransferPart": TutorClient._download,
}
