"""How fast one student's session runs: back-pressure and the simulation budget.

Two limits keep a class's frames flowing when the server is full. Back-pressure: while the
student's previous frame still waits in viser's per-client buffer, a step would only
compute poses that replace the queued ones unseen, so it is held (:meth:`Pacing.hold`).
The simulation budget: a tick may spend only so much CPU per frame, less the more loaded the
server is (:meth:`Pacing.sim_dt_limit`), so a costly lesson runs in slow motion instead of
stalling every student's frames.
"""

from __future__ import annotations

import math
import time
from typing import Any

from jacobian_tutor.app.viser_internals.wire import frame_queued
from jacobian_tutor.lessons.framework import Lesson

TICK_INTERVAL = 1.0 / 30.0  # an animating lesson is ticked at ~30 Hz
MAX_DT = 0.1  # a late tick never advances a lesson by more than this
# Simulation is paid per rendered frame: a tick may spend this much CPU (seconds), from
# SIM_BUDGET[0] when the scheduler keeps up to SIM_BUDGET[1] when it is fully loaded
# (Scheduler.load). A lesson whose simulated time costs more than that advances less
# than the wall time per frame (slow motion) instead of every student's frames stalling.
SIM_BUDGET = (0.004, 0.0003)
MIN_SIM_DT = 1.0 / 120.0  # a tick always advances a lesson by at least this (or the wall dt)
# Back-pressure per student: while the previous frame still waits in viser's per-client
# buffer (its event-loop thread has not taken it yet), a step would only compute poses
# that replace the queued ones unseen. The step then waits (inputs kept, checked again
# HOLD_POLL later, or the scheduler's interval after the held step if that is longer), for
# at most HOLD_MAX since it was first held, then runs anyway.
HOLD_POLL = 0.004
HOLD_MAX = 0.1


def whole_substeps(limit: float, substep: float | None) -> float:
    """``limit`` (seconds of simulation a tick may advance) as the nearest whole number of
    ``substep`` s when it is more than one (a lesson's :attr:`Lesson.substep
    <lessons.framework.base.Lesson.substep>`; None: as it is). The lesson integrates
    ``ceil(dt / substep)`` substeps: a limit of 1.03 substeps ran two shorter ones (twice the
    CPU of one whole substep for 3 % more motion), 1.9 ran two for 5 % less motion than two
    whole ones give. Rounded, a tick never runs more substeps than before."""
    if substep is None or not substep > 0.0 or limit <= substep:
        return limit
    return substep * math.floor(limit / substep + 0.5)


class Pacing:
    """One student's back-pressure and simulation budget.

    Args:
        client: The student's viser client (its buffer is what back-pressure watches).
        scheduler: Its ``load`` (0–1, how far its workers lag) sets the budget.
    """

    def __init__(self, client: Any, scheduler: Any) -> None:
        self.client, self.scheduler = client, scheduler
        self.holds = 0  # steps held back (for tests and benchmarks)
        # Moving average of "this frame was held back first": the share of this student's
        # frames paced by the network side rather than by the workers (see :meth:`load`).
        self.pressure = 0.0
        self.sim_cost = 0.0  # CPU seconds per simulated second of this lesson (moving avg)
        self.last_tick: float | None = None
        self._held_since: float | None = None  # first held step of the frame waited for

    def hold(self, now: float) -> float | None:
        """When to check again if this step is held back (the previous frame waits unsent
        in viser's buffer, for at most :data:`HOLD_MAX`); None: run it now."""
        if frame_queued(self.client):
            if self._held_since is None:
                self._held_since = now
            if now - self._held_since < HOLD_MAX:
                self.holds += 1
                return now + HOLD_POLL
        held, self._held_since = self._held_since is not None, None
        self.pressure += 0.2 * (float(held) - self.pressure)
        return None

    def restart(self) -> None:
        """A new lesson: its cost is measured afresh, its first tick is a default one."""
        self.last_tick = None
        self.sim_cost = 0.0

    def tick(self, lesson: Lesson, now: float) -> bool:
        """Advance an animating lesson by the wall time since the last tick, within the
        budget; True if it changed."""
        if not lesson.animating():
            self.last_tick = None
            return False
        last = self.last_tick
        dt = TICK_INTERVAL if last is None else min(max(now - last, 0.0), MAX_DT)
        self.last_tick = now
        limit = self.sim_dt_limit()
        if dt > limit:  # the budget binds: in whole substeps when the lesson has them
            dt = min(dt, whole_substeps(limit, getattr(lesson, "substep", None)))
        t0 = time.thread_time()
        ticked = bool(lesson.tick(dt))
        if dt > 0:
            rate = (time.thread_time() - t0) / dt
            self.sim_cost = rate if self.sim_cost == 0.0 else 0.8 * self.sim_cost + 0.2 * rate
        return ticked

    def load(self) -> float:
        """How loaded the server is for this student, 0–1: the scheduler's load (its workers
        lag), or this student's :attr:`pressure` if higher. Held-back steps are cheap and
        start on time, so with back-pressure the workers lag less while the server is just
        as full (the event-loop thread is then the bottleneck): the scheduler's load alone
        would then buy every tick more simulation and every panel more texts, making each
        delivered frame dearer. A student whose frames wait for the network counts as
        fully loaded instead."""
        return max(float(getattr(self.scheduler, "load", 0.0)), self.pressure)

    def sim_dt_limit(self) -> float:
        """The most simulated time one tick may advance now: what the frame's CPU budget
        (:data:`SIM_BUDGET`, by :meth:`load`) buys at this lesson's measured cost."""
        if self.sim_cost <= 0.0:
            return MAX_DT
        idle, loaded = SIM_BUDGET
        budget = idle * (loaded / idle) ** self.load()  # geometric: 4 → 1.1 → 0.3 ms
        return min(MAX_DT, max(MIN_SIM_DT, budget / self.sim_cost))
