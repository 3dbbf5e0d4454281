"""One class over several backends: presence and instructor commands through the store."""

from __future__ import annotations

import logging
import os
import secrets
import threading
import time
from collections.abc import Callable, Sequence

from jacobian_tutor.app.classroom.member import Member
from jacobian_tutor.app.progress import Here, Present, StoreBase
from jacobian_tutor.lessons.catalog import lesson_class
from jacobian_tutor.lessons.errors import InputError

SYNC_PERIOD = 2.0  # seconds between two presence writes / command polls of a backend
STALE_AFTER = 3 * SYNC_PERIOD  # a presence row older than this: that student is gone

log = logging.getLogger(__name__)


class ClassSync:
    """A backend's share of one class in the shared database, refreshed every few seconds.

    One daemon thread per process runs :meth:`beat` every ``period`` seconds (and at once
    after :meth:`wake`): a single short transaction replaces this backend's ``presence``
    rows with its joined students, and returns the class's commands newer than the last
    one applied, which are then applied to this backend's students: "goto" moves them (and
    tells them so), "check" opens the final concept check for those who owe it. Commands
    queued before the process started are never applied. Each beat also records in the
    students' resume keys where they are (a reload returns them there).
    :meth:`stop` removes this backend's rows.

    Args:
        store: The shared progress database.
        class_key: The class (:attr:`ClassConfig.class_key`).
        students: This process's joined student sessions.
        period: Seconds between two beats.
    """

    def __init__(
        self,
        store: StoreBase,
        class_key: str,
        students: Callable[[], Sequence[Member]],
        period: float = SYNC_PERIOD,
    ) -> None:
        self.store, self.class_key, self.students, self.period = store, class_key, students, period
        self.backend = f"{secrets.token_hex(4)}-{os.getpid()}"
        self.last_command = store.last_command_id()
        self.beats = 0
        self.beat_seconds = 0.0  # duration of the last beat's transaction
        self._wake = threading.Event()
        self._stopping = threading.Event()
        self._thread: threading.Thread | None = None
        self._unlisten: Callable[[], None] = lambda: None
        self._places: dict[str, str] = {}  # student token -> lesson last recorded
        self._left: dict[str, str] = {}  # students gone since the last beat -> their lesson
        self._left_lock = threading.Lock()

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="class-sync", daemon=True)
        self._thread.start()
        # PostgreSQL pushes each command (NOTIFY): every backend beats at once.
        self._unlisten = self.store.listen(self.class_key, self.wake)

    def stop(self) -> None:
        """End the thread and remove this backend's presence rows (a clean shutdown)."""
        self._stopping.set()
        self._unlisten()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=15.0)
        try:
            self.store.leave(self.backend)
        except Exception:  # the database is gone: the rows go stale on their own
            log.exception("could not remove this backend's presence rows")

    def left(self, token: str, lesson: str) -> None:
        """A student of this backend closed their page in ``lesson``: record it at once (a
        beat), so a lesson they switched to since the last beat is where they return."""
        with self._left_lock:
            self._left[token] = lesson
        self.wake()

    def wake(self) -> None:
        """Beat now (a command was just queued here)."""
        self._wake.set()

    def _run(self) -> None:
        while not self._stopping.is_set():
            applied = 0
            try:
                applied = self.beat()
            except Exception:  # a locked or broken database: try again next period
                log.exception("class sync failed")
            # After a command, report the students' new lessons soon rather than in a period.
            self._wake.wait(min(self.period, 0.5) if applied else self.period)
            self._wake.clear()

    def beat(self, now: float | None = None) -> int:
        """Write who is here, fetch and apply new commands; returns the commands applied."""
        sessions = list(self.students())
        here = []
        for s in sessions:
            student, lesson = s.progress.student, s.lesson
            if student is not None:
                checks = len(lesson.check_names()) if lesson is not None else 0
                here.append(Here(student.token, s.display_name, s.lesson_id, checks, id(s)))
        t0 = time.perf_counter()
        commands = self.store.heartbeat(
            self.backend, self.class_key, here, self.last_command, now, STALE_AFTER
        )
        self.beat_seconds = time.perf_counter() - t0
        self.beats += 1
        for command in commands:
            if command.kind == "goto":
                for s in sessions:
                    s.pick_lesson(command.lesson)
                    s.notify("Your instructor moved the class", moved(s, command.lesson), "blue")
            elif command.kind == "check":
                self._open_final_check(sessions)
            else:
                log.warning("unknown class command %r ignored", command.kind)
            self.last_command = max(self.last_command, command.id)
        self._keep_places(here)
        return len(commands)

    def _keep_places(self, here: Sequence[Here]) -> None:
        """Write the lessons of students who moved since the last beat (or left: where they
        were when they left) into their resume keys (every few minutes for all, which slides
        the keys' expiry)."""
        with self._left_lock:
            left, self._left = self._left, {}
        now = {**left, **{h.token: h.lesson for h in here}}
        if self.beats % 60 == 1:  # about every 2 minutes: refresh every key's expiry
            changed = now
        else:
            changed = {t: le for t, le in now.items() if self._places.get(t) != le}
        if changed:
            self.store.keep_places(changed)
            self._places.update(changed)

    def _open_final_check(self, sessions: Sequence[Member]) -> None:
        """Open the final concept check for every student here who owes it (their join
        form knows the class's check and the student)."""
        for s in sessions:
            form = s.join_form
            if form is not None:
                form.offer_check(final=True)

    def present(self) -> list[Present]:
        """The class's students on every backend (rows refreshed within :data:`STALE_AFTER`)."""
        return self.store.present(self.class_key, self.store.clock() - STALE_AFTER)

    def send(self, lesson_id: str, kind: str = "goto") -> int:
        """Queue "go to ``lesson_id``" (or another ``kind`` of command: "check" with
        "post" opens the final concept check) for every backend of the class; returns its
        id."""
        command = self.store.send_command(self.class_key, kind, lesson_id)
        self.wake()
        return command


def moved(member: Member, lesson_id: str) -> str:
    """The note a moved student reads: "… moved the class to <lesson title>"."""
    try:
        title = lesson_class(lesson_id).title
    except (InputError, KeyError, ImportError):  # not offered here (the student is told so)
        title = lesson_id
    return f"Your instructor moved the class to {title}."
