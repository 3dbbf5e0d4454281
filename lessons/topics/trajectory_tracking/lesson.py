r"""Lesson ``trajectory-tracking``: the hand follows a moving pose T_d(t) around a circle.

Seed 001 §8: with a moving desired pose, the commanded twist is the desired one plus a
correction, :math:`\nu = \nu_d + K_p e`, and :math:`K_p` is a gain *matrix*. Two arms start on
the trajectory: one with feedforward + feedback, a ghost with feedback alone; the plots show
their tracking errors over one lap, position and orientation separately (their gains are
separate sliders: :math:`K_p = \mathrm{diag}(k_p, k_p, k_\varphi)`). :mod:`.tracking` holds the
math.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from jacobian_tutor.lessons.framework.colors import GREEN, GREY, RED
from jacobian_tutor.lessons.framework.controls import Control, Slider, TargetSpec
from jacobian_tutor.lessons.framework.legacy import (
    Judgement,
    Question,
    already_shown,
    as_transform,
    fmt,
)
from jacobian_tutor.lessons.framework.replay import ReplayLesson
from jacobian_tutor.lessons.framework.view import (
    ArmView,
    Message,
    Overlay,
    Plot,
    Points,
    Polyline,
    Readout,
    Series,
)
from jacobian_tutor.lessons.topics.trajectory_tracking.predictions import (
    FEEDFORWARD_CHOICE,
    diagnose_lag,
)
from jacobian_tutor.lessons.topics.trajectory_tracking.tracking import (
    Circle,
    pose,
    run,
    solve_start,
    steady_lag,
)
from jacobian_tutor.lessons.topics.typed_number import typed_value
from jacobian_tutor.lessons.types import Array, Setter

DT = 0.02  # s: simulation step
LAP_T = "t in the lap [s]"  # the runs' own time (the σ/μ history's "t [s]" is another clock)


class TrajectoryTracking(ReplayLesson):
    """ν = ν_d + Kp·e against ν = Kp·e on a moving circle."""

    id = "trajectory-tracking"
    title = "Tracking a moving pose"
    goal = "Follow a moving T_d(t) with feedforward + feedback, and see what feedback alone leaves."  # noqa: E501
    robots = ("planar3",)
    prerequisites = ("task-space-control",)
    panel_shows = ("sigma", "kappa", "rank", "mu")  # no ellipse: it would hide the circle
    text = r"""
The hand's pose is (x, y, φ): the tip's position and the last link's angle. The desired pose
T_d(t) goes round the grey circle once per period while φ_d swings ±30°; ν_d(t) = dT_d/dt.
Two arms start on it and run **θ̇ = J⁻¹ν** (J is 3×3 here; damped least squares with a tiny
λ):

- **feedforward + feedback** (the arm): ν = ν_d + Kp·e,
- **feedback only** (red ghost): ν = Kp·e, e = T_d − T,

with the gain *matrix* Kp = diag(k_p, k_p, k_φ): position and orientation have their own
gains. **Play** runs the lap; drag the circle's centre (the gizmo) or change r, the period
and the gains. The plots show ‖position error‖ and |orientation error| over the lap.

**Predict, then verify.** Feedback alone corrects only an error that is already there, so
the hand lags behind the moving target. How far behind, once it settles, for the radius,
period and k_p in the panel? And what does feedforward do to that lag?
"""

    def __init__(self, robot: str | None = None, clock: Callable[[], float] = time.monotonic):
        super().__init__(robot, clock)
        self.center = np.array([0.2, 1.2])
        self.radius, self.period = 0.3, 4.0
        self.kp, self.k_phi = 5.0, 5.0
        self.phi0 = float(pose(self.robot, self.q)[2])
        self.q_seed = self.q.copy()
        self.lag = Question(
            "lag", "predict the lag, feedback only", "Check the lag",
            "predicted the lag of feedback alone", placeholder="in m",
            key=lambda: (self.radius, self.period, self.kp),
            shown=already_shown("The lag", "r", "period", "k_p"),
            judge=self._check_lag,
        )  # fmt: skip
        self.ff = Question(
            "ff", "with feedforward the lag…", "Check",
            "predicted what feedforward does to it", judge=FEEDFORWARD_CHOICE,
        )  # fmt: skip
        self._key: tuple[float, ...] = ()
        self._runs: dict[bool, tuple[Array, Array, Array]] = {}
        self.show()

    # -- declarations ---------------------------------------------------------------------
    def controls(self) -> tuple[Control, ...]:
        """The circle, the gains, Play and the time, and the two predictions."""
        return (
            Slider("radius", "circle radius r", 0.05, 0.5, 0.01, self.radius, "m", group="T_d(t)"),
            Slider("period", "period (one lap)", 2.0, 8.0, 0.1, self.period, "s", group="T_d(t)"),
            Slider("kp", "k_p (position)", 0.5, 20.0, 0.1, self.kp, "1/s", group="Kp"),
            Slider("k_phi", "k_φ (orientation)", 0.5, 20.0, 0.1, self.k_phi, "1/s", group="Kp"),
            *self.replay_controls("phase", "time in the lap"),
            *super().controls(),
        )

    def setters(self) -> Mapping[str, Setter]:
        """Circle and gains restart the runs; the answers are stored for their buttons."""
        runs = ("radius", "period", "kp", "k_phi")
        return {
            **{name: self.assign(name, then=self.show) for name in runs},
            **self.replay_setters("phase"),
            **super().setters(),
        }

    def target_spec(self) -> TargetSpec:
        """The circle's centre, dragged in the plane."""
        return TargetSpec(planar=True)

    # -- inputs ---------------------------------------------------------------------------
    def set_target(self, T_world_target: Any) -> None:
        """Move the circle's centre (the gizmo): a rigid transform within 3 reaches."""
        T = as_transform("target", T_world_target, 3.0 * sum(self.robot.link_lengths))
        self.center = T[:2, 3].copy()
        self.show()

    def set_joints(self, q: Any) -> None:
        """The sliders choose the posture the start is solved from (elbow up or down)."""
        self.q_seed = self.checked_joints(q)
        self.show()

    def reset(self) -> None:
        """Home posture, the lap from its start."""
        self.t_show = 0.0
        self.set_joints(self.robot.neutral())

    # -- the runs -------------------------------------------------------------------------
    def circle(self) -> Circle:
        """T_d(t)."""
        center = (float(self.center[0]), float(self.center[1]))
        return Circle(center, self.radius, 2 * math.pi / self.period, self.phi0)

    def settings(self) -> tuple[float, ...]:
        """What the runs depend on."""
        return (*self.center.tolist(), self.radius, self.period, self.kp, self.k_phi,
                *self.q_seed.tolist())  # fmt: skip

    def runs(self) -> dict[bool, tuple[Array, Array, Array]]:
        """``{feedforward: (t, qs, errors)}`` over one lap (cached per settings)."""
        key = self.settings()
        if key != self._key:
            c = self.circle()
            q0 = solve_start(self.robot, c.pose(0.0), self.q_seed)
            gains = (self.kp, self.kp, self.k_phi)
            self._runs = {ff: run(self.robot, c, q0, gains, ff, self.period, DT)
                          for ff in (True, False)}  # fmt: skip
            self._key = key
        return self._runs

    def _index(self) -> int:
        t = self.runs()[True][0]
        return int(min(len(t) - 1, round(self.t_show / DT)))

    def duration(self) -> float:
        """One lap (s): Play loops over it."""
        return self.period

    def show(self) -> None:
        """The student's arm is the feedforward arm at the shown time."""
        self.q = self.runs()[True][1][self._index()].copy()
        self._record()

    # -- the predictions ------------------------------------------------------------------
    def _lag(self) -> float:
        return steady_lag(self.radius, 2 * math.pi / self.period, self.kp)

    def _check_lag(self) -> Judgement:
        value = typed_value(self, self.lag, "m")
        if value is None:
            return None
        errs = self.runs()[False][2]
        settled = float(np.linalg.norm(errs[-len(errs) // 4 :, :2], axis=1).mean())
        omega = 2 * math.pi / self.period
        return diagnose_lag(value, self.radius, omega, self.kp, settled)

    # -- output ---------------------------------------------------------------------------
    def arms(self) -> tuple[ArmView, ...]:
        """The feedforward arm (the student's) and the feedback-only ghost, at the shown time."""
        ghost = self.runs()[False][1][self._index()]
        return (ArmView("robot", self.q.copy()), ArmView("feedback_only", ghost.copy(), RED, 0.45))

    def target(self) -> Array:
        """The gizmo at the circle's centre."""
        T = np.eye(4)
        T[:2, 3] = self.center
        return T

    def overlays(self) -> tuple[Overlay, ...]:
        """The circle, both hand paths, and where T_d is now."""
        c = self.circle()
        ts = np.linspace(0.0, self.period, 121)
        ring = np.array([[*c.pose(t)[:2], 0.0] for t in ts])
        out: list[Overlay] = [Polyline("desired", ring, GREY, 3.0)]
        for ff, color in ((True, GREEN), (False, RED)):
            qs = self.runs()[ff][1]
            path = np.array([self.robot.task_point(q) for q in qs[::3]])
            out.append(Polyline("path_ff" if ff else "path_fb", path, color, 2.0))
        goal = c.pose(self.t_show)
        out.append(Points("goal", np.array([[goal[0], goal[1], 0.0]]), (0.1, 0.1, 0.1), 0.06))
        return tuple(out)

    def readouts(self) -> tuple[Readout, ...]:
        """Kp, the speed on the circle, the errors now, and (once predicted) the lag."""
        i = self._index()
        v = self.radius * 2 * math.pi / self.period
        out = [
            Readout(
                "kp_matrix", "Kp", self.kp, f"diag({self.kp:g}, {self.kp:g}, {self.k_phi:g}) 1/s"
            ),
            Readout("speed", "speed on the circle rω", v, f"{fmt(v)} m/s"),
        ]
        for ff, label in ((True, "feedforward + feedback"), (False, "feedback only")):
            e = self.runs()[ff][2][i]
            p, a = float(np.linalg.norm(e[:2])), math.degrees(abs(float(e[2])))
            shown = fmt(p) if p > 1e-9 else "0"
            out.append(Readout(f"err_{'ff' if ff else 'fb'}", f"error now, {label}", p,
                               f"{shown} m, {a:.2f}°"))  # fmt: skip
        if self.lag.revealed:
            lag = self._lag()
            out.append(Readout("lag", "settled lag rω/√(k_p² + ω²)", lag, f"{fmt(lag)} m"))
        return tuple(out)

    def plots(self) -> tuple[Plot, ...]:
        """Position and orientation errors over the lap, for both laws."""
        t = self.runs()[True][0]
        pos = tuple(
            Series(label, np.linalg.norm(self.runs()[ff][2][:, :2], axis=1), color)
            for ff, label, color in ((True, "ff + fb", GREEN), (False, "fb only", RED))
        )
        ang = tuple(
            Series(label, np.degrees(np.abs(self.runs()[ff][2][:, 2])), color)
            for ff, label, color in ((True, "ff + fb", GREEN), (False, "fb only", RED))
        )
        return (
            Plot("position_error", "‖position error‖ [m]", LAP_T, t, pos),
            Plot("orientation_error", "|orientation error| [°]", LAP_T, t, ang),
        )

    def current_messages(self) -> tuple[Message, ...]:
        """A warning when the start of the circle is out of reach."""
        e0 = float(np.linalg.norm(self.runs()[True][2][0]))
        if e0 > 1e-3:
            return (Message("warning", f"The circle's start is out of reach ({fmt(e0)} off): "
                            "drag the centre closer to the base."),)  # fmt: skip
        return ()


LESSON = TrajectoryTracking
