"""The seam between lessons and the app: declared controls in, a plain-data view out.

A lesson never draws. It declares its controls (:data:`Control`), takes inputs
(:meth:`Lesson.set_control`, :meth:`Lesson.press`, :meth:`Lesson.set_joints`,
:meth:`Lesson.set_target`, :meth:`Lesson.tick`) and returns a :class:`View`. The app turns
declarations into GUI elements and views into scene updates; tests drive a lesson exactly
as the browser does, without a browser.

Units: radians and metres inside; a :class:`Slider` with ``unit="deg"`` is shown and set in
degrees by the app, but :meth:`Lesson.set_control` always receives the displayed value.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lessons.analysis import Analysis, analyze, ellipse_points
from lessons.errors import InputError
from lessons.robots import Robot, load
from lessons.view import (  # noqa: F401  (re-exported: lessons use lessons.base)
    ArmView,
    Arrow,
    Button,
    Check,
    Choice,
    Control,
    Ellipsoid,
    Image,
    Message,
    Overlay,
    Plot,
    Points,
    Polyline,
    Readout,
    Series,
    Slider,
    TargetSpec,
    TextField,
    Toggle,
    View,
)

Array = NDArray[np.float64]
Color = tuple[float, float, float]

# -- helpers every lesson uses -----------------------------------------------------------


class History:
    """A rolling window of samples ``(x, {label: value})`` for live plots (pure data)."""

    def __init__(self, labels: Sequence[str], maxlen: int = 200) -> None:
        self.labels = tuple(labels)
        self.x: deque[float] = deque(maxlen=maxlen)
        self.y: dict[str, deque[float]] = {k: deque(maxlen=maxlen) for k in self.labels}

    def add(self, x: float, values: dict[str, float]) -> None:
        """Append one sample; non-finite values are stored as 0.0 (never NaN on a plot)."""
        self.x.append(float(x))
        for k in self.labels:
            v = float(values.get(k, 0.0))
            self.y[k].append(v if math.isfinite(v) else 0.0)

    def clear(self) -> None:
        self.x.clear()
        for d in self.y.values():
            d.clear()

    def plot(self, name: str, title: str, x_label: str, colors: Sequence[Color] = ()) -> Plot:
        palette = list(colors) or [
            (0.12, 0.47, 0.71), (1.0, 0.5, 0.05), (0.17, 0.63, 0.17),
            (0.84, 0.15, 0.16), (0.58, 0.4, 0.74), (0.55, 0.34, 0.29), (0.5, 0.5, 0.5),
        ]  # fmt: skip
        series = tuple(
            Series(k, np.array(self.y[k]), palette[i % len(palette)])
            for i, k in enumerate(self.labels)
        )
        return Plot(name, title, x_label, np.array(self.x), series)


def fmt(value: float, digits: int = 3) -> str:
    """A number for a person: ``∞`` for inf, fixed or scientific as fits."""
    if math.isinf(value):
        return "∞"
    if math.isnan(value):
        return "—"
    if value != 0 and (abs(value) < 10 ** (-digits) or abs(value) >= 1e5):
        return f"{value:.{digits - 1}e}"
    return f"{value:.{digits}f}"


def as_float(name: str, value: Any, lo: float, hi: float) -> float:
    """Validate a control value from the browser: a finite number in ``[lo, hi]``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise InputError(f"{name}: expected a number, got {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{name}: expected a finite number, got {value!r}")
    if not lo <= v <= hi:
        raise InputError(f"{name}: {v:g} is outside [{lo:g}, {hi:g}]")
    return v


def as_transform(name: str, value: Any, max_distance: float) -> Array:
    """Validate a pose from the browser (a dragged target): a finite (4, 4) rigid transform.

    The rotation must be orthonormal with det +1 (to 1e-6) and the last row ``0 0 0 1``; the
    origin within ``max_distance`` metres of the world origin.

    Returns:
        A new (4, 4) array with the rotation re-orthonormalised (``R = U Vᵀ`` of its SVD).

    Raises:
        InputError: Anything else.
    """
    try:
        T = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected a 4×4 matrix of numbers ({exc})") from exc
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InputError(f"{name}: expected a finite 4×4 matrix, got shape {T.shape}")
    R = T[:3, :3]
    if not np.allclose(T[3], (0, 0, 0, 1)) or not np.allclose(R.T @ R, np.eye(3), atol=1e-6):
        raise InputError(f"{name}: not a rigid transform (orthonormal R, last row 0 0 0 1)")
    if np.linalg.det(R) < 0:
        raise InputError(f"{name}: the rotation is a reflection (det R < 0)")
    if not float(np.linalg.norm(T[:3, 3])) <= max_distance:
        raise InputError(f"{name}: more than {max_distance:g} m from the base")
    U, _, Vt = np.linalg.svd(R)
    T[:3, :3] = U @ Vt
    return T


TEXT_MAX_LENGTH = 1000
"""Longest text a :class:`TextField` accepts (longer input is rejected, not truncated)."""


def control_value(controls: Sequence[Control], name: Any, value: Any) -> float | bool | str:
    """Validate ``value`` for the declared control called ``name``; nothing is changed.

    A :class:`Slider` takes a finite number in ``[min, max]`` (see :func:`as_float`), a
    :class:`Toggle` a bool, a :class:`Choice` one of its options, a :class:`TextField` a str
    of at most :data:`TEXT_MAX_LENGTH` characters. A :class:`Button` takes no value (use
    :meth:`Lesson.press`).

    Returns:
        The validated value (``float`` for sliders).

    Raises:
        InputError: ``name`` is not a declared control, or ``value`` does not fit it.
    """
    control = next((c for c in controls if isinstance(name, str) and c.name == name), None)
    if control is None:
        raise InputError(f"unknown control {name!r}")
    if isinstance(control, Slider):
        return as_float(control.label or name, value, control.min, control.max)
    if isinstance(control, Toggle):
        if not isinstance(value, bool | np.bool_):
            raise InputError(f"{control.label}: expected on/off, got {value!r}")
        return bool(value)
    if isinstance(control, Choice):
        if not isinstance(value, str) or value not in control.options:
            raise InputError(
                f"{control.label}: {value!r} is not one of: {', '.join(control.options)}"
            )
        return value
    if isinstance(control, TextField):
        if not isinstance(value, str):
            raise InputError(f"{control.label}: expected text, got {type(value).__name__}")
        if len(value) > TEXT_MAX_LENGTH:
            raise InputError(f"{control.label}: too long (over {TEXT_MAX_LENGTH} characters)")
        return value
    raise InputError(f"{name!r} is a button: press it instead of setting a value")


def standard_panel(
    robot: Robot, q: Array, a: Analysis | None = None
) -> tuple[Ellipsoid, tuple[Readout, ...]]:
    """The panel every lesson shows: the velocity ellipse/ellipsoid at the end effector (of
    the translational Jacobian) and readouts of det J, μ, κ, σ and rank.

    Returns:
        ``(ellipsoid, readouts)``.
    """
    J = robot.task_jacobian(q)
    J_v = J[:2] if robot.planar else J[:3]
    a_v = analyze(J_v)
    a_full = a if a is not None else (a_v if robot.planar else analyze(J))
    axes = np.zeros((3, 3))
    axes[: J_v.shape[0], : J_v.shape[0]] = a_v.ellipsoid_axes
    ellipsoid = Ellipsoid("ellipsoid", robot.task_point(q), axes)
    readouts = []
    if J.shape[0] == J.shape[1]:
        det = float(np.linalg.det(J))
        readouts.append(Readout("det", "det J", det, fmt(det)))
    readouts += [
        Readout("mu", "μ = √det(JJᵀ)", a_full.manipulability, fmt(a_full.manipulability)),
        Readout("kappa", "κ = σmax/σmin", a_full.condition_number, fmt(a_full.condition_number)),
        Readout(
            "sigma",
            "σ",
            float(a_full.singular_values[-1]),
            ", ".join(fmt(s) for s in a_full.singular_values),
        ),
        Readout("rank", "rank J", float(a_full.rank), f"{a_full.rank} of {J.shape[0]}"),
    ]
    return ellipsoid, tuple(readouts)


# -- the base class ----------------------------------------------------------------------


class Lesson:
    """Base class of an interactive lesson (override what the lesson needs).

    Class attributes: ``id``, ``title``, ``goal`` (one line), ``robots`` (names it offers;
    the first is the default), ``text`` (markdown: what to do, what to notice).

    The base keeps the student's arm ``q``, the joint sliders, an optional target, the
    standard σ/μ plot, and the checks passed; subclasses add controls and overlays.
    """

    id: ClassVar[str] = ""
    title: ClassVar[str] = ""
    goal: ClassVar[str] = ""
    text: ClassVar[str] = ""
    robots: ClassVar[tuple[str, ...]] = ("planar2",)

    def __init__(self, robot: str | None = None, clock: Callable[[], float] = time.monotonic):
        name = robot or self.robots[0]
        if name not in self.robots:
            raise InputError(
                f"lesson {self.id!r} offers robots {', '.join(self.robots)}, not {name!r}"
            )
        self.robot: Robot = load(name)
        self.q: Array = self.robot.neutral()
        self.clock = clock
        self.t0 = clock()
        self.passed: dict[str, bool] = {}
        self.feedback: dict[str, str] = {}
        self.messages: list[Message] = []
        self.sigma_history = History(["σ_min", "σ_max", "μ"])
        self._record()

    # -- declarations ---------------------------------------------------------------------
    def controls(self) -> tuple[Control, ...]:
        """The lesson's own controls (joint sliders and the target are the app's)."""
        return ()

    def target_spec(self) -> TargetSpec | None:
        """A draggable target, or None."""
        return None

    def check_names(self) -> tuple[tuple[str, str], ...]:
        """``(name, label)`` of each exercise check, in order."""
        return ()

    # -- inputs ---------------------------------------------------------------------------
    def set_joints(self, q: ArrayLike) -> None:
        """Set the arm (from the sliders); clamped to the joint limits."""
        try:
            self.q = self.robot.clamp(q)
        except ValueError as exc:
            raise InputError(str(exc)) from exc
        self._record()

    def set_joint(self, index: int, value: float) -> None:
        """Set one joint (radians) from its slider."""
        if not isinstance(index, int) or not 0 <= index < self.robot.nq:
            raise InputError(f"joint index must be 0..{self.robot.nq - 1}, got {index!r}")
        v = as_float(self.robot.joint_names[index], value, -1e3, 1e3)
        q = self.q.copy()
        q[index] = v
        self.set_joints(q)

    def set_target(self, T_world_target: ArrayLike) -> None:
        """Move the target (from the gizmo). Lessons with a target override this."""
        raise InputError(f"lesson {self.id!r} has no target")

    def set_control(self, name: str, value: Any) -> None:
        """Change one declared control. Raises :class:`InputError` and changes nothing on a
        bad value."""
        raise InputError(f"unknown control {name!r}")

    def press(self, name: str) -> None:
        """Press a declared button."""
        raise InputError(f"unknown button {name!r}")

    def reset(self) -> None:
        """Back to the home posture (the app's "reset" button)."""
        self.set_joints(self.robot.neutral())

    def animating(self) -> bool:
        """Whether the lesson wants :meth:`tick` calls (a controller is running)."""
        return False

    def tick(self, dt: float) -> bool:
        """Advance time by ``dt`` seconds; return whether anything changed."""
        return False

    # -- output ---------------------------------------------------------------------------
    def now(self) -> float:
        """Seconds since the lesson started, from its clock."""
        return self.clock() - self.t0

    def _record(self) -> None:
        a = analyze(self.robot.task_jacobian(self.q))
        sigma = a.singular_values
        self.sigma_history.add(
            self.now(),
            {"σ_min": a.sigma_min, "σ_max": float(sigma[0]), "μ": a.manipulability},
        )

    def pass_check(self, name: str, ok: bool, feedback: str) -> None:
        """Record one check's result (a pass is kept once earned)."""
        self.passed[name] = self.passed.get(name, False) or ok
        self.feedback[name] = feedback

    def overlays(self) -> tuple[Overlay, ...]:
        """The lesson's own overlays."""
        return ()

    def readouts(self) -> tuple[Readout, ...]:
        """The lesson's own readouts."""
        return ()

    def plots(self) -> tuple[Plot, ...]:
        """The lesson's own plots."""
        return ()

    def arms(self) -> tuple[ArmView, ...]:
        """Arms to draw: the student's (and ghosts)."""
        return (ArmView("robot", self.q.copy()),)

    def target(self) -> Array | None:
        """``T_world_target`` (4, 4) when the lesson has a target."""
        return None

    def view(self) -> View:
        """Everything to draw now: the standard panel plus the lesson's own."""
        ellipsoid, std = standard_panel(self.robot, self.q)
        std_plot = self.sigma_history.plot("sigma", "Singular values and μ", "t [s]")
        checks = tuple(
            Check(n, label, self.passed.get(n, False), self.feedback.get(n, ""))
            for n, label in self.check_names()
        )
        return View(
            arms=self.arms(),
            overlays=(ellipsoid, *self.overlays()),
            readouts=(*std, *self.readouts()),
            plots=(std_plot, *self.plots()),
            messages=tuple(self.messages),
            checks=checks,
            target=self.target(),
        )


def ellipse_polyline(name: str, axes: Array, center: Array, color: Color) -> Polyline:
    """An ellipse outline as a polyline (for 2-D ellipses drawn as curves)."""
    return Polyline(name, ellipse_points(axes, center), color)


@dataclass
class LessonInfo:
    """Picker entry: id, title, goal, robots offered."""

    id: str
    title: str
    goal: str
    robots: tuple[str, ...] = field(default_factory=tuple)
