r"""Lesson ``singularity-aware-path``: plan a path past a singularity within speed limits.

Seed 000: "at a singularity, certain end-effector velocities are unachievable no matter how
fast the joints move … Real actuators have finite speed limits … Motion planning must
therefore avoid singularities or approach them carefully." The hand of a 2-link arm with
equal links follows a straight line that passes the base at distance d (where the arm is
nearly folded, det J → 0). Run at constant speed with each joint clipped at its limit, it
falls behind and off the line; the time-scaled plan slows the hand where the path needs
fast joints and stays on the line (:mod:`.path`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from jacobian_tutor.lessons.framework.colors import GREEN, GREY, ORANGE, RED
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
    RUN_T,
    ArmView,
    Message,
    Overlay,
    Plot,
    Points,
    Polyline,
    Readout,
    Series,
)
from jacobian_tutor.lessons.robots import planar_arm
from jacobian_tutor.lessons.topics.singularity_aware_path.path import (
    DT,
    X_HALF,
    Path,
    Run,
    allowed_speed,
    clipped_run,
    off_path,
    planned_run,
    time_scaled,
)
from jacobian_tutor.lessons.topics.singularity_aware_path.predictions import (
    diagnose_peak,
    diagnose_speed,
)
from jacobian_tutor.lessons.topics.typed_number import typed_value
from jacobian_tutor.lessons.types import Array, Setter

LENGTHS = (1.0, 1.0)  # m: equal links, so the folded arm reaches the base itself
XS = np.linspace(-X_HALF, X_HALF, 481)  # the path's samples for the plots
D_MIN, D_MAX = 0.05, 0.8  # m: how close to the base the path may pass
DRAG_HINT = (
    "Drag the hand: along the path it moves the time, across it it sets d (how close to "
    "the base the path passes)."
)


class SingularityAwarePath(ReplayLesson):
    """A straight path past the base: constant speed and clipped joints, or a time-scaled plan."""

    id = "singularity-aware-path"
    title = "Planning near a singularity"
    goal = "Take the hand past a singularity within the joints' speed limits: slow down there."
    robots = ("planar2",)
    prerequisites = ("singularity-lock", "joint-velocity-limits")
    panel_shows = ("sigma", "kappa", "rank", "mu")  # no ellipse: it would hide the paths
    text = rf"""
The hand must follow the grey straight line from x = −{X_HALF:g} m to +{X_HALF:g} m,
passing the base at distance **d**, at speed **v**; each joint can turn at most **ω_max**.
The links are equal (1 m each), so near the base the arm is almost folded: det J → 0, and
the hand's motion there points along the links — the direction a folded arm cannot make.

Two arms run it (Play, or move the time; it opens as the planned hand passes the base):
- **constant speed, joints clipped** (red ghost): resolved-rate control θ̇ = J⁺(v + Kp·e),
  each joint clipped at ω_max. Near the base the joints run out of speed: the hand falls
  behind the black dot (where it should be) and off the line.
- **time-scaled plan** (your arm, green path): the same line, the hand slowed to
  min(v, v_max(x)), v_max(x) the fastest speed at which every |θ̇ᵢ| ≤ ω_max. It stays on the
  line and arrives a little later.

**Predict, then verify.** Where the path passes the base, which joint rate does the
constant speed v need? Then: how fast may the hand go there within ω_max? Move d toward 0:
the needed rate grows without bound — "no matter how fast the joints move".
"""

    def __init__(self, robot: str | None = None, clock: Callable[[], float] = time.monotonic):
        super().__init__(robot, clock)
        self.robot = planar_arm(LENGTHS, "planar2")
        self.d, self.speed, self.limit = 0.15, 0.4, 1.5
        self.elbow = 1.0
        self.peak_rate = Question(
            "peak", "at the base (x = 0): |θ̇1| needed at speed v", "Check the rate",
            "predicted the joint rate the path needs at the base", placeholder="in rad/s",
            key=lambda: (self.d, self.speed),
            shown=already_shown("The needed rate", "d", "v"),
            judge=self._check_peak,
        )  # fmt: skip
        self.safe_speed = Question(
            "speed", "at the base: fastest v within ω_max", "Check the speed",
            "predicted how slow the hand must go there", placeholder="in m/s",
            key=lambda: (self.d, self.limit),
            shown=already_shown("The allowed speed", "d", "ω_max"),
            judge=self._check_speed,
        )  # fmt: skip
        self._key: tuple[float, ...] = ()
        self._runs: tuple[Run, Run] | None = None
        self.t_show = self.base_time()
        self.show()

    # -- declarations ---------------------------------------------------------------------
    def controls(self) -> tuple[Control, ...]:
        """The path, the limit, Play and the time, and the two predictions."""
        return (
            Slider("d", "path passes the base at d", D_MIN, D_MAX, 0.01, self.d, "m", group="path"),
            Slider("speed", "hand speed v", 0.1, 1.0, 0.01, self.speed, "m/s", group="path"),
            Slider(
                "limit", "joint speed limit ω_max", 0.5, 5.0, 0.1, self.limit, "rad/s", group="path"
            ),  # fmt: skip
            *self.replay_controls("time", "time"),
            *super().controls(),
        )

    def setters(self) -> Mapping[str, Setter]:
        """The path and limit restart the runs; the answers are stored for their buttons."""
        return {
            **{name: self.assign(name, then=self.show) for name in ("d", "speed", "limit")},
            **self.replay_setters("time"),
            **super().setters(),
        }

    def target_spec(self) -> TargetSpec:
        """The planned hand, dragged in the plane: along the path (the time) and across it
        (d)."""
        return TargetSpec(planar=True, rotations=False, hint=DRAG_HINT)

    def target(self) -> Array:
        """The gizmo on the planned hand at the shown time: (x(t), d)."""
        plan = self.runs()[1]
        T = np.eye(4)
        T[:2, 3] = plan.tips[self._index(plan)]
        return T

    # -- inputs ---------------------------------------------------------------------------
    def set_target(self, T_world_target: Any) -> None:
        """Drag the hand: across the path its y sets d (within the d slider's range and
        step); along it, the shown time becomes the moment the plan's hand is nearest the
        gizmo's x. Dragging pauses Play."""
        T = as_transform("target", T_world_target, 3.0 * sum(self.robot.link_lengths))
        self.d = round(float(np.clip(T[1, 3], D_MIN, D_MAX)), 2)
        plan = self.runs()[1]
        self.t_show = float(np.argmin(np.abs(plan.tips[:, 0] - T[0, 3]))) * DT
        self.playing = False
        self.show()

    def set_joints(self, q: Any) -> None:
        """The joint sliders pick the elbow branch (the sign of θ2) the path is run on."""
        q = self.checked_joints(q)
        self.elbow = 1.0 if q[1] >= 0 else -1.0
        self.show()

    def reset(self) -> None:
        """Elbow branch +, shown as the planned hand passes the base."""
        self.elbow = 1.0
        self.t_show = self.base_time()
        self.show()

    # -- the runs -------------------------------------------------------------------------
    def path(self) -> Path:
        """The straight path y = d on the chosen elbow branch."""
        l1, l2 = self.robot.link_lengths[0], self.robot.link_lengths[1]
        return Path(self.d, l1, l2, self.elbow)

    def runs(self) -> tuple[Run, Run]:
        """(constant speed with clipped joints, the time-scaled plan), cached per settings."""
        key = (self.d, self.speed, self.limit, self.elbow)
        if self._runs is None or key != self._key:
            path = self.path()
            self._runs = (
                clipped_run(path, self.speed, self.limit),
                planned_run(path, self.speed, self.limit),
            )
            self._key = key
        return self._runs

    def duration(self) -> float:
        """The longer run's length (s)."""
        return float(max(r.t[-1] for r in self.runs()))

    def base_time(self) -> float:
        """When the planned hand passes the base (x = 0): the moment the lesson opens on."""
        plan = self.runs()[1]
        return float(np.argmin(np.abs(plan.tips[:, 0]))) * DT

    def _index(self, run: Run) -> int:
        return int(min(round(self.t_show / DT), len(run.t) - 1))

    def show(self) -> None:
        """The student's arm: the plan at the shown time."""
        plan = self.runs()[1]
        self.q = plan.q[self._index(plan)].copy()
        self._record()

    # -- the predictions ------------------------------------------------------------------
    def _check_peak(self) -> Judgement:
        value = typed_value(self, self.peak_rate, "rad/s")
        if value is None:
            return None
        l1, l2 = self.robot.link_lengths[0], self.robot.link_lengths[1]
        return diagnose_peak(value, self.speed, self.d, l1, l2)

    def _check_speed(self) -> Judgement:
        value = typed_value(self, self.safe_speed, "m/s")
        if value is None:
            return None
        return diagnose_speed(value, self.speed, self.d, self.limit)

    # -- output ---------------------------------------------------------------------------
    def arms(self) -> tuple[ArmView, ...]:
        """The plan (the student's arm) and the clipped constant-speed ghost, at the time."""
        clipped = self.runs()[0]
        ghost = clipped.q[self._index(clipped)].copy()
        return (ArmView("robot", self.q.copy()), ArmView("constant_speed", ghost, RED, 0.45))

    def overlays(self) -> tuple[Overlay, ...]:
        """The path, both hand paths, and where the constant-speed schedule wants the hand."""
        clipped, plan = self.runs()
        line = np.array([[-X_HALF, self.d, 0.0], [X_HALF, self.d, 0.0]])
        goal = clipped.goal[self._index(clipped)]
        return (
            Polyline("path", line, GREY, 4.0),
            Polyline("path_clipped", _flat(clipped.tips[::4]), RED, 2.0),
            Polyline("path_plan", _flat(plan.tips[::4]), GREEN, 2.0),
            Points("schedule", np.array([[goal[0], goal[1], 0.0]]), (0.1, 0.1, 0.1), 0.04),
        )

    def readouts(self) -> tuple[Readout, ...]:
        """The path and the clipped run's errors; the rates and the plan once predicted."""
        clipped, plan = self.runs()
        schedule = 2 * X_HALF / self.speed
        off = float(off_path(clipped.tips, self.d).max())
        behind = float(np.linalg.norm(clipped.tips - clipped.goal, axis=1).max())
        out = [
            Readout("path", "path", self.d,
                    f"y = {fmt(self.d)} m, x from −{X_HALF:g} to {X_HALF:g} m at {fmt(self.speed)} "
                    f"m/s: {schedule:.2f} s"),
            Readout("clipped", "constant speed, clipped", behind,
                    f"up to {fmt(behind)} m from where it should be, {fmt(off)} m off the line"),
        ]  # fmt: skip
        rates = self.path().rates_per_speed(XS) * self.speed  # (n, 2) at constant speed
        if self.peak_rate.revealed:
            i = int(np.argmax(np.abs(rates[:, 0])))
            peak = float(abs(rates[i, 0]))
            text = f"{fmt(peak)} rad/s at x = {XS[i]:+.3f} m (limit {fmt(self.limit)})"
            out.append(Readout("peak", "needed |θ̇1|, peak", peak, text))
        if self.safe_speed.revealed:
            speed, t_of_x = time_scaled(self.path(), XS, self.speed, self.limit)
            j = int(np.argmin(speed))
            out.append(Readout("plan", "time-scaled plan", float(speed[j]),
                               f"slowest {fmt(float(speed[j]))} m/s at x = {XS[j]:+.3f} m; "
                               f"{t_of_x[-1]:.2f} s instead of {schedule:.2f} s"))  # fmt: skip
        return tuple(out)

    def plots(self) -> tuple[Plot, ...]:
        """Off the line against time (both runs); once predicted, the needed rates and the
        plan's speed along the path."""
        clipped, plan = self.runs()
        t = np.arange(0.0, self.duration() + DT / 2, DT)
        out = [
            Plot("off_line", "distance from where the hand should be [m]", RUN_T, t, (
                Series("constant v, clipped", _pad(
                    np.linalg.norm(clipped.tips - clipped.goal, axis=1), len(t)), RED),
                Series("time-scaled plan", _pad(off_path(plan.tips, self.d), len(t)), GREEN),
            )),
        ]  # fmt: skip
        rates = np.abs(self.path().rates_per_speed(XS)) * self.speed
        if self.peak_rate.revealed:
            out.append(Plot("rates", "required |θ̇ᵢ| along the path at speed v [rad/s]", "x [m]",
                            XS.copy(), (
                                Series("|θ̇1|", rates[:, 0], (0.2, 0.45, 0.85)),
                                Series("|θ̇2|", rates[:, 1], ORANGE),
                                Series("ω_max", np.full(XS.size, self.limit), GREY),
                            )))  # fmt: skip
        if self.safe_speed.revealed:
            allowed = allowed_speed(self.path().rates_per_speed(XS), self.limit)
            out.append(Plot("speed", "hand speed along the path [m/s]", "x [m]", XS.copy(), (
                Series("constant v", np.full(XS.size, self.speed), RED),
                Series("plan min(v, v_max)", np.minimum(self.speed, allowed), GREEN),
            )))  # fmt: skip
        return tuple(out)

    def current_messages(self) -> tuple[Message, ...]:
        """What to predict next; whether the limit is reached at all."""
        needed = float(np.abs(self.path().rates_per_speed(XS)).max()) * self.speed
        if needed <= self.limit:
            text = (
                "At this v the joints never reach ω_max: both arms stay on the line. Bring "
                "the path closer to the base or speed up."
            )
            return (Message("info", text),)
        if not self.peak_rate.revealed:
            return (Message("info", "Predict the rate the path needs at the base (exercises): "
                            "the plot of the needed rates appears once you have."),)  # fmt: skip
        return ()


def _flat(points: Array) -> Array:
    """(n, 2) plane points as (n, 3) world points."""
    return np.column_stack([points, np.zeros(len(points))])


def _pad(values: Array, n: int) -> Array:
    """``values`` held at their last value to length ``n``."""
    return np.concatenate([values, np.full(max(0, n - len(values)), values[-1])])[:n]


LESSON = SingularityAwarePath
