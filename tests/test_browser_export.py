"""Export for a lab report, in Chromium: the button downloads the 3-D view as PNG (made by
the page from its canvas) and the lesson's plots as CSV (sent by the server)."""

from __future__ import annotations

import csv
import io
import time

import numpy as np
import pytest
from browser_support import only_session
from PIL import Image

pytestmark = [pytest.mark.browser, pytest.mark.timeout(300)]

LABEL = "Save view (PNG) + data (CSV)"


@pytest.fixture(scope="module")
def tutor():
    """An in-process tutor on velocity-control (its arm moves, its plots fill)."""
    from browser_support import require_browser

    from jacobian_tutor.app.server import TutorServer

    require_browser()
    tutor = TutorServer("127.0.0.1", 0, "velocity-control", workers=1)
    tutor.start()
    yield tutor
    tutor.stop()


@pytest.fixture(scope="module")
def page(browser, tutor):
    """A page on the tutor, connected and with its panel (no settling screenshots: the
    test needs none, and on a loaded machine each takes seconds)."""
    from browser_support import shots

    p = browser.new_page(viewport=shots.VIEWPORT, accept_downloads=True)
    p.set_default_timeout(120_000)
    p.goto(f"http://127.0.0.1:{tutor.port}/")
    p.get_by_text("Connected").first.wait_for(timeout=120_000)
    p.get_by_role("slider").first.wait_for(timeout=120_000)
    yield p
    p.close()


def test_export_button_downloads_the_view_png_and_the_plots_csv(page, tutor, tmp_path):
    """One press gives two downloads named after the lesson: a PNG of the canvas's size
    that shows the scene (not one colour), and a CSV whose plots are the lesson's."""
    downloads = []
    page.on("download", downloads.append)
    time.sleep(2.0)  # the live plots gather points
    page.get_by_role("button", name=LABEL).click(no_wait_after=True)  # downloads, no page load
    deadline = time.monotonic() + 120
    while len(downloads) < 2 and time.monotonic() < deadline:
        page.wait_for_timeout(200)
    names = sorted(d.suggested_filename for d in downloads)
    assert len(names) == 2, names
    assert all(n.startswith("jacobian-tutor_velocity-control_planar2_") for n in names)
    by_ext = {d.suggested_filename.rsplit(".", 1)[1]: d for d in downloads}
    png_path, csv_path = tmp_path / "view.png", tmp_path / "data.csv"
    by_ext["png"].save_as(png_path)
    by_ext["csv"].save_as(csv_path)

    image = np.asarray(Image.open(png_path).convert("RGB"), dtype=float)
    size = page.evaluate(
        "() => { const cs = [...document.querySelectorAll('canvas')];"
        " const c = cs.reduce((a, b) => b.width * b.height > a.width * a.height ? b : a);"
        " return [c.width, c.height]; }"
    )
    assert image.shape[1::-1] == tuple(size)
    assert image.std() > 5.0  # the arm, grid and overlays, not a blank canvas
    assert (image.min(axis=2) < 200).mean() > 0.001

    rows = list(csv.reader(io.StringIO(csv_path.read_text())))
    assert rows[0] == ["plot", "series", "x_label", "x", "y"]
    lesson = only_session(tutor).lesson
    titles = {p.title or p.name for p in lesson.view().plots}
    plotted = {r[0] for r in rows[1:] if r[0] != "readout"}
    assert plotted and plotted <= titles, (plotted, titles)
    assert all(np.isfinite(float(r[4])) for r in rows[1:])
    assert any(r[0] == "readout" for r in rows[1:])
