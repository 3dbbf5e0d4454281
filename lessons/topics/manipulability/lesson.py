r"""Lesson 5: singular values and the ellipse (Modern Robotics, Part 4 §4 and §6).

``J = U Σ Vᵀ`` maps the unit circle (sphere) of joint rates ``‖θ̇‖ = 1`` onto the velocity
ellipse (ellipsoid) with semi-axes ``σᵢ uᵢ``: joint rates along ``vᵢ`` move the end effector
along ``uᵢ`` at ``σᵢ`` times the rate. Two numbers summarise it:

.. math:: \mu = \sqrt{\det(J J^T)} = \prod_i \sigma_i, \qquad \kappa = \sigma_{max}/\sigma_{min}

The force ellipsoid ``{f : ‖Jᵀf‖ ≤ 1}`` is its dual, with semi-axes ``uᵢ / σᵢ``.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from jacobian_tutor.lessons.analysis import Analysis, analyze, ellipse_points, force_ellipsoid_axes
from jacobian_tutor.lessons.exercises import Mistake, MultipleChoice, Verdict, check_numbers
from jacobian_tutor.lessons.exercises.predict import half_unit
from jacobian_tutor.lessons.framework import (
    LIVE_T,
    Arrow,
    Button,
    Choice,
    Ellipsoid,
    History,
    Lesson,
    Panel,
    Polyline,
    Question,
    Readout,
    Slider,
    Task,
    Toggle,
    fmt,
    pad3,
)
from jacobian_tutor.lessons.framework.base import Drawn, Read
from jacobian_tutor.lessons.framework.history import LIVE_SPAN
from jacobian_tutor.lessons.framework.panel import fit_scale, pad33
from jacobian_tutor.lessons.topics.manipulability.planar_extremes import planar_extremes
from jacobian_tutor.lessons.types import Array

PARTS = ("translational (v)", "rotational (ω)")
JOINT_SCALE = 0.5  # metres drawn per rad/s in the joint-rate picture
FORCE_FLOOR = 0.25  # the force ellipsoid's 1/σ is capped at 1/FORCE_FLOOR = 4
KAPPA_CAP = 100.0  # κ above this is plotted at the cap
SPATIAL_KAPPA_TARGET = 1.5  # for J_v of the Panda / UR5 (best reachable ≈ 1.12 / 1.08)
MU_FRACTION = 0.98
FORCE_UNIT = "N (N·m for J_ω) per N·m"  # the force ellipsoid: hand force per joint torque
SIGMA_MIN_RANGE = (0.1, 2.0)  # a new round's posture: σmin in here (1/σmin from 0.5 to 10)
# Start postures where an exercise is not already solved (Planar3's home is near μ_max).
START = {"planar3": (0.4, 0.6, 0.4)}
BLUE, ORANGE, GREEN, GREY = (0.2, 0.45, 0.9), (0.95, 0.5, 0.1), (0.1, 0.6, 0.3), (0.4, 0.4, 0.4)
SHAPE_OPTIONS = (
    "(choose one)",
    "long along u_min, where the velocity ellipse is short",
    "long along u_max, like the velocity ellipse",
    "round, whatever the posture",
)
SHAPE_FEEDBACK = (
    "Pick an answer first.",
    "Right: its semi-axes are uᵢ/σᵢ, the velocity ellipse's directions with the lengths "
    "inverted: 1/σmin along u_min, where the hand moves slowest, and 1/σmax along u_max. "
    "Where the arm moves slowly it resists large forces; near a singularity it holds a load "
    "along u_min with almost no torque.",
    "Forces are dual to velocities, not alike: the force ellipsoid {f : ‖Jᵀf‖ ≤ 1} has "
    "semi-axes uᵢ/σᵢ, so it is short along u_max (1/σmax) and long along u_min (1/σmin).",
    "The joint torques are a unit ball, the same in every direction, but the hand force they "
    "hold, f with ‖Jᵀf‖ ≤ 1, goes through J: semi-axes uᵢ/σᵢ, long along u_min (1/σmin).",
)
#: "How does the force ellipsoid compare with the velocity ellipsoid?" (one answer).
SHAPE_CHOICE = MultipleChoice(SHAPE_OPTIONS, SHAPE_FEEDBACK, right=1)


def _planar(lesson: Manipulability) -> bool:
    return lesson.robot.planar


def _spatial(lesson: Manipulability) -> bool:
    return not lesson.robot.planar


def _angles(q: Array) -> str:
    """``"θ2 = 90.0°, θ3 = …"``: the shape-setting angles of a planar posture."""
    return ", ".join(f"θ{i + 2} = {math.degrees(t):.1f}°" for i, t in enumerate(q[1:]))


def force_tolerance(s_min: float) -> float:
    """How far 1/σmin may be from 1/σ of σmin as the readout shows it (:func:`fmt`: three
    decimals, three significant digits below 0.001), plus 0.005: the screen is enough."""
    h = 0.0005 if s_min >= 1e-3 else float(half_unit(s_min)[0])
    return 0.005 + h / (s_min * (s_min - h))


class Manipulability(Lesson):
    """The SVD made visible: joint-rate circle → velocity ellipse, μ, κ, force ellipsoid."""

    id = "manipulability"
    title = "Singular values and the ellipse"
    goal = "See J = UΣVᵀ map the circle of joint rates onto the velocity ellipse; read μ and κ."
    robots = ("planar2", "planar3", "panda", "ur5")
    prerequisites = ("singularity-lock",)
    hand = True  # pose the arm by dragging its hand
    text = """
**Do:** move the joints and watch the unit circle of joint rates (left of the arm, drawn
0.5 m per rad/s) and its image, the velocity ellipse at the end effector. Turn the probe φ:
the joint rate θ̇ on the circle and its image Jθ̇ on the ellipse move together; put θ̇ on
**v1** and Jθ̇ lands on **σ1u1**, θ̇ = v2 lands on σ2u2 (J = UΣVᵀ). On the Planar3 arm the
probe turns on the great circle through v1 and v2 (θ̇ = cos φ·v1 + sin φ·v2: φ = 0° is v1,
90° is v2), and v3 spans the null space: Jv3 = 0.

**Notice:** μ = √det(JJᵀ) = σ1σ2⋯ is proportional to the ellipse's area (the ellipsoid's
volume); κ = σmax/σmin is how stretched it is, 1 for a circle and ∞ when it flattens into
a segment at a singularity.

**Predict first:** the **force ellipsoid** is the set of hand forces f the joints hold with
‖Jᵀf‖ ≤ 1 (unit joint torque). Under **Predict the force ellipse**: along which direction
is it long, compared with the velocity ellipse here? And from the σ readout, how long is
its longest half-axis at the posture you are in? Commit both; then the toggle shows it
(capped at 4). The exercises: make κ small, then μ maximal.

**Spatial arms:** choose the translational part J_v = J[:3] (m/s) or the rotational part
J_ω = J[3:] (rad/s); the readout "ellipsoid scale" says how many metres are drawn per
unit, chosen so the ellipsoid never hides the robot. The full 6×n J mixes m/s with rad/s, so its μ
and κ depend on the length unit: compare the readouts with v in m/s and in mm/s.
"""

    part = Choice("ellipsoid of", PARTS, then=lambda self: self._record_part(), when=_spatial)
    phi = Slider("probe θ̇ direction φ", 0.0, 360.0, 1.0, 0.0, "deg", when=_planar)
    force = Toggle("force ellipsoid (dual, after your prediction)")
    check_kappa = Button(
        "Check κ", group="exercises", check="kappa", then=lambda self: self._check_kappa()
    )
    check_mu = Button(
        "Check μ", group="exercises", check="mu", then=lambda self: self._check_mu(), when=_planar
    )
    kappa = Task(
        lambda self: f"{'κ' if self.robot.planar else 'κ of J_v'} < {self.kappa_target:.2f}"
    )
    mu = Task(f"μ at its maximum (≥ {MU_FRACTION:.0%})", when=_planar)
    force_shape = Question(
        "beside the velocity ellipse, the force ellipse is…", "Check the shape",
        "Predicted where the force ellipsoid is long", group="Predict the force ellipse",
        choice=SHAPE_CHOICE, hides=("force_ellipsoid",),
        reveal=lambda self: self._reveal_shape(),
    )  # fmt: skip
    force_axis = Question(
        "longest half-axis of the force ellipsoid here", "Check my prediction",
        "Predicted the force ellipsoid's longest half-axis",
        placeholder="a number", group="Predict the force ellipse",
        new_label="Predict again (new posture)", check="force_axis", field="force_axis_answer",
        judge=lambda self: self._check_force(), reveal=lambda self: self._reveal_force(),
        unit=FORCE_UNIT, expected=lambda self: 1 / self.sigma_min(),
        answer=lambda self: f"1/σmin = {1 / self.sigma_min():.3g}",
        hides=("force_ellipsoid",), situation=lambda self: self.new_posture(),
        inputs=("sigma_part",), formula=lambda self, sigma: 1 / sigma.min(),
    )  # fmt: skip

    def setup(self) -> None:
        self.mu_history = History(["μ"], span=LIVE_SPAN)
        self.kappa_history = History([f"κ (capped at {KAPPA_CAP:g})"], span=LIVE_SPAN)
        self.joint_center = np.array([-(sum(self.robot.link_lengths) + 1.0), 0.0, 0.0])
        if self.robot.planar:
            self.kappa_min, self.q_kappa, self.mu_max, self.q_mu = planar_extremes(
                self.robot.link_lengths
            )
            self.kappa_target = math.ceil(100 * 1.025 * self.kappa_min) / 100
        else:
            self.kappa_target = SPATIAL_KAPPA_TARGET
        self.force_q: Array | None = None  # the posture of the last committed prediction
        if self.robot.name in START:  # the σ/μ history starts there
            self.sigma_history.clear()
            self.set_joints(START[self.robot.name])  # samples the μ and κ plots (posed)
        else:
            self._record_part()

    # -- inputs ---------------------------------------------------------------------------
    def posed(self) -> None:
        """Add a sample to the μ and κ plots."""
        self._record_part()

    def reset(self) -> None:
        """Back to the lesson's start posture."""
        self.set_joints(START.get(self.robot.name, self.robot.neutral()))

    # -- math -----------------------------------------------------------------------------
    def part_jacobian(self) -> Array:
        """The Jacobian drawn: (2, n) for planar arms, else J_v = J[:3] or J_ω = J[3:] (3, n)
        of ``robot.jacobian`` (rows [v; ω], world axes)."""
        return self.robot_part_jacobian(self.q)

    def part_scale(self) -> float:
        """Metres drawn per m/s (J_v) or per rad/s (J_ω): a round scale that keeps the
        ellipsoid of the home posture within 0.2 of the arm's reach (1 on planar arms)."""
        if self.robot.planar:
            return 1.0
        J = self.robot.task_jacobian(self.robot.neutral())
        J_part = J[:3] if self.part == PARTS[0] else J[3:]
        return fit_scale(self.robot, float(np.linalg.svd(J_part, compute_uv=False)[0]))

    def _record_part(self) -> None:
        a = analyze(self.part_jacobian())
        t = self.now()
        self.mu_history.add(t, {"μ": a.manipulability})
        self.kappa_history.add(
            t, {self.kappa_history.labels[0]: min(a.condition_number, KAPPA_CAP)}
        )

    def _check_kappa(self) -> None:
        J = self.robot.task_jacobian(self.q)
        kappa = analyze(J if self.robot.planar else J[:3]).condition_number
        target = self.kappa_target
        if kappa < target:
            msg = f"κ = {kappa:.3f} < {target:.2f}: the ellipse is nearly a circle."
            if self.robot.planar:
                msg += f" The best is κ = {self.kappa_min:.3f} at {_angles(self.q_kappa)}."
        else:
            gap = "∞" if math.isinf(kappa) else f"{kappa - target:.2f}"
            msg = (
                f"κ = {fmt(kappa)} is {gap} above the target {target:.2f}. Make the ellipse "
                "rounder: which joints change its shape, and which only turn it?"
            )
        self.pass_check("kappa", kappa < target, msg)

    def sigma_min(self) -> float:
        """σmin of the drawn J (0 at a singularity)."""
        return float(analyze(self.part_jacobian()).singular_values[-1])

    def force_mistakes(self) -> tuple[Mistake, ...]:
        """The usual wrong half-axes: σmax, σmin, 1/σmax of the drawn J."""
        sigma = analyze(self.part_jacobian()).singular_values
        s_min, s_max = float(sigma[-1]), float(sigma[0])
        return (
            Mistake(s_max, "σmax is the velocity ellipse's longest half-axis; the force "
                    "ellipsoid's half-axes are uᵢ/σᵢ: the inverse."),
            Mistake(s_min, "σmin is the velocity ellipse's shortest half-axis; the force "
                    "ellipsoid is long where that one is short: 1/σmin."),
            Mistake(1 / s_max, "1/σmax is the force ellipsoid's shortest half-axis (along "
                    "u_max, where the arm moves fast)."),
        )  # fmt: skip

    def _check_force(self) -> Verdict:
        """The longest force half-axis 1/σ_min of the drawn J, within what 1/σ of the σ as
        the readout shows it (:func:`force_tolerance`) gives."""
        s_min = self.sigma_min()
        moved = self.force_q is None or not np.allclose(self.force_q, self.q, atol=1e-3)
        if not moved:
            return Verdict("invalid", "You saw the answer at this posture: move the arm first.")
        if s_min < 1e-6:
            return Verdict("invalid", "At a singularity σmin = 0: the force ellipsoid is "
                           "infinitely long along u_min. Move off it first.")  # fmt: skip
        answer, atol = self.force_axis.answer, force_tolerance(s_min)
        mistakes = self.force_mistakes()
        return check_numbers(answer, 1 / s_min, atol=atol, rtol=0.03, mistakes=mistakes)

    def new_posture(self) -> None:
        """A new round's posture: random, σmin of the drawn J in :data:`SIGMA_MIN_RANGE` and
        1/σmin told apart from each usual mistake (three times the tolerance away)."""
        rng = self.force_axis.rng()
        lo, hi = SIGMA_MIN_RANGE
        for _ in range(200):
            q = self.robot.random_configuration(rng)
            if self.force_q is not None and np.allclose(q, self.force_q, atol=1e-3):
                continue
            sigma = analyze(self.robot_part_jacobian(q)).singular_values
            s_min = float(sigma[-1])
            if not lo <= s_min <= hi:
                continue
            tol = force_tolerance(s_min) + 0.03 / s_min
            if all(abs(m - 1 / s_min) > 3 * tol for m in (sigma[0], s_min, 1 / sigma[0])):
                self.set_joints(q)
                return
        self.set_joints(self.robot.clamp(self.q + 0.3))  # not reached in practice

    def robot_part_jacobian(self, q: Array) -> Array:
        """:meth:`part_jacobian` at posture ``q``."""
        J = self.robot.task_jacobian(q)
        if self.robot.planar:
            return J
        return J[:3] if self.part == PARTS[0] else J[3:]

    def _reveal_force(self) -> str:
        """Committed: the force ellipsoid is drawn, and predicting again needs a new posture."""
        s_min = float(analyze(self.part_jacobian()).singular_values[-1])
        self.force_q = self.q.copy()
        drawn = self._draw_force()
        return (
            f" 1/σmin = 1/{s_min:.3g} = {1 / s_min:.3g}: the force ellipsoid's longest "
            f"half-axis. {drawn} Press «Predict again (new posture)» to predict at another "
            "posture."
        )

    def _reveal_shape(self) -> str:
        """Committed: the force ellipsoid is drawn once its half-axis is predicted too."""
        return f" {self._draw_force()}"

    def _draw_force(self) -> str:
        """Switch the force ellipsoid on once both its predictions are committed; say so."""
        if not (self.force_axis.revealed and self.force_shape.revealed):
            which = "its shape" if self.force_axis.revealed else "its longest half-axis"
            return f"Predict {which} too and the force ellipsoid is drawn (orange)."
        self.force = True
        return (
            "The force ellipsoid is now drawn (orange); ‖Jᵀf‖ = 1 on it: a force along "
            "u_min needs the least torque."
        )

    def _check_mu(self) -> None:
        mu = analyze(self.robot.task_jacobian(self.q)).manipulability
        ok = mu >= MU_FRACTION * self.mu_max
        if ok:
            where = _angles(self.q_mu)
            msg = f"μ = {mu:.3f} ≥ {MU_FRACTION:.0%} of μ_max = {self.mu_max:.3f} (at {where}"
            if self.robot.nq == 2:
                msg += " or its mirror: μ = l1·l2·|sin θ2| is largest at θ2 = ±90°, μ_max = l1·l2"
            msg += ")."
        else:
            msg = (
                f"μ = {mu:.3f} is {mu / self.mu_max:.0%} of the largest μ this arm can reach; "
                f"get to {MU_FRACTION:.0%}. Make the ellipse as big in area as you can."
            )
        self.pass_check("mu", ok, msg)

    # -- output ---------------------------------------------------------------------------
    def draw(self) -> tuple[Drawn, ...]:
        """Velocity ellipse(oid) with σᵢuᵢ, optional force ellipsoid, planar joint circle."""
        a = analyze(self.part_jacobian())
        p = self.robot.task_point(self.q)  # (3,)
        s = self.part_scale()
        m = a.U.shape[0]
        out: list[Drawn] = [Ellipsoid("velocity_ellipsoid", p, s * pad33(a.ellipsoid_axes))]
        for i in range(m):
            axis, k = s * pad3(a.ellipsoid_axes[:, i]), i + 1
            out.append(Arrow(f"sigma{k}_u{k}", p, axis, BLUE, f"σ{k}u{k}"))
        if self.force and self.force_axis.revealed and self.force_shape.revealed:
            F = s * force_ellipsoid_axes(a, FORCE_FLOOR)  # (m, m), columns uᵢ/σᵢ
            out.append(Ellipsoid("force_ellipsoid", p, pad33(F), ORANGE, 0.3))
            if self.robot.planar:
                out.append(Polyline("force_ellipse", ellipse_points(F, p), ORANGE))
        if self.robot.planar:
            out += self._joint_space(a, p)
        return tuple(out)

    def _joint_space(self, a: Analysis, p: Array) -> list[Drawn]:
        """The unit circle (sphere) of joint rates with v1..vn, and the probe θ̇ ↦ Jθ̇."""
        n, c, r = self.robot.nq, self.joint_center, JOINT_SCALE
        out: list[Drawn] = [Polyline("velocity_ellipse", ellipse_points(a.ellipsoid_axes, p), BLUE)]
        if n == 2:
            out.append(Polyline("joint_circle", ellipse_points(r * np.eye(2), c), GREY))
        else:
            out.append(Ellipsoid("joint_sphere", c, r * np.eye(3), GREY, 0.15))
        V = a.Vt.T  # (n, n), columns vᵢ
        out += [Arrow(f"v{i + 1}", c, r * pad3(V[:, i]), GREEN, f"v{i + 1}") for i in range(n)]
        qdot = self.probe()
        out.append(Arrow("probe_qdot", c, r * pad3(qdot), ORANGE, "θ̇"))
        out.append(Arrow("probe_v", p, pad3(self.part_jacobian() @ qdot), ORANGE, "Jθ̇"))
        return out

    def probe(self) -> Array:
        """The probe joint rate (n,), ‖θ̇‖ = 1 rad/s: θ̇ = (cos φ, sin φ) on a 2-joint arm;
        with more joints θ̇ = cos φ·v1 + sin φ·v2, on the circle through the right singular
        vectors of the two nonzero σ (a fixed (cos φ, sin φ, 0) could reach neither)."""
        c, s = math.cos(math.radians(self.phi)), math.sin(math.radians(self.phi))
        if self.robot.nq == 2:
            return np.array([c, s])
        V = analyze(self.part_jacobian()).Vt.T  # (n, n), columns vᵢ
        return c * V[:, 0] + s * V[:, 1]

    def readouts(self) -> tuple[Read, ...]:
        """Probe speed (planar); μ, κ of the part and of the full J in mm/s (spatial); the
        plots of μ and κ of the drawn Jacobian over time."""
        sigma = analyze(self.part_jacobian()).singular_values
        sym = "J" if self.robot.planar else "J_v" if self.part == PARTS[0] else "J_ω"
        sigma_text = ", ".join(fmt(float(x)) for x in sigma)
        drawn = Readout("sigma_part", f"σ of {sym} (drawn)", float(sigma[-1]), sigma_text)
        if self.robot.planar:
            speed = float(np.linalg.norm(self.part_jacobian() @ self.probe()))
            probe = Readout("probe", "‖Jθ̇‖ of the probe (‖θ̇‖ = 1)", speed, f"{fmt(speed)} m/s")
            return probe, drawn, *self.history_plots()
        J_m = self.robot.task_jacobian(self.q)  # (6, n), rows [v; ω], v in m/s
        J_mm = J_m * np.array([1e3] * 3 + [1.0] * 3)[:, None]  # v rows in mm/s
        unit = "1 m/s" if self.part == PARTS[0] else "1 rad/s"
        scale = self.part_scale()
        out: list[Read] = [
            drawn,
            Readout("part_scale", f"{sym} ellipsoid scale", scale, f"{unit} drawn as {scale:g} m"),
        ]
        parts = {"part": (f"of {sym}", self.part_jacobian()), "m": ("of J, v in m/s", J_m),
                 "mm": ("of J, v in mm/s", J_mm)}  # fmt: skip
        for key, (what, J) in parts.items():
            a = analyze(J)
            mu, kappa = a.manipulability, a.condition_number
            out += [Readout(f"mu_{key}", f"μ {what}", mu, fmt(mu)),
                    Readout(f"kappa_{key}", f"κ {what}", kappa, fmt(kappa))]  # fmt: skip
        return (*out, *self.history_plots())

    def history_plots(self) -> tuple[Read, ...]:
        """μ and κ of the drawn Jacobian over time (the title names it, as the readouts do)."""
        sym = "J" if self.robot.planar else "J_v" if self.part == PARTS[0] else "J_ω"
        return (
            self.mu_history.plot("mu", f"μ of {sym} = √det(JJᵀ)", LIVE_T, [BLUE]),
            self.kappa_history.plot("kappa", f"κ of {sym} = σmax/σmin", LIVE_T, [ORANGE]),
        )

    def panel(self) -> Panel:
        """The standard readouts and plot; this lesson draws its own ellipse(oid) (and states
        its own scale)."""
        panel = super().panel()
        readouts = tuple(r for r in panel.readouts if r.name != "ellipsoid_scale")
        return replace(panel, overlays=(), readouts=readouts)


LESSON = Manipulability
