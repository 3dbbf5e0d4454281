r"""Lesson 7: the columns of J are screw axes (Modern Robotics, Part 4 §7).

Column i of the space Jacobian ``J_s`` (rows ``[ω; v]``, world frame) is the screw axis of
joint i at ``q``. For a revolute joint ``‖ω‖ = 1`` and ``v = −ω × r`` for any point r on the
axis, so the axis is the line through

.. math:: r_0 = \frac{\omega \times v}{\|\omega\|^2} \quad \text{(its point closest to the
          origin)} \quad \text{along } \omega.

The body Jacobian ``J_b`` holds the same axes in the end-effector frame:
:math:`J_s = \mathrm{Ad}_{T_{world\_ee}} J_b`. The axes become linearly dependent exactly
where ``J_s`` loses rank.
"""

from __future__ import annotations

import numpy as np

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises import Mistake, MultipleChoice, Verdict, check_numbers
from jacobian_tutor.lessons.expr import parse
from jacobian_tutor.lessons.framework import (
    Arrow,
    Button,
    Choice,
    Lesson,
    Message,
    Panel,
    Points,
    Polyline,
    Question,
    Readout,
    fmt,
    fmt_vector,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.formatting import matrix_table
from jacobian_tutor.lessons.framework.panel import introduced
from jacobian_tutor.lessons.framework.question import short
from jacobian_tutor.lessons.types import Array

FRAMES = ("space J_s", "body J_b")
PICK = "choose…"
QUIZ_LATER = "Which joints' axes, at the singular posture? (Predict above first.)"
RANK_LATER = (
    "Predict first what happens to the axes (under Predict the singular posture): the "
    "singular values the rank is counted from are shown once you commit."
)
PANDA_ELBOW_Q4 = -0.46700242365301164  # q4 where Panda's joints 2, 4, 6 lie in one line
# 1-based joints of the screw-axis prediction: round 0 the first; later rounds drawn per student
# from the round's generator, odd rounds from the second half, even from the first (a new round
# never asks the same joint again); planar3 has two joints to ask, in turn
SCREW_JOINTS = {"ur5": (2, 4, 5, 6, 3), "panda": (2, 4, 5, 7, 3), "planar3": (2, 3)}
BLUE, RED, BLACK = np.array([0.2, 0.45, 0.9]), np.array([0.9, 0.1, 0.1]), (0.1, 0.1, 0.1)
# robot: (question, options, answer, why)
QUIZ: dict[str, tuple[str, tuple[str, ...], str, str]] = {
    "ur5": (
        "At the wrist singularity (q5 = 0), which joints' axes become parallel?",
        (PICK, "1 and 5", "4 and 6", "5 and 6", "1 and 4"),
        "4 and 6",
        "axis 6 swings parallel to axis 4 (and so to 2 and 3, always parallel to 4). Parallel "
        "axes share ω, so together they span fewer twist directions than there are of them "
        "(the rank exercise asks how many J_s has left).",
    ),
    "panda": (
        "In the elbow singularity, which joints' axes are parallel and in one plane?",
        (PICK, "1 and 3", "2, 4 and 6", "5 and 7", "1, 3 and 5"),
        "2, 4 and 6",
        "with q3 = q5 = 0 axes 2, 4 and 6 are parallel; at q4 ≈ -26.8° shoulder, elbow and "
        "wrist line up and the three axes lie in one plane: they span only 2 twist directions.",
    ),
    "planar3": (
        "Stretched (q2 = q3 = 0), why does J_s lose rank?",
        (PICK, "two axes intersect", "the parallel axes lie in one plane", "an axis is vertical"),
        "the parallel axes lie in one plane",
        "the three (always parallel) axes pass through collinear points, so they lie in one "
        "plane: one of them is a combination of the other two (the rank exercise asks what "
        "that leaves).",
    ),
}


#: What happens to the axes at the posture "go to a singular posture" reaches (the choice's
#: options; {full} is the rank of J_s away from singularities, 6 or 3 for the planar arm).
ALIGN_OPTIONS = (
    "(choose one)",
    "some axes line up and become linearly dependent: rank J_s drops from {full} to "
    "{lost}, σ_min → 0",
    "the axes stay independent: rank J_s stays {full}, σ_min only gets smaller",
    "every axis parallel to another stops counting: the rank drops by one for each of them",
    "one column of J_s becomes zero: that joint no longer moves the hand",
)
ALIGN_FEEDBACK = (
    "Pick an answer first.",
    "Right: at the singular posture one axis becomes a combination of others (the red "
    "ones, weighted by v_min): the columns span one twist direction fewer, rank J_s = "
    "{lost}, and the smallest singular value is 0 (to rounding).",
    "A singular posture is exactly where they stop being independent: one axis there is a "
    "combination of the others, so the rank drops by one, to {lost}, and σ_min reaches 0 "
    "(not just smaller).",
    "Parallel is not dependent: parallel axes through different points are different "
    "screws (the same ω, different v = −ω × r). Only one new dependence appears: the rank "
    "drops by one, to {lost}.",
    "No column of J_s can be zero for a revolute joint: its ω is a unit vector. The "
    "columns stay, but one becomes a combination of the others: the rank drops by one, "
    "to {lost}.",
)
#: What shows σ_min → 0 (the panel's σ readout and plot, κ, μ, the flattened ellipsoid; the
#: UR5's det J, the product of its σ, goes with σ: see ScrewAxes.panel).
ALIGN_HIDES = ("sigma", "sigma_min_sel", "kappa", "mu", "ellipsoid")


def adjoint(T: Array) -> Array:
    r"""``Ad_T`` (6, 6) acting on twists ``[ω; v]`` (Modern Robotics' order).

    .. math:: \mathrm{Ad}_T = \begin{bmatrix} R & 0 \\ [p] R & R \end{bmatrix}
    """
    R, p = T[:3, :3], T[:3, 3]
    p_hat = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    return np.block([[R, np.zeros((3, 3))], [p_hat @ R, R]])


def screw_axis_line(S: Array) -> tuple[Array, Array]:
    r"""The line of a screw ``S = [ω; v]`` (6,): ``(r_0, ω̂)``, r_0 = ω × v / ‖ω‖².

    r_0 is the axis point closest to the origin (``v = −ω × r + hω``: the pitch term drops out
    of ω × v). A pure translation (ω = 0) gives the line through the origin along v̂.
    """
    w, v = S[:3], S[3:]
    ww = float(w @ w)
    if ww < 1e-18:
        return np.zeros(3), v / max(float(np.linalg.norm(v)), 1e-12)
    return np.cross(w, v) / ww, w / np.sqrt(ww)


def weakest_combination(J: Array) -> Array:
    """The joint-rate combination v_min (n,) that J (m, n) maps to the least motion.

    Full rank: the right singular vector of σ_k, k = min(m, n). Rank-deficient: the sparsest
    unit vector (least 1-norm, scanned on a circle when the deficient space is 2-D, e.g. the
    Panda's self-motion plus its singular direction) in the span of the right singular
    vectors beyond the rank: the fewest joints whose axes are linearly dependent.
    """
    a = analyze(J)
    k = min(J.shape)
    B = a.Vt[a.rank :] if a.rank < k else a.Vt[k - 1 : k]  # (d, n), orthonormal rows
    if B.shape[0] == 2:
        t = np.linspace(0.0, np.pi, 721)
        X = np.outer(np.cos(t), B[0]) + np.outer(np.sin(t), B[1])  # (721, n), unit rows
        return X[int(np.argmin(np.abs(X).sum(1)))]
    return B[-1]


def _table(J: Array, rows: tuple[str, ...], title: str, hide: int | None = None) -> str:
    """A markdown table of J (6, n) with the given row labels; column ``hide`` (0-based)
    shown as ``?``."""
    cols = tuple(f"θ{j + 1}" for j in range(J.shape[1]))
    return title + "\n\n" + matrix_table(J, "+.3f", rows=rows, cols=cols, hidden_col=hide)


def quiz_choice(robot: str) -> MultipleChoice:
    """The quiz of ``robot``: its options, "Right: …" for the answer, a hint for the rest."""
    _, options, answer, why = QUIZ[robot]
    wrong = "Not those. Go to the singular posture and look at the red axes: which are parallel?"
    feedback = tuple(
        "Choose an answer first." if o == PICK else f"Right: {why}" if o == answer else wrong
        for o in options
    )
    return MultipleChoice(options, feedback, right=options.index(answer))


def align_choice(full: int) -> MultipleChoice:
    """The axes prediction for an arm whose J_s has rank ``full`` away from singularities."""

    def fill(text: str) -> str:
        return text.format(full=full, lost=full - 1)

    return MultipleChoice(
        tuple(map(fill, ALIGN_OPTIONS)), tuple(map(fill, ALIGN_FEEDBACK)), right=1
    )


class ScrewAxes(Lesson):
    """Each column of J_s drawn as the joint's axis; rank and σ_min as the axes align."""

    id = "screw-axes"
    title = "The columns of J are screw axes"
    goal = "See each Jacobian column as a joint axis, and what a singular posture does to them."
    robots = ("ur5", "panda", "planar3")
    own_arm = False  # its quiz (which axes align) is written per robot
    prerequisites = ("manipulability",)
    hand = True  # pose the arm by dragging its hand
    text = """
**Predict first:** under **Predict the singular posture**, choose what happens to the
joint axes at the posture **go to a singular posture** reaches (committing takes the arm
there). Under **Predict a screw axis** the tutor names a joint at the home
posture, its axis direction ω and a point q on the axis. Build its screw axis
S_i = (ω; v) with v = −ω × q and type the six numbers (Modern Robotics' order, ω first).
Column i of the Jacobian tables shows `?` until you commit; then the arm goes home and
column i of J_s is your S_i.

**Do:** move the joints. Each column S_i = [ω; v] of the space Jacobian J_s is drawn as a
line through r = ω × v / ‖ω‖² along ω (arrow **S_i**): it runs through joint i (black dot)
along its axis. Press **go to a singular posture**.

**Notice:** the axes are coloured by their weight in v_min, the joint-rate combination of
the smallest singular value: red axes carry most of it. Watch σ_min and the rank at the
singular posture, and which axes are red there. Switch to the **body** Jacobian J_b: its
numbers change (they are the axes seen from the end-effector frame, drawn back in world
with T_world_ee), the lines do not: J_s = Ad_T J_b. The rank is the same; σ differ,
because Ad_T mixes ω into v.

**Row order:** J_s here is Modern Robotics' [ω; v]. Pinocchio's `robot.jacobian` is
[v; ω] (LOCAL_WORLD_ALIGNED, at the end effector: v = v_s + ω × p_ee); pinocchio's WORLD
Jacobian is J_s with its two 3-row blocks swapped. Compare the two tables.
"""

    frame = Choice("Jacobian", FRAMES)
    singular = Button(
        "go to a singular posture", then=lambda self: self.set_joints(self.singular_posture())
    )
    align = Question(
        "At the posture 'go to a singular posture' reaches, the joint screw axes (the "
        "columns of J_s)…",
        "Check my prediction", "predicted what happens to the axes at a singular posture",
        group="Predict the singular posture", choice=lambda self: self.align_choice(),
        hides=ALIGN_HIDES, reveal=lambda self: self.reveal_align(),
        situation=lambda self: self.set_joints(self.robot.neutral()),  # home: full rank
    )  # fmt: skip
    quiz = Question(
        lambda self: QUIZ[self.robot.name][0] if self.align.revealed else QUIZ_LATER,
        "Check", "named the joints of the singular posture",
        choice=lambda self: quiz_choice(self.robot.name), check="quiz", field="quiz",
        retry=True,
    )  # fmt: skip
    rank = Question(
        "rank of J_s here?", "Check rank", "rank of J_s", placeholder="an integer",
        check="rank", field="rank_answer", retry=True, judge=lambda self: self.judge_rank(),
    )  # fmt: skip
    screw = Question(
        lambda self: f"S_{self.screw_joint()} at home = (ω; v), {self.screw_task()}",
        "Check my prediction", "built a screw axis S_i = (ω; −ω × q) by hand",
        placeholder="6 numbers: ω_x, ω_y, ω_z, v_x, v_y, v_z", group="Predict a screw axis",
        new_label="New joint", check="screw", field="screw_answer",
        judge=lambda self: self.judge_screw(), reveal=lambda self: self.reveal_screw(),
        unit="ω rad/s; v m/s, per rad/s", expected=lambda self: self.screw_case()[2],
        answer=lambda self: f"S_{self.screw_joint()} = {short(self.screw_case()[2])}",
    )  # fmt: skip

    def align_choice(self) -> MultipleChoice:
        """The axes prediction for this arm (J_s of rank 6, or 3 for the planar arm)."""
        return align_choice(self.generic_rank())

    def reveal_align(self) -> str:
        """Committed: the arm goes to the singular posture; the σ readouts are shown."""
        self.set_joints(self.singular_posture())
        return " The arm is at the singular posture now and σ_min is shown."

    def singular_posture(self) -> Array:
        """The current q moved to a singularity: UR5 q5 = 0 (wrist); Panda q3 = q5 = 0,
        q4 = PANDA_ELBOW_Q4 (elbow); Planar3 q2 = q3 = 0 (stretched)."""
        q = self.q.copy()
        if self.robot.name == "ur5":
            q[4] = 0.0
        elif self.robot.name == "panda":
            q[2], q[3], q[4] = 0.0, PANDA_ELBOW_Q4, 0.0
        else:
            q[1:] = 0.0
        return q

    def screw_joint(self) -> int:
        """This round's joint (1-based): :data:`SCREW_JOINTS`' first in round 0, then drawn
        per student from the round's generator, odd rounds from the list's second half and
        even ones from its first (with two joints: in turn)."""
        joints = SCREW_JOINTS[self.robot.name]
        r = self.screw.round
        if r == 0 or len(joints) <= 2:
            return joints[r % len(joints)]
        cut = len(joints) // 2
        half = joints[cut:] if r % 2 else joints[:cut]
        return int(half[int(self.screw.rng().integers(len(half)))])

    def screw_case(self) -> tuple[Array, Array, Array]:
        """``(ω, q, S)`` of this round's joint at home: ω (3,) and q (3,) rounded as shown,
        S = (ω; −ω × q) (6,) from them."""
        i = self.screw_joint() - 1
        home = self.robot.neutral()
        w = np.round(self.robot.space_jacobian(home)[:3, i], 3) + 0.0  # (3,)
        q = np.round(self.robot.joint_poses(home)[i][:3, 3], 3) + 0.0  # (3,) joint origin
        return w, q, np.concatenate([w, -np.cross(w, q)])

    def screw_task(self) -> str:
        """``ω = (0, 1, 0), q = (0.392, 0.016, 0.514) m``."""
        w, q, _ = self.screw_case()
        return f"ω = {short(w)}, q = {short(q)} m"

    def judge_screw(self) -> Verdict:
        """The typed S_i against (ω; −ω × q)."""
        w, q, S_i = self.screw_case()
        mistakes = (
            Mistake(np.concatenate([w, np.cross(w, q)]), "The sign of v: v = −ω × q (= q × ω), "
                    "the velocity of the point at the origin when the joint turns at 1 rad/s."),
            Mistake(np.concatenate([S_i[3:], w]), "Rows swapped: Modern Robotics' S is "
                    "(ω; v), ω first; pinocchio's Jacobians put v first."),
            Mistake(np.concatenate([w, q]), "v is not the point q: v = −ω × q."),
        )  # fmt: skip
        return check_numbers(self.screw.answer, S_i, atol=0.003, mistakes=mistakes)

    def reveal_screw(self) -> str:
        """Committed: the arm goes home and the tables show column i of J_s."""
        self.set_joints(self.robot.neutral())
        return (
            f" S_{self.screw_joint()} = {short(self.screw_case()[2])}: the arm is at home and "
            f"the tables are shown; column {self.screw_joint()} of J_s is this S_i (within "
            "the rounding of ω and q)."
        )

    def judge_rank(self) -> Verdict:
        """The typed rank of J_s here; asked once the axes prediction is committed (its
        verdict, like the σ it is counted from, would answer that prediction)."""
        if not self.align.revealed:
            return Verdict("invalid", RANK_LATER)
        a = analyze(self.robot.space_jacobian(self.q))
        try:
            value = float(parse(self.rank.answer, variables={}).evaluate({}))
        except InputError as exc:
            return Verdict("invalid", f"Could not read your answer: {exc}.")
        sigma = ", ".join(fmt(s) for s in a.singular_values)
        if value == a.rank:
            full = self.generic_rank()
            lost = full - a.rank
            reach = f"this arm's axes span at most {full} of the 6 twist directions" + (
                " (parallel axes: ω_z, v_x, v_y only)" if self.robot.planar else ""
            )
            here = "none of them is lost here" if lost <= 0 else f"{lost} of them lost here"
            msg = f"Yes: rank J_s = {a.rank} independent axes; {reach}, {here}."
        elif not value.is_integer():
            msg = "A rank is a whole number: the number of independent columns."
        else:
            msg = (f"Not {value:g}. The singular values of J_s are {sigma}; count those above "
                   f"the tolerance {a.tol:.0e} (or the independent axes).")  # fmt: skip
        return Verdict("correct" if value == a.rank else "wrong", msg)

    def generic_rank(self) -> int:
        """The largest rank of J_s over postures (at seeded random ones): what this arm's
        axes can span at all (6 for the UR5 and Panda, 3 for the planar arm)."""
        rng = np.random.default_rng(0)
        lo, hi = (
            np.nan_to_num(self.robot.lower, nan=-np.pi),
            np.nan_to_num(self.robot.upper, nan=np.pi),
        )
        lo, hi = np.clip(lo, -np.pi, np.pi), np.clip(hi, -np.pi, np.pi)
        qs = rng.uniform(lo, hi, size=(5, self.robot.nq))
        return max(analyze(self.robot.space_jacobian(q)).rank for q in qs)

    # -- output ---------------------------------------------------------------------------
    def screws_world(self) -> Array:
        """The drawn screws (6, n) in world, ``[ω; v]``: J_s, or Ad_T_world_ee · J_b."""
        if self.frame == FRAMES[0]:
            return self.robot.space_jacobian(self.q)
        return adjoint(self.robot.fk(self.q)) @ self.robot.body_jacobian(self.q)

    def _selected(self) -> Array:
        """The chosen Jacobian (6, n), ``[ω; v]``: J_s, or J_b with its numbers in the EE frame."""
        if self.frame == FRAMES[0]:
            return self.robot.space_jacobian(self.q)
        return self.robot.body_jacobian(self.q)

    def weights(self) -> Array:
        """|v_min| (n,) scaled to max 1: each joint's share in the weakest combination."""
        v_min = np.abs(weakest_combination(self._selected()))
        return v_min / max(float(v_min.max()), 1e-12)

    def draw(self) -> tuple[Drawn, ...]:
        """Per joint: the axis line and the ω arrow S_i; joint origins; the EE frame (body);
        the two Jacobian tables (MR's [ω; v], pinocchio's [v; ω]) as messages."""
        half = 1.0 if self.robot.planar else 1.2
        arrow = 0.3 if self.robot.planar else 0.15
        out: list[Drawn] = []
        for i, (S, w) in enumerate(zip(self.screws_world().T, self.weights(), strict=True)):
            r0, w_hat = screw_axis_line(S)
            c = (1 - w) * BLUE + w * RED
            color = (float(c[0]), float(c[1]), float(c[2]))
            line = np.stack([r0 - half * w_hat, r0 + half * w_hat])  # (2, 3)
            out.append(Polyline(f"axis{i + 1}", line, color))
            out.append(Arrow(f"S{i + 1}", r0, arrow * w_hat, color, f"S{i + 1}"))
        origins = np.array([T[:3, 3] for T in self.robot.joint_poses(self.q)])  # (n, 3)
        out.append(Points("joint_origins", origins, BLACK))
        if self.frame == FRAMES[1]:
            T = self.robot.fk(self.q)
            for k, axis in enumerate("xyz"):
                rgb = (float(k == 0), float(k == 1), float(k == 2))
                out.append(Arrow(f"ee_{axis}", T[:3, 3], 0.1 * T[:3, k], rgb, f"{axis}_ee"))
        return (*out, *self.tables())

    def readouts(self) -> tuple[Read, ...]:
        """Rank, σ_min and v_min of the chosen Jacobian, and the two conversion checks."""
        J = self._selected()
        sym = "J_s" if self.frame == FRAMES[0] else "J_b"
        a = analyze(J)
        v_min, sigma_min = weakest_combination(J), float(a.singular_values[-1])
        J_s, T = self.robot.space_jacobian(self.q), self.robot.fk(self.q)
        ad = float(np.abs(adjoint(T) @ self.robot.body_jacobian(self.q) - J_s).max())
        J_pin = self.robot.jacobian(self.q)  # (6, n), [v; ω] at p_ee, world axes
        v_ee = J_s[3:] + np.cross(J_s[:3].T, T[:3, 3]).T  # v_s + ω × p_ee, (3, n)
        lwa = float(np.abs(J_pin - np.vstack([v_ee, J_s[:3]])).max())
        rank = (  # the rank exercise's answer: shown once the student has found it
            (Readout("rank_sel", f"rank {sym}", float(a.rank), f"{a.rank} of {min(J.shape)}"),)
            if self.passed.get("rank")
            else ()
        )
        return (
            *rank,
            Readout("sigma_min_sel", f"σ_min({sym})", sigma_min, fmt(sigma_min)),
            Readout("v_min", "v_min (weakest joint combination)", 0.0, fmt_vector(v_min, "+.2f")),
            Readout("ad_check", "max |Ad_T J_b − J_s|", ad, f"{ad:.1e}"),
            Readout("lwa_check", "max |J_pin − [v_s + ω×p_ee; ω]|", lwa, f"{lwa:.1e}"),
        )

    def panel(self) -> Panel:
        """The panel's rank readout would answer the rank exercise: it joins the panel once
        the student has found the rank (σ stay: counting those above the tolerance is how);
        σ, κ, μ, det and the ellipsoid wait for the axes prediction (they show σ_min → 0
        there)."""
        hidden = self.hidden()  # the σ readouts wait for the axes prediction
        shown = tuple(
            x
            for x in self.panel_shows
            if (x != "rank" or self.passed.get("rank"))
            and x not in hidden
            and (x != "ellipse" or "ellipsoid" not in hidden)
            and (x != "det" or "sigma" not in hidden)
        )
        return introduced(super().panel(), shown)

    def tables(self) -> tuple[Message, ...]:
        """The two Jacobian tables (MR's [ω; v], pinocchio's [v; ω])."""
        mr = ("ω_x", "ω_y", "ω_z", "v_x", "v_y", "v_z")
        sym = "J_s (world)" if self.frame == FRAMES[0] else "J_b (end-effector frame)"
        hide = None if self.screw.revealed else self.screw_joint() - 1  # the predicted S_i
        ours = _table(self._selected(), mr, f"**{sym}**, Modern Robotics [ω; v]", hide)
        theirs = _table(self.robot.jacobian(self.q), (*mr[3:], *mr[:3]),
                        "**robot.jacobian**, pinocchio [v; ω] at p_ee", hide)  # fmt: skip
        return (Message("info", ours), Message("info", theirs))


LESSON = ScrewAxes
