"""The rolling window of plot samples (lessons.framework.history.History)."""

from __future__ import annotations

import math

import numpy as np

from jacobian_tutor.lessons.framework.history import History


def test_history_keeps_the_last_maxlen_samples() -> None:
    """Older samples roll out once maxlen is reached; x and every label stay aligned."""
    h = History(["a", "b"], maxlen=3)
    for i in range(5):
        h.add(i, {"a": 10.0 * i, "b": -i})
    assert list(h.x) == [2.0, 3.0, 4.0]
    assert list(h.y["a"]) == [20.0, 30.0, 40.0] and list(h.y["b"]) == [-2.0, -3.0, -4.0]


def test_a_span_keeps_only_the_samples_of_its_last_seconds() -> None:
    """A sample when the lesson opened (t = 0) and a drag a minute later (60-62 s): with a
    20 s span only the drag is left, x and every label aligned; without one the plot would
    run from 0 to 62 s."""
    h = History(["a", "b"], span=20.0)
    h.add(0.0, {"a": 1.0, "b": 2.0})
    for t in (60.0, 61.0, 62.0):
        h.add(t, {"a": t, "b": -t})
    assert list(h.x) == [60.0, 61.0, 62.0]
    assert list(h.y["a"]) == [60.0, 61.0, 62.0] and list(h.y["b"]) == [-60.0, -61.0, -62.0]
    h.add(81.5, {"a": 0.0})  # 60 and 61 are more than 20 s older than 81.5
    assert list(h.x) == [62.0, 81.5] and len(h.y["b"]) == 2
    unbounded = History(["a"])
    for t in (0.0, 60.0):
        unbounded.add(t, {"a": t})
    assert list(unbounded.x) == [0.0, 60.0]


def test_the_standard_sigma_history_of_a_lesson_forgets_the_idle_minute() -> None:
    """The σ/μ plot (over seconds since the lesson opened) after a minute of reading and a
    drag shows the drag, not 0-62 s."""
    from jacobian_tutor.lessons import catalog

    now = [0.0]
    lesson = catalog.create("error-amplification", "planar2", clock=lambda: now[0])
    for t in (60.0, 61.0, 62.0):
        now[0] = t
        lesson.set_joint(0, 10.0 * t % 90.0)
    x = lesson.view().plots[0].x
    assert lesson.view().plots[0].name == "sigma" and x.min() >= 42.0 and x.max() == 62.0


def test_history_stores_non_finite_and_missing_values_as_zero() -> None:
    """NaN, ±inf and a missing label are stored as 0.0, never NaN on a plot."""
    h = History(["a", "b", "c"])
    h.add(0.0, {"a": math.nan, "b": math.inf})
    assert [h.y[k][0] for k in "abc"] == [0.0, 0.0, 0.0]


def test_history_plot_and_clear() -> None:
    """plot() has one series per label in order with the given colours; clear() empties all."""
    h = History(["a", "b"])
    h.add(0.5, {"a": 1.0, "b": 2.0})
    plot = h.plot("p", "title", "t [s]", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)])
    assert [s.label for s in plot.series] == ["a", "b"]
    assert plot.series[1].color == (0.0, 1.0, 0.0)
    np.testing.assert_array_equal(plot.x, [0.5])
    h.clear()
    assert len(h.x) == 0 and all(len(d) == 0 for d in h.y.values()) and h.labels == ("a", "b")
