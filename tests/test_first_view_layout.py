"""The first view of every lesson × robot it offers, projected: no two 3-D labels overlap,
every label is inside the canvas, and the target gizmo's arrows are at least 60 px long.

viser draws its labels into the WebGL canvas (signed-distance-field glyphs, no DOM boxes to
read), so this test projects: each arrow label's anchor (where ``OverlayDrawer`` puts it)
through the first view's camera (``app.renderer.planar_camera`` for a planar arm, the
fitted camera of ``app.framing`` for a spatial one, with the field of view and the canvas
Chromium reports at 1400×900 with both panels docked), and the label's box estimated from
viser's label metrics: a 12 px em at any depth (``label/LabelRenderer.tsx``, screen mode),
a box of about half an em per character (measured on the planar2 screenshot: 6 px per
character for "v (measured)" and "∂p/∂θ1"), 1.2 em a line, and 0.2 line-heights of
background padding, anchored at its top-left corner (viser's default anchor). Every label
also lies inside the canvas.
"""

from __future__ import annotations

import itertools
import math
import unicodedata
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from lesson_checks import make

from jacobian_tutor.app.framing import SPATIAL_DIRECTION, fit_camera, project, view_points
from jacobian_tutor.app.overlays import OverlayDrawer, node_name
from jacobian_tutor.app.renderer import planar_camera, planar_zoom
from jacobian_tutor.app.scene import TargetGizmo, robot_size
from jacobian_tutor.lessons import catalog
from jacobian_tutor.lessons.framework.view import Arrow

# What Chromium reported for the scene canvas at 1400×900 (tests/test_browser_view.py's
# viewport) with both panels docked: its size in CSS px and viser's vertical field of view.
CANVAS_W, CANVAS_H = 678.0, 900.0
FOV = math.radians(75.0)
EM = 12.0  # px: a screen-mode label's font size (viser, fontScreenScale 1)
CHAR_W = 0.5 * EM  # px per character, about
LINE_H = 1.2 * EM
PAD = 0.2 * LINE_H  # the background rectangle's padding, all of it

CASES = [(e.id, r) for e in catalog.entries() for r in e.robots]


def label_box(text: str, anchor_px: np.ndarray) -> tuple[float, float, float, float]:
    """(left, top, right, bottom) in canvas px of a label anchored top-left at ``anchor_px``."""
    chars = sum(1 for c in text if not unicodedata.combining(c))  # θ̇ is one character
    w, h = chars * CHAR_W + PAD, LINE_H + PAD
    x, y = float(anchor_px[0]), float(anchor_px[1])
    return x, y, x + w, y + h


def overlap(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def first_view(lesson_id: str, robot: str) -> tuple[Any, Callable[[np.ndarray], np.ndarray]]:
    """The lesson and a map from world points (k, 3) to canvas px (k, 2) through the
    camera the renderer gives its first view."""
    lesson = make(lesson_id, robot)
    model = lesson.robot
    aspect = CANVAS_W / CANVAS_H
    if model.planar:
        position, look_at = planar_camera(lesson, FOV, aspect)
    else:
        spec = lesson.target_spec()
        gizmo = TargetGizmo.scale_for(spec, robot_size(model)) if spec is not None else 0.0
        points = view_points(lesson.view(), model, gizmo)
        position, look_at = fit_camera(points, SPATIAL_DIRECTION, FOV, aspect)

    def to_px(points: np.ndarray) -> np.ndarray:
        uv = project(np.atleast_2d(points), position, look_at, FOV, aspect)
        return np.stack([(uv[:, 0] + 1) / 2 * CANVAS_W, (uv[:, 1] + 1) / 2 * CANVAS_H], axis=1)

    return lesson, to_px


def first_view_labels(lesson_id: str, robot: str) -> list[tuple[str, tuple[float, ...]]]:
    """(text, box) of every arrow label of the lesson's first view, in canvas px."""
    lesson, to_px = first_view(lesson_id, robot)
    view, model = lesson.view(), lesson.robot
    size = robot_size(model) * (planar_zoom(lesson) if model.planar else 1.0)  # as drawn
    drawer = OverlayDrawer(None, size, model.planar)  # type: ignore[arg-type]
    at = drawer.label_positions(view.overlays)
    out = []
    for o in view.overlays:
        if isinstance(o, Arrow) and o.label and node_name(o.name) in at:
            px = to_px(np.asarray(at[node_name(o.name)], dtype=float))[0]
            out.append((o.label, label_box(o.label, px)))
    return out


def test_the_box_estimate_matches_what_chromium_drew() -> None:
    """The estimate against the planar2 screenshot (jacobian-2dof): "v (measured)" was
    about 70 px wide and 17 px tall."""
    left, top, right, bottom = label_box("v (measured)", np.zeros(2))
    assert 60 <= right - left <= 80 and 14 <= bottom - top <= 20
    assert label_box("J·θ̇ (predicted)", np.zeros(2))[2] == pytest.approx(15 * CHAR_W + PAD)


# It found manipulability's unit circle of joint rates with its v1, v2, θ̇ labels out of
# the planar first view, and error-amplification's "v_min (δθ̇1, δθ̇2)" past the right
# edge (Chromium showed "v_min (δθ̇1"): app.renderer.planar_frame frames them now.
@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_every_label_is_inside_the_canvas(lesson_id: str, robot: str) -> None:
    labels = first_view_labels(lesson_id, robot)
    outside = [
        text
        for text, (left, top, right, bottom) in labels
        if left < 0 or top < 0 or right > CANVAS_W or bottom > CANVAS_H
    ]
    assert not outside, f"{lesson_id}/{robot}: labels outside the canvas {outside} in {labels}"


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_no_two_labels_overlap_at_the_first_view(lesson_id: str, robot: str) -> None:
    labels = first_view_labels(lesson_id, robot)
    clashes = [
        (a, b)
        for (a, box_a), (b, box_b) in itertools.combinations(labels, 2)
        if overlap(box_a, box_b)
    ]
    assert not clashes, f"{lesson_id}/{robot}: overlapping labels {clashes} in {labels}"


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_the_gizmo_is_at_least_60_px_at_the_first_view(lesson_id: str, robot: str) -> None:
    """Two of the gizmo's three arrows (``scale`` m each, the size the app gives it) are
    60 px or longer on screen (tests/test_browser_view.py measures it in Chromium too)."""
    lesson, to_px = first_view(lesson_id, robot)
    spec, T = lesson.target_spec(), lesson.target()
    if spec is None or T is None:
        pytest.skip(f"{lesson_id} draws no target gizmo")
    size = robot_size(lesson.robot)
    scale = TargetGizmo.scale_for(spec, size)
    if lesson.robot.planar:  # the renderer grows it with a view wider than the reach
        scale *= planar_zoom(lesson)
    px = to_px(np.vstack([T[:3, 3], T[:3, 3] + scale * T[:3, :3].T]))
    arrows = np.sort(np.linalg.norm(px[1:] - px[0], axis=1))
    assert arrows[1] >= 60, f"{lesson_id}/{robot}: gizmo arrows {arrows} px"
