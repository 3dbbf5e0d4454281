"""The "pose by dragging the hand" target mode (lessons.framework.hand), headless."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jacobian_tutor.lessons.catalog import create, lesson_class, lesson_ids
from jacobian_tutor.lessons.errors import InputError
from jacobian_tutor.lessons.framework.hand import follow_hand, hand_point
from jacobian_tutor.lessons.robots import load

HAND_LESSONS = [i for i in lesson_ids() if lesson_class(i).hand]
CASES = [(i, r) for i in HAND_LESSONS for r in lesson_class(i).robots]


def test_every_lesson_that_poses_the_arm_has_a_gizmo():
    """Every lesson offers a draggable gizmo: the hand, or a controller's goal."""
    assert {"jacobian-2dof", "singularity-lock", "manipulability", "screw-axes"} <= set(
        HAND_LESSONS
    )
    for lesson_id in lesson_ids():
        assert create(lesson_id).target_spec() is not None, lesson_id


@pytest.mark.parametrize(("lesson_id", "robot"), CASES)
def test_dragging_the_hand_moves_the_arm_there(lesson_id, robot):
    """A drag 5 cm from the hand puts the hand on the gizmo; the gizmo stays on the hand,
    joints within limits, and the view (readouts) follows the new q."""
    lesson = create(lesson_id, robot)
    T = lesson.target()
    assert T is not None
    before = lesson.view()
    d = np.array([0.05, -0.04, 0.0 if lesson.robot.planar else 0.03])
    T_goal = T.copy()
    T_goal[:3, 3] += d
    lesson.set_target(T_goal)
    tip = lesson.robot.fk(lesson.q)[:3, 3]
    assert np.linalg.norm(tip - T_goal[:3, 3]) < 1e-6
    assert np.all(lesson.q >= lesson.robot.lower) and np.all(lesson.q <= lesson.robot.upper)
    assert np.allclose(lesson.target()[:3, 3], tip, atol=1e-6)
    after = lesson.view()
    assert not np.allclose(after.q, before.q)
    assert [r.text for r in after.readouts] != [r.text for r in before.readouts]


def test_a_goal_out_of_reach_stretches_the_arm_and_keeps_the_gizmo_where_dropped():
    """Out of reach: the planar arm points at the goal, stretched; the gizmo stays at the
    goal until the arm moves some other way (a slider), then returns to the hand."""
    lesson = create("jacobian-2dof")
    T = np.eye(4)
    T[:3, 3] = (3.0, 3.0, 0.0)
    lesson.set_target(T)
    tip = lesson.robot.fk(lesson.q)[:2, 3]
    reach = sum(lesson.robot.link_lengths)
    assert np.linalg.norm(tip) == pytest.approx(reach, abs=1e-3)
    assert np.allclose(tip / np.linalg.norm(tip), [np.sqrt(0.5)] * 2, atol=1e-3)
    assert np.allclose(lesson.target()[:3, 3], (3.0, 3.0, 0.0))
    lesson.set_joint(0, 0.3)
    assert np.allclose(lesson.target()[:2, 3], lesson.robot.fk(lesson.q)[:2, 3])


def test_bad_targets_change_nothing():
    """A non-rigid or non-finite pose is refused with InputError and q stays."""
    lesson = create("manipulability", "ur5")
    q = lesson.q.copy()
    for bad in (np.full((4, 4), np.nan), np.zeros((4, 4)), [[1, 2], [3, 4]]):
        with pytest.raises(InputError):
            lesson.set_target(bad)
        assert np.array_equal(lesson.q, q)


def test_lessons_without_hand_keep_their_own_target():
    """A lesson whose target is a controller goal does not declare hand mode."""
    for lesson_id in ("velocity-control", "nullspace", "task-space-control"):
        assert not lesson_class(lesson_id).hand


@settings(max_examples=40, deadline=None)
@given(
    name=st.sampled_from(["planar3", "panda", "ur5"]),
    seed=st.integers(0, 2**31 - 1),
    step=st.floats(0.005, 0.08),
)
def test_follow_hand_reaches_nearby_goals_within_limits(name, seed, step):
    """From a random posture, a goal a few cm away is reached to 1e-6 m within the limits
    (or, when a limit holds the arm, the hand ends no farther from the goal than it was)."""
    robot = load(name)
    rng = np.random.default_rng(seed)
    lo, hi = robot.lower, robot.upper
    q0 = lo + (hi - lo) * rng.uniform(0.1, 0.9, robot.nq)
    p0 = hand_point(robot, q0)
    d = rng.normal(size=p0.shape)
    goal = p0 + step * d / np.linalg.norm(d)
    q = follow_hand(robot, q0, goal)
    assert np.all(q >= lo) and np.all(q <= hi)
    err = np.linalg.norm(hand_point(robot, q) - goal)
    assert err < 1e-6 or err <= step + 1e-9
