"""Dump what a student can see and do in every catalog lesson x robot, as text, to compare
a tree before and after a restructuring (issue 18: behaviour unchanged).

For each pair it records the declared controls (type, name, label, every field but the
removed ``store``, in order, with their values), the setters' and actions' keys, the
check names, the first view, every answer control's round trip (type an unreadable and a
wrong answer or pick each option, press its Check, then New numbers; each from a fresh
lesson) and the scripted student of ``tests/test_scripted_student.py`` with the view after
each of its presses.

Usage (from a worktree root): ``python3 tests/contract_dump.py > /tmp/dump.txt``; compare
two dumps with ``diff``. ``--rename old=new`` lines in ``RENAMES`` map names a port changed
on purpose.
"""

from __future__ import annotations

import dataclasses
import hashlib
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lesson_checks import make  # noqa: E402
from test_scripted_student import STUDENT  # noqa: E402

from jacobian_tutor.lessons.catalog import lesson_class, lesson_ids  # noqa: E402
from jacobian_tutor.lessons.framework.view import (  # noqa: E402
    Button,
    Choice,
    TextField,
)

SKIP_FIELDS = {"store"}  # removed on purpose (issue 18: the attribute is the value)


def num(x: float) -> str:
    return f"{x:.9g}"


def text(obj: Any) -> str:
    """A deterministic, rounded text of a view part; long arrays as a digest."""
    if isinstance(obj, np.ndarray):
        flat = [num(float(v)) for v in np.asarray(obj, dtype=float).ravel()]
        if len(flat) > 24:
            digest = hashlib.sha1(" ".join(flat).encode()).hexdigest()[:12]
            return f"array{obj.shape}#{digest}"
        return "[" + " ".join(flat) + "]"
    if isinstance(obj, bool) or obj is None:
        return repr(obj)
    if isinstance(obj, float | np.floating):
        return num(float(obj))
    if isinstance(obj, int | np.integer):
        return str(int(obj))
    if isinstance(obj, str):
        return repr(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        parts = [
            f"{f.name}={text(getattr(obj, f.name))}"
            for f in dataclasses.fields(obj)
            if f.name not in SKIP_FIELDS
        ]
        return f"{type(obj).__name__}(" + ", ".join(parts) + ")"
    if isinstance(obj, list | tuple):
        return "(" + ", ".join(text(x) for x in obj) + ")"
    if isinstance(obj, dict):
        return "{" + ", ".join(f"{k}: {text(v)}" for k, v in obj.items()) + "}"
    return repr(obj)


def view_text(lesson: Any) -> list[str]:
    v = lesson.view()
    out = [f"  arms {text(v.arms)}", f"  target {text(v.target)}"]
    out += [f"  overlay {text(o)}" for o in v.overlays]
    out += [f"  readout {text(r)}" for r in v.readouts]
    out += [f"  plot {text(p)}" for p in v.plots]
    out += [f"  message {text(m)}" for m in v.messages]
    out += [f"  check {text(c)}" for c in v.checks]
    return out


def checks_text(lesson: Any) -> list[str]:
    return [f"  check {text(c)}" for c in lesson.view().checks]


def declared(lesson: Any) -> list[str]:
    out = [f"  control {text(c)}" for c in lesson.controls()]
    out.append(f"  setters {sorted(lesson.setters())}")
    out.append(f"  actions {sorted(lesson.actions())}")
    out.append(f"  check_names {list(lesson.check_names())}")
    return out


def round_trips(lesson_id: str, robot: str) -> list[str]:
    """Every Check button: unreadable / wrong typed answers or each option, then New."""
    out: list[str] = []
    first = make(lesson_id, robot)
    buttons = [c for c in first.controls() if isinstance(c, Button) and c.check]
    for b in buttons:
        group = [c for c in first.controls() if c.group == b.group]
        fields = [c for c in group if isinstance(c, TextField)]
        choices = [c for c in group if isinstance(c, Choice)]
        news = [c.name for c in group if isinstance(c, Button) and c.name.startswith("new")]
        attempts: list[list[tuple[str, str]]] = []
        if fields:
            for typed in ("", "abc", "0.123", "1, 2", "1, 2, 3"):
                attempts.append([(f.name, typed) for f in fields])
        for ch in choices:
            attempts += [[(ch.name, o)] for o in ch.options]
        if not attempts:
            attempts = [[]]
        for attempt in attempts:
            lesson = make(lesson_id, robot)
            out.append(f" press {b.name} after {attempt}")
            for name, value in attempt:
                lesson.set_control(name, value)
            lesson.press(b.name)
            out += checks_text(lesson)
            lesson.press(b.name)  # again: already shown?
            out += checks_text(lesson)
            for n in news:
                lesson.press(n)
                out.append(f" then {n}")
                out += [f"  control {text(c)}" for c in lesson.controls() if c.group == b.group]
                out += checks_text(lesson)
            out += [f"  {line.strip()}" for line in view_text(lesson) if "readout" in line]
    return out


def scripted(lesson_id: str, robot: str) -> list[str]:
    lesson = make(lesson_id, robot)
    out: list[str] = []
    press = lesson.press

    def logged(name: str) -> None:
        press(name)
        out.append(f" scripted press {name}")
        out.extend(checks_text(lesson))

    lesson.press = logged
    STUDENT[lesson_id](lesson)
    out.append(" scripted end")
    out += view_text(lesson)
    return out


def main() -> None:
    only = set(sys.argv[1:])
    for lesson_id in lesson_ids():
        if only and lesson_id not in only:
            continue
        for robot in lesson_class(lesson_id).robots:
            print(f"== {lesson_id} / {robot}")
            lesson = make(lesson_id, robot)
            for line in declared(lesson) + view_text(lesson):
                print(line)
            for line in round_trips(lesson_id, robot):
                print(line)
            for line in scripted(lesson_id, robot):
                print(line)
            sys.stdout.flush()


if __name__ == "__main__":
    main()
