"""A tiny lesson for the app's tests: every kind of control, a target, overlays and a plot.

It stands in for the real lessons (written separately) so that the renderer, the websocket
protocol and the browser can be tested against one known backend.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from jacobian_tutor.lessons import control
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework import (
    Arrow,
    Button,
    History,
    Lesson,
    Points,
    Polyline,
    Slider,
    Task,
    TextField,
    Toggle,
)
from jacobian_tutor.lessons.framework.controls import TargetSpec


class FixtureLesson(Lesson):
    """Drag the target; a damped-least-squares loop moves the arm to it."""

    id = "app-fixture"
    title = "App test lesson"
    goal = "Drag the target and watch the arm follow."
    text = "Drag the **target**. Change the gain. Type the rank of J at home."
    robots = ("planar2", "panda")

    kp = Slider("gain Kp", 0.0, 10.0, 0.1, 4.0, "1/s", group="Controller")
    show_error = Toggle("show error arrow", True, group="Controller")
    to_home = Button("target to home", group="Controller", name="home", then=lambda s: s.go_home())
    answer = TextField("rank of J at home", placeholder="a number")
    check_rank = Button("Check my rank", check="rank", then=lambda self: self.judge_rank())
    rank = Task("rank of J at home")

    def setup(self) -> None:
        self.T_target = self.robot.fk(self.q)
        self.trail: deque[np.ndarray] = deque(maxlen=120)
        self.errors = History(["‖e‖"])

    def target_spec(self) -> TargetSpec:
        return TargetSpec(planar=self.robot.planar, scale=0.3)

    def set_target(self, T_world_target: ArrayLike) -> None:
        T = np.asarray(T_world_target, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise InputError("target must be a finite 4x4 pose")
        self.T_target = T.copy()

    def judge_rank(self) -> None:
        expected = np.linalg.matrix_rank(self.robot.task_jacobian(self.robot.neutral()))
        ok = self.answer.strip() == str(expected)
        self.pass_check("rank", ok, "correct" if ok else f"not {self.answer!r}")

    def go_home(self) -> None:
        self.T_target = self.robot.fk(self.robot.neutral())

    def home(self) -> None:
        super().home()
        self.T_target = self.robot.fk(self.q)

    def error(self) -> float:
        return float(np.linalg.norm(self.T_target[:3, 3] - self.robot.task_point(self.q)))

    def animating(self) -> bool:
        return self.kp > 0 and self.error() > 1e-4

    def step(self, dt: float) -> bool:
        self.q = control.task_space_step(self.robot, self.q, self.T_target, self.kp, dt)
        self.trail.append(self.robot.task_point(self.q))
        self.errors.add(self.now(), {"‖e‖": self.error()})
        return True

    def target(self) -> np.ndarray:
        return self.T_target

    def draw(self) -> tuple[Any, ...]:
        ee = self.robot.task_point(self.q)
        joints = np.array([T[:3, 3] for T in self.robot.joint_poses(self.q)])
        out: list = [Points("joints", joints, (0.1, 0.1, 0.1), 0.04)]
        if self.show_error:
            out.append(Arrow("error", ee, self.T_target[:3, 3] - ee, (0.9, 0.2, 0.2), "e"))
        if len(self.trail) >= 2:
            out.append(Polyline("trail", np.array(self.trail), (0.3, 0.3, 0.8)))
        return tuple(out)

    def readouts(self) -> tuple[Any, ...]:
        return (self.errors.plot("error", "Position error", "t [s]"),)


class BrokenLesson(FixtureLesson):
    """A lesson whose button raises a bug (not an InputError): for isolation tests."""

    id = "app-broken"
    title = "Broken test lesson"
    goal = "Raises when its button is pressed."

    def go_home(self) -> None:
        raise RuntimeError("bug in lesson code (home)")


class NanLesson(FixtureLesson):
    """A lesson whose overlays go non-finite when its toggle is off: for sanitizing tests."""

    id = "app-nan"
    title = "NaN test lesson"
    goal = "Returns NaN overlays."

    def draw(self) -> tuple[Any, ...]:
        nan = np.full(3, math.nan)
        return (
            Arrow("bad_arrow", nan, nan),
            Points("bad_points", np.array([[0.0, 0.0, 0.0], [math.inf, 0.0, 0.0]])),
            Polyline(
                "bad_line", np.array([[0.0, 0.0, 0.0], [math.nan, 1.0, 0.0], [1.0, 1.0, 0.0]])
            ),
            *super().draw(),
        )


LESSON = FixtureLesson
LESSONS = (FixtureLesson,)
