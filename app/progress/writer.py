"""The one thread that stores attempts: a queue, retries with back-off, lag notices."""

from __future__ import annotations

import logging
import secrets
import sqlite3
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from typing import Protocol

from jacobian_tutor.app.progress.errors import StoreError
from jacobian_tutor.app.progress.records import Attempt

RETRY_FIRST, RETRY_MAX = 0.05, 2.0  # the writer's back-off between two tries, seconds
LAG_NOTICE = 2.0  # seconds an attempt waits before its student hears that saving lags

log = logging.getLogger(__name__)


class AttemptSink(Protocol):
    """Where the writer stores a batch (:class:`app.progress.store.ProgressStore`)."""

    def record_many(self, attempts: Sequence[Attempt]) -> None:
        """Store ``attempts`` in one transaction (all or none), or raise."""


class ProgressWriter:
    """The one thread that stores attempts: a queue, and retries with back-off.

    An attempt leaves the queue only once its transaction has committed, so nothing is
    counted as stored before it is and nothing is lost while the database is locked or
    unwritable: the writer keeps trying (every :data:`RETRY_MAX` seconds at most). When
    an attempt has waited :data:`LAG_NOTICE` seconds its ``notice(False)`` is called once,
    and ``notice(True)`` once it is stored. Errors are logged, never raised to callers.
    """

    def __init__(self, store: AttemptSink) -> None:
        self.store = store
        self.stored = 0  # attempts committed
        self.failures = 0  # failed tries
        self.last_error: str | None = None
        self._queue: deque[Attempt] = deque()
        self._lagging: set[int] = set()  # id() of queued attempts told they lag
        self._cv = threading.Condition()
        self._stopping = False
        self._thread: threading.Thread | None = None

    def submit(self, attempt: Attempt) -> None:
        if attempt.uid is None:  # one id through every retry: stored at most once
            attempt = Attempt(*attempt[:6], uid=secrets.token_hex(12))
        with self._cv:
            self._queue.append(attempt)
            if self._thread is None or not self._thread.is_alive():
                self._stopping = False
                self._thread = threading.Thread(
                    target=self._run, name="progress-writer", daemon=True
                )
                self._thread.start()
            self._cv.notify_all()

    def pending(self, token: str | None = None) -> list[Attempt]:
        """Attempts not stored yet (of one student, or all), oldest first."""
        with self._cv:
            return [a for a in self._queue if token is None or a.token == token]

    def lag(self, now: float | None = None) -> float:
        """Seconds the oldest queued attempt has waited (0: none waiting)."""
        with self._cv:
            if not self._queue:
                return 0.0
            return max(0.0, (time.time() if now is None else now) - self._queue[0].time)

    def flush(self, timeout: float = 5.0) -> bool:
        deadline = time.monotonic() + timeout
        with self._cv:
            while self._queue:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._cv.wait(left)
        return True

    def stop(self, timeout: float = 5.0) -> list[Attempt]:
        """Store what is queued within ``timeout``, end the thread; returns (and logs) the
        attempts that could not be stored."""
        self.flush(timeout)
        with self._cv:
            self._stopping = True
            self._cv.notify_all()
            left = list(self._queue)
        if self._thread is not None:
            self._thread.join(timeout=RETRY_MAX + 1.0)
        for a in left:
            log.error(
                "progress NOT stored (database: %s): token=%s lesson=%s exercise=%s passed=%s"
                " time=%.3f",
                self.last_error, a.token, a.lesson, a.exercise, a.passed, a.time,
            )  # fmt: skip
        return left

    def _run(self) -> None:
        delay = RETRY_FIRST
        while True:
            with self._cv:
                while not self._queue and not self._stopping:
                    self._cv.wait()
                if not self._queue:
                    return
                batch = list(self._queue)
            try:
                self.store.record_many(batch)
            except (sqlite3.Error, StoreError, OSError) as exc:
                self.failures += 1
                if self.last_error is None:
                    log.warning("cannot store progress yet (will retry): %s", exc)
                self.last_error = f"{type(exc).__name__}: {exc}"
                self._tell_lagging()
                if not self._back_off(delay):
                    return
                delay = min(delay * 2, RETRY_MAX)
                continue
            if self.last_error is not None:
                log.warning("progress stored again after %d failed tries", self.failures)
            self.last_error, delay = None, RETRY_FIRST
            with self._cv:
                for _ in batch:
                    self._queue.popleft()
                self.stored += len(batch)
                told = [a for a in batch if id(a) in self._lagging]
                self._lagging -= {id(a) for a in batch}
                self._cv.notify_all()
            for a in told:
                _call(a.notice, True)

    def _back_off(self, delay: float) -> bool:
        """Wait ``delay`` seconds before the next try (new attempts do not cut it short),
        telling each queued attempt that reaches :data:`LAG_NOTICE` meanwhile when it does,
        not at the next failed try (that can be seconds later: a student waited 3 s untold
        while the tries backed off). False when the writer is stopping."""
        deadline = time.monotonic() + delay
        while True:
            with self._cv:
                if self._stopping:
                    return False
                left = deadline - time.monotonic()
                if left <= 0:
                    return True
                due = self._next_lag_due()
                self._cv.wait(left if due is None else min(left, max(due, 0.0)))
                if self._stopping:
                    return False
            self._tell_lagging()

    def _next_lag_due(self) -> float | None:
        """Seconds until the oldest attempt not yet told reaches :data:`LAG_NOTICE` (call
        with the lock held), or None."""
        now = time.time()
        waits = [a.time + LAG_NOTICE - now for a in self._queue if id(a) not in self._lagging]
        return min(waits) if waits else None

    def _tell_lagging(self) -> None:
        now = time.time()
        with self._cv:
            late = [
                a for a in self._queue if now - a.time >= LAG_NOTICE and id(a) not in self._lagging
            ]
            self._lagging |= {id(a) for a in late}
        for a in late:
            _call(a.notice, False)


def _call(notice: Callable[[bool], None] | None, saved: bool) -> None:
    if notice is not None:
        try:
            notice(saved)
        except Exception:  # a student's page went away: their notice does not matter
            log.exception("progress notice failed")
