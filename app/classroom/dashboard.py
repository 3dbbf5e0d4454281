"""The instructor's panel: who is where and who is stuck, which questions failed, the
concept check's gain, "send everyone to a lesson", the CSV download and a student's PIN
reset (:mod:`app.classroom.pin_reset`).

Everything shown is derived from what is stored (:mod:`app.classroom.stats`): the attempts
give attempts, first tries and wrong answers in a row; presence gives each connected
student's lesson. The dashboard itself remembers only since when it has seen each student
in their current lesson (for "no progress for some minutes").
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from typing import Any

from jacobian_tutor.app.classroom import stats, tables
from jacobian_tutor.app.classroom.concept import POST, PRE, gains
from jacobian_tutor.app.classroom.config import ClassConfig
from jacobian_tutor.app.classroom.export import class_csv
from jacobian_tutor.app.classroom.member import Member
from jacobian_tutor.app.classroom.pin_reset import PinReset
from jacobian_tutor.app.names import markdown_text as text
from jacobian_tutor.app.progress import DB_ERRORS, Tried
from jacobian_tutor.lessons.catalog import Registry

DASHBOARD_REFRESH = 2.0  # seconds between refreshes of the instructor's tables
BUSY = "The class database is busy (another process holds it)."

log = logging.getLogger(__name__)


class Connected:
    """A connected student as the dashboard gathers them (merged over their tabs)."""

    def __init__(
        self, token: str, name: str, lesson: str, checks: int, passed: int, backend: str = ""
    ) -> None:
        self.token, self.name, self.lesson, self.checks = token, name, lesson, checks
        self.passed, self.tabs, self.backend = passed, 1, backend


class Dashboard:
    """The instructor's panel, refreshed every few seconds by the scheduler.

    Args:
        client: The instructor's connection (a ``viser.ClientHandle``).
        registry: The lessons offered.
        config: The class.
        students: Returns the connected student sessions (of this process).
        clock: Seconds since the epoch (tests pass their own).
    """

    closed = False

    def __init__(
        self,
        client: Any,
        registry: Registry,
        config: ClassConfig,
        students: Callable[[], Sequence[Member]],
        clock: Callable[[], float] = time.time,
    ) -> None:
        self.client, self.config, self.students, self.clock = client, config, students, clock
        self._since: dict[str, tuple[str, float]] = {}  # token -> (lesson, first seen in it)
        gui = client.gui
        with gui.add_folder("Instructor dashboard", order=-1.0):
            code = config.class_code or "(none: --no-code)"
            self.gui_header = gui.add_markdown(f"Class code: **{code}**")
            self.gui_table = gui.add_markdown("_no students yet_")
            self.gui_lesson = gui.add_dropdown("Lesson", tuple(registry.ids()))
            self.gui_send = gui.add_button("Send everyone to this lesson")
            self.gui_export = gui.add_button("Download progress (CSV)")
            self.gui_status = gui.add_markdown("")
        with gui.add_folder("Questions across the class", order=0.0):
            self.gui_sort = gui.add_dropdown("Sort by", tuple(stats.SORTS))
            self.gui_questions = gui.add_markdown("_no answers yet_")
        with gui.add_folder("Each student, each question", order=1.0, expand_by_default=False):
            self.gui_detail = gui.add_markdown("_no answers yet_")
        self.gui_gain = self.gui_check = None
        if config.concept is not None:
            with gui.add_folder("Concept check: learning gain", order=2.0):
                self.gui_gain = gui.add_markdown("")
                self.gui_check = gui.add_button("Start the final concept check")

            @self.gui_check.on_click
            def _(_: Any) -> None:
                self.start_final_check()

        self.pin_reset = PinReset(gui, config) if config.store is not None else None

        @self.gui_send.on_click
        def _(_: Any) -> None:
            self.send(self.gui_lesson.value)

        @self.gui_export.on_click
        def _(_: Any) -> None:
            self.export()

        @self.gui_sort.on_update
        def _(_: Any) -> None:
            self.refresh()

    # -- actions ------------------------------------------------------------------------
    def export(self) -> bytes | None:
        """Send the class's CSV to the instructor's browser, saved at once (no link)."""
        if self.config.store is None:
            self.gui_status.content = "Progress is not stored (no database)."
            return None
        try:
            rows = self.config.store.history(self.config.class_key)
        except DB_ERRORS as exc:
            log.warning("export failed: %s", exc)
            self.gui_status.content = BUSY + " Press Download again in a moment."
            return None
        data = class_csv(rows, self.config.concept).encode()
        stamp = time.strftime("%Y%m%d-%H%M")
        name = f"progress-{stamp}.csv"
        self.client.send_file_download(name, data, save_immediately=True)
        self.gui_status.content = f"Downloaded {name} ({len(rows)} attempts)."
        return data

    def send(self, lesson_id: str) -> None:
        """Send every student of the class to a lesson: through the database to every
        backend (this one included), or directly to this process's students (no store)."""
        try:
            self._send(lesson_id)
        except DB_ERRORS as exc:
            log.warning("send failed: %s", exc)
            self.gui_status.content = BUSY + " Press Send again in a moment."

    def _send(self, lesson_id: str) -> None:
        sync = self.config.sync
        if sync is not None:
            sync.send(lesson_id)
            count = len({p.token for p in sync.present()})
        else:
            sessions = list(self.students())
            for session in sessions:
                session.pick_lesson(lesson_id)
            count = len(sessions)
        self.gui_status.content = f"Sent {count} student(s) to {lesson_id}."

    def start_final_check(self) -> None:
        """Open the final concept check for every student (now and as they join)."""
        sync = self.config.sync
        if sync is None:
            self.gui_status.content = "The concept check needs the class database."
            return
        try:
            sync.send("post", kind="check")
        except DB_ERRORS as exc:
            log.warning("final check not started: %s", exc)
            self.gui_status.content = BUSY + " Press the button again in a moment."
            return
        self.gui_status.content = "The final concept check is open for every student."

    # -- what is shown ------------------------------------------------------------------
    def connected(self) -> list[Connected]:
        """The connected sessions: a student open in two places (two laptops, two tabs)
        is two rows, each saying so, so a shared PIN is visible."""
        found: list[Connected] = []
        if self.config.sync is not None:
            for p in self.config.sync.present():
                found.append(
                    Connected(p.token, p.name, p.lesson, p.checks, p.passed_here, p.backend)
                )
        else:
            for i, s in enumerate(self.students()):
                student = s.progress.student
                token = student.token if student is not None else f"session-{i}"
                checks = len(s.lesson.check_names()) if s.lesson is not None else 0
                passed = s.progress.passed_count(s.lesson_id)
                found.append(Connected(token, s.display_name, s.lesson_id, checks, passed))
        open_in: dict[str, int] = {}
        for c in found:
            open_in[c.token] = open_in.get(c.token, 0) + 1
        for c in found:
            c.tabs = open_in[c.token]
        return found

    def rows(self, here: Sequence[Connected], history: Sequence[Tried]) -> list[tables.Row]:
        """The students' table rows: records, stuck flags, concept-check progress."""
        now = self.clock()
        recs = stats.records(history)
        pre = {r.token for r in history if r.lesson == PRE}
        post = {r.token for r in history if r.lesson == POST}
        rows = []
        for h in here:
            lesson, since = self._since.get(h.token, ("", now))
            if lesson != h.lesson:
                since = now
            self._since[h.token] = (h.lesson, since)
            rec = recs.get(h.token)
            concept = ""
            if self.config.concept is not None:
                concept = "check: " + (
                    "before ✓ after ✓" if h.token in post else "before ✓" if h.token in pre else "—"
                )
            rows.append(
                tables.Row(
                    h.name,
                    h.lesson,
                    h.passed,
                    h.checks,
                    rec,
                    stats.stuck_reason(rec, since, now),
                    h.tabs,
                    concept,
                )
            )
        return rows

    def locked(self) -> str:
        """Markdown: the class's names past their free wrong PINs (someone may be guessing),
        or nothing."""
        store = self.config.store
        if store is None or not self.config.ask_name:
            return ""
        names = store.locked_names(self.config.class_key)
        if not names:
            return ""
        listed = ", ".join(
            f"{text(name)} ({failures} wrong PINs" + (f", waits {wait:.0f} s)" if wait else ")")
            for name, failures, wait in names
        )
        return f"\n\n**Locked names** (too many wrong PINs): {listed}"

    def render(self) -> dict[str, str]:
        """Every table's markdown, by element name (raises one of ``DB_ERRORS`` if busy)."""
        here = self.connected()
        store = self.config.store
        history = store.history(self.config.class_key) if store is not None else []
        recs = stats.records(history)
        out = {
            "table": tables.students_table(self.rows(here, history), len({c.backend for c in here}))
            + self.locked(),
            "questions": tables.questions_table(
                stats.class_questions(recs.values(), self.gui_sort.value)
            ),
            "detail": tables.detail_table(list(recs.values())),
        }
        if self.config.concept is not None:
            out["gain"] = tables.gains_table(
                self.config.concept, gains(self.config.concept, history)
            )
        return out

    def refresh(self) -> None:
        """Recompute and show every table (only the changed ones are sent)."""
        try:
            texts = self.render()
        except DB_ERRORS as exc:  # locked by another process: keep the last tables
            log.warning("dashboard refresh failed: %s", exc)
            self.gui_status.content = BUSY + " The tables refresh when it answers."
            return
        if self.pin_reset is not None:
            try:
                self.pin_reset.refresh()
            except DB_ERRORS as exc:
                log.warning("dashboard refresh failed: %s", exc)  # the names stay as they were
        if self.gui_status.content.startswith(BUSY):
            self.gui_status.content = ""
        for name, content in texts.items():
            handle = getattr(self, f"gui_{name}")
            if handle is not None and content != handle.content:
                handle.content = content

    def step(self, now: float) -> float | None:
        """Refresh the tables; run again in :data:`DASHBOARD_REFRESH` seconds."""
        if self.closed:
            return None
        self.refresh()
        return now + DASHBOARD_REFRESH

    def step_failed(self, exc: Exception) -> None:
        self.gui_status.content = f"Dashboard error: {type(exc).__name__}: {exc}"
