"""The activity lessons in a real browser: type a prediction with the keyboard, press its
Check button, read the verdict. One server, browser and page for the whole module (the
fixtures of tests/conftest.py); the tests switch lessons with the page's own picker.

Skipped (with the reason) without Chromium or Playwright, unless ``CI`` is set.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from browser_support import retype, shots

pytestmark = [pytest.mark.browser, pytest.mark.timeout(300)]
SHOTS = Path("/tmp") / "jacobian-tutor-activities"


def open_lesson(page, lesson_id: str) -> None:
    """Pick the lesson in the page's own picker and wait for its heading."""
    entry = next(e for e in shots.lesson_entries() if e.id == lesson_id)
    shots.pick(page, 0, entry.label)
    page.get_by_role("heading", name=entry.title).first.wait_for(timeout=30_000)
    shots.dismiss_notifications(page)


def submit(page, label: str, text: str, expect: str, timeout: float = 30.0) -> str:
    """Click the text field ``label``, type ``text``, press the Check button below it; return the page
    text once ``expect`` appears in it."""
    field = page.locator(
        f'xpath=//label[normalize-space(.)="{label}"]'
        '/ancestor::div[contains(@class, "mantine-Flex-root")][1]//input'
    ).first
    button = field.locator("xpath=following::button[1]")  # the exercise's one Check
    field.click()
    retype(page, field, text)
    button.click()
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        body = page.inner_text("body")
        if expect in body:
            return body
        time.sleep(0.2)
    raise AssertionError(f"{expect!r} never appeared after typing {text!r} into {label!r}")


def screenshot(page, name: str) -> Path:
    SHOTS.mkdir(parents=True, exist_ok=True)
    shots.settle(page)
    path = SHOTS / f"{name}.png"
    page.screenshot(path=str(path))
    return path


def test_minimum_norm_prediction_and_tries(page):
    """minimum-norm: a parallel-lengths guess is diagnosed (and the answer shown); the right
    answer typed after that passes nothing; three typed null-space tries pass the activity;
    stretched, the least-squares error |u_minᵀν| typed as arithmetic passes."""
    from lesson_checks import make

    open_lesson(page, "minimum-norm")
    lesson = make("minimum-norm")  # the page's first round (a local tutor is not seeded)
    a = float(np.linalg.norm(np.linalg.pinv(lesson.jacobian()) @ lesson.nu))  # ‖J⁺ν‖
    label = "predict ‖J⁺ν + 0.5·n‖ [rad/s]"
    body = submit(page, label, f"{a + 0.5:.3f}", "You added the lengths")
    assert "0 of 4 checks passed" in body
    body = submit(page, label, f"sqrt({a:.5f}^2 + 0.5^2)", "is already shown for this posture")
    assert "0 of 4 checks passed" in body
    for k, rates in enumerate(["1, 0, 0", "0.2 -0.4 0.3", "-1, 2, 0.5"]):
        body = submit(page, "try joint rates", rates, f"{k + 1} of 3 tries" if k < 2 else
                      "none shorter than J⁺ν: it is the minimum-norm")  # fmt: skip
    assert "1 of 4 checks passed" in body
    page.get_by_role("button", name="stretch the arm (singular)").click()  # before the check
    label = "stretched: smallest ‖Jθ̇ − ν‖ [m/s]"
    th1 = float(lesson.q[0])  # stretched at this θ1: the part of ν along the arm is lost
    along = f"{lesson.vx:g}*cos({th1:g}) + {lesson.vy:g}*sin({th1:g})"
    body = submit(page, label, along, "the part of ν along the arm")
    assert "2 of 4 checks passed" in body and "smallest ‖Jθ̇ − ν‖ of any θ̇" in body
    assert screenshot(page, "minimum-norm").stat().st_size > 20_000


def test_error_amplification_prediction(page):
    """error-amplification: "1 %" is diagnosed as no amplification and the measured worst
    case and the plot against κ appear; κ·ε typed after that passes nothing; u_max chosen
    as the harmful direction is diagnosed, and u_min chosen after it passes nothing."""
    open_lesson(page, "error-amplification")
    label = "predict the worst ‖δθ̇‖/‖θ̇‖ (ν along u_max) [%]"
    assert "worst case, ν ∥ u_max" not in page.inner_text("body")
    body = submit(page, label, "1 %", "That is the noise itself")
    assert "worst case, ν ∥ u_max" in body and "relative joint-rate error vs κ" in body
    body = submit(page, label, "1.628/0.458", "The worst error is already shown")
    assert "0 of 2 checks passed" in body
    page.get_by_role("combobox").last.click()
    page.get_by_role("option", name="along u_max", exact=True).click()
    page.get_by_role("button", name="Check the direction").click()
    page.get_by_text("the gentlest direction").first.wait_for(timeout=30_000)
    page.get_by_role("combobox").last.click()
    page.get_by_role("option", name="along u_min", exact=True).click()
    page.get_by_role("button", name="Check the direction").click()
    page.get_by_text("This round is over. The right answer: along u_min.").first.wait_for(
        timeout=30_000
    )
    assert "0 of 2 checks passed" in page.inner_text("body")
    assert screenshot(page, "error-amplification").stat().st_size > 20_000


def test_joint_velocity_limits_predictions(page):
    """joint-velocity-limits: an inverted ratio is diagnosed (and s then shown), and choosing
    "clip each joint" as the method that leaves the line passes."""
    open_lesson(page, "joint-velocity-limits")
    assert "0.596" not in page.inner_text("body")
    body = submit(page, "predict s (scale) [fraction]", "0.335/0.2", "Inverted")
    assert "0.596" in body  # s is shown once predicted
    page.get_by_role("combobox").last.click()
    page.get_by_role("option", name="clip each joint", exact=True).click()
    page.get_by_role("button", name="Check the method").click()
    page.get_by_text("must not clip").first.wait_for(timeout=30_000)
    assert screenshot(page, "joint-velocity-limits").stat().st_size > 20_000


def test_trajectory_tracking_predictions(page):
    """trajectory-tracking: "no lag" is diagnosed and the lag is then shown; feedforward
    taking the lag to zero passes."""
    open_lesson(page, "trajectory-tracking")
    assert "settled lag" not in page.inner_text("body")
    body = submit(page, "predict the lag, feedback only [m]", "0", "needs an error")
    assert "settled lag" in body
    page.get_by_role("combobox").last.click()
    page.get_by_role("option", name="goes to zero (up to the step size)", exact=True).click()
    page.get_by_role("button", name="Check", exact=True).click()
    page.get_by_text("e^(−Kp t)").first.wait_for(timeout=30_000)
    assert screenshot(page, "trajectory-tracking").stat().st_size > 20_000


def test_statics_predictions(page):
    """statics: J·F typed for τ is diagnosed and τ = Jᵀ F then shown; stretched, "along the
    arm" passes and the zero-torque direction is drawn."""
    open_lesson(page, "statics")
    assert "(8.98, -0.234) N·m" not in page.inner_text("body")
    body = submit(page, "predict τ = (τ1, τ2) [N·m]", "-8.0, -0.23", "That is J·F")
    assert "(8.98, -0.234) N·m" in body
    page.get_by_role("button", name="stretch the arm (singular)").click()
    page.get_by_text("Stretched (singular)").first.wait_for(timeout=30_000)
    page.get_by_role("combobox").last.click()
    page.get_by_role("option", name="along the arm", exact=True).click()
    page.get_by_role("button", name="Check the direction").click()
    page.get_by_text("tension or compression").first.wait_for(timeout=30_000)
    assert screenshot(page, "statics").stat().st_size > 20_000


def test_manipulability_measures_predictions(page):
    """manipulability-measures (UR5): μ2 typed for μ1 is diagnosed and the measures then
    shown; the seed's sentence judged wrong passes."""
    open_lesson(page, "manipulability-measures")
    assert "μ2 = 5.874" not in page.inner_text("body")
    body = submit(page, "predict μ1 (linear) [no unit]", "(0.722/0.298)^2", "That is μ2")
    assert "μ2 = 5.874" in body
    page.get_by_role("combobox").last.click()
    option = "wrong: σᵢ belongs to a combination of joints, vᵢ"
    page.get_by_role("option", name=option, exact=True).click()
    page.get_by_role("button", name="Check", exact=True).click()
    page.get_by_text("Σ σᵢ uᵢ vᵢᵀ").first.wait_for(timeout=30_000)
    assert screenshot(page, "manipulability-measures").stat().st_size > 20_000


def test_analytic_vs_geometric_prediction(page):
    """analytic-vs-geometric (UR5): "zero" for the loop integral is diagnosed and the loop's
    numbers then shown; gimbal lock passes."""
    open_lesson(page, "analytic-vs-geometric")
    assert "δ²·(ω_a × ω_b)" not in page.inner_text("body").split("Predict, then verify")[-1]
    page.get_by_role("combobox").nth(2).click()
    page.get_by_role("option", name="zero: the arm is back where it started", exact=True).click()
    page.get_by_role("button", name="Check the loop").click()
    page.get_by_text("is not: about δ²").first.wait_for(timeout=30_000)
    page.get_by_text("change of (r, p, y) round the loop").first.wait_for(timeout=30_000)
    page.get_by_role("combobox").last.click()
    page.get_by_role("option", name="at pitch ±90°, whatever the arm does", exact=True).click()
    page.get_by_role("button", name="Check", exact=True).click()
    page.get_by_text("a singularity of the angles").first.wait_for(timeout=30_000)
    assert screenshot(page, "analytic-vs-geometric").stat().st_size > 20_000


def test_singularity_aware_path_predictions(page):
    """singularity-aware-path: v·d typed for the rate at the base is diagnosed and the
    needed-rate plot then shown; v/d typed after that passes nothing; ω_max·d for the
    plan's speed there passes and its speed plot appears."""
    open_lesson(page, "singularity-aware-path")
    assert "needed |θ̇1|, peak" not in page.inner_text("body")
    label = "at the base (x = 0): |θ̇1| needed at speed v [rad/s]"
    body = submit(page, label, "0.4*0.15", "a speed divided by a distance")
    assert "needed |θ̇1|, peak" in body and "2.670 rad/s at x = -0.005 m" in body
    body = submit(page, label, "0.4/0.15", "already shown for this d and v")
    assert "0 of 3 checks passed" in body
    body = submit(page, "at the base: fastest v within ω_max [m/s]", "1.5*0.15", "ω_max·d = 1.500")
    assert "1 of 3 checks passed" in body and "hand speed along the path" in body
    assert screenshot(page, "singularity-aware-path").stat().st_size > 20_000
