"""Raw websocket clients against the real server: isolation, bad input, freeing sessions."""

from __future__ import annotations

import asyncio
import gc
import math
import re
import subprocess
import sys
import time
import urllib.request
import weakref
from pathlib import Path

import numpy as np
import pytest
from app_fixtures import FixtureLesson
from wsclient import TutorClient

from jacobian_tutor.app.meshes import joint_paths
from jacobian_tutor.app.server import TutorServer
from jacobian_tutor.lessons.catalog import Registry

pytestmark = pytest.mark.timeout(90)

ARM = "/robots/planar2"
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def tutor():
    server = TutorServer(
        "127.0.0.1", 0, "app-fixture", "planar2", Registry(extra_classes=[FixtureLesson])
    )
    server.start()
    yield server
    server.stop()


def run(coro):
    return asyncio.run(coro)


async def ready(port: int) -> TutorClient:
    """A connected client whose panel and arm have arrived."""
    client = await TutorClient.connect(port)
    await client.wait_for(
        lambda c: (
            c.find_gui("q1 [°]") is not None
            and c.node(f"{ARM}/j1/j2") is not None
            and c.node(f"{ARM}/j1/j2").owner != ""
        ),
        timeout=30,
    )
    return client


async def settle(seconds: float = 0.4) -> None:
    await asyncio.sleep(seconds)


def arm_poses(client: TutorClient):
    return {k: v for k, v in client.poses(ARM).items() if k.count("/") <= 4}


def test_two_students_are_isolated(tutor):
    """A slider move and a target drag by one student move that student's arm only."""

    async def scenario():
        a, b = await ready(tutor.port), await ready(tutor.port)
        await settle()
        a0, b0 = arm_poses(a), arm_poses(b)
        b_slider, b_target = b.gui_by_label("q1 [°]").value, b.pose("/target")
        await a.set_slider("q1 [°]", 80.0)
        await a.wait_for(lambda c: arm_poses(c)[f"{ARM}/j1"] != a0[f"{ARM}/j1"])
        await a.drag_target((0.2, 1.2, 0.0), steps=5)
        await a.wait_for(lambda c: arm_poses(c)[f"{ARM}/j1/j2"] != a0[f"{ARM}/j1/j2"])
        await settle(0.8)
        assert arm_poses(b) == b0  # B's arm did not move
        assert b.gui_by_label("q1 [°]").value == b_slider and b.pose("/target") == b_target
        assert arm_poses(a) != a0
        await a.close()
        await b.close()

    run(scenario())


def test_sliders_follow_the_arm_while_it_is_driven(tutor):
    """Dragging the target moves the arm, and the joint sliders follow it."""

    async def scenario():
        a = await ready(tutor.port)
        q1 = a.gui_by_label("q1 [°]").value
        await a.drag_target((-0.5, 1.2, 0.0), steps=3)
        await a.wait_for(lambda c: abs(c.gui_by_label("q1 [°]").value - q1) > 5.0)
        await a.close()

    run(scenario())


def test_malformed_messages_hurt_only_their_sender(tutor):
    """Wrong types, NaN/inf, unknown uuids and garbage bytes from one client leave the
    server and the other client working."""

    async def scenario():
        a, b = await ready(tutor.port), await ready(tutor.port)
        slider = a.gui_by_label("q1 [°]")
        for value in (math.nan, math.inf, -math.inf):
            await a.send(
                {"type": "GuiUpdateMessage", "uuid": slider.uuid, "updates": {"value": value}}
            )
        await a.wait_for(
            lambda c: any(n.get("title") == "Input rejected" for n in c.all_notifications)
        )
        await a.send({"type": "GuiUpdateMessage", "uuid": slider.uuid, "updates": {"value": "abc"}})
        await a.send(
            {"type": "GuiUpdateMessage", "uuid": "no-such-uuid", "updates": {"value": 1.0}}
        )
        await a.send({"type": "GuiUpdateMessage", "uuid": slider.uuid, "updates": 5})
        target = a.node("/target")
        await a.send(
            {
                "type": "TransformControlsUpdateMessage",
                "name": "/target",
                "wxyz": (math.nan, 0.0, 0.0, 0.0),
                "position": (math.inf, 0.0, 0.0),
                "owner": target.owner,
            }
        )
        await settle()
        assert a.gui_by_label("q1 [°]").value is not None
        await a.send_raw(b"\x00garbage\xff" * 10)
        await asyncio.wait_for(a.closed.wait(), 10)  # viser drops a client it cannot parse
        # The other student is unaffected and still served.
        b0 = arm_poses(b)[f"{ARM}/j1"]
        await b.set_slider("q1 [°]", -60.0)
        await b.wait_for(lambda c: arm_poses(c)[f"{ARM}/j1"] != b0)
        c = await ready(tutor.port)  # and new students can join
        await c.close()
        await b.close()
        await a.close()

    run(scenario())
    deadline = time.monotonic() + 5
    while tutor.session_count() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert tutor.session_count() == 0


def test_disconnect_frees_the_session(tutor):
    """Closing the browser drops the session and its lesson (no leak per student)."""

    async def scenario():
        clients = [await ready(tutor.port) for _ in range(3)]
        assert tutor.session_count() == 3
        lessons = [weakref.ref(s.lesson) for s in tutor.sessions.values()]
        for c in clients:
            await c.close()
        return lessons

    lessons = run(scenario())
    deadline = time.monotonic() + 5
    while tutor.session_count() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert tutor.session_count() == 0
    gc.collect()
    assert all(ref() is None for ref in lessons)


def test_share_tunnel_is_off(tutor):
    """The share button is hidden and a share request from a client is not served."""

    async def scenario():
        a = await ready(tutor.port)
        assert a.theme.get("show_share_button") is False
        await a.send({"type": "ShareUrlRequest"})
        await settle(0.5)
        await a.close()

    run(scenario())
    assert tutor.server._share_tunnel is None


def test_a_burst_of_slider_events_is_coalesced(tutor):
    """200 slider events sent at once become a handful of lesson steps, ending at the last."""

    async def scenario():
        a = await ready(tutor.port)
        (session,) = tutor.sessions.values()
        await a.set_value("gain Kp [1/s]", 0.0)  # no controller: the arm stays where set
        await settle()
        before = session.steps
        for k in range(200):
            await a.set_slider("q1 [°]", -90.0 + 0.5 * k)
        await a.wait_for(lambda c: math.isclose(session.lesson.q[0], math.radians(9.5)))
        await settle(0.3)
        steps = session.steps - before
        await a.close()
        return steps

    steps = run(scenario())
    assert steps <= 40, steps


# -- the command line (a subprocess, as a student runs it) ------------------------------


def _app(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "jacobian_tutor", "--no-browser", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
        **kwargs,
    )


@pytest.mark.parametrize(
    "args",
    [
        ("--lesson", "no-such-lesson"),
        ("--robot", "no-such-robot"),
        ("--lesson", "jacobian-2dof", "--robot", "panda"),
        ("--port", "http"),
        ("--port", "70000"),
        ("--frobnicate",),
    ],
)
def test_bad_flags_and_names_give_one_line_and_exit_code_2(args):
    """Every bad command line prints one clear line on stderr and exits with code 2."""
    out = _app(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("jacobian-tutor: error:"), out.stderr


def test_list_prints_lessons_and_robots():
    """--list names every lesson (id, title, goal, robots) and, per robot, the lessons that
    offer it; a robot no lesson offers is not listed."""
    from jacobian_tutor.lessons.catalog import lesson_class, lesson_ids

    out = _app("--list")
    assert out.returncode == 0, out.stderr
    for lesson_id in lesson_ids():
        cls = lesson_class(lesson_id)
        assert lesson_id in out.stdout and cls.title in out.stdout and cls.goal in out.stdout
    robots = out.stdout.split("Robots (and the lessons that offer them):\n")[1].splitlines()
    registry = Registry()
    assert [line.split()[0] for line in robots] == registry.robots()
    for line in robots:
        robot, offering = line.split(maxsplit=1)
        assert offering.split(", ") == registry.offering(robot)


def test_robot_alone_starts_in_the_first_lesson_that_offers_it():
    """``--robot panda`` without ``--lesson`` starts in the first lesson offering the Panda;
    a robot no lesson offers is refused with the robots that are offered."""
    from jacobian_tutor.lessons.errors import InputError

    registry = Registry()
    first = next(e.id for e in registry.entries.values() if "panda" in e.robots)
    assert TutorServer(robot="panda", registry=registry).lesson_id == first
    assert TutorServer(registry=registry).lesson_id == registry.ids()[0]
    with pytest.raises(InputError, match="robots offered: .*panda"):
        registry.start_lesson(None, "no-such-robot")


def test_a_busy_port_is_a_clear_error_not_a_silent_move():
    """Asking for a port that is taken exits with code 2 and says so (viser alone would
    move to the next port)."""
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        out = _app("--port", str(port))
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert out.stderr.strip() == (
        f"jacobian-tutor: error: cannot serve on 127.0.0.1:{port}: port {port} is already in use"
    )
    assert "http://" not in out.stdout


def test_the_command_prints_its_url_and_serves_the_page():
    """``python -m jacobian_tutor --no-browser --port 0`` prints a 127.0.0.1 URL, once, that serves the
    page."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "jacobian_tutor", "--no-browser", "--port", "0"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        assert proc.stdout is not None
        url, printed = None, ""
        for line in proc.stdout:
            printed += line
            match = re.search(r"serving at (http://127\.0\.0\.1:\d+/)", line)
            if match:
                url = match.group(1)
                break
        assert url is not None
        with urllib.request.urlopen(url, timeout=10) as response:
            assert response.status == 200
            assert b"<html" in response.read().lower()
    finally:
        proc.terminate()
        assert proc.wait(timeout=15) == 0  # Ctrl-C / SIGTERM stops it cleanly
    printed += proc.stdout.read()
    port = url.rsplit(":", 1)[1].strip("/")
    assert printed.count(f":{port}") == 1, printed


def test_an_idle_student_is_sent_nothing(tutor):
    """Once a student stops, the server computes and sends nothing more to them."""

    async def scenario():
        a = await ready(tutor.port)
        await a.set_value("gain Kp [1/s]", 0.0)  # no controller: nothing animates
        await a.set_slider("q1 [°]", 10.0)
        await settle(0.6)  # the last render and the throttled plot flush
        (session,) = tutor.sessions.values()
        frames, steps = a.stats.frames, session.steps
        await settle(1.5)
        assert (a.stats.frames, session.steps) == (frames, steps)
        await a.close()

    run(scenario())


def test_picking_the_panda_loads_it_with_progress_and_its_target_drives_it(monkeypatch):
    """Switching to a Panda not loaded yet shows a loading notification, then a full-pose
    target drag moves the Panda's joints (and its seven sliders follow)."""
    # Preload only the start robot, so the Panda is surely not installed when picked.
    monkeypatch.setattr(TutorServer, "_preload", lambda self: self.shared.ensure(self.robot))
    tutor = TutorServer(
        "127.0.0.1", 0, "app-fixture", "planar2", Registry(extra_classes=[FixtureLesson])
    )
    tutor.start()

    async def scenario():
        a = await ready(tutor.port)
        await a.set_value("Robot", "panda")
        await a.wait_for(lambda c: c.find_gui("q7 [°]") is not None, timeout=60)
        arm = "/robots/panda"
        await a.wait_for(
            lambda c: c.node(f"{arm}/j1") is not None and c.node(f"{arm}/j1").owner != ""
        )
        assert any(n.get("loading") and "panda" in n["title"] for n in a.all_notifications)
        before = a.poses(arm)
        q7 = a.gui_by_label("q7 [°]").value
        T = tutor.sessions[next(iter(tutor.sessions))].lesson.target()
        position = T[:3, 3] + (0.0, 0.15, -0.1)
        await a.drag_target(position, wxyz=(0.98, 0.2, 0.0, 0.0), steps=4)
        await a.wait_for(lambda c: c.poses(arm) != before, timeout=10)
        await a.wait_for(lambda c: c.gui_by_label("q7 [°]").value != q7, timeout=10)
        await a.close()

    try:
        run(scenario())
    finally:
        tutor.stop()


def test_every_slider_move_reaches_the_arm(tutor):
    """Each of many quick slider moves moves the arm: the sliders-follow-the-arm write never
    swallows a student's edit that is in flight (viser stores it before our callback runs)."""

    async def scenario():
        a = await ready(tutor.port)
        await settle()
        missed = []
        for k in range(60):
            value = -60.0 + 1.5 * k
            before = a.pose(f"{ARM}/j1")
            await a.set_slider("q1 [°]", value)
            try:
                await a.wait_for(lambda c, b=before: c.pose(f"{ARM}/j1") != b, timeout=3)
            except asyncio.TimeoutError:
                missed.append(value)
        await a.close()
        return missed

    assert run(scenario()) == []


def test_drag_messages_take_the_fast_path_and_end_where_viser_would(tutor):
    """A student's gizmo drags skip viser's dispatch (the guard hands them to the session)
    yet the lesson gets the last pose and viser's handle stores it; a drag naming another
    owner or another node goes to viser and changes nothing."""

    async def scenario():
        a = await ready(tutor.port)
        (session,) = tutor.sessions.values()
        before = tutor.guard.fast_drags
        await a.drag_target((0.3, 1.1, 0.0), steps=6)
        await a.wait_for(lambda c: math.isclose(session.lesson.T_target[0, 3], 0.3))
        assert tutor.guard.fast_drags - before == 6
        handle = session.renderer.scene.target.handle
        assert tuple(handle.position) == pytest.approx((0.3, 1.1, 0.0))
        taken = tutor.guard.fast_drags
        for message in (
            {
                "name": "/target",
                "owner": "no-such-owner",
                "wxyz": (1, 0, 0, 0),
                "position": (1, 1, 0),
            },
            {
                "name": "/other",
                "owner": a.node("/target").owner,
                "wxyz": (1, 0, 0, 0),
                "position": (1, 1, 0),
            },
        ):
            await a.send({"type": "TransformControlsUpdateMessage", **message})
        await settle()
        assert tutor.guard.fast_drags == taken
        assert math.isclose(session.lesson.T_target[0, 3], 0.3)
        await a.close()

    run(scenario())


def test_drag_message_parts():
    """Only a well-formed drag update is decoded for the fast path; anything else is None."""
    import msgpack

    from jacobian_tutor.app.viser_internals.guard import drag_message

    def frame(**kw):
        return msgpack.packb({"type": "TransformControlsUpdateMessage", **kw})

    good = frame(name="/target", owner="3", wxyz=[1, 0.0, 0, 0], position=[0.5, 1, 0.0])
    assert drag_message(good) == ("/target", "3", (1.0, 0.0, 0.0, 0.0), (0.5, 1.0, 0.0))
    nan = frame(name="/target", owner="3", wxyz=[math.nan, 0, 0, 0], position=[0, 0, 0])
    assert drag_message(nan) is not None  # the gizmo refuses it (test above: no crash)
    for bad in (
        frame(name="/target", owner="3", wxyz=[1, 0, 0], position=[0, 0, 0]),
        frame(name="/target", owner="3", wxyz=[True, 0, 0, 0], position=[0, 0, 0]),
        frame(name="/target", owner=3, wxyz=[1, 0, 0, 0], position=[0, 0, 0]),
        frame(name="/target", owner="3", wxyz=[1, 0, 0, 0]),
        msgpack.packb({"type": "GuiUpdateMessage", "uuid": "TransformControlsUpdateMessage"}),
        b"\x00TransformControlsUpdateMessage\xff",
        "TransformControlsUpdateMessage",
    ):
        assert drag_message(bad) is None


def test_next_lesson_on_the_same_robot_keeps_the_arm_and_sends_no_mesh():
    """ "Next lesson" from jacobian-2dof to singularity-lock (both on planar2): the student's
    arm is kept, not removed and added again (no removal or new frame of its joint tree, no
    mesh of the robot re-sent), the new lesson's panel arrives, and the arm still shows
    the student's own variant at the new lesson's pose."""
    tutor = TutorServer("127.0.0.1", 0, "jacobian-2dof", "planar2")
    tutor.start()

    async def scenario():
        a = await ready(tutor.port)
        await settle(0.5)
        seen: list[dict] = []
        apply = a._apply
        a._apply = lambda m: (seen.append(m), apply(m))  # type: ignore[method-assign]
        nxt = next(e for e in a.gui.values() if str(e.label or "").startswith("Next lesson"))
        await a.click(str(nxt.label))
        await a.wait_for(lambda c: "## Where does the arm lock?" in c.markdown(), timeout=30)
        await settle(0.5)
        (session,) = tutor.sessions.values()
        assert session.lesson_id == "singularity-lock"
        arm = [m for m in seen if str(m.get("name", "")).startswith(ARM)]
        assert [m["type"] for m in arm if m["type"] == "MeshMessage"] == []
        assert [m["name"] for m in arm if m["type"] == "RemoveSceneNodeMessage"] == []
        assert [m["name"] for m in arm if m["type"] == "FrameMessage"] == []
        assert a.node(f"{ARM}/j1").owner != ""  # still the student's own arm
        robot = session.lesson.robot
        paths = joint_paths(robot, ARM)[1:]
        want = [T[:3, 3] for T in robot.joint_local_poses(session.lesson.q)]
        for path, position in zip(paths, want, strict=True):  # the new lesson's pose
            assert np.allclose(a.pose(path)[0], position, atol=1e-6), path
        await a.close()

    try:
        run(scenario())
    finally:
        tutor.stop()
