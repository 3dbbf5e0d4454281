"""Live uPlot charts for one client, with a numeric x axis, resent at most every ``min_interval``.

A plot's data is resent whole on every assignment (viser's uPlot has no append), so the
lesson keeps a rolling window and this module throttles: a changed plot is sent at once if
the last send was more than ``min_interval`` ago, else remembered and sent by
:meth:`PlotDrawer.flush` when due.

Axes are fitted here, not left to uPlot's autoscale: :func:`axis_range` picks "nice" bounds
(1, 2, 5 × 10^k steps) around the data from the first sample on (never a placeholder 0–100
or a one-tick axis), a log scale where the positive values span more than two decades, and
only the series with ``fit`` (reference curves may leave the chart). The plots of one panel
that share an x label (time) share one x window. Bounds only change when the data leaves
them, so the chart options are resent rarely.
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


def plot_series(plot: Plot) -> tuple[dict[str, Any], ...]:
    """uPlot series options: the x series, then one coloured line per series."""
    first: dict[str, Any] = {"label": plot.x_label}
    lines = [{"label": s.label, "stroke": _css(s.color), "width": 2} for s in plot.series]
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


FINEST_TICK = 1e-3  # uPlot's tick labels keep 3 decimals: a finer step prints "0, 0, 0"


def y_exponent(scales: Scales) -> int:
    """``k`` (a multiple of 3) such that the y axis drawn in units of 10^-k has ticks of at
    least :data:`FINEST_TICK` (0 when they already have): tiny errors (1e-5 m on a log axis,
    a 2e-4 step) get readable ticks and an axis label "×10⁻ᵏ"."""
    (_, _), (y0, y1), log = scales
    finest = y0 if log else nice_step(y1 - y0) / 2.0 if y1 > y0 else 1.0
    if not (finest > 0.0 and math.isfinite(finest)) or finest >= FINEST_TICK * 0.999:
        return 0
    return 3 * math.ceil((math.log10(FINEST_TICK / finest) - 1e-9) / 3.0)


def _superscript(k: int) -> str:
    return str(k).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))


def y_label(scales: Scales) -> str:
    """The y axis' unit label: "×10⁻⁶" when drawn in those units, else ""."""
    k = y_exponent(scales)
    return f"×10{_superscript(-k)}" if k else ""


def on_scale(data: tuple[np.ndarray, ...], scales: Scales) -> tuple[np.ndarray, ...]:
    """The data as drawn: on a log axis, values below its floor (zeros) sit on the floor;
    in units of 10^-k where :func:`y_exponent` says so."""
    (_, _), (y0, _), log = scales
    factor = 10.0 ** y_exponent(scales)
    ys = [np.maximum(y, y0) for y in data[1:]] if log else list(data[1:])
    if factor != 1.0:
        ys = [y * factor for y in ys]
    return (data[0], *ys)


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


def _tick_chars(lo: float, hi: float, log: bool) -> int:
    """Characters of the widest y tick label uPlot will write (its default formatting)."""
    if log:
        return max(len(f"{lo:,g}"), len(f"{hi:,.0f}") if hi >= 1 else len(f"{lo:g}"))
    step = nice_step(hi - lo) / 2.0
    decimals = max(0, -math.floor(math.log10(step))) if step > 0 else 0
    return max(len(f"{v:,.{decimals}f}") for v in (lo, hi))


def scale_options(scales: Scales) -> tuple[dict[str, Any], tuple[dict[str, Any], ...]]:
    """uPlot ``scales`` and ``axes`` for ranges: static bounds, log y when asked, and a y axis
    wide enough for its tick labels (no clipped "10,000")."""
    (x0, x1), (y0, y1), log = scales
    factor = 10.0 ** y_exponent(scales)
    y0, y1 = (float(f"{v * factor:.12g}") for v in (y0, y1))  # 0.1, not 0.09999999999999999
    y: dict[str, Any] = {"auto": False, "range": [y0, y1]}
    if log:
        y.update(distr=3, log=10)
    size = 16 + 7 * _tick_chars(y0, y1, log)
    axis: dict[str, Any] = {"size": size}
    if log:  # uPlot marks 1…9 × 10^k: short, thin ticks, not a black bar beside the labels
        axis["ticks"] = {"size": 3, "width": 1}
    if factor != 1.0:
        axis["label"] = y_label(scales)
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
                handle = self._add(plot, data, scales)
                self.charts[plot.name] = _Chart(handle, layout, data, now, scales)
            else:
                chart.pending = plot
        for name in [n for n in self.charts if n not in seen]:
            self.charts.pop(name).handle.remove()
        return self.flush(now)

    def _add(self, plot: Plot, data: tuple[np.ndarray, ...], scales: Scales) -> Any:
        options, axes = scale_options(scales)
        return self.gui.add_uplot(
            data,
            plot_series(plot),  # type: ignore[arg-type]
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
                set_prop(chart.handle, "data", data)
                chart.data, chart.sent_at = data, now
                self.sends += 1
        return due

    def remove(self) -> None:
        for chart in self.charts.values():
            chart.handle.remove()
        self.charts.clear()
