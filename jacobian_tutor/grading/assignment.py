"""The assignment's tests: the functions a student writes, checked against the lessons' math.

Each :class:`Test` names a function of the submission, its weight, and the calls made to it:
random poses and poses at or near a singularity (drawn from ``np.random.default_rng(seed)``),
each with the reference answer from :mod:`jacobian_tutor.lessons` (``planar2``, ``robots``,
``control``, ``analysis``) and the answers the usual mistakes give, so that a wrong answer is
named (:func:`jacobian_tutor.lessons.exercises.check_numbers` judges each one). The
conventions are those of ``examples/assignment.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.control import dls_rates, nullspace_projector, pinv_rates
from jacobian_tutor.lessons.exercises import Mistake
from jacobian_tutor.lessons.robots import load, planar_arm
from jacobian_tutor.lessons.types import Array

L1, L2 = 1.0, 0.8


@dataclass(frozen=True)
class Case:
    """One call: its arguments, the right answer, the usual mistakes, the pose in words."""

    args: tuple[object, ...]
    expected: Array
    mistakes: tuple[Mistake, ...]
    where: str
    singular: bool = False


@dataclass(frozen=True)
class Test:
    """A function of the submission and its calls; ``weight`` points, shared by the calls."""

    name: str
    function: str
    weight: float
    cases: tuple[Case, ...]
    rtol: float = 1e-6
    atol: float = 1e-6


def _deg(q: Array) -> str:
    return "θ = (" + ", ".join(f"{np.degrees(x):.4g}°" for x in q) + ")"


def _poses_2dof(rng: np.random.Generator, n_random: int) -> list[tuple[Array, bool]]:
    """Random 2-DOF poses, then stretched, folded and nearly so (θ2 → 0, θ2 → π)."""
    poses = [(rng.uniform(-np.pi, np.pi, 2), False) for _ in range(n_random)]
    t1 = rng.uniform(-np.pi, np.pi, 4)
    for t, t2 in zip(t1, (0.0, np.pi, 1e-3, np.pi - 1e-3), strict=True):
        poses.append((np.array([t, t2]), abs(np.sin(t2)) < 1e-9))
    return poses


def _jacobian_2dof(rng: np.random.Generator) -> Test:
    cases = []
    for q, singular in _poses_2dof(rng, 8):
        J = planar2.jacobian(q, L1, L2)
        J_col1_twice = np.column_stack([J[:, 0], J[:, 0]])
        J_deg = planar2.jacobian(np.radians(q), L1, L2)
        mistakes = (
            Mistake(
                -J, "Every sign is flipped: the derivative of cos θ is −sin θ, of sin θ +cos θ."
            ),
            Mistake(J.T, "Your matrix is transposed: row i is ẋ or ẏ, column j is θj."),
            Mistake(
                J_col1_twice,
                "Your θ2 column repeats the θ1 column: θ2 moves only link 2, so l1 cannot "
                "appear in ∂x/∂θ2 or ∂y/∂θ2.",
            ),
            Mistake(J_deg, "The angles are already in radians: do not convert them again."),
        )
        cases.append(Case((q[0], q[1], L1, L2), J, mistakes, _deg(q), singular))
    return Test("2-DOF Jacobian J(θ)", "jacobian_2dof", 20.0, tuple(cases))


def _planar_jacobian(rng: np.random.Generator) -> Test:
    cases = []
    for k in range(8):
        n = 3 + k % 2
        lengths = np.round(rng.uniform(0.3, 1.2, n), 2)
        arm = planar_arm(lengths.tolist())
        q = rng.uniform(-np.pi, np.pi, n) if k < 6 else np.r_[rng.uniform(-3, 3), np.zeros(n - 1)]
        J = arm.task_jacobian(q)  # (2, n), rows (vx, vy)
        # The usual slip: each column from the joint's own angle, not the sum before it.
        own = np.column_stack(
            [lengths[j:] @ np.array([-np.sin(q[j:]), np.cos(q[j:])]).T for j in range(n)]
        )
        mistakes = (
            Mistake(-J, "Every sign is flipped: ∂x/∂θj = −(y_tip − y_j), ∂y/∂θj = x_tip − x_j."),
            Mistake(
                own,
                "Each link's direction is the sum of the angles before it (θ1 + … + θk), "
                "not its own θk alone.",
            ),
        )
        where = f"{_deg(q)}, lengths {lengths.tolist()}" + (" (stretched)" if k >= 6 else "")
        cases.append(Case((q, lengths), J, mistakes, where, k >= 6))
    return Test("n-link planar Jacobian", "planar_jacobian", 15.0, tuple(cases))


def _jacobians(rng: np.random.Generator) -> list[tuple[Array, str, bool]]:
    """Jacobians to invert: the 2-DOF arm's (2, 2), the 3-link's (2, 3) and the UR5's (6, 6),
    at random poses and at (or near) their singularities."""
    out = []
    for q, singular in _poses_2dof(rng, 3):
        out.append((planar2.jacobian(q, L1, L2), f"the 2-DOF arm at {_deg(q)}", singular))
    arm = planar_arm([1.0, 0.8, 0.6])
    for q in (rng.uniform(-np.pi, np.pi, 3), np.array([0.3, 0.0, 0.0])):
        stretched = not q[1:].any()
        where = f"the 3-link arm at {_deg(q)}" + (" (stretched)" if stretched else "")
        out.append((arm.task_jacobian(q), where, bool(stretched)))
    ur5 = load("ur5")
    q = ur5.neutral() + rng.uniform(-0.3, 0.3, 6)
    out.append((ur5.jacobian(q), "the UR5 at a random pose", False))
    q_wrist = q.copy()
    q_wrist[4] = 0.0  # wrist singularity: joints 4 and 6 aligned
    out.append((ur5.jacobian(q_wrist), "the UR5 with θ5 = 0 (wrist singularity)", True))
    q_near = q.copy()
    q_near[4] = 1e-3
    out.append(
        (ur5.jacobian(q_near), "the UR5 with θ5 = 0.001 rad (near the wrist singularity)", False)
    )
    return out


def _rate_tests(rng: np.random.Generator) -> list[Test]:
    pinv_cases, dls_cases, null_cases, mu_cases = [], [], [], []
    for J, where, singular in _jacobians(rng):
        m, n = J.shape
        v = rng.uniform(-1, 1, m)
        lam = 0.1
        qdot = pinv_rates(J, v)
        pinv_mistakes = (
            Mistake(
                J.T @ v, "That is Jᵀv, the transpose method: J⁺ = Jᵀ(JJᵀ)⁻¹ needs the inverse."
            ),
            Mistake(
                dls_rates(J, v, 0.01),
                "Those rates are damped: the pseudoinverse uses no damping (λ = 0).",
            ),
        )
        pinv_cases.append(Case((J, v), qdot, pinv_mistakes, where, singular))
        dls_mistakes = (
            Mistake(qdot, "Those are the undamped J⁺v: damped least squares adds λ² I to JJᵀ."),
            Mistake(
                J.T @ np.linalg.solve(J @ J.T + lam * np.eye(m), v),
                "The damping enters squared: JJᵀ + λ² I, not JJᵀ + λ I.",
            ),
        )
        dls_cases.append(Case((J, v, lam), dls_rates(J, v, lam), dls_mistakes, where, singular))
        N = nullspace_projector(J)
        J_pinv = np.linalg.pinv(J, rcond=1e-9)
        null_mistakes = (
            Mistake(np.eye(n) - N, "That is J⁺J, the projector onto the rows of J: N = I − J⁺J."),
            Mistake(
                np.eye(n) - J @ J_pinv if m == n else np.full((n, n), np.nan),
                "The order is I − J⁺J (n × n), not I − JJ⁺.",
            ),
        )
        null_cases.append(Case((J,), N, null_mistakes, where, singular))
        a = analyze(J)
        mu_mistakes: tuple[Mistake, ...] = (
            Mistake(a.manipulability**2, "That is det(JJᵀ): μ is its square root."),
            Mistake(
                float(np.sum(a.singular_values)),
                "μ is the product of the singular values, not their sum.",
            ),
        )
        if m == n:
            mu_mistakes += (Mistake(np.linalg.det(J), "det J can be negative: μ = |det J| here."),)
        mu_cases.append(Case((J,), np.array(a.manipulability), mu_mistakes, where, singular))
    return [
        Test("Pseudoinverse rates θ̇ = J⁺v", "pinv_rates", 15.0, tuple(pinv_cases), atol=1e-5),
        Test("Damped least squares θ̇ = Jᵀ(JJᵀ + λ²I)⁻¹v", "dls_rates", 15.0, tuple(dls_cases)),
        Test("Null-space projector N = I − J⁺J", "nullspace_projector", 10.0, tuple(null_cases)),
        Test("Manipulability μ = √det(JJᵀ)", "manipulability", 10.0, tuple(mu_cases)),
    ]


def _step(rng: np.random.Generator) -> Test:
    cases = []
    for q, singular in _poses_2dof(rng, 6):
        p_target = planar2.fk(q, L1, L2) + rng.uniform(-0.2, 0.2, 2)
        kp, dt = 2.0, 0.05
        J = planar2.jacobian(q, L1, L2)
        e = p_target - planar2.fk(q, L1, L2)
        right = q + dt * pinv_rates(J, kp * e)
        mistakes = (
            Mistake(
                q - dt * pinv_rates(J, kp * e), "The error is target − hand, not hand − target."
            ),
            Mistake(q + pinv_rates(J, kp * e), "The rates are per second: multiply them by dt."),
            Mistake(
                q + dt * kp * (J.T @ e), "That is a transpose step; the step asked for uses J⁺."
            ),
        )
        where = f"{_deg(q)}, target {np.round(p_target, 3).tolist()}"
        cases.append(Case((q, p_target, L1, L2, kp, dt), right, mistakes, where, singular))
    return Test("Resolved-rate step q + dt·J⁺·Kp·e", "resolved_rate_step", 15.0, tuple(cases))


BUILDERS: tuple[Callable[[np.random.Generator], Test | list[Test]], ...] = (
    _jacobian_2dof,
    _planar_jacobian,
    _rate_tests,
    _step,
)


def tests(seed: int = 0) -> list[Test]:
    """Every test of the assignment, its poses drawn from ``default_rng(seed)`` (100 points)."""
    rng = np.random.default_rng(seed)
    out: list[Test] = []
    for build in BUILDERS:
        made = build(rng)
        out.extend(made if isinstance(made, list) else [made])
    return out
