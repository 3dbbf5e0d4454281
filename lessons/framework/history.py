"""A rolling window of samples for the live plots a lesson shows (pure data, no drawing)."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Collection, Sequence

import numpy as np

from jacobian_tutor.lessons.framework.view import Color, Plot, Series

LIVE_SPAN = 20.0  # s: a live history over wall time shows at most its last 20 s


class History:
    """A rolling window of samples ``(x, {label: value})`` for live plots (pure data): the
    last ``maxlen`` samples, and with ``span`` only those within ``span`` of the newest x.

    A live history records when something changes, so its samples can be sparse: without a
    span, one sample from when the lesson opened and a drag two minutes later make a plot
    from 0 to 120 s with the drag squeezed into its right edge."""

    def __init__(self, labels: Sequence[str], maxlen: int = 200, span: float | None = None) -> None:
        self.labels = tuple(labels)
        self.span = span
        self.x: deque[float] = deque(maxlen=maxlen)
        self.y: dict[str, deque[float]] = {k: deque(maxlen=maxlen) for k in self.labels}

    def add(self, x: float, values: dict[str, float]) -> None:
        """Append one sample; non-finite values are stored as 0.0 (never NaN on a plot)."""
        self.x.append(float(x))
        for k in self.labels:
            v = float(values.get(k, 0.0))
            self.y[k].append(v if math.isfinite(v) else 0.0)
        if self.span is not None:
            while self.x[0] < self.x[-1] - self.span:
                self.x.popleft()
                for d in self.y.values():
                    d.popleft()

    def clear(self) -> None:
        """Forget every sample (the labels stay)."""
        self.x.clear()
        for d in self.y.values():
            d.clear()

    def plot(
        self,
        name: str,
        title: str,
        x_label: str,
        colors: Sequence[Color] = (),
        reference: Collection[str] = (),
    ) -> Plot:
        """The samples as a :class:`Plot`, one series a label (``colors`` or a default palette);
        the labels in ``reference`` are reference curves (theory) that do not set the axes."""
        palette = list(colors) or [
            (0.12, 0.47, 0.71), (1.0, 0.5, 0.05), (0.17, 0.63, 0.17),
            (0.84, 0.15, 0.16), (0.58, 0.4, 0.74), (0.55, 0.34, 0.29), (0.5, 0.5, 0.5),
        ]  # fmt: skip
        series = tuple(
            Series(k, np.array(self.y[k]), palette[i % len(palette)], fit=k not in reference)
            for i, k in enumerate(self.labels)
        )
        return Plot(name, title, x_label, np.array(self.x), series)
