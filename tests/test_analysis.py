"""analyze(J): worked examples and properties of σ, μ, κ, rank, ellipsoid, lost directions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.analysis import analyze, ellipse_points, force_ellipsoid_axes

finite = st.floats(-3, 3, allow_nan=False, allow_infinity=False)


def matrices(m, n):
    return arrays(np.float64, (m, n), elements=finite)


def test_worked_example_diagonal():
    """diag(2, 0.5): σ = (2, 0.5), μ = 1, κ = 4, rank 2, axes along x and y."""
    a = analyze([[2.0, 0.0], [0.0, 0.5]])
    np.testing.assert_allclose(a.singular_values, [2.0, 0.5])
    assert (a.manipulability, a.condition_number, a.rank) == (1.0, 4.0, 2)
    np.testing.assert_allclose(np.abs(a.ellipsoid_axes), [[2.0, 0.0], [0.0, 0.5]])
    assert a.lost_directions.shape == (2, 0)


def test_worked_example_planar_stretched():
    """The stretched 2-link arm: μ = 0, κ = ∞, rank 1, the lost direction is along the arm."""
    J = planar2.jacobian(np.array([0.0, 0.0]), 1.0, 0.8)
    a = analyze(J)
    assert a.manipulability == 0.0 and a.condition_number == np.inf and a.rank == 1
    assert a.lost_directions.shape == (2, 1)
    np.testing.assert_allclose(np.abs(a.lost_directions[:, 0]), [1.0, 0.0], atol=1e-12)


@given(matrices(2, 3))
def test_manipulability_is_product_of_singular_values(J):
    """For full row rank J, μ = sqrt(det(J Jᵀ)) = Π σᵢ."""
    a = analyze(J)
    if a.rank == 2:
        assert a.manipulability == pytest.approx(np.prod(a.singular_values), rel=1e-9)
        assert a.manipulability == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)), abs=1e-9)


@given(matrices(3, 3))
def test_manipulability_is_abs_det_for_square(J):
    """For square J of full rank at the analysis tolerance, μ = |det J|; below it μ is exactly
    0 and |det J| is at most σ_max^(m-1) · tol (the product with the smallest σ below tol)."""
    a = analyze(J)
    det = abs(np.linalg.det(J))
    if a.rank == J.shape[0]:
        assert a.manipulability == pytest.approx(det, rel=1e-9, abs=1e-12)
    else:
        assert a.manipulability == 0.0
        s_max = float(a.singular_values[0])
        assert det <= s_max ** (J.shape[0] - 1) * a.tol * (1 + 1e-9) + 1e-300


def test_manipulability_at_the_tolerance_edge():
    """The draw that once failed: σ_min = 9.7e-10 is below tol, so μ = 0 while det J ≈ 3.9e-9."""
    U, _ = np.linalg.qr(np.random.default_rng(0).normal(size=(3, 3)))
    V, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))
    J = U @ np.diag([2.0, 2.0, 9.7e-10]) @ V.T
    a = analyze(J)
    assert a.rank == 2 and a.manipulability == 0.0
    assert abs(np.linalg.det(J)) == pytest.approx(3.88e-9, rel=1e-3)


@pytest.mark.parametrize("theta2", [0.0, np.pi, -np.pi])
def test_manipulability_zero_when_folded_or_stretched(theta2):
    """μ = 0 (exactly, not NaN) at θ2 ∈ {0, ±π} for the 2-link arm, for any θ1."""
    for t1 in np.linspace(-np.pi, np.pi, 7):
        a = analyze(planar2.jacobian(np.array([t1, theta2]), 1.0, 0.8))
        assert a.manipulability == 0.0 and a.rank == 1


@given(st.integers(1, 6), st.integers(1, 7), st.integers(0, 2**32 - 1))
def test_any_shape_is_finite(m, n, seed):
    """Any m×n J (n < m, n > m) gives finite σ, μ, axes; κ finite unless rank < m."""
    J = np.random.default_rng(seed).normal(size=(m, n))
    a = analyze(J)
    assert a.singular_values.shape == (min(m, n),)
    assert np.all(np.diff(a.singular_values) <= 0)  # descending
    assert a.ellipsoid_axes.shape == (m, m) and np.all(np.isfinite(a.ellipsoid_axes))
    assert a.lost_directions.shape == (m, m - a.rank)
    assert np.isfinite(a.condition_number) == (a.rank == m)


@given(matrices(2, 4))
def test_ellipsoid_axes_are_images_of_right_singular_vectors(J):
    """Column i of the ellipsoid axes is σᵢ uᵢ = J vᵢ: the image of a unit joint rate."""
    a = analyze(J)
    k = a.singular_values.size
    np.testing.assert_allclose(a.ellipsoid_axes[:, :k], J @ a.Vt[:k].T, atol=1e-9)


def test_all_zero_jacobian():
    """J = 0: rank 0, μ = 0, κ = ∞, every direction lost, nothing NaN."""
    a = analyze(np.zeros((3, 4)))
    assert (a.rank, a.manipulability, a.condition_number) == (0, 0.0, np.inf)
    assert a.lost_directions.shape == (3, 3)
    assert not np.any(np.isnan(a.ellipsoid_axes))


def test_condition_number_worked_example():
    """κ = σmax/σmin; for the 2-link arm at θ2 = 90°, l = (1, 1): κ² = (3+√5)/(3−√5)."""
    J = planar2.jacobian(np.array([0.0, np.pi / 2]), 1.0, 1.0)
    s = np.linalg.svd(J, compute_uv=False)
    assert analyze(J).condition_number == pytest.approx(s[0] / s[1])
    # J Jᵀ = [[2, 1], [1, 1]] here: eigenvalues (3 ± √5)/2, so κ² = (3+√5)/(3−√5).
    assert analyze(J).condition_number ** 2 == pytest.approx((3 + 5**0.5) / (3 - 5**0.5))


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((0, 2)), [[np.nan, 0.0]], [[np.inf, 1.0]]])
def test_bad_jacobian_rejected(bad):
    """analyze needs a finite non-empty 2-D matrix."""
    with pytest.raises(ValueError):
        analyze(bad)


def test_force_ellipsoid_is_dual():
    """Force ellipsoid semi-axes are uᵢ/σᵢ: long where the velocity ellipsoid is short."""
    a = analyze([[2.0, 0.0], [0.0, 0.5]])
    np.testing.assert_allclose(np.abs(force_ellipsoid_axes(a)), [[0.5, 0.0], [0.0, 2.0]])


def test_ellipse_points_lie_on_ellipse():
    """Points of ellipse_points satisfy (x/a)² + (y/b)² = 1 for axis-aligned semi-axes."""
    pts = ellipse_points(np.diag([2.0, 0.5]), np.zeros(3))
    np.testing.assert_allclose((pts[:, 0] / 2.0) ** 2 + (pts[:, 1] / 0.5) ** 2, 1.0)
    np.testing.assert_allclose(pts[0], pts[-1], atol=1e-12)
