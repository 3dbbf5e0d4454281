"""The seam between lessons and the app: declared controls in, a plain-data view out.

A lesson never draws. It declares its controls (:data:`Control`), takes inputs
(:meth:`Lesson.set_control`, :meth:`Lesson.press`, :meth:`Lesson.set_joints`,
:meth:`Lesson.set_target`, :meth:`Lesson.tick`) and returns a :class:`View`. The app turns
declarations into GUI elements and views into scene updates; tests drive a lesson exactly
as the browser does, without a browser. Values from the browser are validated by
:mod:`lessons.framework.inputs` (its helpers are re-exported here).

Units: radians and metres inside; a :class:`Slider` with ``unit="deg"`` is shown and set in
degrees by the app, but :meth:`Lesson.set_control` always receives the displayed value.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from lessons.analysis import Analysis, analyze
from lessons.errors import InputError
from lessons.framework.history import History
from lessons.framework.inputs import as_float
from lessons.framework.panel import standard_panel
from lessons.framework.view import (
    ArmView,
    Check,
    Control,
    Message,
    Overlay,
    Plot,
    Readout,
    TargetSpec,
    View,
)
from lessons.robots import Robot, load
from lessons.types import Array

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
        self._analysis_cache: tuple[Robot, Array, Analysis] | None = None  # robot, q, analysis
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

    def current_analysis(self) -> Analysis:
        """``analyze(robot.task_jacobian(q))`` at the current ``q``, computed once per ``q``
        (the σ/μ history and the standard panel of the next view share it)."""
        cached = getattr(self, "_analysis_cache", None)
        if cached is not None and cached[0] is self.robot and np.array_equal(cached[1], self.q):
            return cached[2]
        a = analyze(self.robot.task_jacobian(self.q))
        self._analysis_cache = (self.robot, np.array(self.q, dtype=float), a)
        return a

    def _record(self) -> None:
        a = self.current_analysis()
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
        ellipsoid, std = standard_panel(self.robot, self.q, self.current_analysis())
        std_plot = self.sigma_history.plot("sigma", "Singular values and μ", "t [s]")
        checks = tuple(
            Check(n, label, self.passed.get(n, False), self.feedback.get(n, ""))
            for n, label in self.check_names()
        )
        robot, lengths = self.robot.name, self.robot.link_lengths
        return View(
            arms=tuple(
                a if a.robot else replace(a, robot=robot, link_lengths=lengths) for a in self.arms()
            ),
            overlays=(ellipsoid, *self.overlays()),
            readouts=(*std, *self.readouts()),
            plots=(std_plot, *self.plots()),
            messages=tuple(self.messages),
            checks=checks,
            target=self.target(),
        )


@dataclass
class LessonInfo:
    """Picker entry: id, title, goal, robots offered."""

    id: str
    title: str
    goal: str
    robots: tuple[str, ...] = field(default_factory=tuple)
