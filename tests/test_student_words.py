"""What a student reads, over every catalog lesson × robot (issue 23, "Numbers and words").

The lesson's text, goal, control labels and hints, the view's strings and the verdicts under
the Check buttons (as the panel renders them, after a wrong and a right answer) name no
syllabus file or seed and never double a verdict word ("Not yet. Not quite."); readouts show
no negative zero and no run of digits past the number policy, at a few poses.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from lesson_checks import catalog_pairs, make
from prediction_checks import _strings, check_of, predictions, type_answer

from jacobian_tutor.app.controls import decimals, slider_numbers, verdict_markdown
from jacobian_tutor.lessons.framework.view import Slider, Toggle

PAIRS = catalog_pairs()

SOURCE_REFERENCE = re.compile(r"syllab|seed\s*0|§\s*\d", re.IGNORECASE)
_FIRST = r"(?:not yet|not quite|not|no|wrong|failed|right|yes|correct|passed)\b"
_AGAIN = r"(?:not (?:yet|quite|that)\b|no[.:;,!]|wrong\b|right[.:;,!]|yes\b|correct\b|passed\b)"
DOUBLED = re.compile(rf"^[✓✗○]?\s*(?:\*\*)?{_FIRST}[^\n]{{0,3}}?\s*(?:\*\*)?\s*{_AGAIN}", re.I)
NEGATIVE_ZERO = re.compile(r"[-−]0(?:\.0+)?(?![.\d])")
LONG_DIGITS = re.compile(r"\d\.\d{5,}")  # 38.2869…: more digits than any readout needs


def lesson_strings(lesson: Any) -> Iterator[str]:
    """The lesson's own text and every string its controls and view show."""
    yield from (lesson.title, lesson.goal, lesson.text)
    for c in lesson.controls():
        yield from _strings(c)
    yield from _strings(lesson.view())


def verdicts(lesson_id: str, robot: str) -> Iterator[str]:
    """Each prediction's rendered verdict after a wrong answer, then (new round) a right one."""
    for q in predictions(make(lesson_id, robot)):
        lesson = make(lesson_id, robot)
        type_answer(lesson, q, wrong=True)
        lesson.press(q.button)
        yield verdict_markdown(check_of(lesson, q))
        lesson.press(q.new_button)
        type_answer(lesson, q, wrong=False)
        lesson.press(q.button)
        yield verdict_markdown(check_of(lesson, q))


@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_student_text_names_no_source_and_doubles_no_verdict(lesson_id: str, robot: str) -> None:
    lesson = make(lesson_id, robot)
    for text in [*lesson_strings(lesson), *verdicts(lesson_id, robot)]:
        assert not SOURCE_REFERENCE.search(text), (lesson_id, text)
        assert not DOUBLED.search(text), (lesson_id, text)
        assert "Within 0.0°" not in text, (lesson_id, text)


def test_a_check_passed_on_an_earlier_visit_says_passed_once() -> None:
    lesson = make("jacobian-2dof", "planar2")
    name = lesson.view().checks[0].name
    lesson.restore_passed(name)
    (check,) = [c for c in lesson.view().checks if c.name == name]
    shown = verdict_markdown(check)
    assert shown.startswith("✓ **Passed.**") and shown.lower().count("passed") == 1, shown


def test_a_direction_on_the_nose_is_not_within_zero_degrees() -> None:
    from jacobian_tutor.lessons.exercises.predict import check_direction

    verdict = check_direction("1, 0", [2.0, 0.0], tol_deg=5.0)
    assert verdict.status == "correct" and "0.0°" not in verdict.message, verdict.message


def poses(lesson: Any) -> Iterator[None]:
    """The lesson at its start, at the joint limits' middle and ends, and after a run."""
    yield
    r = lesson.robot
    for q in (0.5 * (r.lower + r.upper), r.lower, r.upper):
        lesson.set_joints(np.clip(q, -3.0, 3.0))
        yield
    for c in lesson.controls():
        if isinstance(c, Toggle):
            lesson.set_control(c.name, True)
    for _ in range(40):
        lesson.tick(1 / 30)
    yield


@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_readouts_show_no_negative_zero_nor_long_digits(lesson_id: str, robot: str) -> None:
    now = [0.0]
    from jacobian_tutor.lessons import catalog

    lesson = catalog.create(lesson_id, robot, clock=lambda: now[0])
    for _ in poses(lesson):
        now[0] += 1.37
        for r in lesson.view().readouts:
            for text in (r.text, r.table):
                assert not NEGATIVE_ZERO.search(text), (lesson_id, r.name, text)
                assert not LONG_DIGITS.search(text), (lesson_id, r.name, text)
        for c in lesson.controls():  # a slider's box, as the panel builds it (38.2869… %)
            if isinstance(c, Slider):
                shown = slider_numbers(c.min, c.max, c.step, c.value)[2]
                assert decimals(shown) <= max(decimals(c.step), decimals(c.min)), (c.name, shown)
                assert not (shown == 0.0 and math.copysign(1.0, shown) < 0), (c.name, shown)


def test_the_force_ellipsoid_axes_are_in_newtons_per_newton_metre() -> None:
    lesson = make("statics", "planar2")
    (r,) = [r for r in lesson.view().readouts if r.name == "force_axes"]
    assert "N/(N·m)" in r.text or "N per N·m" in r.text, r.text


def shown_quantities(lesson: Any) -> list[str]:
    """The quantity each shown readout names (its label before any " = " formula)."""
    from jacobian_tutor.lessons.framework import HIDDEN

    return [r.label.split(" = ")[0] for r in lesson.view().readouts if r.text != HIDDEN]


@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_the_panel_names_each_quantity_once(lesson_id: str, robot: str) -> None:
    """At the start and once every prediction is answered (det J twice in singularity-lock:
    the panel's and the lesson's with its formula)."""
    lesson = make(lesson_id, robot)
    for step in range(2):
        if step:
            for q in predictions(lesson):
                type_answer(lesson, q, wrong=False)
                lesson.press(q.button)
        names = shown_quantities(lesson)
        assert len(names) == len(set(names)), (lesson_id, step, names)


def running(lesson_id: str, robot: str) -> Any:
    """The lesson a minute after it opened, every toggle on (Play, Run, Drive…), 3 s on."""
    from jacobian_tutor.lessons import catalog

    now = [0.0]
    lesson = catalog.create(lesson_id, robot, clock=lambda: now[0])
    now[0] = 95.0  # "Singular values" at t = 95–110 s beside runs at 0–6 s (issue 23)
    for c in lesson.controls():
        if isinstance(c, Toggle):
            lesson.set_control(c.name, True)
    for _ in range(90):
        now[0] += 1 / 30
        lesson.tick(1 / 30)
    return lesson


@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_one_clock_per_lesson(lesson_id: str, robot: str) -> None:
    """The time plots of a lesson are over one clock: a replayed run's (its own RUN_T) aside,
    the σ/μ history is drawn over the lesson's simulated time where its other plots are."""
    from jacobian_tutor.lessons.framework import RUN_T

    lesson = running(lesson_id, robot)
    clocks = {p.x_label for p in lesson.view().plots if p.x_label.endswith("[s]")} - {RUN_T}
    assert len(clocks) <= 1, (lesson_id, clocks)


@pytest.mark.parametrize(("lesson_id", "robot"), PAIRS)
def test_every_time_axis_is_a_named_clock(lesson_id: str, robot: str) -> None:
    """Issue 23: one clock per plot, named. With every action button pressed (a test run, a
    replay, a step) and a second run, each time axis is LIVE_T, RUN_T or SIM_T (before,
    velocity-control's "Last test run" had its own "t in the test [s]"), and beside the
    replays (RUN_T) the lesson's plots share one clock."""
    from jacobian_tutor.lessons.framework import LIVE_T, RUN_T, SIM_T
    from jacobian_tutor.lessons.framework.view import Button

    lesson = running(lesson_id, robot)
    for c in lesson.controls():
        if isinstance(c, Button) and not c.name.startswith(("check_", "new_")):
            lesson.press(c.name)
    for _ in range(30):
        lesson.tick(1 / 30)
    clocks = {p.x_label for p in lesson.view().plots if p.x_label.endswith("[s]")}
    assert clocks <= {LIVE_T, RUN_T, SIM_T}, (lesson_id, clocks)
    assert len(clocks - {RUN_T}) <= 1, (lesson_id, clocks)


def test_the_sigma_history_runs_on_the_simulated_clock() -> None:
    """singularity-lock's σ plot: x within the drive's simulated time, not 95 s and on."""
    from jacobian_tutor.lessons.framework import SIM_T

    lesson = running("singularity-lock", "planar2")
    (plot,) = [p for p in lesson.view().plots if p.name == "sigma"]
    x = np.asarray(plot.x)
    assert lesson.t_sim > 1.0 and plot.x_label == SIM_T, (lesson.t_sim, plot.x_label)
    assert x.size and 0.0 <= x.min() and x.max() <= lesson.t_sim + 1e-9, (x.min(), x.max())


def radii(lesson: Any) -> dict[str, float]:
    """Each drawn workspace circle's radius about the base (every point at it, z = 0)."""
    out = {}
    for o in lesson.view().overlays:
        if o.name in ("reach_outer", "reach_inner"):
            pts = np.asarray(o.points)
            r = np.linalg.norm(pts[:, :2], axis=1)
            assert np.allclose(pts[:, 2], 0.0) and np.ptp(r) < 1e-9, o.name
            assert np.allclose(pts[0], pts[-1]), o.name  # closed
            out[o.name] = float(r[0])
    return out


def test_velocity_control_draws_the_reachable_circle_its_text_names() -> None:
    """ "Drag the target … out of the reachable circle": the circle of radius l1 + l2 and the
    inner one of radius |l1 − l2| are drawn, also with a ghost shown and the target out."""
    lesson = make("velocity-control", "planar2")
    assert "reachable circle" in lesson.text
    l1, l2 = lesson.robot.link_lengths
    assert l1 != l2
    assert radii(lesson) == pytest.approx({"reach_outer": l1 + l2, "reach_inner": abs(l1 - l2)})
    T = np.eye(4)
    T[:2, 3] = 1.5 * (l1 + l2), 0.0
    lesson.set_target(T)
    for _ in range(10):
        lesson.tick(1 / 30)
    assert radii(lesson) == pytest.approx({"reach_outer": l1 + l2, "reach_inner": abs(l1 - l2)})


@pytest.mark.parametrize(("l1", "l2"), [(1.0, 0.8), (0.6, 0.6), (0.5, 1.2)])
def test_the_workspace_circles_follow_the_link_lengths(l1: float, l2: float) -> None:
    from jacobian_tutor.lessons.framework.panel import workspace_circles

    drawn = {p.name: float(np.linalg.norm(p.points[0])) for p in workspace_circles((l1, l2))}
    expected = {"reach_outer": l1 + l2} | ({"reach_inner": abs(l1 - l2)} if l1 != l2 else {})
    assert drawn == pytest.approx(expected)
    lesson = make("singularity-lock", "planar2")  # its sliders set the links
    lesson.set_control("l1", l1)
    lesson.set_control("l2", l2)
    assert radii(lesson) == pytest.approx(expected)
