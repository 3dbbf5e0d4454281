"""Simulation is paid per rendered frame: under load a tick advances a lesson by what its
CPU budget buys (slow motion), never by more than the wall time since the last tick.

Deterministic: the measured cost per simulated second is set, not timed.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
import viser
from app_fixtures import FixtureLesson
from test_renderer import FakeClient

from jacobian_tutor.app.arms import SharedRobots
from jacobian_tutor.app.pacing import MAX_DT, MIN_SIM_DT, SIM_BUDGET
from jacobian_tutor.app.scheduler import Scheduler
from jacobian_tutor.app.session import Session
from jacobian_tutor.lessons.catalog import Registry

pytestmark = pytest.mark.timeout(60)


class TimedLesson(FixtureLesson):
    """Records each ``dt`` it was ticked with."""

    id = "app-timed"

    def __init__(self, robot: str | None = None, **kwargs: Any) -> None:
        super().__init__(robot, **kwargs)
        self.dts: list[float] = []

    def tick(self, dt: float) -> bool:
        self.dts.append(dt)
        return super().tick(dt)


class LoadedScheduler:
    """Steps run when told; ``load`` is whatever the test sets."""

    def __init__(self) -> None:
        self.load = 0.0
        self.inner = Scheduler(workers=0, min_interval=0.0)

    def wake(self, session: Any, at: float | None = None) -> None:
        pass

    def forget(self, session: Any) -> None:
        pass


@contextlib.contextmanager
def timed_session() -> Iterator[tuple[Session, FakeClient, LoadedScheduler]]:
    """A session of :class:`TimedLesson` on a fake client, built, stepped only when the test
    says (``scheduler.inner._run``); ``scheduler.load`` is the test's (tests/test_backpressure
    uses it too)."""
    client = FakeClient()
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    scheduler = LoadedScheduler()
    s = Session(
        client,
        Registry(extra_classes=[TimedLesson]),
        SharedRobots(server.scene),
        scheduler,  # type: ignore[arg-type]
        TimedLesson.id,
        "planar2",
    )
    scheduler.inner._run(s)  # builds the lesson
    try:
        yield s, client, scheduler
    finally:
        client.server.stop()
        server.stop()


@pytest.fixture
def session():
    with timed_session() as (s, _, scheduler):
        yield s, scheduler


def test_scheduler_load_follows_its_interval():
    s = Scheduler(workers=0, min_interval=1 / 60, max_interval=1 / 15)
    assert s.load == 0.0
    s.interval = 1 / 15
    assert s.load == 1.0
    s.interval = (1 / 60 + 1 / 15) / 2
    assert s.load == pytest.approx(0.5)
    assert Scheduler(workers=0, min_interval=0.1, max_interval=None).load == 0.0


def test_budget_buys_less_simulated_time_as_the_load_grows(session):
    s, scheduler = session
    assert s.pacing.sim_dt_limit() == MAX_DT  # nothing measured yet: no limit
    s.pacing.sim_cost = 0.01  # 10 ms of CPU per simulated second
    scheduler.load = 0.0
    assert s.pacing.sim_dt_limit() == MAX_DT  # 4 ms buys 0.4 s: capped at MAX_DT
    scheduler.load = 1.0
    assert s.pacing.sim_dt_limit() == pytest.approx(SIM_BUDGET[1] / 0.01)  # 0.3 ms buys 30 ms
    scheduler.load = 0.5
    middle = s.pacing.sim_dt_limit()
    assert SIM_BUDGET[1] / 0.01 < middle <= MAX_DT
    s.pacing.sim_cost = 10.0  # absurdly slow: the floor
    assert s.pacing.sim_dt_limit() == MIN_SIM_DT


def test_a_loaded_tick_advances_by_the_budget_not_the_wall_time(session):
    s, scheduler = session
    lesson = s.lesson
    lesson.set_target(lesson.robot.fk(np.array([0.9, 0.4])))  # far: it animates
    assert lesson.animating()
    s.pacing.last_tick = 100.0
    s.pacing.sim_cost = 0.02  # 20 ms per simulated second
    scheduler.load = 1.0
    s.step(100.1)  # 0.1 s of wall time since the last tick
    assert lesson.dts[-1] == pytest.approx(SIM_BUDGET[1] / 0.02)  # 15 ms, not 100
    assert s.pacing.sim_cost > 0.0  # measured again
    scheduler.load = 0.0
    s.pacing.last_tick, s.pacing.sim_cost = 200.0, 0.02
    s.step(200.02)  # unloaded: the wall time, as before
    assert lesson.dts[-1] == pytest.approx(0.02)


def test_a_loaded_tick_of_a_lesson_with_substeps_gets_whole_substeps(session, monkeypatch):
    """A lesson integrating ``ceil(dt / substep)`` substeps, given a limit of 1.25 of them,
    ran two shorter ones (the CPU of two for the motion of 1.25): a lesson declaring
    ``substep`` is given the nearest whole number of substeps instead (one; 1.75 → two, never
    more than the wall time); when the budget does not bind, or buys less than one substep,
    nothing changes."""
    s, scheduler = session
    lesson = s.lesson
    monkeypatch.setattr(type(lesson), "substep", 0.01)
    lesson.set_target(lesson.robot.fk(np.array([0.9, 0.4])))  # far: it animates
    scheduler.load = 1.0

    def tick(at: float, cost: float, wall: float = 0.1) -> float:
        s.pacing.last_tick, s.pacing.sim_cost = at, cost
        s.step(at + wall)
        return lesson.dts[-1]

    assert tick(100.0, SIM_BUDGET[1] / 0.0125) == pytest.approx(0.01)  # 1.25 substeps: one
    assert tick(200.0, SIM_BUDGET[1] / 0.0175) == pytest.approx(0.02)  # 1.75: two
    assert tick(300.0, SIM_BUDGET[1] / 0.03) == pytest.approx(0.03)  # three whole ones
    assert tick(400.0, SIM_BUDGET[1] / 0.0175, wall=0.018) == pytest.approx(0.018)  # the wall
    assert tick(500.0, 0.035) == pytest.approx(SIM_BUDGET[1] / 0.035)  # 8.6 ms: under one
    scheduler.load = 0.0
    assert tick(600.0, 0.02, wall=0.015) == pytest.approx(0.015)  # unloaded: the wall time


def test_the_lessons_that_integrate_in_substeps_declare_them():
    """nullspace and velocity-control integrate in substeps of their SUBSTEP (the ones the
    pacing rounds to); a lesson without substeps declares none."""
    from jacobian_tutor.lessons.framework.base import Lesson
    from jacobian_tutor.lessons.topics.nullspace import lesson as nullspace
    from jacobian_tutor.lessons.topics.velocity_control import lesson as velocity

    assert nullspace.Nullspace.substep == nullspace.SUBSTEP
    assert velocity.VelocityControl.substep == velocity.SUBSTEP
    assert Lesson.substep is None
