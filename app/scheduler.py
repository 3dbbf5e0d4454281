"""The one place that decides when each student's lesson steps.

Callbacks from viser never compute: they record the latest input on the session and call
:meth:`Scheduler.wake`. A small pool of worker threads then steps due sessions, each at most
once per ``min_interval`` (a burst of slider or gizmo events becomes one lesson step and one
render), a session never on two workers at once, an idle session never. A step returns when
it wants to run again (an animating lesson at ``tick_interval``, a throttled plot), which is
how ticking and the 10 Hz plot limit are driven without a timer per session.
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
    """

    def __init__(
        self,
        workers: int = 2,
        min_interval: float = 1.0 / 60.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.workers = workers
        self.min_interval = min_interval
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
        earlier only. The step never runs sooner than ``min_interval`` after the last one.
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
            when = max(when, last + self.min_interval)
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
                self._last[key] = self.clock()
                return session
            return None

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
