"""The seam between lessons and the app (never viser): what a lesson author writes with.

A lesson is a :class:`Lesson` subclass whose controls and questions are class attributes
(:class:`Slider`, :class:`Toggle`, :class:`Choice`, :class:`TextField`, :class:`Button`,
:class:`Question`, :class:`Task`, :class:`LinkLengths`; ``declare.Replay`` for a replayed
run), and whose :meth:`Lesson.draw`
returns what it draws (:class:`Arrow`, :class:`Polyline`, :class:`Points`,
:class:`Ellipsoid`, :class:`Image`, :class:`ArmView`, :class:`Message`) and
:meth:`Lesson.readouts` what it reads out (:class:`Readout`, :class:`Plot` of
:class:`Series`). ``lessons/README.md`` "Writing a lesson" is the one page to read.

Modules: :mod:`.base` (the contract), :mod:`.declare` (controls and checks),
:mod:`.question` (questions and their rounds), :mod:`.view` (the plain data the app draws),
:mod:`.controls` (the plain data of the controls the app shows), :mod:`.panel` (the
standard panel), :mod:`.formatting`, :mod:`.colors`, :mod:`.history`, :mod:`.hand`,
:mod:`.inputs` (validation of what the browser sends). Verdicts on answers are
:mod:`lessons.exercises`'.
"""

from jacobian_tutor.lessons.framework.base import Lesson
from jacobian_tutor.lessons.framework.declare import (
    Button,
    Choice,
    LinkLengths,
    Slider,
    Task,
    TextField,
    Toggle,
)
from jacobian_tutor.lessons.framework.formatting import fmt, fmt_vector
from jacobian_tutor.lessons.framework.history import History
from jacobian_tutor.lessons.framework.panel import Panel, pad3
from jacobian_tutor.lessons.framework.question import HIDDEN, Question, already_shown
from jacobian_tutor.lessons.framework.view import (
    LIVE_T,
    RUN_T,
    SIM_T,
    ArmView,
    Arrow,
    Ellipsoid,
    Image,
    Message,
    Plot,
    Points,
    Polyline,
    Readout,
    Series,
    Text,
)

__all__ = [
    "HIDDEN",
    "LIVE_T",
    "RUN_T",
    "SIM_T",
    "ArmView",
    "Arrow",
    "Button",
    "Choice",
    "Ellipsoid",
    "History",
    "Image",
    "Lesson",
    "LinkLengths",
    "Message",
    "Panel",
    "Plot",
    "Points",
    "Polyline",
    "Question",
    "Readout",
    "Series",
    "Slider",
    "Task",
    "Text",
    "TextField",
    "Toggle",
    "already_shown",
    "fmt",
    "fmt_vector",
    "pad3",
]
