"""Predict, then verify, and the guided path, in headless Chromium: one student walks the
path with its "Next lesson" buttons, and in each of the seven original lessons clicks the
prediction field, types a prediction key by key, presses that exercise's Check and reads the
verdict right below it. One server and one browser for the module, one page throughout.

Skipped (with the reason) without Chromium or Playwright, unless ``CI`` is set (then it
fails). Screenshots go to a temporary directory (``JT_SHOTS`` to keep them elsewhere).
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from browser_support import shots
from lesson_checks import make
from test_browser_exercises import open_lesson, type_into, verdict_below

from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.catalog import Registry

pytestmark = [pytest.mark.browser, pytest.mark.timeout(600)]

SHOTS = Path(os.environ.get("JT_SHOTS") or tempfile.mkdtemp(prefix="jt-predict-shots-"))


def label(lesson_id: str, name: str) -> str:
    """The label of control ``name`` of a fresh ``lesson_id`` (what the page shows)."""
    return next(c.label for c in make(lesson_id).controls() if c.name == name)


def press_check(page: Any, name: str, after: str | None = None) -> Any:
    """Click the exercise's Check button (the first one named ``name`` after the field
    labelled ``after``, when given: several questions may share "Check my prediction"),
    first scrolled to the middle of the panel so the verdict that appears below it is in
    view; return its locator."""
    if after is None:
        button = page.get_by_role("button", name=name, exact=True).first
    else:
        xpath = (
            f'//label[normalize-space(.)="{after}"]'
            f'/following::button[normalize-space(.)="{name}"][1]'
        )
        button = page.locator(f"xpath={xpath}").first
    button.evaluate("b => b.scrollIntoView({block: 'center'})")
    page.wait_for_timeout(200)
    button.click()
    return button


def predict(page: Any, lesson_id: str, name: str, text: str, check: str, expect: str) -> str:
    """Type ``text`` into prediction ``name``, press ``check``, return the verdict below it."""
    field_label = label(lesson_id, f"{name}_answer")
    type_into(page, field_label, text)
    button = press_check(page, check, after=field_label)
    return verdict_below(page, button, expect)


def next_lesson(page: Any, here: str) -> str:
    """Press this lesson's "Next lesson" button; wait for the next lesson's heading."""
    step = Registry().path(here)
    assert step.next is not None
    (link,) = step.controls()
    button = page.get_by_role("button", name=link.label, exact=True).first
    # The panel may still be laying out the lesson's last texts (seconds on a loaded
    # machine: "waiting for element to be stable" timed out after 10 s): wait longer.
    button.scroll_into_view_if_needed(timeout=60_000)
    button.click(timeout=60_000)
    page.get_by_role("heading", name=step.next.title).first.wait_for(timeout=30_000)
    shots.dismiss_notifications(page)
    return step.next.id


def walk_to(page: Any, here: str, target: str) -> str:
    """Press "Next lesson" until ``target`` (new lessons may sit between ours)."""
    while here != target:
        here = next_lesson(page, here)
    return here


def test_walk_the_path_and_predict_in_every_lesson(page):
    """From jacobian-2dof to the last lesson by "Next lesson" only; one typed prediction in
    each original lesson, its verdict (right, or the usual mistake named) below its Check."""
    open_lesson(page, "jacobian-2dof")
    body = page.inner_text("body")
    assert "Guided path, lesson 1 of" in body and "Start here" in body
    # 1. ẋ, ẏ in deg/s: the unit slip is named
    lesson = make("jacobian-2dof")
    theta, rates = lesson.predict_case()
    from jacobian_tutor.lessons import planar2

    J = planar2.jacobian(np.radians(theta), lesson.l1, lesson.l2)
    slip = ", ".join(f"{x:.4f}" for x in J @ rates)
    text = predict(page, "jacobian-2dof", "predict_v", slip, "Check my prediction", "Not yet")
    assert "57.3" in text
    page.screenshot(path=str(SHOTS / "jacobian-2dof-predict.png"))
    here = walk_to(page, "jacobian-2dof", "singularity-lock")
    # 2. det J = 0 at ±90°? diagnosed; then θ̇ = J⁻¹v right
    assert "Builds on" in page.inner_text("body")
    text = predict(page, here, "det_zero", "90, -90", "Check the angles", "Not yet")
    assert "largest" in text
    qdot = make(here).round_rates()  # this round's θ̇ = J⁻¹v (the local tutor's rounds)
    rates = ", ".join(f"{x:.4f}" for x in qdot)
    text = predict(page, here, "rates", rates, "Check θ̇", "Right")
    assert "1/sin θ2" in text
    lost = make(here)  # the lost direction: along the arm, typed in both fields
    t1 = np.radians(lost.lost_theta1())
    along = f"{np.cos(t1):.4f}, {np.sin(t1):.4f}"
    for name in ("lost_stretched", "lost_folded"):
        type_into(page, label(here, name), along)
    text = verdict_below(page, press_check(page, "Check both directions"), "Right")
    assert "along the arm" in text
    page.screenshot(path=str(SHOTS / "singularity-lock-predict.png"))
    here = walk_to(page, here, "manipulability")
    # 3. the force ellipsoid's long half-axis, 1/σmin, right
    s_min = float(analyze(make(here).part_jacobian()).singular_values[-1])
    text = predict(page, here, "force_axis", f"1/{s_min:.5f}", "Check my prediction", "Right")
    assert "1/σmin" in text
    here = walk_to(page, here, "screw-axes")
    # 4. a screw axis with v = ω × q: the sign is named
    w, q, _ = make(here).screw_case()
    slip = ", ".join(f"{x:.4f}" for x in np.concatenate([w, np.cross(w, q)]))
    text = predict(page, here, "screw", slip, "Check my prediction", "Not yet")
    assert "sign of v" in text
    page.screenshot(path=str(SHOTS / "screw-axes-predict.png"))
    here = walk_to(page, here, "velocity-control")
    # 5. the DLS peak: 1/λ instead of 1/(2λ)
    text = predict(page, here, "dls_peak", "0.1, 10", "Check my prediction", "Not yet")
    assert "half" in text
    here = walk_to(page, here, "nullspace")
    # 6. a wrong null direction is told J·(answer)
    text = predict(page, here, "null_direction", "1, 1, 1", "Check my prediction", "Not yet")
    J = make(here).null_case()  # this round's J (the local tutor's rounds)
    assert f"J·(1, 1, 1) = ({', '.join(f'{x:g}' for x in J.sum(axis=1))})" in text
    page.screenshot(path=str(SHOTS / "nullspace-predict.png"))
    here = walk_to(page, here, "task-space-control")
    # 7. the per-step factor, its sign lost
    kp, dt = make(here).factor_case()
    answer = f"{abs(1 - kp * dt):g}" if kp * dt > 1 else f"{-(1 - kp * dt):g}"
    text = predict(page, here, "step_factor", answer, "Check my prediction", "Not yet")
    assert "sign" in text
    while Registry().path(here).next is not None:  # on to the end of the path
        here = next_lesson(page, here)
    assert page.get_by_role("button", name=re.compile(r"^Next lesson: ")).count() == 0


def test_screenshots_are_kept(page):
    """The screenshots the walk took exist (to look at them: ``JT_SHOTS=dir``)."""
    assert (SHOTS / "screw-axes-predict.png").stat().st_size > 10_000
