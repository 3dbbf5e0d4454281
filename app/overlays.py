"""Per-student overlays: arrows, ellipsoids, polylines, points and images under ``/overlays``.

:class:`OverlayDrawer` keeps what this client already has and sends only what changed;
every value goes through :mod:`app.sanitize` first, so a non-finite overlay is hidden,
never sent.
"""

from __future__ import annotations

import functools
import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import viser

from jacobian_tutor.app import sanitize
from jacobian_tutor.app.meshes import unit_sphere
from jacobian_tutor.app.viser_internals.wire import keep_shared, set_position, set_prop, set_wxyz
from jacobian_tutor.lessons.framework.view import (
    Arrow,
    Ellipsoid,
    Image,
    Overlay,
    Points,
    Polyline,
    Text,
)

log = logging.getLogger(__name__)

Gizmo = tuple[Any, float]  # (T_world_target (4, 4), scale m): the target gizmo labels avoid


@dataclass
class _Drawn:
    """One overlay node this client has: its kind, handle and last-sent values."""

    kind: type
    handle: Any
    sent: dict[str, Any] = field(default_factory=dict)
    label: Any = None


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (
            isinstance(a, np.ndarray)
            and isinstance(b, np.ndarray)
            and a.shape == b.shape
            and bool(np.array_equal(a, b))
        )
    return bool(a == b)


IMAGE_LIFT = 1e-3  # metres above z = 0, so an image in the plane never z-fights the grid


def _image_in_plane(image: Image) -> tuple[Any, Any, Any]:
    """``(rgb, center, size)`` of an image overlay as viser draws it (each None if invalid).

    The seam's image is seen from +z like a picture (row 0 at the largest y); viser puts
    row 0 at the smallest local y, so rows are flipped.
    """
    rgb = sanitize.image_rgb(image.rgb)
    center = sanitize.vector(image.center, 3)
    size = sanitize.vector(image.size, 2)
    if rgb is not None:
        rgb = np.ascontiguousarray(rgb[::-1])
    if center is not None:
        center = center + (0.0, 0.0, IMAGE_LIFT)
    return rgb, center, size


def _colors(rgb: tuple[int, int, int]) -> np.ndarray:
    """One colour for a whole arrow/line/point set, as the (3,) uint8 array viser keeps."""
    return np.array(rgb, dtype=np.uint8)


def _positive(value: Any, default: float) -> float:
    """A line width or point size: ``value`` if finite and above 0, else ``default``."""
    return float(value) if np.isfinite(value) and value > 0 else default


@functools.cache
def _shared_sphere() -> tuple[np.ndarray, np.ndarray]:
    """One read-only unit sphere for every client's ellipsoids (viser copies it per node)."""
    vertices, faces = unit_sphere()
    vertices.flags.writeable = False
    faces.flags.writeable = False
    return vertices, faces


def node_name(name: str) -> str:
    """The scene path of an overlay: ``/overlays/<name>`` (slashes in names flattened)."""
    return "/overlays/" + (str(name).replace("/", "_") or "_")


class OverlayDrawer:
    """Draws a view's overlays into one client's scene, diffing against what it has.

    Args:
        scene: The client's scene API (``client.scene``).
        size: A length scale of the robot (metres), for arrow heads and flat ellipsoids.
    """

    def __init__(self, scene: viser.SceneApi, size: float, planar: bool = False) -> None:
        self.scene = scene
        self.size = size
        self.planar = planar
        self.drawn: dict[str, _Drawn] = {}
        self._label_at: dict[str, np.ndarray] = {}
        self._layer: dict[str, int] = {}
        self._sphere = _shared_sphere()
        self._draw_fns: dict[type, Callable[[str, Any], None]] = {
            Arrow: self.draw_arrow,
            Ellipsoid: self.draw_ellipsoid,
            Polyline: self.draw_polyline,
            Points: self.draw_points,
            Image: self.draw_image,
            Text: self.draw_text,
        }

    def label_positions(
        self, overlays: Sequence[Overlay], gizmo: Gizmo | None = None
    ) -> dict[str, np.ndarray]:
        """Where each arrow's label goes: at its tip, unless an earlier label sits within
        ``size / 15`` of it (seen from above, a planar scene: or whose text it would run
        into), or its text would lie on the target ``gizmo`` (``(T_world_target, scale)``:
        its arrows and the squares between them); then it is stacked above (world +y for a
        planar scene, +z otherwise), so no two labels are drawn over each other (J·θ̇ and
        the measured v coincide by design) and none over a handle the student grabs."""
        up = np.array([0.0, 1.0, 0.0]) if self.planar else np.array([0.0, 0.0, 1.0])
        step, near = self.size / 18, self.size / 15
        placed: list[tuple[np.ndarray, float]] = []  # (spot, text width in m)
        out: dict[str, np.ndarray] = {}
        on_gizmo = self._gizmo_test(gizmo)

        def clash(spot: np.ndarray, width: float) -> bool:
            if on_gizmo(spot, width):
                return True
            for p, w in placed:
                if float(np.linalg.norm(spot - p)) < near:
                    return True
                # seen from above, a label runs right (+x) of its spot and one line down
                if self.planar and abs(spot[1] - p[1]) < near:
                    if spot[0] < p[0] + w and p[0] < spot[0] + width:
                        return True
            return False

        for overlay in overlays:
            if not isinstance(overlay, Arrow) or not overlay.label:
                continue
            points = sanitize.arrow(overlay.origin, overlay.vector)
            if points is None:
                continue
            spot = np.asarray(points[0, 1], dtype=np.float64).copy()
            width = (len(overlay.label) + 1) * self.size / 36  # about half a line a letter
            for _ in range(200):  # at most 200 steps up (11 robot sizes): never a hang
                if not clash(spot, width):
                    break
                spot = spot + step * up
            placed.append((spot, width))
            out[node_name(overlay.name)] = spot.astype(np.float32)
        return out

    def _gizmo_test(self, gizmo: Gizmo | None) -> Callable[[np.ndarray, float], bool]:
        """``on(spot, width)``: whether a label at ``spot`` ``width`` m wide lies on the
        gizmo. Planar (seen from above): the label's box (right of the spot, one line
        down) meets the gizmo's box (its two arrows, from the target along its x and y, and
        a margin). Spatial: the spot is within the sphere around the gizmo's arrows."""
        if gizmo is None:
            return lambda spot, width: False
        T, scale = np.asarray(gizmo[0], dtype=float), float(gizmo[1])
        if T.shape != (4, 4) or not np.isfinite(T).all() or not scale > 0:
            return lambda spot, width: False
        p, R = T[:3, 3], T[:3, :3]
        line, pad = self.size / 18, 0.12 * scale
        if self.planar:
            ends = np.array([p, p + scale * R[:, 0], p + scale * R[:, 1]])[:, :2]
            lo, hi = ends.min(axis=0) - pad, ends.max(axis=0) + pad

            def on_plane(spot: np.ndarray, width: float) -> bool:
                x0, x1, y0, y1 = spot[0], spot[0] + width, spot[1] - line, spot[1]
                return bool(x0 < hi[0] and lo[0] < x1 and y0 < hi[1] and lo[1] < y1)

            return on_plane
        center = p + 0.5 * scale * R.sum(axis=1)
        radius = 0.9 * scale + pad

        def on_sphere(spot: np.ndarray, width: float) -> bool:
            return float(np.linalg.norm(spot - center)) < radius

        return on_sphere

    def arrow_layers(self, overlays: Sequence[Overlay]) -> dict[str, int]:
        """How many earlier arrows each arrow lies on (same origin and vector within
        ``size / 200``): an arrow on top of another is drawn thinner (half the radii per
        layer) and, seen from above (a planar scene), lifted above it, so both colours show
        (jacobian-2dof's green J·θ̇ and orange v coincide by design: one blended line)."""
        tol = self.size / 200
        seen: list[np.ndarray] = []
        out: dict[str, int] = {}
        for overlay in overlays:
            if not isinstance(overlay, Arrow):
                continue
            points = sanitize.arrow(overlay.origin, overlay.vector)
            if points is None:
                continue
            ends = np.asarray(points[0], dtype=np.float64).ravel()  # origin and tip (6,)
            out[node_name(overlay.name)] = sum(
                1 for e in seen if float(np.max(np.abs(e - ends))) < tol
            )
            seen.append(ends)
        return out

    def draw(self, overlays: Sequence[Overlay], gizmo: Gizmo | None = None) -> None:
        """Make the client's overlays match ``overlays`` (add, update, hide, remove); no
        label on the target ``gizmo`` (``(T_world_target, scale)``)."""
        self._label_at = self.label_positions(overlays, gizmo)
        self._layer = self.arrow_layers(overlays)
        seen: set[str] = set()
        for overlay in overlays:
            draw_fn = self._draw_fns.get(type(overlay))
            path = node_name(getattr(overlay, "name", ""))
            if draw_fn is None or path in seen:
                log.warning("skipping overlay %r (unknown type or duplicate name)", overlay)
                continue
            seen.add(path)
            drawn = self.drawn.get(path)
            if drawn is not None and drawn.kind is not type(overlay):
                self.remove(path)
            draw_fn(path, overlay)
        for path in [p for p in self.drawn if p not in seen]:
            self.remove(path)

    def remove(self, path: str) -> None:
        """Remove one overlay node from the client."""
        drawn = self.drawn.pop(path, None)
        if drawn is not None:
            drawn.handle.remove()

    def clear(self) -> None:
        """Remove every overlay."""
        for path in list(self.drawn):
            self.remove(path)

    # -- one function per overlay kind ----------------------------------------------------
    def draw_arrow(self, path: str, arrow: Arrow) -> None:
        points = sanitize.arrow(arrow.origin, arrow.vector)
        color = _colors(sanitize.rgb8(arrow.color))
        layer = self._layer.get(path, 0)
        drawn = self.drawn.get(path)
        if drawn is not None and drawn.sent.get("layer", 0) != layer:
            self.remove(path)  # its radii are fixed when it is made: make it again
            drawn = None
        if points is not None and layer and self.planar:  # above the arrow it lies on
            points = points + np.float32(layer * self.size / 60) * np.array([0, 0, 1], np.float32)
        if drawn is None:
            if points is None:
                return
            thin = 0.5**layer
            handle = self.scene.add_arrows(
                path,
                points,
                color,
                shaft_radius=thin * self.size / 120,
                head_radius=thin * self.size / 45,
                head_length=self.size / 16,
            )
            sent = {"points": points, "colors": color, "layer": layer}
            drawn = self.drawn[path] = _Drawn(Arrow, handle, sent)
        elif points is not None:
            self._update(drawn, points=points, colors=color)
        drawn.handle.visible = points is not None
        self._draw_label(path, drawn, arrow.label if points is not None else "", points)

    def _draw_label(self, path: str, drawn: _Drawn, text: str, points: Any) -> None:
        if not text:
            if drawn.label is not None:
                drawn.label.visible = False
            return
        tip = self._label_at.get(path, points[0, 1])
        if drawn.label is None:
            drawn.label = self.scene.add_label(path + "/label", text, position=tip)
            drawn.sent.update(label_text=text, label_tip=tip)
            return
        drawn.label.visible = True
        if drawn.sent.get("label_text") != text:
            drawn.label.text = text
            drawn.sent["label_text"] = text
        if not _same(drawn.sent.get("label_tip"), tip):
            drawn.label.position = tip
            drawn.sent["label_tip"] = tip

    def draw_ellipsoid(self, path: str, ellipsoid: Ellipsoid) -> None:
        center = sanitize.vector(ellipsoid.center, 3)
        shape = sanitize.ellipsoid_pose(ellipsoid.axes, floor=self.size * 1e-3)
        ok = center is not None and shape is not None
        color = sanitize.rgb8(ellipsoid.color)
        opacity = sanitize.unit_interval(ellipsoid.opacity, 0.5)
        drawn = self.drawn.get(path)
        if drawn is None:
            if not ok:
                return
            assert center is not None and shape is not None
            vertices, faces = self._sphere
            handle = self.scene.add_mesh_simple(
                path,
                vertices,
                faces,
                color=color,
                opacity=opacity,
                side="double",
                scale=shape[1],
                wxyz=shape[0],
                position=center,
                cast_shadow=False,
                receive_shadow=False,
            )
            keep_shared(handle, vertices=vertices, faces=faces)
            sent = {"scale": shape[1], "color": color, "opacity": opacity}
            self.drawn[path] = _Drawn(
                Ellipsoid, handle, {**sent, "wxyz": shape[0], "position": center}
            )
        elif ok:
            assert center is not None and shape is not None
            self._update(drawn, scale=shape[1], color=color, opacity=opacity)
            self._pose(drawn, shape[0], center)
            drawn.handle.visible = True
        else:
            drawn.handle.visible = False

    def draw_polyline(self, path: str, line: Polyline) -> None:
        width = _positive(line.width, 2.0)
        add = functools.partial(
            self.scene.add_line_segments, path, thickness=width, thickness_units="screen"
        )
        self._draw_set(
            path, Polyline, sanitize.segments(line.points), line.color, add, thickness=width
        )

    def draw_points(self, path: str, dots: Points) -> None:
        size = _positive(dots.size, 0.03)
        add = functools.partial(
            self.scene.add_point_cloud,
            path,
            point_size=size,
            point_shape="circle",
            precision="float32",
        )
        self._draw_set(
            path, Points, sanitize.points3(dots.points), dots.color, add, point_size=size
        )

    def _draw_set(
        self,
        path: str,
        kind: type[Polyline] | type[Points],
        points: Any,
        color: Any,
        add: Callable[..., Any],
        **size: float,
    ) -> None:
        """Draw a set of line segments or points in one colour (a polyline, a point cloud).

        The node is created with ``add(points, colors)`` (the scene's ``add_line_segments``
        or ``add_point_cloud``, bound to ``path`` and its size) the first time ``points`` is
        valid; after that only what changed is sent: the points, the colour and ``size``
        (``thickness=`` of a line, ``point_size=`` of points). While ``points`` is None
        (nothing finite to draw) the node is hidden, not removed, so it comes back without
        being sent again.
        """
        colors = _colors(sanitize.rgb8(color))
        props = {"points": points, "colors": colors, **size}
        drawn = self.drawn.get(path)
        if drawn is None:
            if points is None:
                return
            self.drawn[path] = _Drawn(kind, add(points, colors), props)
            return
        if points is not None:
            self._update(drawn, **props)
        drawn.handle.visible = points is not None

    def draw_image(self, path: str, image: Image) -> None:
        rgb, center, size = _image_in_plane(image)
        ok = rgb is not None and center is not None and size is not None and np.all(size > 0)
        drawn = self.drawn.get(path)
        if drawn is None:
            if not ok:
                return
            assert rgb is not None and size is not None and center is not None
            handle = self.scene.add_image(
                path, rgb, float(size[0]), float(size[1]), format="png", position=center
            )
            sent: dict[str, Any] = {"image": rgb, "position": center}
            sent.update(render_width=float(size[0]), render_height=float(size[1]))
            self.drawn[path] = _Drawn(Image, handle, sent)
            return
        if ok:
            assert rgb is not None and size is not None
            if not _same(drawn.sent.get("image"), rgb):
                drawn.handle.image = rgb
                drawn.sent["image"] = rgb
            self._update(drawn, render_width=float(size[0]), render_height=float(size[1]))
            self._pose(drawn, None, center)
        drawn.handle.visible = bool(ok)

    def draw_text(self, path: str, text: Text) -> None:
        """A text in the scene (a tick value): a screen-sized label whose ``anchor`` point
        sits at its position; hidden while the position is not finite."""
        position = sanitize.vector(text.position, 3)
        drawn = self.drawn.get(path)
        if drawn is None:
            if position is None:
                return
            handle = self.scene.add_label(
                path, str(text.text), position=position, anchor=text.anchor
            )
            sent = {"text": str(text.text), "position": position, "anchor": text.anchor}
            self.drawn[path] = _Drawn(Text, handle, sent)
            return
        if position is not None:
            self._update(drawn, text=str(text.text), anchor=text.anchor)
            self._pose(drawn, None, position)
        drawn.handle.visible = position is not None

    # -- diffing helpers ------------------------------------------------------------------
    @staticmethod
    def _update(drawn: _Drawn, **values: Any) -> None:
        """Assign each prop whose value differs from what was last sent."""
        for prop, value in values.items():
            if prop not in drawn.sent or not _same(drawn.sent[prop], value):
                set_prop(drawn.handle, prop, value)
                drawn.sent[prop] = value

    @staticmethod
    def _pose(drawn: _Drawn, wxyz: Any, position: Any) -> None:
        if wxyz is not None and not _same(drawn.sent.get("wxyz"), wxyz):
            set_wxyz(drawn.handle, tuple(np.asarray(wxyz, dtype=float).tolist()))
            drawn.sent["wxyz"] = wxyz
        if position is not None and not _same(drawn.sent.get("position"), position):
            set_position(drawn.handle, tuple(np.asarray(position, dtype=float).tolist()))
            drawn.sent["position"] = position
