"""A class on one server: the access code, the join form, progress, the instructor's view.

- :class:`ClassConfig`: the class code (None: no code asked), the instructor code, the
  progress store, and whether to ask a name at all (a local single-user tutor does not).
- :class:`JoinForm`: shown to a new connection before any lesson is built for it. A wrong
  code gets a message and costs nothing else; the instructor code opens the dashboard.
- :class:`ProgressRecorder`: writes each exercise check to the store as it happens and
  restores a returning student's passes into a new lesson.
- :class:`Dashboard`: the instructor's panel — connected students, their lesson and passed
  exercises, "send everyone to a lesson", and a CSV export.
- :class:`ClassSync`: one per process of a class with a store: every :data:`SYNC_PERIOD`
  seconds, in one transaction, it writes who is connected here (``presence``) and fetches
  the instructor's new commands, which it applies to its own students. With several
  backends behind nginx, the dashboard thus sees, and sends, the whole class.
"""

from __future__ import annotations

import hmac
import logging
import os
import secrets
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import viser

from app.gui import cell
from app.progress import Here, Present, ProgressStore, Student
from app.registry import Registry
from lessons.base import Lesson
from lessons.view import View

if TYPE_CHECKING:
    from app.session import Session

CODE_ALPHABET = "ABCDEFGHJKLMNPQRSTUVWXYZ23456789"  # no 0/O, 1/I: easy to read aloud
LOCAL_STUDENT = ("you", "local")  # the one student of a local, code-less tutor
DASHBOARD_REFRESH = 2.0  # seconds between refreshes of the instructor's table
SYNC_PERIOD = 2.0  # seconds between two presence writes / command polls of a backend
STALE_AFTER = 3 * SYNC_PERIOD  # a presence row older than this: that student is gone

log = logging.getLogger(__name__)


def new_code(length: int = 6) -> str:
    """A random class code such as ``K7Q2MX``."""
    return "".join(secrets.choice(CODE_ALPHABET) for _ in range(length))


def same_code(typed: object, code: str) -> bool:
    """Whether a typed code matches (case-insensitive, spaces ignored, constant time)."""
    if not isinstance(typed, str) or len(typed) > 64:
        return False
    cleaned = "".join(typed.split()).upper()
    return hmac.compare_digest(cleaned.encode(), code.upper().encode())


@dataclass
class ClassConfig:
    """How students get in and where their progress goes.

    Attributes:
        store: The progress database (None: progress is not kept).
        class_code: Code a student must type (None: no code).
        instructor_code: Code that opens the instructor dashboard (None: no dashboard).
        ask_name: Show the join form (False: a local tutor for one person, no form).
        sync: This process's presence/command job (set by the server of a class with a
            store; None: the dashboard sees only this process's students).
    """

    store: ProgressStore | None = None
    class_code: str | None = None
    instructor_code: str | None = None
    ask_name: bool = False
    sync: ClassSync | None = field(default=None, repr=False, compare=False)

    @property
    def class_key(self) -> str:
        """The class a student's progress is filed under."""
        return self.class_code or LOCAL_STUDENT[1]


class JoinForm:
    """The first thing a classroom connection sees: class code and name, then "Join".

    Args:
        gui: The connection's own GUI (``client.gui``).
        config: The class.
        on_student: Called with the :class:`Student` once code and name are accepted.
        on_instructor: Called when the instructor code is typed.
    """

    def __init__(
        self,
        gui: viser.GuiApi,
        config: ClassConfig,
        on_student: Callable[[Student | None, str], None],
        on_instructor: Callable[[], None],
    ) -> None:
        self.config = config
        self.joined = False
        self._folder = gui.add_folder("Join the class", order=-1.0)
        with self._folder:
            intro = "Type the class code your instructor gave you and your name."
            if config.class_code is None:
                intro = "Type your name: your progress is kept under it."
            self.gui_intro = gui.add_markdown(intro)
            self.gui_code = (
                gui.add_text("Class code", "") if config.class_code is not None else None
            )
            self.gui_name = gui.add_text("Your name", "")
            self.gui_join = gui.add_button("Join")
            self.gui_status = gui.add_markdown("")
        self._on_student, self._on_instructor = on_student, on_instructor

        @self.gui_join.on_click
        def _(_: Any) -> None:
            self.submit()

    def submit(self) -> None:
        """Check the code and name typed; join, open the dashboard, or say what is wrong."""
        if self.joined:
            return
        typed = self.gui_code.value if self.gui_code is not None else ""
        cfg = self.config
        if cfg.instructor_code is not None and same_code(typed, cfg.instructor_code):
            self._close()
            self._on_instructor()
            return
        if cfg.class_code is not None and not same_code(typed, cfg.class_code):
            self.gui_status.content = "✗ That class code is not right: ask your instructor."
            return
        try:
            name = ProgressStore.clean_name(self.gui_name.value)
            student = cfg.store.student(name, cfg.class_key) if cfg.store is not None else None
        except ValueError as exc:
            self.gui_status.content = f"✗ {exc}"
            return
        self._close()
        self._on_student(student, name)

    def _close(self) -> None:
        self.joined = True
        self._folder.remove()


class ProgressRecorder:
    """Keeps one student's exercise results in the store, as they happen."""

    def __init__(self, store: ProgressStore | None, student: Student | None) -> None:
        self.store, self.student = store, student
        self._seen: dict[tuple[str, str], tuple[bool, str]] = {}

    def restore(self, lesson_id: str, lesson: Lesson) -> None:
        """Mark the checks this student passed before (another visit, a restart) as passed."""
        if self.store is None or self.student is None:
            return
        names = {name for name, _ in lesson.check_names()}
        for done_lesson, exercise in self.store.passed(self.student.token, lesson_id):
            if done_lesson == lesson_id and exercise in names:
                lesson.passed[exercise] = True
                lesson.feedback.setdefault(exercise, "passed on an earlier visit")
        for check in lesson.view().checks:
            self._seen[(lesson_id, check.name)] = (check.passed, check.feedback)

    def record(self, lesson_id: str, view: View) -> None:
        """Store every check whose result or feedback changed since last time (an attempt)."""
        if self.store is None or self.student is None:
            return
        for check in view.checks:
            key, state = (lesson_id, check.name), (check.passed, check.feedback)
            if self._seen.get(key) != state:
                self._seen[key] = state
                if check.feedback or check.passed:
                    self.store.record(self.student.token, lesson_id, check.name, check.passed)

    def passed_count(self, lesson_id: str | None = None) -> int:
        """Distinct exercises this student has passed (in one lesson, or in all)."""
        if self.store is None or self.student is None:
            return 0
        return len(self.store.passed(self.student.token, lesson_id))


class Dashboard:
    """The instructor's panel, refreshed every few seconds by the scheduler.

    Args:
        client: The instructor's connection (a ``viser.ClientHandle``).
        registry: The lessons offered.
        config: The class.
        students: Returns the connected student sessions.
    """

    closed = False

    def __init__(
        self,
        client: Any,
        registry: Registry,
        config: ClassConfig,
        students: Callable[[], Sequence[Session]],
    ) -> None:
        self.client, self.config, self.students = client, config, students
        gui = client.gui
        with gui.add_folder("Instructor dashboard", order=-1.0):
            code = config.class_code or "(none: --no-code)"
            self.gui_header = gui.add_markdown(f"Class code: **{code}**")
            self.gui_table = gui.add_markdown("_no students yet_")
            self.gui_lesson = gui.add_dropdown("Lesson", tuple(registry.ids()))
            self.gui_send = gui.add_button("Send everyone to this lesson")
            self.gui_export = gui.add_button("Export progress (CSV)")
            self.gui_status = gui.add_markdown("")

        @self.gui_send.on_click
        def _(_: Any) -> None:
            self.send(self.gui_lesson.value)

        @self.gui_export.on_click
        def _(_: Any) -> None:
            if self.config.store is None:
                self.gui_status.content = "Progress is not stored (no database)."
                return
            csv_text = self.config.store.export_csv(self.config.class_key)
            stamp = time.strftime("%Y%m%d-%H%M")
            self.client.send_file_download(f"progress-{stamp}.csv", csv_text.encode())
            self.gui_status.content = "Progress exported."

    def send(self, lesson_id: str) -> None:
        """Send every student of the class to a lesson: through the database to every
        backend (this one included), or directly to this process's students (no store)."""
        sync = self.config.sync
        if sync is not None:
            sync.send(lesson_id)
            count = len(sync.present())
        else:
            sessions = list(self.students())
            for session in sessions:
                session.pick_lesson(lesson_id)
            count = len(sessions)
        self.gui_status.content = f"Sent {count} student(s) to {lesson_id}."

    def table(self) -> str:
        """Markdown: one row per connected student — name, lesson, exercises passed."""
        if self.config.sync is not None:
            return self.shared_table(self.config.sync.present())
        rows = []
        for s in sorted(self.students(), key=lambda s: s.display_name):
            here = s.progress.passed_count(s.lesson_id)
            total = len(s.lesson.check_names()) if s.lesson is not None else 0
            rows.append(
                f"| {cell(s.display_name)} | {s.lesson_id} | {here} of {total} | "
                f"{s.progress.passed_count()} |"
            )
        if not rows:
            return "_no students connected_"
        head = "| student | lesson | passed here | passed in all |\n|:--|:--|--:|--:|\n"
        return f"**{len(rows)} student(s) connected**\n\n" + head + "\n".join(rows)

    @staticmethod
    def shared_table(present: Sequence[Present]) -> str:
        """The table from the presence rows of every backend (a backend column if several)."""
        if not present:
            return "_no students connected_"
        several = len({p.backend for p in present}) > 1
        rows = []
        for p in present:
            where = f" {p.backend} |" if several else ""
            rows.append(
                f"| {cell(p.name)} | {p.lesson} | {p.passed_here} of {p.checks} | {p.passed_all} |"
                + where
            )
        head = "| student | lesson | passed here | passed in all |"
        rule = "|:--|:--|--:|--:|"
        if several:
            head, rule = head + " backend |", rule + ":--|"
        backends = f" on {len({p.backend for p in present})} backends" if several else ""
        return (
            f"**{len(rows)} student(s) connected{backends}**\n\n"
            + f"{head}\n{rule}\n"
            + "\n".join(rows)
        )

    def step(self, now: float) -> float | None:
        """Refresh the table; run again in :data:`DASHBOARD_REFRESH` seconds."""
        if self.closed:
            return None
        text = self.table()
        if text != self.gui_table.content:
            self.gui_table.content = text
        return now + DASHBOARD_REFRESH

    def step_failed(self, exc: Exception) -> None:
        self.gui_status.content = f"Dashboard error: {type(exc).__name__}: {exc}"


class ClassSync:
    """A backend's share of one class in the shared database, refreshed every few seconds.

    One daemon thread per process runs :meth:`beat` every ``period`` seconds (and at once
    after :meth:`wake`): a single short transaction replaces this backend's ``presence``
    rows with its joined students, and returns the class's commands newer than the last
    one applied, which are then applied to this backend's students. Commands queued before
    the process started are never applied. :meth:`stop` removes this backend's rows.

    Args:
        store: The shared progress database.
        class_key: The class (:attr:`ClassConfig.class_key`).
        students: This process's joined student sessions.
        period: Seconds between two beats.
    """

    def __init__(
        self,
        store: ProgressStore,
        class_key: str,
        students: Callable[[], Sequence[Session]],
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

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="class-sync", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """End the thread and remove this backend's presence rows (a clean shutdown)."""
        self._stopping.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=15.0)
        try:
            self.store.leave(self.backend)
        except Exception:  # the database is gone: the rows go stale on their own
            log.exception("could not remove this backend's presence rows")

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
                here.append(Here(student.token, s.display_name, s.lesson_id, checks))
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
            else:
                log.warning("unknown class command %r ignored", command.kind)
            self.last_command = max(self.last_command, command.id)
        return len(commands)

    def present(self) -> list[Present]:
        """The class's students on every backend (rows refreshed within :data:`STALE_AFTER`)."""
        return self.store.present(self.class_key, time.time() - STALE_AFTER)

    def send(self, lesson_id: str) -> int:
        """Queue "go to ``lesson_id``" for every backend of the class; returns its id."""
        command = self.store.send_command(self.class_key, "goto", lesson_id)
        self.wake()
        return command
