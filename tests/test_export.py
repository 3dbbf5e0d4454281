"""app/export.py without a browser: the CSV of a view, the files' names, the messages sent."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

from jacobian_tutor.app.export import export_stem, plots_csv, send_export
from jacobian_tutor.app.viser_internals.capture import download_view_png
from jacobian_tutor.lessons.catalog import create
from jacobian_tutor.lessons.framework.view import Plot, Series, View


def test_csv_has_every_finite_point_of_every_plot_and_the_readouts():
    """One row per finite point (plot, series, x label, x, y); NaN points are left out; the
    values read back exactly."""
    plot = Plot(
        "p",
        "σ over time",
        "t [s]",
        np.array([0.0, 1.0, 2.0]),
        (Series("σ1", np.array([1.0, np.nan, 3.0])), Series("σ2", np.array([0.5, 0.25, 0.125]))),
    )
    rows = list(csv.reader(io.StringIO(plots_csv(View(arms=(), plots=(plot,))))))
    assert rows[0] == ["plot", "series", "x_label", "x", "y"]
    assert rows[1:] == [
        ["σ over time", "σ1", "t [s]", "0.0", "1.0"],
        ["σ over time", "σ1", "t [s]", "2.0", "3.0"],
        ["σ over time", "σ2", "t [s]", "0.0", "0.5"],
        ["σ over time", "σ2", "t [s]", "1.0", "0.25"],
        ["σ over time", "σ2", "t [s]", "2.0", "0.125"],
    ]


def test_a_lessons_view_exports_its_readouts():
    """A real lesson's view: its readouts become readout rows with their values."""
    view = create("singularity-lock").view()
    rows = list(csv.reader(io.StringIO(plots_csv(view))))
    readouts = {r[1]: float(r[4]) for r in rows[1:] if r[0] == "readout"}
    assert readouts and all(np.isfinite(v) for v in readouts.values())


class FakeClient:
    def __init__(self):
        self.files, self.scripts = [], []
        self._websock_connection = self

    def send_file_download(self, name, content, save_immediately=False):
        self.files.append((name, content, save_immediately))

    def queue_message(self, message):
        self.scripts.append(message.source)


def test_send_export_sends_the_csv_and_the_capture_script():
    """The CSV goes as a download saved at once; the page gets the capture script with the
    PNG's name as a JSON string; a name that is not safe is refused."""
    client = FakeClient()
    stem = send_export(client, "singularity-lock", "planar2", create("singularity-lock").view())
    assert stem.startswith("jacobian-tutor_singularity-lock_planar2_")
    ((name, content, now),) = client.files
    assert name == f"{stem}.csv" and now and content.startswith(b"plot,series,x_label,x,y\n")
    (script,) = client.scripts
    assert f'const name = "{stem}.png";' in script and "toBlob" in script
    with pytest.raises(ValueError, match="safe"):
        download_view_png(client, 'x";alert(1);".png')
    assert export_stem("a b", "c/d", 0).startswith("jacobian-tutor_a-b_c-d_")
