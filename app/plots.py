"""Live uPlot charts for one client, with a numeric x axis, resent at most 10 times a second.

A plot's data is resent whole on every assignment (viser's uPlot has no append), so the
lesson keeps a rolling window and this module throttles: a changed plot is sent at once if
the last send was more than ``min_interval`` ago, else remembered and sent by
:meth:`PlotDrawer.flush` when due.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from app.sanitize import finite_series, rgb8
from app.wire import set_prop
from lessons.framework.view import Plot


def _css(color: Any) -> str:
    r, g, b = rgb8(color)
    return f"rgb({r}, {g}, {b})"


def plot_data(plot: Plot) -> tuple[np.ndarray, ...]:
    """``(x, y1, y2, …)`` as equal-length finite float64 arrays (at least one sample)."""
    n = int(np.asarray(plot.x).size)
    x = finite_series(plot.x, n)
    ys = [finite_series(s.y, n) for s in plot.series]
    if n == 0:
        return (np.zeros(1), *[np.zeros(1) for _ in ys])
    return (x, *ys)


def plot_series(plot: Plot) -> tuple[dict[str, Any], ...]:
    """uPlot series options: the x series, then one coloured line per series."""
    first: dict[str, Any] = {"label": plot.x_label}
    lines = [{"label": s.label, "stroke": _css(s.color), "width": 2} for s in plot.series]
    return (first, *lines)


@dataclass
class _Chart:
    handle: Any
    layout: tuple  # title, x label and series labels: a change means a new chart
    data: tuple[np.ndarray, ...]
    sent_at: float
    pending: Plot | None = None  # the latest plot, turned into data only when it is due


def _same_data(a: tuple[np.ndarray, ...], b: tuple[np.ndarray, ...]) -> bool:
    return len(a) == len(b) and all(
        x.shape == y.shape and np.array_equal(x, y) for x, y in zip(a, b, strict=True)
    )


class PlotDrawer:
    """The view's plots as uPlot charts in one client's panel."""

    def __init__(self, gui: viser.GuiApi, min_interval: float = 0.1) -> None:
        self.gui = gui
        self.min_interval = min_interval
        self.charts: dict[str, _Chart] = {}
        self.sends = 0  # data assignments made (for tests)

    def draw(self, plots: Sequence[Plot], now: float) -> float | None:
        """Create, update (throttled) or remove charts; return when :meth:`flush` is due.

        A chart's new data is only converted and compared when it is due to be sent (at
        most every ``min_interval``): views arrive at up to 60 Hz, plots leave at 10 Hz.
        """
        seen = set()
        for plot in plots:
            seen.add(plot.name)
            layout = (plot.title, plot.x_label, tuple(s.label for s in plot.series))
            chart = self.charts.get(plot.name)
            if chart is not None and chart.layout != layout:
                chart.handle.remove()
                chart = None
            if chart is None:
                data = plot_data(plot)
                self.charts[plot.name] = _Chart(self._add(plot, data), layout, data, now)
            else:
                chart.pending = plot
        for name in [n for n in self.charts if n not in seen]:
            self.charts.pop(name).handle.remove()
        return self.flush(now)

    def _add(self, plot: Plot, data: tuple[np.ndarray, ...]) -> Any:
        return self.gui.add_uplot(
            data,
            plot_series(plot),  # type: ignore[arg-type]
            title=plot.title,
            scales={"x": {"time": False, "auto": True}, "y": {"auto": True}},
            axes=({"label": plot.x_label}, {}),  # type: ignore[typeddict-item]
            aspect=2.0,
        )

    def flush(self, now: float) -> float | None:
        """Send pending data whose interval has passed; return the next due time or None."""
        due: float | None = None
        for chart in self.charts.values():
            if chart.pending is None:
                continue
            at = chart.sent_at + self.min_interval
            if now < at:
                due = at if due is None else min(due, at)
                continue
            data, chart.pending = plot_data(chart.pending), None
            if not _same_data(chart.data, data):
                set_prop(chart.handle, "data", data)
                chart.data, chart.sent_at = data, now
                self.sends += 1
        return due

    def remove(self) -> None:
        for chart in self.charts.values():
            chart.handle.remove()
        self.charts.clear()
