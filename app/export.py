"""Export for a lab report: the student's 3-D view as PNG and the lesson's plots as CSV.

One button (in the Lessons panel) asks the session for both. The CSV is made on the
session's worker from the lesson's current view (every plot, long format: one row per
point, ``plot,series,x_label,x,y``) and sent with viser's ``send_file_download``; the PNG
is made by the browser from its own canvas
(:func:`~jacobian_tutor.app.viser_internals.capture.download_view_png`).
"""

from __future__ import annotations

import csv
import io
import math
import re
import time
from dataclasses import dataclass
from typing import Any

from jacobian_tutor.app.mailbox import Event
from jacobian_tutor.app.viser_internals.capture import download_view_png
from jacobian_tutor.lessons.framework import Lesson
from jacobian_tutor.lessons.framework.view import View

HEADER = ("plot", "series", "x_label", "x", "y")


def plots_csv(view: View) -> str:
    """Every plot of ``view`` as CSV rows ``plot,series,x_label,x,y`` (non-finite points
    left out), after a header; readouts follow as ``readout,<label>,,,<value>`` rows."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(HEADER)
    for plot in view.plots:
        for series in plot.series:
            for x, y in zip(plot.x, series.y, strict=False):
                if math.isfinite(float(x)) and math.isfinite(float(y)):
                    writer.writerow(
                        (
                            plot.title or plot.name,
                            series.label,
                            plot.x_label,
                            repr(float(x)),
                            repr(float(y)),
                        )
                    )
    for r in view.readouts:
        if math.isfinite(float(r.value)):
            writer.writerow(("readout", r.label, "", "", repr(float(r.value))))
    return out.getvalue()


def export_stem(lesson_id: str, robot: str, when: float | None = None) -> str:
    """``jacobian-tutor_<lesson>_<robot>_<YYYYmmdd-HHMMSS>``: the two files' name."""
    stamp = time.strftime("%Y%m%d-%H%M%S", time.localtime(when))
    safe = re.sub(r"[^A-Za-z0-9_-]", "-", f"{lesson_id}_{robot}")
    return f"jacobian-tutor_{safe}_{stamp}"


def send_export(client: Any, lesson_id: str, robot: str, view: View) -> str:
    """Send the student the CSV of ``view`` and have their browser save its view as PNG;
    returns the files' stem."""
    stem = export_stem(lesson_id, robot)
    client.send_file_download(f"{stem}.csv", plots_csv(view).encode("utf-8"), save_immediately=True)
    download_view_png(client, f"{stem}.png")
    return stem


@dataclass(frozen=True, slots=True)
class ExportRequested(Event):
    """The student pressed the export button: send them the files (on the worker, which
    owns the lesson)."""

    client: Any

    def apply(self, lesson: Lesson) -> None:
        send_export(self.client, lesson.id, lesson.robot.name, lesson.view())
