"""Every map, label and plot readable in Chromium at 1366×768 and 1920×1080 (issue 23), for
every lesson × robot, after the lesson's predictions are committed (what they hide is then
drawn: the heat map, the gain plot, the u_min arrows):

- every 2-D map (an ``Image`` overlay) and every scene label (an arrow's label, a ``Text``
  such as a map's tick value) lies inside the part of the scene canvas the panels leave
  uncovered, and off the target gizmo's handles;
- every plot in the panel is on the page with its title, is inside the viewport and its
  panel, and uPlot drew its x axis label and every y tick label the app sent; a log axis's
  ticks are real values, one per decade ("0.001", "10⁻⁵"; no "×10⁻³"), and a series held up
  by a log axis's floor says so in the legend.

viser draws labels into the WebGL canvas and uPlot draws axes into a 2-D canvas: no DOM
boxes to read. So the labels and maps are projected through the camera the browser reported
(as ``tests/test_browser_view.py`` does), from where the app drew them (the session's
overlay drawer: what was sent), with a label's box estimated as ``tests/test_first_view_layout``
does; the gizmo's handle area is the triangles its arrows span (its plane squares and
rotation arcs lie inside them), projected the same way. uPlot's text is read by wrapping the
page's ``CanvasRenderingContext2D.fillText``: every text drawn into a canvas since its last
full clear.

One in-process tutor and one page for the module; each case sets the viewport, picks the
lesson and the robot in the page, and commits the predictions in the session's step (the
answer as displayed typed into each field, then Check: ``prediction_checks.type_answer``).
A few cases save a screenshot per size into :data:`SHOT_DIR` to look at.

A plot a commit shows is first drawn about 50 px wide with no axes (viser's uPlot component
creates the chart at the width ``useElementSize`` reports before it has measured: 0): on
this machine for 1-3 s. The plot checks wait up to 5 s for it and print what was wrong.
"""

from __future__ import annotations

import itertools
import os
import re
import tempfile
import time
import unicodedata
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from browser_support import only_session, record_console_errors, shots
from prediction_checks import commit_predictions, predictions

from jacobian_tutor.app.framing import project
from jacobian_tutor.app.mailbox import Event
from jacobian_tutor.app.plots import tick_label, y_ticks
from jacobian_tutor.app.scene import pose_matrix
from jacobian_tutor.lessons.framework.view import Arrow, Image, Text

pytestmark = [pytest.mark.browser, pytest.mark.timeout(900)]

SIZES = ((1366, 768), (1920, 1080))
CASES = [(w, h, e.id, r) for w, h in SIZES for e in shots.lesson_entries() for r in e.robots]
SHOT_CASES = {("singularity-lock", "planar2"), ("velocity-control", "planar2"), ("nullspace", "panda")}  # fmt: skip
SHOT_DIR = Path(os.environ.get("JT_READABLE_SHOTS") or Path(tempfile.gettempdir()) / "jt-readable")

# A screen-mode label as viser draws it (measured: tests/test_first_view_layout.py).
EM = 12.0
CHAR_W, LINE_H = 0.5 * EM, 1.2 * EM
PAD = 0.2 * LINE_H
HANDLE_PAD = 4.0  # px around the gizmo's triangles: the arrows' cones and line width

# Every text a 2-D canvas drew since its last full clear, kept on the canvas element.
FILL_TEXT_SCRIPT = """(() => {
  const P = CanvasRenderingContext2D.prototype, fill = P.fillText, clear = P.clearRect;
  P.clearRect = function (x, y, w, h) {
    if (x <= 0 && y <= 0 && w >= this.canvas.width && h >= this.canvas.height)
      this.canvas.__jtTexts = [];
    return clear.apply(this, arguments);
  };
  P.fillText = function (text) {
    (this.canvas.__jtTexts = this.canvas.__jtTexts || []).push(String(text));
    return fill.apply(this, arguments);
  };
})();"""

# One round trip for everything the checks read from the page (a page busy drawing the
# Panda in software WebGL answers each call after a frame): the scene canvas (the largest),
# the docked panels, and each uPlot chart's title, box, canvas texts and legend labels.
PAGE_JS = """() => {
  const box = (e) => { const r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
  const area = (c) => c.getBoundingClientRect().width * c.getBoundingClientRect().height;
  const scene = Array.from(document.querySelectorAll('canvas'))
    .reduce((best, c) => (!best || area(c) > area(best) ? c : best), null);
  return {
    canvas: scene ? box(scene) : null,
    panels: Array.from(document.querySelectorAll('.mantine-Paper-root')).map(box)
      .filter((r) => r[2] - r[0] > 200 && r[3] - r[1] > 300),
    plots: Array.from(document.querySelectorAll('.uplot')).map((u) => ({
      title: (u.querySelector('.u-title') || {}).textContent || '',
      box: box(u),
      texts: Array.from(u.querySelectorAll('canvas')).flatMap((c) => c.__jtTexts || []),
      legend: Array.from(u.querySelectorAll('.u-legend .u-label')).map((e) => e.textContent),
    })),
  };
}"""


@dataclass(frozen=True, slots=True)
class CommitPredictions(Event):
    """Type each open prediction's answer as displayed and press its Check (in the step)."""

    def apply(self, lesson: Any) -> None:
        commit_predictions(lesson)


@pytest.fixture(scope="module")
def server(tutor):
    """The module's page is on the in-process tutor (the tests read its session)."""
    return tutor.port


@pytest.fixture(scope="module")
def page(browser, server):
    """One page for the module, recording console errors and the 2-D canvases' texts."""

    def prepare(p: Any) -> None:
        record_console_errors(p)
        p.add_init_script(FILL_TEXT_SCRIPT)

    p = shots.open_page(browser, server, prepare=prepare)
    yield p
    p.close()


# -- geometry ---------------------------------------------------------------------------------


def label_box(text: str, at: np.ndarray, anchor: str = "top-left") -> np.ndarray:
    """(left, top, right, bottom) px of a screen-mode label whose ``anchor`` point is ``at``."""
    chars = sum(1 for c in text if not unicodedata.combining(c))
    w, h = chars * CHAR_W + PAD, LINE_H + PAD
    x, y = float(at[0]), float(at[1])
    dx = {"top-left": 0.0, "top-center": -w / 2, "bottom-center": -w / 2, "center-right": -w}
    dy = {"top-left": 0.0, "top-center": 0.0, "bottom-center": -h, "center-right": -h / 2}
    left, top = x + dx.get(anchor, 0.0), y + dy.get(anchor, 0.0)
    return np.array([left, top, left + w, top + h])


def meets(poly: np.ndarray, box: np.ndarray) -> bool:
    """Whether the convex polygon ``poly`` (k, 2) and the rectangle ``box`` overlap
    (separating axes: the rectangle's two and the polygon's edge normals)."""
    rect = np.array([[box[0], box[1]], [box[2], box[1]], [box[2], box[3]], [box[0], box[3]]])
    edges = np.roll(poly, -1, axis=0) - poly
    axes = [np.array([1.0, 0.0]), np.array([0.0, 1.0])] + [np.array([-e[1], e[0]]) for e in edges]
    for a in axes:
        p, r = poly @ a, rect @ a
        if p.max() <= r.min() or r.max() <= p.min():
            return False
    return True


def test_meets_and_label_box() -> None:
    """The overlap test separates a triangle from a box beside it and finds one across it;
    a centred label hangs below its point, centred."""
    tri = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    assert meets(tri, np.array([2.0, 2.0, 3.0, 3.0]))
    assert not meets(tri, np.array([6.0, 6.0, 9.0, 9.0]))  # beyond the hypotenuse
    assert meets(tri, np.array([-5.0, 4.0, 20.0, 5.0]))
    box = label_box("ab", np.array([100.0, 50.0]), "top-center")
    assert box[0] < 100 < box[2] and box[1] == 50 and box[3] > 50


# -- the page ---------------------------------------------------------------------------------


def _open(page: Any, tutor: Any, size: tuple[int, int], lesson_id: str, robot: str) -> Any:
    """Set the viewport, then ask for the lesson and the robot (posted as the page's pickers
    post them, both in one step: one build); wait until the page shows the new panel. The
    same lesson and robot at a new size is reached through another lesson (a first view)."""
    session = only_session(tutor)
    if page.viewport_size != {"width": size[0], "height": size[1]}:
        page.set_viewport_size({"width": size[0], "height": size[1]})
        if (session.lesson_id, session.robot_name) == (lesson_id, robot):
            other = next(e for e in shots.lesson_entries() if e.id != lesson_id)
            _switch(page, session, other.id, other.robots[0])
    if (session.lesson_id, session.robot_name) != (lesson_id, robot):
        _switch(page, session, lesson_id, robot)
    shots.dismiss_notifications(page)
    return session


def _switch(page: Any, session: Any, lesson_id: str, robot: str) -> None:
    renderer = session.renderer
    session.pick_lesson(lesson_id)
    session.pick_robot(robot)
    deadline = time.monotonic() + 120
    while (session.lesson_id, session.robot_name) != (lesson_id, robot) or (
        session.renderer is renderer
    ):
        assert time.monotonic() < deadline, "the lesson/robot switch did not happen"
        time.sleep(0.05)
    entry = next(e for e in shots.lesson_entries() if e.id == lesson_id)
    page.get_by_role("heading", name=entry.title).first.wait_for(timeout=60_000)
    page.get_by_text(f"q{session.lesson.robot.nq} [°]").first.wait_for(timeout=60_000)


def _commit(session: Any) -> None:
    """Commit every prediction in the session's step; wait until each is revealed."""
    lesson = session.lesson
    asked = [getattr(lesson, q.attr) for q in predictions(lesson)]
    session.mailbox.post(CommitPredictions())
    deadline = time.monotonic() + 30
    while not all(a.revealed for a in asked):
        assert time.monotonic() < deadline, "the predictions were not committed"
        time.sleep(0.05)


def _drawn(session: Any) -> list[tuple[str, Any]]:
    """What the overlay drawer sent, copied (the step may change it meanwhile)."""
    for _ in range(20):
        try:
            return list(session.renderer.scene.overlays.drawn.items())
        except RuntimeError:  # changed size during iteration
            time.sleep(0.01)
    raise AssertionError("the overlay drawer never held still")


def _scene_items(session: Any) -> tuple[list[tuple[str, np.ndarray]], list[tuple[str, Any]]]:
    """(kind and name, world points) of every visible map, and (text, position, anchor) of
    every visible label, as drawn."""
    maps, labels = [], []
    for path, d in _drawn(session):
        if d.kind is Image and d.handle.visible:
            c = np.asarray(d.sent["position"], dtype=float)
            w, h = d.sent["render_width"] / 2, d.sent["render_height"] / 2
            corners = [c + (sx * w, sy * h, 0.0) for sx in (-1, 1) for sy in (-1, 1)]
            maps.append((path, np.array(corners)))
        elif d.kind is Text and d.handle.visible:
            at = np.asarray(d.handle.position, dtype=float)
            labels.append((d.sent["text"], at, d.sent["anchor"]))
        elif d.kind is Arrow and d.label is not None and d.label.visible and d.handle.visible:
            labels.append((d.sent["label_text"], np.asarray(d.label.position), "top-left"))
    return maps, labels


def _to_pixels(session: Any, canvas: list[float], points: np.ndarray) -> np.ndarray:
    """Page pixels (k, 2) of world points, through the camera the browser reported, on the
    scene ``canvas`` (left, top, right, bottom)."""
    cam = session.client.camera
    uv = project(points, np.asarray(cam.position), np.asarray(cam.look_at), cam.fov, cam.aspect)
    x0, y0, x1, y1 = canvas
    return np.stack([x0 + (uv[:, 0] + 1) / 2 * (x1 - x0), y0 + (uv[:, 1] + 1) / 2 * (y1 - y0)], 1)


def _visible_rect(canvas: list[float], panels: list[list[float]], size: tuple[int, int]):
    """(left, top, right, bottom) px of the canvas part no panel covers, in the viewport."""
    left, top = max(canvas[0], 0.0), max(canvas[1], 0.0)
    right, bottom = min(canvas[2], size[0]), min(canvas[3], size[1])
    middle = (canvas[0] + canvas[2]) / 2
    for p_left, _, p_right, _ in panels:
        if p_right <= left or p_left >= right:
            continue
        if (p_left + p_right) / 2 < middle:
            left = max(left, p_right)
        else:
            right = min(right, p_left)
    return np.array([left, top, right, bottom])


def _gizmo_triangles(session: Any, canvas: list[float]) -> list[np.ndarray]:
    """The gizmo's handle area in page px: the triangles between its active arrows."""
    target = session.renderer.scene.target
    if target is None:
        return []
    p = np.asarray(target.handle.position, dtype=float)
    R = pose_matrix(target.handle.wxyz, p)[:3, :3]
    axes = 2 if target.planar else 3
    ends = _to_pixels(session, canvas, np.vstack([p, p + target.scale * R[:, :axes].T]))
    pairs = itertools.combinations(range(axes), 2)
    return [np.array([ends[0], ends[i + 1], ends[j + 1]]) for i, j in pairs]


def _inside(box: np.ndarray, rect: np.ndarray, tol: float = 1.0) -> bool:
    return bool(
        box[0] >= rect[0] - tol
        and box[1] >= rect[1] - tol
        and box[2] <= rect[2] + tol
        and box[3] <= rect[3] + tol
    )


def _decade(label: str) -> float:
    """The value of a log tick label as a person reads it: "0.001", "1,000", "10⁻⁵"."""
    sup = str.maketrans("⁻⁰¹²³⁴⁵⁶⁷⁸⁹", "-0123456789")
    m = re.fullmatch(r"10([⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)", label)
    if m:
        return 10.0 ** int(m.group(1).translate(sup))
    assert re.fullmatch(r"\d{1,3}(,\d{3})*(\.\d+)?", label), f"not a real value: {label!r}"
    return float(label.replace(",", ""))


def _plot_problems(page: Any, session: Any, size: tuple[int, int]) -> list[str]:
    """What is wrong with the panel's plots on the page (empty: nothing)."""
    charts = dict(session.renderer.panel.plots.charts)
    state = page.evaluate(PAGE_JS)
    on_page, panels = state["plots"], state["panels"]
    problems = []
    for name, chart in charts.items():
        title, x_label, series = chart.layout
        found = [p for p in on_page if p["title"] == title]
        if len(found) != 1:
            problems.append(f"{name}: {len(found)} plots titled {title!r} on the page")
            continue
        (p,) = found
        left, top, right, bottom = p["box"]
        if right - left < 200 or bottom - top < 80:
            problems.append(f"{title!r}: {right - left:.0f}×{bottom - top:.0f} px")
        if left < 0 or right > size[0]:
            problems.append(f"{title!r}: x {left:.0f}–{right:.0f} outside the viewport")
        if not any(pl - 1 <= left and right <= pr + 1 for pl, _, pr, _ in panels):
            problems.append(f"{title!r}: x {left:.0f}–{right:.0f} not inside a panel")
        texts = set(p["texts"])
        if x_label not in texts:
            problems.append(f"{title!r}: the x label {x_label!r} not drawn ({sorted(texts)})")
        ticks = y_ticks(chart.scales)  # the app's ticks, in real values (app.plots)
        step = 0.0 if chart.scales[2] or len(ticks) < 2 else ticks[1] - ticks[0]
        wanted = [tick_label(v, step, chart.scales[2]) for v in ticks]
        missing = [t for t in wanted if t not in texts]
        if missing:
            problems.append(f"{title!r}: y ticks {missing} not drawn (drawn: {sorted(texts)})")
        if chart.scales[2]:  # log y: one real value per decade, nothing in "×10ᵏ"
            values = [_decade(t) for t in wanted]
            ratios = np.diff(np.log10(values))
            if not np.allclose(ratios, 1.0):
                problems.append(f"{title!r}: log ticks {wanted} are not one per decade")
            times = [t for t in texts if "×10" in t]
            if times:
                problems.append(f"{title!r}: a log axis drew {times}")
        for i, floored in enumerate(chart.floored):
            if floored and "at the floor" not in (p["legend"] + [""] * len(series))[i + 1]:
                problems.append(f"{title!r}: {series[i]!r} at the floor, legend {p['legend']}")
    return problems


@pytest.mark.parametrize(("width", "height", "lesson_id", "robot"), CASES)
def test_maps_labels_and_plots_are_readable(page, tutor, width, height, lesson_id, robot):
    """After the predictions: maps and labels inside the uncovered canvas and off the
    gizmo's handles; every plot's axes drawn with the labels the app sent."""
    size = (width, height)
    page.console_errors.clear()
    t0 = time.monotonic()
    session = _open(page, tutor, size, lesson_id, robot)
    t1 = time.monotonic()
    _commit(session)
    t2 = time.monotonic()
    # The step that applied the commits renders their view (a heat map refits the camera);
    # viser's camera handle holds the latest of what the server set and the browser reported.
    time.sleep(0.5)  # the browser draws that render and its plots
    if (lesson_id, robot) in SHOT_CASES:
        SHOT_DIR.mkdir(parents=True, exist_ok=True)
        path = SHOT_DIR / f"{lesson_id}-{robot}-{width}x{height}.png"
        page.screenshot(path=str(path))
        print(f"\nscreenshot {path}")

    maps, labels = _scene_items(session)
    state = page.evaluate(PAGE_JS)
    canvas = state["canvas"]
    rect = _visible_rect(canvas, state["panels"], size)
    handles = _gizmo_triangles(session, canvas)
    problems = []
    for name, corners in maps:
        px = _to_pixels(session, canvas, corners)
        mbox = np.array([*px.min(axis=0), *px.max(axis=0)])
        if not _inside(mbox, rect):
            problems.append(f"map {name} at {np.round(mbox)} outside the visible canvas {rect}")
        if any(meets(t, mbox) for t in handles):
            problems.append(f"map {name} at {np.round(mbox)} on the gizmo's handles")
    for text, at, anchor in labels:
        lbox = label_box(text, _to_pixels(session, canvas, at[None, :])[0], anchor)
        if not _inside(lbox, rect):
            problems.append(f"label {text!r} at {np.round(lbox)} outside the canvas {rect}")
        padded = lbox + np.array([-HANDLE_PAD, -HANDLE_PAD, HANDLE_PAD, HANDLE_PAD])
        if any(meets(t, padded) for t in handles):
            problems.append(f"label {text!r} at {np.round(lbox)} on the gizmo's handles")
    deadline = time.monotonic() + 5  # plot data arrives at 2-4 Hz and may rescale meanwhile
    first = plot_problems = _plot_problems(page, session, size)
    while plot_problems and time.monotonic() < deadline:
        time.sleep(0.5)
        plot_problems = _plot_problems(page, session, size)
    if first and not plot_problems:
        print("\nplots right only after a moment:", *first, sep="\n  ")
    problems += plot_problems
    t4 = time.monotonic()
    print(
        f"\n{lesson_id}/{robot} {width}×{height}: {len(maps)} maps, {len(labels)} labels, "
        f"{len(session.renderer.panel.plots.charts)} plots; s to open {t1 - t0:.1f}, "
        f"commit {t2 - t1:.1f}, check {t4 - t2:.1f}"
    )
    assert not problems, f"{lesson_id}/{robot} at {width}×{height}:\n" + "\n".join(problems)
    assert not page.console_errors, page.console_errors
