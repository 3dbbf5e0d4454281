"""Declared controls → one client's GUI inputs, and inputs → the student's session.

Every callback here only forwards the new value to an :class:`InputSink` (the session,
which records it). Values the server assigns (sliders following the arm) fire viser's
callbacks with ``client_id is None``; those are ignored, which is what breaks the
slider → lesson → slider feedback loop.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Container, Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import viser

from jacobian_tutor.lessons.framework.controls import LessonLink
from jacobian_tutor.lessons.framework.view import (
    Button,
    Check,
    Choice,
    Control,
    Slider,
    TextField,
    Toggle,
)
from jacobian_tutor.lessons.robots import Robot

if TYPE_CHECKING:
    from jacobian_tutor.app.scene import TargetGizmo

log = logging.getLogger(__name__)

TOL = 1e-6  # display units: a slider value closer than this to the target is left alone


class InputSink(Protocol):
    """Where the GUI and the gizmo deliver a student's inputs (the session records them)."""

    def joint(self, index: int, value: float) -> None: ...
    def control(self, name: str, value: Any) -> None: ...
    def press(self, name: str) -> None: ...
    def reset(self) -> None: ...
    def pick_lesson(self, lesson_id: str) -> None: ...
    def pick_robot(self, robot: str) -> None: ...
    def target_moved(self, gizmo: TargetGizmo) -> None: ...
    def export_report(self) -> None: ...


def from_student(fn: Callable[[Any], None]) -> Callable[[Any], None]:
    """Wrap a viser callback to run only for events a browser sent (not server writes)."""

    def callback(event: Any) -> None:
        if event.client_id is not None:
            fn(event)

    return callback


def is_revolute(robot: Robot, index: int) -> bool:
    """Whether joint ``index`` (0-based, in ``q`` order) is revolute (shown in degrees)."""
    return str(robot.model.joints[index + 1].shortname()).startswith("JointModelR")


def _close(a: Any, b: float) -> bool:
    try:
        return abs(float(a) - b) <= TOL
    except (TypeError, ValueError):
        return False


class JointSliders:
    """One slider per joint (degrees for revolute joints, radians inside) and a reset button.

    Numbers a person reads: a revolute slider steps 1° (one arrow-key press), its ends are
    the joint limits rounded inward to whole degrees and its value is shown to a tenth of a
    degree (viser sizes the box's decimals from the first value, the ends and the step);
    a prismatic one steps 1 mm.
    """

    STEP = {True: 1.0, False: 0.001}  # revolute: degrees; prismatic: metres
    SHOWN = {True: 1, False: 3}  # decimals of the value shown
    # app/viser_internals/keys.py keeps the arrow keys on a slider from turning viser's camera
    KEYS = {
        b: f"arrow keys on the slider, or ↑/↓ in its number box, step {u}"
        for b, u in ((True, "1°"), (False, "1 mm"))
    }

    def __init__(self, gui: viser.GuiApi, robot: Robot, q: np.ndarray, sink: InputSink) -> None:
        self.revolute = [is_revolute(robot, i) for i in range(robot.nq)]
        self.sliders: list[Any] = []
        for i in range(robot.nq):
            lo, hi = self._limits(robot, i)
            unit = "°" if self.revolute[i] else "m"
            slider = gui.add_slider(
                f"q{i + 1} [{unit}]",
                min=lo,
                max=hi,
                step=self.STEP[self.revolute[i]],
                initial_value=self.shown_value(i, q[i], lo, hi),
                hint=f"{robot.joint_names[i]}: {self.KEYS[self.revolute[i]]}",
            )
            slider.on_update(from_student(self._forward(sink, i)))
            self.sliders.append(slider)
        # What each slider showed after the last write by either side. viser stores a
        # student's new value on the handle *before* it calls our callback; a slider whose
        # value differs from this has a student edit in flight and must not be overwritten
        # (else the callback would read the server's value and the edit would be lost).
        self.shown: list[float] = [float(s.value) for s in self.sliders]
        self.gui_reset = gui.add_button("Reset", hint="Back to the home posture")
        self.gui_reset.on_click(from_student(lambda _: sink.reset()))

    def _limits(self, robot: Robot, i: int) -> tuple[float, float]:
        lo, hi = float(robot.lower[i]), float(robot.upper[i])
        fallback = math.pi if self.revolute[i] else 1.0
        lo = lo if math.isfinite(lo) else -fallback
        hi = hi if math.isfinite(hi) else fallback
        step = self.STEP[self.revolute[i]]
        lo_shown = math.ceil(round(self.display(i, lo) / step, 6)) * step  # inward: no end
        hi_shown = math.floor(round(self.display(i, hi) / step, 6)) * step  # past a limit
        digits = 0 if self.revolute[i] else 3
        return round(lo_shown, digits) + 0.0, round(hi_shown, digits) + 0.0

    def shown_value(self, i: int, value: float, lo: float, hi: float) -> float:
        """The joint value as its slider shows it: within the ends, to a tenth of a degree
        (1 mm), never "-0.0"."""
        v = round(min(max(self.display(i, value), lo), hi), self.SHOWN[self.revolute[i]])
        return v + 0.0

    def display(self, i: int, value: float) -> float:
        """A joint value (radians or metres) as shown on its slider."""
        return math.degrees(value) if self.revolute[i] else float(value)

    def _forward(self, sink: InputSink, i: int) -> Callable[[Any], None]:
        def forward(event: Any) -> None:
            v = event.target.value
            self.shown[i] = float(v)
            sink.joint(i, math.radians(v) if self.revolute[i] else v)

        return forward

    def follow(self, q: np.ndarray, skip: Container[int] = ()) -> int:
        """Move the sliders to ``q`` (not those with an unprocessed student input).

        Returns:
            How many sliders were moved.
        """
        moved = 0
        for i, slider in enumerate(self.sliders):
            if i in skip or i >= len(q) or not math.isfinite(q[i]):
                continue
            if not _close(slider.value, self.shown[i]):
                continue  # a student edit is in flight: its callback will report it
            v = self.shown_value(i, q[i], slider.min, slider.max)
            if not _close(slider.value, v):
                slider.value = v
                self.shown[i] = float(slider.value)
                moved += 1
        return moved


def signature(controls: Sequence[Control]) -> tuple:
    """What a control set looks like, values excluded: a change means rebuilding."""
    out = []
    for c in controls:
        extra: tuple = ()
        if isinstance(c, Slider):
            extra = (c.min, c.max, c.step, c.unit)
        elif isinstance(c, Choice):
            extra = tuple(c.options)
        out.append((type(c).__name__, c.name, c.label, c.group, c.hint, extra))
    return tuple(out)


def decimals(x: float, most: int = 7) -> int:
    """The fewest decimals (at most ``most``) that write ``x`` exactly, float noise aside
    (0.30000000000000004 needs 1, 0.05 needs 2, 30 needs 0)."""
    for d in range(most + 1):
        if abs(x - round(x, d)) <= 1e-9 * max(1.0, abs(x)):
            return d
    return most


def slider_numbers(lo: float, hi: float, step: float, value: float) -> tuple[float, float, float]:
    """``(lo, hi, value)`` at the decimals of the step and the ends: viser sizes a slider's
    number box from every number it is built with, so a value of 29.999999999999996 made
    the box show "30.0000000"; the value is kept at the step's decimals (never "-0.0")."""
    d = max(decimals(step), decimals(lo), decimals(hi))
    lo, hi = round(lo, d) + 0.0, round(hi, d) + 0.0
    return lo, hi, min(max(round(value, max(d, decimals(step))), lo), hi) + 0.0


def _send_value(sink: InputSink, name: str) -> Callable[[Any], None]:
    def send(event: Any) -> None:
        sink.control(name, event.target.value)

    return send


def _send_lesson(sink: InputSink, lesson_id: str) -> Callable[[Any], None]:
    def send(event: Any) -> None:
        sink.pick_lesson(lesson_id)

    return send


def _send_press(sink: InputSink, name: str) -> Callable[[Any], None]:
    def send(event: Any) -> None:
        sink.press(name)

    return send


def _send_text(sink: InputSink, name: str, widgets: ControlWidgets) -> Callable[[Any], None]:
    """A text field's edit: the typed text goes to the lesson at once (viser sends the
    field's value as the student types), and counts as what the field shows, so the
    lesson's echo of it is never written back over newer keystrokes."""

    def send(event: Any) -> None:
        value = event.target.value
        widgets.declared[name] = value
        sink.control(name, value)

    return send


def verdict_markdown(check: Check | None) -> str:
    """An exercise's verdict as shown below its Check button ("" before any attempt)."""
    if check is None or not check.feedback:
        return ""
    if check.last is None:  # restored from an earlier visit: no attempt here yet
        mark = "✓ **Passed.**" if check.passed else "○"
    elif check.last:  # "✓ Right." unless the explanation already starts so
        mark = "✓" if check.feedback.startswith(("Right", "Yes")) else "✓ **Right.**"
    else:
        mark = "✗ **Not yet.**"
    return f"{mark} {check.feedback}"


def _value(c: Control) -> Any:
    return None if isinstance(c, Button) else c.value


class ControlWidgets:
    """The lesson's declared controls as GUI inputs, one folder per ``group``."""

    def __init__(
        self, gui: viser.GuiApi, controls: Sequence[Control], sink: InputSink, order: float
    ) -> None:
        self.signature = signature(controls)
        self.handles: dict[str, Any] = {}
        self.declared: dict[str, Any] = {c.name: _value(c) for c in controls}
        # The student's own value last applied to the lesson, per control: the lesson's
        # value equal to it is that edit, never written back (a newer keystroke may have
        # left the browser since, and writing the older one back mangles the typing).
        self.applied: dict[str, Any] = {}
        self.folders: list[Any] = []
        self.verdicts: dict[str, Any] = {}  # check name -> markdown below its button
        self._verdict_text: dict[str, str] = {}
        groups: dict[str, list[Control]] = {}
        for c in controls:
            groups.setdefault(c.group or "Controls", []).append(c)
        for k, (group, members) in enumerate(groups.items()):
            folder = gui.add_folder(group, order=order + k / 100)
            self.folders.append(folder)
            with folder:
                for c in members:
                    self._add(gui, c, sink)

    def _add(self, gui: viser.GuiApi, c: Control, sink: InputSink) -> None:
        hint = c.hint or None
        if isinstance(c, Slider):
            lo, hi, step = float(c.min), float(c.max), float(c.step)
            if not (math.isfinite(lo) and math.isfinite(hi) and hi >= lo and step > 0):
                log.warning("skipping slider %r with a bad range or step", c.name)
                return
            label = f"{c.label} [{c.unit}]" if c.unit else c.label
            value = float(np.clip(c.value, lo, hi)) if math.isfinite(c.value) else lo
            lo, hi, value = slider_numbers(lo, hi, step, value)
            h: Any = gui.add_slider(
                label, min=lo, max=hi, step=step, initial_value=value, hint=hint
            )
            h.on_update(from_student(_send_value(sink, c.name)))
        elif isinstance(c, Toggle):
            h = gui.add_checkbox(c.label, initial_value=bool(c.value), hint=hint)
            h.on_update(from_student(_send_value(sink, c.name)))
        elif isinstance(c, Choice):
            options = tuple(str(o) for o in c.options) or ("—",)
            choice = c.value if c.value in options else options[0]
            h = gui.add_dropdown(c.label, options, initial_value=choice, hint=hint)
            h.on_update(from_student(_send_value(sink, c.name)))
        elif isinstance(c, LessonLink):  # the guided path: switch lessons as the picker does
            h = gui.add_button(c.label, hint=hint)
            h.on_click(from_student(_send_lesson(sink, c.lesson)))
        elif isinstance(c, Button):
            h = gui.add_button(c.label, hint=hint)
            h.on_click(from_student(_send_press(sink, c.name)))
            if c.check and c.check not in self.verdicts:
                self.verdicts[c.check] = gui.add_markdown("", visible=False)
        elif isinstance(c, TextField):
            h = gui.add_text(
                c.label, initial_value=str(c.value), hint=hint or c.placeholder or None
            )
            h.on_update(from_student(_send_text(sink, c.name, self)))
        else:
            log.warning("skipping control of unknown type %r", c)
            return
        self.handles[c.name] = h

    def sync(self, controls: Sequence[Control], skip: Container[str] = ()) -> None:
        """Show values the lesson changed itself (not the student's own unprocessed edits)."""
        for c in controls:
            value = _value(c)
            if c.name in skip or value == self.declared.get(c.name):
                continue
            if c.name in self.applied and value == self.applied[c.name]:
                continue  # the student's own edit, perhaps older than what the field shows
            self.declared[c.name] = value
            handle = self.handles.get(c.name)
            if handle is None or value is None:
                continue
            if isinstance(c, Slider):
                if math.isfinite(c.value):  # at the box's decimals: never "-0.0000"
                    v = float(np.clip(c.value, handle.min, handle.max))
                    handle.value = round(v, int(handle.precision)) + 0.0
            elif isinstance(c, Choice):
                if value in handle.options:
                    handle.value = value
            elif isinstance(c, Toggle):
                handle.value = bool(value)
            else:
                handle.value = str(value)

    def student_applied(self, name: str, value: Any) -> None:
        """The student's ``value`` for control ``name`` was given to the lesson (on the
        worker, between the inputs' arrival and :meth:`sync`)."""
        self.applied[name] = value

    def show_verdicts(self, checks: Sequence[Check]) -> None:
        """Each placed check's verdict below its button (only what changed is sent)."""
        by_name = {c.name: c for c in checks}
        for name, handle in self.verdicts.items():
            text = verdict_markdown(by_name.get(name))
            if self._verdict_text.get(name) != text:
                handle.content = text
                handle.visible = bool(text)
                self._verdict_text[name] = text

    def remove(self) -> None:
        for folder in self.detach():
            folder.remove()

    def detach(self) -> list[Any]:
        """Forget every widget; return the folders holding them (for the caller to hide
        and remove)."""
        folders, self.folders = self.folders, []
        self.verdicts.clear()
        self._verdict_text.clear()
        self.handles.clear()
        return folders
