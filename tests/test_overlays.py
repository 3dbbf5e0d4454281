"""Polylines and point clouds share one drawing path (OverlayDrawer._draw_set), and
sanitize's matrix readers share one check (finite_array): what each sends, hides and rejects."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_renderer import FakeClient, kinds

from jacobian_tutor.app import sanitize
from jacobian_tutor.app.overlays import OverlayDrawer, node_name
from jacobian_tutor.lessons.framework.view import Points, Polyline

LINE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
NAN_LINE = np.full((3, 3), math.nan)


@pytest.fixture
def client():
    c = FakeClient()
    yield c
    c.server.stop()


def _props(messages, name):
    """Every prop an update message set on the node ``name``."""
    out: dict = {}
    for m in messages:
        if type(m).__name__ == "SceneNodeUpdateMessage" and m.name == name:
            out.update(m.updates)
    return out


@pytest.mark.parametrize(
    ("overlay", "created", "size_prop", "default", "rows"),
    [  # rows: what two points become (one segment of a line; two points of a cloud)
        (lambda pts, s: Polyline("l", pts, width=s), "LineSegmentsMessage", "thickness", 2.0, 1),
        (lambda pts, s: Points("p", pts, size=s), "PointCloudMessage", "point_size", 0.03, 2),
    ],
    ids=["polyline", "points"],
)
def test_a_set_hides_while_not_finite_and_comes_back_without_being_created_again(
    client, overlay, created, size_prop, default, rows
):
    """Created once, on the first finite points; hidden (not removed, nothing sent) while
    the points are not finite; shown again by an update; a bad size gives the default."""
    drawer = OverlayDrawer(client.scene, size=1.0)
    drawer.draw([overlay(NAN_LINE, 1.0)])  # nothing finite yet: nothing is created
    assert created not in kinds(client.take()) and not drawer.drawn
    drawer.draw([overlay(LINE, math.nan)])  # a NaN size falls back to the default
    assert kinds(client.take()).count(created) == 1
    (path,) = drawer.drawn
    drawn = drawer.drawn[path]
    assert drawn.sent[size_prop] == default and drawn.handle.visible
    drawer.draw([overlay(NAN_LINE, 5.0)])
    sent = client.take()
    assert created not in kinds(sent) and not drawn.handle.visible
    assert drawn.sent[size_prop] == default  # a hidden set sends nothing else
    drawer.draw([overlay(LINE[:2], -1.0)])  # a negative size: the default again
    sent = client.take()
    assert created not in kinds(sent) and drawn.handle.visible
    assert set(_props(sent, path)) >= {"points"} and size_prop not in _props(sent, path)
    assert len(drawn.sent["points"]) == rows
    drawer.draw([overlay(LINE[:2], 3.0)])
    assert _props(client.take(), path).get(size_prop) == 3.0


def test_finite_array_takes_exactly_the_shape_and_finite_numbers():
    eye = sanitize.finite_array(np.eye(3), (3, 3))
    assert eye is not None and eye.dtype == np.float64 and np.array_equal(eye, np.eye(3))
    assert sanitize.finite_array([[1, 2], [3, 4]], (2, 2)).tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert sanitize.finite_array(np.eye(3).ravel(), (3, 3)) is None  # never reshaped
    assert sanitize.finite_array(np.eye(4), (3, 3)) is None
    assert sanitize.finite_array([[1.0, math.inf], [0.0, 1.0]], (2, 2)) is None
    assert sanitize.finite_array("eye", (3, 3)) is None
    assert sanitize.finite_array([[1.0, "x"], [0.0, 1.0]], (2, 2)) is None


def test_pose_worked_example_and_junk():
    """A quarter turn about z at (1, 2, 3): wxyz = (cos 45°, 0, 0, sin 45°)."""
    T = np.eye(4)
    T[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = [1.0, 2.0, 3.0]
    got = sanitize.pose(T)
    assert got is not None
    wxyz, position = got
    assert np.allclose(wxyz, [math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)])
    position[0] = 9.0  # a copy: the caller's matrix is not changed
    assert T[0, 3] == 1.0
    T[1, 1] = math.nan
    assert sanitize.pose(T) is None and sanitize.pose(np.eye(3)) is None
    assert sanitize.pose(None) is None


def test_an_arrow_on_another_is_drawn_thinner_and_above_it(client):
    """jacobian-2dof draws J·θ̇ (green) and the measured v (orange) on the same segment:
    the second is half as thick and lifted above the first, so both colours show; apart
    again, it is drawn as usual."""
    from jacobian_tutor.lessons.framework.view import Arrow

    drawer = OverlayDrawer(client.scene, 1.8, planar=True)
    tip, v = np.array([0.5, 1.0, 0.0]), np.array([-0.3, 0.2, 0.0])
    green = Arrow("v_pred", tip, v, (0.1, 0.7, 0.2), "J·θ̇")
    orange = Arrow("v_meas", tip, v + 1e-4, (1.0, 0.55, 0.0), "v")
    drawer.draw([green, orange])
    a, b = (drawer.drawn[node_name(n)].handle for n in ("v_pred", "v_meas"))
    assert b.shaft_radius == pytest.approx(a.shaft_radius / 2)
    assert b.head_radius == pytest.approx(a.head_radius / 2)
    lift = np.asarray(b.points)[0, :, 2] - np.asarray(a.points)[0, :, 2]
    assert np.all(lift > 1.0 * a.shaft_radius), lift  # above the lower arrow's shaft
    drawer.draw([green, Arrow("v_meas", tip, 2 * v, (1.0, 0.55, 0.0), "v")])
    b = drawer.drawn[node_name("v_meas")].handle
    assert b.shaft_radius == pytest.approx(a.shaft_radius)
    assert np.allclose(np.asarray(b.points)[0, :, 2], 0.0)


def test_a_text_is_a_label_anchored_at_its_position(client):
    """A Text (a map's tick value) becomes one scene label with its anchor at its position;
    moving it sends the position only; a non-finite position hides it (nothing removed)."""
    from jacobian_tutor.lessons.framework.view import Text

    drawer = OverlayDrawer(client.scene, size=1.0, planar=True)
    drawer.draw([Text("tick", np.array([1.0, -0.5, 0.01]), "−90", "center-right")])
    assert kinds(client.take()).count("LabelMessage") == 1
    drawn = drawer.drawn[node_name("tick")]
    assert drawn.sent["anchor"] == "center-right" and drawn.sent["text"] == "−90"
    np.testing.assert_allclose(drawn.handle.position, [1.0, -0.5, 0.01])
    drawer.draw([Text("tick", np.array([1.2, -0.5, 0.01]), "−90", "center-right")])
    sent = client.take()
    assert "LabelMessage" not in kinds(sent)
    np.testing.assert_allclose(drawn.handle.position, [1.2, -0.5, 0.01])
    assert set(_props(sent, node_name("tick"))) <= {"position"}
    drawer.draw([Text("tick", np.array([math.nan, 0.0, 0.0]), "−90", "center-right")])
    assert not drawn.handle.visible and node_name("tick") in drawer.drawn
    drawer.draw([])
    assert not drawer.drawn
