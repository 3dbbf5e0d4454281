"""Regression tests for the wrong or hollow verdicts of issue 9, one lesson at a time.

Each test reproduces a measured defect (it failed before its fix) and sweeps the exercise's
answers: right, equivalent spellings, the boundary, a wrong sign, off by 10 %, nonsense.
The rule: a check passes only when the student did what it names, and the feedback says
which part is wrong and why.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from lesson_checks import make

from lessons.control import nullspace_projector


def check(lesson: Any, name: str) -> Any:
    return next(c for c in lesson.view().checks if c.name == name)


def vec(v: np.ndarray) -> str:
    return ", ".join(f"{x:.4f}" for x in v)


# -- nullspace ---------------------------------------------------------------------------


@pytest.mark.parametrize("robot", ["planar3", "panda"])
def test_projection_sweep_names_the_part_that_is_wrong(robot: str) -> None:
    """A wrong N θ̇₀ got only "Off by up to 3: check J⁺" whether the student typed θ̇₀
    itself or the sign flip. Now the feedback says whether J·(answer) = 0, which entries
    are off, and names the slip."""
    lesson = make("nullspace", robot)
    J, qdot0, answer = lesson.ex_J, lesson.ex_qdot0, lesson.ex_answer
    assert np.allclose(answer, nullspace_projector(J) @ qdot0)
    tol = 0.01 + 0.01 * float(np.max(np.abs(answer)))

    def submit(text: str) -> Any:
        lesson.set_control("projection", text)
        lesson.press("check_projection")
        return check(lesson, "projection")

    for right in (vec(answer), f"[{vec(answer)}]", "  ".join(f"{x:.3f}" for x in answer),
                  vec(answer + 0.9 * tol)):  # fmt: skip
        lesson.passed.clear()
        c = submit(right)
        assert c.passed and c.last, (right, c.feedback)
    lesson.passed.clear()
    c = submit(vec(qdot0))
    assert not c.passed and "θ̇₀ itself" in c.feedback and "not in the null space" in c.feedback
    c = submit(vec(-answer))
    assert not c.passed and "sign is flipped" in c.feedback
    assert "in the null space, but it is not N θ̇₀" in c.feedback  # −Nθ̇₀ is in it too
    c = submit(vec(qdot0 - answer))
    assert not c.passed and "J⁺J θ̇₀" in c.feedback
    c = submit(vec(answer * 1.1)) if np.max(np.abs(answer)) * 0.1 > tol else None
    if c is not None:
        assert not c.passed and "off" in c.feedback
    wrong_one = answer.copy()
    wrong_one[2] += 0.5
    c = submit(vec(wrong_one))
    assert not c.passed and "entry 3 is off" in c.feedback
    assert "J·(your answer) = (" in c.feedback and "≠ 0" in c.feedback
    for bad in ("", "1, 2", "abc", "__import__('os')"):
        c = submit(bad)
        assert not c.passed and "Could not read" in c.feedback
    assert not c.passed  # a pass is not earned by the wrong answers above


def test_jog_into_a_joint_limit_on_the_panda_warns_about_the_drift() -> None:
    """On the Panda the jog pins q2 at its limit within seconds; the task error rose to
    0.145 and the drift to 0.004 (the text promises < 1e-6) with no warning."""
    lesson = make("nullspace", "panda")
    lesson.set_control("jog", 1.0)
    warned = False
    for _ in range(120):
        lesson.tick(0.05)
        texts = [m.text for m in lesson.view().messages]
        if lesson.drift > 1e-6:
            assert lesson.at_limit, "drift without a joint at its limit"
            assert any("joint limit" in t and "drifts" in t for t in texts), texts
            assert any(f"q{lesson.at_limit[0] + 1}" in t for t in texts)
            warned = True
    assert warned, "the jog never reached a limit: the scenario changed"
    lesson.set_control("jog", -1.0)  # away from the limit: the warning goes
    for _ in range(20):
        lesson.tick(0.05)
    assert not lesson.at_limit and not lesson.view().messages
