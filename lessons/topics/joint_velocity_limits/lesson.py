r"""Lesson ``joint-velocity-limits``: scale the whole θ̇, clip each joint, or solve the QP.

Every actuator has its own speed limit. From the same posture and the same commanded tip
velocity ν, three arms run open loop for :data:`DURATION` s (:mod:`.limits`): *scale*
keeps the hand on the commanded line and slows down, *clip* sends it off course, and the
constrained least-squares problem (MIT 6.4210's differential IK, solved by DAQP) uses the
third joint's redundancy to follow ν exactly within the limits.
"""

from __future__ import annotations

import math

import numpy as np

from jacobian_tutor.lessons.control import pinv_rates
from jacobian_tutor.lessons.exercises.units import FRACTION
from jacobian_tutor.lessons.framework import (
    RUN_T,
    ArmView,
    Lesson,
    Message,
    Plot,
    Polyline,
    Question,
    Readout,
    Series,
    Slider,
    already_shown,
    fmt,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.colors import GREEN, GREY, RED
from jacobian_tutor.lessons.topics.joint_velocity_limits.limits import (
    METHODS,
    off_course,
    run,
    scale_factor,
)
from jacobian_tutor.lessons.topics.joint_velocity_limits.predictions import (
    course_choice,
    judge_scale,
)
from jacobian_tutor.lessons.types import Array

DURATION, DT = 1.5, 0.02  # s: each run, and its step
COLORS = {"scale": (0.2, 0.45, 0.85), "clip": RED, "qp": GREEN}
LABELS = {"scale": "scale θ̇", "clip": "clip each joint", "qp": "QP (DAQP)"}
#: What shows the three runs (which hand leaves the line): ghosts, paths, ends and plots.
RUNS_SHOWN = tuple(f"{kind}_{m}" for kind in ("ghost", "path", "end") for m in METHODS) + (
    "off_course",
    "progress",
)


class JointVelocityLimits(Lesson):
    """The same ν under per-joint speed limits: scale, clip, or constrained least squares."""

    id = "joint-velocity-limits"
    title = "Joint-velocity limits"
    goal = "Respect each joint's speed limit: scale θ̇, clip each joint, or solve the QP."
    robots = ("planar3",)
    prerequisites = ("velocity-control", "minimum-norm")
    panel_shows = ("sigma", "kappa", "rank", "mu")  # no ellipse: it would hide the paths
    hand = True  # drag the hand to pose the arm: the three runs start from there
    text = rf"""
The tip is commanded ν (angle and speed); J⁺ν asks joint 1 for more than its limit. From
the arm's posture three ghosts run for {DURATION:g} s, each respecting the limits its own
way, along the grey commanded line:

- **scale** (blue): θ̇ = s·J⁺ν, s = min over the joints of limit/|θ̇ᵢ| (≤ 1): every joint is
  slowed by the same factor.
- **clip** (red): each joint clipped on its own to its limit.
- **QP** (green): min ‖Jθ̇ − ν‖² (+10⁻⁶‖θ̇‖²) subject to |θ̇ᵢ| ≤ limitᵢ, solved by DAQP.
  The arm has one joint more than the task.

**Predict, then verify.** Before the tutor shows it: the factor s that *scale* applies
(from J⁺ν and the limits in the panel), and which method leaves the commanded line. The
three runs (ghosts, paths, their ends and plots) are shown once you commit the second
answer; the blue run's progress once you commit s.
"""

    angle = Slider("ν direction", -180, 180, 1, -45.0, "deg", group="ν")
    speed = Slider("‖ν‖", 0.05, 0.6, 0.01, 0.42, "m/s", group="ν")
    limit1 = Slider("joint 1 limit", 0.05, 1.5, 0.01, 0.2, "rad/s", group="limits")
    limit2 = Slider("joint 2 limit", 0.05, 1.5, 0.01, 0.8, "rad/s", group="limits")
    limit3 = Slider("joint 3 limit", 0.05, 1.5, 0.01, 0.8, "rad/s", group="limits")
    scale = Question(
        "predict s (scale)", "Check s", "predicted the factor s of scaling",
        placeholder="e.g. 0.5", key=lambda self: self.settings(),
        shown=already_shown("s", "posture", "ν", "the limits"),
        judge=lambda self: judge_scale(
            self.scale.answer, self.pinv_nu(), self.limits(), self.scale_progress()
        ),
        unit=FRACTION, expected=lambda self: scale_factor(self.pinv_nu(), self.limits()),
        answer=lambda self: f"s = {scale_factor(self.pinv_nu(), self.limits()):.3f}",
        hides=("end_scale", "progress"),  # the blue run's progress is s·‖ν‖t
        inputs=("pinv",), formula=lambda self, qdot: scale_factor(qdot, self.limits()),
    )  # fmt: skip
    course = Question(
        "which leaves the line?", "Check the method",
        "predicted which method leaves the commanded line",
        choice=lambda self: course_choice(self.off_line()),
        hides=RUNS_SHOWN,  # the runs show which hand leaves the line
    )  # fmt: skip

    def setup(self) -> None:
        self._runs_key: tuple[float, ...] = ()
        self._runs: dict[str, tuple[Array, Array, Array]] = {}

    # -- the math -------------------------------------------------------------------------
    def nu(self) -> Array:
        """ν (2,) in world axes."""
        a = math.radians(self.angle)
        return self.speed * np.array([math.cos(a), math.sin(a)])

    def pinv_nu(self) -> Array:
        """J⁺ν (3,), rad/s."""
        return pinv_rates(self.robot.task_jacobian(self.q), self.nu())

    def limits(self) -> Array:
        """The per-joint limits (3,), rad/s."""
        return np.array([self.limit1, self.limit2, self.limit3])

    def settings(self) -> tuple[float, ...]:
        """What s depends on: the posture, ν and the limits."""
        return (*self.q.tolist(), self.angle, self.speed, *self.limits().tolist())

    def runs(self) -> dict[str, tuple[Array, Array, Array]]:
        """``{method: (t, tips, q_end)}`` of the three runs from the current settings (cached)."""
        key = self.settings()
        if key != self._runs_key:
            self._runs = {
                m: run(self.robot, self.q, self.nu(), self.limits(), m, DURATION, DT)
                for m in METHODS
            }
            self._runs_key = key
        return self._runs

    def off_line(self) -> dict[str, float]:
        """``{method: largest distance (m) of its run from the commanded line}``."""
        p0, nu = self.robot.task_point(self.q)[:2], self.nu()
        return {m: float(off_course(tips, p0, nu).max()) for m, (_, tips, _) in self.runs().items()}

    def scale_progress(self) -> float:
        """The blue run's progress along ν over the commanded ‖ν‖·t at its end."""
        p0, nu = self.robot.task_point(self.q)[:2], self.nu()
        tips = self.runs()["scale"][1]
        return float((tips[-1] - p0) @ nu / np.linalg.norm(nu)) / (self.speed * DURATION)

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """Where each run ends (ghosts), the commanded line and the three tip paths; a note
        when J⁺ν fits within the limits (then the three agree)."""
        ends = [
            ArmView(f"ghost_{m}", q.copy(), COLORS[m], 0.45) for m, (_, _, q) in self.runs().items()
        ]
        p0 = self.robot.task_point(self.q)
        line = np.array([p0, p0 + DURATION * np.array([*self.nu(), 0.0])])
        out: list[Drawn] = [ArmView("robot", self.q.copy()), *ends]
        out.append(Polyline("commanded", line, GREY, 3.0))
        for m, (_, tips, _) in self.runs().items():
            pts = np.column_stack([tips, np.zeros(len(tips))])
            out.append(Polyline(f"path_{m}", pts, COLORS[m], 3.0))
        if np.all(np.abs(self.pinv_nu()) <= self.limits()):
            text = (
                "J⁺ν is within every limit here: the three methods agree. Lower a limit below "
                "|θ̇ᵢ| to see them part."
            )
            out.append(Message("info", text))
        return tuple(out)

    def readouts(self) -> tuple[Read, ...]:
        """J⁺ν against the limits; s once predicted; each run's end; distance from the
        commanded line and progress along it, against time."""
        J = self.robot.task_jacobian(self.q)
        qdot = pinv_rates(J, self.nu())
        over = [i + 1 for i in range(3) if abs(qdot[i]) > self.limits()[i]]
        out: list[Read] = [
            Readout("pinv", "J⁺ν", float(np.abs(qdot).max()),
                    ", ".join(fmt(x) for x in qdot) + " rad/s"),
            Readout("over", "joints over their limit", float(len(over)),
                    ", ".join(map(str, over)) or "none"),
        ]  # fmt: skip
        if self.scale.revealed:
            s = scale_factor(qdot, self.limits())
            out.append(Readout("scale", "s (scale)", s, f"{s:.3f}"))
        p0, nu = self.robot.task_point(self.q)[:2], self.nu()
        for m, (_, tips, _) in self.runs().items():
            progress = float((tips[-1] - p0) @ nu / np.linalg.norm(nu))
            off = float(off_course(tips, p0, nu).max())
            text = f"{fmt(progress)} m along ν, {fmt(off)} m off the line"
            out.append(Readout(f"end_{m}", LABELS[m], progress, text))
        return (*out, *self.run_plots())

    def run_plots(self) -> tuple[Plot, ...]:
        """Distance from the commanded line and progress along it, against time."""
        runs = self.runs()
        t = runs["scale"][0]
        p0, nu = self.robot.task_point(self.q)[:2], self.nu()
        u = nu / np.linalg.norm(nu)
        off = tuple(
            Series(LABELS[m], off_course(tips, p0, nu), COLORS[m])
            for m, (_, tips, _) in runs.items()
        )
        along = tuple(
            Series(LABELS[m], (tips - p0) @ u, COLORS[m]) for m, (_, tips, _) in runs.items()
        )
        commanded = Series("commanded ‖ν‖t", self.speed * t, GREY)
        return (
            Plot("off_course", "distance from the commanded line [m]", RUN_T, t, off),
            Plot("progress", "progress along ν [m]", RUN_T, t, (*along, commanded)),
        )


LESSON = JointVelocityLimits
