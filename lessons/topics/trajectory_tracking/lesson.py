r"""Lesson ``trajectory-tracking``: the hand follows a moving pose T_d(t) around a circle.

Seed 001 §8: with a moving desired pose, the commanded twist is the desired one plus a
correction, :math:`\nu = \nu_d + K_p e`, and :math:`K_p` is a gain *matrix*. Two arms start on
the trajectory: one with feedforward + feedback, a ghost with feedback alone; the plots show
their tracking errors over the run (one lap, or more until feedback alone has settled),
position and orientation separately (their gains are separate sliders:
:math:`K_p = \mathrm{diag}(k_p, k_p, k_\varphi)`). :mod:`.tracking` holds the math.
"""

from __future__ import annotations

import math

import numpy as np

from jacobian_tutor.lessons.exercises import Verdict
from jacobian_tutor.lessons.framework import (
    ArmView,
    Lesson,
    Message,
    Plot,
    Points,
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
from jacobian_tutor.lessons.framework.controls import TargetSpec
from jacobian_tutor.lessons.framework.declare import Replay
from jacobian_tutor.lessons.topics.trajectory_tracking.predictions import (
    FEEDFORWARD_CHOICE,
    judge_lag,
)
from jacobian_tutor.lessons.topics.trajectory_tracking.tracking import (
    Circle,
    pose,
    run,
    solve_start,
    steady_lag,
)
from jacobian_tutor.lessons.types import Array

DT = 0.02  # s: simulation step
LAP_T = "t in the run [s]"  # the runs' own time (the σ/μ history's "t [s]" is another clock)
SETTLE = math.log(100.0)  # k_p·t: feedback alone's start-up transient down to 1 % of the lag


def _show(lesson: TrajectoryTracking) -> None:
    lesson.show()


class TrajectoryTracking(Lesson):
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
gains. **Play** runs it; drag the circle's centre (the gizmo) or change r, the period
and the gains. The plots show ‖position error‖ and |orientation error| over the run: one lap,
or as many as feedback alone needs to settle (its start-up error fades as e^(−k_p t)).

**Predict, then verify.** Feedback alone corrects only an error that is already there, so
the hand lags behind the moving target. How far behind, once it settles, for the radius,
period and k_p in the panel? And what does feedforward do to that lag?
"""

    radius = Slider("circle radius r", 0.05, 0.5, 0.01, 0.3, "m", group="T_d(t)", then=_show)
    period = Slider("period (one lap)", 2.0, 8.0, 0.1, 4.0, "s", group="T_d(t)", then=_show)
    kp = Slider("k_p (position)", 0.5, 20.0, 0.1, 5.0, "1/s", group="Kp", then=_show)
    k_phi = Slider("k_φ (orientation)", 0.5, 20.0, 0.1, 5.0, "1/s", group="Kp", then=_show)
    lap = Replay("time in the run", name="phase", duration=lambda self: self.duration(), then=_show)
    lag = Question(
        "predict the lag, feedback only", "Check the lag", "predicted the lag of feedback alone",
        placeholder="in m", key=lambda self: (self.radius, self.period, self.kp),
        shown=already_shown("The lag", "r", "period", "k_p"), judge=lambda self: self.judge_lag(),
        unit="m", expected=lambda self: self._lag(),
        answer=lambda self: f"lag = rω/√(k_p² + ω²) = {fmt(self._lag())} m",
        # the feedback-only error now and its curve settle at the lag
        hides=("lag", "err_fb", "position_error"),
        situation=lambda self: self.new_gain(),
    )  # fmt: skip
    ff = Question(
        "with feedforward the lag…", "Check", "predicted what feedforward does to it",
        choice=FEEDFORWARD_CHOICE,
        # the errors now and their curves show what feedforward does
        hides=("err_ff", "err_fb", "position_error", "orientation_error"),
    )  # fmt: skip

    def setup(self) -> None:
        self.center = np.array([0.2, 1.2])
        self.phi0 = float(pose(self.robot, self.q)[2])
        self.q_seed = self.q.copy()
        self._key: tuple[float, ...] = ()
        self._runs: dict[bool, tuple[Array, Array, Array]] = {}
        self.show()

    def target_spec(self) -> TargetSpec:
        """The circle's centre, dragged in the plane."""
        return TargetSpec(planar=True)

    # -- inputs ---------------------------------------------------------------------------
    def goal_moved(self, T_world_target: Array) -> None:
        """Move the circle's centre (the gizmo)."""
        self.center = T_world_target[:2, 3].copy()
        self.show()

    def posed(self) -> None:
        """The sliders choose the posture the start is solved from (elbow up or down): the
        arm shows the run from there."""
        self.q_seed = self.q.copy()
        self.show()

    def home(self) -> None:
        """Home posture, the run from its start."""
        self.lap.t = 0.0
        self.set_joints(self.robot.neutral())

    def animating(self) -> bool:
        """While Play is on."""
        return bool(self.lap.playing)

    def step(self, dt: float) -> bool:
        """Play: the shown time advances, looping over the run."""
        return self.lap.advance(dt)

    # -- the runs -------------------------------------------------------------------------
    def circle(self) -> Circle:
        """T_d(t)."""
        center = (float(self.center[0]), float(self.center[1]))
        return Circle(center, self.radius, 2 * math.pi / self.period, self.phi0)

    def settings(self) -> tuple[float, ...]:
        """What the runs depend on."""
        return (*self.center.tolist(), self.radius, self.period, self.kp, self.k_phi,
                *self.q_seed.tolist())  # fmt: skip

    def laps(self) -> int:
        """Laps run: enough for feedback alone's start-up transient (e^(−k_p t)) to fall
        below 1 % of the lag before the last quarter lap, where the settled lag is read."""
        return max(1, math.ceil((SETTLE / self.kp + self.period / 4) / self.period - 1e-9))

    def duration(self) -> float:
        """The runs' length (s): :meth:`laps` periods."""
        return self.laps() * self.period

    def runs(self) -> dict[bool, tuple[Array, Array, Array]]:
        """``{feedforward: (t, qs, errors)}`` over :meth:`duration` (cached per settings)."""
        key = self.settings()
        if key != self._key:
            c = self.circle()
            q0 = solve_start(self.robot, c.pose(0.0), self.q_seed)
            gains = (self.kp, self.kp, self.k_phi)
            self._runs = {ff: run(self.robot, c, q0, gains, ff, self.duration(), DT)
                          for ff in (True, False)}  # fmt: skip
            self._key = key
        return self._runs

    def _index(self) -> int:
        t = self.runs()[True][0]
        return int(min(len(t) - 1, round(self.lap.t / DT)))

    def show(self) -> None:
        """The student's arm is the feedforward arm at the shown time."""
        self.q = self.runs()[True][1][self._index()].copy()

    # -- the predictions ------------------------------------------------------------------
    def _lag(self) -> float:
        return steady_lag(self.radius, 2 * math.pi / self.period, self.kp)

    def new_gain(self) -> None:
        """A new round of the lag prediction: another k_p (2–10 1/s, in steps of 0.5)."""
        rng, old = self.lag.rng(), self.kp
        while self.kp == old:
            self.kp = float(rng.integers(4, 21)) / 2
        self.show()

    def settled_lag(self) -> float:
        """Feedback alone's position error averaged over the run's last quarter lap (the red
        curve there: settled, see :meth:`laps`)."""
        t, _, errs = self.runs()[False]
        last = errs[t >= t[-1] - self.period / 4 - 1e-9, :2]
        return float(np.linalg.norm(last, axis=1).mean())

    def judge_lag(self) -> Verdict:
        settled = self.settled_lag()
        omega = 2 * math.pi / self.period
        return judge_lag(self.lag.answer, self.radius, omega, self.kp, settled, DT)

    # -- output ---------------------------------------------------------------------------

    def target(self) -> Array:
        """The gizmo at the circle's centre."""
        T = np.eye(4)
        T[:2, 3] = self.center
        return T

    def draw(self) -> tuple[Drawn, ...]:
        """The feedforward arm (the student's) and the feedback-only ghost at the shown time;
        the circle, both hand paths, and where T_d is now; a warning when the start of the
        circle is out of reach."""
        ghost = self.runs()[False][1][self._index()]
        arms = (ArmView("robot", self.q.copy()), ArmView("feedback_only", ghost.copy(), RED, 0.45))
        c = self.circle()
        ts = np.linspace(0.0, self.period, 121)
        ring = np.array([[*c.pose(t)[:2], 0.0] for t in ts])
        out: list[Drawn] = [*arms, Polyline("desired", ring, GREY, 3.0)]
        for ff, color in ((True, GREEN), (False, RED)):
            qs = self.runs()[ff][1]
            path = np.array([self.robot.task_point(q) for q in qs[::3]])
            out.append(Polyline("path_ff" if ff else "path_fb", path, color, 2.0))
        goal = c.pose(self.lap.t)
        out.append(Points("goal", np.array([[goal[0], goal[1], 0.0]]), (0.1, 0.1, 0.1), 0.06))
        e0 = float(np.linalg.norm(self.runs()[True][2][0]))
        if e0 > 1e-3:
            text = (
                f"The circle's start is out of reach ({fmt(e0)} off): drag the centre closer "
                "to the base."
            )
            out.append(Message("warning", text))
        return tuple(out)

    def readouts(self) -> tuple[Read, ...]:
        """Kp, the speed on the circle, the errors now, (once predicted) the lag, and the
        position and orientation errors over the run for both laws."""
        i = self._index()
        v = self.radius * 2 * math.pi / self.period
        out: list[Read] = [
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
        return (*out, *self.error_plots())

    def error_plots(self) -> tuple[Plot, ...]:
        """Position and orientation errors over the run, for both laws."""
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


LESSON = TrajectoryTracking
