r"""Lesson ``minimum-norm``: the pseudoinverse's two promises, tested by the student.

Seed 001 §2: :math:`\dot\theta = J^{+}\nu_d` is the minimum-norm solution of the
least-squares problem :math:`\min \lVert\dot\theta\rVert^2` subject to
:math:`J\dot\theta \approx \nu_d`. On the 3-link planar arm (J is 2×3) the student tries
other joint rates :math:`J^{+}\nu + N\dot\theta_0` (same tip velocity) and finds none
shorter; stretched (rank 1), no θ̇ at all reaches ν and :math:`J^{+}\nu` leaves the smallest
error :math:`\lVert(I - JJ^{+})\nu\rVert`.
"""

from __future__ import annotations

import math

import numpy as np

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.control import pinv_rates
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.exercises import Verdict
from jacobian_tutor.lessons.expr import parse_vector
from jacobian_tutor.lessons.framework import (
    Arrow,
    Button,
    Choice,
    Lesson,
    Message,
    Plot,
    Question,
    Readout,
    Series,
    Slider,
    Task,
    TextField,
    already_shown,
    fmt,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.colors import GREEN, ORANGE
from jacobian_tutor.lessons.topics.minimum_norm.least_squares import (
    best_residual,
    family_norm,
    null_direction,
    projected_rates,
    residual,
)
from jacobian_tutor.lessons.topics.minimum_norm.predictions import (
    SHAPE_CHOICE,
    judge_norm,
    judge_residual,
)
from jacobian_tutor.lessons.types import Array

S_PREDICT = 0.5  # rad/s: the null-space amount whose ‖θ̇‖ the student predicts
TRY_MODES = ("θ̇₀, projected: θ̇ = J⁺ν + Nθ̇₀", "θ̇ itself, as typed")
MAX_TRIES = 12
S_GRID = np.linspace(-1.0, 1.0, 81)
ARROW_SCALE = 2.0  # m drawn per m/s


class MinimumNorm(Lesson):
    """Try joint rates that give the same tip velocity; none is shorter than J⁺ν."""

    id = "minimum-norm"
    title = "Minimum norm and least squares"
    goal = "Find out for yourself that J⁺ν is the smallest θ̇ giving ν, and the best one when ν is out of reach."  # noqa: E501
    robots = ("planar3",)
    prerequisites = ("nullspace",)
    panel_shows = ("ellipse", "sigma", "kappa", "rank", "mu")  # as in nullspace
    hand = True  # drag the hand to pose the arm: J, J⁺ν and N change with the posture
    text = r"""
The tip is commanded a velocity **ν** (green arrow; the ν sliders). The 3-link arm has one
joint more than the tip's (x, y) needs, so infinitely many joint rates give the same ν:
**θ̇ = J⁺ν + N θ̇₀**, N = I − J⁺J, θ̇₀ anything. The orange arrow is Jθ̇ for the θ̇ you pick.

**Do.**
1. Move **s**: θ̇ = J⁺ν + s·n (n the unit null direction of J). The orange arrow stays on
   the green one. How does ‖θ̇‖ change with s? Predict it first (below); then the ‖θ̇‖
   readout and its curve over s show it.
2. Type a θ̇₀ of your own (3 numbers, rad/s) and submit it (**Check: try joint rates**):
   the tutor builds J⁺ν + Nθ̇₀ and compares its length with ‖J⁺ν‖. Try at least three.
   Can you beat J⁺ν?
   Switch the mode to "θ̇ itself" to try any θ̇ at all: then Jθ̇ misses ν, or is longer.
3. Press **stretch the arm**: now J has rank 1 and the tip cannot move along the arm.
   No θ̇ reaches ν any more; J⁺ν still gives the *least-squares* best,
   the smallest ‖Jθ̇ − ν‖.

**Predict, then verify.** Before you move s: is ‖θ̇‖ smallest, largest or the same at
s = 0, and how does it change either side? With ‖J⁺ν‖ from the panel, what will
‖J⁺ν + 0.5·n‖ be? Stretched: what is the smallest tip-velocity error any θ̇ can reach?
"""

    vx = Slider("ν_x", -0.5, 0.5, 0.01, 0.2, "m/s", group="command ν")
    vy = Slider("ν_y", -0.5, 0.5, 0.01, 0.3, "m/s", group="command ν")
    s = Slider("s: θ̇ = J⁺ν + s·n", -1.0, 1.0, 0.01, 0.0, "rad/s", group="command ν")
    stretch = Button(
        "stretch the arm (singular)", group="command ν",
        then=lambda self: self.set_joints([self.q[0], 0.0, 0.0]),
    )  # fmt: skip
    try_mode = Choice("your numbers are", TRY_MODES, group="try")
    try_text = TextField(
        "try joint rates", placeholder="e.g. 0.2, -0.1, 0.3", group="try", name="try"
    )
    check_try = Button(
        "Try these rates", group="try", check="tries", then=lambda self: self.try_rates()
    )
    tries_check = Task("tried three null-space motions: none shorter than J⁺ν", name="tries")
    shape = Question(
        "as s goes from −1 to 1 rad/s, ‖θ̇‖ = ‖J⁺ν + s·n‖…", "Check the shape",
        "predicted how ‖θ̇‖ changes along the null direction", choice=SHAPE_CHOICE,
        hides=("qdot", "qdot_norm", "family"),  # ‖θ̇‖ at each s, and its curve over s
    )  # fmt: skip
    # A round is a posture and ν (the stretched error: θ1 and ν), what the answer depends on.
    shifted_norm = Question(
        f"predict ‖J⁺ν + {S_PREDICT:g}·n‖", "Check the norm", f"predicted ‖J⁺ν + {S_PREDICT:g}·n‖",
        placeholder="rad/s", key=lambda self: self.settings(), name="norm",
        shown=already_shown(f"‖J⁺ν + {S_PREDICT:g}·n‖", "posture", "ν"),
        judge=lambda self: self.judge_norm(), unit="rad/s",
        expected=lambda self: self.shifted(), hides=("qdot", "qdot_norm", "tip_error", "family"),
        answer=lambda self: f"‖J⁺ν + {S_PREDICT:g}·n‖ = {fmt(self.shifted())} rad/s",
        situation=lambda self: self.new_nu(self.shifted_norm.rng()),
        inputs=("pinv_norm",), formula=lambda self, a: math.hypot(a[0], S_PREDICT),
    )  # fmt: skip
    least_error = Question(
        "stretched: smallest ‖Jθ̇ − ν‖", "Check the error",
        "predicted the least-squares error when stretched", placeholder="m/s",
        key=lambda self: (float(self.q[0]), *self.nu.tolist()), name="residual",
        shown=already_shown("The smallest error", "θ1", "ν"),
        judge=lambda self: self.judge_residual(), unit="m/s",
        expected=lambda self: self.lost_part(), hides=("best_error",),
        answer=lambda self: f"smallest ‖Jθ̇ − ν‖ = {fmt(self.lost_part())} m/s",
        situation=lambda self: self.new_stretched(),
    )  # fmt: skip

    def setup(self) -> None:
        self.tries: list[tuple[float, float, float, float]] = []  # ‖θ̇‖, ‖J⁺ν‖, err, best err
        self.last_try: Array | None = None  # (3,) θ̇ of the last try
        self.counted: list[Array] = []  # the distinct θ̇ of tries that hit ν, longer than J⁺ν

    @property
    def nu(self) -> Array:
        """ν (2,): the commanded tip velocity, m/s."""
        return np.array([self.vx, self.vy])

    def settings(self) -> tuple[float, ...]:
        """What both predicted numbers depend on: the posture and ν."""
        return (*self.q.tolist(), *self.nu.tolist())

    # -- the math at the current posture ------------------------------------------------
    def jacobian(self) -> Array:
        """J (2, 3): the tip's (vx, vy) rows."""
        return self.robot.task_jacobian(self.q)

    def qdot(self) -> Array:
        """θ̇ = J⁺ν + s·n (3,) for the slider s."""
        J = self.jacobian()
        n = null_direction(J)
        return pinv_rates(J, self.nu) + (self.s * n if n is not None else 0.0)

    # -- the activity and the exercises ---------------------------------------------------
    def try_rates(self) -> None:
        """The typed rates, projected (or as typed): compared with J⁺ν."""
        J = self.jacobian()
        try:
            numbers = parse_vector(self.try_text, self.robot.nq)
        except InputError as exc:
            self.pass_check("tries", False, f"Could not read your joint rates: {exc}.")
            return
        projected = self.try_mode == TRY_MODES[0]
        qdot, null_part = projected_rates(J, self.nu, numbers) if projected else (numbers, None)
        norm, norm_pinv = float(np.linalg.norm(qdot)), float(np.linalg.norm(pinv_rates(J, self.nu)))
        err, best = residual(J, qdot, self.nu), best_residual(J, self.nu)
        self.tries = [*self.tries, (norm, norm_pinv, err, best)][-MAX_TRIES:]
        self.last_try = qdot
        if projected:
            extra = float(np.linalg.norm(null_part)) if null_part is not None else 0.0
            verdict = (
                f"θ̇ = J⁺ν + Nθ̇₀ = ({', '.join(fmt(x) for x in qdot)}) rad/s gives the same tip "
                f"velocity (error {_small(err)} m/s). ‖θ̇‖ = {fmt(norm)} ≥ ‖J⁺ν‖ = "
                f"{fmt(norm_pinv)}: √({fmt(norm_pinv)}² + ‖Nθ̇₀‖²), ‖Nθ̇₀‖ = {fmt(extra)}."
            )
        elif err > best + 1e-9:
            verdict = (
                f"Your θ̇ misses ν: ‖Jθ̇ − ν‖ = {fmt(err)} m/s, J⁺ν's error is {fmt(best)}. "
                "J⁺ν is the least-squares solution: no θ̇ gets closer."
            )
        else:
            verdict = (
                f"Your θ̇ hits ν as well as J⁺ν does (error {_small(err)}), and ‖θ̇‖ = {fmt(norm)} "
                f"≥ ‖J⁺ν‖ = {fmt(norm_pinv)}: the difference is null-space motion."
            )
        longer = norm > norm_pinv * (1 + 1e-6) and err <= best + 1e-9
        repeated = any(np.allclose(qdot, c, atol=1e-6) for c in self.counted)
        if longer and not repeated:
            self.counted.append(qdot)
        shown = self.counted
        ok = len(shown) >= 3
        if ok:
            verdict += (
                f" {len(shown)} tries with the same tip velocity, none shorter than J⁺ν: "
                "it is the minimum-norm solution."
            )
        else:
            again = ", the same θ̇ again counts once" if longer and repeated else ""
            verdict += f" ({len(shown)} of 3 tries that hit ν and differ from J⁺ν so far{again}.)"
        self.pass_check("tries", ok, verdict)

    def shifted(self) -> float:
        """‖J⁺ν + s·n‖ for s = S_PREDICT: √(‖J⁺ν‖² + s²)."""
        return math.hypot(float(np.linalg.norm(pinv_rates(self.jacobian(), self.nu))), S_PREDICT)

    def stretched_split(self) -> tuple[float, float]:
        """``(lost, kept)`` of ν for the arm stretched at this θ1: its part along the arm
        (|u_minᵀν|, no θ̇ makes it) and the size of the rest."""
        a = analyze(self.robot.task_jacobian(np.array([self.q[0], 0.0, 0.0])))
        u_lost = a.lost_directions[:, 0]  # (2,) along the arm
        along = float(u_lost @ self.nu)
        return abs(along), float(np.linalg.norm(self.nu - along * u_lost))

    def lost_part(self) -> float:
        """The smallest ‖Jθ̇ − ν‖ stretched at this θ1 (the prediction's answer)."""
        return self.stretched_split()[0]

    def new_nu(self, rng: np.random.Generator) -> None:
        """Another ν for a new round: sliders' steps, ‖ν‖ ≥ 0.15 m/s."""
        while True:
            vx, vy = np.round(rng.uniform(-0.5, 0.5, 2), 2)
            if math.hypot(vx, vy) >= 0.15:
                break
        self.vx, self.vy = float(vx), float(vy)

    def new_stretched(self) -> None:
        """A new round of the stretched prediction: another ν (its part along the arm at
        least 0.05 m/s and 0.05 from the usual mistakes), the arm stretched where it is."""
        rng = self.least_error.rng()
        self.set_joints([self.q[0], 0.0, 0.0])
        for _ in range(100):
            self.new_nu(rng)
            lost, kept = self.stretched_split()
            if lost >= 0.05 and min(abs(lost - kept), math.hypot(lost, kept) - lost) >= 0.05:
                return

    def judge_norm(self) -> Verdict:
        """The prediction ‖J⁺ν + s·n‖ for s = S_PREDICT (:func:`.predictions.judge_norm`)."""
        a = float(np.linalg.norm(pinv_rates(self.jacobian(), self.nu)))
        return judge_norm(self.shifted_norm.answer, a, S_PREDICT)

    def judge_residual(self) -> Verdict:
        """The prediction min ‖Jθ̇ − ν‖ with the arm stretched at this θ1 (wherever the arm
        is now: 'stretch the arm' then shows it; :func:`.judge_residual`)."""
        lost, kept = self.stretched_split()
        return judge_residual(self.least_error.answer, lost, kept)

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """ν (green), Jθ̇ for the slider's θ̇ (orange), Jθ̇ of the last try (purple), and
        what to predict next (the answers appear once a prediction is made)."""
        tip = self.robot.task_point(self.q)
        J = self.jacobian()
        j_qdot = J @ self.qdot()  # (2,): equals ν unless the arm is singular
        label = "Jθ̇" if np.linalg.norm(j_qdot - self.nu) > 1e-6 else ""
        out: list[Drawn] = [
            Arrow("nu", tip, ARROW_SCALE * np.array([*self.nu, 0.0]), GREEN, "ν"),
            Arrow("j_qdot", tip, ARROW_SCALE * np.array([*j_qdot, 0.0]), ORANGE, label),
        ]
        if self.last_try is not None:
            v = ARROW_SCALE * np.array([*(J @ self.last_try), 0.0])
            out.append(Arrow("j_try", tip, v, (0.55, 0.3, 0.75), "J·(your try)"))
        if not (self.shape.revealed and self.shifted_norm.revealed):
            text = (
                f"Predict how ‖θ̇‖ changes with s and ‖J⁺ν + {S_PREDICT:g}·n‖ first "
                "(exercises): the ‖θ̇‖ readout and its plot appear once you have."
            )
            out.append(Message("info", text))
        elif not self.least_error.revealed and self.current_analysis().rank < 2:
            text = "Stretched: predict the smallest ‖Jθ̇ − ν‖ before the tutor shows it."
            out.append(Message("info", text))
        return tuple(out)

    def readouts(self) -> tuple[Read, ...]:
        """‖J⁺ν‖ and the tries; once predicted, θ̇ and ‖θ̇‖ for the slider s and the errors;
        the plots."""
        J = self.jacobian()
        a = float(np.linalg.norm(pinv_rates(J, self.nu)))
        lengths = ", ".join(fmt(t[0]) for t in self.tries[-5:]) or "none yet"
        out: list[Read] = [
            Readout("pinv_norm", "‖J⁺ν‖", a, f"{fmt(a)} rad/s"),
            Readout("arrow_scale", "arrows", ARROW_SCALE, f"1 m/s drawn as {ARROW_SCALE:g} m"),
            Readout("tries", "your tries: ‖θ̇‖", float(len(self.tries)), lengths),
        ]
        if self.shifted_norm.revealed:
            qdot = self.qdot()
            norm, err = float(np.linalg.norm(qdot)), residual(J, qdot, self.nu)
            text = ", ".join(fmt(x) for x in qdot) + " rad/s"
            out += [
                Readout("qdot", "θ̇ = J⁺ν + s·n", norm, text),
                Readout("qdot_norm", "‖θ̇‖ at this s", norm, f"{fmt(norm)} rad/s"),
                Readout("tip_error", "‖Jθ̇ − ν‖ at this s", err, f"{_small(err)} m/s"),
            ]
        if self.least_error.revealed:
            best = best_residual(J, self.nu)
            out.append(
                Readout("best_error", "smallest ‖Jθ̇ − ν‖ of any θ̇", best, f"{_small(best)} m/s")
            )
        return (*out, *self.plots())

    def plots(self) -> tuple[Plot, ...]:
        """‖J⁺ν + s·n‖ over s, and each try against J⁺ν."""
        a = float(np.linalg.norm(pinv_rates(self.jacobian(), self.nu)))
        family = Plot(
            "family",
            "‖θ̇‖ of θ̇ = J⁺ν + s·n: all give the same tip velocity",
            "s [rad/s]",
            S_GRID.copy(),
            (
                Series("‖J⁺ν + s·n‖", family_norm(a, S_GRID), ORANGE),
                Series("‖J⁺ν‖", np.full(S_GRID.size, a), GREEN),
            ),
        )
        shown = (family,) if self.shifted_norm.revealed else ()
        if not self.tries:
            return shown
        t = np.array(self.tries)  # (k, 4)
        x = np.arange(1.0, len(self.tries) + 1.0)
        tries = Plot(
            "tries",
            "your tries against J⁺ν",
            "try",
            x,
            (
                Series("‖θ̇‖ yours", t[:, 0], (0.55, 0.3, 0.75)),
                Series("‖J⁺ν‖", t[:, 1], GREEN),
                Series("‖Jθ̇ − ν‖ yours", t[:, 2], (0.8, 0.2, 0.2)),
                Series("‖JJ⁺ν − ν‖", t[:, 3], (0.5, 0.5, 0.5)),
            ),
        )
        return (*shown, tries)


def _small(x: float) -> str:
    """A residual for a person: round-off below 1e-9 shown as 0."""
    return fmt(x) if x > 1e-9 else "0 (< 1e-9)"


LESSON = MinimumNorm
