"""The join form: the first thing a classroom connection sees."""

from __future__ import annotations

import logging
import sqlite3
from collections.abc import Callable
from typing import Any

import viser

from app.classroom.config import ClassConfig, same_code
from app.progress import ProgressStore, Student

log = logging.getLogger(__name__)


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
        except sqlite3.Error as exc:  # locked or unwritable: say so plainly, log the rest
            log.warning("join failed on the database: %s", exc)
            self.gui_status.content = "✗ The class database is busy: press Join again."
            return
        self._close()
        self._on_student(student, name)

    def _close(self) -> None:
        self.joined = True
        self._folder.remove()
