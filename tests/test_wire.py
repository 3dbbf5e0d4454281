"""``app/viser_internals/wire.py`` writes through viser's private attributes; these tests pin that it sends
exactly what viser's public setters send, for every kind of value the renderer writes.

Each case makes two identical nodes (or GUI elements), assigns the same new value to one
through the public setter and to the other through the fast path, and compares the queued
messages byte for byte (names/uuids aside) and the values the handles then report. Should a
viser release change its internals, these fail (and ``pyproject.toml`` pins ``viser<1.2``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import msgspec
import numpy as np
import pytest
import viser

from jacobian_tutor.app import sanitize
from jacobian_tutor.app.overlays import _colors
from jacobian_tutor.app.plots import plot_data, plot_series
from jacobian_tutor.app.viser_internals import wire
from jacobian_tutor.lessons.framework.view import Plot, Series

pytestmark = pytest.mark.timeout(60)


@pytest.fixture(scope="module")
def server() -> Any:
    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield s
    s.stop()


def recorded(server: Any, write: Callable[[], None]) -> list[Any]:
    """The messages ``write`` queues on ``server`` (scene and GUI alike)."""
    websock = server._websock_server
    queue = websock.queue_message
    got: list[Any] = []

    def record(message: Any) -> None:
        got.append(message)
        queue(message)

    websock.queue_message = record
    try:
        write()
    finally:
        del websock.queue_message  # back to the class's method
    return got


def wire_bytes(messages: list[Any], rename: dict[str, str]) -> list[bytes]:
    """Each message as it goes over the wire, with the second node's name/uuid renamed."""
    out = []
    for m in messages:
        d = m.as_serializable_dict()
        for key in ("name", "uuid"):
            if d.get(key) in rename:
                d[key] = rename[d[key]]
        out.append(msgspec.msgpack.encode(d))
    return out


def same_messages(
    server: Any, public: Callable[[], None], fast: Callable[[], None], a: Any, b: Any
) -> None:
    """``public`` (on ``a``) and ``fast`` (on ``b``) queue the same messages."""
    key = "name" if hasattr(a._impl, "name") else "uuid"  # scene nodes / GUI elements
    key_a, key_b = getattr(a._impl, key), getattr(b._impl, key)
    sent_public = recorded(server, public)
    sent_fast = recorded(server, fast)
    assert sent_public, "the public setter queued nothing: the case tests nothing"
    # The same kinds (the fast pose messages are private subclasses that build viser's
    # dict directly), the same bytes on the wire, the same redundancy keys in the buffer.
    assert all(isinstance(f, type(p)) for f, p in zip(sent_fast, sent_public, strict=True))
    assert wire_bytes(sent_fast, {key_b: key_a}) == wire_bytes(sent_public, {})
    keys = [m.redundancy_key().replace(key_b, key_a) for m in sent_fast]
    assert keys == [m.redundancy_key() for m in sent_public]


@pytest.mark.parametrize("numpy_floats", [False, True])
def test_pose_fast_path_sends_what_the_public_setters_send(server: Any, numpy_floats: bool) -> None:
    """Plain floats (what the renderer passes) and numpy floats alike."""
    a = server.scene.add_frame(f"/wire/pose_a_{numpy_floats}", show_axes=False)
    b = server.scene.add_frame(f"/wire/pose_b_{numpy_floats}", show_axes=False)
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    quat = tuple(sanitize.wxyz(R).tolist())
    position: tuple[Any, ...] = (0.1, -0.2, 0.3)
    if numpy_floats:
        quat, position = tuple(sanitize.wxyz(R)), tuple(np.array(position))

    def public() -> None:
        a.wxyz = quat
        a.position = position

    def fast() -> None:
        wire.set_wxyz(b, quat)
        wire.set_position(b, position)

    same_messages(server, public, fast, a, b)
    np.testing.assert_array_equal(b.wxyz, a.wxyz)
    np.testing.assert_array_equal(b.position, a.position)


@pytest.mark.parametrize("kind", ["arrows", "segments", "points", "mesh"])
def test_scene_prop_fast_path_sends_what_the_public_setter_sends(server: Any, kind: str) -> None:
    """The props the overlays write, in the types the renderer passes."""
    seg = sanitize.segments(np.array([[0.0, 0.0, 0.0], [0.5, 0.2, 0.0], [0.7, 0.4, 0.1]]))
    arrow = sanitize.arrow([0.0, 0.0, 0.0], [0.3, 0.1, 0.2])
    cloud = sanitize.points3(np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]))
    assert seg is not None and arrow is not None and cloud is not None
    green = _colors(sanitize.rgb8((0, 200, 0)))
    make: dict[str, Callable[[str], Any]] = {
        "arrows": lambda p: server.scene.add_arrows(p, arrow * 0.5, _colors((9, 9, 9))),
        "segments": lambda p: server.scene.add_line_segments(p, seg * 0.5, _colors((9, 9, 9))),
        "points": lambda p: server.scene.add_point_cloud(
            p, cloud * 0.5, _colors((9, 9, 9)), point_size=0.01, precision="float32"
        ),
        "mesh": lambda p: server.scene.add_mesh_simple(
            p, np.eye(3), np.array([[0, 1, 2]]), color=(9, 9, 9), opacity=0.5
        ),
    }
    values: dict[str, dict[str, Any]] = {
        "arrows": {"points": arrow, "colors": green},
        "segments": {"points": seg, "colors": green, "thickness": 3.0},
        "points": {"points": cloud, "colors": green, "point_size": 0.04},
        "mesh": {"scale": (0.2, 0.1, 0.05), "color": (0, 200, 0), "opacity": 0.3},
    }[kind]
    a, b = make[kind](f"/wire/{kind}_a"), make[kind](f"/wire/{kind}_b")

    def public() -> None:
        for prop, value in values.items():
            setattr(a, prop, value)

    def fast() -> None:
        for prop, value in values.items():
            wire.set_prop(b, prop, value)

    same_messages(server, public, fast, a, b)
    for prop in values:
        np.testing.assert_array_equal(np.asarray(getattr(b, prop)), np.asarray(getattr(a, prop)))


def test_plot_data_fast_path_sends_what_the_public_setter_sends(server: Any) -> None:
    def plot(n: int) -> Plot:
        return Plot("sigma", "σ", "t", np.arange(n) * 0.1, (Series("s1", np.arange(n) + 1.0),))

    first, later = plot_data(plot(2)), plot_data(plot(3))
    series = plot_series(plot(2))
    a, b = server.gui.add_uplot(first, series), server.gui.add_uplot(first, series)

    def public() -> None:
        a.data = later

    def fast() -> None:
        wire.set_prop(b, "data", later)

    same_messages(server, public, fast, a, b)
    for xa, xb in zip(a.data, b.data, strict=True):
        np.testing.assert_array_equal(xb, xa)


def test_fast_path_on_a_removed_node_raises_like_the_public_setter(server: Any) -> None:
    node = server.scene.add_frame("/wire/gone", show_axes=False)
    node.remove()
    with pytest.raises(Exception) as public:
        node.position = (1.0, 2.0, 3.0)
    with pytest.raises(type(public.value)):
        wire.set_position(node, (1.0, 2.0, 3.0))


def test_per_client_meshes_keep_the_shared_arrays(server: Any) -> None:
    """viser copies a new node's arrays; a ghost arm's meshes and an ellipsoid's sphere are
    pointed back at the shared read-only arrays (one copy per process, not per student),
    and the node still sends and updates as before."""
    from jacobian_tutor.app.arms import ghost_drawer
    from jacobian_tutor.app.meshes import geometry_parts
    from jacobian_tutor.lessons.robots import load

    robot = load("planar2")
    ghost = ghost_drawer(server.scene, robot, "wire-ghost", (0.5, 0.5, 0.9), 0.4)
    parts = geometry_parts("planar2", robot.link_lengths)
    assert ghost.meshes and len(ghost.meshes) == len(parts)
    for handle, part in zip(ghost.meshes, parts, strict=True):
        assert handle._impl.props.vertices is part.vertices
        assert handle._impl.props.faces is part.faces
        np.testing.assert_array_equal(handle.vertices, part.vertices)
    ghost.draw(robot.neutral() + 0.3)  # poses still go out
    # A writeable (caller-owned) or different array is never swapped in.
    mesh = server.scene.add_mesh_simple("/wire/own_mesh", np.eye(3), np.array([[0, 1, 2]]))
    copy = mesh._impl.props.vertices
    mine = np.eye(3, dtype=np.float32)
    wire.keep_shared(mesh, vertices=mine)
    assert mesh._impl.props.vertices is copy
    other = np.zeros((3, 3), dtype=np.float32)
    other.flags.writeable = False
    wire.keep_shared(mesh, vertices=other)
    assert mesh._impl.props.vertices is copy
    mine.flags.writeable = False
    wire.keep_shared(mesh, vertices=mine)
    assert mesh._impl.props.vertices is mine
