"""Back-off for wrong codes and PINs, per connection and per address.

A few wrong tries are free (a typo); after that each further wrong try makes the next one
wait twice as long, up to :data:`MAX_DELAY`. While a key must wait, a try is not checked
at all (so it cannot be used to guess). Keys are forgotten :data:`FORGET_AFTER` seconds
after their last failure, and at most :data:`MAX_KEYS` are kept.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Hashable

FREE_TRIES = 5  # wrong tries before any waiting
FIRST_DELAY = 1.0  # seconds after the first wrong try beyond the free ones
MAX_DELAY = 60.0
FORGET_AFTER = 15 * 60.0
MAX_KEYS = 10_000


class Throttle:
    """Failure counts and waiting times by key (a connection, an address)."""

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self.clock = clock
        self._state: dict[Hashable, tuple[int, float, float]] = {}  # failures, until, last
        self._lock = threading.Lock()

    def wait(self, *keys: Hashable) -> float:
        """Seconds before a try with these keys may be checked (0: now)."""
        now = self.clock()
        with self._lock:
            return max((s[1] - now for k in keys if (s := self._state.get(k))), default=0.0)

    def failed(self, *keys: Hashable) -> None:
        """A wrong try: count it for every key, and make the next one wait if due."""
        now = self.clock()
        with self._lock:
            if len(self._state) >= MAX_KEYS:
                self._forget(now)
            for key in keys:
                failures, until, _ = self._state.get(key, (0, 0.0, now))
                failures += 1
                if failures > FREE_TRIES:
                    until = now + min(FIRST_DELAY * 2 ** (failures - FREE_TRIES - 1), MAX_DELAY)
                self._state[key] = (failures, until, now)

    def succeeded(self, *keys: Hashable) -> None:
        with self._lock:
            for key in keys:
                self._state.pop(key, None)

    def _forget(self, now: float) -> None:
        old = [k for k, s in self._state.items() if now - s[2] > FORGET_AFTER]
        for key in old:
            del self._state[key]
        while len(self._state) >= MAX_KEYS:  # still full: drop the oldest
            del self._state[min(self._state, key=lambda k: self._state[k][2])]
