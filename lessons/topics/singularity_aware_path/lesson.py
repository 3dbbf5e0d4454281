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

import numpy as np

from jacobian_tutor.lessons.exercises import MultipleChoice, Verdict
from jacobian_tutor.lessons.exercises.predict import told_apart
from jacobian_tutor.lessons.framework import (
    RUN_T,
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
from jacobian_tutor.lessons.framework.colors import GREEN, GREY, ORANGE, RED
from jacobian_tutor.lessons.framework.controls import TargetSpec
from jacobian_tutor.lessons.framework.declare import Replay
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
    ATOL,
    ON_LINE,
    RTOL,
    ghost_choice,
    judge_peak,
    judge_speed,
)
from jacobian_tutor.lessons.types import Array

LENGTHS = (1.0, 1.0)  # m: equal links, so the folded arm reaches the base itself
XS = np.linspace(-X_HALF, X_HALF, 481)  # the path's samples for the plots
D_MIN, D_MAX = 0.05, 0.8  # m: how close to the base the path may pass
DRAG_HINT = (
    "Drag the hand: along the path it moves the time, across it it sets d (how close to "
    "the base the path passes)."
)


#: What shows the clipped run: its ghost, its hand's path, the plot of both runs' distance
#: from where the hand should be, and its readout.
GHOST_SHOWN = ("constant_speed", "path_clipped", "off_line", "clipped")


def _show(lesson: SingularityAwarePath) -> None:
    lesson.show()


class SingularityAwarePath(Lesson):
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
  each joint clipped at ω_max, chasing the black dot (where the hand should be).
- **time-scaled plan** (your arm, green path): the same line, the hand slowed to
  min(v, v_max(x)), v_max(x) the fastest speed at which every |θ̇ᵢ| ≤ ω_max. It stays on the
  line and arrives a little later.

**Predict, then verify.** First: what does the red ghost's hand do near the base? Its run
(the ghost, its path, the distance plot and readout) is shown once you commit. Where the
path passes the base, which joint rate does the constant speed v need? Then: how fast may
the hand go there within ω_max? Move d toward 0 and watch the needed rate.
"""

    d = Slider("path passes the base at d", D_MIN, D_MAX, 0.01, 0.15, "m", group="path", then=_show)
    speed = Slider("hand speed v", 0.1, 1.0, 0.01, 0.4, "m/s", group="path", then=_show)
    limit = Slider("joint speed limit ω_max", 0.5, 5.0, 0.1, 1.5, "rad/s", group="path", then=_show)
    run = Replay("time", duration=lambda self: self.duration(), then=_show)
    ghost = Question(
        "at constant speed, joints clipped: near the base the red ghost's hand…",
        "Check the ghost", "predicted what clipping the joints does to the hand's path",
        key=lambda self: (self.d, self.speed, self.limit, self.elbow),
        shown=already_shown("The clipped run", "d", "v", "ω_max"),
        choice=lambda self: self.ghost_question(),
        hides=GHOST_SHOWN, situation=lambda self: self.new_ghost_path(),
    )  # fmt: skip
    peak_rate = Question(
        "at the base (x = 0): |θ̇1| needed at speed v", "Check the rate",
        "predicted the joint rate the path needs at the base", placeholder="in rad/s",
        key=lambda self: (self.d, self.speed), shown=already_shown("The needed rate", "d", "v"),
        name="peak", judge=lambda self: self.judge_peak(), unit="rad/s",
        expected=lambda self: self.speed / self.d, hides=("peak", "rates"),
        answer=lambda self: f"|θ̇1| = v/d = {fmt(self.speed / self.d)} rad/s",
        situation=lambda self: self.new_path(self.peak_rate.rng(), "speed"),
    )  # fmt: skip
    safe_speed = Question(
        "at the base: fastest v within ω_max", "Check the speed",
        "predicted how slow the hand must go there", placeholder="in m/s",
        key=lambda self: (self.d, self.limit),
        shown=already_shown("The allowed speed", "d", "ω_max"), name="speed",
        judge=lambda self: judge_speed(
            self.safe_speed.answer, self.speed, self.d, self.limit, self.slowest()
        ),
        unit="m/s", expected=lambda self: self.limit * self.d, hides=("plan", "speed"),
        answer=lambda self: f"v_max = ω_max·d = {fmt(self.limit * self.d)} m/s",
        situation=lambda self: self.new_path(self.safe_speed.rng(), "limit"),
    )  # fmt: skip

    def setup(self) -> None:
        self.robot = planar_arm(LENGTHS, "planar2")
        self.elbow = 1.0
        self._key: tuple[float, ...] = ()
        self._runs: tuple[Run, Run] | None = None
        self.run.t = self.base_time()
        self.show()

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
    def goal_moved(self, T_world_target: Array) -> None:
        """Drag the hand: across the path its y sets d (within the d slider's range and
        step); along it, the shown time becomes the moment the plan's hand is nearest the
        gizmo's x. Dragging pauses Play."""
        T = T_world_target
        self.d = round(float(np.clip(T[1, 3], D_MIN, D_MAX)), 2)
        plan = self.runs()[1]
        self.run.t = float(np.argmin(np.abs(plan.tips[:, 0] - T[0, 3]))) * DT
        self.run.playing = False
        self.show()

    def posed(self) -> None:
        """The joint sliders pick the elbow branch (the sign of θ2) the path is run on."""
        self.elbow = 1.0 if self.q[1] >= 0 else -1.0
        self.show()

    def home(self) -> None:
        """Elbow branch +, shown as the planned hand passes the base."""
        self.elbow = 1.0
        self.run.t = self.base_time()
        self.show()

    def animating(self) -> bool:
        """While Play is on."""
        return bool(self.run.playing)

    def step(self, dt: float) -> bool:
        """Play: the shown time advances, looping over the runs."""
        return self.run.advance(dt)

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
        return int(min(round(self.run.t / DT), len(run.t) - 1))

    def show(self) -> None:
        """The student's arm: the plan at the shown time."""
        plan = self.runs()[1]
        self.q = plan.q[self._index(plan)].copy()

    # -- the predictions ------------------------------------------------------------------
    def judge_peak(self) -> Verdict:
        l1, l2 = self.robot.link_lengths[0], self.robot.link_lengths[1]
        return judge_peak(self.peak_rate.answer, self.speed, self.d, l1, l2, self.rate_peak())

    def clipped_measures(self) -> tuple[float, float]:
        """``(behind, off)`` of the clipped run (m): its hand's largest distance from where
        the schedule wants it, and from the line."""
        clipped = self.runs()[0]
        behind = float(np.linalg.norm(clipped.tips - clipped.goal, axis=1).max())
        return behind, float(off_path(clipped.tips, self.d).max())

    def ghost_question(self) -> MultipleChoice:
        """The ghost question, right as the clipped run at these settings shows it."""
        behind, off = self.clipped_measures()
        return ghost_choice(behind, off, self.needed(), self.limit)

    def needed(self) -> float:
        """The largest joint rate (rad/s) the path needs at constant speed v."""
        return float(np.abs(self.path().rates_per_speed(XS)).max()) * self.speed

    def new_ghost_path(self) -> None:
        """A new round of the ghost question: another d, v and ω_max (on the sliders' steps)
        whose clipped run is clearly one option: off the line by 2 cm or more, or within
        half a centimetre of the schedule all along."""
        rng = self.ghost.rng()
        for _ in range(100):
            self.d = round(float(rng.uniform(0.05, 0.5)), 2)
            self.speed = round(float(rng.uniform(0.2, 1.0)), 2)
            self.limit = round(float(rng.uniform(0.5, 3.0)), 1)
            behind, off = self.clipped_measures()
            if off >= 2 * ON_LINE or behind <= ON_LINE / 2:
                break
        self.show()

    def rate_peak(self) -> tuple[float, float]:
        """``(x, |θ̇1|)`` of the largest |θ̇1| the path needs at speed v (the plot's peak)."""
        rates = np.abs(self.path().rates_per_speed(XS)[:, 0]) * self.speed
        i = int(np.argmax(rates))
        return float(XS[i]), float(rates[i])

    def slowest(self) -> tuple[float, float]:
        """``(x, speed)`` of the time-scaled plan's slowest point (its readout's)."""
        speed, _ = time_scaled(self.path(), XS, self.speed, self.limit)
        j = int(np.argmin(speed))
        return float(XS[j]), float(speed[j])

    def new_path(self, rng: np.random.Generator, slider: str) -> None:
        """A new round: another d (0.10–0.50 m) and another v or ω_max (``slider``), on the
        sliders' steps, drawn again while one of the question's usual mistakes gives its
        answer within the judge's tolerance (e.g. v = 0.4 m/s for ω_max·d = 0.396 m/s)."""
        l1, l2 = self.robot.link_lengths[0], self.robot.link_lengths[1]
        for _ in range(100):
            self.d = round(float(rng.uniform(0.10, 0.50)), 2)
            if slider == "speed":
                self.speed = round(float(rng.uniform(0.2, 1.0)), 2)
                right = self.speed / self.d
                verdict = judge_peak(repr(right), self.speed, self.d, l1, l2)
            else:
                self.limit = round(float(rng.uniform(0.5, 3.0)), 1)
                right = self.limit * self.d
                verdict = judge_speed(repr(right), self.speed, self.d, self.limit)
            if told_apart(right, verdict.mistakes, atol=ATOL, rtol=RTOL):
                break
        self.show()

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """The plan (the student's arm) and the clipped constant-speed ghost at the time;
        the path, both hand paths, and where the constant-speed schedule wants the hand;
        what to predict next, and whether the limit is reached at all."""
        clipped, plan = self.runs()
        ghost = clipped.q[self._index(clipped)].copy()
        line = np.array([[-X_HALF, self.d, 0.0], [X_HALF, self.d, 0.0]])
        goal = clipped.goal[self._index(clipped)]
        return (
            ArmView("robot", self.q.copy()),
            ArmView("constant_speed", ghost, RED, 0.45),
            Polyline("path", line, GREY, 4.0),
            Polyline("path_clipped", _flat(clipped.tips[::4]), RED, 2.0),
            Polyline("path_plan", _flat(plan.tips[::4]), GREEN, 2.0),
            Points("schedule", np.array([[goal[0], goal[1], 0.0]]), (0.1, 0.1, 0.1), 0.04),
            *self.notes(),
        )

    def readouts(self) -> tuple[Read, ...]:
        """The path and the clipped run's errors; the rates and the plan once predicted; the
        plots."""
        clipped, plan = self.runs()
        schedule = 2 * X_HALF / self.speed
        off = float(off_path(clipped.tips, self.d).max())
        behind = float(np.linalg.norm(clipped.tips - clipped.goal, axis=1).max())
        out: list[Read] = [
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
        return (*out, *self.plots())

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

    def notes(self) -> tuple[Message, ...]:
        """What to predict next; whether the limit is reached at all."""
        needed = self.needed()
        if needed <= self.limit and self.ghost.revealed:  # else: it answers the ghost question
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
