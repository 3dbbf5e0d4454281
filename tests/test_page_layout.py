"""Every lesson × robot at the two screens students have (1366×768 and 1920×1080),
projected through the first view's camera: every arrow label and every image (a heat map)
inside the canvas the panels leave, and no label on the target gizmo's handles (its arrows
and the squares between them).

The canvas sizes are what Chromium reported with both panels docked (CSS px): 644×768 at
1366×768, 1198×1080 at 1920×1080. Labels are boxed as in tests/test_first_view_layout.py
(viser's screen-space label metrics); the gizmo is drei's PivotControls as viser draws it:
an arrow ``scale`` long per active axis, and a plane square between each pair of them
from 0.14 to 0.40 of ``scale`` (measured on the velocity-control screenshot: arrow 80 px,
square 11-32 px from the origin).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from lesson_checks import make
from test_first_view_layout import CASES, FOV, label_box, overlap

from jacobian_tutor.app.framing import SPATIAL_DIRECTION, fit_camera, project, view_points
from jacobian_tutor.app.overlays import OverlayDrawer, node_name
from jacobian_tutor.app.renderer import planar_camera, planar_zoom
from jacobian_tutor.app.scene import TargetGizmo, robot_size
from jacobian_tutor.lessons.framework.view import Arrow, Image

SCREENS = {"1366x768": (644.0, 768.0), "1920x1080": (1198.0, 1080.0)}
HANDLE_PX = 5.0  # half the width of a gizmo arrow's grab zone, px
SQUARE = (0.14, 0.40)  # a plane square's extent along each of its two axes, × scale


def _camera(lesson, w: float, h: float):
    """The first view's ``to_px`` (world (k, 3) -> canvas px (k, 2)) and its gizmo scale."""
    model, view = lesson.robot, lesson.view()
    spec = lesson.target_spec()
    scale = TargetGizmo.scale_for(spec, robot_size(model)) if spec is not None else 0.0
    if model.planar:
        position, look_at = planar_camera(lesson, FOV, w / h)
        scale *= planar_zoom(lesson)
    else:
        position, look_at = fit_camera(
            view_points(view, model, scale), SPATIAL_DIRECTION, FOV, w / h
        )

    def to_px(points: np.ndarray) -> np.ndarray:
        uv = project(np.atleast_2d(points), position, look_at, FOV, w / h)
        return np.stack([(uv[:, 0] + 1) / 2 * w, (uv[:, 1] + 1) / 2 * h], axis=1)

    return to_px, scale


def _labels(lesson, to_px, scale: float = 0.0) -> list[tuple[str, tuple[float, ...]]]:
    """(text, box) of every arrow label, placed as the app places them (off the gizmo of
    ``scale`` at the lesson's target)."""
    view, model = lesson.view(), lesson.robot
    size = robot_size(model) * (planar_zoom(lesson) if model.planar else 1.0)
    gizmo = (view.target, scale) if view.target is not None and scale > 0 else None
    drawer = OverlayDrawer(None, size, model.planar)  # type: ignore[arg-type]
    at = drawer.label_positions(view.overlays, gizmo)
    return [
        (o.label, label_box(o.label, to_px(np.asarray(at[node_name(o.name)], dtype=float))[0]))
        for o in view.overlays
        if isinstance(o, Arrow) and o.label and node_name(o.name) in at
    ]


def _segment_hits_box(a: np.ndarray, b: np.ndarray, box: tuple[float, ...], pad: float) -> bool:
    """Whether the segment a-b (px), thickened by ``pad``, touches ``box``."""
    left, top, right, bottom = box[0] - pad, box[1] - pad, box[2] + pad, box[3] + pad
    for t in np.linspace(0.0, 1.0, 41):
        x, y = a + t * (b - a)
        if left <= x <= right and top <= y <= bottom:
            return True
    return False


def _handles(lesson, to_px, scale: float) -> list[tuple[str, np.ndarray]]:
    """The gizmo's grab zones in px: ("x arrow", (2, 2) ends), ("xy square", (4, 2))."""
    T, spec = lesson.target(), lesson.target_spec()
    if T is None or spec is None:
        return []
    p, R = T[:3, 3], T[:3, :3]
    axes = [0, 1] if spec.planar else [0, 1, 2]
    out = []
    for i in axes:
        out.append((f"{'xyz'[i]} arrow", to_px(np.array([p, p + scale * R[:, i]]))))
    for i, j in [(a, b) for a in axes for b in axes if a < b]:
        lo, hi = SQUARE
        corners = [
            p + scale * (u * R[:, i] + v * R[:, j])
            for u, v in ((lo, lo), (hi, lo), (hi, hi), (lo, hi))
        ]
        out.append((f"{'xyz'[i]}{'xyz'[j]} square", to_px(np.array(corners))))
    return out


@pytest.mark.parametrize("screen", sorted(SCREENS))
@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_labels_and_maps_are_inside_the_canvas(lesson_id: str, robot: str, screen: str) -> None:
    """Every arrow label's box and every image's corners lie inside the canvas."""
    w, h = SCREENS[screen]
    lesson = make(lesson_id, robot)
    to_px, scale = _camera(lesson, w, h)
    outside = [
        text
        for text, (left, top, right, bottom) in _labels(lesson, to_px, scale)
        if left < 0 or top < 0 or right > w or bottom > h
    ]
    for o in lesson.view().overlays:
        if isinstance(o, Image):
            c, (sw, sh) = np.asarray(o.center, dtype=float), o.size
            corners = np.array(
                [c + [sx * sw / 2, sy * sh / 2, 0.0] for sx in (-1, 1) for sy in (-1, 1)]
            )
            px = to_px(corners)
            if np.any(px < 0) or np.any(px[:, 0] > w) or np.any(px[:, 1] > h):
                outside.append(f"image {o.name}")
    assert not outside, f"{lesson_id}/{robot} at {screen}: outside the canvas: {outside}"


@pytest.mark.parametrize("screen", sorted(SCREENS))
@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_no_label_lies_on_the_gizmo(lesson_id: str, robot: str, screen: str) -> None:
    """No arrow label's box touches a gizmo arrow (within 5 px) or a plane square."""
    w, h = SCREENS[screen]
    lesson = make(lesson_id, robot)
    to_px, scale = _camera(lesson, w, h)
    clashes = []
    for text, box in _labels(lesson, to_px, scale):
        for name, px in _handles(lesson, to_px, scale):
            if len(px) == 2 and _segment_hits_box(px[0], px[1], box, HANDLE_PX):
                clashes.append((text, name))
            elif len(px) == 4:
                square = (px[:, 0].min(), px[:, 1].min(), px[:, 0].max(), px[:, 1].max())
                if overlap(box, square):
                    clashes.append((text, name))
    assert not clashes, f"{lesson_id}/{robot} at {screen}: labels on the gizmo: {clashes}"


def test_the_two_screens_are_the_ones_chromium_reported() -> None:
    """The canvas is the window less the two docked panels (334 px left, 388 right at
    1366; the right panel keeps its width at 1920)."""
    assert SCREENS["1366x768"][0] == pytest.approx(1366 - 334 - 388)
    assert SCREENS["1920x1080"][0] == pytest.approx(1920 - 334 - 388)
    assert math.isclose(SCREENS["1920x1080"][1], 1080)
