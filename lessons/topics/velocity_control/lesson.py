r"""Lesson ``velocity-control``: inverse vs pseudoinverse vs damped least squares vs transpose.

Every arm runs :math:`\nu = K_p (p_{target} - p)`, :math:`\dot\theta = J^{\#}\nu` with its own
:math:`J^{\#}`: :math:`J^{-1}`, :math:`J^{+} = J^T (J J^T)^{-1}`, :math:`J^T`, or damped least
squares :math:`J^T (J J^T + \lambda^2 I)^{-1}` (the student's arm). Along a direction of
singular value σ these apply 1/σ (inverse, pinv) and σ/(σ² + λ²) ≤ 1/(2λ) (DLS).
"""

from __future__ import annotations

import math

import numpy as np

from jacobian_tutor.lessons.control import (
    dls_gain,
    dls_rates,
    inverse_rates,
    pinv_rates,
    transpose_rates,
)
from jacobian_tutor.lessons.errors import SingularJacobianError
from jacobian_tutor.lessons.exercises import Mistake, Verdict, check_numbers
from jacobian_tutor.lessons.framework import (
    RUN_T,
    SIM_T,
    ArmView,
    Button,
    History,
    Lesson,
    Message,
    Plot,
    Question,
    Readout,
    Series,
    Slider,
    Task,
    Toggle,
    fmt,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.panel import workspace_circles
from jacobian_tutor.lessons.framework.view import TargetSpec
from jacobian_tutor.lessons.robots import planar_pose
from jacobian_tutor.lessons.topics.velocity_control.dls_trial import (
    TRIAL_LIMIT,
    TrialResult,
    dls_trial,
    trial_feedback,
)
from jacobian_tutor.lessons.topics.velocity_control.predictions import near_choice
from jacobian_tutor.lessons.types import Array

COLORS = {
    "dls": (0.85, 0.55, 0.2),
    "inverse": (0.85, 0.15, 0.15),
    "pinv": (0.55, 0.3, 0.8),
    "transpose": (0.45, 0.45, 0.45),
}
METHODS = ("dls", "inverse", "pinv", "transpose")  # "dls" is the student's arm
FREEZE_SIGMA = 0.02  # the inverse ghost gives up (SingularJacobianError) below this σ_min
SUBSTEP = 0.01  # s: integration step inside one tick
SIGMA_GRID = np.linspace(0.05, 2.0, 120)  # x axis of the gain plot
# λ (m) of the DLS-peak prediction: round 0 the first; later rounds drawn from the student's
# generator, odd rounds from the high half, even ones from the low (a new round never repeats λ)
PEAK_LAMBDAS = (0.1, (0.05, 0.1, 0.15, 0.2), (0.25, 0.3, 0.4, 0.5))
_UNBOUNDED = ("inf", "∞", "infinite", "infinity", "unbounded")


#: What shows the commanded ‖θ̇‖ near the singularity: each arm's rate, their plot and the
#: gain on u_min now (the frozen ghosts' and the out-of-reach notes, drawn only at times,
#: wait for a commit in ``_notes``).
NEAR_SHOWN = (*(f"rate_{m}" for m in METHODS), "rates", "gain_now")
NEAR_SHOWN_NO_INVERSE = tuple(n for n in NEAR_SHOWN if n != "rate_inverse")  # J not square
PINV_BLOWUP = 10.0  # J⁺ "fails" (no inverse ghost) when it asks for 10× the speed limit
C, G = "Control", "Ghosts"  # control groups


class VelocityControl(Lesson):
    """Ghost arms, one per method, chase one target; the student's arm runs DLS."""

    id = "velocity-control"
    title = "Inverse vs pseudoinverse vs damped least squares"
    goal = "Predict what J⁻¹, J⁺ and damped least squares ask of the joints near a singularity."
    robots = ("planar2", "planar3")
    prerequisites = ("jacobian-2dof", "singularity-lock", "manipulability")  # σ: the SVD
    plot_clock = SIM_T  # the σ/μ history too: one clock beside the run's plots
    substep = SUBSTEP  # a loaded server gives whole substeps (app.pacing)
    shared_checks = frozenset({"test"})  # the test always runs the 2-link arm
    text = r"""
Every arm runs the same closed loop toward the target: **ν = Kp (p_target − p)** and
**θ̇ = J# ν**, with J# = J⁻¹ (red ghost, square J only), J⁺ = Jᵀ(JJᵀ)⁻¹ (purple), Jᵀ
(grey) or damped least squares **Jᵀ(JJᵀ + λ²I)⁻¹** (your arm).

**Predict first.** Dragged out of the reachable circle, the arms stretch toward the
target and σmin → 0. What will the commanded ‖θ̇‖ of the undamped ghosts and of your DLS
arm do then? Answer under **Predict near the singularity** before you drag: the ‖θ̇‖
plot and readouts, the gain on u_min and the ghosts' notes appear once you commit.

**Do.** Drag the target around, then out of the reachable circle, and compare the ‖θ̇‖
plot with your prediction (the red ghost gives up, frozen, when σmin < 0.02).
The plots show the *commanded* ‖θ̇‖ (never clipped). With **Saturate** on, each arm is moved
at most at the speed limit, as real actuators are: the direction of θ̇ is kept, its size
clipped, so a saturated arm falls behind instead of moving wildly.

**Predict the peak.** Along a direction of singular value σ the inverse applies 1/σ;
DLS applies σ/(σ² + λ²). Under **Predict the DLS peak**: for the λ given, at
which σ is the DLS gain largest, and how large is it (rad/s per m/s)? Commit, and the gain
plot appears: 1/σ for the inverse, σ/(σ²+λ²) for DLS; the spike is your arm's σmin now.

**Test.** Pick λ and press **Run the test**: a 2-link arm follows a target that slides
out through the stretched singularity (10 cm beyond reach) and back. It passes if ‖θ̇‖
never exceeds 4 rad/s and the tip stays within 8 cm of the target while the target is at
least 30 cm inside, ending within 1 cm. Too little λ is too fast; too much is too slow.
"""

    kp = Slider("Gain Kp", 0.5, 10.0, 0.1, 3.0, "1/s", group=C)
    # λ starts at 0.01, which fails the test ("too fast"): the student chooses λ.
    damping = Slider("Damping λ", 0.0, 2.0, 0.001, 0.01, "m", group=C)
    qdot_max = Slider("Joint speed limit ‖θ̇‖", 0.5, 20.0, 0.1, 4.0, "rad/s", group=C)
    saturate = Toggle("Saturate: clip ‖θ̇‖ at the limit", True, group=C)
    run = Toggle("Run the controllers", True, group=C)
    # The student's arm runs DLS; the inverse exists only for a square J.
    show_inverse = Toggle("Show inverse", True, group=G, when=lambda self: self.robot.nq == 2)
    show_pinv = Toggle("Show pinv", True, group=G)
    show_transpose = Toggle("Show transpose", True, group=G)
    run_test = Button("Run the test", group="Test", check="test", then=lambda s: s._run_test())
    bounded = Task("Saw DLS stay bounded where the inverse (or J⁺) failed")
    test = Task("Chose a λ that passes the test")
    # What ‖θ̇‖ does near the singularity; the arm without an inverse ghost asks of J⁺ alone.
    near = Question(
        "Stretched toward a target out of reach (σmin → 0), the commanded ‖θ̇‖ of…",
        "Check my prediction", "Predicted what ‖θ̇‖ does near the singularity, J⁻¹/J⁺ vs DLS",
        group="Predict near the singularity", choice=near_choice(square=True),
        hides=NEAR_SHOWN, when=lambda self: self.robot.nq == 2,
    )  # fmt: skip
    near_pinv = Question(
        "Stretched toward a target out of reach (σmin → 0), the commanded ‖θ̇‖ of…",
        "Check my prediction", "Predicted what ‖θ̇‖ does near the singularity, J⁺ vs DLS",
        group="Predict near the singularity", choice=near_choice(square=False),
        hides=NEAR_SHOWN_NO_INVERSE, when=lambda self: self.robot.nq != 2,
    )  # fmt: skip
    dls_peak = Question(
        lambda self: f"λ = {self.peak_lambda():g} m: σ of the largest DLS gain, and that gain",
        "Check my prediction", "Predicted where DLS's gain peaks, and its size",
        placeholder="σ, gain (two numbers)", group="Predict the DLS peak",
        new_label="New numbers", check="dls_peak", field="dls_peak_answer",
        judge=lambda self: self._check_peak(), reveal=lambda self: self._reveal_peak(),
        unit="m, 1/m", hides=("gain",), expected=lambda self: self.dls_peak_values(),
        answer=lambda self: "(σ, gain) = ({:g}, {:.3g})".format(*self.dls_peak_values()),
    )  # fmt: skip

    def setup(self) -> None:
        square = self.robot.nq == 2
        self.methods = METHODS if square else tuple(m for m in METHODS if m != "inverse")
        self.p_target = self.robot.task_point(self.q)[:2].copy()  # (2,)
        self.t_sim = 0.0
        self.rate_hist = History(self.methods)
        self.err_hist = History(self.methods)
        self.trial: TrialResult | None = None
        self.messages: list[Message] = []
        self._restart()

    def _restart(self) -> None:
        """Every ghost back at the student's arm; nothing frozen."""
        self.qs = {m: self.q.copy() for m in self.methods}
        self.cmd = {m: np.zeros(self.robot.nq) for m in self.methods}
        self.frozen: dict[str, str] = {}
        self.peak = dict.fromkeys(self.methods, 0.0)  # largest commanded ‖θ̇‖ since then

    def shown(self, method: str) -> bool:
        """Whether ``method``'s arm is drawn (the student's, DLS, always)."""
        return method == "dls" or bool(getattr(self, f"show_{method}"))

    def target_spec(self) -> TargetSpec:
        return TargetSpec(planar=True, scale=0.2)

    # -- inputs ---------------------------------------------------------------------------
    def _run_test(self) -> None:
        self.trial = dls_trial(self.damping)
        ok = self.trial.fast_ok and self.trial.track_ok
        self.pass_check("test", ok, trial_feedback(self.trial, self.damping))

    def peak_lambda(self) -> float:
        """This round's λ (m): :data:`PEAK_LAMBDAS`' first in round 0, then drawn per student
        from the round's generator, alternating between its low and high halves."""
        first, low, high = PEAK_LAMBDAS
        r = self.dls_peak.round
        if r == 0:
            return first
        half = high if r % 2 else low
        return float(half[int(self.dls_peak.rng().integers(len(half)))])

    def dls_peak_values(self) -> tuple[float, float]:
        """This round's (σ, gain) of the DLS gain's peak: (λ, 1/(2λ))."""
        lam = self.peak_lambda()
        return lam, 1 / (2 * lam)

    def _check_peak(self) -> Verdict:
        r"""The peak of σ/(σ² + λ²): at σ = λ, gain 1/(2λ)."""
        lam = self.peak_lambda()
        text = self.dls_peak.answer.strip().lower()
        if any(word in text for word in _UNBOUNDED):
            return Verdict("wrong", "DLS is bounded: the inverse's 1/σ is unbounded as σ → "
                           "0, but σ/(σ² + λ²) → 0 there.")  # fmt: skip
        else:
            mistakes = (
                Mistake((lam, 1 / lam), "The peak is at σ = λ, right, but there "
                        "σ/(σ² + λ²) = λ/(2λ²) = 1/(2λ), half of the inverse's 1/λ."),
                Mistake((0.0, 1 / lam), "At σ = 0 DLS gives 0, not 1/λ: σ/(σ² + λ²) vanishes "
                        "there, which is why it stops instead of exploding."),
                Mistake((lam, 1 / lam**2), "At σ = λ the gain is λ/(λ² + λ²) = 1/(2λ)."),
                Mistake((lam, lam / 2), "Upside down: the gain at σ = λ is 1/(2λ)."),
                Mistake((0.0, 1 / (2 * lam)), "That size is right, but it is reached at σ = λ: "
                        "at σ = 0 DLS gives 0."),
            )  # fmt: skip
            return check_numbers(
                self.dls_peak.answer,
                (lam, 1 / (2 * lam)),
                atol=0.002,
                rtol=0.02,
                mistakes=mistakes,
            )

    def _reveal_peak(self) -> str:
        """Committed: λ is set to this round's, so the gain plot shows the peak."""
        lam = self.damping = self.peak_lambda()
        return (
            f" d/dσ [σ/(σ² + λ²)] = (λ² − σ²)/(σ² + λ²)² = 0 at σ = λ = {lam:g}: the gain "
            f"there is 1/(2λ) = {1 / (2 * lam):.3g}, so ‖θ̇‖ ≤ ‖ν‖/(2λ). λ is set to "
            f"{lam:g}: the gain plot shows the peak."
        )

    def goal_moved(self, T_world_target: Array) -> None:
        """The target moved (only its x, y count; the base keeps it within 3× the reach)."""
        self.p_target = T_world_target[:2, 3].copy()
        self.frozen = {}  # every ghost tries again
        self.peak = dict.fromkeys(self.methods, 0.0)
        self._notes()

    def target(self) -> Array:
        return planar_pose(self.p_target)

    def posed(self) -> None:
        self._restart()
        self._notes()

    def reset(self) -> None:
        super().reset()
        self.p_target = self.robot.task_point(self.q)[:2].copy()

    def animating(self) -> bool:
        if not self.run:
            return False
        return any(
            m not in self.frozen
            and (float(np.linalg.norm(self.cmd[m])) > 1e-4 or self.error(m) > 1e-4)
            for m in self.methods
        )

    # -- the controllers ------------------------------------------------------------------
    def error(self, method: str) -> float:
        """Tracking error ‖p_target − p‖ (m) of one arm."""
        p = self.robot.posture(self.qs[method]).T[:2, 3]  # kept: asked several times a frame
        return float(np.linalg.norm(self.p_target - p))

    def rates(self, method: str, J: Array, nu: Array) -> Array:
        """θ̇ (n,) of one method for ν (2,); the inverse raises :class:`SingularJacobianError`
        when σ_min < ``FREEZE_SIGMA``."""
        if method == "inverse":
            return inverse_rates(J, nu, min_sigma=FREEZE_SIGMA)
        if method == "dls":
            return dls_rates(J, nu, self.damping)
        return pinv_rates(J, nu) if method == "pinv" else transpose_rates(J, nu)

    def step(self, dt: float) -> bool:
        """Every arm not frozen runs its controller for ``dt`` s (substeps of ``SUBSTEP``)."""
        if not self.run or dt == 0.0:
            return False
        n_sub = max(1, math.ceil(dt / SUBSTEP - 1e-9))
        for _ in range(n_sub):
            for m in self.methods:
                if m not in self.frozen:
                    self._step(m, dt / n_sub)
        self.q = self.qs["dls"].copy()
        self.t_sim += dt
        self.rate_hist.add(
            self.t_sim, {m: float(np.linalg.norm(self.cmd[m])) for m in self.methods}
        )
        self.err_hist.add(self.t_sim, {m: self.error(m) for m in self.methods})
        self._notes()
        return True

    def near_seen(self) -> bool:
        """Whether the student has committed what ‖θ̇‖ does near the singularity (in any
        round): the notes and the "bounded" verdict, which tell it, wait for that."""
        asked = self.near if self.robot.nq == 2 else self.near_pinv
        return asked.revealed or bool(asked.prediction.history)

    def _notes(self) -> None:
        """Messages and the "bounded" check, from the state (after the prediction)."""
        self.messages = []
        if not self.near_seen():
            return
        self.messages = [
            Message(
                "warning",
                f"{m} ghost frozen: {why}. Move the target or press Reset.",
                f"frozen_{m}",
            )
            for m, why in self.frozen.items()
        ]
        if float(np.linalg.norm(self.p_target)) > sum(self.robot.link_lengths):
            text = "The target is outside the workspace: DLS stops at the rim, rates bounded."
            self.messages.append(Message("info", text, "out_of_reach"))
        # "Failed": the inverse ghost froze; without an inverse (J not square) the
        # pseudoinverse asked for more than PINV_BLOWUP times the speed limit.
        if "inverse" in self.methods:
            failed, who = "inverse" in self.frozen, "J⁻¹ failed"
        else:
            pinv = self.peak["pinv"]
            failed = pinv > PINV_BLOWUP * self.qdot_max
            who = f"J⁺ asked for up to {fmt(pinv)} rad/s"
        if failed:
            dls, limit = self.peak["dls"], fmt(self.qdot_max)
            ok = dls <= self.qdot_max
            if ok:
                text = f"{who} while DLS never asked more than {fmt(dls)} rad/s (limit {limit})."
            else:
                text = (
                    f"{who}, but DLS also peaked at {fmt(dls)} rad/s, over the {limit} rad/s "
                    "limit: increase λ (DLS asks at most ‖ν‖/(2λ)) or lower Kp, then move "
                    "the target out again."
                )
            self.pass_check("bounded", ok, text)

    def _step(self, m: str, h: float) -> None:
        q = self.qs[m]
        p = self.robot.posture(q)  # the inverse ghost's was made by its last det check
        J = p.task_jacobian  # (2, n)
        nu = self.kp * (self.p_target - p.T[:2, 3])  # (2,)
        try:
            qdot = self.rates(m, J, nu)
        except SingularJacobianError as err:
            self.frozen[m] = f"J⁻¹ fails: σ_min = {err.sigma_min:.3f} < {FREEZE_SIGMA:g}"
            return
        self.cmd[m] = qdot
        speed = float(np.linalg.norm(qdot))
        self.peak[m] = max(self.peak[m], speed)
        if self.saturate and speed > self.qdot_max:
            qdot = qdot * (self.qdot_max / speed)
        q_next = self.robot.clamp(self.robot.integrate(q, qdot, h))
        if (
            m == "inverse"
            and np.linalg.det(self.robot.posture(q_next).task_jacobian) * np.linalg.det(J) < 0
        ):
            self.frozen[m] = "J⁻¹ fails: the next step would cross det J = 0"
            return
        self.qs[m] = q_next

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """The reachable circle the text names (the workspace boundary), the shown ghosts
        and the notes (frozen ghosts, a target out of reach)."""
        shown = [m for m in self.methods[1:] if self.shown(m)]
        ghosts = [ArmView(m, self.qs[m].copy(), COLORS[m], 0.5) for m in shown]
        return (*workspace_circles(self.robot.link_lengths), *ghosts, *self.messages)

    def readouts(self) -> tuple[Read, ...]:
        """The gain on u_min now, each arm's commanded ‖θ̇‖ and error; the plots."""
        s_min = self.current_analysis().sigma_min
        g_inv = 1 / s_min if s_min > 0 else math.inf
        g_dls = float(dls_gain(s_min, self.damping)) if s_min + self.damping > 0 else 0.0
        gains = f"{fmt(g_inv)} | {fmt(g_dls)}"  # σ_min itself is in the σ row above
        out: list[Read] = [Readout("gain_now", "gain on u_min: 1/σ | DLS", g_dls, gains)]
        for m in self.methods:
            rate = float(np.linalg.norm(self.cmd[m]))
            note = " (frozen)" if m in self.frozen else " (over the limit)" * (rate > self.qdot_max)
            out.append(Readout(f"rate_{m}", f"‖θ̇‖ {m} [rad/s]", rate, fmt(rate) + note))
            out.append(Readout(f"error_{m}", f"error {m} [m]", self.error(m), fmt(self.error(m))))
        out += [
            self._filtered(self.rate_hist, "rates", "Commanded ‖θ̇‖ [rad/s]"),
            self._filtered(self.err_hist, "errors", "Tracking error ‖p_target − p‖ [m]"),
        ]
        if self.dls_peak.revealed or self.passed.get("dls_peak"):
            out.append(self._gain_plot())
        if self.trial is not None:
            tr, k = self.trial, slice(None, None, 5)  # 1 in 5 samples: < 200 points
            series = (
                Series("‖θ̇‖ [rad/s]", tr.rate[k], COLORS["dls"]),
                Series(
                    "speed limit", np.full(tr.t[k].size, TRIAL_LIMIT), (0.8, 0.2, 0.2), fit=False
                ),
                Series("error [cm]", 100 * tr.error[k], (0.2, 0.4, 0.8)),
            )
            out.append(Plot("test", "Last test run", RUN_T, tr.t[k], series))
        return tuple(out)

    def _filtered(self, hist: History, name: str, title: str) -> Plot:
        """A history plot with the shown arms only (DLS, the student's arm, always)."""
        shown = [m for m in self.methods if self.shown(m)]
        label = {m: "dls (your arm)" if m == "dls" else m for m in shown}
        series = tuple(Series(label[m], np.array(hist.y[m]), COLORS[m]) for m in shown)
        return Plot(name, title, SIM_T, np.array(hist.x), series)

    def _gain_plot(self) -> Plot:
        """1/σ and σ/(σ²+λ²) over σ; a vertical spike (three equal x) marks σ_min now."""
        s_min = self.current_analysis().sigma_min
        s_mark = float(np.clip(s_min, SIGMA_GRID[0], SIGMA_GRID[-1]))
        i = int(np.searchsorted(SIGMA_GRID, s_mark))
        x = np.concatenate([SIGMA_GRID[:i], [s_mark] * 3, SIGMA_GRID[i:]])
        mark = np.zeros(x.size)
        mark[i + 1] = 1 / SIGMA_GRID[0]
        series = (
            Series("1/σ (inverse, pinv)", 1 / x, COLORS["inverse"], fit=False),
            Series(
                f"σ/(σ²+λ²) (DLS, λ = {self.damping:g})", dls_gain(x, self.damping), COLORS["dls"]
            ),
            Series("σ_min of your arm now", mark, (0.2, 0.2, 0.2), fit=False),
        )
        return Plot("gain", "Gain along a direction of singular value σ", "σ", x, series)


LESSON = VelocityControl
