"""Colours named in a lesson's text are colours it draws (issue 13: the text promised a
green J·θ̇ and an orange v).

For every catalog lesson: each colour word of its text (the panel markdown, the controls'
labels and hints) must be the nearest named colour of something the lesson draws in the
3-D scene (an overlay, a ghost arm, a pixel of a heat map) in one of the states a student
reaches: the first view of each robot, each toggle switched on and each choice option,
each button pressed (with 0 typed into every answer field and each choice at its last
option, so a prediction is committed and revealed), and a few seconds of ticks after each (a
drive into a singularity, a run of the controllers). Plot colours do not count: the texts name scene objects.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

import numpy as np
import pytest
from lesson_checks import make
from prediction_checks import commit_predictions

from jacobian_tutor.lessons import catalog
from jacobian_tutor.lessons.framework.controls import Button, Choice, TextField, Toggle
from jacobian_tutor.lessons.framework.view import Image, Text, View

COLOUR_WORD = re.compile(
    r"\b(red|orange|yellow|green|blue|purple|violet|pink|grey|gray|black|white)\b", re.I
)
ALIAS = {"gray": "grey", "violet": "purple"}
NAMED = {  # a reference RGB for each name a text uses
    "red": (0.85, 0.15, 0.15),
    "orange": (1.0, 0.55, 0.05),
    "yellow": (0.95, 0.85, 0.1),
    "green": (0.15, 0.65, 0.2),
    "blue": (0.2, 0.45, 0.9),
    "purple": (0.6, 0.25, 0.8),
    "pink": (1.0, 0.45, 0.7),
    "grey": (0.5, 0.5, 0.5),
    "black": (0.08, 0.08, 0.08),
    "white": (0.97, 0.97, 0.97),
}
TICKS, DT = 150, 0.02  # s of simulated time after each input: 3 s


def nearest_name(rgb: object) -> str:
    """The name in :data:`NAMED` closest to ``rgb`` (0–1 floats) in RGB."""
    c = np.asarray(rgb, dtype=float)[:3]
    return min(NAMED, key=lambda k: float(np.sum((np.asarray(NAMED[k]) - c) ** 2)))


def drawn_names(view: View) -> set[str]:
    """The named colours of everything ``view`` draws in the scene."""
    out: set[str] = set()
    for o in view.overlays:
        if isinstance(o, Text):  # a label (an axis's ticks): no colour of its own
            continue
        if isinstance(o, Image):
            px = np.asarray(o.rgb, dtype=float).reshape(-1, 3) / 255.0
            out |= {nearest_name(c) for c in px[:: max(1, len(px) // 4000)]}
        else:
            out.add(nearest_name(o.color))
    out |= {nearest_name(a.color) for a in view.arms if a.name != "robot" and a.color}
    return out


def text_words(lesson) -> set[str]:
    texts = [lesson.text or ""]
    for c in lesson.controls():
        texts += [str(getattr(c, "label", "") or ""), str(getattr(c, "hint", "") or "")]
    return {ALIAS.get(w.lower(), w.lower()) for t in texts for w in COLOUR_WORD.findall(t)}


def type_answers(lesson, fields: list[str], choices: list[Choice]) -> None:
    """0 in every answer field, each choice at its last option (the first may be a
    placeholder), so a check commits a prediction."""
    for field in fields:
        lesson.setters()[field]("0")
    for choice in choices:
        lesson.setters()[choice.name](choice.options[-1])


def states(lesson_id: str, robot: str) -> Iterator[View]:
    """Views a student reaches: first view, and each toggle/choice/button then ticks; last,
    every check pressed (each prediction committed) and then every toggle switched on (what a
    lesson draws only once predicted, e.g. a drive's stop arrows)."""
    yield make(lesson_id, robot).view()
    inputs: list[tuple[str, object]] = []
    for c in make(lesson_id, robot).controls():
        if isinstance(c, Toggle):
            inputs.append((c.name, True))
        elif isinstance(c, Choice):
            inputs += [(c.name, option) for option in c.options]
        elif isinstance(c, Button):
            inputs.append((c.name, None))
    inputs.append(("", "everything"))
    fields = [c.name for c in make(lesson_id, robot).controls() if isinstance(c, TextField)]
    choices = [c for c in make(lesson_id, robot).controls() if isinstance(c, Choice)]
    for name, value in inputs:
        lesson = make(lesson_id, robot)
        if value is None:  # a button: a check commits what is typed (a prediction reveals)
            type_answers(lesson, fields, choices)
            lesson.actions()[name]()
        elif value == "everything":
            commit_predictions(lesson)  # what each hides is then drawn
            for c in lesson.controls():
                if isinstance(c, Toggle):
                    lesson.setters()[c.name](True)
        else:
            lesson.setters()[name](value)
        yield lesson.view()
        for k in range(TICKS):
            lesson.tick(DT)
            if k % 10 == 9:
                yield lesson.view()


@pytest.mark.parametrize("entry", catalog.entries(), ids=lambda e: e.id)
def test_every_colour_the_text_names_is_drawn(entry) -> None:
    words = text_words(make(entry.id, entry.robots[0]))
    drawn: set[str] = set()
    for robot in entry.robots:
        for view in states(entry.id, robot):
            drawn |= drawn_names(view)
            if words <= drawn:
                return
    assert words <= drawn, f"{entry.id}: the text names {sorted(words - drawn)}; drawn {drawn}"


def test_the_named_colours_of_the_palette() -> None:
    """The names the lessons' colours get: jacobian-2dof's J·θ̇ is green and v orange."""
    assert nearest_name((0.1, 0.7, 0.2)) == "green"
    assert nearest_name((1.0, 0.55, 0.0)) == "orange"
    assert nearest_name((0.9, 0.1, 0.1)) == "red"
    assert nearest_name((0.6, 0.2, 0.8)) == "purple"
    assert nearest_name((0.45, 0.45, 0.45)) == "grey"
    assert nearest_name((0.95, 0.85, 0.1)) == "yellow"
