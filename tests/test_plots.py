"""Plot axes (app/plots.py): fitted from the first sample, nice, log where values span
decades, one time window per panel, reference curves never set the scale."""

from __future__ import annotations

import math

import numpy as np
import pytest
import viser
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobian_tutor.app.plots import (
    MAX_DECADES,
    PlotDrawer,
    at_floor,
    axis_range,
    fit_scales,
    nice_step,
    on_scale,
    plot_series,
    scale_options,
    x_windows,
)
from jacobian_tutor.lessons.catalog import create
from jacobian_tutor.lessons.framework.view import Plot, Series

pytestmark = pytest.mark.timeout(60)

finite = st.floats(-1e6, 1e6, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(finite, min_size=1, max_size=30))
def test_axis_range_holds_the_data_with_at_least_one_tick_step(values):
    """The bounds hold every value, are ordered, and span at least one nice tick step."""
    v = np.array(values)
    lo, hi, log = axis_range(v)
    assert lo < hi
    top = np.max(np.abs(v))
    significant = v[np.abs(v) > max(1e-9 * top, 1e-15)]
    significant = significant if significant.size else np.zeros(1)
    if log:
        positive = significant[significant > 0]
        assert hi >= positive.max() and math.log10(hi / lo) > 2
        # the floor holds the smallest value, or the axis shows its MAX_DECADES decades
        assert lo <= positive.min() or math.log10(hi / lo) == pytest.approx(MAX_DECADES)
    else:
        assert lo <= significant.min() + 1e-9 * (1 + top) and hi >= significant.max() - 1e-9 * (
            1 + top
        )
        assert (hi - lo) >= nice_step(hi - lo) * 0.999


def test_worked_examples_of_axis_ranges():
    """The measured defects: one sample, a tiny span, decades, round-off, a constant 0."""
    assert axis_range(np.array([0.746])) == (0.65, 0.85, False)  # one sample: two ticks+
    assert axis_range(np.array([0.0, 0.001]), 1.0) == (0.0, 1.0, False)  # t: at least 1 s
    assert axis_range(np.array([1.0, 2000.0, 4000.0])) == (1.0, 10000.0, True)  # decades
    assert axis_range(np.array([1e-16, 0.3])) == (0.0, 0.3, False)  # 1e-16 is 0
    assert axis_range(np.array([0.0])) == (0.0, 1.0, False)
    assert axis_range(np.array([-0.2, 3.1])) == (-1.0, 4.0, False)


def test_y_axis_is_wide_enough_for_its_labels():
    """A log axis up to 10,000 gets room for six characters (not clipped to "0,000")."""
    _, axes = scale_options(((0.0, 1.0), (1.0, 10000.0), True))
    assert axes[1]["size"] >= 16 + 7 * len("10,000")


def test_ticks_are_labelled_in_real_values():
    """uPlot's own tick labels keep three decimals (an error of 1e-5 m printed "0"), and the
    old fix drew "×10⁻³" with ticks 1,000 / 10 / 0.1. The app sends the ticks and their
    labels: real values, the data unscaled."""
    examples = [  # values, the tick labels, the drawn y range
        ([1e-5, 0.01, 0.3], ["10⁻⁴", "0.001", "0.01", "0.1", "1"], [1e-4 / 10**0.5, 1.0]),
        ([1e-7, 1e-4], ["10⁻⁷", "10⁻⁶", "10⁻⁵", "10⁻⁴"], [1e-7 / 10**0.5, 1e-4]),
        ([0.0001, 0.0003], ["1×10⁻⁴", "1.5×10⁻⁴", "2×10⁻⁴", "2.5×10⁻⁴", "3×10⁻⁴"], None),
        ([0.5, 2.0], ["0.5", "1.0", "1.5", "2.0"], [0.5, 2.0]),
        ([1.0, 4000.0], ["1", "10", "100", "1,000", "10,000"], [1.0 / 10**0.5, 10000.0]),
    ]
    for values, labels, drawn in examples:
        lo, hi, log = axis_range(np.array(values))
        scales = ((0.0, 1.0), (lo, hi), log)
        options, axes = scale_options(scales)
        assert axes[1]["values"] == labels, values
        assert len(axes[1]["splits"]) == len(labels) and "label" not in axes[1]
        if drawn is not None:
            assert options["y"]["range"] == pytest.approx(drawn), values
        y = np.array(values)
        expected = np.maximum(y, lo) if log else y  # below a log floor: on it, not scaled
        assert on_scale((np.zeros(y.size), y), scales)[1] == pytest.approx(expected)


def test_a_series_below_the_log_floor_is_drawn_on_it_dashed_and_says_so():
    """velocity-control's DLS and transpose rates sat invisible on the log axis' floor: a
    series with samples below the floor is dashed, labelled "≤ floor", and the axis reaches
    below the floor so the dashed line is not the chart's edge."""
    t = np.linspace(0.0, 1.0, 5)
    plot = Plot(
        "rates",
        "‖θ̇‖",
        "t [s]",
        t,
        (Series("inverse", np.array([1.0, 10.0, 100.0, 1000.0, 1e4])), Series("DLS", np.zeros(5))),
    )
    scales = fit_scales(plot, (0.0, 1.0))
    assert scales[2] and scales[1][0] > 0.0
    assert at_floor(plot, scales) == [False, True]
    series = plot_series(plot, at_floor(plot, scales), scales[1][0])
    assert "dash" not in series[1] and series[2]["dash"]
    assert series[2]["label"].startswith("DLS (≤ ") and "floor" in series[2]["label"]
    options, _ = scale_options(scales)
    assert options["y"]["range"][0] < scales[1][0]  # the floor line is above the edge
    assert at_floor(plot, ((0.0, 1.0), (0.0, 1e4), False)) == [False, False]  # linear: none


class FakeGui:
    """Just enough of viser's GUI API: a client-less server's."""

    def __init__(self) -> None:
        self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)

    def __enter__(self):
        return self.server.gui

    def __exit__(self, *exc):
        self.server.stop()


def _plot(name, x, *series):
    return Plot(name, name, "t [s]", np.asarray(x, float), tuple(series))


def test_one_time_window_per_panel_and_reference_curves_do_not_set_the_scale():
    """Two time plots of different lengths share one x window; a diverging theory curve
    (fit=False) leaves the y range to the measured one."""
    with FakeGui() as gui:
        drawer = PlotDrawer(gui)
        short = _plot("a", [4.0, 5.0], Series("m", np.array([1.0, 2.0])))
        t = np.linspace(0.0, 5.0, 20)
        measured = Series("‖e‖", np.exp(-t))
        theory = Series("theory", np.exp(3 * t), fit=False)
        long = _plot("b", t, measured, theory)
        drawer.draw([short, long], now=0.0)
        a, b = drawer.charts["a"], drawer.charts["b"]
        assert a.scales[0] == b.scales[0]
        assert a.scales[0][0] <= 0.0 and a.scales[0][1] >= 5.0
        assert b.scales[1][1] <= 1.0  # the measured ‖e‖ <= 1 sets the top, not e^(3t)
        props = b.handle._impl.props
        assert (
            props.scales["x"]["range"] == list(b.scales[0]) and props.scales["x"]["time"] is False
        )


def test_a_time_window_is_linear_even_when_the_samples_span_decades():
    """t from 0.01 to 18 s spans three decades; the window is 0–20 s, not 0.01–100 (which
    squeezed a live history into the last fifth of the chart)."""
    t = np.concatenate([[0.0, 0.01], np.linspace(1.0, 18.0, 50)])
    assert x_windows([_plot("a", t, Series("y", t))]) == {"t [s]": (0.0, 20.0)}
    late = np.linspace(8.4, 15.0, 200)  # a rolling history after 15 s
    assert x_windows([_plot("a", late, Series("y", late))]) == {"t [s]": (8.0, 16.0)}


def test_the_range_follows_the_data_when_it_leaves_the_bounds():
    """A joint rate that blows up through decades turns the axis logarithmic."""
    with FakeGui() as gui:
        drawer = PlotDrawer(gui, min_interval=0.0)
        drawer.draw([_plot("r", [0.0, 0.1], Series("‖θ̇‖", np.array([0.5, 0.6])))], now=0.0)
        assert drawer.charts["r"].scales[2] is False
        rates = np.array([0.5, 0.6, 5.0, 400.0])
        drawer.draw([_plot("r", [0.0, 0.1, 0.2, 0.3], Series("‖θ̇‖", rates))], now=1.0)
        chart = drawer.charts["r"]
        assert chart.scales[2] is True and chart.scales[1] == (0.1, 1000.0)
        assert chart.handle._impl.props.scales["y"]["distr"] == 3


def test_manipulability_plots_name_the_jacobian_of_the_readout():
    """On a spatial arm the μ plot says which Jacobian it shows, as its readout does."""
    lesson = create("manipulability", "ur5")
    view = lesson.view()
    titles = {p.name: p.title for p in view.plots}
    labels = [r.label for r in view.readouts]
    assert "J_v" in titles["mu"] and any("μ of J_v" in label for label in labels)


# -- the first view (app/framing.py) ------------------------------------------------------


@pytest.mark.parametrize(
    ("lesson_id", "robot"),
    [("singularity-lock", "planar2"), ("manipulability", "ur5"), ("screw-axes", "panda")],
)
def test_the_first_view_frames_everything_the_view_draws(lesson_id, robot):
    """Every point the view must show (arm, target, overlays, the heat map) projects inside
    the canvas, and the content fills a good part of it (not a speck)."""
    from jacobian_tutor.app.framing import camera_for_view, project, view_points

    lesson = create(lesson_id, robot)
    fov, aspect = math.radians(75.0), 678 / 900
    position, look_at = camera_for_view(lesson.view(), lesson.robot, fov, aspect)
    uv = project(view_points(lesson.view(), lesson.robot), position, look_at, fov, aspect)
    assert np.all(np.abs(uv) <= 0.9), (uv.min(axis=0), uv.max(axis=0))
    assert np.max(uv.max(axis=0) - uv.min(axis=0)) >= 1.4


def test_spatial_ellipsoids_are_drawn_at_a_scale_that_never_hides_the_robot():
    """At the home posture the velocity ellipsoid's largest semi-axis is at most 0.2 of the
    reach, and the panel states the round scale it is drawn at."""
    from jacobian_tutor.lessons.framework.panel import ellipsoid_scale

    for robot in ("panda", "ur5"):
        lesson = create("manipulability", robot)
        r = lesson.robot
        ellipsoid = next(o for o in lesson.view().overlays if o.name == "velocity_ellipsoid")
        q0 = r.neutral()
        reach = float(np.linalg.norm(r.fk(q0)[:3, 3]))
        s = ellipsoid_scale(r)
        sigma = np.linalg.svd(r.task_jacobian(q0)[:3], compute_uv=False)[0]
        assert s * sigma <= 0.2 * reach + 1e-12
        assert f"{s:g}".lstrip("0.").strip("0") in {"1", "2", "5"}
        texts = [x.text for x in lesson.view().readouts]
        assert any(f"drawn as {s:g} m" in t for t in texts), texts
        assert np.max(np.linalg.norm(ellipsoid.axes, axis=0)) < reach


# -- numbers (lessons/framework/formatting.py) --------------------------------------------


def test_round_off_is_zero_and_zero_has_no_sign():
    """1e-16 noise and -0.0001 at three decimals are shown as 0.000, never -0.000."""
    from jacobian_tutor.lessons.framework.formatting import fmt, fmt_matrix, fmt_vector

    assert fmt(2.2e-16) == fmt(-4.6e-17) == fmt(-0.0) == "0.000"
    assert fmt(-0.0004) == "-4.00e-04"  # a real small value keeps its sign
    assert fmt(-0.00001, digits=2) == "-1.0e-05"
    assert fmt(-1e-13) == "0.000"
    assert fmt_vector([1e-17, -0.0, 0.5]) == "(0.000, 0.000, 0.500)"
    assert "-0.000" not in fmt_matrix([[-1e-17, -0.00004], [1.0, -2.0]])


@settings(max_examples=200, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e9, max_value=1e9))
def test_fmt_never_shows_a_negative_zero(x):
    """Whatever the value, the text is never a minus sign followed by zeros only."""
    from jacobian_tutor.lessons.framework.formatting import fmt

    text = fmt(x)
    assert not (text.startswith("-") and set(text[1:].split("e")[0]) <= set("0."))


# -- labels (app/overlays.py) --------------------------------------------------------------


def test_labels_at_the_same_tip_are_stacked_not_drawn_over_each_other():
    """J·θ̇ and the measured v coincide: their labels are placed apart; every pair of
    labels of a lesson's arrows is at least size/15 apart."""
    from prediction_checks import commit_predictions

    from jacobian_tutor.app.overlays import OverlayDrawer

    drawer = OverlayDrawer(None, 1.8, True)  # label placement needs no scene
    lesson = create("jacobian-2dof")
    commit_predictions(lesson)  # the column arrows wait for the column prediction
    spots = drawer.label_positions(lesson.view().overlays)
    assert len(spots) >= 3
    pts = list(spots.values())
    for i in range(len(pts)):
        for j in range(i):
            assert np.linalg.norm(pts[i] - pts[j]) >= 1.8 / 15 - 1e-9


def test_a_series_that_only_starts_at_zero_is_not_called_at_the_floor():
    """joint-velocity-limits' "progress along ν" labelled all four series "at the floor"
    (each is 0 at t = 0, then rises to 0.1–1 m): only a series that mostly sits below the
    floor is dashed and labelled; one that starts there and rises is drawn as it is."""
    t = np.linspace(0.0, 1.5, 31)
    rising = Series("progress", 0.4 * t)  # 0 at t = 0 only
    flat = Series("scale", np.where(t < 1.2, 0.0, 1e-3))  # on the floor most of the run
    plot = Plot("progress", "progress along ν [m]", "t [s]", t, (rising, flat))
    scales = ((0.0, 1.5), (1e-4, 1.0), True)
    assert at_floor(plot, scales) == [False, True]
    series = plot_series(plot, at_floor(plot, scales), 1e-4)
    assert "floor" not in series[1]["label"] and "dash" not in series[1]
