"""Progress kept by what was asked: (lesson, robot, exercise) where the question differs by
robot, and stored progress from before that migrates without loss."""

from __future__ import annotations

import sqlite3

import pytest

from jacobian_tutor.app.classroom.recorder import ProgressRecorder
from jacobian_tutor.app.progress import ProgressStore
from jacobian_tutor.lessons.catalog import create, lesson_class, lesson_ids


@pytest.fixture
def store(tmp_path):
    s = ProgressStore(tmp_path / "progress.sqlite3")
    yield s
    s.close()


def check(lesson, name):
    return next(c for c in lesson.view().checks if c.name == name)


def pass_kappa(lesson) -> None:
    """Bring κ below the target: the posture the lesson reveals after a pass is known for
    planar2 (θ2 ≈ ±134.6°)."""
    import math

    lesson.set_joints([0.0, math.radians(134.6)])
    lesson.press("check_kappa")


def test_a_pass_on_one_robot_is_no_pass_on_another(store):
    """The issue: progress per lesson, so a ✓ stood beside the UR5's failing feedback
    ("κ = 11.606 is 10.11 above the target") after a pass on another robot."""
    student = store.student("Ada", "C1")
    rec = ProgressRecorder(store, student)
    planar = create("manipulability", "planar2")
    rec.restore("manipulability", planar)
    pass_kappa(planar)
    assert check(planar, "kappa").passed
    rec.record("manipulability", planar.view())
    ur5 = create("manipulability", "ur5")
    rec.restore("manipulability", ur5)
    assert not check(ur5, "kappa").passed  # the UR5's question was never answered
    ur5.press("check_kappa")
    c = check(ur5, "kappa")
    assert not c.passed and c.last is False
    again = create("manipulability", "planar2")  # a later visit keeps the planar2 pass
    ProgressRecorder(store, student).restore("manipulability", again)
    assert check(again, "kappa").passed
    # The writer thread stores attempts after record() returned (on a loaded machine, later
    # than the lines above take): the database holds the pass once the queue is flushed.
    assert store.flush(timeout=60), "the writer did not store the attempt within 60 s"
    assert ("manipulability", "kappa@planar2") in store.passed(student.token)


def test_a_shared_question_is_kept_once_per_lesson(store):
    """A check whose question is the same on every robot (the null-space "why") is kept
    under its bare name and restored on every robot."""
    student = store.student("Bo", "C1")
    planar = create("nullspace", "planar3")
    rec = ProgressRecorder(store, student)
    rec.restore("nullspace", planar)
    why = next(c for c in planar.controls() if c.name == "why")
    planar.set_control("why", why.options[1])
    planar.press("check_why")
    rec.record("nullspace", planar.view())
    panda = create("nullspace", "panda")
    ProgressRecorder(store, student).restore("nullspace", panda)
    assert check(panda, "why").passed
    assert not check(panda, "null_size").passed  # the Panda's own question, per robot


def test_every_multi_robot_check_has_a_robot_key():
    """Keys differ by robot for every check of a lesson offering several robots, except the
    declared shared ones; single-robot lessons keep the bare names (nothing to migrate)."""
    for lesson_id in lesson_ids():
        cls = lesson_class(lesson_id)
        for robot in cls.robots:
            lesson = create(lesson_id, robot)
            for c in lesson.view().checks:
                if len(cls.robots) == 1 or c.name in cls.shared_checks:
                    assert c.key == c.name
                else:
                    assert c.key == f"{c.name}@{robot}"


def test_stored_progress_from_before_per_robot_keys_migrates_without_loss(tmp_path):
    """A database written before robots counted (bare exercise names) keeps every row; its
    passes count for the lesson's default robot (where the question was first asked) and
    for shared and single-robot checks, not for the other robots."""
    path = tmp_path / "old.sqlite3"
    old = ProgressStore(path)
    student = old.student("Cy", "C1")
    rows = [("manipulability", "kappa", True), ("manipulability", "mu", False),
            ("jacobian-2dof", "jacobian", True), ("nullspace", "why", True),
            ("screw-axes", "rank", True)]  # fmt: skip
    for lesson, exercise, ok in rows:
        old.record(student.token, lesson, exercise, ok)
    old.close()
    before = sqlite3.connect(path).execute("SELECT COUNT(*) FROM attempts").fetchone()[0]

    store = ProgressStore(path)
    rec = ProgressRecorder(store, store.student("Cy", "C1"))
    results = {}
    for lesson_id, robot, name in [("manipulability", "planar2", "kappa"),
                                   ("manipulability", "ur5", "kappa"),
                                   ("manipulability", "planar2", "mu"),
                                   ("jacobian-2dof", "planar2", "jacobian"),
                                   ("nullspace", "panda", "why"),
                                   ("screw-axes", "ur5", "rank"),
                                   ("screw-axes", "panda", "rank")]:  # fmt: skip
        lesson = create(lesson_id, robot)
        rec.restore(lesson_id, lesson)
        results[(lesson_id, robot, name)] = check(lesson, name).passed
    assert results == {
        ("manipulability", "planar2", "kappa"): True,  # the default robot
        ("manipulability", "ur5", "kappa"): False,
        ("manipulability", "planar2", "mu"): False,  # it was a failed attempt
        ("jacobian-2dof", "planar2", "jacobian"): True,  # one robot: bare key
        ("nullspace", "panda", "why"): True,  # shared question
        ("screw-axes", "ur5", "rank"): True,  # default robot of screw-axes
        ("screw-axes", "panda", "rank"): False,
    }
    store.close()
    after = sqlite3.connect(path).execute("SELECT COUNT(*) FROM attempts").fetchone()[0]
    assert after == before == len(rows)  # nothing rewritten or lost


def test_passed_here_counts_this_robot_only(store):
    """With per-robot keys, "passed here" on the dashboard counts the open lesson's checks
    on its robot: passing κ on two robots never shows "2 of 1"."""
    student = store.student("Ed", "C1")
    rec = ProgressRecorder(store, student)
    for robot in ("planar2", "planar3"):
        lesson = create("manipulability", robot)
        rec.restore("manipulability", lesson)
        lesson.set_joints(lesson.q_kappa)
        lesson.press("check_kappa")
        rec.record("manipulability", lesson.view())
        assert rec.passed_count("manipulability") == 1
    ur5 = create("manipulability", "ur5")
    rec.restore("manipulability", ur5)
    assert rec.passed_count("manipulability") == 0
    assert rec.passed_count() >= 2  # all lessons: every robot's pass counts
