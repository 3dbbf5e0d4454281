r"""The λ test of lesson ``velocity-control``: damped least squares through a singularity.

A deterministic, headless run of the 2-link arm (l1 = 1.0 m, l2 = 0.8 m) under DLS,
:math:`\dot\theta = J^T(JJ^T + \lambda^2 I)^{-1}\nu`: the target slides out along a ray
through the stretched singularity and back. Too little damping λ asks for joint rates
beyond the limit near the singularity; too much makes the arm lag behind the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.control import dls_rates
from jacobian_tutor.lessons.types import Array

# The test: planar2 (1.0, 0.8 m); the target slides at 0.2 m/s along a ray from r = 1.2 m
# out to 1.9 m (0.1 m outside the workspace) and back; Kp = 3/s plus feed-forward.
TRIAL_DT, TRIAL_KP, TRIAL_LIMIT = 0.01, 3.0, 4.0  # s, 1/s, rad/s
TRIAL_ERR, TRIAL_FINAL_ERR, TRIAL_MARGIN = 0.08, 0.01, 0.3  # m


@dataclass(frozen=True)
class TrialResult:
    """The headless test of DLS with damping λ: samples and the verdict."""

    t: Array  # (k,) s
    rate: Array  # (k,) commanded ‖θ̇‖, rad/s
    error: Array  # (k,) ‖p_target − p‖, m
    max_rate: float
    max_error: float  # while the target is TRIAL_MARGIN inside the workspace
    final_error: float
    fast_ok: bool
    track_ok: bool


def dls_trial(damping: float) -> TrialResult:
    r"""Drive the 2-link arm with DLS through the stretched singularity and back.

    :math:`\dot\theta = J^T(JJ^T + \lambda^2 I)^{-1}(\dot p_d + K_p(p_d - p))`, Euler steps of
    ``TRIAL_DT``; deterministic. Passes if max ‖θ̇‖ ≤ ``TRIAL_LIMIT`` and the error stays
    ≤ ``TRIAL_ERR`` while the target is ``TRIAL_MARGIN`` inside, ≤ ``TRIAL_FINAL_ERR`` at the end.
    """
    l1, l2, phi, r0, r1, speed = 1.0, 0.8, 0.6, 1.2, 1.9, 0.2
    u = np.array([math.cos(phi), math.sin(phi)])  # (2,) direction of the ray
    t_out = (r1 - r0) / speed
    t = np.arange(0.0, 1.0 + 2 * t_out + 1.5, TRIAL_DT)  # hold 1 s, out, back, hold 1.5 s
    s = np.clip(t - 1.0, 0.0, 2 * t_out)
    r = r0 + speed * np.minimum(s, 2 * t_out - s)  # (k,) target radius
    r_dot = speed * np.where((t > 1.0) & (s < t_out), 1.0, 0.0)
    r_dot -= speed * np.where((s >= t_out) & (s < 2 * t_out), 1.0, 0.0)
    c2 = (r0**2 - l1**2 - l2**2) / (2 * l1 * l2)
    q = np.array([phi - math.atan2(l2 * math.sqrt(1 - c2**2), l1 + l2 * c2), math.acos(c2)])
    rate, error = np.zeros(t.size), np.zeros(t.size)
    for k in range(t.size):
        e = r[k] * u - planar2.fk(q, l1, l2)  # (2,)
        qdot = dls_rates(planar2.jacobian(q, l1, l2), r_dot[k] * u + TRIAL_KP * e, damping)
        rate[k], error[k] = np.linalg.norm(qdot), np.linalg.norm(e)
        q = q + qdot * TRIAL_DT
    inside = r <= l1 + l2 - TRIAL_MARGIN
    max_error = float(error[inside].max())
    final = float(error[-1])
    fast_ok = bool(rate.max() <= TRIAL_LIMIT)
    track_ok = max_error <= TRIAL_ERR and final <= TRIAL_FINAL_ERR
    return TrialResult(t, rate, error, float(rate.max()), max_error, final, fast_ok, track_ok)


def trial_feedback(res: TrialResult, damping: float) -> str:
    """Plain-language verdict on a :class:`TrialResult`: which criterion failed, and why."""
    parts = [f"Passed with λ = {damping:g}." if res.fast_ok and res.track_ok else "Failed."]
    if not res.fast_ok:
        peak = 1 / (2 * damping) if damping > 0 else math.inf
        parts.append(f"Too fast: too little damping; σ/(σ²+λ²) peaks at 1/(2λ) = {peak:.3g}.")
        parts.append("Increase λ.")
    if not res.track_ok:
        parts.append("Too slow: too much damping; σ/(σ²+λ²) ≪ 1/σ, the arm lags; decrease λ.")
    parts.append(
        f"Max ‖θ̇‖ {res.max_rate:.3g} rad/s (limit {TRIAL_LIMIT:g}); max lag "
        f"{100 * res.max_error:.1f} cm (limit {100 * TRIAL_ERR:g}); final error "
        f"{100 * res.final_error:.2f} cm (limit {100 * TRIAL_FINAL_ERR:g})."
    )
    return " ".join(parts)
