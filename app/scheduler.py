"""The one place that decides when each student's lesson steps.

Callbacks from viser never compute: they record the latest input on the session and call
:meth:`Scheduler.wake`. A small pool of worker threads then steps due sessions, each at most
once per ``min_interval`` (a burst of slider or gizmo events becomes one lesson step and one
render), a session never on two workers at once, an idle session never. A step returns when
it wants to run again (an animating lesson at ``tick_interval``, a throttled plot), which is
how ticking and the 10 Hz plot limit are driven without a timer per session.

Under load the interval adapts: the work is bound by the GIL (about one core), so when due
sessions wait for a worker (their lag grows past ``target_lag``) every session's interval
is raised, up to ``max_interval``, and lowered again as the lag clears. A step costs about
the same whatever it coalesces, so a class then gets a steady ~15 updates per second each
(all inputs still applied, the latest of each kept) instead of a few students getting 60
and the rest waiting behind them. Due sessions run in due order, so nobody is starved.
"""

from __future__ import annotations

import heapq
import itertools
import logging
import threading
import time
from collections.abc import Callable
from typing import Protocol

log = logging.getLogger(__name__)


class Steppable(Protocol):
    """What the scheduler runs: a session."""

    closed: bool

    def step(self, now: float) -> float | None:
        """Do the pending work; return when to run again (monotonic seconds) or None."""
        ...

    def step_failed(self, exc: Exception) -> None:
        """Report an exception raised by :meth:`step` (lesson code) to its student."""
        ...


class Scheduler:
    """Steps sessions on a shared pool of worker threads.

    Args:
        workers: Number of worker threads (the work is mostly GIL-bound; 2 hides latency).
        min_interval: Minimum seconds between two steps of one session (1/60: one per
            browser frame).
        clock: Monotonic clock (injectable for tests).
        max_interval: The interval under load never exceeds this (1/15 s: 15 Hz each);
            None or ``<= min_interval``: a fixed interval.
        target_lag: Mean lateness of due steps (seconds) above which the interval grows.
    """

    def __init__(
        self,
        workers: int = 2,
        min_interval: float = 1.0 / 60.0,
        clock: Callable[[], float] = time.monotonic,
        max_interval: float | None = 1.0 / 15.0,
        target_lag: float = 0.01,
    ) -> None:
        self.workers = workers
        self.min_interval = min_interval
        self.max_interval = max(min_interval, max_interval or min_interval)
        self.target_lag = target_lag
        self.interval = min_interval  # the interval now (adapted to the load)
        self.lag = 0.0  # moving average of how late due steps start (seconds)
        self.clock = clock
        self._cond = threading.Condition()
        self._heap: list[tuple[float, int, Steppable]] = []
        self._due: dict[int, float] = {}  # id(session) -> due time while queued
        self._running: set[int] = set()
        self._rewake: dict[int, float] = {}  # woken while running: run again at
        self._last: dict[int, float] = {}  # id(session) -> start of its last step
        self._seq = itertools.count()
        self._threads: list[threading.Thread] = []
        self._stopping = False
        self.steps = 0  # total steps run (for tests and benchmarks)

    @property
    def load(self) -> float:
        """How loaded the workers are, 0 (steps start on time) to 1 (the interval is at
        ``max_interval``): lessons spend less simulation per frame as it grows."""
        span = self.max_interval - self.min_interval
        return 0.0 if span <= 0 else min(1.0, max(0.0, (self.interval - self.min_interval) / span))

    def start(self) -> None:
        """Start the worker threads."""
        for k in range(self.workers):
            t = threading.Thread(target=self._work, name=f"tutor-worker-{k}", daemon=True)
            t.start()
            self._threads.append(t)

    def stop(self, timeout: float = 2.0) -> None:
        """Stop the workers (pending steps are dropped)."""
        with self._cond:
            self._stopping = True
            self._cond.notify_all()
        for t in self._threads:
            t.join(timeout)
        self._threads.clear()

    def wake(self, session: Steppable, at: float | None = None) -> None:
        """Ask for ``session`` to step at ``at`` (default: as soon as allowed).

        Coalescing: a session is queued at most once; waking a queued session moves it
        earlier only. The step never runs sooner than :attr:`interval` (``min_interval``,
        more under load) after the last one.
        """
        key = id(session)
        with self._cond:
            when = self._earliest(key, at)
            if key in self._running:
                self._rewake[key] = min(when, self._rewake.get(key, when))
                return
            if key in self._due and self._due[key] <= when:
                return
            self._push(session, when)

    def forget(self, session: Steppable) -> None:
        """Drop a closed session's bookkeeping (queued entries are skipped lazily)."""
        key = id(session)
        with self._cond:
            self._due.pop(key, None)
            self._rewake.pop(key, None)
            self._last.pop(key, None)

    def _earliest(self, key: int, at: float | None) -> float:
        now = self.clock()
        when = now if at is None else at
        last = self._last.get(key)
        if last is not None:
            when = max(when, last + self.interval)
        return when

    def _push(self, session: Steppable, when: float) -> None:
        self._due[id(session)] = when
        heapq.heappush(self._heap, (when, next(self._seq), session))
        self._cond.notify()

    def _next(self) -> Steppable | None:
        """Block until a session is due (or stopping); mark it running."""
        with self._cond:
            while not self._stopping:
                if not self._heap:
                    self._cond.wait()
                    continue
                when, _, session = self._heap[0]
                key = id(session)
                if self._due.get(key) != when or session.closed:
                    heapq.heappop(self._heap)  # stale entry (moved earlier, or closed)
                    if self._due.get(key) == when:
                        del self._due[key]
                    continue
                delay = when - self.clock()
                if delay > 0:
                    self._cond.wait(delay)
                    continue
                heapq.heappop(self._heap)
                del self._due[key]
                self._running.add(key)
                self._last[key] = now = self.clock()
                self._adapt(now - when)
                return session
            return None

    def _adapt(self, late: float) -> None:
        """Follow the load (called with the lock held, once per step started ``late``
        seconds after it was due): a lagging queue raises the interval, a prompt one lowers
        it. Multiplicative steps: from 1/60 to 1/15 s in about 70 late steps."""
        self.lag += 0.05 * (late - self.lag)
        if self.lag > self.target_lag:
            self.interval = min(self.max_interval, self.interval * 1.02)
        elif self.lag < self.target_lag / 2:
            self.interval = max(self.min_interval, self.interval / 1.01)

    def _work(self) -> None:
        while (session := self._next()) is not None:
            again = self._run(session)
            key = id(session)
            with self._cond:
                self._running.discard(key)
                self.steps += 1
                if session.closed:
                    self._rewake.pop(key, None)
                    self._last.pop(key, None)
                    continue
                rewake = self._rewake.pop(key, None)
                wanted = [t for t in (again, rewake) if t is not None]
                if wanted:
                    self._push(session, self._earliest(key, min(wanted)))

    def _run(self, session: Steppable) -> float | None:
        """Run one step. This is the boundary where a student's lesson code runs: an
        exception is logged and reported to that student only; the worker goes on."""
        try:
            return session.step(self.clock())
        except Exception as exc:  # noqa: BLE001 -- the lesson-code boundary (see docstring)
            log.exception("a lesson step failed; reporting it to that student")
            session.step_failed(exc)
            return None
