"""The join form: the first thing a classroom connection sees."""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from typing import Any

import viser

from jacobian_tutor.app.classroom.config import ClassConfig, same_code
from jacobian_tutor.app.progress import DB_ERRORS, ProgressStore, Student, WrongPin

log = logging.getLogger(__name__)

PIN_LABEL = "PIN (4 to 8 digits)"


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
        address: str | None = None,
    ) -> None:
        self.config = config
        self.joined = False
        self.address = address  # where the connection comes from (set by the server)
        self._folder = gui.add_folder("Join the class", order=-1.0)
        with self._folder:
            if config.class_code is not None:
                intro = "Type the class code your instructor gave you and your name."
                code_label = "Class code"
            else:
                intro = "Type your name: your progress is kept under it."
                code_label = "Instructor code (instructors only)"
            if config.store is not None:
                intro += " The first time, choose a PIN: you need it to come back."
            self.gui_intro = gui.add_markdown(intro)
            self.gui_code = (
                gui.add_text(code_label, "")
                if config.class_code is not None or config.instructor_code is not None
                else None
            )
            self.gui_name = gui.add_text("Your name", "")
            self.gui_pin = gui.add_text(PIN_LABEL, "") if config.store is not None else None
            self.gui_join = gui.add_button("Join")
            self.gui_status = gui.add_markdown("")
        self._on_student, self._on_instructor = on_student, on_instructor

        @self.gui_join.on_click
        def _(_: Any) -> None:
            self.submit()

    def submit(self) -> None:
        """Check the code, name and PIN typed; join, open the dashboard, or say what is
        wrong. Wrong codes and PINs make the next try wait (per connection and address)."""
        if self.joined:
            return
        cfg = self.config
        keys = (("connection", id(self)), ("address", self.address))
        wait = cfg.throttle.wait(*keys)
        if wait > 0:  # not even checked: a wait cannot be used to guess
            self.gui_status.content = (
                f"✗ Too many wrong tries: wait {math.ceil(wait)} s, then press Join again."
            )
            return
        typed = self.gui_code.value if self.gui_code is not None else ""
        if cfg.instructor_code is not None and same_code(typed, cfg.instructor_code):
            cfg.throttle.succeeded(keys[0])
            self._close()
            self._on_instructor()
            return
        if cfg.class_code is not None and not same_code(typed, cfg.class_code):
            cfg.throttle.failed(*keys)
            self.gui_status.content = "✗ That class code is not right: ask your instructor."
            return
        if cfg.class_code is None and isinstance(typed, str) and typed.strip():
            cfg.throttle.failed(*keys)
            self.gui_status.content = (
                "✗ That instructor code is not right (students: leave it empty)."
            )
            return
        try:
            name = ProgressStore.clean_name(self.gui_name.value)
            pin = self.gui_pin.value if self.gui_pin is not None else None
            student = (
                cfg.store.student(name, cfg.class_key, pin=pin) if cfg.store is not None else None
            )
        except WrongPin as exc:
            cfg.throttle.failed(*keys)
            self.gui_status.content = f"✗ {exc}"
            return
        except ValueError as exc:
            self.gui_status.content = f"✗ {exc}"
            return
        except DB_ERRORS as exc:  # locked or unwritable: say so plainly, log the rest
            log.warning("join failed on the database: %s", exc)
            self.gui_status.content = "✗ The class database is busy: press Join again."
            return
        cfg.throttle.succeeded(keys[0])
        self._close()
        self._on_student(student, name)

    def _close(self) -> None:
        self.joined = True
        self._folder.remove()
