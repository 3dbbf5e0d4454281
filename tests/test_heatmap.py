"""The det J heat map of the 2-DOF arm (lessons.topics.singularity_lock.heatmap): colours, zero lines, layout."""

from __future__ import annotations

import numpy as np
import pytest

from jacobian_tutor.lessons.topics.singularity_lock.heatmap import (
    COLD,
    HOT,
    MID,
    det_heat_map,
    diverging,
)


def test_diverging_colormap_endpoints_and_clipping() -> None:
    """diverging maps −1, 0, +1 to COLD, MID, HOT, linearly between, and clips beyond ±1."""
    rgb = diverging([-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 3.0])
    assert rgb.shape == (7, 3)
    np.testing.assert_allclose(rgb[[0, 1, 3, 5, 6]], [COLD, COLD, MID, HOT, HOT])
    np.testing.assert_allclose(rgb[2], (COLD + MID) / 2)
    np.testing.assert_allclose(rgb[4], (HOT + MID) / 2)


@pytest.mark.parametrize("n", [16, 64, 128])
def test_heat_map_shape_dtype_and_zero_lines(n: int) -> None:
    """An (n, n, 3) uint8 image whose only black rows are θ2 = +π (top), 0 (middle) and −π."""
    rgb = det_heat_map(1.0, 0.8, n)
    assert rgb.shape == (n, n, 3) and rgb.dtype == np.uint8
    black = np.flatnonzero(np.all(rgb == 0, axis=-1).all(axis=1))
    assert list(black) == [0, n // 2 - 1, n // 2, n - 1]
    assert np.all(rgb.any(axis=-1)[1 : n // 2 - 1]) and np.all(rgb.any(axis=-1)[n // 2 + 1 : -1])


@pytest.mark.parametrize(("l1", "l2"), [(1.0, 0.8), (0.3, 1.5), (1.5, 1.5)])
def test_heat_map_sign_pattern(l1: float, l2: float) -> None:
    """Red (det J > 0) where 0 < θ2 < π (upper half), blue below; each row is one colour (θ1 free)."""
    rgb = det_heat_map(l1, l2).astype(int)
    upper, lower = rgb[2:62], rgb[66:126]
    assert np.all(upper[..., 0] > upper[..., 2]) and np.all(lower[..., 2] > lower[..., 0])
    assert np.all(rgb == rgb[:, :1])


def test_heat_map_is_cached_and_read_only() -> None:
    """The same lengths give the same (cached) array, which cannot be written."""
    rgb = det_heat_map(1.0, 0.8)
    assert det_heat_map(1.0, 0.8) is rgb
    with pytest.raises(ValueError):
        rgb[0, 0, 0] = 1
