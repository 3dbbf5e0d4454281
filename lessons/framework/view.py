"""Plain data a lesson returns across the seam: the :class:`View` and what it holds.

Nothing here computes; :mod:`lessons.framework.base` builds these, the app draws them. The
controls a lesson declares are in :mod:`lessons.framework.controls` (importable from here too).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from jacobian_tutor.lessons.framework.controls import (
    Button as Button,
)  # the controls, importable from here too
from jacobian_tutor.lessons.framework.controls import Choice as Choice
from jacobian_tutor.lessons.framework.controls import Control as Control
from jacobian_tutor.lessons.framework.controls import Slider as Slider
from jacobian_tutor.lessons.framework.controls import TargetSpec as TargetSpec
from jacobian_tutor.lessons.framework.controls import TextField as TextField
from jacobian_tutor.lessons.framework.controls import Toggle as Toggle
from jacobian_tutor.lessons.framework.formatting import fmt_matrix, matrix_table
from jacobian_tutor.lessons.types import Array, Color

# -- what a lesson returns ---------------------------------------------------------------


@dataclass(frozen=True)
class ArmView:
    """One arm to draw at ``q``. ``name == "robot"`` is the student's arm (sliders follow it);
    any other name is a ghost (drawn with ``color`` and ``opacity``).

    ``robot`` and ``link_lengths`` are the arm's geometry (``"planar2"``, ``(1.5, 0.8)``;
    ``()`` for an arm from example-robot-data): the app draws exactly this arm and redraws
    it when they change. Left empty, :meth:`Lesson.view` fills in the lesson's robot."""

    name: str
    q: Array
    color: Color | None = None
    opacity: float = 1.0
    robot: str = ""
    link_lengths: tuple[float, ...] = ()

    @property
    def geometry(self) -> tuple[str, tuple[float, ...]]:
        """``(robot, link_lengths)``: a hashable key of what the arm looks like."""
        return (self.robot, tuple(self.link_lengths))


@dataclass(frozen=True)
class Arrow:
    """An arrow from ``origin`` along ``vector`` (world, metres)."""

    name: str
    origin: Array
    vector: Array
    color: Color = (0.9, 0.2, 0.2)
    label: str = ""


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoid at ``center`` with semi-axes the columns of ``axes`` (3, 3); a zero
    column makes it flat (an ellipse, or a segment at a singularity)."""

    name: str
    center: Array
    axes: Array
    color: Color = (0.2, 0.5, 0.9)
    opacity: float = 0.5


@dataclass(frozen=True)
class Polyline:
    """A line through ``points`` (k, 3)."""

    name: str
    points: Array
    color: Color = (0.2, 0.2, 0.2)
    width: float = 2.0


@dataclass(frozen=True)
class Points:
    """Dots at ``points`` (k, 3)."""

    name: str
    points: Array
    color: Color = (0.1, 0.1, 0.1)
    size: float = 0.03


@dataclass(frozen=True)
class Image:
    """An RGB image (h, w, 3) uint8 lying in the xy-plane centred at ``center`` with size
    ``(width, height)`` in metres (e.g. a heat map over joint space).

    Seen from +z like a picture: row 0 is the top edge (largest y), column 0 the left edge
    (smallest x); pixel ``rgb[i, j]`` covers the cell centred at
    ``center + ((j + 0.5) / w - 0.5) * width * x̂ + (0.5 - (i + 0.5) / h) * height * ŷ``."""

    name: str
    rgb: NDArray[np.uint8]
    center: Array
    size: tuple[float, float]


Anchor = Literal["top-center", "center-right", "center-left", "bottom-center"]


@dataclass(frozen=True)
class Text:
    """A short text in the scene at ``position`` (3,), e.g. an axis's tick value. The point
    ``anchor`` names sits at ``position``: "top-center" hangs the text below it,
    "center-right" puts it left of it."""

    name: str
    position: Array
    text: str
    anchor: Anchor = "top-center"


Overlay = Arrow | Ellipsoid | Polyline | Points | Image | Text


@dataclass(frozen=True)
class Readout:
    """A labelled value in the panel; ``text`` is already formatted for a person. A matrix
    readout also has ``table``, the matrix as a small markdown table
    (:func:`~lessons.framework.formatting.matrix_table`; build one with :meth:`matrix`):
    the panel shows the table, ``text`` stays its one-line form."""

    name: str
    label: str
    value: float
    text: str
    table: str = ""

    @classmethod
    def matrix(
        cls,
        name: str,
        label: str,
        M: Array,
        spec: str | None = "+.3f",
        value: float | None = None,
        *,
        rows: Sequence[str] = (),
        cols: Sequence[str] = (),
    ) -> Readout:
        """A matrix readout: ``text`` by :func:`fmt_matrix`, ``table`` by
        :func:`matrix_table` (``rows`` / ``cols`` label them); ``value`` defaults to the
        largest magnitude of an entry."""
        A = np.atleast_2d(np.asarray(M, dtype=float))
        v = float(np.abs(A).max()) if value is None and A.size else float(value or 0.0)
        text = fmt_matrix(A, spec)
        return cls(name, label, v, text, matrix_table(A, spec, rows, cols))


@dataclass(frozen=True)
class Series:
    """One curve of a plot. ``fit=False``: a reference curve (a theory, a limit) that does
    not set the axis range, so it never squeezes the measured curves."""

    label: str
    y: Array
    color: Color = (0.2, 0.4, 0.8)
    fit: bool = True


# The x labels of time. The app gives the plots of one panel that share an x label one x
# window, so a plot over its own clock needs its own label: the live histories (the σ/μ
# plot, a lesson's rolling plots) use LIVE_T, seconds since the lesson opened; a plot of a
# precomputed run (a replay, a test run) uses RUN_T, the time within that run; a history
# over the lesson's own simulated time (which starts when its simulation does, and runs
# slow when the server is loaded) uses SIM_T.
LIVE_T = "t [s]"
RUN_T = "t in the run [s]"
SIM_T = "simulated t [s]"


@dataclass(frozen=True)
class Plot:
    """A line plot: shared numeric ``x`` (not time of day) and one or more series. Plots with
    the same ``x_label`` are drawn over one x window (see :data:`LIVE_T`, :data:`RUN_T`)."""

    name: str
    title: str
    x_label: str
    x: Array
    series: tuple[Series, ...]


@dataclass(frozen=True)
class Message:
    """A note for the student: ``level`` is info, success, warning or error; ``name``
    (optional) lets a question hide it until committed (``Question(hides=…)``)."""

    level: Literal["info", "success", "warning", "error"]
    text: str
    name: str = ""


@dataclass(frozen=True)
class Check:
    """One exercise check: whether this student has passed it (at least once, for this
    lesson and robot), the explanation of the latest attempt, and that attempt's verdict
    (``last``: None before any attempt). ``key``: what the progress store keeps it under
    (see :meth:`lessons.framework.base.Lesson.progress_key`; "" means ``name``)."""

    name: str
    label: str
    passed: bool
    feedback: str = ""
    last: bool | None = None
    key: str = ""


@dataclass(frozen=True)
class View:
    """Everything the app draws for one student, as plain data."""

    arms: tuple[ArmView, ...]
    overlays: tuple[Overlay, ...] = ()
    readouts: tuple[Readout, ...] = ()
    plots: tuple[Plot, ...] = ()
    messages: tuple[Message, ...] = ()
    checks: tuple[Check, ...] = ()
    target: Array | None = None  # T_world_target (4, 4), where the gizmo should be

    @property
    def q(self) -> Array:
        """The student's arm configuration."""
        return next(a.q for a in self.arms if a.name == "robot")

    def progress_text(self) -> str:
        """E.g. ``"2 of 3 checks passed"``, or "" when the lesson has no checks."""
        if not self.checks:
            return ""
        return f"{sum(c.passed for c in self.checks)} of {len(self.checks)} checks passed"
