"""Run the tutor (``python -m jacobian_tutor`` arguments), its session steps timed part by part.

``bench/classroom.py --split`` starts its server this way (single process only). Each
:meth:`app.session.Session.step` and its parts (the inputs applied, the lesson's tick, its
view, the render, a flush without a view; ``frame``: the steps that were not held back
for back-pressure) add their thread CPU time to counters; drag
messages taken on the network thread (``Session.drag``) are counted too. SIGUSR1 (the
measured window starts) zeroes the counters, SIGUSR2 (it ends) writes them as JSON to
``$TUTOR_SPLIT``. What the process spends outside the steps (viser's event loop: websocket
reads and writes, serialisation, compression, and the kernel's share) is the process CPU
the caller measured minus the steps' total.

Unlike a profiler this costs two ``thread_time`` calls per wrapped call (≈0.5 µs), so the
server runs at its normal speed.
"""

from __future__ import annotations

import functools
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from jacobian_tutor.app import renderer, session
from jacobian_tutor.app.cli import main
from jacobian_tutor.lessons.framework import base

_lock = threading.Lock()
_cpu: dict[str, float] = {}
_calls: dict[str, int] = {}


def _timed(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = time.thread_time()
        try:
            return fn(*args, **kwargs)
        finally:
            dt = time.thread_time() - t0
            with _lock:
                _cpu[name] = _cpu.get(name, 0.0) + dt
                _calls[name] = _calls.get(name, 0) + 1

    return wrapper


def _install() -> None:
    S, R, L = session.Session, renderer.Renderer, base.Lesson
    S.step = _timed("step", S.step)  # type: ignore[method-assign]
    if hasattr(S, "_step"):  # the frames only (``step`` also counts the held-back checks)
        S._step = _timed("frame", S._step)  # type: ignore[method-assign]
    S._apply = _timed("apply", S._apply)  # type: ignore[method-assign]
    if hasattr(S, "_tick"):  # a tree from before issue 18 (app/pacing.py ticks since)
        S._tick = _timed("tick", S._tick)  # type: ignore[attr-defined]
    else:
        from jacobian_tutor.app.pacing import Pacing as P

        P.tick = _timed("tick", P.tick)  # type: ignore[method-assign]
    S.drag = _timed("drag (network thread)", S.drag)  # type: ignore[method-assign]
    L.view = _timed("view", L.view)  # type: ignore[method-assign]
    R.render = _timed("render", R.render)  # type: ignore[method-assign]
    R.flush = _timed("flush", R.flush)  # type: ignore[method-assign]


def _reset(*_: Any) -> None:
    with _lock:
        _cpu.clear()
        _calls.clear()


def _dump(path: str) -> None:
    with _lock:
        out = {"cpu": dict(_cpu), "calls": dict(_calls)}
    with open(path, "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    target = os.environ["TUTOR_SPLIT"]
    _install()
    signal.signal(signal.SIGUSR1, _reset)
    signal.signal(signal.SIGUSR2, lambda *_: _dump(target))
    sys.exit(main(sys.argv[1:]))
