"""The join form: the first thing a classroom connection sees."""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from typing import Any

import viser

from jacobian_tutor.app.classroom.checkform import CheckForm, answered
from jacobian_tutor.app.classroom.concept import POST, PRE
from jacobian_tutor.app.classroom.config import ClassConfig, same_code
from jacobian_tutor.app.classroom.page import (
    PIN_LABEL,
    RESUME_LABEL,
    join_script,
    keep_key_script,
    run_script,
)
from jacobian_tutor.app.progress import DB_ERRORS, ProgressStore, Student, WrongPin

log = logging.getLogger(__name__)

__all__ = ["PIN_LABEL", "JoinForm"]
OnStudent = Callable[[Student | None, str, str | None], None]  # student, name, lesson


class JoinForm:
    """The first thing a classroom connection sees: class code and name, then "Join".

    With a store, the tab's resume key (kept by the page script, :mod:`app.classroom.page`)
    lets a reloaded page skip the form: the student returns to the lesson they were in. A
    student who joins with name and PIN lands where they last were (or where the class was
    last sent) and gets a new key. With a concept check, the student gets its form above
    the lesson: before the lessons, or after them once the instructor has started that.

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
        on_student: OnStudent,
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
            self.gui_resume = gui.add_text(RESUME_LABEL, "") if config.store is not None else None
        self._gui = gui
        self._on_student, self._on_instructor = on_student, on_instructor
        self.check_form: CheckForm | None = None
        self.student: Student | None = None  # once joined
        run_script(gui, join_script())  # masks the PIN, offers the tab's resume key

        if self.gui_resume is not None:
            self.gui_resume.on_update(self._on_resume)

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
        self._arrive(student, name, None)

    def _on_resume(self, _: Any) -> None:
        if self.gui_resume is not None:
            self.resume(self.gui_resume.value)

    def resume(self, key: object) -> bool:
        """Join with the tab's resume key: the student and their lesson, no form (a wrong or
        expired key counts as a wrong try and is forgotten by the tab)."""
        cfg = self.config
        if self.joined or cfg.store is None or not key:
            return False
        keys = (("connection", id(self)), ("address", self.address))
        if cfg.throttle.wait(*keys) > 0:
            return False
        try:
            found = cfg.store.resume(key, cfg.class_key)
        except DB_ERRORS as exc:
            log.warning("resume failed on the database: %s", exc)
            return False
        if found is None:
            cfg.throttle.failed(*keys)
            run_script(self._gui, keep_key_script(None))
            return False
        student, lesson = found
        cfg.throttle.succeeded(keys[0])
        self._close()
        self.student = student
        self._on_student(student, student.name, lesson or None)
        self.offer_check()
        return True

    def _arrive(self, student: Student | None, name: str, lesson: str | None) -> None:
        """After name and PIN: land where the student last was (or where the class was last
        sent), keep a new resume key in the tab, offer the concept check if due."""
        store = self.config.store
        if store is not None and student is not None:
            try:
                lesson = store.arrival(student.token, self.config.class_key)
                key = store.new_resume(student.token, lesson or "")
                run_script(self._gui, keep_key_script(key))
            except DB_ERRORS as exc:  # no key this time: a reload shows the form again
                log.warning("no resume key (database): %s", exc)
        self.student = student
        self._on_student(student, name, lesson)
        self.offer_check()

    def offer_check(self, final: bool = False) -> None:
        """Show the concept check's form if the class has one and this student owes it:
        the final one once the instructor started it (``final``: they just did), else the
        one before the lessons. Nothing while a form is open."""
        cfg, student = self.config, self.student
        if cfg.concept is None or cfg.store is None or student is None:
            return
        if self.check_form is not None and not self.check_form.done:
            if not final or self.check_form.phase == POST:
                return
            self.check_form.remove()  # the final check replaces an unanswered first one
        try:
            started = final or cfg.store.last_command(cfg.class_key, "check") is not None
            phase = POST if started else PRE
            if answered(cfg.store, student, phase):
                return
        except DB_ERRORS as exc:
            log.warning("concept check not offered (database): %s", exc)
            return
        self.check_form = CheckForm(self._gui, cfg.concept, phase, cfg.store, student)

    def _close(self) -> None:
        self.joined = True
        self._folder.remove()
