"""The standard panel every lesson shows: the velocity ellipse/ellipsoid at the end effector
and readouts of det J, μ, κ, σ and rank; and the small drawing helpers it uses (the scene is
3-D: planar vectors and matrices are drawn at z = 0)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from jacobian_tutor.lessons.analysis import Analysis, analyze, ellipse_points
from jacobian_tutor.lessons.framework.formatting import fmt
from jacobian_tutor.lessons.framework.view import Ellipsoid, Overlay, Plot, Polyline, Readout
from jacobian_tutor.lessons.robots import Robot
from jacobian_tutor.lessons.types import Array, Color


@dataclass(frozen=True)
class Panel:
    """What :meth:`lessons.framework.base.Lesson.panel` adds to every view, before the
    lesson's own overlays, readouts and plots."""

    overlays: tuple[Overlay, ...] = ()
    readouts: tuple[Readout, ...] = ()
    plots: tuple[Plot, ...] = ()


PANEL_QUANTITIES = ("ellipse", "det", "mu", "kappa", "sigma", "rank")
"""What the standard panel can show: the velocity ellipse(oid) and the readouts of det J, μ,
κ, σ and rank (the σ/μ plot goes with ``sigma``, its μ curve with ``mu``)."""


def introduced(panel: Panel, shows: tuple[str, ...]) -> Panel:
    """``panel`` with only the quantities in ``shows`` (names from :data:`PANEL_QUANTITIES`):
    the guided path shows a quantity only once a lesson has introduced it."""
    unknown = set(shows) - set(PANEL_QUANTITIES)
    if unknown:
        raise ValueError(f"unknown panel quantities {sorted(unknown)}; use {PANEL_QUANTITIES}")
    keep = set(shows) | ({"ellipsoid_scale"} if "ellipse" in shows else set())
    overlays = tuple(o for o in panel.overlays if o.name != "ellipsoid" or "ellipse" in shows)
    plots = []
    for plot in panel.plots:
        if plot.name != "sigma":
            plots.append(plot)
        elif "sigma" in shows:
            series = tuple(s for s in plot.series if s.label != "μ" or "mu" in shows)
            title = plot.title if "mu" in shows else "Singular values"
            plots.append(replace(plot, series=series, title=title))
    readouts = tuple(r for r in panel.readouts if r.name in keep)
    return Panel(overlays=overlays, readouts=readouts, plots=tuple(plots))


def nice_floor(x: float) -> float:
    """The largest 1, 2 or 5 × 10^k not above ``x`` (> 0): a scale a person can read."""
    base = 10.0 ** math.floor(math.log10(x))
    return next(m * base for m in (5.0, 2.0, 1.0) if m * base <= x * 1.000001)


def fit_scale(robot: Robot, sigma_max: float, share: float = 0.2) -> float:
    """Metres drawn per unit of a spatial arm's ellipsoid: a round number that makes a
    semi-axis of ``sigma_max`` at most ``share`` of the arm's reach, so the ellipsoid never
    hides the robot (1 for planar arms: the ellipse is in the arm's own units)."""
    if robot.planar or not (math.isfinite(sigma_max) and sigma_max > 0):
        return 1.0
    reach = max(0.4, float(np.linalg.norm(robot.fk(robot.neutral())[:3, 3])))
    return min(1.0, nice_floor(share * reach / sigma_max))


def ellipsoid_scale(robot: Robot) -> float:
    """Drawing scale of the velocity ellipsoid (metres drawn per m/s at ‖θ̇‖ = 1 rad/s).

    1 for planar arms (the ellipse is in the arm's own units); for spatial arms the
    :func:`fit_scale` of σ_max of J_v at the home posture (the UR5 and the Panda: 0.1),
    stated in the panel ("1 m/s drawn as 0.1 m").
    """
    if robot.planar:
        return 1.0
    key = (robot.name, robot.link_lengths)  # a robot's geometry: the same scale always
    if key not in _SCALES:
        J_v = robot.task_jacobian(robot.neutral())[:3]
        _SCALES[key] = fit_scale(robot, float(np.linalg.svd(J_v, compute_uv=False)[0]))
    return _SCALES[key]


_SCALES: dict[tuple[str, tuple[float, ...]], float] = {}  # ellipsoid_scale per geometry


def standard_panel(
    robot: Robot, q: Array, a: Analysis | None = None, readouts: bool = True
) -> tuple[Ellipsoid, tuple[Readout, ...]]:
    """The panel every lesson shows: the velocity ellipse/ellipsoid at the end effector (of
    the translational Jacobian) and readouts of det J, μ, κ, σ and rank.

    Args:
        readouts: False: the ellipsoid only (a frame whose panel texts are not due).

    Returns:
        ``(ellipsoid, readouts)``.
    """
    p = robot.posture(q)  # J, the pose and the analyses once per posture
    J = p.task_jacobian
    a_full = a if a is not None else p.analysis
    if robot.planar:  # the task Jacobian is already the (vx, vy) rows: one SVD serves both
        a_v = a_full
    else:
        a_v = p.memo("velocity_analysis", lambda: analyze(J[:3]))
    scale = ellipsoid_scale(robot)
    ellipsoid = Ellipsoid("ellipsoid", p.T[:3, 3].copy(), pad33(scale * a_v.ellipsoid_axes))
    if not readouts:
        return ellipsoid, ()
    read = []
    if scale != 1.0:
        text = f"1 m/s drawn as {scale:g} m"
        read.append(Readout("ellipsoid_scale", "ellipsoid scale", scale, text))
    if J.shape[0] == J.shape[1]:
        det = float(np.linalg.det(J))
        read.append(Readout("det", "det J", det, fmt(det)))
    read += [
        Readout("mu", "μ = √det(JJᵀ)", a_full.manipulability, fmt(a_full.manipulability)),
        Readout("kappa", "κ = σmax/σmin", a_full.condition_number, fmt(a_full.condition_number)),
        Readout(
            "sigma",
            "σ",
            float(a_full.singular_values[-1]),
            ", ".join(fmt(s) for s in a_full.singular_values),
        ),
        Readout("rank", "rank J", float(a_full.rank), f"{a_full.rank} of {J.shape[0]}"),
    ]
    return ellipsoid, tuple(read)


REACH_COLOR: Color = (0.4, 0.4, 0.4)


def workspace_circles(lengths: tuple[float, ...]) -> tuple[Polyline, ...]:
    """A planar arm's workspace boundary about the base: the circle of radius Σ lᵢ
    (``reach_outer``) and, for two links of unequal length, the inner one of radius
    |l1 − l2| (``reach_inner``; the hole the folded arm cannot reach), at z = 0."""
    t = np.linspace(0.0, 2 * np.pi, 97)
    circle = np.column_stack([np.cos(t), np.sin(t), np.zeros_like(t)])
    out = [Polyline("reach_outer", float(sum(lengths)) * circle, REACH_COLOR, 1.5)]
    if len(lengths) == 2 and abs(lengths[0] - lengths[1]) > 1e-9:
        inner = abs(lengths[0] - lengths[1]) * circle
        out.append(Polyline("reach_inner", inner, REACH_COLOR))
    return tuple(out)


def ellipse_polyline(name: str, axes: Array, center: Array, color: Color) -> Polyline:
    """An ellipse outline as a polyline (for 2-D ellipses drawn as curves)."""
    return Polyline(name, ellipse_points(axes, center), color)


def pad3(x: Array) -> Array:
    """A 2- or 3-vector as a world 3-vector (a planar vector (2,) at z = 0)."""
    x = np.asarray(x, dtype=float).ravel()
    return np.concatenate([x, np.zeros(3 - x.size)])


def pad33(A: Array) -> Array:
    """A (k, k) matrix, k ≤ 3, in the top-left corner of a (3, 3) zero matrix."""
    out = np.zeros((3, 3))
    out[: A.shape[0], : A.shape[1]] = A
    return out
