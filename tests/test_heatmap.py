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


# -- the map's axes (issue 23: at 1920×1080 the map had no axes or ticks) ------------------


def _shown_map(l1: float = 1.0, l2: float = 0.8):
    """singularity-lock with its det J prediction committed (the map shown) and l1, l2 set."""
    from lesson_checks import make

    lesson = make("singularity-lock")
    lesson.set_control("det_zero_answer", "0, 180")
    lesson.press("check_det_zero")
    lesson.set_control("l1", l1)
    lesson.set_control("l2", l2)
    return lesson


def _overlays(lesson) -> dict:
    return {o.name: o for o in lesson.view().overlays}


@pytest.mark.parametrize(("l1", "l2"), [(1.0, 0.8), (0.6, 0.6)])
def test_the_map_has_axes_with_ticks_and_units_where_its_angles_are(l1: float, l2: float):
    """θ1 along the bottom and θ2 up the left edge, in degrees: a tick at −180, −90, 0, 90,
    180 each, placed where the map puts that angle (the cursor's own mapping, on_map), a
    tick line out of the map at each, the values outside the map (below it; left of it),
    and both axis names with their unit; the first view frames all of it."""
    from jacobian_tutor.app.renderer import planar_frame
    from jacobian_tutor.lessons.framework.axes import TICK
    from jacobian_tutor.lessons.framework.view import Polyline, Text

    lesson = _shown_map(l1, l2)
    drawn = _overlays(lesson)
    heat = drawn["det_map"]
    c, (w, h) = np.asarray(heat.center), heat.size
    left, bottom, right, top = c[0] - w / 2, c[1] - h / 2, c[0] + w / 2, c[1] + h / 2
    texts = {o.text: o for o in drawn.values() if isinstance(o, Text)}
    assert {"θ1 [deg]", "θ2 [deg]"} <= set(texts)
    x_ticks = [o for n, o in drawn.items() if n.startswith("det_map_x") and n[-1].isdigit()]
    y_ticks = [o for n, o in drawn.items() if n.startswith("det_map_y") and n[-1].isdigit()]
    assert (
        [t.text for t in x_ticks] == [t.text for t in y_ticks] == ["−180", "−90", "0", "90", "180"]
    )
    path = drawn["det_map_axes"].points
    assert isinstance(drawn["det_map_axes"], Polyline)
    tick = TICK * max(w, h)
    for t in x_ticks:
        value = float(t.text.replace("−", "-"))
        x = lesson.on_map(np.radians([[value, 0.0]]))[0, 0]
        assert t.position[0] == pytest.approx(x) and t.position[1] < bottom  # below the map
        assert t.anchor == "top-center"
        out = np.array([x, bottom - tick])  # the tick's outer end, on the path
        assert np.min(np.linalg.norm(path[:, :2] - out, axis=1)) < 1e-9
    for t in y_ticks:
        value = float(t.text.replace("−", "-"))
        y = lesson.on_map(np.radians([[0.0, value]]))[0, 1]
        assert t.position[1] == pytest.approx(y) and t.position[0] < left  # left of the map
        assert t.anchor == "center-right"
        out = np.array([left - tick, y])
        assert np.min(np.linalg.norm(path[:, :2] - out, axis=1)) < 1e-9
    assert path[:, 0].min() >= left - tick - 1e-9 and path[:, 0].max() <= right + 1e-9
    assert path[:, 1].min() >= bottom - tick - 1e-9 and path[:, 1].max() <= top + 1e-9
    assert texts["θ1 [deg]"].position[1] < min(t.position[1] for t in x_ticks)
    assert texts["θ2 [deg]"].position[1] > top
    lo, hi = planar_frame(lesson)  # the first view frames the axes and their values
    for t in texts.values():
        assert np.all(lo - 1e-9 <= t.position[:2]) and np.all(t.position[:2] <= hi + 1e-9)


def test_the_axes_go_with_the_map() -> None:
    """No axes before the map is shown, and none while a new det question hides it again."""
    from lesson_checks import make

    lesson = make("singularity-lock")
    assert not any(n.startswith("det_map") for n in _overlays(lesson))
    lesson = _shown_map()
    assert "det_map_axes" in _overlays(lesson)
    lesson.press("new_det_zero")
    assert not any(n.startswith("det_map") for n in _overlays(lesson))


@pytest.mark.parametrize("theta2", [68.8, 5.0, 120.0, -150.0])
def test_the_velocity_ellipse_passes_under_the_map(theta2: float) -> None:
    """Issue 23: singularity-lock's velocity ellipse at the tip reaches past the workspace
    circle and was drawn over the map's corner at 1366×768. The map lies above the arm's
    plane, higher than the ellipse's top at any pose, so the map covers the ellipse (seen
    from +z), and its cursor and tick labels lie above the map."""
    from jacobian_tutor.lessons.framework.view import Ellipsoid, Image, Points, Text

    lesson = _shown_map()
    lesson.set_joints(np.radians([30.0, theta2]))
    overlays = lesson.view().overlays
    (heat,) = [o for o in overlays if isinstance(o, Image)]
    ellipses = [o for o in overlays if isinstance(o, Ellipsoid)]
    assert ellipses
    for e in ellipses:  # top of the ellipsoid: center z + the z extent of its axes
        top = float(np.asarray(e.center)[2] + np.abs(np.asarray(e.axes)[2]).sum())
        assert top < float(heat.center[2]), (top, heat.center)
    above = [o for o in overlays if isinstance(o, (Points, Text))]
    assert above and all(
        np.min(np.asarray(getattr(o, "points", getattr(o, "position", None)))[..., 2])
        > heat.center[2]
        for o in above
    )
