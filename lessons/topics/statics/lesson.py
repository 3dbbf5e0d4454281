r"""Lesson ``statics``: τ = Jᵀ F, the force ellipse as the dual of the velocity ellipse, and
the singular direction in which the arm holds a load with no torque (Modern Robotics §5.4).

The 2-link arm pushes with a force F at its hand (to hold a load); the joint torques are
:math:`\tau = J^T F` (:mod:`.duality`). The orange force ellipse :math:`\{F : \lVert J^T
F\rVert \le 1\}` is drawn over the blue velocity ellipse: each long where the other is
short. Stretched, a force along the arm needs no torque at all.
"""

from __future__ import annotations

import math

import numpy as np

from jacobian_tutor.lessons.analysis import ellipse_points
from jacobian_tutor.lessons.exercises.predict import vector_text
from jacobian_tutor.lessons.framework import (
    Arrow,
    Button,
    Lesson,
    Message,
    Polyline,
    Question,
    Readout,
    Slider,
    Toggle,
    already_shown,
    fmt,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.colors import GREEN, ORANGE, RED
from jacobian_tutor.lessons.topics.statics.duality import (
    force_ellipse_axes,
    joint_torques,
    zero_torque_direction,
)
from jacobian_tutor.lessons.topics.statics.predictions import (
    ZERO_CHOICE,
    check_torques,
    distinct_torques,
)
from jacobian_tutor.lessons.types import Array

FORCE_DRAW = 0.03  # m drawn per N (the force arrow)
ELLIPSE_DRAW = 0.4  # m drawn per N of the force ellipse (forces from unit torques)
ELLIPSE_CAP = 4.0  # N: a singular direction's axis is drawn this long


class Statics(Lesson):
    """τ = Jᵀ F at the current posture; the force ellipse; the zero-torque direction."""

    id = "statics"
    title = "Statics: τ = Jᵀ F"
    goal = "Find the joint torques that hold a force at the hand, and the force that needs none."
    robots = ("planar2",)
    prerequisites = ("manipulability",)
    hand = True  # drag the hand to pose the arm: J, τ and the ellipses follow
    text = r"""
To hold a load the hand pushes with a force **F** (red arrow: its direction and size are
sliders; straight up holds a weight). By virtual work, τᵀθ̇ = Fᵀv for every θ̇ with
v = Jθ̇, so the torques are **τ = Jᵀ F**: the same Jacobian, transposed. Each τᵢ is column
i of J (the hand's velocity from joint i alone) dotted with F; for F straight up, τᵢ is
the force times the horizontal distance from joint i to the hand.

The **force ellipse** (orange) holds the forces that torques of size ‖τ‖ ≤ 1 N·m can
make: semi-axes uᵢ/σᵢ, the velocity ellipse's (blue, σᵢuᵢ) turned inside out. Fold or
stretch the arm: where the hand moves fast it pushes weakly, and the other way round.

**Predict, then verify.** From J and F in the panel, predict τ (two numbers, N·m) before
the tutor shows it. Then **stretch the arm**: which force direction needs no torque?
"""

    f_angle = Slider("F direction", -180, 180, 1, 90.0, "deg", group="F")
    f_size = Slider("‖F‖", 0, 20, 0.5, 10.0, "N", group="F")
    stretch = Button(
        "stretch the arm (singular)", group="F", then=lambda self: self.set_joints([self.q[0], 0])
    )
    ellipse = Toggle("force ellipse", True, group="F")
    tau = Question(
        "predict τ = (τ1, τ2)", "Check τ", "predicted τ = Jᵀ F", placeholder="in N·m",
        key=lambda self: self.settings(), shown=already_shown("τ", "posture", "F"),
        judge=lambda self: check_torques(self.tau.answer, self.jacobian(), self.force()),
        unit="N·m", expected=lambda self: self.torques(), hides=("tau",),
        answer=lambda self: f"τ = {vector_text(self.torques())} N·m",
        situation=lambda self: self.new_situation(),
        inputs=("J", "F"), formula=lambda self, J, F: J.reshape(2, 2).T @ F,
    )  # fmt: skip
    zero = Question(
        "stretched: which F needs no torque?", "Check the direction",
        "predicted the force that needs no torque", choice=ZERO_CHOICE,
        situation=lambda self: self.set_joints([self.zero.rng().uniform(-math.pi, math.pi), 0]),
    )  # fmt: skip

    # -- the math -------------------------------------------------------------------------
    def force(self) -> Array:
        """F (2,) in N, world axes."""
        a = math.radians(self.f_angle)
        return self.f_size * np.array([math.cos(a), math.sin(a)])

    def jacobian(self) -> Array:
        """J (2, 2): the hand's (vx, vy) rows."""
        return self.robot.task_jacobian(self.q)

    def torques(self) -> Array:
        """τ = Jᵀ F (2,) in N·m."""
        return joint_torques(self.jacobian(), self.force())

    def new_situation(self) -> None:
        """A new round of τ: another posture and force, from the round's numbers, drawn
        again while a usual mistake gives τ within the tolerance (:func:`distinct_torques`)."""
        rng = self.tau.rng()
        for _ in range(100):
            self.set_joints(rng.uniform([-math.pi, -2.6], [math.pi, 2.6]))
            self.f_angle = float(rng.integers(-180, 181))
            self.f_size = float(rng.integers(4, 41)) / 2
            if distinct_torques(self.jacobian(), self.force()):
                return

    def settings(self) -> tuple[float, ...]:
        """What τ depends on."""
        return (*self.q.tolist(), self.f_angle, self.f_size)

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """F at the hand, the force ellipse, (singular) the zero-torque direction, and the
        note to predict it first."""
        tip = self.robot.task_point(self.q)
        J = self.jacobian()
        out: list[Drawn] = [
            Arrow("force", tip, FORCE_DRAW * np.array([*self.force(), 0.0]), RED, "F")
        ]
        if self.ellipse:
            axes = ELLIPSE_DRAW * force_ellipse_axes(J, ELLIPSE_CAP)
            out.append(Polyline("force_ellipse", ellipse_points(axes, tip), ORANGE, 3.0))
        u = zero_torque_direction(J)
        if u is not None and self.passed.get("predict_zero"):
            out.append(Arrow("zero_torque", tip, 0.5 * np.array([*u, 0.0]), GREEN, "τ = 0"))
        if self.current_analysis().rank < 2:
            text = (
                "Stretched (singular): σmin = 0, so one axis of the force ellipse is "
                "infinite. Which direction of F needs no torque?"
            )
            out.append(Message("info", text))
        return tuple(out)

    def readouts(self) -> tuple[Read, ...]:
        """J and F (to predict from); once predicted, τ and the power balance."""
        J, F = self.jacobian(), self.force()
        cols = tuple(f"θ{j + 1}" for j in range(J.shape[1]))
        out: list[Read] = [
            Readout.matrix("J", "J", J, ".3f", rows=("vx", "vy"), cols=cols),
            Readout("F", "F", self.f_size, f"{vector_text(F)} N"),
        ]
        tau = self.torques()  # hidden until predicted (Question(hides=("tau",)))
        out.append(Readout("tau", "τ = Jᵀ F", float(np.linalg.norm(tau)),
                           f"{vector_text(tau)} N·m"))  # fmt: skip
        a = self.current_analysis()
        inv = ", ".join(fmt(1 / s) if s > a.tol else "∞" for s in a.singular_values)
        # The semi-axes of {F : ‖JᵀF‖ ≤ 1 N·m}: newtons of hand force per N·m of torque
        # (short words: the panel column is narrow).
        out.append(Readout("force_axes", "1/σᵢ: force axes", float(a.rank), f"{inv} N per N·m"))
        return tuple(out)


LESSON = Statics
