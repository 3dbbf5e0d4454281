"""The renderer without a browser: declarations → GUI calls, views → scene messages, diffs.

A real ``viser.ViserServer`` without clients stands in for one client (its ``scene`` and
``gui`` have the client API); every message it queues is recorded.
"""

from __future__ import annotations

import asyncio
import math
import time
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import viser
from app_fixtures import BrokenLesson, FixtureLesson, NanLesson

from jacobian_tutor.app import sanitize
from jacobian_tutor.app.arms import SharedRobots
from jacobian_tutor.app.gui import readouts_markdown
from jacobian_tutor.app.mailbox import TargetDragged
from jacobian_tutor.app.plots import PlotDrawer
from jacobian_tutor.app.renderer import Renderer
from jacobian_tutor.app.scheduler import Scheduler
from jacobian_tutor.app.session import Session
from jacobian_tutor.app.viser_internals.wire import kind
from jacobian_tutor.lessons.catalog import Registry
from jacobian_tutor.lessons.framework.view import Plot, Series

pytestmark = pytest.mark.timeout(60)


class FakeClient:
    """A client handle made of a client-less viser server; records every queued message."""

    def __init__(self) -> None:
        self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        self.scene = self.server.scene
        self.gui = self.server.gui
        self.camera = SimpleNamespace(position=None, look_at=None)
        self.notifications: list[tuple[str, str]] = []
        self.messages: list[Any] = []
        websock = self.server._websock_server
        queue = websock.queue_message

        def record(message: Any) -> None:
            self.messages.append(message)
            queue(message)

        websock.queue_message = record  # type: ignore[method-assign]

    def atomic(self) -> Any:
        return self.server.atomic()

    def flush(self) -> None:
        pass

    def add_notification(self, title: str, body: str, **kwargs: Any) -> Any:
        self.notifications.append((title, body))
        return SimpleNamespace(remove=lambda: None)

    def take(self) -> list[Any]:
        """Messages queued since the last call."""
        out, self.messages = self.messages, []
        return out


class Sink:
    """Records inputs delivered by the GUI."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, tuple]] = []

    def __getattr__(self, name: str) -> Any:
        return lambda *args: self.calls.append((name, args))


@pytest.fixture
def client():
    c = FakeClient()
    yield c
    c.server.stop()


@pytest.fixture
def shared():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    robots = SharedRobots(server.scene)
    yield robots
    server.stop()


def kinds(messages: list[Any]) -> list[str]:
    return [kind(m) for m in messages]


def labels(client: FakeClient) -> list[str]:
    return [
        m.props.label
        for m in client.messages
        if hasattr(m, "props") and hasattr(m.props, "label") and hasattr(m, "uuid")
    ]


def render(renderer: Renderer, lesson: Any, now: float = 0.0) -> None:
    renderer.render(lesson.view(), lesson.controls(), now)


def test_declared_controls_become_gui_elements(client):
    """Every declared control and every joint gets its GUI element, grouped in folders."""
    lesson = FixtureLesson("planar2")
    Renderer(client, lesson, Sink())
    have = labels(client)
    for label in ["q1 [°]", "q2 [°]", "Reset", "gain Kp [1/s]", "show error arrow"]:
        assert label in have
    assert "target to home" in have and "rank of J at home" in have
    assert "Check my rank" in have  # the exercise's one Check button, no per-field submit
    assert not any(label.startswith("Check: ") for label in have)
    assert "Controller" in have and "Controls" in have  # one folder per group
    kinds_ = kinds(client.messages)
    assert "GuiSliderMessage" in kinds_ and "GuiCheckboxMessage" in kinds_
    assert "GuiTextMessage" in kinds_ and "GuiButtonMessage" in kinds_


def test_joint_sliders_show_degrees_within_limits(client):
    """Revolute joint sliders are in degrees: ends the joint limits rounded inward to whole
    degrees (Panda: -166, not -166.003), a 1° step, the value to a tenth of a degree."""
    lesson = FixtureLesson("panda")
    renderer = Renderer(client, lesson, Sink())
    sliders = renderer.panel.joints.sliders
    assert len(sliders) == 7
    for i, s in enumerate(sliders):
        lo, hi = math.degrees(lesson.robot.lower[i]), math.degrees(lesson.robot.upper[i])
        assert s.min == math.ceil(lo) and s.max == math.floor(hi) and s.step == 1.0
        assert s.value == pytest.approx(math.degrees(lesson.q[i]), abs=0.05)
        assert s.value == round(s.value, 1) and str(s.value) != "-0.0"
    assert sliders[0].min == -166.0 and sliders[0].max == 166.0


def fire(handle: Any, value: Any = None, client_id: int | None = 7) -> None:
    """Run a GUI handle's callbacks as viser does for an event from a browser."""
    event = SimpleNamespace(client_id=client_id, target=SimpleNamespace(value=value))
    for cb in handle._impl.update_cb:
        cb(event)


def test_slider_events_reach_the_sink_in_radians_and_server_writes_do_not(client):
    """A browser slider event arrives in radians; a server-side write fires nothing."""
    sink = Sink()
    renderer = Renderer(client, FixtureLesson("planar2"), sink)
    q1 = renderer.panel.joints.sliders[0]
    fire(q1, 90.0)
    assert sink.calls == [("joint", (0, pytest.approx(math.pi / 2)))]
    sink.calls.clear()
    q1.value = 10.0  # server write (client_id None): no feedback loop
    assert sink.calls == []


def test_unchanged_view_sends_nothing(client):
    """Rendering the same view twice sends no message the second time."""
    lesson = FixtureLesson("planar2")
    renderer = Renderer(client, lesson, Sink())
    render(renderer, lesson)
    client.take()
    render(renderer, lesson, now=1.0)
    assert client.take() == []


def test_one_joint_change_sends_only_that_joint_pose(client):
    """Moving the elbow sends one pose message (the elbow frame's), not the whole arm."""
    lesson = FixtureLesson("planar2")
    renderer = Renderer(client, lesson, Sink())
    render(renderer, lesson)
    client.take()
    lesson.set_joint(1, 0.3)
    render(renderer, lesson, now=1.0)
    sent = client.take()
    poses = [m for m in sent if kind(m) in ("SetOrientationMessage", "SetPositionMessage")]
    assert [(kind(m), m.name) for m in poses if m.name.startswith("/robots")] == [
        ("SetOrientationMessage", "/robots/planar2/j1/j2")
    ]
    slider_updates = [m for m in sent if type(m).__name__ == "GuiUpdateMessage"]
    q2 = renderer.panel.joints.sliders[1]
    assert any(m.uuid == q2._impl.uuid for m in slider_updates)  # the slider follows the arm
    assert q2.value == round(math.degrees(0.3), 1)  # shown to a tenth of a degree


def _finite(obj: Any) -> bool:
    if isinstance(obj, float):
        return math.isfinite(obj)
    if isinstance(obj, np.ndarray):
        return not np.issubdtype(obj.dtype, np.floating) or bool(np.all(np.isfinite(obj)))
    if isinstance(obj, dict):
        return all(_finite(v) for v in obj.values())
    if isinstance(obj, list | tuple):
        return all(_finite(v) for v in obj)
    return True


def test_non_finite_overlays_are_never_sent(client):
    """NaN/inf overlays are skipped or trimmed: no message carries a non-finite number."""
    lesson = NanLesson("planar2")
    renderer = Renderer(client, lesson, Sink())
    render(renderer, lesson)
    for m in client.messages:
        assert _finite(m.as_serializable_dict()), type(m).__name__
    drawn = renderer.scene.overlays.drawn
    assert "/overlays/bad_arrow" not in drawn  # nothing finite to draw
    assert drawn["/overlays/bad_points"].sent["points"].shape == (1, 3)  # inf row dropped
    assert "/overlays/bad_line" not in drawn  # both segments touch a NaN point


def test_ellipsoid_is_still_drawn_flat_at_a_singularity():
    """A rank-deficient axes matrix gives a flat ellipsoid (floored scale), not nothing."""
    axes = np.diag([0.5, 0.0, 0.0])
    wxyz, scale = sanitize.ellipsoid_pose(axes, floor=1e-3)
    assert scale == pytest.approx((0.5, 1e-3, 1e-3))
    assert np.linalg.norm(wxyz) == pytest.approx(1.0)
    assert sanitize.ellipsoid_pose(np.full((3, 3), np.nan), floor=1e-3) is None


def test_ellipsoid_pose_reproduces_the_axes():
    """Rotation and scale of the drawn sphere map the unit sphere onto {A u : |u| = 1}."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 3))
    wxyz, scale = sanitize.ellipsoid_pose(A, floor=0.0)
    from jacobian_tutor.app.scene import pose_matrix

    M = pose_matrix(wxyz, np.zeros(3))[:3, :3] @ np.diag(scale)
    np.testing.assert_allclose(M @ M.T, A @ A.T, atol=1e-9)  # same ellipsoid


def test_sanitize_clamps_colors_and_drops_bad_rows():
    """Colours are clamped to [0, 255]; non-finite rows of point arrays are dropped."""
    assert sanitize.rgb8((2.0, -1.0, 0.5)) == (255, 0, 128)
    assert sanitize.rgb8((math.nan, 0, 0)) == (128, 128, 128)
    pts = sanitize.points3([[0, 0, 0], [math.nan, 1, 1], [1, 2, 3]])
    assert pts is not None and pts.shape == (2, 3)
    assert sanitize.points3([[math.inf, 0, 0]]) is None
    assert sanitize.arrow((0, 0, 0), (0, 0, 0)) is None


def test_planar_target_is_translation_only_in_the_plane(client):
    """The planar target gizmo has rotations off and only x, y active."""
    Renderer(client, FixtureLesson("planar2"), Sink())
    gizmo = [m for m in client.messages if type(m).__name__ == "TransformControlsMessage"]
    assert len(gizmo) == 1
    assert gizmo[0].props.disable_rotations is True
    assert tuple(gizmo[0].props.active_axes) == (True, True, False)


def test_spatial_target_is_a_full_pose(client):
    """The Panda's target gizmo allows rotations on every axis."""
    Renderer(client, FixtureLesson("panda"), Sink())
    (gizmo,) = [m for m in client.messages if type(m).__name__ == "TransformControlsMessage"]
    assert gizmo.props.disable_rotations is False
    assert tuple(gizmo.props.active_axes) == (True, True, True)


def test_plots_are_throttled_to_ten_hertz(client):
    """A plot changing every frame is resent at most every 0.1 s; the last value is flushed."""
    drawer = PlotDrawer(client.gui, min_interval=0.1)

    def plot(n: int) -> Plot:
        x = np.arange(n, dtype=float)
        return Plot("p", "P", "t [s]", x, (Series("y", x**2),))

    assert drawer.draw([plot(1)], now=0.0) is None  # created at once
    for k in range(2, 7):  # five changes within 50 ms
        due = drawer.draw([plot(k)], now=0.01 * k)
    assert drawer.sends == 0 and due == pytest.approx(0.1)
    assert drawer.flush(now=0.1) is None
    assert drawer.sends == 1
    assert drawer.charts["p"].data[0].size == 6  # the latest data, not an older one


def test_plot_x_axis_is_numeric(client):
    """uPlot charts use a numeric (non-time) x scale."""
    lesson = FixtureLesson("planar2")
    renderer = Renderer(client, lesson, Sink())
    render(renderer, lesson)
    (chart,) = [m for m in client.messages if type(m).__name__ == "GuiUplotMessage"][:1]
    assert chart.props.scales["x"]["time"] is False


class ManualScheduler:
    """Runs steps when told (no threads): the scheduler's contract, synchronously. With
    ``clock``, steps see ``self.now`` (set by the test) instead of the monotonic clock."""

    def __init__(self, clock: bool = False) -> None:
        self.woken = 0
        self.now = 1000.0
        if clock:
            self.inner = Scheduler(workers=0, min_interval=0.0, clock=lambda: self.now)
        else:
            self.inner = Scheduler(workers=0, min_interval=0.0)

    def wake(self, session: Any, at: float | None = None) -> None:
        self.woken += 1

    def forget(self, session: Any) -> None:
        pass

    def run(self, session: Any) -> Any:
        return self.inner._run(session)


def make_session(client, shared, lesson_cls=FixtureLesson, robot="planar2", clock=False):
    registry = Registry(extra_classes=[lesson_cls])
    scheduler = ManualScheduler(clock)
    session = Session(client, registry, shared, scheduler, lesson_cls.id, robot)
    scheduler.run(session)  # builds the picker, the lesson and the first render
    return session, scheduler


def test_lesson_exception_is_reported_to_the_student_only(client, shared):
    """A bug in lesson code is logged and notified; the step returns, nothing propagates."""
    session, scheduler = make_session(client, shared, BrokenLesson)
    session.press("home")
    scheduler.run(session)  # must not raise
    assert any(
        title == "Lesson error" and "RuntimeError" in body for title, body in client.notifications
    )
    session.control("kp", 0.0)  # the session still works afterwards
    session.joint(0, 0.5)
    scheduler.run(session)
    assert session.lesson.q[0] == pytest.approx(0.5)


def test_input_error_is_shown_and_changes_nothing(client, shared):
    """A rejected input (NaN gain, NaN joint) is shown to the student; the state is unchanged."""
    session, scheduler = make_session(client, shared)
    kp, q = session.lesson.kp, session.lesson.q.copy()
    session.control("kp", math.nan)
    session.joint(0, math.inf)
    scheduler.run(session)
    assert session.lesson.kp == kp
    np.testing.assert_array_equal(session.lesson.q, q)
    assert [t for t, _ in client.notifications].count("Input rejected") == 2


def test_a_burst_of_inputs_is_one_step(client, shared):
    """Fifty slider events before a step are applied as one (the last value wins)."""
    session, scheduler = make_session(client, shared)
    session.lesson.kp = 0.0  # no controller pulling the arm back to the target
    for k in range(50):
        session.joint(0, 0.01 * k)
    before = session.steps
    scheduler.run(session)
    assert session.steps == before + 1
    assert session.lesson.q[0] == pytest.approx(0.49)


def test_idle_session_computes_nothing(client, shared, monkeypatch):
    """Steps without inputs (and not animating) never call the lesson's view(), and the
    session goes idle once what the first render left due (texts paced for reading) is sent."""
    session, scheduler = make_session(client, shared)
    calls = []
    monkeypatch.setattr(session.lesson, "view", lambda: calls.append(1))
    due = scheduler.run(session)
    for _ in range(20):  # a first render's paced texts may still be due a few ms later
        if due is None:
            break
        time.sleep(max(0.0, due - time.monotonic()))
        due = scheduler.run(session)
    assert due is None
    assert calls == []


def test_switching_lesson_rebuilds_the_panel(client, shared):
    """Picking another robot removes the old panel and arm, and builds new ones."""
    session, scheduler = make_session(client, shared)
    old = session.renderer
    client.take()
    session.pick_robot("panda")
    scheduler.run(session)
    assert session.robot_name == "panda" and session.renderer is not old
    sent = client.take()
    assert "RemoveSceneNodeMessage" in kinds(sent)  # the old panel: hidden, removed later
    assert len(session.renderer.panel.joints.sliders) == 7


def test_scheduler_coalesces_and_survives_exceptions():
    """Wakes while queued coalesce into one step; an exception in one step stops nothing."""

    class Stub:
        closed = False

        def __init__(self, fail: bool = False) -> None:
            self.fail, self.steps, self.failed = fail, 0, 0

        def step(self, now: float) -> None:
            self.steps += 1
            if self.fail:
                raise RuntimeError("boom")

        def step_failed(self, exc: Exception) -> None:
            self.failed += 1

    scheduler = Scheduler(workers=1, min_interval=0.05)
    bad, good = Stub(fail=True), Stub()
    scheduler.start()
    try:
        for _ in range(20):
            scheduler.wake(good)
        scheduler.wake(bad)
        deadline = time.monotonic() + 2
        while (good.steps < 1 or bad.failed < 1) and time.monotonic() < deadline:
            time.sleep(0.01)
        scheduler.wake(good)
        time.sleep(0.2)
    finally:
        scheduler.stop()
    assert bad.failed == 1
    assert good.steps == 2  # 20 wakes → 1 step; the later wake → 1 more


def test_overlay_colour_and_shape_changes_are_sent(client):
    """A changed colour, point count or width updates the existing node (no re-create)."""
    from jacobian_tutor.app.overlays import OverlayDrawer
    from jacobian_tutor.lessons.framework.view import Arrow, Points, Polyline

    drawer = OverlayDrawer(client.scene, size=1.0)
    line = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]])
    drawer.draw([Arrow("a", np.zeros(3), np.ones(3)), Polyline("l", line), Points("p", line)])
    client.take()
    drawer.draw(
        [
            Arrow("a", np.zeros(3), np.ones(3), color=(0.0, 1.0, 0.0)),
            Polyline("l", line[:2], color=(1.0, 0.0, 0.0), width=4.0),
            Points("p", line[:1], color=(0.0, 0.0, 1.0)),
        ]
    )
    sent = client.take()
    assert "ArrowMessage" not in kinds(sent) and "SceneNodeUpdateMessage" in kinds(sent)
    updated: dict[str, set[str]] = {}
    for m in sent:
        if type(m).__name__ == "SceneNodeUpdateMessage":
            updated.setdefault(m.name, set()).update(m.updates)
    assert updated["/overlays/a"] == {"colors"}
    assert {"points", "colors", "thickness"} <= updated["/overlays/l"]
    assert {"points", "colors"} <= updated["/overlays/p"]
    drawer.draw([])
    assert kinds(client.take()).count("RemoveSceneNodeMessage") >= 3


@pytest.mark.parametrize(("load", "interval"), [(0.0, 0.1), (1.0, 0.25)])
def test_a_view_without_readouts_leaves_the_panel_waiting(client, load, interval):
    """``lesson.view(readouts=False)`` skips the lesson's readouts and plots; rendered, it
    moves the arm and leaves the panel's texts as they were, stale until a full view when
    due. The panel paces itself: 10 Hz when the server keeps up, 4 Hz under load."""
    lesson = FixtureLesson("planar2")
    lesson.kp = 0.0
    calls = []
    real = lesson.readouts
    lesson.readouts = lambda: (calls.append(1), real())[1]  # type: ignore[method-assign]
    renderer = Renderer(client, lesson, Sink())
    renderer.pace(load)
    readouts = renderer.panel.gui_readouts
    t = 1000.0
    lesson.set_joint(1, 0.5)
    renderer.render(lesson.view(), lesson.controls(), t)
    shown = readouts.content
    client.take()
    lesson.set_joint(1, 1.0)
    assert not renderer.wants_readouts(t + 0.02)
    calls.clear()
    partial = lesson.view(readouts=False)
    assert calls == [] and partial.readouts == () and partial.plots == ()
    due = renderer.render(partial, lesson.controls(), t + 0.02, readouts=False)
    assert "SetOrientationMessage" in kinds(client.take())
    assert readouts.content == shown and due == pytest.approx(t + interval)
    assert renderer.panel_stale(t + interval) and not renderer.panel_stale(t + interval / 2)
    full = lesson.view()
    assert full.checks == partial.checks and len(full.overlays) == len(partial.overlays)
    renderer.render(full, lesson.controls(), t + interval)
    assert readouts.content == readouts_markdown(full.readouts) != shown
    assert not renderer.panel_stale(t + 2 * interval)


def test_a_drag_through_viser_takes_the_fast_paths_route(client, shared):
    """viser's own drag callback (when the guard's fast path does not take a message)
    ends in the same place as the fast path: the gizmo keeps the newest pose, one
    TargetDragged event is posted (a burst wakes once), the step applies that pose."""
    session, scheduler = make_session(client, shared)
    gizmo = session.renderer.scene.target
    woken = scheduler.woken
    for k in range(5):
        gizmo.handle.position = (0.1 * k, 1.0, 0.0)  # what viser's handler stores first
        for cb in gizmo.handle._impl_aux.update_cb:
            asyncio.run(cb(SimpleNamespace(client_id=7, target=gizmo.handle)))
    assert scheduler.woken == woken + 1
    assert session.mailbox.waiting() == [TargetDragged(gizmo)]
    scheduler.run(session)
    np.testing.assert_allclose(session.lesson.T_target[:3, 3], (0.4, 1.0, 0.0))
    assert gizmo.take() is None and session.mailbox.waiting() == []


def test_a_burst_of_drags_wakes_once_and_applies_the_newest(client, shared):
    """Fifty fast-path drag messages before a step: the scheduler is woken once, the gizmo
    keeps only the newest pose, the step validates and applies that one; a non-finite pose
    is dropped (the lesson keeps its target) and never shown."""
    session, scheduler = make_session(client, shared)
    gizmo = session.renderer.scene.target
    woken = scheduler.woken
    for k in range(50):
        gizmo.drag((1.0, 0.0, 0.0, 0.0), (0.01 * k, 1.0, 0.3), 7)
        session.target_moved(gizmo)
    assert scheduler.woken == woken + 1
    assert tuple(gizmo.handle.position) == (0.49, 1.0, 0.3)  # viser's handle has the newest
    scheduler.run(session)
    np.testing.assert_allclose(session.lesson.T_target[:3, 3], (0.49, 1.0, 0.0))  # planar
    assert gizmo.take() is None  # taken once
    gizmo.drag((math.nan, 0.0, 0.0, 0.0), (1.0, 1.0, 0.0), 7)
    session.target_moved(gizmo)
    scheduler.run(session)
    np.testing.assert_allclose(session.lesson.T_target[:3, 3], (0.49, 1.0, 0.0))
    assert not [t for t, _ in client.notifications if t == "Input rejected"]


def test_a_switch_removes_the_old_panel_later_from_a_step(client, shared):
    """A lesson switch hides the old panel (its folders, texts, live readouts and plots) at
    once and starts no thread; the step returns when their removal is due, and the step
    that runs then removes them (their last updates cannot meet the removal in one slow
    browser frame)."""
    import threading

    from jacobian_tutor.app.gui import LIVE_REMOVE_DELAY

    session, scheduler = make_session(client, shared, clock=True)
    old = session.renderer.panel
    elements = [old.gui_live, old.gui_header, old.gui_joints_folder, *old.controls.folders]
    threads = threading.active_count()
    client.take()
    session.pick_robot("panda")
    due = scheduler.run(session)
    sent = client.take()
    assert threading.active_count() == threads  # no timer thread per switch
    assert all(e.visible is False and not e._impl.removed for e in elements)
    assert "GuiRemoveMessage" not in kinds(sent)
    assert due is not None and due <= scheduler.now + LIVE_REMOVE_DELAY
    scheduler.now += LIVE_REMOVE_DELAY / 2
    scheduler.run(session)  # not yet
    assert not any(e._impl.removed for e in elements)
    scheduler.now += LIVE_REMOVE_DELAY / 2
    scheduler.run(session)
    assert all(e._impl.removed for e in elements)
    assert "GuiRemoveMessage" in kinds(client.take())
    assert session.renderer.panel.gui_header.visible  # the new panel is untouched


def test_a_switch_never_sleeps_on_the_worker(client, shared, monkeypatch):
    """A lesson or robot switch waits on no fixed delay on the scheduler's worker (every
    other student's step would wait behind it): the old scene's removals go out with the
    new lesson, in one batch."""
    slept: list[float] = []
    session, scheduler = make_session(client, shared)
    monkeypatch.setattr(time, "sleep", lambda s: slept.append(s))
    session.pick_lesson("manipulability")
    scheduler.run(session)
    session.pick_robot("planar3")
    scheduler.run(session)
    assert (session.lesson_id, session.robot_name) == ("manipulability", "planar3")
    assert slept == []


def test_a_switch_keeps_the_arm_of_a_robot_that_stays(client, shared):
    """A lesson switch on the same robot keeps the student's arm (the same drawer: its
    joint tree is neither removed nor added again; only changed poses are sent); a switch
    to another robot removes the old arm."""
    session, scheduler = make_session(client, shared)
    arm = session.renderer.scene.arm
    client.take()
    session.pick_lesson("manipulability")  # planar2 too
    scheduler.run(session)
    sent = [(kind(m), getattr(m, "name", "")) for m in client.take()]
    assert (session.lesson_id, session.robot_name) == ("manipulability", "planar2")
    assert session.renderer.scene.arm is arm
    poses = {"SetOrientationMessage", "SetPositionMessage"}
    assert [(k, n) for k, n in sent if n.startswith("/robots/") and k not in poses] == []
    session.pick_robot("planar3")
    scheduler.run(session)
    sent = [(kind(m), getattr(m, "name", "")) for m in client.take()]
    assert session.robot_name == "planar3"
    assert ("RemoveSceneNodeMessage", "/robots/planar2") in sent
    assert session.renderer.scene.arm is not arm


def test_the_session_asks_for_readouts_only_when_the_panel_is_due(client, shared):
    """Dragging at 15 Hz: the lesson's readouts and plots are computed only for the frames
    whose panel texts are sent (every 0.1 s, every 0.25 s under load); every frame moves
    the arm; the panel then shows the latest state."""
    session, scheduler = make_session(client, shared, clock=True)
    lesson = session.lesson
    lesson.kp = 0.0  # the arm stays where the sliders put it
    calls: list[float] = []
    real = lesson.readouts
    lesson.readouts = lambda: (calls.append(scheduler.now), real())[1]  # type: ignore[method-assign]
    for load, interval in ((0.0, 0.1), (1.0, 0.25)):
        scheduler.load = load  # what Session.step reads (Scheduler.load)
        calls.clear()
        poses = 0
        for k in range(30):
            scheduler.now += 1 / 15
            client.take()
            session.joint(0, 0.01 * k + load)
            scheduler.run(session)
            poses += "SetOrientationMessage" in kinds(client.take())
        assert poses == 30  # every frame moved the arm
        assert 0 < len(calls) <= 30 * (1 / 15) / interval + 1
        assert all(b - a >= interval - 1e-9 for a, b in zip(calls, calls[1:], strict=False))
    scheduler.now += 1.0
    session.joint(0, 0.3)
    scheduler.run(session)
    shown = session.renderer.panel.gui_readouts.content
    assert shown == readouts_markdown(lesson.view().readouts)


def test_plots_at_four_then_two_hertz_and_axes_fitted_only_to_send(client, monkeypatch):
    """The panel's plots go out every 0.25 s (0.5 s under a full class); the shared x
    windows are fitted only for a view whose data is due to be sent, not for every view."""
    from jacobian_tutor.app import plots as plots_mod
    from jacobian_tutor.app.gui import PLOT_INTERVAL

    lesson = FixtureLesson("planar2")
    renderer = Renderer(client, lesson, Sink())
    fits = []
    real = plots_mod.x_windows
    monkeypatch.setattr(plots_mod, "x_windows", lambda p: (fits.append(1), real(p))[1])
    drawer = renderer.panel.plots
    for load, interval in ((0.0, PLOT_INTERVAL[0]), (1.0, PLOT_INTERVAL[1])):
        renderer.pace(load)
        assert drawer.min_interval == pytest.approx(interval)
        t, sends, views = 1000.0 + 10 * load, drawer.sends, 0
        fits.clear()
        while t < 1000.0 + 10 * load + 3.0:  # 3 s of views at 15 Hz with a moving arm
            lesson.set_joint(0, 0.3 * math.sin(t))
            lesson.tick(1 / 15)
            renderer.render(lesson.view(), lesson.controls(), t)
            t, views = t + 1 / 15, views + 1
        sent = drawer.sends - sends
        assert 0 < sent <= len(drawer.charts) * (3.0 / interval + 1)
        assert 0 < len(fits) <= 3.0 / interval + 1 < views


@pytest.mark.parametrize("aspect", [644 / 768, 1212 / 1080, 0.6])
def test_a_heat_map_shown_later_is_brought_into_the_planar_view(client, aspect):
    """singularity-lock's det J map appears once det J was predicted; it was ¾ behind the
    right panel at 1400×900. The renderer refits the planar camera when an image appears,
    to the canvas' aspect: every corner of the map (and the whole reach) is on screen."""
    from jacobian_tutor.app.framing import project
    from jacobian_tutor.lessons.catalog import create
    from jacobian_tutor.lessons.framework.view import Image

    fov = math.radians(75.0)
    client.camera = SimpleNamespace(position=None, look_at=None, fov=fov, aspect=aspect)
    lesson = create("singularity-lock", "planar2")
    renderer = Renderer(client, lesson, Sink())
    assert not [o for o in lesson.view().overlays if isinstance(o, Image)]
    first = np.asarray(client.camera.position).copy()
    lesson.set_control("det_zero_answer", "0, 180")  # the prediction commits, the map shows
    lesson.press("check_det_zero")
    view = lesson.view()
    (image,) = [o for o in view.overlays if isinstance(o, Image)]
    renderer.render(view, lesson.controls(), now=0.0)
    assert not np.allclose(client.camera.position, first)
    c, (w, h) = np.asarray(image.center, dtype=float), image.size
    corners = np.array([c + [sx * w / 2, sy * h / 2, 0.0] for sx in (-1, 1) for sy in (-1, 1)])
    reach = sum(lesson.robot.link_lengths)
    rim = np.array(
        [[reach * math.cos(a), reach * math.sin(a), 0.0] for a in np.linspace(0, 6.3, 24)]
    )
    uv = project(
        np.vstack([corners, rim]),
        np.asarray(client.camera.position),
        np.asarray(client.camera.look_at),
        fov,
        aspect,
    )
    assert np.all(np.abs(uv) <= 0.95), uv


def test_a_students_lesson_is_seeded_with_their_token(client, shared):
    """Numbers per student (issue 19): the lesson built for a joined student has its rounds
    seeded by their token (another student's differ); with no student, or the one user of a
    local tutor, it stays 0."""
    from jacobian_tutor.app.classroom import LOCAL_STUDENT, ProgressRecorder
    from jacobian_tutor.app.mailbox import LessonPicked
    from jacobian_tutor.app.progress.records import Student
    from jacobian_tutor.lessons.framework.base import student_seed

    session, scheduler = make_session(client, shared)
    assert session.lesson.student == 0  # a local tutor: no one in particular
    seeds = []
    for token in ("tok-ada", "tok-bob"):
        progress = ProgressRecorder(None, Student(token, token, "C1"))
        assert session.state.switch([LessonPicked("app-fixture")], 1.0, progress, session.notify)
        seeds.append(session.lesson.student)
    assert seeds == [student_seed("tok-ada"), student_seed("tok-bob")]
    assert seeds[0] != seeds[1] and 0 not in seeds
    local = ProgressRecorder(None, Student("tok-you", *LOCAL_STUDENT))  # a local tutor's user
    assert session.state.switch([LessonPicked("app-fixture")], 2.0, local, session.notify)
    assert session.lesson.student == 0  # as a headless lesson (what the browser tests compute)
