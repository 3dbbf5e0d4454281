r"""Lesson ``jacobian-2dof``: derive the 2-DOF Jacobian by hand, then watch it predict motion.

The student differentiates the forward kinematics

.. math:: x = l_1 c_1 + l_2 c_{12}, \quad y = l_1 s_1 + l_2 s_{12}

types the four entries of :math:`J = \partial(x, y)/\partial(\theta_1, \theta_2)`, and checks
:math:`v = J\dot\theta` against the tip velocity *measured* by differencing the arm's forward
kinematics (pinocchio's, an implementation independent of :mod:`lessons.planar2`).
"""

from __future__ import annotations

import math

import numpy as np

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.exercises import (
    Mistake,
    MultipleChoice,
    Verdict,
    check_jacobian_answer,
    check_numbers,
)
from jacobian_tutor.lessons.exercises.predict import told_apart
from jacobian_tutor.lessons.expr import Expression, parse
from jacobian_tutor.lessons.framework import (
    HIDDEN,
    Arrow,
    Button,
    Choice,
    Lesson,
    LinkLengths,
    Message,
    Question,
    Readout,
    Slider,
    Task,
    TextField,
    Toggle,
    fmt,
    fmt_vector,
    pad3,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.question import short
from jacobian_tutor.lessons.types import Array

FIELDS = ("j11", "j12", "j21", "j22")  # row-major: J[0, 0], J[0, 1], J[1, 0], J[1, 1]
COLUMN_MODES = ("off", "columns of J (per 1 rad/s)", "θ̇ⱼ × column j (they add up to J·θ̇)")
RATE_MAX_DEG = 90.0  # deg/s, each joint
MATCH_RTOL, MATCH_ATOL = 0.01, 1e-3  # ‖J θ̇ − v_measured‖ <= RTOL ‖v‖ + ATOL  (m/s)
MIN_RATE = math.radians(5.0)  # rad/s: below this a "match" proves little
CENTRAL_H = 1e-5  # s: step of the central difference when paused
PREDICT_SEED = 110
PREDICT_ATOL, PREDICT_RTOL = 0.005, 0.02  # m/s, and relative to each of ẋ, ẏ
RATE, RATES, YOURS = RATE_MAX_DEG, "Joint rates", "Your J"
ENTRY = "an expression in θ1, θ2, l1, l2"
COLUMN_OPTIONS = (
    "(choose one)",
    "across the line from the base to the tip (perpendicular to it)",
    "across the first link (perpendicular to it)",
    "along the line from the base to the tip",
    "along the second link",
)
COLUMN_FEEDBACK = (
    "Pick an answer first.",
    "Right: joint 1 alone turns the whole arm rigidly about the base, so the tip moves on a "
    "circle about the base: ∂p/∂θ1 = ẑ × (p_tip − p_base), across the base–tip line and as "
    "long as it (per rad/s). Column 2 likewise is ẑ × (p_tip − p_elbow), across link 2. "
    "The column arrows at the tip show both.",
    "That is how the elbow moves under joint 1 (ẑ × the first link). The tip is carried "
    "along rigidly about the base, so it moves across the line from the base to the tip.",
    "A rotation about the base cannot change the tip's distance from it: the tip moves on a "
    "circle about the base, across the base–tip line, not along it.",
    "Joint 1 turns both links together, so the tip moves on a circle about the base, across "
    "the base–tip line. Column 2 (joint 2, at the elbow) is the one across link 2.",
)
#: "Which way does column 1 of J point?" (one answer: ẑ × (p_tip − p_base)).
COLUMN_CHOICE = MultipleChoice(COLUMN_OPTIONS, COLUMN_FEEDBACK, right=1)


def _forget(lesson: Jacobian2Dof) -> None:
    lesson._forget_step()


class Jacobian2Dof(Lesson):
    """Type J by hand; compare J·θ̇ with the measured tip velocity; see each column of J."""

    id = "jacobian-2dof"
    title = "Derive the 2-DOF Jacobian by hand"
    goal = "Differentiate the forward kinematics, type J, and see J·θ̇ predict the tip velocity."
    robots = ("planar2",)
    prerequisites = ()  # the start of the guided path
    panel_shows = ()  # det J, σ, κ, μ come later: only J and J·θ̇ here
    hand = True  # pose the arm by dragging its hand
    text = r"""
The tip of the two-link arm (θ1 at the base, θ2 at the elbow, links l1, l2) is at

    x = l1 cos θ1 + l2 cos(θ1 + θ2)
    y = l1 sin θ1 + l2 sin(θ1 + θ2)

**Predict first.** Under **Predict ẋ, ẏ** the tutor gives a pose θ and joint rates θ̇.
Work out the tip velocity (ẋ, ẏ) = J·θ̇ there by hand and commit it: only then does the
tutor move the arm there and show the measured velocity (mind the units: J is per rad).

**Do.** Differentiate x and y with respect to θ1 and θ2 and type the four entries of
J = ∂(x, y)/∂(θ1, θ2): row 1 is x, row 2 is y; column j is θj (write `sin`, `cos`, `θ1` or
`t1`, `l1`, `*`, `^`). Press **Check my Jacobian**. Then set the joint rates θ̇1, θ̇2 and
switch on **Play**.

**Notice.**
- *J = ∂f/∂θ, one column per joint.* Column j is ∂p/∂θj: the tip velocity from joint j
  alone at 1 rad/s. **Predict** (under **Predict a column**) which way column 1 points,
  before the tutor draws the column arrows at the tip. Then set one rate to 0: the tip
  moves along the other column.
- *v = J·θ̇.* The green arrow is J·θ̇ (the reference J, or yours once it is right); the
  orange one is the velocity measured by differencing the arm's forward kinematics over
  the last frame (while paused: a central difference at θ ± θ̇·h). They coincide: the
  readout ‖J·θ̇ − v‖ stays near zero. Arrows are drawn 1 m per m/s.
- Change l1 and l2: the numbers in J change, your formula in l1, l2 stays right.
"""

    lengths = LinkLengths(then=lambda self: self._forget_step())
    qdot1 = Slider("θ̇1", -RATE, RATE, 1, 30.0, "deg/s", group=RATES, then=_forget)
    qdot2 = Slider("θ̇2", -RATE, RATE, 1, 45.0, "deg/s", group=RATES, then=_forget)
    play = Toggle("Play (move the arm at θ̇)", group=RATES, then=_forget)
    columns = Choice("Column arrows", COLUMN_MODES, COLUMN_MODES[1], group=RATES)
    j11 = TextField("J[1,1] = ∂x/∂θ1", placeholder=ENTRY, group=YOURS)
    j12 = TextField("J[1,2] = ∂x/∂θ2", placeholder=ENTRY, group=YOURS)
    j21 = TextField("J[2,1] = ∂y/∂θ1", placeholder=ENTRY, group=YOURS)
    j22 = TextField("J[2,2] = ∂y/∂θ2", placeholder=ENTRY, group=YOURS)
    check = Button(
        "Check my Jacobian", group=YOURS, check="jacobian", then=lambda self: self._check()
    )
    jacobian_check = Task("Jacobian entries correct", name="jacobian")
    match = Task("Saw J·θ̇ match the measured velocity")
    saw_columns = Task("Saw each column of J as the velocity of one joint alone", name="columns")
    column = Question(
        "Column 1 of J, ∂p/∂θ1 (the tip's velocity from joint 1 alone), points…",
        "Check the direction", "Predicted which way column 1 of J points",
        group="Predict a column", choice=COLUMN_CHOICE,
        hides=("col1", "col2"),  # the column arrows at the tip
    )  # fmt: skip
    prediction = Question(
        lambda self: f"(ẋ, ẏ) in m/s at {self.predict_task()}", "Check my prediction",
        "Predicted ẋ, ẏ from J and θ̇ before seeing them",
        placeholder="two numbers, e.g. -0.12, 0.3", group="Predict ẋ, ẏ",
        new_label="New numbers", seed=PREDICT_SEED, name="predict_v", check="predict_v",
        field="predict_v_answer", judge=lambda self: self._check_prediction(),
        reveal=lambda self: self._reveal_prediction(), unit="m/s",
        expected=lambda self: self.predict_answer()[2],
        answer=lambda self: f"(ẋ, ẏ) = {short(self.predict_answer()[2])} m/s",
    )  # fmt: skip

    def setup(self) -> None:
        self.student_J: tuple[Expression, ...] | None = None  # set once the answer is right
        self.last_step: tuple[Array, float] | None = None  # (q before, dt) of the last tick
        self.columns_seen: set[int] = set()

    @property
    def qdot(self) -> Array:
        """The joint rates (2,) in rad/s (the sliders are in deg/s)."""
        return np.radians([self.qdot1, self.qdot2])

    @property
    def l1(self) -> float:
        """Length of link 1 (m)."""
        return self.lengths[0]

    @property
    def l2(self) -> float:
        """Length of link 2 (m)."""
        return self.lengths[1]

    # -- inputs ---------------------------------------------------------------------------
    def _forget_step(self) -> None:
        """The next measured velocity is a central difference (the last frame is stale)."""
        self.last_step = None

    def _check(self) -> None:
        entries = [[self.j11, self.j12], [self.j21, self.j22]]
        fb = check_jacobian_answer(entries, self.l1, self.l2, trials=20, seed=0)
        mark = {"correct": "✓", "wrong": "✗", "invalid": "⚠"}
        per_entry = "; ".join(f"{mark[e.status]} {e.message}" for row in fb.entries for e in row)
        hint = f" Hint: {fb.hint}" if fb.hint else ""
        self.pass_check("jacobian", fb.correct, f"{fb.message}{hint}\n\n{per_entry}.")
        self.student_J = tuple(parse(getattr(self, f)) for f in FIELDS) if fb.correct else None

    def posed(self) -> None:
        self.last_step = None

    # -- predict, then verify -------------------------------------------------------------
    def predict_case(self) -> tuple[Array, Array]:
        """This round's ``(θ, θ̇)``: angles (2,) in degrees and rates (2,) in deg/s, drawn
        again while a usual mistake (:meth:`predict_mistakes`) gives the answer within the
        judge's tolerance (e.g. θ̇1 = θ̇2: pairing θ̇1 with column 2 changes nothing). Kept
        per round, student and link lengths: the label asks for it on every controls rebuild."""
        asked = self.prediction
        key = (asked.round, asked.prediction.student, self.l1, self.l2)  # what rng() follows
        kept = self.__dict__.get("_predict_case")
        if kept is not None and kept[0] == key:
            return kept[1]
        rng = self.prediction.rng()
        for _ in range(100):
            theta = np.array([rng.choice([-45, -30, 0, 30, 45, 60]), rng.choice([30, 45, 60, 90])])
            rates = rng.choice([-30, -20, -10, 10, 20, 30], size=2).astype(float)
            J = planar2.jacobian(np.radians(theta), self.l1, self.l2)
            v = J @ np.radians(rates)
            mistakes = self.predict_mistakes(J, rates)
            if told_apart(v, mistakes, atol=PREDICT_ATOL, rtol=PREDICT_RTOL):
                break
        case = theta.astype(float), rates
        for a in case:
            a.flags.writeable = False
        self.__dict__["_predict_case"] = (key, case)
        return case

    def predict_task(self) -> str:
        """The question: ``θ = (30°, 60°), θ̇ = (20, -10) deg/s, l1 = 1 m, l2 = 0.8 m``."""
        theta, rates = self.predict_case()
        return (
            f"θ = ({theta[0]:g}°, {theta[1]:g}°), θ̇ = ({rates[0]:g}, {rates[1]:g}) deg/s, "
            f"l1 = {self.l1:g} m, l2 = {self.l2:g} m"
        )

    def predict_mistakes(self, J: Array, rates_deg: Array) -> tuple[Mistake, ...]:
        """What the usual slips give for ẋ, ẏ (J at the pose, θ̇ in deg/s)."""
        w = np.radians(rates_deg)
        v = J @ w
        return (
            Mistake(J @ rates_deg, "Your numbers are 57.3× too large: J is per radian, so "
                    "convert θ̇ to rad/s first (× π/180)."),
            Mistake(J.T @ w, "That is Jᵀ·θ̇. ẋ is row 1 of J times θ̇: "
                    "∂x/∂θ1·θ̇1 + ∂x/∂θ2·θ̇2."),
            Mistake(J @ w[::-1], "You paired θ̇1 with column 2: column j of J multiplies θ̇j."),
            Mistake(-v, "Both signs are flipped: d/dθ cos θ = −sin θ, so ∂x/∂θ1 = "
                    "−l1 sin θ1 − l2 sin(θ1+θ2)."),
            Mistake(v[::-1], "ẋ and ẏ are swapped: type ẋ first."),
        )  # fmt: skip

    def predict_answer(self) -> tuple[Array, Array, Array]:
        """This round's pose q (2,) rad, its J (2, 2) and the answer v = J·θ̇ (2,) m/s."""
        theta, rates = self.predict_case()
        q = np.radians(theta)
        J = planar2.jacobian(q, self.l1, self.l2)
        return q, J, J @ np.radians(rates)

    def _check_prediction(self) -> Verdict:
        """Check the typed (ẋ, ẏ) against J·θ̇ at this round's case."""
        _, J, v = self.predict_answer()
        return check_numbers(
            self.prediction.answer, v, atol=PREDICT_ATOL, rtol=PREDICT_RTOL,
            mistakes=self.predict_mistakes(J, self.predict_case()[1]),
        )  # fmt: skip

    def _reveal_prediction(self) -> str:
        """Committed: the arm goes to the case with its rates, and the answer is shown."""
        (theta, rates), (q, _, v) = self.predict_case(), self.predict_answer()
        self.set_joints(q)
        self.qdot1, self.qdot2 = (float(r) for r in rates)
        self.play, self.last_step = False, None
        return (
            f" J·θ̇ = {short(v)} m/s. The arm is now at θ = ({theta[0]:g}°, "
            f"{theta[1]:g}°) with those rates: the green and orange arrows show it."
        )

    def animating(self) -> bool:
        return self.play

    def step(self, dt: float) -> bool:
        if not self.play or dt == 0.0:
            return False
        q_before = self.q.copy()
        self.q = self.robot.clamp(planar2.wrap(q_before + self.qdot * dt))
        self.last_step = (q_before, dt)
        self._update_checks()
        return True

    # -- the computation ------------------------------------------------------------------
    def jacobian(self, q: Array) -> tuple[Array, str]:
        """``(J, whose)``: J (2, 2) at ``q``, the student's once right (if finite there)."""
        J_ref = planar2.jacobian(q, self.l1, self.l2)  # (2, 2)
        if self.student_J is None:
            return J_ref, "the reference J"
        env = {"theta1": float(q[0]), "theta2": float(q[1]), "l1": self.l1, "l2": self.l2}
        J = np.array([float(e.evaluate(env)) for e in self.student_J]).reshape(2, 2)
        return (J, "your J") if np.all(np.isfinite(J)) else (J_ref, "the reference J")

    def velocities(self) -> tuple[Array, Array, str]:
        r"""``(v_pred, v_meas, how)``, both (2,) m/s.

        Playing: :math:`v = (p(q_k) - p(q_{k-1}))/\Delta t`, compared with J at the middle
        of the step (the chord's slope equals the midpoint derivative to O(Δt²)). Paused:
        :math:`v = (p(q + \dot\theta h) - p(q - \dot\theta h)) / 2h`.
        """
        if self.last_step is not None:
            q_before, dt = self.last_step
            v_meas = (self._p(self.q) - self._p(q_before)) / dt  # what the arm did
            q_eval, how = q_before + self.qdot * dt / 2, "over the last frame"
        else:
            h = CENTRAL_H
            v_meas = (self._p(self.q + self.qdot * h) - self._p(self.q - self.qdot * h)) / (2 * h)
            q_eval, how = self.q, "central difference"
        J, _ = self.jacobian(q_eval)
        return J @ self.qdot, v_meas, how

    def _p(self, q: Array) -> Array:
        """Tip (x, y) from the arm's own forward kinematics (pinocchio), any real angles."""
        return self.robot.task_point(planar2.wrap(q))[:2]

    def _update_checks(self) -> None:
        v_pred, v_meas, _ = self.velocities()
        gap = float(np.linalg.norm(v_pred - v_meas))
        ok = gap <= MATCH_RTOL * float(np.linalg.norm(v_meas)) + MATCH_ATOL
        moving = float(np.linalg.norm(self.qdot)) >= MIN_RATE
        if moving and ok and self.student_J is not None:
            self.pass_check("match", True, f"J·θ̇ (your J) matched v within {fmt(gap)} m/s.")
        elif not self.passed.get("match"):
            if self.student_J is None:
                why = "First get your J right (Check my Jacobian): this compares *your* J·θ̇."
            elif not moving:
                why = "Set a joint rate of at least 5 deg/s."
            else:
                why = f"Gap {fmt(gap)} m/s."
            self.pass_check("match", False, why)
        alone = [j for j in range(2) if self.qdot[1 - j] == 0.0 and abs(self.qdot[j]) >= MIN_RATE]
        if ok and alone:
            self.columns_seen.add(alone[0])
        seen = sorted(j + 1 for j in self.columns_seen)
        missing = [j for j in (1, 2) if j not in seen]
        text = (
            "Both columns seen: v = θ̇1·J₁ + θ̇2·J₂."
            if not missing
            else f"Play with only θ̇{missing[0]} nonzero (the other rate at 0)."
        )
        self.pass_check("columns", not missing, text)

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        tip = self.robot.task_point(self.q)  # (3,)
        v_pred, v_meas, _ = self.velocities()
        J, _ = self.jacobian(self.q)
        arrows = [
            Arrow("v_pred", tip, pad3(v_pred), (0.1, 0.7, 0.2), "J·θ̇ (predicted)"),
            Arrow("v_meas", tip, pad3(v_meas), (1.0, 0.55, 0.0), "v (measured)"),
        ]
        blue, purple = (0.3, 0.3, 0.9), (0.6, 0.2, 0.8)
        if self.columns == COLUMN_MODES[1]:  # ∂p/∂θj, per 1 rad/s
            arrows += [
                Arrow("col1", tip, pad3(J[:, 0]), blue, "∂p/∂θ1"),
                Arrow("col2", tip, pad3(J[:, 1]), purple, "∂p/∂θ2"),
            ]
        elif self.columns == COLUMN_MODES[2]:  # tip to tail: θ̇1 J₁ + θ̇2 J₂ = J θ̇
            first = pad3(self.qdot[0] * J[:, 0])
            arrows += [
                Arrow("col1", tip, first, blue, "θ̇1·∂p/∂θ1"),
                Arrow("col2", tip + first, pad3(self.qdot[1] * J[:, 1]), purple, "θ̇2·∂p/∂θ2"),
            ]
        drawn: list[Drawn] = [a for a in arrows if float(np.linalg.norm(a.vector)) > 1e-9]
        if self.student_J is not None:
            drawn.append(Message("info", "The green arrow J·θ̇ now uses your J."))
        return tuple(drawn)

    def readouts(self) -> tuple[Read, ...]:
        v_pred, v_meas, how = self.velocities()
        J, whose = self.jacobian(self.q)
        gap = float(np.linalg.norm(v_pred - v_meas))
        speed_pred, speed_meas = float(np.linalg.norm(v_pred)), float(np.linalg.norm(v_meas))
        pred, meas = (
            fmt_vector(v) if self.prediction.revealed else HIDDEN for v in (v_pred, v_meas)
        )
        return (
            Readout.matrix(
                "J",
                f"J at θ ({whose})",
                J,
                value=float(np.linalg.det(J)),
                rows=("ẋ", "ẏ"),
                cols=("θ1", "θ2"),
            ),  # fmt: skip
            Readout("v_pred", "J·θ̇ [m/s]", speed_pred, pred),
            Readout("v_meas", f"v measured, {how} [m/s]", speed_meas, meas),
            Readout("gap", "‖J·θ̇ − v‖ [m/s]", gap, fmt(gap)),
        )


LESSON = Jacobian2Dof
