"""The instructor's panel: connected students, send-to-lesson, CSV export."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from typing import Any

from jacobian_tutor.app.classroom.config import ClassConfig
from jacobian_tutor.app.classroom.member import Member
from jacobian_tutor.app.names import markdown_text as text
from jacobian_tutor.app.progress import DB_ERRORS, Present
from jacobian_tutor.lessons.catalog import Registry

DASHBOARD_REFRESH = 2.0  # seconds between refreshes of the instructor's table
BUSY = "The class database is busy (another process holds it)."

log = logging.getLogger(__name__)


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
        students: Callable[[], Sequence[Member]],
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
            try:
                csv_text = self.config.store.export_csv(self.config.class_key)
            except DB_ERRORS as exc:
                log.warning("export failed: %s", exc)
                self.gui_status.content = BUSY + " Press Export again in a moment."
                return
            stamp = time.strftime("%Y%m%d-%H%M")
            self.client.send_file_download(f"progress-{stamp}.csv", csv_text.encode())
            self.gui_status.content = "Progress exported."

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
            count = len(sync.present())
        else:
            sessions = list(self.students())
            for session in sessions:
                session.pick_lesson(lesson_id)
            count = len(sessions)
        self.gui_status.content = f"Sent {count} student(s) to {lesson_id}."

    def table(self) -> str:
        """Markdown: one row per connected student — name, lesson, exercises passed — and
        the names locked by wrong PINs (:meth:`locked`)."""
        return self.students_table() + self.locked()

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

    def students_table(self) -> str:
        """Markdown: one row per connected student — name, lesson, exercises passed."""
        if self.config.sync is not None:
            return self.shared_table(self.config.sync.present())
        rows = []
        for s in sorted(self.students(), key=lambda s: s.display_name):
            here = s.progress.passed_count(s.lesson_id)
            total = len(s.lesson.check_names()) if s.lesson is not None else 0
            rows.append(
                f"| {text(s.display_name)} | {text(s.lesson_id)} | {here} of {total} | "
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
            where = f" {text(p.backend)} |" if several else ""
            rows.append(
                f"| {text(p.name)} | {text(p.lesson)} | {p.passed_here} of {p.checks} |"
                f" {p.passed_all} |" + where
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
        try:
            text = self.table()
        except DB_ERRORS as exc:  # locked by another process: keep the last table
            log.warning("dashboard refresh failed: %s", exc)
            self.gui_status.content = BUSY + " The table refreshes when it answers."
            return now + DASHBOARD_REFRESH
        if self.gui_status.content.startswith(BUSY):
            self.gui_status.content = ""
        if text != self.gui_table.content:
            self.gui_table.content = text
        return now + DASHBOARD_REFRESH

    def step_failed(self, exc: Exception) -> None:
        self.gui_status.content = f"Dashboard error: {type(exc).__name__}: {exc}"
