r"""Lesson ``singularity-lock``: where does the 2-DOF arm lock?

The fact under study is :math:`\det J = l_1 l_2 \sin\theta_2` (:func:`planar2.det_jacobian`):
zero when the arm is stretched (θ2 = 0) or folded (θ2 = ±180°), for any θ1 and link lengths.
A heat map of det J over joint space shows the zero lines; driving the tip at a constant
velocity with :math:`\dot\theta = J^{-1} v` shows the joint rates blow up on the way there.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.control import inverse_rates
from jacobian_tutor.lessons.errors import SingularJacobianError
from jacobian_tutor.lessons.exercises import Verdict
from jacobian_tutor.lessons.exercises.units import NO_UNIT
from jacobian_tutor.lessons.framework import (
    HIDDEN,
    SIM_T,
    Arrow,
    Choice,
    History,
    Image,
    Lesson,
    LinkLengths,
    Message,
    Panel,
    Points,
    Polyline,
    Question,
    Readout,
    Slider,
    Task,
    Toggle,
    fmt,
    fmt_vector,
    pad3,
)
from jacobian_tutor.lessons.framework.axes import Axis, image_axes
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.panel import introduced, workspace_circles
from jacobian_tutor.lessons.framework.question import short
from jacobian_tutor.lessons.topics.singularity_lock.heatmap import det_heat_map
from jacobian_tutor.lessons.topics.singularity_lock.predictions import (
    DET_REVEALED,
    RATE_V,
    DetQuestion,
    check_det,
    check_lost,
    check_rates,
    det_question,
    lost_revealed,
    lost_theta1,
    rate_case,
    rates,
    rates_revealed,
)
from jacobian_tutor.lessons.types import Array

DIRECTIONS = ("straight out (radial)", "straight in (toward the base)", "+x", "+y")
D, Q = "Drive", "Questions"  # control groups: the drive, the exercises
RATE_LIMIT = 50.0  # rad/s: stop when J⁻¹ asks for more
SIGMA_STOP = 1e-3  # stop when σ_min(J) falls below this
MAX_JOINT_STEP = 0.005  # rad per integration substep (small steps near the singularity)
MAX_SUBSTEPS = 4000
L = "The lost direction"
STRETCHED, FOLDED = "stretched (θ2 = 0)", "folded (θ2 = 180°)"
ANGLES = "deg or rad"  # θ2 typed either way (check_angle_answer reads both)
MAP_TICKS = (-180.0, -90.0, 0.0, 90.0, 180.0)  # deg, on both axes of the heat map
MAP_LIFT = 0.02  # m: the map lies this far above the arm's plane (the ellipse passes under)
MAP_AXES = (Axis("θ1 [deg]", -180.0, 180.0, MAP_TICKS), Axis("θ2 [deg]", -180.0, 180.0, MAP_TICKS))


@dataclass(frozen=True)
class Stop:
    """Why and where driving stopped: the lost direction u_min and the one left, u_max."""

    reason: str
    u_min: Array  # (2,) unit, oriented along the commanded velocity
    u_max: Array  # (2,) unit


class SingularityLock(Lesson):
    """Heat map of det J, a drive with J⁻¹ into the singularity, and two exercises."""

    id = "singularity-lock"
    title = "Where does the arm lock?"
    goal = "Find the configurations with det J = 0 and watch J⁻¹ demand infinite joint rates there."
    robots = ("planar2",)
    prerequisites = ("jacobian-2dof",)
    plot_clock = SIM_T  # the σ/μ history too: one clock beside the run's plots
    panel_shows = ("ellipse", "det", "sigma", "kappa", "rank")  # σ, κ: its SVD paragraph
    hand = True  # pose the arm by dragging its hand
    text = r"""
**Predict first.** Each question under **Questions** hides what it asks about until you
commit an answer: the heat map of det J and its formula, the joint rates θ̇ = J⁻¹v, the
lost direction. A wrong answer shows the right one; press **New numbers** to try again.
Work from the J you derived in the first lesson.

**Singular values, in one paragraph.** Any 2×2 J sends the circle of joint rates
‖θ̇‖ = 1 to an ellipse of tip velocities (drawn at the tip). Its half-axes are σmax·u_max
and σmin·u_min: the **singular values** σ say how fast the tip can go along the
**directions** u (J = UΣVᵀ, the SVD; the lesson on manipulability takes it apart).
|det J| = σmax·σmin, so det J = 0 exactly when σmin = 0: the ellipse flattens to a
segment and the tip cannot move along u_min at all. **κ = σmax/σmin** says how flat it
is (1 for a circle, ∞ flat), and **rank J** counts the σ that are not zero (2, or 1 at a
singularity). The panel shows det J once you have answered the first question.

**The map** (shown once you answer the first question) is det J over joint space: θ1
runs left → right and θ2 bottom → top, each from −180° to 180° (ticks every 90°); red
is det J > 0, blue < 0, black lines are det J = 0. The dot is the arm's configuration
now. The circles around the arm are the workspace boundary: radius l1 + l2 (stretched)
and |l1 − l2| (folded).

**Do.**
1. Choose a direction and switch on **Drive**: the tip is commanded a constant velocity
   v and the joints get θ̇ = J⁻¹ v. Watch the plots (the joint rates once you have
   predicted θ̇ = J⁻¹v) as the arm approaches the boundary: ‖θ̇‖ grows without bound
   while det J → 0 (the condition number κ = σmax/σmin in the panel explodes too). The
   tutor stops when ‖θ̇‖ would exceed 50 rad/s or σmin < 0.001 and, once you have
   predicted it, draws the **lost direction** u_min (red) and the one still possible
   (green).
2. Move θ2 with its slider: the dot crosses the black lines exactly where the arm is
   straight or folded, whatever θ1 and the lengths are.

**Notice.** Changing l1, l2 pales or deepens the colours but never moves the black lines.
"""

    lengths = LinkLengths(then=lambda self: self._clear())
    direction = Choice("Tip direction", DIRECTIONS, group=D, then=lambda self: self._clear())
    speed = Slider("Tip speed ‖v‖", 0.05, 0.5, 0.01, 0.2, "m/s", group=D)
    drive = Toggle("Drive (θ̇ = J⁻¹ v)", group=D, then=lambda self: self._drive_switched())
    locked = Task("Drove into a singularity and saw J⁻¹ fail")
    det_zero = Question(
        lambda self: self.det_case()[0], "Check the angles",
        "Predicted the θ2 asked about before seeing the map", placeholder="e.g. 45°, pi/4",
        group=Q, new_label="New question", check="det_zero", field="det_zero_answer",
        judge=lambda self: check_det(self.det_zero.answer, self.det_case()),
        reveal=lambda self: self._show_map(), unit=ANGLES,
        expected=lambda self: np.degrees(self.det_case()[1]),
        answer=lambda self: "θ2 = " + ", ".join(
            f"{math.degrees(a):g}°" for a in self.det_case()[1]),
        # each round is predicted before seeing the map: the map and the formula hide again
        hides=("det_map", "cursor", "det_formula"),
    )  # fmt: skip
    rates = Question(
        lambda self: f"θ̇ = J⁻¹v [rad/s] at {self.rate_task()}", "Check θ̇",
        "Predicted θ̇ = J⁻¹v by hand", placeholder="θ̇1, θ̇2", group="θ̇ = J⁻¹v by hand",
        new_label="New numbers", check="rates", field="rates_answer",
        judge=lambda self: self._check_rates(), reveal=lambda self: self._reveal_rates(),
        unit="rad/s", expected=lambda self: self.round_rates(),
        answer=lambda self: f"θ̇ = {short(self.round_rates())} rad/s",
        hides=("rates", "qdot_norm"),  # driving +x at the round's pose shows θ̇
    )  # fmt: skip
    lost = Question(
        "", "Check both directions", "Predicted the lost direction, stretched and folded",
        placeholder="x, y", group=L, new_label="New numbers", seed=20, check="lost",
        judge=lambda self: self._check_lost(), reveal=lambda self: self._reveal_lost(),
        parts=(("lost_stretched", lambda self: self.lost_label(STRETCHED)),
               ("lost_folded", lambda self: self.lost_label(FOLDED))),
        unit=NO_UNIT, expected=lambda self: np.tile(self.along_arm(), 2),
        answer=lambda self: "u_min = ±{0}, ±{0}".format(short(self.along_arm())),
        hides=("lost_direction", "kept_direction"),  # a stop's arrows draw u_min
    )  # fmt: skip

    def setup(self) -> None:
        self.drive_steps = 0  # steps taken since Drive was switched on
        self.stop: Stop | None = None
        self.qdot = np.zeros(2)  # (2,) last commanded joint rates
        self.t_sim = 0.0
        self.rate_history = History(["‖θ̇‖", "θ̇1", "θ̇2"])
        self.det_history = History(["det J", "σ_min"])
        self.trail: deque[tuple[float, float]] = deque(maxlen=400)
        self.messages: list[Message] = []
        self.map_shown = False  # the heat map appears once det J was predicted

    @property
    def l1(self) -> float:
        """Length of link 1 (m)."""
        return self.lengths[0]

    @property
    def l2(self) -> float:
        """Length of link 2 (m)."""
        return self.lengths[1]

    # -- inputs ---------------------------------------------------------------------------
    def _drive_switched(self) -> None:
        """Drive on or off: forget the last stop, then drive from here."""
        on = self.drive
        self._clear()
        self.drive = on
        self.drive_steps = 0

    def _show_map(self) -> str:
        """Committed: the heat map and the det J formula are shown."""
        self.map_shown = True
        return DET_REVEALED

    def det_case(self) -> DetQuestion:
        """This round's det J question (:func:`det_question`, drawn per student)."""
        return det_question(self.det_zero.round, self.det_zero.rng())

    def rate_case(self) -> tuple[float, float]:
        """This round's pose ``(θ1, θ2)`` in degrees (θ1 = 0), drawn per student."""
        return rate_case(self.rates.round, self.rates.rng())

    def rate_task(self) -> str:
        """The question's numbers."""
        t1, t2 = self.rate_case()
        return (
            f"θ = ({t1:g}°, {t2:g}°), v = ({RATE_V[0]:g}, {RATE_V[1]:g}) m/s, "
            f"l1 = {self.l1:g}, l2 = {self.l2:g}"
        )

    def round_rates(self) -> Array:
        """θ̇ = J⁻¹v (2,) rad/s at this round's pose."""
        return rates(np.radians(self.rate_case()), self.l1, self.l2)

    def along_arm(self) -> Array:
        """The lost direction (2,) stretched or folded at this round's θ1: along the arm."""
        t1 = math.radians(self.lost_theta1())
        return np.array([math.cos(t1), math.sin(t1)])

    def _check_rates(self) -> Verdict:
        """θ̇ = J⁻¹v at this round's pose."""
        q = np.radians(self.rate_case())
        return check_rates(self.rates.answer, q, self.l1, self.l2)

    def _reveal_rates(self) -> str:
        """Committed: θ̇ is shown and the arm goes to the pose; the Drive keeps the
        student's settings (a round never changes them), and the text says how to drive
        the round's v from there."""
        q = np.radians(self.rate_case())
        text = rates_revealed(q, self.l1, self.l2)
        self.set_joints(q)  # forgets the last stop (posed)
        v = f"({RATE_V[0]:g}, {RATE_V[1]:g}) m/s"
        if self.direction == "+x" and self.speed == float(RATE_V[0]):
            return f"{text} Drive is set to this v ({self.direction}, {self.speed:g} m/s)."
        return (
            f"{text} Drive keeps your settings ({self.direction}, {self.speed:g} m/s); to "
            f"drive this round's v = {v}, choose +x at {RATE_V[0]:g} m/s."
        )

    def lost_theta1(self) -> float:
        """This round's θ1 (deg) of the lost-direction question, drawn per student."""
        return lost_theta1(self.lost.round, self.lost.rng())

    def lost_label(self, how: str) -> str:
        """The label of one part of the lost-direction question, with this round's θ1."""
        return f"{how} at θ1 = {self.lost_theta1():g}°: lost direction (x, y)"

    def _check_lost(self) -> Verdict:
        """The lost direction stretched and folded."""
        t1 = math.radians(self.lost_theta1())
        return check_lost(self.lost.answers, t1, self.l1, self.l2)

    def _reveal_lost(self) -> str:
        """Committed: the arm is stretched at this round's θ1, with u_min and u_max drawn."""
        t1 = math.radians(self.lost_theta1())
        q = np.array([t1, 0.0])
        self.set_joints(q)  # forgets the last stop (posed)
        a = analyze(planar2.jacobian(q, self.l1, self.l2))
        self.stop = Stop("predicted", a.U[:, -1].copy(), a.U[:, 0].copy())
        return lost_revealed(t1)

    def posed(self) -> None:
        self._clear()

    def _clear(self) -> None:
        """Forget the last stop (its arrows and message) and the trail on the map."""
        self.drive, self.stop = False, None
        self.messages = []
        self.trail.clear()
        self.qdot = np.zeros(2)  # no drive: no commanded rates (the readout says 0)

    def panel(self) -> Panel:
        """The standard panel without its det J: the lesson's own det J readout (hidden until
        the student has predicted where it vanishes, then with its formula) shows it once."""
        return introduced(super().panel(), tuple(x for x in self.panel_shows if x != "det"))

    def animating(self) -> bool:
        return self.drive

    # -- the drive ------------------------------------------------------------------------
    def command(self, q: Array, direction: str | None = None) -> Array | None:
        """The commanded tip velocity v (2,) m/s at ``q`` for ``direction`` (default: the
        chosen one); None if undefined (tip at base)."""
        direction = self.direction if direction is None else direction
        if direction in ("+x", "+y"):
            return self.speed * np.array([1.0, 0.0] if direction == "+x" else [0.0, 1.0])
        p = planar2.fk(q, self.l1, self.l2)  # (2,)
        r = float(np.linalg.norm(p))
        if r < 1e-3:
            return None
        sign = 1.0 if direction == DIRECTIONS[0] else -1.0
        return sign * self.speed * p / r

    def step(self, dt: float) -> bool:
        """Integrate θ̇ = J⁻¹ v in substeps of at most ``MAX_JOINT_STEP`` rad; stop at the
        singularity (``RATE_LIMIT``, ``SIGMA_STOP``, or a step that would cross det J = 0)."""
        if not self.drive or dt == 0.0:
            return False
        remaining, q = dt, self.q.copy()
        for _ in range(MAX_SUBSTEPS):
            if remaining <= 1e-12:
                break
            v = self.command(q)
            if v is None:
                self.drive = False
                self.messages = [Message("info", "The tip reached the base: no radial direction.")]
                break
            J = planar2.jacobian(q, self.l1, self.l2)  # (2, 2)
            try:
                qdot = inverse_rates(J, v, min_sigma=SIGMA_STOP)
            except SingularJacobianError as err:
                self._halt(q, v, f"σ_min = {err.sigma_min:.1e} < {SIGMA_STOP:g}")
                break
            self.qdot = qdot
            rate = float(np.linalg.norm(qdot))
            if rate > RATE_LIMIT:
                shown = _apart(rate, RATE_LIMIT)
                self._halt(q, v, f"J⁻¹ v needs ‖θ̇‖ = {shown} rad/s > {RATE_LIMIT:g} rad/s")
                break
            h = min(remaining, MAX_JOINT_STEP / max(rate, 1e-12))
            q_next = q + qdot * h
            if np.sign(math.sin(q_next[1])) * np.sign(math.sin(q[1])) < 0:
                self._halt(q, v, "the next step would cross det J = 0")
                break
            q, remaining, self.t_sim = q_next, remaining - h, self.t_sim + h
            self.drive_steps += 1
        self.q = self.robot.clamp(planar2.wrap(q))
        self._sample()
        return True

    def _halt(self, q: Array, v: Array, reason: str) -> None:
        a = analyze(planar2.jacobian(q, self.l1, self.l2))
        u_min, u_max = a.U[:, -1].copy(), a.U[:, 0].copy()
        if float(u_min @ v) < 0:
            u_min = -u_min
        self.drive = False
        self.stop = Stop(reason, u_min, u_max)
        det = float(planar2.det_jacobian(q, self.l1, self.l2))
        if self.drive_steps == 0:  # Drive switched on at the lock: nothing moved
            text = (
                f"Still locked: the drive cannot start here, {reason} at "
                f"θ2 = {math.degrees(q[1]):.2f}° (det J = {fmt(det)}). {self._way_out(q)}"
            )
            self.messages = [Message("warning", text)]
            return
        self.pass_check("locked", True, f"Stopped: {reason}.")
        text = (
            f"Singular: this direction is lost. Stopped because {reason} at "
            f"θ2 = {math.degrees(q[1]):.2f}° (det J = {fmt(det)}). "
            + (
                "Red: the lost direction u_min, no joint rates move the tip along it; green: "
                "u_max, still possible."
                if self.lost.revealed
                else "Which direction is lost? Predict it under its question: the arrows "
                "(u_min lost, u_max still possible) are drawn once you commit."
            )
        )
        self.messages = [Message("error", text)]

    def _way_out(self, q: Array) -> str:
        """What starts the drive again at the lock ``q``: the directions whose first step
        J⁻¹v stays within the limits there (straight in is as lost as straight out: both
        lie along the arm), else moving θ2 or Reset."""
        J = planar2.jacobian(q, self.l1, self.l2)
        starts = []
        for d in DIRECTIONS:
            v = self.command(q, d)
            if d == self.direction or v is None:
                continue
            try:
                rate = float(np.linalg.norm(inverse_rates(J, v, min_sigma=SIGMA_STOP)))
            except SingularJacobianError:
                continue
            if rate <= RATE_LIMIT:
                starts.append(d)
        if not starts:
            return (
                "No tip direction offered starts here: each has a part along the arm, the "
                "lost direction, straight in included. Move θ2 with its slider, or press Reset."
            )
        return f"{' or '.join(starts)} starts here; or move θ2 with its slider, or press Reset."

    def _sample(self) -> None:
        """Add the drive's rates, det J and σ_min to their plots and the trail (the base
        samples the σ/μ history after each step)."""
        a = analyze(planar2.jacobian(self.q, self.l1, self.l2))
        det = float(planar2.det_jacobian(self.q, self.l1, self.l2))
        qd1, qd2 = float(self.qdot[0]), float(self.qdot[1])
        self.rate_history.add(self.t_sim, {"‖θ̇‖": math.hypot(qd1, qd2), "θ̇1": qd1, "θ̇2": qd2})
        self.det_history.add(self.t_sim, {"det J": det, "σ_min": a.sigma_min})
        if self.trail and abs(self.trail[-1][0] - self.q[0]) > np.pi:
            self.trail.clear()  # wrapped around the map's edge
        self.trail.append((float(self.q[0]), float(self.q[1])))

    # -- output ---------------------------------------------------------------------------
    def map_frame(self) -> tuple[Array, float]:
        """``(center (3,), size)`` of the heat map: a square beside the workspace, lifted
        :data:`MAP_LIFT` above the arm's plane so the velocity ellipse at the tip, which can
        reach past the workspace circle, passes under the map instead of over it."""
        reach = self.l1 + self.l2
        return np.array([1.5 * reach + 0.3, 0.0, MAP_LIFT]), reach

    def on_map(self, theta: Array) -> Array:
        """Scene points (k, 3) of joint-space points ``theta`` (k, 2), just above the map."""
        center, size = self.map_frame()
        xy = center[:2] + np.asarray(theta, dtype=float) / (2 * np.pi) * size
        return np.column_stack([xy, np.full(len(xy), center[2] + 0.01)])

    def draw(self) -> tuple[Drawn, ...]:
        """The workspace circles; once det J is predicted, the heat map with its cursor and
        trail; after a stop, u_min and u_max; and the drive's message."""
        center, size = self.map_frame()
        out: list[Drawn] = list(workspace_circles((self.l1, self.l2)))
        if self.map_shown:
            heat = Image("det_map", det_heat_map(self.l1, self.l2), center, (size, size))
            axes = image_axes(heat, *MAP_AXES) if self.det_zero.revealed else ()  # with it
            out += [
                heat,
                *axes,
                Points("cursor", self.on_map(self.q[None, :]), (1.0, 0.85, 0.0), 0.06),
            ]
        if len(self.trail) > 1 and self.map_shown:
            out.append(Polyline("trail", self.on_map(np.array(self.trail)), (1.0, 0.85, 0.0)))
        if self.stop is not None:
            tip = self.robot.task_point(self.q)
            length = 0.3 * (self.l1 + self.l2)
            u_min, u_max = (length * pad3(u) for u in (self.stop.u_min, self.stop.u_max))
            out.append(Arrow("lost_direction", tip, u_min, (0.9, 0.1, 0.1), "u_min: lost"))
            out.append(
                Arrow("kept_direction", tip, u_max, (0.1, 0.7, 0.2), "u_max: still possible")
            )
        return (*out, *self.messages)

    def readouts(self) -> tuple[Read, ...]:
        """det J (its formula once predicted), the map cursor, v and ‖θ̇‖; the plots of the
        drive's joint rates, det J and σ_min."""
        det = float(planar2.det_jacobian(self.q, self.l1, self.l2))
        t1, t2 = math.degrees(self.q[0]), math.degrees(self.q[1])
        det_text = f"{fmt(det)} = {self.l1:g}·{self.l2:g}·sin({t2:.1f}°)"
        if not self.map_shown:
            det_text = HIDDEN
        rate = float(np.linalg.norm(self.qdot))
        v = self.command(self.q)
        v_text = "—" if v is None else f"{fmt_vector(v, '+.3f')} m/s"
        return (
            Readout("det_formula", "det J" + " = l1 l2 sin θ2" * self.map_shown, det, det_text),
            Readout("map_cursor", "on the map (θ1, θ2)", t2, f"({t1:.1f}°, {t2:.1f}°)"),
            Readout("command", "commanded tip velocity v", self.speed, v_text),
            Readout("qdot_norm", "‖θ̇‖ = ‖J⁻¹ v‖ [rad/s]", rate, fmt(rate)),
            self.rate_history.plot("rates", "Joint rates θ̇ = J⁻¹ v [rad/s]", SIM_T),
            self.det_history.plot("det", "det J and σ_min", SIM_T),
        )


def _apart(value: float, limit: float) -> str:
    """``value`` with just enough decimals to differ from ``limit`` as printed ("50.3", not
    "50", beside a limit of 50)."""
    for digits in range(7):
        text = f"{value:.{digits}f}"
        if text != f"{limit:.{digits}f}":
            return text
    return f"{value:.7g}"


LESSON = SingularityLock
