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
from jacobian_tutor.lessons.framework.legacy import (
    Arrow,
    Button,
    History,
    Lesson,
    Points,
    Polyline,
    Slider,
    TargetSpec,
    TextField,
    Toggle,
)


class FixtureLesson(Lesson):
    """Drag the target; a damped-least-squares loop moves the arm to it."""

    id = "app-fixture"
    title = "App test lesson"
    goal = "Drag the target and watch the arm follow."
    text = "Drag the **target**. Change the gain. Type the rank of J at home."
    robots = ("planar2", "panda")

    def __init__(self, robot: str | None = None, **kwargs: Any) -> None:
        super().__init__(robot, **kwargs)
        self.kp = 4.0
        self.show_error = True
        self.answer = ""
        self.T_target = self.robot.fk(self.q)
        self.trail: deque[np.ndarray] = deque(maxlen=120)
        self.errors = History(["‖e‖"])

    def controls(self):
        return (
            Slider("kp", "gain Kp", 0.0, 10.0, 0.1, self.kp, unit="1/s", group="Controller"),
            Toggle("show_error", "show error arrow", self.show_error, group="Controller"),
            Button("home", "target to home", group="Controller"),
            TextField("answer", "rank of J at home", self.answer, placeholder="a number"),
            Button("check_rank", "Check my rank", check="rank"),
        )

    def target_spec(self) -> TargetSpec:
        return TargetSpec(planar=self.robot.planar, scale=0.3)

    def check_names(self):
        return (("rank", "rank of J at home"),)

    def set_target(self, T_world_target: ArrayLike) -> None:
        T = np.asarray(T_world_target, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise InputError("target must be a finite 4x4 pose")
        self.T_target = T.copy()

    def setters(self):
        return {
            "kp": self.assign("kp"),
            "show_error": self.assign("show_error"),
            "answer": self.assign("answer"),
        }

    def actions(self):
        return {"home": self._home, "check_rank": self._check_rank}

    def _check_rank(self) -> None:
        expected = np.linalg.matrix_rank(self.robot.task_jacobian(self.robot.neutral()))
        ok = self.answer.strip() == str(expected)
        self.pass_check("rank", ok, "correct" if ok else f"not {self.answer!r}")

    def _home(self) -> None:
        self.T_target = self.robot.fk(self.robot.neutral())

    def reset(self) -> None:
        super().reset()
        self.T_target = self.robot.fk(self.q)

    def error(self) -> float:
        return float(np.linalg.norm(self.T_target[:3, 3] - self.robot.task_point(self.q)))

    def animating(self) -> bool:
        return self.kp > 0 and self.error() > 1e-4

    def tick(self, dt: float) -> bool:
        self.q = control.task_space_step(self.robot, self.q, self.T_target, self.kp, dt)
        self.trail.append(self.robot.task_point(self.q))
        self.errors.add(self.now(), {"‖e‖": self.error()})
        self._record()
        return True

    def target(self) -> np.ndarray:
        return self.T_target

    def overlays(self):
        ee = self.robot.task_point(self.q)
        joints = np.array([T[:3, 3] for T in self.robot.joint_poses(self.q)])
        out: list = [Points("joints", joints, (0.1, 0.1, 0.1), 0.04)]
        if self.show_error:
            out.append(Arrow("error", ee, self.T_target[:3, 3] - ee, (0.9, 0.2, 0.2), "e"))
        if len(self.trail) >= 2:
            out.append(Polyline("trail", np.array(self.trail), (0.3, 0.3, 0.8)))
        return tuple(out)

    def plots(self):
        return (self.errors.plot("error", "Position error", "t [s]"),)


class BrokenLesson(FixtureLesson):
    """A lesson whose button raises a bug (not an InputError): for isolation tests."""

    id = "app-broken"
    title = "Broken test lesson"
    goal = "Raises when its button is pressed."

    def actions(self):
        return {"home": self._bug}

    def _bug(self) -> None:
        raise RuntimeError("bug in lesson code (home)")


class NanLesson(FixtureLesson):
    """A lesson whose overlays go non-finite when its toggle is off: for sanitizing tests."""

    id = "app-nan"
    title = "NaN test lesson"
    goal = "Returns NaN overlays."

    def overlays(self):
        nan = np.full(3, math.nan)
        return (
            Arrow("bad_arrow", nan, nan),
            Points("bad_points", np.array([[0.0, 0.0, 0.0], [math.inf, 0.0, 0.0]])),
            Polyline(
                "bad_line", np.array([[0.0, 0.0, 0.0], [math.nan, 1.0, 0.0], [1.0, 1.0, 0.0]])
            ),
            *super().overlays(),
        )


LESSON = FixtureLesson
LESSONS = (FixtureLesson,)
