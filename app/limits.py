"""What one visitor may take of a class server: host names, connections, files, log lines.

Pure helpers for :class:`~app.viser_internals.guard.Guard` and the command line:

- :func:`host_allowed`: a request's ``Host`` names this server (DNS rebinding: a page of
  ``evil.example`` whose name the attacker re-points at the class server's address sends
  ``Host: evil.example`` and ``Origin: http://evil.example``, which the Origin check alone
  accepts);
- :func:`raise_open_files`: the open-file soft limit raised to the hard one at start, and
  :func:`open_files` to see how near it the process is;
- :class:`RepeatFilter`: the same log line at most a few times per interval (a visitor's
  flood of bad messages cannot fill the disk through the log).
"""

from __future__ import annotations

import ipaddress
import logging
import os
import resource
import threading
import time
from collections.abc import Iterable
from urllib.parse import urlsplit

WILDCARDS = ("", "0.0.0.0", "::")
LOCAL_NAMES = frozenset({"localhost"})


def host_names(host: str, public: Iterable[str] = ()) -> frozenset[str]:
    """The names a server bound to ``host`` is reached by: ``localhost``, ``host`` itself
    when it is a name, and the ``public`` names (``--public-name``), lower case. Addresses
    (IP literals) are always accepted by :func:`host_allowed` and need not be listed."""
    names = set(LOCAL_NAMES) | {n.strip().lower().rstrip(".") for n in public if n.strip()}
    if host not in WILDCARDS and not _is_ip(host):
        names.add(host.lower().rstrip("."))
    return frozenset(names)


def host_allowed(host: str | None, names: frozenset[str]) -> bool:
    """Whether a request's ``Host`` header (``name[:port]``) is an IP address or one of
    ``names``. A rebinding attack needs a name of its own, never an address."""
    if not host:
        return False
    try:
        name = urlsplit(f"//{host}").hostname
    except ValueError:  # a malformed port or bracket
        return False
    if not name:
        return False
    return _is_ip(name) or name.rstrip(".") in names


def _is_ip(name: str) -> bool:
    try:
        ipaddress.ip_address(name.strip("[]"))
    except ValueError:
        return False
    return True


def raise_open_files() -> tuple[int, int]:
    """Raise this process's open-file soft limit to its hard limit; return (before, now).
    Each websocket holds a file descriptor: the usual soft limit (1,024) is what one
    address exhausted with idle sockets."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if hard == resource.RLIM_INFINITY or soft < hard:
        target = hard if hard != resource.RLIM_INFINITY else max(soft, 1 << 16)
        try:
            resource.setrlimit(resource.RLIMIT_NOFILE, (target, hard))
        except (ValueError, OSError):
            return soft, soft
        return soft, target
    return soft, soft


def open_files() -> tuple[int, int]:
    """(file descriptors open now, the soft limit)."""
    soft = resource.getrlimit(resource.RLIMIT_NOFILE)[0]
    try:
        used = len(os.listdir("/proc/self/fd"))
    except OSError:  # not Linux
        used = -1
    return used, soft


class RepeatFilter(logging.Filter):
    """Pass a log line (same logger, level and message template) at most ``burst`` times per
    ``interval`` seconds; the next one that passes says how many were left out."""

    def __init__(self, burst: int = 5, interval: float = 60.0) -> None:
        super().__init__()
        self.burst, self.interval = burst, interval
        self._lock = threading.Lock()
        self._seen: dict[tuple[str, int, str], tuple[float, int, int]] = {}

    def filter(self, record: logging.LogRecord) -> bool:
        key = (record.name, record.levelno, str(record.msg))
        now = time.monotonic()
        with self._lock:
            start, passed, dropped = self._seen.get(key, (now, 0, 0))
            if now - start >= self.interval:
                start, passed = now, 0
            if passed >= self.burst:
                self._seen[key] = (start, passed, dropped + 1)
                return False
            self._seen[key] = (start, passed + 1, 0)
            if len(self._seen) > 10_000:  # many distinct templates: forget the oldest
                self._seen.pop(next(iter(self._seen)))
        if dropped:
            record.msg = f"{record.msg} [{dropped} like this left out]"
        return True


def quiet_repeats(burst: int = 5, interval: float = 60.0) -> RepeatFilter:
    """Attach one :class:`RepeatFilter` to every handler of the root logger (after
    ``logging.basicConfig``); returns it."""
    flt = RepeatFilter(burst, interval)
    for handler in logging.getLogger().handlers:
        handler.addFilter(flt)
    return flt
