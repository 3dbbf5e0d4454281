"""The seam between lessons and the app (never viser).

- :mod:`lessons.framework.base` — :class:`Lesson`, the base class every lesson extends (the
  contract: controls, setters, actions, check_names; the questions' entries come from the
  base).
- :mod:`lessons.framework.controls` — the controls a lesson declares (sliders, toggles,
  choices, buttons, text fields; ``group=`` is a keyword) and its draggable target.
- :mod:`lessons.framework.view` — the plain data a lesson returns (the :class:`View`: arms,
  overlays, readouts, plots, messages, checks).
- :mod:`lessons.framework.inputs` — validation of what the browser sends.
- :mod:`lessons.framework.history` — rolling time series for live plots.
- :mod:`lessons.framework.panel` — the standard panel (velocity ellipse, det J, μ, κ, σ),
  :class:`Panel`, what the overridable ``Lesson.panel()`` hook returns.
- :mod:`lessons.framework.formatting` — numbers, vectors and matrices for a person.
- :mod:`lessons.framework.colors` — the named colours lessons draw with (``GREEN``, ``RED``,
  ``ORANGE``, ``GREY``, ``PURPLE``, ``BLUE``).
- :mod:`lessons.framework.links` — link-length sliders of a planar arm and its rebuild.
- :mod:`lessons.framework.replay` — Play and a time slider over precomputed runs
  (:class:`ReplayLesson`).
- :mod:`lessons.framework.predict` — the state of a predict-then-verify exercise
  (:class:`Prediction`), a question a lesson judges itself (:class:`Question`: its
  answer control, Check button and judge, :func:`answer_controls`), and the record of a
  lesson's checks that :class:`Lesson` extends (:class:`ChecksMixin`).

The names a lesson author needs are importable from here; a lesson usually imports three
short lines: the base and helpers from here, its controls from ``controls``, what it draws
from ``view``.
"""

from jacobian_tutor.lessons.framework.base import Lesson
from jacobian_tutor.lessons.framework.controls import (
    Button,
    Choice,
    Control,
    Slider,
    TargetSpec,
    TextField,
    Toggle,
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
from jacobian_tutor.lessons.framework.links import LENGTH_RANGE, LinkLengthsLesson
from jacobian_tutor.lessons.framework.panel import (
    Panel,
    ellipse_polyline,
    ellipsoid_scale,
    fit_scale,
    pad3,
    pad33,
    standard_panel,
)
from jacobian_tutor.lessons.framework.predict import (
    HIDDEN,
    Judgement,
    Prediction,
    Question,
    already_shown,
    answer_controls,
    short,
)
from jacobian_tutor.lessons.framework.replay import ReplayLesson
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
from jacobian_tutor.lessons.types import Action, Array, Color, Setter

__all__ = [
    "LIVE_T",
    "RUN_T",
    "SIM_T",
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
    "HIDDEN",
    "History",
    "Image",
    "Judgement",
    "LENGTH_RANGE",
    "Lesson",
    "LinkLengthsLesson",
    "Message",
    "Overlay",
    "Panel",
    "Plot",
    "Points",
    "Polyline",
    "Prediction",
    "Question",
    "Readout",
    "ReplayLesson",
    "Series",
    "Setter",
    "Slider",
    "TEXT_MAX_LENGTH",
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
