"""Robot.posture keeps kinematics per q: lessons computed with it equal lessons without it.

Each case drives two copies of a lesson with the same inputs (a dragged target, ticks,
views); in one, every ``Robot.posture`` call makes a fresh :class:`~lessons.robots.Posture`
(nothing shared), in the other the kept postures are reused. Joint values, readouts and
plots must agree.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from jacobian_tutor.lessons.catalog import create
from jacobian_tutor.lessons.robots import Posture, Robot

CASES = [
    ("velocity-control", "planar2"),
    ("velocity-control", "planar3"),
    ("nullspace", "planar3"),
    ("nullspace", "panda"),
    ("task-space-control", "panda"),
]


def _drive(lesson: Any) -> list[Any]:
    """30 frames of a 20 Hz drag on a small circle, each ticked and viewed; what was seen."""
    if lesson.id == "task-space-control":
        lesson.set_control("run", True)
    if lesson.id == "nullspace":
        lesson.set_control("jog", 0.4)
    T0 = np.array(lesson.target(), dtype=float)
    seen = []
    for k in range(30):
        T = T0.copy()
        a = 2 * np.pi * k / 30
        T[0, 3] += 0.05 * (np.cos(a) - 1.0)
        T[1, 3] += 0.05 * np.sin(a)
        lesson.set_target(T)
        lesson.tick(1 / 15)
        view = lesson.view()
        seen.append(
            (
                lesson.q.copy(),
                [(r.name, r.value, r.text) for r in view.readouts],
                [[s.y.copy() for s in p.series] for p in view.plots],
            )
        )
    return seen


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_kept_postures_change_no_result(
    lesson_id: str, robot: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    cached = _drive(create(lesson_id, robot))
    made = []

    def fresh(self: Robot, q: Any) -> Posture:
        made.append(1)
        return Posture(self, self.check_q(q))

    monkeypatch.setattr(Robot, "posture", fresh)
    direct = _drive(create(lesson_id, robot))
    assert made  # the lesson does use postures
    for (q_c, r_c, p_c), (q_d, r_d, p_d) in zip(cached, direct, strict=True):
        np.testing.assert_allclose(q_c, q_d, rtol=0, atol=1e-12)
        assert [n for n, _, _ in r_c] == [n for n, _, _ in r_d]
        for (_, v_c, t_c), (_, v_d, t_d) in zip(r_c, r_d, strict=True):
            assert v_c == pytest.approx(v_d, rel=1e-9, abs=1e-12)
            assert t_c == t_d
        for series_c, series_d in zip(p_c, p_d, strict=True):
            for y_c, y_d in zip(series_c, series_d, strict=True):
                np.testing.assert_allclose(y_c, y_d, rtol=1e-9, atol=1e-12)
