"""Lesson ``manipulability-measures``: μ1, μ2, μ3 against eigenvalues and singular values,
the linear/angular split against pinocchio's frame Jacobian and finite differences, v_min as
a joint combination, and the verdicts."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from jacobian_check import assert_jacobian_close, numerical_jacobian, world_aligned_diff
from lesson_checks import answer, make, readout

from jacobian_tutor.lessons.robots import load
from jacobian_tutor.lessons.topics.manipulability_measures.measures import (
    ellipsoid_axes,
    measures,
    split,
    weakest_combination,
)
from jacobian_tutor.lessons.topics.manipulability_measures.predictions import (
    SENTENCE_OPTIONS,
    judge_mu1,
)


def test_worked_example_diagonal() -> None:
    """J_v = diag(2, 1, 0.5) (3×3): λ = 4, 1, 0.25: μ1 = 4, μ2 = 16, μ3 = 1."""
    m = measures(np.diag([2.0, 1.0, 0.5]))
    assert math.isclose(m.mu1, 4.0) and math.isclose(m.mu2, 16.0) and math.isclose(m.mu3, 1.0)
    assert np.allclose(m.sigma, [2.0, 1.0, 0.5])


def test_singular_part_has_infinite_ratios_and_zero_volume() -> None:
    """A rank-2 part: μ1 = μ2 = ∞ and μ3 = 0."""
    m = measures(np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]))
    assert math.isinf(m.mu1) and math.isinf(m.mu2) and m.mu3 == 0.0


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_measures_match_svd_and_the_parts_match_finite_differences(name: str) -> None:
    """At random postures: μ1 = σmax/σmin, μ2 = μ1², μ3 = Πσ = √det(JJᵀ) for each part; the
    [J_v; J_ω] split is ∂(p, log R)/∂θ by central differences."""
    robot = load(name)
    rng = np.random.default_rng(4)
    for _ in range(4):
        q = robot.random_configuration(rng)
        J = robot.jacobian(q)
        assert_jacobian_close(J, numerical_jacobian(robot.fk, q, world_aligned_diff), 1e-5)
        for part in split(J):
            s = np.linalg.svd(part, compute_uv=False)
            m = measures(part)
            assert math.isclose(m.mu1, s[0] / s[-1], rel_tol=1e-9)
            assert math.isclose(m.mu2, m.mu1**2, rel_tol=1e-9)
            assert math.isclose(m.mu3, float(np.prod(s)), rel_tol=1e-9)
            assert math.isclose(m.mu3, math.sqrt(np.linalg.det(part @ part.T)), rel_tol=1e-6)
            assert np.allclose(np.sort(np.linalg.norm(ellipsoid_axes(part), axis=0)), np.sort(s))


def test_the_weakest_motion_is_a_combination_of_joints() -> None:
    """On the UR5 at home, v_min of J_v moves several joints (more than one entry above 0.1)
    and J_v v_min has length σ_min."""
    robot = load("ur5")
    J_v, _ = split(robot.jacobian(robot.neutral()))
    s_min, v = weakest_combination(J_v)
    assert int(np.sum(np.abs(v) > 0.1)) >= 2
    assert math.isclose(float(np.linalg.norm(J_v @ v)), s_min, rel_tol=1e-9)


# -- prediction 1: μ1 --------------------------------------------------------------------


def sigma_v(lesson: Any) -> np.ndarray:
    return measures(split(lesson.robot.jacobian(lesson.q))[0]).sigma


@pytest.mark.parametrize("robot", ["ur5", "panda"])
@pytest.mark.parametrize("form", ["{r}", "{smax}/{smin}", "sqrt({smax}^2/{smin}^2)"])
def test_right_mu1_in_equivalent_spellings(robot: str, form: str) -> None:
    """σmax/σmin passes as a number, a ratio, or √(λmax/λmin); then the measures are shown."""
    lesson = make("manipulability-measures", robot)
    s = sigma_v(lesson)
    assert readout(lesson, "mu_linear") is None
    ok, msg = answer(lesson, "mu1", form.format(r=s[0] / s[-1], smax=s[0], smin=s[-1]))
    assert ok and "condition number" in msg, msg
    assert math.isclose(readout(lesson, "mu_linear").value, s[0] / s[-1])


@pytest.mark.parametrize(
    ("wrong", "diagnosis"),
    [
        (lambda a, b: (a / b) ** 2, "That is μ2"),
        (lambda a, b: b / a, "Inverted"),
        (lambda a, b: math.sqrt(a / b), "The square root"),
        (lambda a, b: a * b, "A product"),
        (lambda a, b: 9.0, "You gave"),
    ],
)
def test_typical_wrong_mu1_are_diagnosed(wrong: Any, diagnosis: str) -> None:
    """Each usual mistake fails with its own explanation."""
    lesson = make("manipulability-measures")
    s = sigma_v(lesson)
    ok, msg = answer(lesson, "mu1", str(float(wrong(float(s[0]), float(s[-1])))))
    assert not ok and diagnosis in msg and "Verify" in msg, msg


def test_mu1_tolerance_boundary_and_copy_lock() -> None:
    """Right within 1 %; after a readable prediction the same posture cannot be predicted
    again, a new posture can."""
    assert judge_mu1("4.0399", 2.0, 0.5).correct and not judge_mu1("4.0401", 2.0, 0.5).correct
    lesson = make("manipulability-measures")
    answer(lesson, "mu1", "1")
    s = sigma_v(lesson)
    ok, msg = answer(lesson, "mu1", repr(float(s[0] / s[-1])))
    assert not ok and "already shown" in msg
    q = lesson.q.copy()
    q[1] += 0.2
    lesson.set_joints(q)
    s = sigma_v(lesson)
    assert answer(lesson, "mu1", repr(float(s[0] / s[-1])))[0]


@pytest.mark.parametrize("text", ["", "mu", "import os", "1/0"])
def test_unreadable_mu1_is_refused(text: str) -> None:
    """Unreadable text fails with a reason and reveals nothing."""
    lesson = make("manipulability-measures")
    ok, msg = answer(lesson, "mu1", text)
    assert not ok and msg and readout(lesson, "mu_linear") is None


# -- prediction 2: the sentence ------------------------------------------------------------


@pytest.mark.parametrize(
    ("option", "ok", "diagnosis"),
    [
        (SENTENCE_OPTIONS[0], False, "Pick"),
        (SENTENCE_OPTIONS[1], True, "Σ σᵢ uᵢ vᵢᵀ"),
        (SENTENCE_OPTIONS[2], False, "cannot be one per joint"),
        (SENTENCE_OPTIONS[3], False, "On every arm"),
    ],
)
def test_sentence_verdicts(option: str, ok: bool, diagnosis: str) -> None:
    """The seed's sentence is wrong: σᵢ belongs to the combination vᵢ."""
    passed, feedback = answer(make("manipulability-measures"), "sentence", option)
    assert passed is ok
    assert diagnosis in feedback


def test_ellipsoid_choice_draws_one_or_both() -> None:
    """The choice shows the linear, the angular, or both ellipsoids."""
    lesson = make("manipulability-measures")
    names = {}
    for option in ("linear (J_v, m/s)", "angular (J_ω, rad/s)", "both"):
        lesson.set_control("show", option)
        names[option] = {o.name for o in lesson.view().overlays} & {"linear", "angular"}
    assert names == {
        "linear (J_v, m/s)": {"linear"},
        "angular (J_ω, rad/s)": {"angular"},
        "both": {"linear", "angular"},
    }
