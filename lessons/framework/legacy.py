"""TRANSITION SHIM (issue 18): the lesson contract before the declarative one, for the lessons
not ported yet. A lesson here lists its controls in ``controls()`` (``*super().controls()``
last), its setters, actions and checks in ``setters()``, ``actions()`` and
``check_names()``, holds old-style :class:`~lessons.framework.predict.Question` objects as
instance attributes, and draws with ``overlays()``, ``readouts()``, ``plots()``, ``arms()``
and ``current_messages()``. It goes when the last lesson is ported.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import replace
from functools import partial
from typing import Any, TypeVar

from numpy.typing import ArrayLike

from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises.predict import Verdict
from jacobian_tutor.lessons.framework import base
from jacobian_tutor.lessons.framework.base import Drawn
from jacobian_tutor.lessons.framework.controls import (
    Button,
    Choice,
    Control,
    Slider,
    TargetSpec,
    TextField,
    Toggle,
    ValueControl,
)
from jacobian_tutor.lessons.framework.formatting import (
    fmt,
    fmt_matrix,
    fmt_number,
    fmt_vector,
    jacobian_labels,
    matrix_table,
)
from jacobian_tutor.lessons.framework.history import History
from jacobian_tutor.lessons.framework.inputs import (
    TEXT_MAX_LENGTH,
    as_float,
    as_transform,
    control_value,
)
from jacobian_tutor.lessons.framework.panel import (
    Panel,
    ellipse_polyline,
    ellipsoid_scale,
    fit_scale,
    introduced,
    pad3,
    pad33,
    standard_panel,
)
from jacobian_tutor.lessons.framework.predict import (
    Judgement,
    Question,
    already_shown,
    answer_controls,
    short,
)
from jacobian_tutor.lessons.framework.question import HIDDEN, Prediction
from jacobian_tutor.lessons.framework.view import (
    LIVE_T,
    RUN_T,
    SIM_T,
    ArmView,
    Arrow,
    Check,
    Ellipsoid,
    Image,
    Message,
    Overlay,
    Plot,
    Points,
    Polyline,
    Readout,
    Series,
    View,
)
from jacobian_tutor.lessons.robots import Robot
from jacobian_tutor.lessons.types import Action, Array, Color, Setter

T = TypeVar("T")


class LegacyLesson(base.Lesson):
    """The contract before issue 18 (see the module docstring), on the new base."""

    messages: list[Message]

    def __init__(self, robot: str | None = None, clock: Callable[[], float] = time.monotonic):
        super().__init__(robot, clock)
        self.messages: list[Message] = []

    def draw(self) -> tuple[Drawn, ...]:
        return (*self.arms(), *self.overlays(), *self.current_messages())

    def controls(self) -> tuple[Control, ...]:  # type: ignore[override]
        """The questions' controls (old lessons return their own, then these)."""
        return tuple(c for q in self.questions() for c in q.controls())

    def setters(self) -> Mapping[str, Setter]:
        values = (c for c in self.controls() if isinstance(c, ValueControl))
        stored = {c.name: self.assign(c.store) for c in values if c.store}
        questions = (q.setters() for q in self.questions())
        return {**stored, **{name: setter for s in questions for name, setter in s.items()}}

    def actions(self) -> Mapping[str, Action]:
        checks = (q.actions(partial(self.judge_question, q)) for q in self.questions())
        return {name: action for a in checks for name, action in a.items()}

    def check_names(self) -> tuple[tuple[str, str], ...]:
        return tuple(q.check_name() for q in self.questions())

    def questions(self) -> tuple[Question, ...]:
        """Every old-style Question the lesson holds as an attribute, in the order set."""
        return tuple(v for v in vars(self).values() if isinstance(v, Question))

    def predictions(self) -> tuple[Prediction, ...]:
        held = (v for v in vars(self).values() if isinstance(v, Prediction))
        return (*held, *(q.prediction for q in self.questions() if not q.retry))

    def judge_question(self, question: Question) -> None:
        judged = question.judged()
        if judged is None:
            return
        if question.retry:
            self.pass_check(question.check, judged[0], judged[1])
            return
        if question.reveal is None:
            self.commit_prediction(question.prediction, *judged)
            return
        ok, feedback, readable = judged
        verdict = Verdict(("correct" if ok else "wrong") if readable else "invalid", feedback)
        committed = question.prediction.commit(verdict)
        text = committed.message
        if committed is verdict and verdict.status != "invalid":
            text += question.reveal()
        self.pass_check(question.check, committed.correct, text.strip())

    def commit_prediction(
        self, prediction: Prediction, ok: bool, feedback: str, readable: bool = True
    ) -> bool:
        verdict = Verdict(("correct" if ok else "wrong") if readable else "invalid", feedback)
        committed = prediction.commit(verdict)
        self.pass_check(prediction.name, committed.correct, committed.message)
        return committed is verdict and verdict.status != "invalid"

    def read_answer(
        self, check: str, read: Callable[[], T], prefix: str = "Could not read your answer: "
    ) -> T | None:
        try:
            return read()
        except InputError as exc:
            self.pass_check(check, False, f"{prefix}{exc}.")
            return None

    def assign(self, attribute: str, then: Action | None = None) -> Setter:
        if not hasattr(self, attribute):
            raise AttributeError(f"{type(self).__name__} has no attribute {attribute!r}")

        def setter(value: Any) -> None:
            setattr(self, attribute, value)
            if then is not None:
                then()

        return setter

    def checked_joints(self, q: ArrayLike) -> Array:
        try:
            return self.robot.clamp(q)
        except ValueError as exc:
            raise InputError(str(exc)) from exc

    def tick(self, dt: float) -> bool:  # type: ignore[misc]
        return False

    def overlays(self) -> tuple[Overlay, ...]:
        return ()

    def readouts(self) -> tuple[Readout, ...]:
        return ()

    def plots(self) -> tuple[Plot, ...]:
        return ()

    def arms(self) -> tuple[ArmView, ...]:
        return (ArmView("robot", self.q.copy()),)

    def current_messages(self) -> tuple[Message, ...]:
        return tuple(self.messages)

    def introduced_quantities(self) -> tuple[str, ...]:
        return self.panel_shows

    def panel(self) -> Panel:
        ellipsoid, readouts = standard_panel(self.robot, self.q, self.current_analysis())
        plot = self.sigma_history.plot("sigma", "Singular values and μ", LIVE_T)
        panel = Panel(overlays=(ellipsoid,), readouts=readouts, plots=(plot,))
        return introduced(panel, self.introduced_quantities())

    def view(self, readouts: bool = True) -> View:
        panel = self.panel()
        robot, lengths = self.robot.name, self.robot.link_lengths
        return View(
            arms=tuple(
                a if a.robot else replace(a, robot=robot, link_lengths=lengths) for a in self.arms()
            ),
            overlays=(*panel.overlays, *self.overlays()),
            readouts=(*panel.readouts, *self.readouts()) if readouts else (),
            plots=(*panel.plots, *self.plots()) if readouts else (),
            messages=self.current_messages(),
            checks=self.checks(),
            target=self.target(),
        )


Lesson = LegacyLesson


def __getattr__(name: str) -> Any:
    """The old link-length mixin, imported late (it extends LegacyLesson)."""
    if name in ("LENGTH_RANGE", "LinkLengthsLesson"):
        from jacobian_tutor.lessons.framework import links

        return getattr(links, name)
    raise AttributeError(name)


__all__ = [
    "HIDDEN",
    "LIVE_T",
    "RUN_T",
    "SIM_T",
    "TEXT_MAX_LENGTH",
    "Action",
    "ArmView",
    "Array",
    "Arrow",
    "Button",
    "Check",
    "Choice",
    "Color",
    "Control",
    "Ellipsoid",
    "History",
    "Image",
    "Judgement",
    "Lesson",
    "Message",
    "Overlay",
    "Panel",
    "Plot",
    "Points",
    "Polyline",
    "Prediction",
    "Question",
    "Readout",
    "Robot",
    "Series",
    "Setter",
    "Slider",
    "TargetSpec",
    "TextField",
    "Toggle",
    "View",
    "already_shown",
    "answer_controls",
    "as_float",
    "as_transform",
    "control_value",
    "ellipse_polyline",
    "ellipsoid_scale",
    "fit_scale",
    "fmt",
    "fmt_matrix",
    "fmt_number",
    "fmt_vector",
    "jacobian_labels",
    "matrix_table",
    "pad3",
    "pad33",
    "short",
    "standard_panel",
]
