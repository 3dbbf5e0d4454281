"""The dashboard's "Reset a student's PIN": a forgotten PIN, or an account kept before PINs
were asked (which nobody can claim otherwise).

The instructor picks a name of the class (every student stored under its code, connected or
not: one who forgot their PIN cannot connect) and presses the button; the store's
:meth:`~app.progress.students.StudentsMixin.reset_pin` clears the PIN and the name's
wrong-PIN wait, and the PIN typed at that name's next join becomes theirs (progress kept).
The same as ``python -m jacobian_tutor.app.progress.admin --db DB reset-pin NAME``.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

from jacobian_tutor.app.classroom.config import ClassConfig
from jacobian_tutor.app.names import markdown_text as text
from jacobian_tutor.app.progress import DB_ERRORS

CHOOSE = "(choose a student)"
BUTTON = "Reset PIN"

log = logging.getLogger(__name__)


class PinReset:
    """The folder on the instructor's dashboard (only for a class with a store).

    Args:
        gui: The instructor's ``client.gui``.
        config: The class (its store and code).
    """

    def __init__(self, gui: Any, config: ClassConfig) -> None:
        self.config = config
        self._names: tuple[str, ...] = ()
        with gui.add_folder("Reset a student's PIN", order=3.0, expand_by_default=False):
            gui.add_markdown(
                "For a student who forgot their PIN: the PIN they type at their next "
                "join becomes theirs, and their progress is kept."
            )
            self.gui_name = gui.add_dropdown("Student", (CHOOSE,), initial_value=CHOOSE)
            self.gui_reset = gui.add_button(BUTTON)
            self.gui_status = gui.add_markdown("")

        @self.gui_reset.on_click
        def _(_: Any) -> None:
            self.reset(self.gui_name.value)

    def show_names(self, names: Sequence[str]) -> None:
        """Offer these names (the class's students); the one picked stays picked."""
        names = tuple(names)
        if names == self._names:
            return
        self._names = names
        picked = self.gui_name.value
        self.gui_name.options = (CHOOSE, *names)
        if picked not in names:
            self.gui_name.value = CHOOSE

    def refresh(self) -> None:
        """Read the class's names from the store (raises one of ``DB_ERRORS`` if busy)."""
        store = self.config.store
        if store is not None:
            self.show_names(store.names(self.config.class_key))

    def reset(self, name: str) -> bool:
        """Reset ``name``'s PIN; the status says what happened (True: reset)."""
        store = self.config.store
        if store is None or name == CHOOSE or name not in self._names:
            self.gui_status.content = "Choose a student first."
            return False
        try:
            done = store.reset_pin(self.config.class_key, name)
        except DB_ERRORS as exc:
            log.warning("PIN reset failed: %s", exc)
            self.gui_status.content = "The class database is busy: press Reset PIN again."
            return False
        if not done:  # gone from the store since the names were read
            self.gui_status.content = f"No student {text(name)} in this class."
            return False
        log.info("instructor reset the PIN of a student of class %s", self.config.class_key)
        self.gui_status.content = (
            f"{text(name)}'s PIN is reset: the PIN typed at their next join becomes theirs."
            " Ask them to join now."
        )
        self.gui_name.value = CHOOSE
        return True
