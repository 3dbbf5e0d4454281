"""One client's panel: the lesson picker, then the current lesson's text, joint sliders,
controls, readouts, plots and exercise progress — all built from what the lesson declares
and returns, never from lesson-specific code.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Container, Mapping, Sequence
from typing import Any

import viser

from jacobian_tutor.app.controls import (
    ControlWidgets,
    InputSink,
    JointSliders,
    from_student,
    signature,
)
from jacobian_tutor.app.plots import PlotDrawer
from jacobian_tutor.lessons.catalog import PathStep, Registry
from jacobian_tutor.lessons.framework import Lesson
from jacobian_tutor.lessons.framework.hand import GOAL_HINT
from jacobian_tutor.lessons.framework.view import Check, Control, Message, Readout, View

# Top-level order of the panel's sections (viser sorts siblings by order).
ORDER_PICKER, ORDER_HEADER, ORDER_TEXT, ORDER_MESSAGES = 0.0, 1.0, 2.0, 3.0
ORDER_JOINTS, ORDER_CONTROLS, ORDER_READOUTS, ORDER_PLOTS, ORDER_CHECKS = 4.0, 5.0, 6.0, 7.0, 8.0
ORDER_PATH = 9.0  # the guided path's "Next lesson" step, at the end of the lesson

ROOM_BELOW = "\n\n".join(["&nbsp;"] * 12)  # about 12 lines of empty panel at the end
PANEL_INTERVAL = 0.1  # s: sliders following the arm and the texts are sent at most at 10 Hz
# ... and under a full class (scheduler load 1) at most at 4 Hz: the rate a person reads
# numbers and plots at; the lesson's readouts and plots are only computed for those frames.
READ_INTERVAL = 0.25
# Plots (their whole data resent, axes fitted) at 4 Hz when the server keeps up, 2 Hz under a
# full class: a curve a person follows, not a readout.
PLOT_INTERVAL = (0.25, 0.5)

# Plain symbols (in common fonts), not emoji: they render in every browser.
_ICONS = {"info": "ℹ", "success": "✓", "warning": "⚠", "error": "✗"}


def _earliest(a: float | None, b: float | None) -> float | None:
    return b if a is None else a if b is None else min(a, b)


def readouts_markdown(readouts: Sequence[Readout]) -> str:
    """Readouts as a two-column markdown table; each matrix readout (one with a ``table``)
    below it as its own small table under its label, one line per row."""
    scalars = [r for r in readouts if not r.table]
    parts = []
    if scalars:
        rows = "\n".join(f"| {cell(r.label)} | {cell(r.text)} |" for r in scalars)
        parts.append("| quantity | value |\n|:--|--:|\n" + rows)
    parts += [f"**{cell(r.label)}**\n\n{r.table}" for r in readouts if r.table]
    return "\n\n".join(parts)


def cell(text: str) -> str:
    """Text safe inside a markdown table cell: ``|`` escaped, no line breaks."""
    return str(text).replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")


def checks_markdown(view: View, placed: Container[str] = ()) -> str:
    """Exercise progress ("2 of 3 checks passed") and one line per check; the feedback of
    checks in ``placed`` is shown below their own Check button instead."""
    if not view.checks:
        return ""
    lines = [f"**{view.progress_text()}**", ""]
    lines += [_check_line(c, c.name in placed) for c in view.checks]
    return "\n".join(lines)


def _check_line(check: Check, placed: bool = False) -> str:
    mark = "✓" if check.passed else "○"
    feedback = f" — {check.feedback}" if check.feedback and not placed else ""
    return f"- {mark} {check.label}{feedback}"


def messages_markdown(messages: Sequence[Message]) -> str:
    """The lesson's notes for the student, one line each."""
    return "\n\n".join(f"{_ICONS.get(m.level, '•')} {m.text}" for m in messages)


def catalog_markdown(registry: Registry, marks: Mapping[str, str] | None = None) -> str:
    """Every lesson offered, numbered in the guided path's order: its progress mark (``✓
    2/3``, :mod:`app.marks`) if the student passed a check there, id, title, one-line goal."""
    marks = marks or {}
    lines = [  # in the guided path's order
        f"{k}. {f'**{marks[e.id]}** ' if e.id in marks else ''}**{e.id}** — {e.title}: {e.goal}"
        for k, e in enumerate(registry.entries.values(), start=1)
    ]
    if registry.broken:
        lines.append(f"- _{len(registry.broken)} lesson(s) failed to load (see the server log)_")
    return "\n".join(lines)


class Picker:
    """Lesson and robot dropdowns plus the catalog (built once per client)."""

    def __init__(self, gui: viser.GuiApi, registry: Registry, sink: InputSink) -> None:
        self.registry = registry
        entries = list(registry.entries.values())
        self.id_from_label = {e.label: e.id for e in entries}
        self.gui_lesson: Any
        self.gui_robot: Any
        with gui.add_folder("Lessons", order=ORDER_PICKER) as self.folder:
            self.gui_lesson = gui.add_dropdown(
                "Lesson", [e.label for e in entries], hint="Switching starts the lesson afresh"
            )
            self.gui_robot = gui.add_dropdown("Robot", ["—"])
            with gui.add_folder("All lessons", expand_by_default=False):
                self.catalog = catalog_markdown(registry)
                self.gui_catalog = gui.add_markdown(self.catalog)
            self.gui_export = gui.add_button(
                "Save view (PNG) + data (CSV)",
                hint="For a lab report: the 3-D view as a picture, the plots' data as CSV",
            )
        self.gui_export.on_click(from_student(lambda _: sink.export_report()))
        self.gui_lesson.on_update(from_student(self._on_lesson(sink)))
        self.gui_robot.on_update(from_student(lambda e: sink.pick_robot(e.target.value)))

    def _on_lesson(self, sink: InputSink) -> Any:
        def on_lesson(event: Any) -> None:
            label = event.target.value
            sink.pick_lesson(self.id_from_label.get(label, label))

        return on_lesson

    def show_marks(self, marks: Mapping[str, str]) -> None:
        """Mark the catalog's lessons with the student's progress (sent only if changed)."""
        text = catalog_markdown(self.registry, marks)
        if text != self.catalog:
            self.catalog = self.gui_catalog.content = text

    def show(self, lesson_id: str, robot: str) -> None:
        """Show the current lesson and robot (server writes: no input loop)."""
        entry = self.registry.get(lesson_id)
        self.gui_robot.options = entry.robots
        self.gui_robot.value = robot
        self.gui_lesson.value = entry.label


# s: longer than the browser's main thread stays busy: a drag frame in software WebGL takes
# 0.2-0.5 s, building a robot's meshes the first time seconds (test_browser_view's switch to
# manipulability/UR5 logged the hides of the old panel as "Tried to update non-existent
# component" twice with 2 s, on this 2-core machine at load 8-12).
LIVE_REMOVE_DELAY = 10.0


def remove_quietly(handle: Any) -> None:
    """Remove a GUI element that may be gone already (the client left, the server stopped)."""
    with contextlib.suppress(Exception):
        handle.remove()


class LessonPanel:
    """The current lesson's part of the panel; rebuilt when the lesson or robot changes."""

    def __init__(
        self, gui: viser.GuiApi, lesson: Lesson, sink: InputSink, path: PathStep | None = None
    ) -> None:
        self.gui = gui
        self.sink = sink
        note = f"\n\n{path.note}" if path is not None else ""
        self.gui_header = gui.add_markdown(
            f"## {lesson.title}\n{lesson.goal}{note}", order=ORDER_HEADER
        )
        links = path.controls() if path is not None else ()
        self.path = ControlWidgets(gui, links, sink, ORDER_PATH)
        with gui.add_folder("What to do", order=ORDER_TEXT) as self.gui_text_folder:
            gui.add_markdown(lesson.text or "_(no instructions)_")
        self.gui_messages = gui.add_markdown("", order=ORDER_MESSAGES, visible=False)
        with gui.add_folder("Joints", order=ORDER_JOINTS) as self.gui_joints_folder:
            spec = lesson.target_spec()
            if spec is not None:  # what dragging the gizmo does, right above the sliders
                self.gui_drag_hint = gui.add_markdown(spec.hint or GOAL_HINT)
            self.joints = JointSliders(gui, lesson.robot, lesson.q, sink)
        self.controls = ControlWidgets(gui, lesson.controls(), sink, ORDER_CONTROLS)
        # Readouts and plots get their own panel, docked left, so they stay in view while
        # the student scrolls the lesson panel or drags the target.
        self.gui_live = gui.add_panel(order=ORDER_READOUTS)
        self.gui_live.dock_left()
        self.gui_live.set_width(330)
        with self.gui_live.add_tab("Live readouts and plots") as self.gui_live_tab:
            self.gui_readouts = gui.add_markdown("")
            self.plots = PlotDrawer(gui, PLOT_INTERVAL[0])
        with gui.add_folder("Exercises", order=ORDER_CHECKS, visible=False) as self.gui_checks:
            self.gui_progress = gui.add_markdown("")
        # Room below the last group, so the panel scrolls far enough that a verdict shown
        # under the last exercise's Check button is in view, not below the window's edge.
        self.gui_room = gui.add_markdown(ROOM_BELOW, order=ORDER_CHECKS + 1)
        self._text: dict[str, str] = {}
        self.panel_interval = PANEL_INTERVAL
        self._view: View | None = None  # the latest view, until its texts are sent
        self._text_at = -math.inf  # when the texts were last sent
        self.stale = False  # a view without readouts was drawn since the texts were sent

    def pace(self, load: float) -> None:
        """Texts every ``PANEL_INTERVAL`` when the server keeps up (load 0), up to every
        ``READ_INTERVAL`` under a full class (load 1); plots every ``PLOT_INTERVAL[0]`` up
        to ``PLOT_INTERVAL[1]``."""
        load = min(max(float(load), 0.0), 1.0) if math.isfinite(load) else 1.0
        self.panel_interval = PANEL_INTERVAL + (READ_INTERVAL - PANEL_INTERVAL) * load
        fast, slow = PLOT_INTERVAL
        self.plots.min_interval = fast + (slow - fast) * load

    def texts_due(self, now: float) -> bool:
        """Whether the texts would be sent now (the next view should have readouts)."""
        return now >= self._text_at + self.panel_interval

    def draw(
        self,
        view: View,
        controls: Sequence[Control],
        now: float,
        skip_joints: Container[int] = (),
        skip_controls: Container[str] = (),
        readouts: bool = True,
    ) -> float | None:
        """Update the panel from a view; send only what changed.

        The declared controls follow at once. Sliders following the arm, readouts, notes
        and exercise progress are sent at most every ``panel_interval`` (the latest view
        is kept and sent by :meth:`flush` when due), the plots at their own interval.

        Args:
            readouts: False: ``view`` was computed without readouts and plots (a frame
                between two panel updates, :meth:`texts_due` was False): only the
                controls follow; the panel is :attr:`stale` until a full view comes.

        Returns:
            When :meth:`flush` is due (for a partial view: when a full one is), or None.
        """
        if signature(controls) != self.controls.signature:
            self.controls.remove()
            self.controls = ControlWidgets(self.gui, controls, self.sink, ORDER_CONTROLS)
        else:
            self.controls.sync(controls, skip_controls)
        if not readouts:
            self.stale = True
            return _earliest(self._text_at + self.panel_interval, self.plots.flush(now))
        self.stale = False
        self._view = view
        due = self._draw_text(now, skip_joints)
        with self.gui_live_tab:
            plots_due = self.plots.draw(view.plots, now)
        return _earliest(due, plots_due)

    def _draw_text(self, now: float, skip_joints: Container[int]) -> float | None:
        """Send the kept view's sliders and texts if due; else return when they are."""
        view = self._view
        if view is None:
            return None
        if now < self._text_at + self.panel_interval:
            return self._text_at + self.panel_interval
        self._view, self._text_at = None, now
        self.joints.follow(view.q, skip_joints)
        self._markdown("readouts", self.gui_readouts, readouts_markdown(view.readouts))
        messages = messages_markdown(view.messages)
        self._markdown("messages", self.gui_messages, messages)
        self.gui_messages.visible = bool(messages)
        self.controls.show_verdicts(view.checks)
        checks = checks_markdown(view, self.controls.verdicts)
        self._markdown("checks", self.gui_progress, checks)
        self.gui_checks.visible = bool(checks)
        return None

    def _markdown(self, key: str, handle: Any, text: str) -> None:
        if self._text.get(key) != text:
            handle.content = text
            self._text[key] = text

    def flush(self, now: float, skip_joints: Container[int] = ()) -> float | None:
        """Send the kept panel texts and throttled plot data that are now due; return when
        the next are (and, while :attr:`stale`, when a view with readouts is)."""
        due = _earliest(self._draw_text(now, skip_joints), self.plots.flush(now))
        return _earliest(due, self._text_at + self.panel_interval) if self.stale else due

    def remove(self) -> tuple[Any, ...]:
        """Hide every element of this lesson's panel now; return them, for the session to
        remove ``LIVE_REMOVE_DELAY`` later (:meth:`app.session.Session.step`).

        Their last updates (the live readouts and plots change every frame, a note or a
        verdict appears) may still wait for the end of the browser's current frame
        (200-500 ms in software WebGL while dragging, more while a robot's meshes load),
        and viser's client applies a removal at once: removed now, they would log "Tried to
        update non-existent component". Hidden at once, removed seconds later."""
        top = (
            *self.controls.detach(),
            *self.path.detach(),
            self.gui_header,
            self.gui_text_folder,
            self.gui_messages,
            self.gui_joints_folder,
            self.gui_checks,
            self.gui_room,
            self.gui_live,
        )
        for handle in top:
            handle.visible = False
        return top
