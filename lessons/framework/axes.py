"""Axes with ticks for a picture drawn in the scene (a heat map over joint space).

:func:`image_axes` turns two :class:`Axis` declarations into what the scene draws: one
:class:`~lessons.framework.view.Polyline` (the left and bottom edges and a tick outward at
each value) and a :class:`~lessons.framework.view.Text` per tick value and per axis name,
just outside the image, so the map reads like a plot: θ1 along the bottom, θ2 up the side.
Pure geometry: the renderer draws them like any other overlay.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jacobian_tutor.lessons.framework.view import Image, Polyline, Text
from jacobian_tutor.lessons.types import Array

TICK = 0.04  # tick length as a fraction of the image's larger side
LIFT = 0.01  # m above the image's plane (with the cursor), so the lines are not hidden


@dataclass(frozen=True)
class Axis:
    """One axis of an image: its ``label`` (with its unit), the values ``lo``, ``hi`` at
    its two edges (left → right, bottom → top) and the ``ticks`` marked."""

    label: str
    lo: float
    hi: float
    ticks: tuple[float, ...]


def tick_text(value: float) -> str:
    """A tick value: ``-180`` as ``−180``, no trailing zeros."""
    return f"{value:g}".replace("-", "−")


def image_axes(image: Image, x: Axis, y: Axis) -> tuple[Polyline | Text, ...]:
    """The axes of ``image`` (lying in its plane, seen from +z): ``x`` along its bottom
    edge, ``y`` along its left edge.

    Returns:
        ``(lines, *texts)``: ``lines`` (name ``<image>_axes``), one path along the left
        and bottom edges with a tick out and back at each value, pointing away from the
        image; a text per tick below (x) or left of (y) its tick's end; the x label
        centred below the x values, the y label above the left edge.
    """
    c = np.asarray(image.center, dtype=float)
    w, h = (float(v) for v in image.size)
    x0, y0, z = c[0] - w / 2, c[1] - h / 2, c[2] + LIFT
    tick = TICK * max(w, h)

    def at(px: float, py: float) -> Array:
        return np.array([px, py, z])

    def along(axis: Axis, value: float, start: float, length: float) -> float:
        return start + (value - axis.lo) / (axis.hi - axis.lo) * length

    xs = [along(x, v, x0, w) for v in x.ticks]
    ys = [along(y, v, y0, h) for v in y.ticks]
    # One path: down the left edge with a tick out and back at each y value (top to
    # bottom), then along the bottom edge with a tick at each x value (left to right).
    path = [at(x0, y0 + h)]
    for py in sorted(ys, reverse=True):
        path += [at(x0, py), at(x0 - tick, py), at(x0, py)]
    path.append(at(x0, y0))
    for px in sorted(xs):
        path += [at(px, y0), at(px, y0 - tick), at(px, y0)]
    path.append(at(x0 + w, y0))
    texts = [
        Text(f"{image.name}_x{i}", at(px, y0 - 1.5 * tick), tick_text(v))
        for i, (v, px) in enumerate(zip(x.ticks, xs, strict=True))
    ]
    texts += [
        Text(f"{image.name}_y{i}", at(x0 - 1.5 * tick, py), tick_text(v), "center-right")
        for i, (v, py) in enumerate(zip(y.ticks, ys, strict=True))
    ]
    texts.append(Text(f"{image.name}_xlabel", at(c[0], y0 - 4.5 * tick), x.label))
    texts.append(
        Text(f"{image.name}_ylabel", at(x0 - 1.5 * tick, y0 + h + tick), y.label, "bottom-center")
    )
    lines = Polyline(f"{image.name}_axes", np.array(path), (0.15, 0.15, 0.15), 1.5)
    return (lines, *texts)
