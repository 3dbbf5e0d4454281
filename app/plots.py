"""Live uPlot charts for one client, with a numeric x axis, resent at most every ``min_interval``.

A plot's data is resent whole on every assignment (viser's uPlot has no append), so the
lesson keeps a rolling window and this module throttles: a changed plot is sent at once if
the last send was more than ``min_interval`` ago, else remembered and sent by
:meth:`PlotDrawer.flush` when due.

Axes are fitted here, not left to uPlot's autoscale: :func:`axis_range` picks "nice" bounds
(1, 2, 5 × 10^k steps) around the data from the first sample on (never a placeholder 0–100
or a one-tick axis), a log scale where the positive values span more than two decades, and
only the series with ``fit`` (reference curves may leave the chart). The y ticks are sent
with their labels in real values ("0.0001", "10⁻⁵": uPlot's own keep three decimals), and a
series mostly below a log axis' floor is drawn on it, dashed, its label saying so. The plots
of one panel that share an x label (time) share one x window. Bounds only change when the
data leaves them, so the chart options are resent rarely.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from jacobian_tutor.app.sanitize import finite_series, rgb8
from jacobian_tutor.app.viser_internals.wire import set_prop
from jacobian_tutor.lessons.framework.view import Plot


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


def plot_series(
    plot: Plot, floored: Sequence[bool] = (), floor: float = 0.0
) -> tuple[dict[str, Any], ...]:
    """uPlot series options: the x series, then one coloured line per series; a series the
    log axis' ``floor`` holds up (``floored``) is dashed and labelled "≤ floor"."""
    first: dict[str, Any] = {"label": plot.x_label}
    lines = []
    for i, s in enumerate(plot.series):
        line: dict[str, Any] = {"label": s.label, "stroke": _css(s.color), "width": 2}
        if i < len(floored) and floored[i]:
            line.update(label=f"{s.label} (≤ {tick_label(floor, 0.0, log=True)}: at the floor)")
            line.update(dash=[6, 4], width=2.5)
        lines.append(line)
    return (first, *lines)


LOG_DECADES = 2.0  # positive values spanning more than this many decades: log scale
MAX_DECADES = 4  # a log axis shows at most this many decades (what lies below sits on its floor)
MIN_X_SPAN = 1.0  # an x window (time) is at least this wide
Scales = tuple[tuple[float, float], tuple[float, float], bool]  # x range, y range, y log


def nice_step(span: float) -> float:
    """A tick step of 1, 2 or 5 × 10^k giving about four steps over ``span`` (> 0)."""
    raw = span / 4.0
    base = 10.0 ** math.floor(math.log10(raw))
    return next(m * base for m in (1.0, 2.0, 5.0, 10.0) if m * base >= raw * 0.999)


def axis_range(
    values: np.ndarray, min_span: float = 0.0, allow_log: bool = True
) -> tuple[float, float, bool]:
    """``(lo, hi, log)``: nice bounds around the finite ``values`` (at least ``min_span``
    wide, at least one tick step), on a log scale when ``allow_log`` and they are positive
    and span more than :data:`LOG_DECADES` decades (at most :data:`MAX_DECADES` shown).
    Values within 1e-9 of the largest magnitude count as 0 (round-off is not a decade), and
    so do values below 1e-15."""
    v = values[np.isfinite(values)]
    if v.size == 0:
        return 0.0, 1.0, False
    top = float(np.max(np.abs(v)))
    v = np.where(np.abs(v) <= max(1e-9 * top, 1e-15), 0.0, v)  # round-off (and 1e-16) is 0
    top = float(np.max(np.abs(v)))
    lo, hi = float(v.min()), float(v.max())
    positive = v[v > 0]
    if allow_log and positive.size and lo >= 0 and hi / positive.min() > 10.0**LOG_DECADES:
        top_decade = math.ceil(math.log10(hi))
        low = max(math.floor(math.log10(positive.min())), top_decade - MAX_DECADES)
        return 10.0**low, 10.0**top_decade, True
    span = hi - lo
    if span < max(min_span, 1e-3 * top) or span == 0.0:
        span = max(min_span, 0.2 * top) if top > 0 else max(min_span, 1.0)
        if min_span or top == 0.0:
            hi = lo + span
        else:
            lo, hi = lo - span / 2.0, hi + span / 2.0
    step = nice_step(span)
    digits = max(0, 1 - math.floor(math.log10(step)))
    start = round(math.floor(lo / step + 1e-9) * step, digits)
    end = round(math.ceil(hi / step - 1e-9) * step, digits)
    if float(v.min()) >= 0.0 and start < 0.0:
        start = 0.0  # a quantity that is never negative starts at 0
    return start + 0.0, end + 0.0, False  # + 0.0: no -0.0 on the axis


def y_ticks(scales: Scales) -> list[float]:
    """Where the y axis has its ticks: each decade of a log axis (from its floor up), the
    multiples of :func:`nice_step` (about four steps) of a linear one."""
    (_, _), (y0, y1), log = scales
    if log:
        lo, hi = round(math.log10(y0)), round(math.log10(y1))
        return [10.0**k for k in range(lo, hi + 1)]
    if not y1 > y0:
        return [y0]
    step = nice_step(y1 - y0)
    k0, k1 = math.ceil(y0 / step - 1e-9), math.floor(y1 / step + 1e-9)
    return [float(f"{k * step:.12g}") + 0.0 for k in range(k0, k1 + 1)]


def _superscript(k: int) -> str:
    return str(k).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))


def tick_label(value: float, step: float, log: bool = False) -> str:
    """A y tick in real values, the way a person writes it: "0.001", "2,500", "0.25";
    a decade outside 0.001–10,000 as "10⁻⁵"; a linear tick finer than 0.0001 as "2×10⁻⁵".

    uPlot's own labels keep three decimals (1e-5 printed "0"); the app sends them instead."""
    if value == 0.0:
        return "0"
    if log:
        k = round(math.log10(value))
        return f"{value:,.{max(0, -k)}f}" if -3 <= k <= 4 else f"10{_superscript(k)}"
    decimals = max(0, -math.floor(math.log10(step) + 1e-9)) if step > 0 else 0
    if decimals <= 4:
        return f"{value:,.{decimals}f}"
    k = math.floor(math.log10(abs(value)) + 1e-9)
    mantissa = round(value / 10.0**k, 3)
    return f"{mantissa:g}×10{_superscript(k)}"


def on_scale(data: tuple[np.ndarray, ...], scales: Scales) -> tuple[np.ndarray, ...]:
    """The data as drawn: on a log axis, values below its floor (zeros) sit on the floor."""
    (_, _), (y0, _), log = scales
    ys = [np.maximum(y, y0) for y in data[1:]] if log else list(data[1:])
    return (data[0], *ys)


FLOOR_SHARE = 0.5  # a series with at least this share of its samples below a log floor sits on it


def at_floor(plot: Plot, scales: Scales) -> list[bool]:
    """Per series: whether a log axis' floor holds it up — at least :data:`FLOOR_SHARE` of its
    samples below the floor (drawn on it, dashed, and its label says so). A series that only
    starts there (a distance or progress from 0 at t = 0) is not: its curve rises off the
    floor in sight, and calling it "at the floor" would say the opposite of the picture."""
    (_, _), (y0, _), log = scales
    if not log:
        return [False] * len(plot.series)
    out = []
    for s in plot.series:
        y = np.asarray(s.y, dtype=float).ravel()
        y = y[np.isfinite(y)]
        out.append(bool(y.size) and float(np.mean(y < y0 * (1 - 1e-9))) >= FLOOR_SHARE)
    return out


def fit_scales(plot: Plot, x_range: tuple[float, float]) -> Scales:
    """The chart's ranges: the shared x window, and y from the series that fit."""
    fitted = [np.asarray(s.y, dtype=float).ravel() for s in plot.series if s.fit]
    if not fitted:
        fitted = [np.asarray(s.y, dtype=float).ravel() for s in plot.series]
    ys = np.concatenate(fitted) if fitted else np.zeros(1)
    lo, hi, log = axis_range(ys)
    return x_range, (lo, hi), log


def x_windows(plots: Sequence[Plot]) -> dict[str, tuple[float, float]]:
    """One x window per x label over the panel's plots (time: every plot the same window)."""
    out: dict[str, tuple[float, float]] = {}
    for label in {p.x_label for p in plots}:
        xs = [np.asarray(p.x, dtype=float).ravel() for p in plots if p.x_label == label]
        x = np.concatenate(xs) if xs else np.zeros(1)
        # x is always linear: samples from t = 0.01 to 18 s span three decades, but a
        # time axis drawn from 0.01 to 100 would squeeze the data into its last fifth.
        span = MIN_X_SPAN if label.endswith("[s]") else 0.0  # a time axis: at least 1 s
        lo, hi, _ = axis_range(x, span, allow_log=False)
        out[label] = (lo, hi)
    return out


def scale_options(scales: Scales) -> tuple[dict[str, Any], tuple[dict[str, Any], ...]]:
    """uPlot ``scales`` and ``axes`` for ranges: static bounds, log y when asked, the y ticks
    and their labels in real values (:func:`y_ticks`, :func:`tick_label`), and a y axis wide
    enough for them (no clipped "10,000"). A log axis reaches half a decade below its floor,
    so a series held up by the floor is drawn above the bottom edge, not on it."""
    (x0, x1), (y0, y1), log = scales
    ticks = y_ticks(scales)
    step = 0.0 if log or len(ticks) < 2 else ticks[1] - ticks[0]
    labels = [tick_label(v, step, log) for v in ticks]
    bottom = y0 / 10**0.5 if log else y0
    y: dict[str, Any] = {"auto": False, "range": [float(f"{bottom:.12g}"), y1]}
    if log:
        y.update(distr=3, log=10)
    size = 16 + 7 * max((len(t) for t in labels), default=1)
    axis: dict[str, Any] = {"size": size, "splits": ticks, "values": labels}
    if log:  # short, thin ticks at the decades, not a black bar beside the labels
        axis["ticks"] = {"size": 3, "width": 1}
    return (
        {"x": {"time": False, "auto": False, "range": [x0, x1]}, "y": y},
        ({}, axis),
    )


@dataclass
class _Chart:
    handle: Any
    layout: tuple  # title, x label and series labels: a change means a new chart
    data: tuple[np.ndarray, ...]
    sent_at: float
    scales: Scales
    floored: tuple[bool, ...] = ()  # per series: held up by the log axis' floor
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
        self.windows: dict[str, tuple[float, float]] = {}  # x window per x label, this view
        self._plots: Sequence[Plot] = ()  # the latest view's plots
        self._windows_stale = False  # windows not yet fitted to them (done when a send is due)
        self.sends = 0  # data assignments made (for tests)

    def draw(self, plots: Sequence[Plot], now: float) -> float | None:
        """Create, update (throttled) or remove charts; return when :meth:`flush` is due.

        A chart's new data is only converted and compared when it is due to be sent (at
        most every ``min_interval``): views arrive at up to 60 Hz, plots leave at 2-4 Hz
        (:data:`app.gui.PLOT_INTERVAL`).
        """
        seen = set()
        self._plots, self._windows_stale = plots, True
        for plot in plots:
            seen.add(plot.name)
            layout = (plot.title, plot.x_label, tuple(s.label for s in plot.series))
            chart = self.charts.get(plot.name)
            if chart is not None and chart.layout != layout:
                chart.handle.remove()
                chart = None
            if chart is None:
                scales = fit_scales(plot, self._window(plot.x_label))
                data = on_scale(plot_data(plot), scales)
                floored = tuple(at_floor(plot, scales))
                handle = self._add(plot, data, scales, floored)
                self.charts[plot.name] = _Chart(handle, layout, data, now, scales, floored)
            else:
                chart.pending = plot
        for name in [n for n in self.charts if n not in seen]:
            self.charts.pop(name).handle.remove()
        return self.flush(now)

    def _add(
        self,
        plot: Plot,
        data: tuple[np.ndarray, ...],
        scales: Scales,
        floored: tuple[bool, ...] = (),
    ) -> Any:
        options, axes = scale_options(scales)
        return self.gui.add_uplot(
            data,
            plot_series(plot, floored, scales[1][0]),  # type: ignore[arg-type]
            title=plot.title,
            scales=options,  # type: ignore[arg-type]
            axes=({"label": plot.x_label}, axes[1]),  # type: ignore[typeddict-item,arg-type]
            aspect=2.0,
            padding=(12, 24, 0, 0),  # room above the top tick label (viser's default is 0)
        )

    def _window(self, x_label: str) -> tuple[float, float]:
        """The shared x window of ``x_label`` over the latest plots (fitted once per view,
        and only for a view whose data is sent: most views are not)."""
        if self._windows_stale:
            self.windows, self._windows_stale = x_windows(self._plots), False
        return self.windows.get(x_label, (0.0, 1.0))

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
            plot, chart.pending = chart.pending, None
            scales = fit_scales(plot, self._window(plot.x_label))
            data = on_scale(plot_data(plot), scales)
            if not _same_data(chart.data, data):
                if scales != chart.scales:  # the data left the bounds: new ranges first
                    options, axes = scale_options(scales)
                    chart.handle.scales = options
                    chart.handle.axes = ({"label": plot.x_label}, axes[1])
                    chart.scales = scales
                floored = tuple(at_floor(plot, scales))
                if floored != chart.floored:  # a series reached (or left) the floor
                    chart.handle.series = plot_series(plot, floored, scales[1][0])
                    chart.floored = floored
                set_prop(chart.handle, "data", data)
                chart.data, chart.sent_at = data, now
                self.sends += 1
        return due

    def remove(self) -> None:
        for chart in self.charts.values():
            chart.handle.remove()
        self.charts.clear()
