"""Back-pressure per student: a step waits while the student's previous frame still sits
unsent in viser's per-client buffer (the inputs are kept), at most ``HOLD_MAX``; a client
without viser's private buffer attributes (a fake, another viser version) steps as before.

The buffer is a fake with viser 1.1.1's attribute names; the last test checks those names
against a real viser connection.
"""

from __future__ import annotations

import asyncio
import threading
import time
from types import SimpleNamespace
from typing import Any

import msgspec
import pytest
import viser
import websockets
from test_sim_budget import timed_session
from wsclient import CAMERA

from jacobian_tutor.app.mailbox import ControlSet
from jacobian_tutor.app.pacing import HOLD_MAX, HOLD_POLL, MAX_DT, SIM_BUDGET
from jacobian_tutor.app.viser_internals.wire import frame_queued

pytestmark = pytest.mark.timeout(60)


class FakeBuffer:
    """viser's per-client message buffer as far as :func:`frame_queued` reads it."""

    def __init__(self, client_id: int) -> None:
        self.client_id = client_id
        self.message_counter = 10
        self.generator_cursors = {client_id: 9}  # everything taken

    def queue(self) -> None:
        """A frame is pushed and not taken yet."""
        self.message_counter += 3

    def take(self) -> None:
        """viser's event loop takes everything into a frame."""
        self.generator_cursors[self.client_id] = self.message_counter - 1


def with_buffer(client: Any, buffer: FakeBuffer) -> None:
    client._websock_connection = SimpleNamespace(
        client_id=buffer.client_id, get_message_buffer=lambda: buffer
    )


@pytest.fixture
def session():
    with timed_session() as (s, client, scheduler):  # built: no buffer yet, so not held
        assert s.lesson is not None
        yield s, client, scheduler


def test_a_queued_frame_holds_the_step_and_keeps_the_inputs(session):
    s, client, _ = session
    buffer = FakeBuffer(client_id=7)
    with_buffer(client, buffer)
    buffer.queue()
    steps, kp = s.steps, s.lesson.kp
    s.control("kp", kp + 1.0)
    assert s.step(10.0) == pytest.approx(10.0 + HOLD_POLL)
    assert s.step(10.004) == pytest.approx(10.004 + HOLD_POLL)
    assert (s.steps, s.pacing.holds) == (steps, 2)  # nothing computed
    assert s.lesson.kp == kp  # not applied
    assert s.mailbox.waiting() == [ControlSet("kp", kp + 1.0)]  # kept for the frame that runs
    buffer.take()
    s.step(10.008)
    assert s.steps == steps + 1
    assert s.lesson.kp == kp + 1.0
    assert s.mailbox.waiting() == []
    assert s.pacing.pressure > 0.0  # that frame had to wait


def test_the_hold_ends_after_hold_max(session):
    s, client, _ = session
    buffer = FakeBuffer(client_id=3)
    with_buffer(client, buffer)
    buffer.queue()  # and never taken: a stuck connection
    kp = s.lesson.kp
    s.control("kp", kp + 2.0)
    assert s.step(20.0) == pytest.approx(20.0 + HOLD_POLL)
    assert s.step(20.0 + HOLD_MAX / 2) is not None
    assert s.lesson.kp == kp
    s.step(20.0 + HOLD_MAX)  # the cap: it steps anyway
    assert s.lesson.kp == kp + 2.0
    s.control("kp", kp)
    assert s.step(20.0 + HOLD_MAX + 0.01) == pytest.approx(20.0 + HOLD_MAX + 0.01 + HOLD_POLL)
    assert s.lesson.kp == kp + 2.0  # a new hold started from there


def test_a_client_without_viser_internals_steps_normally(session):
    s, client, _ = session
    assert not hasattr(client, "_websock_connection")
    assert not frame_queued(client)
    steps, kp = s.steps, s.lesson.kp
    s.control("kp", kp + 1.0)
    s.step(30.0)
    assert (s.steps, s.pacing.holds, s.lesson.kp) == (steps + 1, 0, kp + 1.0)
    assert s.pacing.pressure == 0.0
    # other shapes of "not viser 1.1.1's buffer" are never held either
    buffer = FakeBuffer(client_id=1)
    buffer.queue()
    cases = [
        SimpleNamespace(_websock_connection=SimpleNamespace()),
        SimpleNamespace(_websock_connection=SimpleNamespace(client_id=1, get_message_buffer=1)),
        SimpleNamespace(
            _websock_connection=SimpleNamespace(client_id=1, get_message_buffer=lambda: 1 / 0)
        ),
        SimpleNamespace(
            _websock_connection=SimpleNamespace(
                client_id=1, get_message_buffer=lambda: SimpleNamespace(message_counter=5)
            )
        ),
        # the sender of this connection has not started (no cursor of its own)
        SimpleNamespace(
            _websock_connection=SimpleNamespace(client_id=2, get_message_buffer=lambda: buffer)
        ),
    ]
    assert [frame_queued(c) for c in cases] == [False] * len(cases)
    assert frame_queued(
        SimpleNamespace(
            _websock_connection=SimpleNamespace(client_id=1, get_message_buffer=lambda: buffer)
        )
    )


def test_a_closed_session_returns_none(session):
    s, client, _ = session
    buffer = FakeBuffer(client_id=4)
    with_buffer(client, buffer)
    buffer.queue()
    s.control("kp", 1.0)
    s.close()
    assert s.step(40.0) is None
    buffer.take()
    assert s.step(40.1) is None
    assert s.pacing.holds == 0


def test_held_frames_count_as_load_for_the_budget(session):
    """Held steps are cheap and start on time, so the scheduler's load falls while the
    server is as full: a student whose frames wait is budgeted as loaded."""
    s, client, scheduler = session
    s.pacing.sim_cost = 0.03  # 30 ms of CPU per simulated second
    scheduler.load = 0.0
    free = s.pacing.sim_dt_limit()
    assert free == MAX_DT  # 4 ms buys more than MAX_DT
    buffer = FakeBuffer(client_id=5)
    with_buffer(client, buffer)
    for k in range(20):  # every frame held first
        buffer.queue()
        s.step(50.0 + k * 0.1)
        buffer.take()
        s.step(50.0 + k * 0.1 + HOLD_POLL)
    assert s.pacing.pressure > 0.95
    assert s.pacing.load() == pytest.approx(s.pacing.pressure)
    idle, loaded = SIM_BUDGET
    assert s.pacing.sim_dt_limit() == pytest.approx(
        idle * (loaded / idle) ** s.pacing.pressure / 0.03
    )
    assert s.pacing.sim_dt_limit() < 0.3 * free  # about the fully loaded budget (10 ms)
    for k in range(20):  # frames taken at once: the pressure fades
        s.step(60.0 + k * 0.1)
    assert s.pacing.pressure < 0.05
    assert s.pacing.sim_dt_limit() > 0.8 * free
    scheduler.load = 1.0  # the scheduler's own load still counts
    assert s.pacing.load() == 1.0


def test_frame_queued_reads_a_real_viser_connection():
    """The private names are viser 1.1.1's: a message queued for a connected client is
    queued until viser's event loop sends it."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    connected: list[Any] = []
    arrived = threading.Event()
    server.on_client_connect(lambda c: (connected.append(c), arrived.set()))
    seen: list[tuple[bool, bool]] = []

    async def run() -> None:
        url = f"ws://127.0.0.1:{server.get_port()}"
        protocol = websockets.Subprotocol(f"viser-v{viser.__version__}")
        async with websockets.connect(url, subprotocols=[protocol], max_size=None) as ws:
            await ws.send(msgspec.msgpack.encode(CAMERA))
            reader = asyncio.create_task(_drain(ws))
            assert await asyncio.to_thread(arrived.wait, 10.0)
            client = connected[0]

            def push() -> None:
                deadline = time.monotonic() + 10.0
                while frame_queued(client) and time.monotonic() < deadline:
                    time.sleep(0.01)  # the connection's own first messages
                for k in range(3):
                    before = frame_queued(client)
                    client.scene.add_frame(f"/probe{k}")
                    seen.append((before, frame_queued(client)))
                    while frame_queued(client) and time.monotonic() < deadline:
                        time.sleep(0.005)

            await asyncio.to_thread(push)
            reader.cancel()

    try:
        asyncio.run(run())
    finally:
        server.stop()
    assert seen == [(False, True)] * 3


async def _drain(ws: Any) -> None:
    while True:
        await ws.recv()
