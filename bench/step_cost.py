"""Where one student's update goes, without a network: CPU time per part of a session step.

For each lesson with a target (× robot) a real :class:`~app.session.Session` is built on
a client-less viser server (its client API queues messages as for a browser); then
``--steps`` times: the target moves a little (as a 20 Hz drag does), the session steps
with the wall time advanced by ``--dt`` (a frame at 15 Hz by default), and the thread CPU
time of each part is summed: the lesson's input and tick, its view, the render (scene +
panel diffing, viser handle writes) — and viser's serialisation of what was queued
(``Message.as_serializable_dict`` + msgpack, as its sender does per frame). CPU time of
this thread only, so other jobs on the machine barely change it.

Run: ``python bench/step_cost.py [--steps 300] [--dt 0.0667] [--load 0,1] [--repeat 3]``;
``--load`` sets the scheduler load the session sees (1: a full class, the smallest
simulation budget per frame); each number is the minimum over ``--repeat`` runs (the
machine's other jobs only ever add time).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import msgspec
import numpy as np

ROOT = Path(os.environ.get("TUTOR_ROOT", Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(ROOT))

import viser  # noqa: E402
from viser.transforms import SO3  # noqa: E402

from jacobian_tutor.app import session as session_mod  # noqa: E402
from jacobian_tutor.app.arms import SharedRobots  # noqa: E402
from jacobian_tutor.app.scheduler import Scheduler  # noqa: E402
from jacobian_tutor.app.session import Session  # noqa: E402
from jacobian_tutor.lessons.catalog import Registry  # noqa: E402

try:
    from jacobian_tutor.app.viser_internals.wire import kind
except ImportError:  # a tree from before issue 18
    from jacobian_tutor.app.wire import kind  # type: ignore[no-redef]

CASES = (
    "velocity-control:planar2",
    "velocity-control:planar3",
    "nullspace:planar3",
    "nullspace:panda",
    "task-space-control:panda",
    "task-space-control:ur5",
)


class Client:
    """A client handle made of a client-less viser server; keeps the queued messages."""

    def __init__(self) -> None:
        self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        self.scene, self.gui = self.server.scene, self.server.gui
        self.camera = SimpleNamespace(position=None, look_at=None)
        self.queued: list[Any] = []
        websock = self.server._websock_server
        websock.queue_message = self.queued.append

    def atomic(self) -> Any:
        return self.server.atomic()

    def flush(self) -> None:
        pass

    def add_notification(self, title: str, body: str, **kwargs: Any) -> Any:
        return SimpleNamespace(remove=lambda: None)


class Stepper:
    """The scheduler's side, synchronously, with a settable load."""

    def __init__(self, load: float) -> None:
        self.load = load
        self.now = time.monotonic()  # the wall time the session sees (advanced by --dt)
        self.inner = Scheduler(workers=0, min_interval=0.0, clock=lambda: self.now)

    def wake(self, session: Any, at: float | None = None) -> None:
        pass

    def forget(self, session: Any) -> None:
        pass


def timed(parts: dict[str, float], name: str, obj: Any, method: str) -> None:
    """Wrap ``obj.method`` to add its thread CPU time to ``parts[name]``."""
    inner = getattr(obj, method)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = time.thread_time()
        try:
            return inner(*args, **kwargs)
        finally:
            parts[name] += time.thread_time() - t0

    setattr(obj, method, wrapper)


def drag(s: Any, wxyz: tuple[float, ...], T: np.ndarray) -> None:
    """Move the target to ``T`` (orientation ``wxyz``) as a browser drag does: the gizmo
    keeps the pose (as the guard's fast path stores it) and the session is told; the
    step takes the pose from the gizmo. A tree from before the typed mailbox (issue 18)
    is driven the same way through its ``_record_drag``."""
    gizmo = s.renderer.scene.target
    gizmo.drag(wxyz, tuple(float(v) for v in T[:3, 3]), 0)
    if hasattr(s, "target_moved"):
        s.target_moved(gizmo)
    else:
        s._record_drag(gizmo)


def measure(case: str, steps: int, dt: float, load: float, shared: SharedRobots) -> dict:
    lesson_id, robot = case.split(":")
    client = Client()
    stepper = Stepper(load)
    s = Session(client, Registry(), shared, stepper, lesson_id, robot)  # type: ignore[arg-type]
    stepper.inner._run(s)
    lesson = s.lesson
    assert lesson is not None and s.renderer is not None
    if lesson_id == "task-space-control":
        lesson.set_control("run", True)
    T0 = np.array(lesson.target(), dtype=float)
    wxyz = tuple(float(v) for v in SO3.from_matrix(T0[:3, :3]).wxyz)
    parts = dict.fromkeys(("input+tick", "view", "render", "serialise"), 0.0)
    timed(parts, "input+tick", lesson, "set_target")
    timed(parts, "input+tick", lesson, "tick")
    timed(parts, "view", lesson, "view")
    timed(parts, "render", s.renderer, "render")
    timed(parts, "render", s.renderer, "flush")
    client.queued.clear()
    sim = 0.0
    frames_with_poses = 0
    total0 = time.thread_time()
    for k in range(steps):
        T = T0.copy()
        a = 2 * np.pi * k / (2.0 / dt)
        T[0, 3] += 0.04 * (np.cos(a) - 1.0)
        T[1, 3] += 0.04 * np.sin(a)
        drag(s, wxyz, T)
        stepper.now += dt
        t_sim = getattr(lesson, "t_sim", None)
        stepper.inner._run(s)
        if t_sim is not None:
            sim += lesson.t_sim - t_sim
        t0 = time.thread_time()
        queued, client.queued[:] = list(client.queued), []
        frames_with_poses += any(kind(m) == "SetOrientationMessage" for m in queued)
        for m in queued:
            msgspec.msgpack.encode(m.as_serializable_dict())
        parts["serialise"] += time.thread_time() - t0
    total = time.thread_time() - total0
    client.server.stop()
    out = {k: 1e3 * v / steps for k, v in parts.items()}
    out["total"] = 1e3 * total / steps
    out["sim per frame"] = sim / steps if sim else float("nan")
    out["frames with poses"] = frames_with_poses / steps
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", default=",".join(CASES))
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--dt", type=float, default=1 / 15, help="wall seconds between frames")
    p.add_argument("--load", default="0,1", help="scheduler loads to measure at")
    p.add_argument("--repeat", type=int, default=3, help="runs per number (the minimum)")
    a = p.parse_args()
    shared_server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    shared = SharedRobots(shared_server.scene)
    try:  # where the budget lives (app/pacing.py since issue 18)
        from jacobian_tutor.app import pacing as where
    except ImportError:
        where = session_mod  # type: ignore[assignment]
    budget = getattr(where, "SIM_BUDGET", "(none)")
    print(
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; ms of thread CPU per update "
        f"(a drag move + one frame {a.dt * 1e3:.0f} ms after the last); "
        f"budget {budget}\n"
    )
    print(
        "| case | load | input+tick | view | render | serialise | total | sim s/frame "
        "| frames moving the arm |\n|:--|--:|--:|--:|--:|--:|--:|--:|--:|"
    )
    for case in a.cases.split(","):
        for load in [float(x) for x in a.load.split(",")]:
            runs = [measure(case, a.steps, a.dt, load, shared) for _ in range(a.repeat)]
            r = {k: min(x[k] for x in runs) for k in runs[0]}
            print(
                f"| {case} | {load:g} | {r['input+tick']:.2f} | {r['view']:.2f} "
                f"| {r['render']:.2f} | {r['serialise']:.2f} | {r['total']:.2f} "
                f"| {r['sim per frame']:.3f} | {100 * r['frames with poses']:.0f} % |",
                flush=True,
            )
    shared_server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
