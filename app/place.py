"""A local student's place across a reload: the page keeps it, the server checks it.

Only for a local single-user tutor (no class: a class keeps the place in its store and
offers it back with the join form's resume key, :mod:`app.classroom.join`). Nothing is
written on the server: the page keeps ``lesson robot`` in ``sessionStorage`` after each
switch and, when it loads again, types it into a hidden input (the page scripts are in
:mod:`app.viser_internals.navigation`). The first lesson is built at once (a fresh page
has nothing to wait for); a kept place arriving then switches to it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from jacobian_tutor.app.controls import from_student
from jacobian_tutor.app.viser_internals.keys import run_script
from jacobian_tutor.app.viser_internals.navigation import (
    NO_PLACE,
    PLACE_LABEL,
    keep_place_script,
    offer_place_script,
)
from jacobian_tutor.lessons.catalog import Registry

ORDER_PLACE = 99.0  # the hidden input's order: last, in case a page shows it a moment
MAX_PLACE = 200  # characters: a lesson id and a robot name, never more


def parse_place(text: object, registry: Registry) -> tuple[str, str] | None:
    """``(lesson, robot)`` from the page's ``lesson robot`` if ``registry`` offers that
    lesson on that robot, else None (unknown, malformed, or not text)."""
    if not isinstance(text, str) or len(text) > MAX_PLACE:
        return None
    parts = text.split()
    if len(parts) != 2:
        return None
    lesson_id, robot = parts
    entry = registry.entries.get(lesson_id)
    if entry is None or robot not in entry.robots:
        return None
    return lesson_id, robot


class LocalPlace:
    """The hidden input a local student's page types its kept place into, once.

    Args:
        gui: The connection's own GUI (``client.gui``).
        registry: The lessons offered (a place is checked against it).
        go: Called with ``(lesson, robot)`` when the page offers a place it may open.
    """

    def __init__(self, gui: Any, registry: Registry, go: Callable[[str, str], None]) -> None:
        self.gui, self.registry, self._go = gui, registry, go
        self.offered: tuple[str, str] | None = None  # the place the page offered, if any
        self.gui_place: Any = gui.add_text(PLACE_LABEL, "", order=ORDER_PLACE)
        self.gui_place.on_update(from_student(self._on_update))
        run_script(gui, offer_place_script())

    def _on_update(self, event: Any) -> None:
        self.offer(event.target.value)

    def offer(self, text: object) -> bool:
        """The page's kept place (or :data:`NO_PLACE`): go there if it is offered here; the
        input is hidden either way (one answer per page; hidden, not removed: viser's
        client applies a removal at once, before the echo of the value it just sent, and
        logs "Tried to update non-existent component"). True if a place was taken."""
        if self.gui_place is None:
            return False
        self.gui_place.visible = False
        self.gui_place = None
        place = None if text == NO_PLACE else parse_place(text, self.registry)
        if place is None:
            return False
        self.offered = place
        self._go(*place)
        return True

    def keep(self, lesson_id: str, robot: str) -> None:
        """Have the page keep where the student is now (after each switch)."""
        run_script(self.gui, keep_place_script(lesson_id, robot))
