"""Closed-form σ of planar arms (lessons.topics.manipulability.planar_extremes.planar_sigmas), batched."""

from __future__ import annotations

import numpy as np

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.robots import planar_arm
from jacobian_tutor.lessons.topics.manipulability.planar_extremes import planar_sigmas


def test_planar_sigmas_match_the_svd() -> None:
    """σ₁ ≥ σ₂ of every posture in a batch equal np.linalg.svd of the arm's (2, n) Jacobian."""
    rng = np.random.default_rng(7)
    for lengths in [(1.0, 0.8), (1.0, 0.8, 0.6)]:
        thetas = rng.uniform(-np.pi, np.pi, (50, len(lengths)))
        s1, s2 = planar_sigmas(thetas, lengths)
        robot = planar_arm(lengths)
        expected = np.array([np.linalg.svd(robot.task_jacobian(q))[1] for q in thetas])
        np.testing.assert_allclose(np.stack([s1, s2], -1), expected, atol=1e-12)


def test_planar_sigmas_two_links_give_det_j() -> None:
    """For two links σ₁σ₂ = |det J| = l1 l2 |sin θ2| (planar2's closed form)."""
    thetas = np.stack([np.zeros(9), np.linspace(-np.pi, np.pi, 9)], -1)
    s1, s2 = planar_sigmas(thetas, (1.0, 0.8))
    np.testing.assert_allclose(s1 * s2, np.abs(planar2.det_jacobian(thetas, 1.0, 0.8)), atol=1e-12)
