"""The first view of a lesson: the camera fitted to what must be visible.

What must be visible is what the view draws: the arm (every joint and the hand), the target,
and every overlay (arrow tips, ellipsoid extents, lines, points, image corners: the unit
circle, the heat map). :func:`fit_camera` places a perspective camera looking along a fixed
direction (planar arms: from above; spatial arms: a 3/4 view from the front right) at the
distance where all of it fits in the canvas with a margin, centred. The canvas is the part
of the window the panels leave uncovered (both panels are docked: viser reports its size).
"""

from __future__ import annotations

import math

import numpy as np

from jacobian_tutor.lessons.framework.view import (
    Arrow,
    Ellipsoid,
    Image,
    Points,
    Polyline,
    Text,
    View,
)
from jacobian_tutor.lessons.robots import Robot, from_geometry

PLANAR_DIRECTION = np.array([0.0, 0.12, -1.0])  # camera → scene: from above, a little tilted
SPATIAL_DIRECTION = np.array([-2.3, 1.9, -1.1])  # from the front right, above
MARGIN = 0.86  # the content fills at most this share of the canvas, each way


def view_points(view: View, robot: Robot, gizmo: float = 0.0) -> np.ndarray:
    """(k, 3) world points that must be on screen: joints and hand (padded by the links'
    thickness), the target with its gizmo's arrows (``gizmo`` m long), overlays."""
    pts: list[np.ndarray] = []
    pad = 0.04 if robot.planar else 0.1  # m: a link's half thickness, about
    offsets = pad * np.vstack([np.eye(3), -np.eye(3)])  # (6, 3)
    for arm in view.arms:
        model = robot if not arm.robot else from_geometry(arm.robot, arm.link_lengths)
        try:
            joints = [T[:3, 3] for T in model.joint_poses(arm.q)] + [model.fk(arm.q)[:3, 3]]
        except ValueError:
            continue
        pts += [p + o for p in joints for o in offsets]
    n_arm = len(pts)
    if view.target is not None:
        p = np.asarray(view.target, dtype=float)[:3, 3]
        pts += [p + 1.3 * gizmo * o for o in np.vstack([np.eye(3), -np.eye(3)])]
    for o in view.overlays:
        if isinstance(o, Arrow):
            origin = np.asarray(o.origin, dtype=float)
            pts += [origin, origin + np.asarray(o.vector, dtype=float)]
        elif isinstance(o, Ellipsoid):
            c, A = np.asarray(o.center, dtype=float), np.asarray(o.axes, dtype=float)
            pts += [c + s * A[:, i] for i in range(3) for s in (-1.0, 1.0)]
        elif isinstance(o, Polyline | Points):
            pts += list(np.asarray(o.points, dtype=float).reshape(-1, 3))
        elif isinstance(o, Text):  # a tick value beside a map: where it is anchored
            pts.append(np.asarray(o.position, dtype=float).reshape(-1))
        elif isinstance(o, Image):
            c = np.asarray(o.center, dtype=float)
            w, h = (float(v) / 2.0 for v in o.size)
            pts += [c + np.array([sx * w, sy * h, 0.0]) for sx in (-1, 1) for sy in (-1, 1)]
    P = np.array([p for p in pts if p.shape == (3,) and np.isfinite(p).all()])
    if not P.size:
        return np.zeros((1, 3))
    # Spatial: what lies far from the arm (a screw axis is a whole line) is framed near it:
    # within 1.5 times the arm's extent of its middle, so the arm never becomes a speck.
    A = np.array([p for p in pts[:n_arm] if p.shape == (3,) and np.isfinite(p).all()])
    if not A.size or robot.planar:  # a planar view frames everything (the heat map too)
        return P
    middle = 0.5 * (A.min(axis=0) + A.max(axis=0))
    extent = max(float(np.max(np.linalg.norm(A - middle, axis=1))), 0.1)
    d = P - middle
    r = np.linalg.norm(d, axis=1, keepdims=True)
    return middle + d * np.minimum(1.0, 1.5 * extent / np.maximum(r, 1e-12))


def _basis(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Camera axes (right, down, forward), OpenCV style, for a view along ``direction``."""
    f = direction / np.linalg.norm(direction)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    return r, np.cross(f, r), f


def project(
    points: np.ndarray, position: np.ndarray, look_at: np.ndarray, fov: float, aspect: float
) -> np.ndarray:
    """(k, 2) normalised screen coordinates in [-1, 1] (x right, y down) of ``points`` seen
    by a camera at ``position`` looking at ``look_at`` with vertical field of view ``fov``
    and width/height ``aspect`` (world up +z)."""
    r, d, f = _basis(look_at - position)
    q = points - position
    z = np.maximum(q @ f, 1e-9)
    ty = math.tan(fov / 2.0)
    return np.stack([(q @ r) / z / (ty * aspect), (q @ d) / z / ty], axis=1)


def fit_camera(
    points: np.ndarray, direction: np.ndarray, fov: float, aspect: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(position, look_at)`` of a camera looking along ``direction`` that shows every
    point within :data:`MARGIN` of the canvas, centred (a few fixed-point refinements of
    the distance and the centre under perspective)."""
    r, d, f = _basis(np.asarray(direction, dtype=float))
    center = 0.5 * (points.min(axis=0) + points.max(axis=0))
    radius = max(float(np.max(np.linalg.norm(points - center, axis=1))), 0.05)
    ty = math.tan(fov / 2.0)
    distance = radius / (MARGIN * ty * min(1.0, aspect)) + radius
    for _ in range(6):
        position = center - distance * f
        uv = project(points, position, center, fov, aspect)
        lo, hi = uv.min(axis=0), uv.max(axis=0)
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        depth = float(np.mean((points - position) @ f))
        center = center + mid[0] * depth * ty * aspect * r + mid[1] * depth * ty * d
        distance *= max(float(np.max(half)) / MARGIN, 0.2)
    return center - distance * f, center


def camera_for_view(
    view: View, robot: Robot, fov: float, aspect: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(position, look_at)`` framing everything ``view`` draws for ``robot``."""
    direction = PLANAR_DIRECTION if robot.planar else SPATIAL_DIRECTION
    return fit_camera(view_points(view, robot), direction, fov, aspect)
