"""The shared scene reaches a class connection only once its code is accepted (issue 20).

Before :class:`~jacobian_tutor.app.viser_internals.scene_gate.SceneGate`, viser replayed its
broadcast buffer (the grid and every loaded robot's meshes) to each new websocket at once:
a stranger who never typed a code got 4 shared meshes of planar2 here (55.8 kB; 4 MB with
Panda and UR5 loaded) and the server held that for every such socket.
"""

from __future__ import annotations

import asyncio
import contextlib
from types import SimpleNamespace

import pytest
from test_classroom import CODE, TEACHER, has_lesson, join
from wsclient import TutorClient

from jacobian_tutor.app.classroom import ClassConfig
from jacobian_tutor.app.progress import ProgressStore
from jacobian_tutor.app.server import TutorServer
from jacobian_tutor.app.viser_internals.scene_gate import SceneGate

pytestmark = pytest.mark.timeout(240)
SCENE_TYPES = ("MeshMessage", "GridMessage", "FrameMessage")  # what server.scene holds


def shared_meshes(client: TutorClient, robot: str) -> list[str]:
    """The shared (owner "") mesh nodes of ``robot`` the client was sent."""
    return [
        name
        for (owner, name), node in client.nodes.items()
        if owner == "" and node.type == "MeshMessage" and name.startswith(f"/robots/{robot}/")
    ]


@pytest.fixture
def classroom(tmp_path):
    config = ClassConfig(ProgressStore(tmp_path / "p.sqlite3"), CODE, TEACHER, ask_name=True)
    server = TutorServer("127.0.0.1", 0, "jacobian-2dof", "planar2", config=config)
    server.start()
    assert server.shared is not None
    for robot in ("planar2", "panda"):  # in the broadcast buffer before anyone connects
        server.shared.ensure(robot)  # (the Panda's meshes: a replay that takes a while)
    yield server
    server.stop()


def test_a_stranger_gets_the_join_form_and_no_scene(classroom):
    """A raw client that never joins gets the join form, the theme and no scene message;
    once it joins it gets the robot's shared meshes before its lesson (and its own arm);
    so does the instructor's dashboard; a closed stranger leaves nothing waiting."""

    buffer = classroom.server._websock_server._broadcast_buffer  # viser's, read only
    panda_meshes = sum(
        type(m).__name__ == "MeshMessage" and m.name.startswith("/robots/panda/")
        for m in list(buffer.message_from_id.values())
    )

    async def scenario():
        stranger = await TutorClient.connect(classroom.port)
        await stranger.wait_for(lambda c: c.find_gui("Your name") is not None, timeout=30)
        await asyncio.sleep(1.0)  # what would follow the form has had time to come
        assert not any(stranger.stats.by_type.get(t) for t in SCENE_TYPES), stranger.stats.by_type
        assert stranger.theme.get("show_share_button") is False  # sent to it, not shared
        assert classroom.gate is not None and classroom.gate.waiting == 1
        assert buffer.generator_cursors == {}  # waiting, it holds back no garbage collection

        ada = await join(classroom.port, CODE, "Ada")
        await ada.wait_for(has_lesson, timeout=60)
        # The whole scene came first (the lesson is built once its replay is out), as it
        # did when the scene came at connect; the Panda's meshes are the replay's last.
        # (On loopback the replay is quick either way: the order itself is pinned by
        # test_the_lesson_is_built_after_the_replay_is_sent.)
        assert len(shared_meshes(ada, "planar2")) == 4
        assert len(shared_meshes(ada, "panda")) == panda_meshes > 0
        assert ada.nodes[("", "/grid")].type == "GridMessage"
        own = [n for (owner, name), n in ada.nodes.items() if owner and name == "/robots/planar2"]
        assert own and own[0].visible  # the student's own arm, over the hidden shared root
        assert ada.stats.by_type.get("ReplayDoneMessage") == 2  # at the form, after the scene

        teacher = await join(classroom.port, TEACHER, "")
        await teacher.wait_for(lambda c: c.find_gui("Download progress (CSV)") is not None, 60)
        await teacher.wait_for(lambda c: len(shared_meshes(c, "planar2")) >= 4, timeout=30)

        assert not any(stranger.stats.by_type.get(t) for t in SCENE_TYPES)
        assert classroom.gate.waiting == 1
        await stranger.close()
        for client in (ada, teacher):
            await client.close()
        for _ in range(50):
            if classroom.gate.waiting == 0:
                break
            await asyncio.sleep(0.1)
        assert classroom.gate.waiting == 0

    asyncio.run(scenario())


def test_a_local_tutor_is_not_gated(tmp_path):
    """Without a class (no join form) the scene comes at once, as before."""
    server = TutorServer("127.0.0.1", 0, "jacobian-2dof", "planar2")
    server.start()

    async def scenario():
        client = await TutorClient.connect(server.port)
        await client.wait_for(lambda c: len(shared_meshes(c, "planar2")) >= 4, timeout=60)
        await client.close()

    try:
        assert server.gate is None
        asyncio.run(scenario())
    finally:
        server.stop()


class _Buffer:
    """viser's broadcast buffer as the gate sees it: a backlog of two windows, the
    end-of-replay marker after it, then nothing live."""

    def window_generator(self, client_id: int, backlog_done_message=None):
        async def windows():
            yield ["grid"]
            yield ["mesh", backlog_done_message]
            await asyncio.Event().wait()  # live: nothing more comes

        return windows()


def test_the_lesson_is_built_after_the_replay_is_sent():
    """A waiting client gets only the marker; once opened, the replay; what the admission
    builds (``then``) runs only after the replay's last window went to the socket (viser
    asks for the next window after sending one), never before, and once."""
    marker = object()

    async def scenario() -> None:
        buffer = _Buffer()
        websock = SimpleNamespace(
            _broadcast_buffer=buffer, _background_event_loop=asyncio.get_running_loop()
        )
        gate = SceneGate(SimpleNamespace(_websock_server=websock), lambda client_id: False)
        windows = buffer.window_generator(7, backlog_done_message=marker)
        assert await windows.__anext__() == [marker]  # the form's page ends its reconnect
        built: list[str] = []
        nothing = asyncio.ensure_future(windows.__anext__())
        await asyncio.sleep(0.05)
        assert not nothing.done() and gate.waiting == 1  # no scene before admission
        gate.open(7, lambda: built.append("lesson"))
        assert await asyncio.wait_for(nothing, 5) == ["grid"]
        assert await windows.__anext__() == ["mesh", marker]
        assert built == []  # handed to viser, not yet sent
        live = asyncio.ensure_future(windows.__anext__())  # viser sent it: asks for more
        await asyncio.sleep(0.05)
        assert built == ["lesson"] and gate.waiting == 0
        live.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await live
        await windows.aclose()

    asyncio.run(scenario())
